//! Ball flight as a Rust function: launch state and air in, carry and landing out.
//!
//! [`FlightModel::new`] compiles `models/golf/flight.toml` (built into the binary, see
//! [`crate::pipeline::BUILTIN_MODELS`]) once, with the chosen aerodynamic model swapped in for
//! the `ball` instance; every [`FlightModel::fly`] then only writes the launch and air into the
//! parameter vector and integrates (CVODE Adams, stopped by the landing event). The model is
//! immutable and `Send + Sync`, so one instance can serve many threads; a
//! [`FlightSession`] ([`FlightModel::session`], one per thread) flies many launches on one
//! integrator, re-initialised from flight to flight instead of created.
//!
//! Carry is the point-to-point distance from launch to landing, as the paper defines it ("the
//! point-to-point distance the golf ball travels in the air"), measured in the horizontal plane
//! at the landing height (with the default landing height equal to the launch height this is
//! the straight-line distance).

use std::path::Path;

use thiserror::Error;

pub use super::launch::{Air, Launch, LogProfile};
use crate::eval::{default_backend, Backend};
use crate::flatten::Redeclare;
use crate::model::{Location, Value};
use crate::pipeline::{builtin_loader, compile_file_with, CompileOptions};
use crate::sim::{
    CompiledModel, FlatVarId, OutputTimes, ParamId, ParamSet, ParamSetError, Session, SimError,
    SimOptions, SimResult,
};
use crate::units::{quantity_in, Dimension};

/// Path under which the flight model is built in (`pipeline::FLIGHT`).
pub const FLIGHT_MODEL: &str = crate::pipeline::FLIGHT.path;

/// Which published (or fitted) coefficient set the ball uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AeroModel {
    /// Smits & Smith (1994): C_D(S, Re), C_L = 0.54 S^0.4, speed-proportional spin decay.
    SmitsSmith1994,
    /// Lyu et al. (2018): C_D(Re) with a switch at 32 m/s, C_L(S) quadratic, 4 %/s decay.
    Lyu2018,
    /// The smooth form fitted to TrackMan PGA Tour averages (docs/components/aero.md).
    Calibrated,
}

impl AeroModel {
    /// Every model, in a fixed order (for tables and benchmarks).
    pub const ALL: [AeroModel; 3] = [Self::SmitsSmith1994, Self::Lyu2018, Self::Calibrated];

    /// The component type in models/library/aero.toml.
    pub fn type_name(self) -> &'static str {
        match self {
            Self::SmitsSmith1994 => "GolfBallSmitsSmith1994",
            Self::Lyu2018 => "GolfBallLyu2018",
            Self::Calibrated => "GolfBallCalibrated",
        }
    }

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Self::SmitsSmith1994 => "smits-smith",
            Self::Lyu2018 => "lyu",
            Self::Calibrated => "calibrated",
        }
    }

    /// Parses a command-line name (`calibrated`, `smits-smith`, `lyu`) or a type name.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|m| s.eq_ignore_ascii_case(m.name()) || s == m.type_name())
    }
}

