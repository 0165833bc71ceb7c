//! Issue 7, item 3 ("Memory is unbounded"): requests whose output would not fit are refused
//! before they run, with exit 2 and a message naming the option that raises the limit, instead
//! of hanging, aborting out of memory or panicking ("capacity overflow"). And item "A NaN/inf
//! in the recorded outputs is an error unless the user allows it".

mod common;

use std::process::{Command, Output};
use std::time::{Duration, Instant};

use fairway::sim::{simulate, OptionsError, OutputTimes, SimError, SimOptions, VarSelection};

fn fairway(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fairway"))
        .args(args)
        .output()
        .expect("run the fairway binary")
}

#[track_caller]
fn refused(args: &[&str]) -> String {
    let start = Instant::now();
    let out = fairway(args);
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.contains("--max-output-rows"), "{args:?}: {stderr}");
    assert!(
        start.elapsed() < Duration::from_secs(20),
        "{args:?} took long"
    );
    stderr
}

#[test]
fn huge_outputs_are_refused_before_running() {
    let e = refused(&["simulate", "--interval", "1e-12"]);
    assert!(e.contains("--interval"), "{e}");
    refused(&["simulate", "--interval", "1e-8"]);
    let e = refused(&["swing", "--t-end", "1e9"]);
    assert!(e.contains("--t-end"), "{e}");
    refused(&["swing", "--t-end", "1e300"]);
    refused(&["simulate", "--t-end", "1e300", "--interval", "1 s"]);
}

#[test]
fn bad_recording_options_are_usage_errors() {
    for (args, what) in [
        (vec!["simulate", "--vars", "no_such.*"], "no_such.*"),
        (
            vec!["simulate", "--max-output-rows", "0"],
            "--max-output-rows",
        ),
        (
            vec!["simulate", "--max-output-rows", "1.5"],
            "--max-output-rows",
        ),
        (
            vec!["swing", "--vars", "nothing", "--output", "-"],
            "nothing",
        ),
    ] {
        let out = fairway(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(what), "{args:?}: {stderr}");
    }
}

#[test]
fn the_library_refuses_too_many_rows_and_generates_times_lazily() {
    let (_, model) = common::compile("models/reference/rlc.toml");
    let p = model.default_parameters();
    let opts = SimOptions {
        t_end: 1e300,
        output: OutputTimes::Interval(1e-3),
        ..SimOptions::default()
    };
    match simulate(&model, &p, &opts) {
        Err(SimError::Options(OptionsError::TooManyRows { rows, limit })) => {
            assert!(rows > 1e300 && limit == opts.max_rows);
        }
        other => panic!("expected TooManyRows, got {other:?}"),
    }
    // Within the limit, the same rows as before: the start, every interval, the stop time.
    let opts = SimOptions {
        t_end: 0.01,
        output: OutputTimes::Interval(1e-4),
        vars: VarSelection::Patterns(vec!["capacitor.v".into()]),
        ..SimOptions::default()
    };
    let r = simulate(&model, &p, &opts).expect("simulate");
    assert_eq!(r.names, vec!["capacitor.v".to_string()]);
    assert_eq!(r.times.len(), 101);
    for (k, &t) in r.times.iter().enumerate().take(100) {
        assert_eq!(t, k as f64 * 1e-4);
    }
    assert_eq!(r.times.last(), Some(&0.01));
}

#[test]
fn a_non_finite_recorded_value_is_an_error_unless_allowed() {
    let dir = tempfile::tempdir().expect("temporary directory");
    let file = dir.path().join("log_of_negative.toml");
    // y = log(x) with x falling through zero at t = 0.5 s: NaN from then on. x is a state and
    // stays finite, so the integrator goes on; only the recorded y is not a number.
    std::fs::write(
        &file,
        r#"model = "LogNeg"

[component.LogNeg]
parameters.k = { unit = "1/s", value = 1.0 }
variables.x = { unit = "1", start = 0.5, fixed = true }
variables.y = { unit = "1", output = true }
equations = ["der(x) = -k", "y = log(x)"]
"#,
    )
    .expect("write the model");
    let path = file.to_str().expect("UTF-8");
    let out = fairway(&["simulate", path, "--t-end", "1", "--output", "-"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("`y`") && stderr.contains("t = 0.5"),
        "{stderr}"
    );
    assert!(stderr.contains("--allow-nonfinite"), "{stderr}");
    // The header and rows before the fault went out; none with the NaN.
    assert!(!String::from_utf8_lossy(&out.stdout).contains("NaN"));

    let out = fairway(&[
        "simulate",
        path,
        "--t-end",
        "1",
        "--allow-nonfinite",
        "--output",
        "-",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.starts_with("time,x,y\n"), "{stdout}");
    assert!(stdout.contains("NaN"), "{stdout}");
}
