//! Simulation failures.

use thiserror::Error;

use fairway_solver::SolverError;

use super::options::OptionsError;
use super::record::RecordError;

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
    /// A start value is not finite.
    #[error("start value of `{name}` is not finite ({value})")]
    BadStart {
        /// The unknown.
        name: String,
        /// Its value.
        value: f64,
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
         allow it with --allow-nonfinite to see the trajectory up to there"
    )]
    NonFiniteOutput {
        /// The variable.
        name: String,
        /// Its value (NaN or ±inf).
        value: f64,
        /// When, s.
        t: f64,
    },
}