/// Why a flight could not be computed.
#[derive(Debug, Error)]
pub enum FlightError {
    /// The built-in model did not compile (a bug in the model files).
    #[error("flight model: {0}")]
    Compile(#[from] crate::pipeline::Error),
    /// The integrator failed.
    #[error("flight simulation: {0}")]
    Simulate(#[from] SimError),
    /// A launch, air or override parameter could not be set.
    #[error("flight model: {0}")]
    Parameter(#[from] ParamSetError),
    /// The ball was still in the air at the stop time.
    #[error("the ball did not land within {t_end} s")]
    NoLanding {
        /// The stop time, s.
        t_end: f64,
    },
    /// A physically meaningless input (negative speed, NaN, humidity outside [0, 1], ...).
    #[error("bad flight input: {what}")]
    BadInput {
        /// What is wrong, with the value.
        what: String,
    },
}

/// What one flight gives. Lengths in m, times in s, angles in degrees where the name says so.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightResult {
    /// Point-to-point carry in the horizontal plane, m.
    pub carry_m: f64,
    /// Carry component along the target line (+x), m.
    pub carry_along_m: f64,
    /// Carry component across the target line, m, positive to the LEFT.
    pub lateral_m: f64,
    /// Apex height of the ball centre above the ground, m (at the apex event, exact).
    pub apex_m: f64,
    /// Time of the apex, s.
    pub apex_time_s: f64,
    /// Time from launch to landing, s.
    pub flight_time_s: f64,
    /// Ground-frame speed at landing, m/s.
    pub landing_speed_mps: f64,
    /// Descent angle below the horizontal at landing, degrees.
    pub landing_angle_deg: f64,
    /// Spin rate |omega| at landing, rpm.
    pub landing_spin_rpm: f64,
    /// Ball-centre position at landing, m.
    pub landing_position: [f64; 3],
}

impl FlightResult {
    /// Carry in yards (1 yd = 0.9144 m exactly, International Yard and Pound Agreement, 1959).
    pub fn carry_yd(&self) -> f64 {
        self.carry_m / 0.9144
    }
}

/// The parameters of the launch and air inputs.
#[derive(Clone, Debug)]
struct Inputs {
    position: [ParamId; 3],
    velocity: [ParamId; 3],
    spin: [ParamId; 3],
    temperature: ParamId,
    pressure: ParamId,
    humidity: ParamId,
    wind: [ParamId; 3],
    log_profile: ParamId,
    h_ref: ParamId,
    roughness: ParamId,
}

/// Column indices of the ball state in the recorded variables.
#[derive(Clone, Debug)]
struct Columns {
    position: [usize; 3],
    velocity: [usize; 3],
    spin: [usize; 3],
}

/// The compiled flight model. Compile once, fly many times.
#[derive(Clone, Debug)]
pub struct FlightModel {
    aero: AeroModel,
    model: CompiledModel,
    inputs: Inputs,
    columns: Columns,
    options: SimOptions,
}

impl FlightModel {
    /// Compiles the built-in flight model with `aero` as the ball's coefficient model, evaluated
    /// by the process default backend ([`default_backend`]).
    pub fn new(aero: AeroModel) -> Result<Self, FlightError> {
        Self::with_backend(aero, default_backend())
    }

    /// [`new`](Self::new), the model evaluated by `backend`.
    pub fn with_backend(aero: AeroModel, backend: Backend) -> Result<Self, FlightError> {
        let opts = CompileOptions {
            backend: Some(backend),
            redeclare: vec![Redeclare {
                path: "ball".into(),
                type_name: aero.type_name().into(),
                loc: Location::builtin("aero"),
            }],
            ..CompileOptions::default()
        };
        let (file, model) = compile_file_with(&builtin_loader(), Path::new(FLIGHT_MODEL), &opts)?;
        let sim = &file.simulation;
        let mut options = SimOptions {
            output: OutputTimes::Times(Vec::new()),
            ..SimOptions::default()
        };
        options.rtol = sim.rtol.as_ref().map_or(options.rtol, |r| r.value);
        options.atol = sim.atol.as_ref().map_or(options.atol, |a| a.value);
        options.t_end = match sim.t_end.as_ref().map(|v| &v.value) {
            Some(Value::Number(t)) => *t,
            Some(Value::Text(t)) => quantity_in(&t.text, &Dimension::TIME)
                .map_err(|e| internal(format!("t_end `{}`: {e}", t.text)))?,
            None => 30.0,
        };
        if let Some(s) = &sim.solver {
            options.solver = crate::sim::SolverChoice::parse(&s.value)
                .ok_or_else(|| internal(format!("unknown solver `{}`", s.value)))?;
        }
        let p = |n: &str| {
            model
                .param_id(n)
                .ok_or_else(|| internal(format!("no parameter `{n}`")))
        };
        let v = |n: &str| {
            model
                .var_id(n)
                .map(FlatVarId::index)
                .ok_or_else(|| internal(format!("no variable `{n}`")))
        };
        let inputs = Inputs {
            position: [p("x0")?, p("y0")?, p("z0")?],
            velocity: [p("vx0")?, p("vy0")?, p("vz0")?],
            spin: [p("wx0")?, p("wy0")?, p("wz0")?],
            temperature: p("air.T")?,
            pressure: p("air.p")?,
            humidity: p("air.RH")?,
            wind: [p("air.wind_x")?, p("air.wind_y")?, p("air.wind_z")?],
            log_profile: p("air.log_profile")?,
            h_ref: p("air.h_ref")?,
            roughness: p("air.z0")?,
        };
        let columns = Columns {
            position: [v("ball.x")?, v("ball.y")?, v("ball.z")?],
            velocity: [v("ball.vx")?, v("ball.vy")?, v("ball.vz")?],
            spin: [v("ball.wx")?, v("ball.wy")?, v("ball.wz")?],
        };
        Ok(Self {
            aero,
            model,
            inputs,
            columns,
            options,
        })
    }

    /// The aero model this instance was compiled with.
    pub fn aero(&self) -> AeroModel {
        self.aero
    }

    /// The compiled model (parameter and variable names, structure report).
    pub fn compiled(&self) -> &CompiledModel {
        &self.model
    }

    /// A model parameter by its dotted name (e.g. `ball.cd0`, `z_land`), for
    /// [`fly_with`](Self::fly_with) overrides.
    pub fn parameter_id(&self, name: &str) -> Option<ParamId> {
        self.model.param_id(name)
    }

    /// The model's defaults, to set overrides in for [`fly_with`](Self::fly_with).
    pub fn params(&self) -> ParamSet<'_> {
        self.model.param_set()
    }

    /// Flies `launch` through `air`.
    pub fn fly(&self, launch: &Launch, air: &Air) -> Result<FlightResult, FlightError> {
        self.fly_with(launch, air, &self.params())
    }

    /// Same, with extra parameter overrides (used by the calibration fit: coefficient
    /// parameters). Overrides are applied after the launch and air, so they win.
    pub fn fly_with(
        &self,
        launch: &Launch,
        air: &Air,
        overrides: &ParamSet,
    ) -> Result<FlightResult, FlightError> {
        self.session().fly_with(launch, air, overrides)
    }

    /// A session of flights with this model on one integrator, reused from flight to flight
    /// (`sim::Session`): what a drive uses for its candidates. The same results as
    /// [`fly_with`](Self::fly_with), to the bit.
    pub fn session(&self) -> FlightSession<'_> {
        FlightSession {
            flight: self,
            sim: Session::new(&self.model),
        }
    }

