//! The golfer's swing: `models/golf/golfer.toml` (the 6-DOF golfer of McNally & McPhee 2018)
//! with a club from `models/golf/club_rigid.toml` (or any club file with the same interface),
//! driven by the generator timings of a swing file (`models/golf/swings/table1.toml`).
//!
//! [`SwingModel::new`] compiles the golfer once; [`SwingModel::simulate`] writes a swing's
//! timings into the parameter vector (a `sim::ParamSet`) and integrates from
//! address. Files: [`file`](mod@file) (swing files and the derived timings), [`metrics`] (top of the
//! backswing, tempo, lowest point, energy balance, shaft deflection).

pub mod file;
pub mod metrics;

use std::path::{Path, PathBuf};

use thiserror::Error;

pub use file::{
    Bounded, JointTiming, OrderViolation, SwingFile, SwingFileError, SwingTimings, Switching,
    VARIABLE_NAMES,
};
pub use metrics::{analyse, Deflection, MetricsError, ShaftMetrics, SwingMetrics, SwingSeries};

use crate::eval::{default_backend, Backend};
use crate::flatten::Redeclare;
use crate::model::Location;
use crate::pipeline::{builtin_loader, compile_file_with, CompileOptions};
use crate::sim::{
    simulate, simulate_into, CompiledModel, FlatVarId, LinearSolverChoice, OutputTimes, ParamSet,
    ParamSetError, RecordError, RunSummary, SimError, SimOptions, SimResult, Sink, VarSelection,
};

/// Path under which the golfer model is built in (`pipeline::GOLFER`).
pub const GOLFER_MODEL: &str = crate::pipeline::GOLFER.path;
/// Path under which the rigid club is built in (`pipeline::CLUB_RIGID`).
pub const CLUB_RIGID: &str = crate::pipeline::CLUB_RIGID.path;
/// Path under which the flexible club is built in (`pipeline::CLUB_FLEXIBLE`).
pub const CLUB_FLEXIBLE: &str = crate::pipeline::CLUB_FLEXIBLE.path;
/// The built-in swing file: McNally & McPhee (2018), Table 1.
pub const TABLE1: &str = include_str!("../../models/golf/swings/table1.toml");
/// Name of [`TABLE1`] in error messages.
pub const TABLE1_PATH: &str = "<built-in>/models/golf/swings/table1.toml";

/// Integrator tolerances of a swing: rtol 1e-8, atol 1e-10 (rad, m, J). The energy balance is
/// checked against these; at 1e-6 the balance error is ~1e-5, still far below any physical
/// effect, but tighter tolerances cost only about a second per swing.
const RTOL: f64 = 1e-8;
/// See [`RTOL`].
const ATOL: f64 = 1e-10;
/// Absolute tolerance of the club's own algebraic unknowns (a flexible shaft's torn joint
/// accelerations and frame torques; a rigid club has none, so its swing is untouched). They are
/// out of IDA's error test (`algebraic_error_test = false`), so this tolerance only scales the
/// convergence tests of IDA's Newton iterations, including the consistent initialisation at
/// every generator switch. With the 1e-10 of every other unknown there, that initialisation
/// fails on the flexible club for some shaft parameters (an undamped shaft, a stiffer tip) with
/// residuals of 1e-14: the light links' torsion makes the
/// shaft's accelerations large and ill-conditioned (docs/golf-model.md, "The flexible club"),
/// and a Newton correction of 1e-12 on an unknown near zero is 0.01 in IDA's weighted norm,
/// above its 0.0033 convergence limit.
pub const CLUB_ALGEBRAIC_ATOL: f64 = 1e-6;

