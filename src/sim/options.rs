//! Simulation settings, and why a set of them (with a parameter vector) cannot run.

use std::sync::atomic::{AtomicU8, Ordering};

use thiserror::Error;

use super::linear_solver::LinearSolverChoice;
use crate::reduce::FlatVarId;

/// Which integrator runs the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolverChoice {
    /// CVODE BDF when the model reduced to an explicit ODE, IDA otherwise.
    Auto,
    /// IDA (variable-order BDF for DAEs), always applicable.
    Ida,
    /// CVODE with BDF (stiff problems); needs an explicit ODE.
    CvodeBdf,
    /// CVODE with Adams-Moulton (smooth non-stiff problems); needs an explicit ODE.
    CvodeAdams,
}

impl SolverChoice {
    /// Parses `auto`, `ida`, `cvode-bdf`, `cvode-adams`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "auto" => Some(Self::Auto),
            "ida" => Some(Self::Ida),
            "cvode-bdf" | "cvode" => Some(Self::CvodeBdf),
            "cvode-adams" => Some(Self::CvodeAdams),
            _ => None,
        }
    }

    /// The name as written in model files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Ida => "ida",
            Self::CvodeBdf => "cvode-bdf",
            Self::CvodeAdams => "cvode-adams",
        }
    }
}

/// When results are recorded (always also at the start, at every event and at the end).
#[derive(Clone, Debug, PartialEq)]
pub enum OutputTimes {
    /// Every `dt` from the start time.
    Interval(f64),
    /// These times (ascending, inside the interval).
    Times(Vec<f64>),
}

/// Which variables a simulation records (the columns of its result or output file). Every
/// variable is computed at each recorded time either way (the output tape evaluates them all in
/// one sweep); the selection decides what is kept or written.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum VarSelection {
    /// Every flat variable (the library's default, so results can be read by any name).
    #[default]
    All,
    /// The states and the variables declared `output = true` (the command line's default).
    StatesAndOutputs,
    /// The variables whose flat names match one of these glob patterns (`*` any run of
    /// characters, dots included; `?` one character; `[abc]` a class), in the model's order. A
    /// pattern that matches nothing is an error ([`OptionsError::NoMatch`]).
    Patterns(Vec<String>),
    /// These variables, in this order.
    Ids(Vec<FlatVarId>),
}

/// Default of [`SimOptions::max_rows`]: a million rows, about 20 MB of CSV per column (a CSV
/// number takes ~20 characters) and 8 MB per column in memory: far more than a plot needs, and
/// small enough that a mistyped `--interval 1e-9` is refused instead of filling the disk.
pub const DEFAULT_MAX_ROWS: u64 = 1_000_000;

/// When the integrator restarts at a switch of an event-guarded `if` (a held branch whose
/// condition crossed) that no event acts on. Events that `reinit` or `assign` always restart.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RestartPolicy {
    /// Only where the switch makes the residual jump at the run's resolution; a continuous
    /// switch (a kink: a torque that starts to rise, a contact force growing from zero) is
    /// integrated through (the measure is in `sim::continuity`, docs/model-format.md,
    /// "Restarts at switches"; its accuracy against restarting everywhere: docs/performance.md,
    /// "Restarts only at discontinuities").
    #[default]
    AtDiscontinuities = 0,
    /// At every switch the equations read, continuous or not (what Modelica tools do).
    EverySwitch = 1,
}

/// The policy [`SimOptions::default`] starts with (`--restarts` sets it for a whole command).
static PROCESS_RESTARTS: AtomicU8 = AtomicU8::new(RestartPolicy::AtDiscontinuities as u8);

impl RestartPolicy {
    /// Makes `self` the policy of every [`SimOptions::default`] made from now on in this
    /// process (the command line's `--restarts`, which reaches the golf models' runs too).
    pub fn set_process_default(self) {
        PROCESS_RESTARTS.store(self as u8, Ordering::Relaxed);
    }

    /// The policy [`set_process_default`](Self::set_process_default) chose, else
    /// [`AtDiscontinuities`](Self::AtDiscontinuities).
    pub fn process_default() -> Self {
        match PROCESS_RESTARTS.load(Ordering::Relaxed) {
            1 => Self::EverySwitch,
            _ => Self::AtDiscontinuities,
        }
    }
}

