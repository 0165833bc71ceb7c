//! Safe wrappers of SUNDIALS IDA (implicit DAEs) and CVODE (explicit ODEs).
//!
//! This is the only crate in Fairway with `unsafe` code and FFI. The engine implements
//! [`DaeSystem`] (or [`OdeSystem`]) for its compiled model and drives an [`Ida`] (or [`Cvode`]):
//!
//! ```
//! use fairway_solver::{CallbackError, Cvode, CvodeOptions, Mode, OdeSystem, StepOutcome};
//!
//! /// y' = -2 y.
//! struct Decay;
//! impl OdeSystem for Decay {
//!     fn len(&self) -> usize { 1 }
//!     fn rhs(&mut self, _t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), CallbackError> {
//!         ydot[0] = -2.0 * y[0];
//!         Ok(())
//!     }
//! }
//!
//! let mut cv = Cvode::new(Decay, 0.0, &[1.0], &CvodeOptions::default())?;
//! assert_eq!(cv.solve(1.0, Mode::Normal)?, StepOutcome::Reached { t: 1.0 });
//! assert!((cv.y()[0] - (-2.0f64).exp()).abs() < 1e-5);
//! # Ok::<(), fairway_solver::SolverError>(())
//! ```
//!
//! Design rules:
//! - Callbacks are panic-safe: a panic is caught at the FFI boundary, SUNDIALS is told to stop
//!   (`-1`), and the call returns [`SolverError::CallbackPanicked`].
//! - SUNDIALS' own error printing is silenced; its last message is part of the returned error.
//! - Inputs are validated in Rust first, so bad lengths or tolerances give
//!   [`SolverError::BadInput`] naming the offending argument.
//! - Reaching a root or the stop time is a [`StepOutcome`], not an error.
//! - Every SUNDIALS object is freed in `Drop`, in the order SUNDIALS requires.
//!
//! Module map: `system` (the traits), `dense` (Jacobian view), `options`, `outcome`, `stats`,
//! `error`; internals `context` (RAII owners), `linsys` (the dense, band and KLU matrices and
//! linear solvers, and how a Jacobian reaches them), `pattern` (a system's Jacobian pattern,
//! checked, with its bandwidths and sparse structure), `callback` (trampoline plumbing), `flags` (return
//! codes to errors), `validate`; the integrator: `integrator` ([`Solver`], everything IDA and
//! CVODE do alike), `family` ([`Family`]: the table of same-signature SUNDIALS functions each
//! family provides, and the entry points that differ), and the two families `ida` ([`Ida`] =
//! `Solver<IdaFamily<S>>`, with `y'`, `calc_ic` and the differential marks) and `cvode`
//! ([`Cvode`] = `Solver<CvodeFamily<S>>`).
#![warn(missing_docs)]
#![deny(unsafe_op_in_unsafe_fn)]
#![warn(clippy::undocumented_unsafe_blocks)]

mod callback;
mod context;
mod cvode;
mod dense;
mod error;
mod family;
mod flags;
mod ida;
mod integrator;
mod linsys;
mod options;
mod outcome;
mod pattern;
mod stats;
mod system;
mod validate;

pub use cvode::{Cvode, CvodeFamily};
pub use dense::DenseMatMut;
pub use error::{Callback, CallbackError, SolverError};
pub use family::Family;
pub use ida::{Ida, IdaFamily};
pub use integrator::{integrator_counts, IntegratorCounts, Solver};
pub use options::{
    Atol, CvodeOptions, IdaOptions, LinearSolver, Method, NonlinearSolver, Tolerances,
};
pub use outcome::{Mode, StepOutcome};
pub use stats::Stats;
pub use system::{DaeSystem, OdeSystem};
