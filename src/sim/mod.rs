//! Simulation: the compiled model ([`model`]), parameter vectors ([`params`]), its integrator
//! adapters ([`adapter`]), settings ([`options`]), the simulation loop ([`run`]) with its event
//! handling (`events`), recording as it goes ([`record`]) and results ([`result`]); many runs of
//! one model on one integrator ([`session`]); linear
//! analysis about a consistent point ([`linearize`]); the choice of the Newton iteration's linear
//! solver ([`linear_solver`]).

pub mod adapter;
mod continuity;
mod dense_lu;
pub mod error;
mod events;
mod fault;
pub mod linear_solver;
pub mod linearize;
pub mod model;
pub mod options;
pub mod params;
pub mod record;
pub mod result;
pub mod run;
pub mod session;
mod watch;

pub use crate::reduce::{EventId, FlatVarId, Names, ParamId, ParamInfo, ParamTable, SlotId, Table};
pub use error::{Chatter, SimError};
/// What the engine's runs cost in integrators on this thread (created, and reused by a
/// [`Session`]).
pub use fairway_solver::{integrator_counts, IntegratorCounts};
pub use linear_solver::LinearSolverChoice;
pub use linearize::{Linearization, LinearizeError, Mode};
pub use model::{CompiledModel, DiscreteInfo, EventInfo};
pub use options::{
    OptionsError, OutputSchedule, OutputTimes, RestartPolicy, SimOptions, SolverChoice,
    VarSelection, DEFAULT_MAX_ROWS,
};
pub use params::{ParamSet, ParamSetError};
pub use record::{Discard, MemorySink, RecordError, RunSummary, Sink};
pub use result::{EventRecord, RestartCounts, SimResult};
pub use run::{simulate, simulate_from, simulate_from_into, simulate_into};
pub use session::Session;
