//! The volumetric impact of a drive: the golfer, club and ball of models/golf/drive_impact.toml
//! simulated through the contact from the swing's state at the candidate instant.
//!
//! The impact model extends the golfer, so its parameters and states have the swing's flat
//! names: every settable parameter takes the swing's value and every integrator unknown that
//! the swing recorded takes its value at the instant (sim::Session::simulate_from; an
//! [`ImpactSession`] strikes many candidates on one integrator); the ball starts at
//! rest, [`GAP_M`] in front of the face centre along the normal, not spinning. The run ends at
//! the model's `release` event, where the ball leaves the face (at most [`DURATION_S`] after
//! the placement); the ball's velocity and spin there are the launch.
//!
//! Tolerances ([`RTOL`], [`ATOL`], [`BALL_ATOL`], [`INITIAL_STEP_S`]): the launch is needed to
//! about 1e-4 (a yard of carry is 4e-3 of it), not to the swing's 1e-8. docs/performance.md
//! ("The drive") gives the measured effect of each on the Table-1 candidates.

use std::path::Path;

use crate::eval::{default_backend, Backend};
use crate::golf::impact::linalg::V3;
use crate::golf::swing::{club_algebraic_atol, club_options, SwingError};
use crate::pipeline::{builtin_loader, compile_file_with, CompileOptions};
use crate::sim::{
    CompiledModel, LinearSolverChoice, OutputTimes, Session, SimOptions, SimResult, VarSelection,
};

use super::DriveError;

/// Path of the built-in impact model (`pipeline::DRIVE_IMPACT`).
pub const IMPACT_MODEL: &str = crate::pipeline::DRIVE_IMPACT.path;
/// Initial gap between ball and face centre along the normal, m: the contact then starts by its
/// event, a few microseconds into the run (docs/components/contact.md).
pub const GAP_M: f64 = 1e-4;
/// Longest simulated time from the placement, s: the contact lasts about 0.5 ms
/// (docs/components/contact.md), so a ball not released by 1 ms is an error.
pub const DURATION_S: f64 = 1e-3;
/// Output times of [`ImpactModel::strike`], evenly spaced over [`DURATION_S`] (the run stops
/// at the release, so only those before it are reached), for the peak contact force: 5 µs
/// apart, so a force pulse of about 0.47 ms (close to half a sine) is sampled within
/// `1 - cos(π 5 µs / 0.94 ms)` ≈ 1.4e-4 of its peak. The touch and the release are not sampled
/// but located (the model's events).
pub const FORCE_SAMPLES: usize = 200;
/// Relative tolerance of the impact \[P]: 1e-7, against the swing's 1e-8. Measured on the 16
/// Table-1 candidates against 1e-8: ball speed within 2e-6, spin within 7e-6 (relative), launch
/// angle within 6e-5 deg, for 45 % fewer steps.
pub const RTOL: f64 = 1e-7;
/// Absolute tolerance of every unknown without its own (the swing's value, m, rad, m/s, rad/s).
pub const ATOL: f64 = 1e-10;
/// Absolute tolerance of the ball's velocity (m/s), angular velocity (rad/s) and orientation
/// quaternion \[P]: 1e-6. They start at zero, where [`ATOL`] alone would demand 1e-10 m/s of a
/// ball that leaves at 67 m/s and costs a third of the steps at the first touch; 1e-6 is
/// 1.5e-8 of the launch speed and 3e-9 of its spin.
pub const BALL_ATOL: f64 = 1e-6;
/// First step the integrator tries, s \[P]: 0.1 µs, a five-thousandth of the contact; IDA's own
/// estimate from the tolerances (about 1e-10 s) costs some twenty steps to grow from, at the
/// start and again at the touch.
pub const INITIAL_STEP_S: f64 = 1e-7;

