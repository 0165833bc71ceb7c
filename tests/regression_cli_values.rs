//! Issue 7, item 6: `--rtol 1e300`, duplicate `--times` and `flight --spin 1e9rpm` were
//! accepted; errors in a file's `[simulation]` section had no file:line; several bad
//! command-line values exited 1 although the README promises 2; `fit-swing --evals 0` ran a
//! "fit" of no evaluations and printed it as one. And a fit stopped with Ctrl-C died without a
//! report.

use std::io::{BufRead, BufReader};
use std::process::{Command, Output, Stdio};

fn fairway(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fairway"))
        .args(args)
        .output()
        .expect("run the fairway binary")
}

const BALL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/models/reference/bouncing_ball.toml"
);

/// Exit `code`, no panic, nothing on stdout, and every one of `says` in the message.
#[track_caller]
fn assert_fails(args: &[&str], code: i32, says: &[&str]) {
    let out = fairway(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    assert!(out.stdout.is_empty(), "{args:?}: printed a result");
    for s in says {
        assert!(stderr.contains(s), "{args:?}: no `{s}` in: {stderr}");
    }
}

#[test]
fn tolerances_must_be_in_their_range() {
    assert_fails(
        &["simulate", BALL, "--rtol", "1e300"],
        2,
        &["--rtol: 1e300 is outside (0, 1)"],
    );
    assert_fails(&["simulate", BALL, "--rtol", "1"], 2, &["--rtol", "(0, 1)"]);
    assert_fails(
        &["simulate", BALL, "--atol", "inf"],
        2,
        &["--atol: inf is outside"],
    );
}

#[test]
fn output_times_must_ascend_without_repeats_inside_the_span() {
    assert_fails(
        &["simulate", BALL, "--times", "1,1"],
        2,
        &["--times", "1 s repeats 1 s"],
    );
    assert_fails(
        &["simulate", BALL, "--times", "2,1"],
        2,
        &["--times", "1 s comes before 2 s"],
    );
    assert_fails(
        &["simulate", BALL, "--times", "5"],
        2,
        &["--times", "outside the simulated interval [0, 3] s"],
    );
}

#[test]
fn flight_inputs_must_be_inside_the_models_range() {
    let base = ["flight", "--ball-speed", "60", "--launch-angle", "12deg"];
    let with =
        |extra: &[&'static str]| -> Vec<&str> { base.iter().chain(extra).copied().collect() };
    assert_fails(
        &with(&["--spin", "1e9rpm"]),
        2,
        &["--spin: 1e9 rpm is outside [0 rpm, 15000 rpm]", "TrackMan"],
    );
    assert_fails(
        &with(&["--spin", "2000rpm", "--temperature", "60degC"]),
        2,
        &["--temperature", "Buck 1981"],
    );
    assert_fails(
        &with(&["--spin", "2000rpm", "--pressure", "101kPa0"]),
        2,
        &["--pressure"],
    );
    assert_fails(
        &with(&["--spin", "2000rpm", "--pressure", "1013"]),
        2,
        &["--pressure: 10.13 hPa is outside"],
    );
    assert_fails(
        &with(&["--spin", "2000rpm", "--wind", "40,0,0"]),
        2,
        &["--wind", "30 m/s"],
    );
    assert_fails(
        &[
            "flight",
            "--ball-speed",
            "150m/s",
            "--launch-angle",
            "12deg",
            "--spin",
            "2000rpm",
        ],
        2,
        &["--ball-speed", "Mach 0.3"],
    );
}

/// Values that exited 1 before: every bad command-line value exits 2 and names its option.
#[test]
fn bad_command_line_values_exit_2() {
    assert_fails(&["simulate", BALL, "--interval", "0"], 2, &["--interval"]);
    assert_fails(&["simulate", BALL, "--max-step", "0"], 2, &["--max-step"]);
    assert_fails(
        &["simulate", BALL, "--model", "Nope"],
        2,
        &["--model", "unknown component type `Nope`"],
    );
    assert_fails(&["check", BALL, "--model", "Nope"], 2, &["--model"]);
    assert_fails(
        &["simulate", BALL, "--redeclare", "ball=Nope"],
        2,
        &["--redeclare"],
    );
    assert_fails(&["swing", "--t-end", "0"], 2, &["--t-end"]);
}

#[test]
fn fits_without_any_budget_are_refused() {
    assert_fails(
        &["fit-swing", "--evals", "0"],
        2,
        &["--evals and --global-evals", "--no-fit"],
    );
    assert_fails(
        &["fit-aero", "--global-evals", "0", "--local-evals", "0"],
        2,
        &["--global-evals and --local-evals"],
    );
}

/// Every `[simulation]` value that is refused names the file, the line and the key, and is a
/// model error (exit 1), whatever the command line says.
#[test]
fn simulation_section_errors_name_file_line_and_key() {
    let dir = tempfile::tempdir().expect("temp dir");
    let model = "model = \"Decay\"\n[component.Decay]\nvariables.x = { unit = \"1\", start = 1 }\n\
                 parameters.k = { unit = \"1/s\", value = 1 }\nequations = [\"der(x) = -k*x\"]\n\
                 [simulation]\n";
    for (setting, says) in [
        (
            "rtol = 2",
            "m.toml:7:8: [simulation] rtol: 2 is outside (0, 1)",
        ),
        ("atol = -1.0", "m.toml:7:8: [simulation] atol"),
        (
            "t_end = -1",
            "m.toml:7:9: [simulation] t_end: the stop time (-1 s) must be after",
        ),
        (
            "t_end = inf",
            "m.toml:7:9: [simulation] t_end: inf is not finite",
        ),
        ("t_end = \"2 kg\"", "m.toml:7:9: [simulation] t_end"),
        (
            "output_interval = 0",
            "m.toml:7:19: [simulation] output_interval",
        ),
        (
            "output_times = [0.5, 0.2]",
            "m.toml:7:22: [simulation] output_times: output times must be ascending",
        ),
        (
            "output_times = [5]",
            "m.toml:7:17: [simulation] output_times: output time 5 s is outside",
        ),
        ("max_step = 0", "m.toml:7:12: [simulation] max_step"),
        (
            "solver = \"fast\"",
            "m.toml:7:10: [simulation] solver: unknown solver `fast`",
        ),
    ] {
        let path = dir.path().join("m.toml");
        std::fs::write(&path, format!("{model}{setting}\n")).expect("write model");
        assert_fails(
            &["simulate", path.to_str().expect("UTF-8 path")],
            1,
            &[says],
        );
    }
}

/// Ctrl-C during a fit stops it after the current evaluation: the report of the best point so
/// far is printed (its passes say `Interrupted`) and the command exits 1 saying why.
#[cfg(unix)]
#[test]
fn ctrl_c_during_a_fit_prints_the_best_point_so_far() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_fairway"))
        .args(["fit-aero", "--global-evals", "1000"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start fit-aero");
    let stderr = child.stderr.take().expect("stderr");
    let mut lines = BufReader::new(stderr).lines();
    // stderr is not a terminal: a progress line at every tenth of the budget. The first one
    // says the fit is under way.
    let first = lines.next().expect("a progress line").expect("UTF-8");
    assert!(
        first.starts_with("fit-aero: ") && first.contains(" evaluations, best "),
        "{first}"
    );
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("send SIGINT");
    assert!(status.success());
    let out = child.wait_with_output().expect("fit-aero ends");
    let rest: Vec<String> = lines.by_ref().map_while(Result::ok).collect();
    let stderr = rest.join("\n");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("interrupted (Ctrl-C) after"), "{stderr}");
    assert!(
        stdout.contains("stop: Interrupted / Interrupted"),
        "{stdout}"
    );
    assert!(stdout.contains("full precision"), "{stdout}");
}