    /// With the recorded trajectory (for `--output` and plots), every `dt` seconds plus the
    /// apex and the landing.
    pub fn trajectory(
        &self,
        launch: &Launch,
        air: &Air,
        overrides: &ParamSet,
        dt: f64,
    ) -> Result<(FlightResult, SimResult), FlightError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(FlightError::BadInput {
                what: format!("output spacing must be positive ({dt} s)"),
            });
        }
        let res = self
            .session()
            .run(launch, air, overrides, OutputTimes::Interval(dt))?;
        Ok((self.result(launch, &res)?, res))
    }

    /// Sets the integrator tolerances (the default is the model file's: rtol = atol = 1e-9, CVODE Adams).
    pub fn set_tolerance(&mut self, rtol: f64, atol: f64) {
        self.options.rtol = rtol;
        self.options.atol = atol;
    }

    fn result(&self, launch: &Launch, res: &SimResult) -> Result<FlightResult, FlightError> {
        let c = &self.columns;
        let last = res.rows.last().ok_or_else(|| internal("no rows".into()))?;
        let flight_time_s = res.times.last().copied().unwrap_or(0.0);
        let pos: [f64; 3] = c.position.map(|j| last[j]);
        let vel: [f64; 3] = c.velocity.map(|j| last[j]);
        let spin: [f64; 3] = c.spin.map(|j| last[j]);
        let dx = pos[0] - launch.position[0];
        let dy = pos[1] - launch.position[1];
        let horizontal = vel[0].hypot(vel[1]);
        // Apex: the row recorded at the apex event; a ball that never climbs has its apex at
        // launch (run() rejects such launches, but keep the result well defined).
        let (apex_m, apex_time_s) = res
            .events
            .iter()
            .find(|e| e.name == "apex")
            .and_then(|e| {
                let k = res.times.iter().position(|&t| t == e.t)?;
                Some((res.rows[k][c.position[2]], e.t))
            })
            .unwrap_or((launch.position[2], 0.0));
        Ok(FlightResult {
            carry_m: dx.hypot(dy),
            carry_along_m: dx,
            lateral_m: dy,
            apex_m,
            apex_time_s,
            flight_time_s,
            landing_speed_mps: (vel[0] * vel[0] + vel[1] * vel[1] + vel[2] * vel[2]).sqrt(),
            landing_angle_deg: (-vel[2]).atan2(horizontal).to_degrees(),
            landing_spin_rpm: (spin[0] * spin[0] + spin[1] * spin[1] + spin[2] * spin[2]).sqrt()
                * 60.0
                / (2.0 * std::f64::consts::PI),
            landing_position: pos,
        })
    }
}

