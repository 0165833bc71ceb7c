//! Golf applications built on the engine: ball flight, the swing, impact and the drive.
//!
//! Layering: `golf` sits above `sim` and below `cli`; it compiles built-in model files
//! (models/golf/, models/library/aero.toml, models/library/atmosphere.toml) and exposes typed
//! Rust functions over them.

pub mod calibrate;
pub mod drive;
pub mod flight;
pub mod impact;
pub mod launch;
pub mod optimize;
pub mod swing;
pub mod swing_calibrate;

pub use flight::{AeroModel, FlightError, FlightModel, FlightResult};
pub use launch::{Air, Launch, LogProfile};