/// Settings of one simulation.
#[derive(Clone, Debug)]
pub struct SimOptions {
    /// Start time, s.
    pub t_start: f64,
    /// Stop time, s.
    pub t_end: f64,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance (for every unknown not in `atol_of`).
    pub atol: f64,
    /// Absolute tolerances of particular integrator unknowns, by name.
    pub atol_of: Vec<(String, f64)>,
    /// Integrator.
    pub solver: SolverChoice,
    /// Linear solver of the integrator's Newton iteration (`--linear-solver`; `auto` picks it
    /// from the Jacobian's size and structure, see [`linear_solver`](super::linear_solver)).
    pub linear_solver: LinearSolverChoice,
    /// Recorded times.
    pub output: OutputTimes,
    /// Largest step, s (None: the integrator decides).
    pub max_step: Option<f64>,
    /// Internal step budget between two outputs (`max_num_steps` in a model file,
    /// `--max-steps`), > 0.
    pub max_steps: i64,
    /// First step the integrator tries, s (None: the integrator estimates it from the
    /// tolerances and the initial derivative, which is right unless the model changes abruptly
    /// right after the start).
    pub initial_step: Option<f64>,
    /// Whether IDA's local error test includes the algebraic unknowns (SUNDIALS' default). In an
    /// index-1 model they follow from the states, so their error is controlled through them;
    /// excluding them (`false`, IDASetSuppressAlg) saves many steps when they are torn
    /// accelerations or constraint forces that vary fast (the golfer: 3.2x fewer steps, same
    /// results to 1e-8). No effect on CVODE.
    pub algebraic_error_test: bool,
    /// When the integrator restarts at a switch of an event-guarded `if` that no event acts on
    /// (see [`RestartPolicy`]).
    pub restarts: RestartPolicy,
    /// The recorded variables.
    pub vars: VarSelection,
    /// Most rows a simulation may record (the start, each output time, two per event): a run
    /// whose output times alone exceed it is refused before it starts
    /// ([`OptionsError::TooManyRows`]), one whose events push it past stops
    /// ([`SimError::RowLimit`](super::SimError::RowLimit)).
    pub max_rows: u64,
    /// Whether a NaN or infinite value in a recorded variable is accepted (`false`: the run
    /// stops with [`SimError::NonFiniteOutput`](super::SimError::NonFiniteOutput) naming it).
    pub allow_nonfinite: bool,
}

impl Default for SimOptions {
    /// 1 s with rtol 1e-6 / atol 1e-8 (about six significant digits, the usual engineering
    /// default of Modelica tools and SUNDIALS examples), 500 output intervals, automatic solver.
    fn default() -> Self {
        Self {
            t_start: 0.0,
            t_end: 1.0,
            rtol: 1e-6,
            atol: 1e-8,
            atol_of: Vec::new(),
            solver: SolverChoice::Auto,
            linear_solver: LinearSolverChoice::Auto,
            output: OutputTimes::Interval(1.0 / 500.0),
            max_step: None,
            max_steps: 100_000,
            initial_step: None,
            algebraic_error_test: true,
            restarts: RestartPolicy::process_default(),
            vars: VarSelection::All,
            max_rows: DEFAULT_MAX_ROWS,
            allow_nonfinite: false,
        }
    }
}

impl SimOptions {
    /// How many rows the output times alone make (the start, each output time strictly inside
    /// the span, and the stop time), without events: exact, or one over when an interval ends
    /// on the stop time. A float, so that a span of 1e300 s at 1 ms gives a number to refuse
    /// rather than an overflow.
    pub fn output_rows(&self) -> f64 {
        let inside = match &self.output {
            OutputTimes::Interval(dt) => ((self.t_end - self.t_start) / dt).floor().max(0.0),
            OutputTimes::Times(ts) => ts
                .iter()
                .filter(|&&t| t > self.t_start && t < self.t_end)
                .count() as f64,
        };
        inside + 2.0
    }
}

/// Output times strictly after the start, up to and including the stop time, generated as the
/// run goes (a fine interval over a long span never becomes a vector of times). For
/// [`OutputTimes::Interval`] the `k`-th time is `t_start + k dt`, computed afresh each time
/// (no drift from summing); values at or past the stop time give way to the stop time itself.
#[derive(Clone, Debug)]
pub struct OutputSchedule {
    kind: ScheduleKind,
    t_end: f64,
    done: bool,
}

#[derive(Clone, Debug)]
enum ScheduleKind {
    /// `t_start + k dt` for `k = 1..=n`, `n = floor((t_end - t_start) / dt)`.
    Interval {
        t_start: f64,
        dt: f64,
        k: f64,
        n: f64,
    },
    /// Given times inside the span, ascending, without repeats.
    Times { ts: Vec<f64>, next: usize },
}