/// Why a swing could not be simulated.
#[derive(Debug, Error)]
pub enum SwingError {
    /// The golfer or club file did not compile.
    #[error(transparent)]
    Compile(#[from] crate::pipeline::Error),
    /// A club file that defines no club component.
    #[error("club file {}: {what}", path.display())]
    Club {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        what: String,
    },
    /// The golfer model lacks a parameter or variable this code drives or reads.
    #[error("golfer model has no {kind} `{name}` (the swing code needs it)")]
    Missing {
        /// `parameter` or `variable`.
        kind: &'static str,
        /// Its flat name.
        name: String,
    },
    /// A bad swing file.
    #[error(transparent)]
    File(#[from] SwingFileError),
    /// A timing or override parameter could not be set.
    #[error(transparent)]
    Parameter(#[from] ParamSetError),
    /// The golfer model refuses a value the swing file gives it: the parameter is `final` there
    /// (derived from others), so the swing file cannot drive that golfer.
    #[error("the swing file gives the golfer's `{name}`, which it cannot take: {source}")]
    Timing {
        /// The golfer parameter the swing file sets.
        name: String,
        /// Why the golfer refuses it.
        source: ParamSetError,
    },
    /// The integrator failed.
    #[error("swing simulation: {0}")]
    Simulate(#[from] SimError),
    /// The swing has no top or lowest point.
    #[error(transparent)]
    Metrics(#[from] MetricsError),
    /// A meaningless request (stop time, output spacing).
    #[error("bad swing input: {what}")]
    BadInput {
        /// What is wrong.
        what: String,
    },
}

/// Joint names of the golfer model, proximal to distal (the `j_*` revolutes and the `drive_*`
/// joint drives of models/golf/golfer.toml, each with its `back` and `down` generators and its
/// `passive` torque).
pub const JOINTS: [&str; 6] = ["pelvis", "torso", "sh_h", "sh_v", "arm", "wrist"];

/// The CSV columns of `fairway swing`: (header, flat variable name).
pub fn csv_columns() -> Vec<(String, String)> {
    let mut c = Vec::new();
    for j in JOINTS {
        c.push((format!("q_{j}"), format!("j_{j}.q")));
    }
    for j in JOINTS {
        c.push((format!("qd_{j}"), format!("j_{j}.qd")));
    }
    for j in JOINTS {
        for phase in ["back", "down"] {
            c.push((format!("tau_{j}_{phase}"), format!("drive_{j}.{phase}.tau")));
        }
    }
    for j in JOINTS {
        c.push((format!("tau_passive_{j}"), format!("drive_{j}.passive.tau")));
    }
    for a in ["x", "y", "z"] {
        c.push((format!("grip_{a}"), format!("grip_pos.r_{a}")));
    }
    for a in ["alpha", "beta", "gamma"] {
        c.push((format!("grip_{a}"), format!("grip_euler.{a}")));
    }
    for a in ["x", "y", "z"] {
        c.push((format!("head_{a}"), format!("head_pos.r_{a}")));
    }
    for a in ["x", "y", "z"] {
        c.push((format!("head_v{a}"), format!("head_vel.v_{a}")));
    }
    c.push(("head_speed".into(), "head_vel.speed".into()));
    // Row 1 of the world-to-face rotation is the face frame's x axis, the face normal.
    for (a, j) in [("x", 1), ("y", 2), ("z", 3)] {
        c.push((format!("face_n{a}"), format!("face_rot.R_1{j}")));
    }
    c.push(("x_factor".into(), "x_factor".into()));
    c.push(("work_joints".into(), "W_joints".into()));
    c.push(("energy".into(), "E_mech".into()));
    c.push(("work_loss".into(), "W_loss".into()));
    // The shaft's deflection at the tip (the club interface; zero for a rigid club).
    for v in ["u_lead", "u_toe", "twist"] {
        c.push((v.into(), format!("club.{v}")));
    }
    c
}

/// [`CLUB_ALGEBRAIC_ATOL`] for every algebraic unknown of `model` whose name starts with
/// `prefix` (the club instance, `"club."` in the golfer), as [`SimOptions::atol_of`] entries.
/// Also what a model with a clamped flexible club needs to start (tests/club_flexible.rs).
pub fn club_algebraic_atol(model: &CompiledModel, prefix: &str) -> Vec<(String, f64)> {
    let n_states = model.n_states();
    model
        .slots()
        .iter()
        .filter(|(id, name)| id.index() >= n_states && name.starts_with(prefix))
        .map(|(_, name)| (name.to_string(), CLUB_ALGEBRAIC_ATOL))
        .collect()
}

/// The golfer variables the metrics are computed from, in the order of [`metrics_of`].
const METRIC_VARS: [&str; 10] = [
    "j_pelvis.q",
    "j_torso.q",
    "head_pos.r_z",
    "head_vel.speed",
    "W_joints",
    "E_mech",
    "W_loss",
    "club.u_lead",
    "club.u_toe",
    "club.twist",
];

/// The metrics of a swing from the recorded [`METRIC_VARS`] at times `t`.
fn metrics_of(
    t: &[f64],
    v: &[Vec<f64>; METRIC_VARS.len()],
    timings: &SwingTimings,
) -> Result<SwingMetrics, MetricsError> {
    let [qp, qt, z, speed, w, e, loss, lead, toe, twist] = v;
    analyse(&SwingSeries {
        t,
        q_pelvis: qp,
        q_torso: qt,
        head_z: z,
        head_speed: speed,
        work: w,
        energy: e,
        loss,
        deflection: [lead, toe, twist],
        downswing_start_s: timings.downswing_start(),
    })
}

/// A simulated swing: the trajectory and its summary.
#[derive(Clone, Debug)]
pub struct Swing {
    /// Every recorded variable of the golfer model.
    pub result: SimResult,
    /// The summary.
    pub metrics: SwingMetrics,
    /// The timings that drove it.
    pub timings: SwingTimings,
}

impl Swing {
    /// The recorded series of a flat variable.
    pub fn series(&self, name: &str) -> Option<Vec<f64>> {
        self.result.series(name)
    }
}

/// Compile options that put the club of the club file `club` (its `model`, or its only
/// component) in place of the golfer's `club` instance; the default options without one. The
/// club file is read here only for its root type; the pipeline adds its definitions after the
/// golfer file's, so they win over same-named ones. Shared by every model that embeds the
/// golfer (the swing, the drive's impact model).
pub fn club_options(
    loader: &crate::format::Loader,
    club: Option<&Path>,
) -> Result<CompileOptions, SwingError> {
    let mut opts = CompileOptions::default();
    if let Some(path) = club {
        let club_file = loader.load(path).map_err(crate::pipeline::Error::from)?;
        let root = club_file.root.as_ref().ok_or_else(|| SwingError::Club {
            path: path.to_path_buf(),
            what: "no `model` key and not exactly one component: which type is the club?".into(),
        })?;
        opts.extra_files.push(path.to_path_buf());
        opts.redeclare.push(Redeclare {
            path: "club".into(),
            type_name: root.value.clone(),
            loc: Location::builtin("--club"),
        });
    }
    Ok(opts)
}

/// The compiled golfer with its club. Compile once, swing many times; immutable and
/// `Send + Sync`.
#[derive(Clone, Debug)]
pub struct SwingModel {
    model: CompiledModel,
    tau_deact: f64,
    /// Absolute tolerances of the club's algebraic unknowns ([`CLUB_ALGEBRAIC_ATOL`]).
    atol_of: Vec<(String, f64)>,
    /// The Newton iteration's linear solver ([`set_linear_solver`](Self::set_linear_solver)).
    linear_solver: LinearSolverChoice,
}

impl SwingModel {
    /// The built-in golfer with the built-in rigid club.
    pub fn builtin() -> Result<Self, SwingError> {
        Self::new(None, None)
    }

    /// The built-in golfer with the built-in flexible club (models/golf/club_flexible.toml).
    pub fn builtin_flexible() -> Result<Self, SwingError> {
        Self::new(None, Some(Path::new(CLUB_FLEXIBLE)))
    }

    /// Compiles `golfer` (default: the built-in models/golf/golfer.toml) with the club of
    /// `club` (default: the golfer file's own `club`, the rigid club). A club file must define
    /// its club component as its `model` (or as its only component); it replaces the golfer's
    /// `club` instance and must have the club interface of models/golf/club_rigid.toml.
    /// The model is evaluated by the process default backend
    /// ([`default_backend`]).
    pub fn new(golfer: Option<&Path>, club: Option<&Path>) -> Result<Self, SwingError> {
        Self::with_backend(golfer, club, default_backend())
    }

    /// [`new`](Self::new), the model evaluated by `backend`.
    pub fn with_backend(
        golfer: Option<&Path>,
        club: Option<&Path>,
        backend: Backend,
    ) -> Result<Self, SwingError> {
        let loader = builtin_loader();
        let golfer_path = golfer.unwrap_or(Path::new(GOLFER_MODEL));
        let opts = CompileOptions {
            backend: Some(backend),
            ..club_options(&loader, club)?
        };
        let (_, model) = compile_file_with(&loader, golfer_path, &opts)?;
        let k = model
            .param_id("tau_deact")
            .ok_or_else(|| SwingError::Missing {
                kind: "parameter",
                name: "tau_deact".into(),
            })?;
        let tau_deact = model.default_parameters()[k.index()];
        let atol_of = club_algebraic_atol(&model, "club.");
        let this = Self {
            model,
            tau_deact,
            atol_of,
            linear_solver: LinearSolverChoice::Auto,
        };
        for (_, var) in csv_columns() {
            this.var(&var)?;
        }
        for var in METRIC_VARS {
            this.var(var)?;
        }
        Ok(this)
    }

    /// The compiled golfer model (parameter and variable names, structure report).
    pub fn compiled(&self) -> &CompiledModel {
        &self.model
    }

    /// Sets the linear solver of the integrator's Newton iteration for the swings from now on
    /// (default [`LinearSolverChoice::Auto`]: KLU for the golfer's 26 unknowns and more); the
    /// choice changes only the round-off of each Newton step.
    pub fn set_linear_solver(&mut self, choice: LinearSolverChoice) {
        self.linear_solver = choice;
    }

    /// The linear solver of the swings ([`set_linear_solver`](Self::set_linear_solver)).
    pub fn linear_solver(&self) -> LinearSolverChoice {
        self.linear_solver
    }

    /// The deactivation time constant of the golfer model, s (the paper's 40 ms), which
    /// separates the P and TS backswing and downswing generators.
    pub fn tau_deact(&self) -> f64 {
        self.tau_deact
    }

    fn var(&self, name: &str) -> Result<usize, SwingError> {
        self.model
            .var_id(name)
            .map(FlatVarId::index)
            .ok_or_else(|| SwingError::Missing {
                kind: "variable",
                name: name.into(),
            })
    }

    /// The golfer's defaults, to set overrides in for [`simulate`](Self::simulate).
    pub fn params(&self) -> ParamSet<'_> {
        self.model.param_set()
    }

    /// The parameters that give the golfer `timings`, plus `extra` (applied last).
    pub fn overrides(
        &self,
        timings: &SwingTimings,
        extra: &ParamSet,
    ) -> Result<ParamSet<'_>, SwingError> {
        let mut set = self.params();
        for (name, value) in timings.assignments() {
            let k = self
                .model
                .param_id(name)
                .ok_or_else(|| SwingError::Missing {
                    kind: "parameter",
                    name: name.into(),
                })?;
            set.set(k, value).map_err(|source| SwingError::Timing {
                name: name.into(),
                source,
            })?;
        }
        set.apply(extra)?;
        Ok(set)
    }

    /// Simulates `swing` from address (t = 0) to `t_end` (s), recording every `dt` seconds
    /// (and at every generator switch), with extra parameter overrides `extra` (e.g. from
    /// `--set`; applied after the swing's timings).
    pub fn simulate(
        &self,
        swing: &SwingFile,
        t_end: f64,
        dt: f64,
        extra: &ParamSet,
    ) -> Result<Swing, SwingError> {
        let opts = SimOptions {
            atol_of: self.atol_of.clone(),
            linear_solver: self.linear_solver,
            ..Self::options(t_end, dt)?
        };
        let timings = swing.timings(self.tau_deact)?;
        let p = self.overrides(&timings, extra)?.values();
        let result = simulate(&self.model, &p, &opts)?;
        let mut series: [Vec<f64>; METRIC_VARS.len()] = Default::default();
        for (s, name) in series.iter_mut().zip(METRIC_VARS) {
            let j = self.var(name)?;
            *s = result.rows.iter().map(|r| r[j]).collect();
        }
        let metrics = metrics_of(&result.times, &series, &timings)?;
        Ok(Swing {
            result,
            metrics,
            timings,
        })
    }
}

impl SwingModel {
    /// The simulation settings of a swing to `t_end` recorded every `dt` (both s).
    fn options(t_end: f64, dt: f64) -> Result<SimOptions, SwingError> {
        if !(t_end.is_finite() && t_end > 0.0) {
            return Err(SwingError::BadInput {
                what: format!("stop time must be positive ({t_end} s)"),
            });
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SwingError::BadInput {
                what: format!("output spacing must be positive ({dt} s)"),
            });
        }
        Ok(SimOptions {
            t_end,
            rtol: RTOL,
            atol: ATOL,
            output: OutputTimes::Interval(dt),
            // The 12 algebraic unknowns are the torn joint accelerations, which follow from the
            // states; keeping them out of IDA's error test took the Table-1 swing from 12,194 to
            // 3,786 steps with the same clubhead speed (to 8 digits) and lowest-point time (2e-9 s).
            algebraic_error_test: false,
            ..SimOptions::default()
        })
    }

    /// How many rows a swing to `t_end` recorded every `dt` makes (without events), to refuse
    /// a huge request before it runs (see [`SimOptions::output_rows`]).
    pub fn output_rows(t_end: f64, dt: f64) -> Result<f64, SwingError> {
        Ok(Self::options(t_end, dt)?.output_rows())
    }

    /// Like [`simulate`](Self::simulate), but streams the variables `columns` into `sink` as
    /// the integration goes and keeps in memory only the ten series the metrics need, so memory
    /// does not grow with the number of variables. `max_rows` and `allow_nonfinite` are
    /// [`SimOptions::max_rows`] and [`SimOptions::allow_nonfinite`].
    pub fn simulate_into(
        &self,
        swing: &SwingFile,
        (t_end, dt): (f64, f64),
        extra: &ParamSet,
        columns: &[FlatVarId],
        (max_rows, allow_nonfinite): (u64, bool),
        sink: &mut dyn Sink,
    ) -> Result<SwingRun, SwingError> {
        let mut ids = Vec::with_capacity(METRIC_VARS.len() + columns.len());
        for name in METRIC_VARS {
            ids.push(self.model.var_id(name).ok_or_else(|| SwingError::Missing {
                kind: "variable",
                name: name.into(),
            })?);
        }
        ids.extend_from_slice(columns);
        let opts = SimOptions {
            vars: VarSelection::Ids(ids),
            max_rows,
            allow_nonfinite,
            atol_of: self.atol_of.clone(),
            linear_solver: self.linear_solver,
            ..Self::options(t_end, dt)?
        };
        let timings = swing.timings(self.tau_deact)?;
        let p = self.overrides(&timings, extra)?.values();
        let mut tee = MetricsTee {
            inner: sink,
            series: Default::default(),
            t: Vec::new(),
        };
        let run = simulate_into(&self.model, &p, &opts, &mut tee)?;
        let metrics = metrics_of(&tee.t, &tee.series, &timings)?;
        Ok(SwingRun {
            run,
            metrics,
            timings,
        })
    }
}

/// A swing streamed by [`SwingModel::simulate_into`]: what it did and its summary.
#[derive(Clone, Debug)]
pub struct SwingRun {
    /// The run (statistics, events, final values of every variable).
    pub run: RunSummary,
    /// The summary.
    pub metrics: SwingMetrics,
    /// The timings that drove it.
    pub timings: SwingTimings,
}

/// Keeps the metric series (the first [`METRIC_VARS`] columns) and passes the rest on.
struct MetricsTee<'s> {
    inner: &'s mut dyn Sink,
    series: [Vec<f64>; METRIC_VARS.len()],
    t: Vec<f64>,
}

impl Sink for MetricsTee<'_> {
    fn begin(&mut self, names: &[String]) -> Result<(), RecordError> {
        self.inner.begin(&names[self.series.len()..])
    }

    fn row(&mut self, t: f64, values: &[f64]) -> Result<(), RecordError> {
        let (metric, rest) = values.split_at(self.series.len());
        self.t.push(t);
        for (s, &v) in self.series.iter_mut().zip(metric) {
            s.push(v);
        }
        self.inner.row(t, rest)
    }

    fn event(&mut self, e: &crate::sim::EventRecord) -> Result<(), RecordError> {
        self.inner.event(e)
    }

    fn end(&mut self) -> Result<(), RecordError> {
        self.inner.end()
    }
}

/// The built-in Table-1 swing file.
pub fn table1() -> Result<SwingFile, SwingFileError> {
    SwingFile::parse(Path::new(TABLE1_PATH), TABLE1)
}
