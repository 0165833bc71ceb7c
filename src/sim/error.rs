//! Simulation failures.

use std::fmt;

use thiserror::Error;

use fairway_solver::SolverError;

use super::adapter::Evaluation;
use super::options::OptionsError;
use super::record::RecordError;
use crate::model::Location;
use crate::reduce::{Culprit, NamedEq, NamedValue};

/// How a switch was seen to chatter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Chatter {
    /// It switched `count` times within `window` s.
    Switches {
        /// The switches counted.
        count: usize,
        /// The time they took, s.
        window: f64,
    },
    /// It fired `count` times in a row without changing anything (its actions set values that
    /// were set already): each time its condition was re-armed by round-off, not by the motion.
    Idle {
        /// The firings counted.
        count: usize,
    },
    /// Its comparison stays exactly on the switch (both sides equal, so round-off alone would
    /// decide it) right after an event.
    OnSwitch,
}

impl Chatter {
    fn describe(&self) -> String {
        match self {
            Chatter::Switches { count, window } => format!(
                "it switched {count} times within {window:e} s, faster than the integrator can \
                 follow (a sliding mode, or a condition that round-off keeps re-arming)"
            ),
            Chatter::Idle { count } => format!(
                "it fired {count} times in a row without changing anything (its actions set \
                 values that were set already), each time re-armed by round-off"
            ),
            Chatter::OnSwitch => "after the event its comparison stays exactly on the switch \
                                  (both sides equal), so round-off alone would decide it"
                .into(),
        }
    }
}

