//! Issue 7, "Memory of a long swing with `--vars` bounded": the binary streams its results, so
//! its peak memory does not grow with the number of recorded rows. Each run is measured by the
//! peak resident set size of the child (`getrusage(RUSAGE_CHILDREN)`, the largest of the
//! children waited for so far, in KiB on Linux), and compared with two numbers:
//!
//! - a fixed bound, [`BOUND_KIB`] (64 MiB): the compiled golfer model, its SUNDIALS workspace,
//!   the metric series (6 x 10,655 rows x 8 bytes, 0.5 MB) and the 8 KiB write buffer take
//!   about 13 MB measured; the bound leaves room for allocator and build differences;
//! - a quarter of what keeping every variable at every recorded time would take
//!   (rows x variables x 8 bytes, computed here from the model), the pre-issue-7 behaviour
//!   (172 MB for the swing, 208 MB for the circuit).
//!
//! This file holds one test so that no other child of this process enters the measurement.
//! The test process itself stays small until the children have run (it counts CSV lines
//! through a buffer and compiles the models for the size comparison last): Linux starts a
//! child from a copy of the parent's address space, and the child's peak RSS includes the
//! parent's as it was at that moment.

mod common;

use std::process::Command;

use common::{compile, repo_path};
use nix::sys::resource::{getrusage, UsageWho};

/// The fixed bound on a child's peak RSS, KiB.
const BOUND_KIB: i64 = 64 * 1024;

/// The largest peak RSS of the children waited for so far, KiB.
fn children_peak_kib() -> i64 {
    getrusage(UsageWho::RUSAGE_CHILDREN)
        .expect("getrusage")
        .max_rss()
}

/// Runs the binary, checks it succeeded, and returns the number of CSV rows it wrote.
fn run(args: &[&str], csv: &std::path::Path) -> usize {
    let out = Command::new(env!("CARGO_BIN_EXE_fairway"))
        .args(args)
        .output()
        .expect("run fairway");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let file = std::fs::File::open(csv).expect("CSV written");
    std::io::BufRead::lines(std::io::BufReader::new(file)).count() - 1
}

#[test]
fn long_runs_stream_in_bounded_memory() {
    let dir = tempfile::tempdir().expect("temporary directory");

    // A million rows of the RLC circuit (10 ms every 10 ns), states only.
    let rlc_csv = dir.path().join("rlc.csv");
    let rlc = repo_path("models/reference/rlc.toml");
    let rows = run(
        &[
            "simulate",
            rlc.to_str().expect("UTF-8"),
            "--interval",
            "10 ns",
            "--max-output-rows",
            "2e6",
            "--output",
            rlc_csv.to_str().expect("UTF-8"),
        ],
        &rlc_csv,
    );
    assert_eq!(rows, 1_000_001);
    let rlc_rows = rows;
    let rlc_peak = children_peak_kib();

    // A 10 s swing (10,655 rows at 1 ms plus the generator switches), seven columns.
    let swing_csv = dir.path().join("swing.csv");
    let rows = run(
        &[
            "swing",
            "--t-end",
            "10 s",
            "--vars",
            "head_vel.speed,j_*.q",
            "--output",
            swing_csv.to_str().expect("UTF-8"),
        ],
        &swing_csv,
    );
    assert!(rows > 10_000, "{rows} rows");
    let peak = children_peak_kib();

    let (_, model) = compile("models/reference/rlc.toml");
    let in_memory_kib = (rlc_rows * model.n_vars() * 8 / 1024) as i64;
    assert!(
        rlc_peak < BOUND_KIB && rlc_peak < in_memory_kib / 4,
        "simulate: peak RSS {rlc_peak} KiB (bound {BOUND_KIB}; all variables in memory: \
         {in_memory_kib})"
    );
    let golfer = fairway::golf::swing::SwingModel::builtin().expect("golfer");
    let in_memory_kib = (rows * golfer.compiled().n_vars() * 8 / 1024) as i64;
    assert!(
        peak < BOUND_KIB && peak < in_memory_kib / 4,
        "swing: peak RSS {peak} KiB (bound {BOUND_KIB}; all variables in memory: {in_memory_kib})"
    );
}
