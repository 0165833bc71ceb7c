//! Simulation failures.

use thiserror::Error;

use fairway_solver::SolverError;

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
    #[error("{0}")]
    Options(String),
    /// CVODE was asked for a model that is not an explicit ODE.
    #[error("model `{0}` is a DAE (it keeps algebraic unknowns or implicit derivatives); use --solver ida or auto")]
    NotAnOde(String),
    /// A start value is not finite.
    #[error("start value of `{name}` is not finite ({value})")]
    BadStart {
        /// The unknown.
        name: String,
        /// Its value.
        value: f64,
    },
}