impl OutputSchedule {
    /// The schedule of `o` (checked settings: a positive interval, ascending times).
    pub fn new(o: &SimOptions) -> Self {
        let kind = match &o.output {
            OutputTimes::Interval(dt) => ScheduleKind::Interval {
                t_start: o.t_start,
                dt: *dt,
                k: 1.0,
                n: ((o.t_end - o.t_start) / dt).floor(),
            },
            OutputTimes::Times(ts) => {
                let mut ts: Vec<f64> = ts
                    .iter()
                    .copied()
                    .filter(|&t| t > o.t_start && t < o.t_end)
                    .collect();
                ts.dedup();
                ScheduleKind::Times { ts, next: 0 }
            }
        };
        Self {
            kind,
            t_end: o.t_end,
            done: false,
        }
    }

    /// The next output time, or `None` after the stop time was passed.
    pub fn current(&self) -> Option<f64> {
        if self.done {
            return None;
        }
        let t = match &self.kind {
            ScheduleKind::Interval { t_start, dt, k, n } if k <= n => t_start + k * dt,
            ScheduleKind::Interval { .. } => self.t_end,
            ScheduleKind::Times { ts, next } => ts.get(*next).copied().unwrap_or(self.t_end),
        };
        Some(if t < self.t_end { t } else { self.t_end })
    }

    /// Moves past the current output time (and past later ones equal to it: far from zero a
    /// tiny interval can round several `t_start + k dt` to one number).
    pub fn advance(&mut self) {
        let Some(now) = self.current() else { return };
        if now == self.t_end {
            self.done = true;
            return;
        }
        while self.current() == Some(now) {
            match &mut self.kind {
                ScheduleKind::Interval { k, .. } => *k += 1.0,
                ScheduleKind::Times { next, .. } => *next += 1,
            }
        }
    }

    /// Moves past every output time at or before `t`.
    pub fn skip_through(&mut self, t: f64) {
        if let ScheduleKind::Interval { t_start, dt, k, n } = &mut self.kind {
            // Jump close (an event late in a long span), then step exactly.
            let jump = (((t - *t_start) / *dt).floor() - 1.0).min(*n + 1.0);
            if jump > *k {
                *k = jump;
            }
        }
        while self.current().is_some_and(|c| c <= t) {
            self.advance();
        }
    }
}

/// Settings or inputs a simulation refuses before it starts.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum OptionsError {
    /// `max_step` or `initial_step` not positive and finite.
    #[error("{what} must be positive and finite ({value} s)")]
    StepSize {
        /// `max_step` or `initial_step`.
        what: &'static str,
        /// The value given, s.
        value: f64,
    },
    /// A step budget that is not positive.
    #[error("max_num_steps must be at least 1 ({0})")]
    StepBudget(i64),
    /// The parameter vector does not fit the model.
    #[error("{given} parameter values for {expected} parameters")]
    ParameterCount {
        /// Values passed.
        given: usize,
        /// Parameters of the model.
        expected: usize,
    },
    /// A parameter value is NaN or infinite.
    #[error("parameter `{name}` is not finite ({value})")]
    ParameterNotFinite {
        /// The parameter.
        name: String,
        /// Its value.
        value: f64,
    },
    /// The interval is empty, reversed or not finite.
    #[error("the stop time ({t_end}) must be after the start time ({t_start})")]
    TimeSpan {
        /// Start time, s.
        t_start: f64,
        /// Stop time, s.
        t_end: f64,
    },
    /// A scalar tolerance is not positive and finite.
    #[error("tolerances must be positive (rtol {rtol}, atol {atol})")]
    Tolerances {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
    /// `OutputTimes::Interval` with a spacing that is not positive and finite.
    #[error("output interval must be positive ({dt})")]
    OutputInterval {
        /// The spacing, s.
        dt: f64,
    },
    /// `OutputTimes::Times` not finite or not ascending.
    #[error("output times must be finite and ascending")]
    OutputTimes,
    /// A per-unknown absolute tolerance for a name that is not an integrator unknown.
    #[error(
        "absolute tolerance given for `{name}`, which is not an integrator unknown of `{model}` (unknowns: {})",
        .unknowns.join(", ")
    )]
    UnknownAtol {
        /// The name given.
        name: String,
        /// Model name.
        model: String,
        /// The integrator unknowns.
        unknowns: Vec<String>,
    },
    /// A start value given for a name that is not an integrator unknown.
    #[error(
        "start value given for `{name}`, which is not an integrator unknown of `{model}` ({n} unknowns, e.g. {})",
        .examples.join(", ")
    )]
    UnknownStart {
        /// The name given.
        name: String,
        /// Model name.
        model: String,
        /// How many unknowns the model has.
        n: usize,
        /// The first few unknowns.
        examples: Vec<String>,
    },
    /// A start value that is not finite.
    #[error("start value of `{name}` is not finite ({value})")]
    BadStart {
        /// The unknown.
        name: String,
        /// The value.
        value: f64,
    },
    /// The output times would make more rows than [`SimOptions::max_rows`].
    #[error(
        "the output would have about {rows:.3e} rows, more than the limit of {limit}; use a \
         coarser output interval or a shorter span, or raise the limit"
    )]
    TooManyRows {
        /// Rows the output times make.
        rows: f64,
        /// The limit.
        limit: u64,
    },
    /// A `--vars` pattern that matches no variable.
    #[error("no variable of `{model}` matches `{pattern}`{}", hint(.similar))]
    NoMatch {
        /// The pattern.
        pattern: String,
        /// Model name.
        model: String,
        /// A few variable names, to show what names look like.
        similar: Vec<String>,
    },
    /// A malformed glob pattern.
    #[error("bad variable pattern `{pattern}`: {message}")]
    BadPattern {
        /// The pattern.
        pattern: String,
        /// What is wrong.
        message: String,
    },
    /// A per-unknown absolute tolerance that is not positive and finite.
    #[error("absolute tolerance of `{name}` must be positive ({atol})")]
    BadAtol {
        /// The unknown.
        name: String,
        /// The tolerance given.
        atol: f64,
    },
}

