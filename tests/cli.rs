//! The `fairway` binary: CSV and JSON output, atomic result files, and `fairway check`.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::{assert_rel, repo_path};

const BALL: &str = "models/reference/bouncing_ball.toml";

/// Standard gravity, m/s^2 (CGPM 1901, as in the model file).
const G: f64 = 9.80665;

fn fairway(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fairway"))
        .args(args)
        .output()
        .expect("run the fairway binary")
}

fn path_str(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

#[track_caller]
fn assert_ok(out: &Output) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "exit {:?}: {stderr}", out.status);
    assert!(!stderr.contains("panicked"), "{stderr}");
    String::from_utf8(out.stdout.clone()).expect("UTF-8 stdout")
}

#[test]
fn simulate_writes_a_csv_trajectory() {
    let dir = tempfile::tempdir().expect("temporary directory");
    let csv = dir.path().join("ball.csv");
    let ball = repo_path(BALL);
    assert_ok(&fairway(&[
        "simulate",
        path_str(&ball),
        "--output",
        path_str(&csv),
    ]));
    let text = std::fs::read_to_string(&csv).expect("CSV written");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time,h,v"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|x| {
                    x.parse()
                        .unwrap_or_else(|_| panic!("not a number in `{l}`"))
                })
                .collect()
        })
        .collect();
    // 0 to 3 s every 10 ms (301 records) plus two records (before, after) at each of the six
    // bounces.
    assert_eq!(rows.len(), 301 + 2 * 6);
    assert!(rows.iter().all(|r| r.len() == 3));
    assert_eq!(
        rows[0],
        vec![0.0, 1.0, 0.0],
        "released from rest at h0 = 1 m"
    );
    assert!(rows.windows(2).all(|w| w[1][0] >= w[0][0]), "times ascend");
    assert_eq!(rows.last().map(|r| r[0]), Some(3.0));
    // Free fall before the first bounce: h = h0 - g t^2 / 2 (rtol 1e-10; 1e-9 absolute on 1 m
    // allows the error growth over ~50 steps).
    for r in rows.iter().filter(|r| r[0] <= 0.45) {
        let exact = 1.0 - 0.5 * G * r[0] * r[0];
        assert!(
            (r[1] - exact).abs() < 1e-9,
            "h({}) = {}, exact {exact}",
            r[0],
            r[1]
        );
    }
    // Nothing else was left in the directory (the file is written through a temporary one).
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .expect("list")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("ball.csv")]);
}

#[test]
fn simulate_json_has_final_values_events_and_stats() {
    let ball = repo_path(BALL);
    let stdout = assert_ok(&fairway(&["simulate", path_str(&ball), "--json"]));
    let json: serde_json::Value = serde_json::from_str(&stdout).expect("valid JSON");
    assert_eq!(json["model"], "BouncingBall");
    assert_eq!(json["solver"], "cvode-bdf");
    assert_eq!(json["t_final"].as_f64(), Some(3.0));
    assert!(json["final"]["h"].is_f64() && json["final"]["v"].is_f64());
    let events = json["events"].as_array().expect("events");
    assert_eq!(events.len(), 6);
    assert!(events.iter().all(|e| e["name"] == "bounce"));
    // The first bounce ends the free fall from 1 m: t_1 = sqrt(2 h0 / g); 1e-8 relative as in
    // tests/reference_bouncing_ball.rs.
    let t1 = events[0]["t"].as_f64().expect("event time");
    assert_rel("first bounce", t1, (2.0 / G).sqrt(), 1e-8);
    let steps = json["stats"]["steps"].as_i64().expect("steps");
    assert!(steps > 0);
    assert!(json["stats"]["residual_evals"].as_i64().expect("evals") >= steps);
    assert!(json["stats"]["root_evals"].as_i64().expect("root evals") > 0);
    assert_eq!(json["structure"]["states"], 2);
}