/// The ball's unknowns that take [`BALL_ATOL`].
const BALL_SLOTS: [&str; 10] = [
    "ball_joint.v_rel_x",
    "ball_joint.v_rel_y",
    "ball_joint.v_rel_z",
    "ball_joint.w_rel_x",
    "ball_joint.w_rel_y",
    "ball_joint.w_rel_z",
    "ball_joint.Q_0",
    "ball_joint.Q_1",
    "ball_joint.Q_2",
    "ball_joint.Q_3",
];

/// The ball after the impact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Strike {
    /// Ball-centre velocity, m/s, world.
    pub velocity: V3,
    /// Ball spin, rad/s, world.
    pub spin: V3,
    /// Ball-centre position, m, world.
    pub position: V3,
    /// IDA steps the impact took.
    pub steps: u64,
    /// When the ball first touched the face, s.
    pub touch_s: f64,
    /// When it left the face (the launch), s.
    pub release_s: f64,
    /// Largest recorded normal contact force, N (sampled every 5 µs by
    /// [`strike`](ImpactModel::strike): [`FORCE_SAMPLES`]).
    pub peak_force_n: f64,
}

impl Strike {
    /// How long the ball was on the face, s.
    pub fn contact_time_s(&self) -> f64 {
        self.release_s - self.touch_s
    }
}

/// The compiled impact model.
#[derive(Clone, Debug)]
pub struct ImpactModel {
    model: CompiledModel,
    atol_of: Vec<(String, f64)>,
    /// The Newton iteration's linear solver ([`set_linear_solver`](Self::set_linear_solver)).
    linear_solver: LinearSolverChoice,
    vars: Vec<crate::sim::FlatVarId>,
    /// How the swing's parameters and recorded columns map onto this model, worked out by
    /// name on the first strike (the swing model and its columns are the same for every
    /// candidate of a driver) instead of once per candidate.
    plan: std::sync::OnceLock<StartPlan>,
}

/// The swing-to-impact mapping of [`ImpactModel::strike`].
#[derive(Clone, Debug)]
struct StartPlan {
    /// (index in the swing's parameter vector, this model's parameter) for every settable
    /// parameter both have.
    params: Vec<(usize, crate::sim::ParamId)>,
    /// (this model's integrator unknown, column of the swing's recorded row).
    slots: Vec<(String, usize)>,
}

/// Recorded variables: ball position, velocity, spin, the contact's normal force and
/// penetration.
const VARS: [&str; 11] = [
    "ball.frame_a.r_x",
    "ball.frame_a.r_y",
    "ball.frame_a.r_z",
    "ball.frame_a.v_x",
    "ball.frame_a.v_y",
    "ball.frame_a.v_z",
    "ball.frame_a.w_x",
    "ball.frame_a.w_y",
    "ball.frame_a.w_z",
    "contact.F_n",
    "contact.delta",
];

impl ImpactModel {
    /// Compiles models/golf/drive_impact.toml with the club of `club` (as
    /// [`SwingModel::new`](crate::golf::swing::SwingModel::new) does).
    pub fn new(club: Option<&Path>) -> Result<Self, DriveError> {
        Self::from_file(Path::new(IMPACT_MODEL), club)
    }

    /// Compiles the impact model of file `path`: one that extends `DriveImpact` (its ball,
    /// contact and `touch` and `release` events), adding what it likes (the contact impulse as
    /// states, say: tests/models/drive_impact_impulse.toml). Evaluated by the process default
    /// backend.
    pub fn from_file(path: &Path, club: Option<&Path>) -> Result<Self, DriveError> {
        Self::from_file_with_backend(path, club, default_backend())
    }