/// ` (variables include a, b, c)` or nothing.
fn hint(names: &[String]) -> String {
    if names.is_empty() {
        String::new()
    } else {
        format!(" (variables include {})", names.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The times the schedule yields (the old eager implementation built this vector).
    fn collect(o: &SimOptions) -> Vec<f64> {
        let mut s = OutputSchedule::new(o);
        let mut v = Vec::new();
        while let Some(t) = s.current() {
            v.push(t);
            s.advance();
        }
        v
    }

    /// The pre-streaming output times: every interval (or the given times) inside the span,
    /// then the stop time, without repeats.
    fn eager(o: &SimOptions) -> Vec<f64> {
        let mut ts: Vec<f64> = match &o.output {
            OutputTimes::Interval(dt) => {
                let n = ((o.t_end - o.t_start) / dt).floor() as usize;
                (1..=n).map(|k| o.t_start + k as f64 * dt).collect()
            }
            OutputTimes::Times(ts) => ts.clone(),
        };
        ts.retain(|&t| t > o.t_start && t < o.t_end);
        ts.push(o.t_end);
        ts.dedup();
        ts
    }

    #[test]
    fn lazy_times_equal_the_eager_ones() {
        for (t_start, t_end, output) in [
            (0.0, 1.0, OutputTimes::Interval(0.1)),
            (0.0, 3.0, OutputTimes::Interval(0.01)),
            (-1.0, 2.5, OutputTimes::Interval(0.3)),
            (0.0, 1.0, OutputTimes::Interval(2.0)),
            (
                0.0,
                1.0,
                OutputTimes::Times(vec![-1.0, 0.0, 0.2, 0.2, 0.5, 1.0, 3.0]),
            ),
            (0.0, 1.0, OutputTimes::Times(Vec::new())),
        ] {
            let o = SimOptions {
                t_start,
                t_end,
                output,
                ..SimOptions::default()
            };
            assert_eq!(collect(&o), eager(&o), "{o:?}");
            // The count is exact or one over (an interval that divides the span lands on the
            // stop time, counted twice): an upper bound.
            let extra = o.output_rows() - (eager(&o).len() as f64 + 1.0);
            assert!(extra == 0.0 || extra == 1.0, "{o:?}: {extra}");
        }
    }

    #[test]
    fn skipping_lands_on_the_next_time_after_an_event() {
        let o = SimOptions {
            t_end: 1e6,
            output: OutputTimes::Interval(1.0),
            ..SimOptions::default()
        };
        let mut s = OutputSchedule::new(&o);
        s.skip_through(123_456.5);
        assert_eq!(s.current(), Some(123_457.0));
        s.skip_through(123_457.0);
        assert_eq!(s.current(), Some(123_458.0));
        s.skip_through(2e6);
        assert_eq!(s.current(), None);
    }

    #[test]
    fn a_span_of_1e300_is_counted_not_built() {
        let o = SimOptions {
            t_end: 1e300,
            output: OutputTimes::Interval(1e-3),
            ..SimOptions::default()
        };
        assert!(o.output_rows() > 1e302);
        let mut s = OutputSchedule::new(&o);
        assert_eq!(s.current(), Some(1e-3));
        s.advance();
        assert_eq!(s.current(), Some(2e-3));
    }
}
