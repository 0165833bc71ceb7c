//! Helpers shared by the integration tests: locating and compiling model files, building
//! simulation settings, reading values at given times, and comparing numbers.
//!
//! Each test binary includes this module with `mod common;` and uses only part of it, so unused
//! helpers are expected in any one binary.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use fairway::format::{Loader, ModelFile};
use fairway::pipeline::compile_file;
use fairway::sim::{CompiledModel, OutputTimes, SimOptions, SimResult, SolverChoice};

/// A path inside the repository (relative to the crate root).
pub fn repo_path(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// Reads and compiles a model file of the repository; a failure is a test failure that shows
/// the engine's own message.
pub fn compile(rel: &str) -> (ModelFile, CompiledModel) {
    let path = repo_path(rel);
    match compile_file(&Loader::new(), &path, None) {
        Ok(v) => v,
        Err(e) => panic!("{rel} does not compile: {e}"),
    }
}

/// Simulation settings from `0` to `t_end` with the given tolerances and outputs.
pub fn options(t_end: f64, rtol: f64, atol: f64, output: OutputTimes) -> SimOptions {
    SimOptions {
        t_start: 0.0,
        t_end,
        rtol,
        atol,
        output,
        solver: SolverChoice::Auto,
        ..SimOptions::default()
    }
}

/// The trajectory of `name`, failing the test with the known names if there is none.
pub fn series(r: &SimResult, name: &str) -> Vec<f64> {
    r.series(name)
        .unwrap_or_else(|| panic!("no variable `{name}` in the result (have {:?})", r.names))
}

/// The value of `name` at the recorded time `t` (the first record at exactly that time: output
/// times are hit exactly because the integrator interpolates to them).
pub fn value_at(r: &SimResult, name: &str, t: f64) -> f64 {
    let j = r
        .column(name)
        .unwrap_or_else(|| panic!("no variable `{name}` in the result"));
    let k = r
        .times
        .iter()
        .position(|&s| s == t)
        .unwrap_or_else(|| panic!("time {t} was not recorded"));
    r.rows[k][j]
}

/// |a - b| / |b|.
pub fn rel_err(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Asserts |actual - expected| <= rel * |expected|, with a message naming `what`.
#[track_caller]
pub fn assert_rel(what: &str, actual: f64, expected: f64, rel: f64) {
    let e = rel_err(actual, expected);
    assert!(
        e <= rel,
        "{what}: got {actual:.15e}, expected {expected:.15e} (relative error {e:.3e} > {rel:.1e})"
    );
}

/// Asserts |actual - expected| <= abs, with a message naming `what`.
#[track_caller]
pub fn assert_abs(what: &str, actual: f64, expected: f64, abs: f64) {
    let e = (actual - expected).abs();
    assert!(
        e <= abs,
        "{what}: got {actual:.15e}, expected {expected:.15e} (error {e:.3e} > {abs:.1e})"
    );
}
