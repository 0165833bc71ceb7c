//! Simulation: the compiled model ([`model`]), parameter vectors ([`params`]), its integrator
//! adapters ([`adapter`]), settings ([`options`]), the simulation loop ([`run`]) with its event
//! handling (`events`) and results ([`result`]).

pub mod adapter;
pub mod error;
mod events;
pub mod model;
pub mod options;
pub mod params;
pub mod result;
pub mod run;
mod watch;

pub use crate::reduce::{EventId, FlatVarId, Names, ParamId, ParamInfo, ParamTable, SlotId, Table};
pub use error::{Chatter, SimError};
pub use model::{CompiledModel, EventInfo};
pub use options::{OptionsError, OutputTimes, SimOptions, SolverChoice};
pub use params::{ParamSet, ParamSetError};
pub use result::{EventRecord, SimResult};
pub use run::simulate;
