//! The golfer's swing: `models/golf/golfer.toml` (the 6-DOF golfer of McNally & McPhee 2018)
//! with a club from `models/golf/club_rigid.toml`, driven by the generator timings of a swing
//! file (`models/golf/swings/table1.toml`).
//!
//! - [`file`]: reading and validating swing files, deriving the timings the paper omits.

pub mod file;

pub use file::{Bounded, JointTiming, SwingFile, SwingFileError, SwingTimings, Switching};