/// Flights of one [`FlightModel`] on one integrator ([`FlightModel::session`]).
#[derive(Debug)]
pub struct FlightSession<'a> {
    flight: &'a FlightModel,
    sim: Session<'a>,
}

impl FlightSession<'_> {
    /// [`FlightModel::fly`] on the session's integrator.
    pub fn fly(&mut self, launch: &Launch, air: &Air) -> Result<FlightResult, FlightError> {
        let overrides = self.flight.params();
        self.fly_with(launch, air, &overrides)
    }

    /// [`FlightModel::fly_with`] on the session's integrator.
    pub fn fly_with(
        &mut self,
        launch: &Launch,
        air: &Air,
        overrides: &ParamSet,
    ) -> Result<FlightResult, FlightError> {
        let res = self.run(launch, air, overrides, OutputTimes::Times(Vec::new()))?;
        self.flight.result(launch, &res)
    }

    fn run(
        &mut self,
        launch: &Launch,
        air: &Air,
        overrides: &ParamSet,
        output: OutputTimes,
    ) -> Result<SimResult, FlightError> {
        let flight = self.flight;
        launch.check()?;
        air.check()?;
        let s = &flight.inputs;
        let mut set = flight.params();
        for i in 0..3 {
            set.set(s.position[i], launch.position[i])?
                .set(s.velocity[i], launch.velocity[i])?
                .set(s.spin[i], launch.spin[i])?
                .set(s.wind[i], air.wind[i])?;
        }
        set.set(s.temperature, air.temperature)?
            .set(s.pressure, air.pressure)?
            .set(s.humidity, air.humidity)?;
        if let Some(profile) = &air.log_profile {
            set.set(s.log_profile, 1.0)?
                .set(s.h_ref, profile.reference_height)?
                .set(s.roughness, profile.roughness)?;
        } else {
            set.set(s.log_profile, 0.0)?;
        }
        set.apply(overrides)?;
        let p = set.values();
        let opts = SimOptions {
            output,
            ..flight.options.clone()
        };
        let res = self.sim.simulate(&p, &opts)?;
        if res.stopped_by.as_deref() != Some("landing") {
            return Err(FlightError::NoLanding {
                t_end: flight.options.t_end,
            });
        }
        Ok(res)
    }
}

/// A failure that means the built-in model files and this code disagree.
fn internal(what: String) -> FlightError {
    FlightError::BadInput {
        what: format!("built-in flight model: {what}"),
    }
}
