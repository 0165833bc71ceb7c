//! `--linear-solver` on `fairway swing`, `drive` and `modes` (as on `simulate`, tests/cli.rs):
//! an unknown name is a usage error (exit 2, the same message), and dense LU and KLU give the
//! same swing, drive and modes to within the integration error.

mod common;

use std::process::{Command, Output};

use common::{assert_rel, repo_path};
use serde_json::Value;

fn fairway(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fairway"))
        .current_dir(repo_path(""))
        .args(args)
        .output()
        .expect("fairway runs")
}

fn json(args: &[&str]) -> Value {
    let out = fairway(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

/// The `--json` output of the command `args` with `--linear-solver dense`, then `sparse`.
fn dense_and_sparse(args: &[&str]) -> (Value, Value) {
    let run = |ls: &str| {
        let mut all = args.to_vec();
        all.extend(["--linear-solver", ls, "--json"]);
        json(&all)
    };
    (run("dense"), run("sparse"))
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` is a number in {v}"))
}

#[test]
fn swing_drive_and_modes_refuse_an_unknown_linear_solver() {
    for cmd in ["swing", "drive", "modes"] {
        let out = fairway(&[cmd, "--linear-solver", "klu"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{cmd}: {stderr}");
        assert!(
            stderr.contains(
                "--linear-solver: unknown linear solver `klu` (auto, dense, band, sparse)"
            ),
            "{cmd}: {stderr}"
        );
    }
}

#[test]
fn a_drive_with_dense_and_sparse_lu_is_the_same_drive() {
    // The rigid club's Table-1 drive with the volumetric impact: 16 candidates, each struck
    // through the contact and flown. Both solvers factorise the same iteration matrices, so
    // the runs differ by round-off, which the step-size control can turn into different steps:
    // at most the integration error then. The impact's (rtol 1e-7) is the larger; against an
    // rtol 1e-8 run it moved the ball speed by 2e-6 and the spin by 7e-6 relative
    // (docs/performance.md, "The drive"), and the carry follows the launch: 1e-5 relative.
    // (Measured: 1.2e-8 at most, in one candidate's spin.)
    let (dense, sparse) = dense_and_sparse(&["drive", "--club", "models/golf/club_rigid.toml"]);
    let (a, b) = (
        dense["candidates"].as_array().expect("candidates"),
        sparse["candidates"].as_array().expect("candidates"),
    );
    assert_eq!(a.len(), 16);
    assert_eq!(a.len(), b.len());
    let mut flown = 0;
    // The candidate instants come from the recorded swing (where the ball centre crosses the
    // tee window), which the solvers' round-off moves too, by at most the swing's global error:
    // rtol 1e-8 of its 1.1 s.
    let instant = |v: &Value| num(v, "impact_time_s");
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (instant(x) - instant(y)).abs() < 1.1e-8,
            "candidate {k}: {x} {y}"
        );
        assert_eq!(x["broken_rules"], y["broken_rules"], "candidate {k}");
        if x["carry_m"].is_null() {
            assert!(y["carry_m"].is_null(), "candidate {k}");
            continue;
        }
        flown += 1;
        for key in ["ball_speed_kmh", "spin_rpm", "carry_m"] {
            assert_rel(
                &format!("candidate {k}: {key}"),
                num(y, key),
                num(x, key),
                1e-5,
            );
        }
    }
    assert!(flown > 8, "{flown} candidates flown");
    assert!(
        (instant(&dense) - instant(&sparse)).abs() < 1.1e-8,
        "the winner"
    );
}

#[test]
fn a_swing_with_dense_and_sparse_lu_is_the_same_swing() {
    // The rigid Table-1 swing (rtol 1e-8): as in tests/linear_solvers.rs, round-off moves
    // steps through the restarts, and the state then differs by the global error, within ten
    // tolerance units of each variable's peak: 1e-7 of the peak clubhead speed; the step
    // counts within 2 %.
    let run = |ls: &str| json(&["swing", "--linear-solver", ls, "--json"]);
    let (dense, sparse) = (run("dense"), run("sparse"));
    assert_rel(
        "peak speed",
        num(&sparse, "peak_speed_kmh"),
        num(&dense, "peak_speed_kmh"),
        1e-7,
    );
    let (a, b) = (num(&dense, "steps"), num(&sparse, "steps"));
    assert!((a - b).abs() < 0.02 * a, "{b} steps against {a}");
}

#[test]
fn modes_after_a_run_with_dense_and_sparse_lu_are_the_same() {
    // The damped oscillator is linear: its state matrix does not depend on the state the run
    // reaches, so the two linear solvers may change the modes by round-off only (1e-12).
    let (dense, sparse) = dense_and_sparse(&[
        "modes",
        "tests/models/damped_oscillator.toml",
        "--at",
        "0.5 s",
    ]);
    let (a, b) = (
        dense["modes"].as_array().expect("modes"),
        sparse["modes"].as_array().expect("modes"),
    );
    assert!(!a.is_empty());
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        for key in ["frequency_hz", "damping_ratio"] {
            assert_rel(key, num(y, key), num(x, key), 1e-12);
        }
    }
    assert_eq!(dense["time_s"], sparse["time_s"]);
}