#[test]
fn a_failing_run_leaves_an_existing_output_file_alone() {
    let dir = tempfile::tempdir().expect("temporary directory");
    let csv = dir.path().join("result.csv");
    let ball = repo_path(BALL);
    assert_ok(&fairway(&[
        "simulate",
        path_str(&ball),
        "--output",
        path_str(&csv),
    ]));
    let good = std::fs::read(&csv).expect("first result");
    // A model error (caught before simulating) and a run that fails mid-way (x' = x^2 blows up
    // at t = 1 s, before its stop time of 2 s).
    for bad in [
        "tests/models/too_few_equations.toml",
        "tests/models/blow_up.toml",
    ] {
        let out = fairway(&[
            "simulate",
            path_str(&repo_path(bad)),
            "--output",
            path_str(&csv),
        ]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{bad}: {stderr}");
        assert!(!stderr.contains("panicked"), "{bad}: {stderr}");
        assert_eq!(std::fs::read(&csv).expect("still there"), good, "{bad}");
    }
    let count = std::fs::read_dir(dir.path()).expect("list").count();
    assert_eq!(count, 1, "no temporary files left behind");
}

#[test]
fn a_failed_integration_says_when_and_prints_each_cause_once() {
    let out = fairway(&[
        "simulate",
        path_str(&repo_path("tests/models/blow_up.toml")),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("`BlowUp`"), "{stderr}");
    // The solution 1/(1 - t) is lost just before t = 1 s; the message gives that time.
    let at = stderr
        .split("t = ")
        .nth(1)
        .and_then(|s| s.split(|c: char| c != '.' && !c.is_ascii_digit()).next())
        .and_then(|s| s.parse::<f64>().ok())
        .unwrap_or_else(|| panic!("no time in: {stderr}"));
    assert!((0.99..=1.0).contains(&at), "failed at {at}: {stderr}");
    // The solver's own report (after `failed: `) appears once: the CLI does not print the
    // error chain's causes again when the message already contains them.
    let cause = stderr
        .split_once("failed: ")
        .map(|(_, c)| c.split(". ").next().unwrap_or(c))
        .unwrap_or_else(|| panic!("no cause in: {stderr}"));
    assert_eq!(stderr.matches(cause).count(), 1, "{stderr}");
    let out = fairway(&["simulate", "no_such_model.toml"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.matches("os error").count(), 1, "{stderr}");
}

#[test]
fn check_prints_counts_and_the_verdict() {
    let rlc = repo_path("models/reference/rlc.toml");
    let stdout = assert_ok(&fairway(&["check", path_str(&rlc)]));
    // Equations: 4 two-pin components x (3 OnePort + 1 own) = 16, ground 1, and for the 4
    // connection sets over 9 pins, 9 - 4 = 5 potential equalities and 4 flow sums: 26.
    // Variables: 4 x (v, i, p.v, p.i, n.v, n.i) = 24, ground's pin 2: 26. Parameters V, R, L, C.
    assert!(
        stdout.contains("26 equations, 26 variables, 4 parameters"),
        "{stdout}"
    );
    assert!(stdout.contains("states:                2"), "{stdout}");
    assert!(stdout.contains("index:                 ODE"), "{stdout}");

    let rob = repo_path("models/reference/robertson.toml");
    let stdout = assert_ok(&fairway(&["check", path_str(&rob)]));
    assert!(
        stdout.contains("3 equations, 3 variables, 3 parameters"),
        "{stdout}"
    );
    assert!(
        stdout.contains("3 residuals (2 states, 1 algebraic)"),
        "{stdout}"
    );
    assert!(stdout.contains("index-1 DAE"), "{stdout}");
}

#[test]
fn the_built_in_model_runs_without_a_file() {
    // From a directory without model files: the default is compiled into the binary.
    let dir = tempfile::tempdir().expect("temporary directory");
    let out = Command::new(env!("CARGO_BIN_EXE_fairway"))
        .args(["simulate", "--json"])
        .current_dir(dir.path())
        .output()
        .expect("run fairway");
    let stdout = assert_ok(&out);
    let json: serde_json::Value = serde_json::from_str(&stdout).expect("valid JSON");
    assert_eq!(json["model"], "SeriesRLC");
    // After 10 ms, five decay times 2L/R = 2 ms, the ringing envelope
    // V exp(-5) sqrt(1 + (alpha/wd)^2) = 0.068 V bounds |v_C - V| (V = 10 V).
    let vc = json["final"]["capacitor.v"].as_f64().expect("capacitor.v");
    assert!((vc - 10.0).abs() < 0.07, "v_C = {vc}");
}

#[test]
fn simulate_takes_each_linear_solver_and_refuses_an_unknown_one() {
    let robertson = repo_path("models/reference/robertson.toml");
    let run = |ls: &str| {
        fairway(&[
            "simulate",
            path_str(&robertson),
            "--json",
            "--linear-solver",
            ls,
        ])
    };
    let final_y3 = |out: &Output| -> f64 {
        let json: serde_json::Value = serde_json::from_str(&assert_ok(out)).expect("valid JSON");
        assert_eq!(json["solver"], "ida");
        json["final"]["y3"].as_f64().expect("y3")
    };
    let dense = final_y3(&run("dense"));
    for ls in ["auto", "band", "sparse"] {
        // y3 -> 1 at 4e10 s; the file's rtol 1e-4 bounds each run's error in it (and
        // tests/linear_solvers.rs compares the trajectories).
        assert_rel(ls, final_y3(&run(ls)), dense, 1e-4);
    }
    let out = run("klu");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("--linear-solver: unknown linear solver `klu`"),
        "{stderr}"
    );
}

#[test]
fn both_backends_print_the_same_run() {
    // The bouncing ball has events and restarts, so the whole event loop is compared; with
    // `--backend native` the machine code takes over whenever it is ready, mid-run or not, and
    // must change nothing (the backends give the same bits).
    let ball = repo_path(BALL);
    let run = |backend: &str| {
        assert_ok(&fairway(&[
            "simulate",
            path_str(&ball),
            "--backend",
            backend,
            "--output",
            "-",
        ]))
    };
    let native = run("native");
    assert!(native.lines().count() > 10, "{native}");
    assert_eq!(native, run("interpreter"));
    let bad = fairway(&["simulate", path_str(&ball), "--backend", "llvm"]);
    assert_eq!(
        bad.status.code(),
        Some(2),
        "an unknown backend is a usage error"
    );
}

#[test]
fn restarts_policy_is_a_global_option_and_the_summary_counts_them() {
    let model = repo_path("tests/models/soft_ground.toml");
    let counts = |extra: &[&str]| {
        let mut args: Vec<&str> = extra.to_vec();
        args.extend(["simulate", path_str(&model), "--solver", "ida", "--json"]);
        let json: serde_json::Value =
            serde_json::from_str(&assert_ok(&fairway(&args))).expect("valid JSON");
        let stats = &json["stats"];
        (
            stats["restarts"].as_u64().expect("restarts"),
            stats["switches_continued"]
                .as_u64()
                .expect("switches_continued"),
        )
    };
    // The soft ground's force grows from zero (tests/switch_restarts.rs): by default some of
    // its four switches are integrated through; `every-switch` restarts at each.
    let (restarts, continued) = counts(&[]);
    assert!(continued >= 1, "{restarts} restarts, {continued} continued");
    let (every, none) = counts(&["--restarts", "every-switch"]);
    assert_eq!(none, 0);
    assert!(every > restarts, "{every} against {restarts}");
    let bad = fairway(&["--restarts", "sometimes", "simulate", path_str(&model)]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("sometimes"));
}