/// A simulation could not run to its end.
#[derive(Debug, Error)]
pub enum SimError {
    /// The integrator failed (the error carries the time and counts).
    #[error("integration of `{model}` failed: {source}")]
    Solver {
        /// Model name.
        model: String,
        /// The integrator's error.
        #[source]
        source: SolverError,
    },
    /// Bad settings (negative tolerance, stop before start, wrong parameter count...).
    #[error(transparent)]
    Options(#[from] OptionsError),
    /// CVODE was asked for a model that is not an explicit ODE.
    #[error("model `{0}` is a DAE (it keeps algebraic unknowns or implicit derivatives); use --solver ida or auto")]
    NotAnOde(String),
    /// An event accumulates: its firings come ever faster towards a finite time (Zeno
    /// behaviour), past which the model cannot be integrated.
    #[error(
        "event `{event}` of `{model}` accumulates (Zeno behaviour): {count} firings in a row, each \
         sooner than the last, the last {interval:e} s apart at t = {t} s; the model has no \
         continuation past this point -- end the simulation before it, or add an event that \
         stops it (e.g. when the bounce speed falls below a threshold)"
    )]
    Zeno {
        /// Model name.
        model: String,
        /// The event.
        event: String,
        /// When it was detected, s.
        t: f64,
        /// Consecutive shrinking firings.
        count: usize,
        /// The last interval between firings, s.
        interval: f64,
    },
    /// An evaluation produced NaN or infinity where the integrator could not step around it
    /// (it retries smaller steps first): the equation where the value arose, in the user's
    /// names, with the values of what it uses.
    #[error(
        "integration of `{model}` failed: the {what} is not finite at t = {t} s{}",
        Explained(.culprit.as_deref(), .variables)
    )]
    NonFinite {
        /// Model name.
        model: String,
        /// Which evaluation.
        what: Evaluation,
        /// Time of the failing evaluation, s.
        t: f64,
        /// The equation (block) where the non-finite value arose, when one is found.
        culprit: Option<Box<Culprit>>,
        /// Otherwise: the variables that are not finite there.
        variables: Vec<NamedValue>,
        /// The integrator's own report (its array and index; the message above replaces it).
        solver: Box<SolverError>,
    },
    /// IDA's consistent initialisation failed: the equations it could not satisfy.
    #[error(
        "consistent initial values of `{model}` could not be found at t = {t} s: the Newton \
         iteration for the algebraic unknowns and the derivatives failed; the equations least \
         satisfied by the last values tried (residual = lhs - rhs, largest first):{}{}",
        Residuals(.residuals),
        if .unknowns.is_empty() { String::new() } else {
            format!("\n  algebraic unknowns tried: {}", list(.unknowns)) }
    )]
    InitialConditions {
        /// Model name.
        model: String,
        /// Time, s.
        t: f64,
        /// Every equation's residual at the last point tried, largest magnitude first.
        residuals: Vec<(NamedEq, f64)>,
        /// The algebraic unknowns at that point.
        unknowns: Vec<NamedValue>,
        /// The integrator's own report (the message above replaces it).
        solver: Box<SolverError>,
    },
    /// The integrator used its step budget between two outputs.
    #[error(
        "integration of `{model}` failed: {steps} internal steps taken without reaching the \
         next output time (stopped at t = {t} s); raise the step budget (`--max-steps` on the command \
         line, `max_num_steps` in the model file's [simulation]; now {max_steps}), or look for \
         stiffness, chattering events or a singularity near t{}",
        .near.as_ref().map(|e| format!("; the model leaves its domain there: {e}")).unwrap_or_default()
    )]
    TooMuchWork {
        /// Model name.
        model: String,
        /// Time reached, s.
        t: f64,
        /// Steps taken.
        steps: i64,
        /// The budget in force.
        max_steps: i64,
        /// A non-finite evaluation the integrator was stepping towards, when there was one
        /// close by: the likely reason it could not get on.
        near: Option<Box<SimError>>,
    },
    /// A parameter value is not finite: its expression and the operation that failed.
    #[error("parameter value not finite: {culprit}")]
    Parameter {
        /// The parameter's value as written, with the failed operation.
        culprit: Box<Culprit>,
    },
    /// An event or a condition switches back and forth faster than the integrator can follow
    /// (see `sim::watch::ChatterWatch`): a sliding mode of an `if`, or an event that its own
    /// actions, or round-off, keep re-arming.
    #[error(
        "{}{what} of `{model}` chatters at t = {t} s: {} -- give the switch a state of its \
         own (a Boolean discrete variable set by events, so that it switches once), or make the \
         condition robust to round-off",
        loc.as_ref().map(|l| format!("{l}: ")).unwrap_or_default(),
        how.describe()
    )]
    Chattering {
        /// Model name.
        model: String,
        /// The event (`event `name` (when `...`)`) or condition (`condition `x < 0` in
        /// equation ...`).
        what: String,
        /// Where it is written, when known.
        loc: Option<Location>,
        /// When it was detected, s.
        t: f64,
        /// What was seen.
        how: Chatter,
    },
    /// The event iteration at one instant did not settle: assignments keep making conditions
    /// true.
    #[error(
        "the events of `{model}` keep firing each other at t = {t} s: after {iterations} \
         iterations of the event iteration, these still fire: {}; their assignments form a \
         cycle (each makes another's condition true)",
        events.iter().map(|e| format!("`{e}`")).collect::<Vec<_>>().join(", ")
    )]
    EventIteration {
        /// Model name.
        model: String,
        /// The instant, s.
        t: f64,
        /// Iterations done.
        iterations: usize,
        /// The conditions of the events that still fire.
        events: Vec<String>,
    },
    /// More events than the event log may hold.
    #[error(
        "`{model}` had more than {limit} events by t = {t} s; the event log is bounded -- \
         shorten the simulation"
    )]
    EventBudget {
        /// Model name.
        model: String,
        /// The bound.
        limit: usize,
        /// When it was reached, s.
        t: f64,
    },
    /// A start value is not finite.
    #[error("start value of `{name}` is not finite ({value}){}", Explained(.culprit.as_deref(), &[]))]
    BadStart {
        /// The unknown.
        name: String,
        /// Its value.
        value: f64,
        /// The start value as written, with the failed operation, when found.
        culprit: Option<Box<Culprit>>,
    },
    /// The results could not be written.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// Events pushed the recorded rows past [`SimOptions::max_rows`](super::SimOptions::max_rows)
    /// (the output times alone were within it).
    #[error(
        "the output reached its limit of {limit} rows at t = {t} s (events add two rows each); \
         raise the limit, or look for an event that fires far more often than expected"
    )]
    RowLimit {
        /// The limit.
        limit: u64,
        /// When it was reached, s.
        t: f64,
    },
    /// A recorded variable became NaN or infinite (and
    /// [`SimOptions::allow_nonfinite`](super::SimOptions::allow_nonfinite) is off).
    #[error(
        "recorded variable `{name}` is {value} at t = {t} s (a result that is not a number); \
         allow it with --allow-nonfinite to see the trajectory up to there{}",
        Explained(.culprit.as_deref(), &[])
    )]
    NonFiniteOutput {
        /// The variable.
        name: String,
        /// Its value (NaN or ±inf).
        value: f64,
        /// When, s.
        t: f64,
        /// The equation (block) where the non-finite value arose, when one is found.
        culprit: Option<Box<Culprit>>,
    },
}

impl fmt::Display for Evaluation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Residual => "residual",
            Self::Rhs => "right-hand side",
            Self::Jacobian => "Jacobian",
            Self::Roots => "event condition",
        })
    }
}

fn list(v: &[NamedValue]) -> String {
    v.iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

/// `: <culprit>` on the following lines, or the non-finite variables.
struct Explained<'a>(Option<&'a Culprit>, &'a [NamedValue]);

impl fmt::Display for Explained<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self(Some(c), _) => write!(f, ":\n  {c}"),
            Self(None, v) if !v.is_empty() => write!(f, "; not finite: {}", list(v)),
            Self(None, _) => Ok(()),
        }
    }
}

/// The few equations furthest from being satisfied, one per line.
struct Residuals<'a>(&'a [(NamedEq, f64)]);

/// How many unsatisfied equations an initialisation error lists.
const LISTED_RESIDUALS: usize = 5;

impl fmt::Display for Residuals<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (eq, r) in self.0.iter().take(LISTED_RESIDUALS) {
            write!(f, "\n    {}: {} (residual {r:.4e})", eq.loc, eq.describe)?;
        }
        if self.0.len() > LISTED_RESIDUALS {
            write!(f, "\n    ... {} more", self.0.len() - LISTED_RESIDUALS)?;
        }
        Ok(())
    }
}
