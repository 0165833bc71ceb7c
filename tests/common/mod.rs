//! Helpers shared by the integration tests: locating and compiling model files, building
//! simulation settings, reading values at given times, and comparing numbers.
//!
//! Each test binary includes this module with `mod common;` and uses only part of it, so unused
//! helpers are expected in any one binary.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use fairway::format::{Loader, ModelFile};
use fairway::golf::swing::{self, Swing, SwingModel};
use fairway::golf::swing_calibrate::JOINT_RANGES_DEG;
use fairway::pipeline::compile_file;
use fairway::sim::{
    CompiledModel, LinearSolverChoice, OutputTimes, RestartPolicy, SimOptions, SimResult,
    SolverChoice,
};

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

/// The Table-1 swing of `model` from address to 1.1 s (past the lowest point), recorded every
/// 1 ms, failing the test (naming `what`) if it does not compile or simulate.
pub fn simulate_table1(model: Result<SwingModel, swing::SwingError>, what: &str) -> Swing {
    let model = model.unwrap_or_else(|e| panic!("{what} compiles: {e}"));
    let file = swing::table1().expect("table1.toml reads");
    model
        .simulate(&file, 1.1, 1e-3, &model.params())
        .unwrap_or_else(|e| panic!("Table-1 swing with {what} simulates: {e}"))
}

/// The recorded series of a swing's variable, failing the test if there is none.
pub fn swing_series(s: &Swing, name: &str) -> Vec<f64> {
    s.series(name)
        .unwrap_or_else(|| panic!("no variable `{name}`"))
}

/// Indices of a swing's records from address to the clubhead's lowest point.
pub fn swing_range(s: &Swing) -> std::ops::Range<usize> {
    let t = &s.result.times;
    0..t.partition_point(|&x| x <= s.metrics.lowest_time_s)
}

/// Asserts that every joint angle stays in its physiological range (`JOINT_RANGES_DEG` of
/// `golf::swing_calibrate`, sources in tests/golfer.rs and docs/golf-model.md section 7) from
/// address to the lowest point, printing each joint's span.
#[track_caller]
pub fn assert_joint_ranges(s: &Swing) {
    let range = swing_range(s);
    for (name, low, high) in JOINT_RANGES_DEG {
        let q = swing_series(s, name);
        let (min, max) = q[range.clone()]
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        let (min, max) = (min.to_degrees(), max.to_degrees());
        println!("{name:<11} {min:7.1} .. {max:7.1} deg (range {low} .. {high})");
        assert!(
            min >= low && max <= high,
            "{name} spans {min:.1}..{max:.1} deg, outside {low}..{high}"
        );
    }
}

/// Largest difference of the named variables between two runs at the times both recorded
/// (the output times; event times move with round-off and are skipped; at a time recorded twice,
/// before and after an event, the later row), in units of the tolerance scale
/// `rtol |a| + atol`, or with `by_peak` `rtol max|a| + atol` (for variables that cross zero,
/// whose error follows their size over the run, not at the crossing).
pub fn tolerance_units(
    a: &SimResult,
    b: &SimResult,
    names: &[&str],
    (rtol, atol): (f64, f64),
    by_peak: bool,
) -> f64 {
    let last_row = |r: &SimResult, t: f64| r.times.iter().rposition(|&x| x == t);
    let mut worst: f64 = 0.0;
    let mut compared = 0;
    for name in names {
        let (ja, jb) = (
            a.column(name).expect("recorded"),
            b.column(name).expect("recorded"),
        );
        let peak = a.rows.iter().map(|r| r[ja].abs()).fold(0.0, f64::max);
        for &t in &a.times {
            let (Some(ia), Some(ib)) = (last_row(a, t), last_row(b, t)) else {
                continue;
            };
            let (x, y) = (a.rows[ia][ja], b.rows[ib][jb]);
            let size = if by_peak { peak } else { x.abs() };
            worst = worst.max((x - y).abs() / (rtol * size + atol));
            compared += 1;
        }
    }
    assert!(compared > 0, "no common output times");
    worst
}

/// The rigid-club golfer with the Table-1 timings, simulated with the swing's own settings
/// (golf::swing: the club's algebraic tolerances, no error test on the torn accelerations) at
/// any tolerance, linear solver and restart policy.
pub struct Table1Golfer {
    golfer: SwingModel,
    p: Vec<f64>,
}

impl Table1Golfer {
    pub fn new() -> Self {
        let golfer = SwingModel::builtin().expect("golfer compiles");
        let file = swing::table1().expect("table1 reads");
        let timings = file.timings(golfer.tau_deact()).expect("timings");
        let p = golfer
            .overrides(&timings, &golfer.params())
            .expect("overrides")
            .values();
        Self { golfer, p }
    }

    /// The swing to 1.1 s recorded every 1 ms.
    pub fn run(
        &self,
        (rtol, atol): (f64, f64),
        linear_solver: LinearSolverChoice,
        restarts: RestartPolicy,
    ) -> SimResult {
        let model = self.golfer.compiled();
        let opts = SimOptions {
            t_end: 1.1,
            rtol,
            atol,
            atol_of: swing::club_algebraic_atol(model, "club."),
            output: OutputTimes::Interval(1e-3),
            algebraic_error_test: false,
            linear_solver,
            restarts,
            ..SimOptions::default()
        };
        fairway::sim::simulate(model, &self.p, &opts).expect("the swing simulates")
    }

    /// The joints' angles and rates, `j_<joint>.q` and `j_<joint>.qd`.
    pub fn joint_states() -> Vec<String> {
        swing::JOINTS
            .iter()
            .flat_map(|j| [format!("j_{j}.q"), format!("j_{j}.qd")])
            .collect()
    }
}
