//! Fairway: an equation-based DAE modelling engine.
//!
//! Pipeline (each module depends only on the ones before it):
//! `expr` → `units` → `model` (fed by `format`) → `flatten` → `structure` → `reduce` → `eval` →
//! `sim` → `cli`. Only `eval` and `sim` talk to the `fairway-solver` crate, the one place with
//! `unsafe`. See `docs/architecture.md`.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod eval;
pub mod expr;
pub mod flatten;
pub mod format;
pub mod golf;
pub mod library;
pub mod model;
pub mod optimize;
pub mod pipeline;
pub mod reduce;
pub mod sim;
pub mod structure;
pub mod units;