    /// [`from_file`](Self::from_file), the model evaluated by `backend`.
    pub fn from_file_with_backend(
        path: &Path,
        club: Option<&Path>,
        backend: Backend,
    ) -> Result<Self, DriveError> {
        let loader = builtin_loader();
        let opts = CompileOptions {
            backend: Some(backend),
            ..club_options(&loader, club)?
        };
        let (_, model) = compile_file_with(&loader, path, &opts).map_err(SwingError::from)?;
        let vars = VARS
            .iter()
            .map(|n| {
                model.var_id(n).ok_or_else(|| DriveError::Missing {
                    kind: "variable",
                    name: (*n).into(),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut atol_of = club_algebraic_atol(&model, "club.");
        atol_of.extend(BALL_SLOTS.iter().map(|&n| (n.to_string(), BALL_ATOL)));
        Ok(Self {
            model,
            atol_of,
            linear_solver: LinearSolverChoice::Auto,
            vars,
            plan: std::sync::OnceLock::new(),
        })
    }

    /// The compiled model.
    pub fn compiled(&self) -> &CompiledModel {
        &self.model
    }

    /// Sets the linear solver of the integrator's Newton iteration for the strikes from now on
    /// (default [`LinearSolverChoice::Auto`]: KLU for the impact model's 45 unknowns and more).
    pub fn set_linear_solver(&mut self, choice: LinearSolverChoice) {
        self.linear_solver = choice;
    }

    /// Maps the swing's settable parameters and recorded columns onto this model by name.
    fn start_plan(
        &self,
        swing_model: &CompiledModel,
        names: &[String],
    ) -> Result<StartPlan, DriveError> {
        let params = swing_model
            .params()
            .iter()
            .filter(|(_, _, info)| info.settable)
            .filter_map(|(id, name, _)| self.model.param_id(name).map(|k| (id.index(), k)))
            .collect();
        let column: std::collections::HashMap<&str, usize> = names
            .iter()
            .enumerate()
            .map(|(j, n)| (n.as_str(), j))
            .collect();
        let golfer: std::collections::HashSet<&str> =
            swing_model.slots().iter().map(|(_, s)| s).collect();
        let mut slots = Vec::new();
        for (_, slot) in self.model.slots().iter() {
            match column.get(slot) {
                Some(&j) => slots.push((slot.to_string(), j)),
                // What the impact model adds to the golfer (the ball, the contact) starts from
                // its own start values; every unknown of the golfer must be in the recorded
                // swing, or the start would be the address.
                None if !golfer.contains(slot) => {}
                None => {
                    return Err(DriveError::Missing {
                        kind: "variable",
                        name: format!("{slot} (in the recorded swing)"),
                    })
                }
            }
        }
        Ok(StartPlan { params, slots })
    }

    /// A session of strikes with this model on one integrator, reused from strike to strike
    /// (`sim::Session`): what a drive uses for its candidates. The same results as
    /// [`strike`](Self::strike), to the bit.
    pub fn session(&self) -> ImpactSession<'_> {
        ImpactSession {
            impact: self,
            sim: Session::new(&self.model),
        }
    }

    /// Strikes a ball at rest whose centre is at `centre` (already [`GAP_M`] off the face)
    /// at time `tc`, the golfer and club starting from `state` (the swing's recorded row at
    /// `tc`, columns `names`) with the swing's parameters `swing_params` of `swing_model`
    /// (on an integrator of its own; [`ImpactSession::strike`] reuses one).
    pub fn strike(
        &self,
        swing: (&CompiledModel, &[f64]),
        state: (&[String], &[f64]),
        tc: f64,
        centre: V3,
    ) -> Result<Strike, DriveError> {
        self.session().strike(swing, state, tc, centre)
    }

    /// [`strike`](Self::strike), also recording every variable every `dt` from the placement
    /// to the release (and before and after each event): the contact's history, for checks.
    pub fn strike_recorded(
        &self,
        swing: (&CompiledModel, &[f64]),
        state: (&[String], &[f64]),
        tc: f64,
        centre: V3,
        dt: f64,
    ) -> Result<(Strike, SimResult), DriveError> {
        self.session().strike_recorded(swing, state, tc, centre, dt)
    }
}

/// Strikes of one [`ImpactModel`] on one integrator ([`ImpactModel::session`]).
#[derive(Debug)]
pub struct ImpactSession<'a> {
    impact: &'a ImpactModel,
    sim: Session<'a>,
}

impl ImpactSession<'_> {
    /// [`ImpactModel::strike`] on the session's integrator.
    pub fn strike(
        &mut self,
        swing: (&CompiledModel, &[f64]),
        state: (&[String], &[f64]),
        tc: f64,
        centre: V3,
    ) -> Result<Strike, DriveError> {
        let n = FORCE_SAMPLES as f64;
        let times = (1..=FORCE_SAMPLES)
            .map(|k| {
                if k == FORCE_SAMPLES {
                    tc + DURATION_S
                } else {
                    tc + DURATION_S * k as f64 / n
                }
            })
            .collect();
        let output = OutputTimes::Times(times);
        let vars = VarSelection::Ids(self.impact.vars.clone());
        let (strike, _) = self.run(swing, state, (tc, centre), output, vars)?;
        Ok(strike)
    }

    /// [`ImpactModel::strike_recorded`] on the session's integrator.
    pub fn strike_recorded(
        &mut self,
        swing: (&CompiledModel, &[f64]),
        state: (&[String], &[f64]),
        tc: f64,
        centre: V3,
        dt: f64,
    ) -> Result<(Strike, SimResult), DriveError> {
        let output = OutputTimes::Interval(dt);
        self.run(swing, state, (tc, centre), output, VarSelection::All)
    }

    fn run(
        &mut self,
        (swing_model, swing_params): (&CompiledModel, &[f64]),
        (names, state): (&[String], &[f64]),
        (tc, centre): (f64, V3),
        output: OutputTimes,
        vars: VarSelection,
    ) -> Result<(Strike, SimResult), DriveError> {
        let impact = self.impact;
        let plan = match impact.plan.get() {
            Some(plan) => plan,
            None => {
                let plan = impact.start_plan(swing_model, names)?;
                impact.plan.get_or_init(|| plan)
            }
        };
        let mut set = impact.model.param_set();
        for &(j, k) in &plan.params {
            set.set(k, swing_params[j]).map_err(SwingError::from)?;
        }
        let p = set.values();
        let mut start: Vec<(String, f64)> = plan
            .slots
            .iter()
            .map(|(slot, j)| (slot.clone(), state[*j]))
            .collect();
        for (axis, c) in ["x", "y", "z"].iter().zip(centre) {
            start.push((format!("ball_joint.r_rel_{axis}"), c));
        }
        let opts = SimOptions {
            t_start: tc,
            t_end: tc + DURATION_S,
            rtol: RTOL,
            atol: ATOL,
            atol_of: impact.atol_of.clone(),
            initial_step: Some(INITIAL_STEP_S),
            linear_solver: impact.linear_solver,
            output,
            algebraic_error_test: false,
            vars,
            ..SimOptions::default()
        };
        let res = self
            .sim
            .simulate_from(&p, &start, &opts)
            .map_err(SwingError::from)?;
        let col = VARS.map(|n| res.column(n));
        let event = |name: &str| res.events.iter().find(|e| e.name == name).map(|e| e.t);
        let value = |row: &[f64], k: usize| col[k].map_or(f64::NAN, |j| row[j]);
        let (Some(touch_s), Some(release_s), Some(last)) =
            (event("touch"), event("release"), res.rows.last())
        else {
            let force_n = res.rows.last().map_or(f64::NAN, |r| value(r, 9));
            return Err(DriveError::NoRelease {
                impact_s: tc,
                touched: event("touch").is_some(),
                force_n,
            });
        };
        let v = |k: usize| value(last, k);
        if v(9) != 0.0 {
            return Err(DriveError::BadInput {
                what: format!(
                    "the contact force is {} N after the release at {release_s} s",
                    v(9)
                ),
            });
        }
        let strike = Strike {
            position: [v(0), v(1), v(2)],
            velocity: [v(3), v(4), v(5)],
            spin: [v(6), v(7), v(8)],
            steps: res.stats.steps,
            touch_s,
            release_s,
            peak_force_n: res.rows.iter().map(|r| value(r, 9)).fold(0.0, f64::max),
        };
        Ok((strike, res))
    }
}
