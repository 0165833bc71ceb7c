//! Model files: the TOML format ([`schema`]), loading with `uses` ([`load`]) and its errors
//! ([`error`]). The format is documented key by key in `docs/model-format.md`.

pub mod error;
pub mod load;
pub mod schema;

pub use error::FormatError;
pub use load::{Loader, ModelFile, SimulationDefaults, MAX_USES_DEPTH};
