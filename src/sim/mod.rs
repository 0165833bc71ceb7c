//! Simulation: the compiled model ([`model`]), its integrator adapters ([`adapter`]), settings
//! ([`options`]), the event loop ([`run`]) and results ([`result`]).

pub mod adapter;
pub mod error;
pub mod model;
pub mod options;
pub mod result;
pub mod run;

pub use error::SimError;
pub use model::CompiledModel;
pub use options::{OutputTimes, SimOptions, SolverChoice};
pub use result::{EventRecord, SimResult};
pub use run::simulate;
