//! `fairway optimize` as a user runs it: a killed run resumed from its log reaches the answer
//! of the uninterrupted run, the thread count does not change the answer, the best swing file
//! drives to the reported carry, and bad input exits 2 naming what is wrong.
//!
//! Every run here uses the fast problem (the rigid club and the momentum impact, about 0.1 s a
//! drive) with a small budget: what is tested is the bookkeeping, which does not depend on the
//! problem's cost. The search's quality on the default problem is measured in
//! docs/optimization.md.

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_fairway");

/// The fast problem and a budget of 2 starts × 30 drives (8 of them local), with `changes`
/// replacing options of that base or adding new ones (`("--threads", "2")`; a flag with no value
/// has an empty one).
fn args(log: &Path, changes: &[(&str, &str)]) -> Vec<String> {
    let mut opts: Vec<(String, String)> = [
        ("--club", "models/golf/club_rigid.toml"),
        ("--impact", "momentum"),
        ("--evals", "60"),
        ("--local-evals", "16"),
        ("--starts", "2"),
        ("--seed", "7"),
        ("--json", ""),
    ]
    .iter()
    .map(|(k, v)| (k.to_string(), v.to_string()))
    .chain([("--log".to_string(), log.display().to_string())])
    .collect();
    for (k, v) in changes {
        match opts.iter_mut().find(|(o, _)| o == k) {
            Some(o) => o.1 = v.to_string(),
            None => opts.push((k.to_string(), v.to_string())),
        }
    }
    let mut out = vec!["optimize".to_string()];
    for (k, v) in opts {
        out.push(k);
        if !v.is_empty() {
            out.push(v);
        }
    }
    out
}

fn base(log: &Path) -> Vec<String> {
    args(log, &[])
}

fn fairway(args: &[String]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("fairway runs")
}

fn report(out: &Output) -> Value {
    assert!(
        out.status.success(),
        "fairway failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON report")
}

/// The answer of a run: the best swing's 13 values and score, compared bit for bit (JSON
/// numbers are written in shortest round-trip form, so equal text is equal bits).
fn answer(v: &Value) -> (String, String) {
    (v["variables"].to_string(), v["best_score"].to_string())
}

fn lines(path: &Path) -> usize {
    std::fs::read_to_string(path).map_or(0, |t| t.matches('\n').count())
}

#[test]
fn a_killed_run_resumes_to_the_uninterrupted_answer() {
    let dir = tempfile::tempdir().unwrap();
    let whole = report(&fairway(&base(&dir.path().join("whole.jsonl"))));
    assert_eq!(whole["evaluations"], 60, "{whole}");
    assert_eq!(whole["reused"], 0);

    // The same run, killed (SIGKILL: no chance to clean up) once 25 drives are logged.
    let log = dir.path().join("killed.jsonl");
    let mut child = Command::new(BIN)
        .args(base(&log))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let began = Instant::now();
    while lines(&log) < 26 {
        assert!(
            began.elapsed() < Duration::from_secs(120),
            "the run never logged 25 drives"
        );
        if child.try_wait().unwrap().is_some() {
            panic!("the run finished before it could be killed");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let logged = lines(&log) - 1;
    assert!(logged < 60, "killed too late: {logged} drives logged");

    let resumed = report(&fairway(&args(
        &log,
        &[("--resume", &log.display().to_string())],
    )));
    assert_eq!(answer(&resumed), answer(&whole));
    assert_eq!(resumed["evaluations"], 60);
    let reused = resumed["reused"].as_u64().unwrap() as usize;
    assert!(
        reused + 2 >= logged && reused <= logged,
        "reused {reused} of {logged} logged drives"
    );
    // The log now holds every drive once, as the uninterrupted run's does.
    assert_eq!(lines(&log), 61);
}

#[test]
fn the_thread_count_does_not_change_the_answer() {
    let dir = tempfile::tempdir().unwrap();
    let one = report(&fairway(&args(
        &dir.path().join("one.jsonl"),
        &[("--threads", "1")],
    )));
    let two = report(&fairway(&args(
        &dir.path().join("two.jsonl"),
        &[("--threads", "2")],
    )));
    assert_eq!(answer(&one), answer(&two));
    assert_eq!(one["best_start"], two["best_start"]);
    // A different seed is a different search (so the equality above is not vacuous).
    let other = report(&fairway(&args(
        &dir.path().join("other.jsonl"),
        &[("--threads", "2"), ("--seed", "8")],
    )));
    assert_ne!(answer(&other).0, answer(&one).0);
}

#[test]
fn the_best_swing_file_drives_to_the_reported_carry() {
    let dir = tempfile::tempdir().unwrap();
    let best = dir.path().join("best.toml");
    let v = report(&fairway(&args(
        &dir.path().join("run.jsonl"),
        &[("--output", &best.display().to_string())],
    )));
    let drive: Value = report(&fairway(
        &[
            "drive",
            "--club",
            "models/golf/club_rigid.toml",
            "--impact",
            "momentum",
            "--json",
            "--swing",
            &best.display().to_string(),
        ]
        .map(String::from),
    ));
    assert_eq!(drive["discarded"], v["drive"]["discarded"]);
    assert_eq!(drive["carry_yd"], v["drive"]["carry_yd"]);
    if let Some(carry) = v["best_carry_yd"].as_f64() {
        assert_eq!(drive["carry_yd"].as_f64(), Some(carry));
    }
    // Every variable keeps the swing file's bounds.
    let text = std::fs::read_to_string(&best).unwrap();
    assert!(
        text.contains("r           = { lower = 0.3, upper = 1.2, value = "),
        "{text}"
    );
}

fn refused(args: &[String], needle: &str) {
    let out = fairway(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains(needle), "expected `{needle}` in: {err}");
}

#[test]
fn bad_input_exits_2_and_names_it() {
    let dir = tempfile::tempdir().unwrap();
    let log = |n: &str| dir.path().join(n);
    refused(
        &args(&log("a.jsonl"), &[("--global", "genetic")]),
        "--global: unknown algorithm `genetic`",
    );
    refused(
        &args(&log("b.jsonl"), &[("--local", "powell")]),
        "--local: unknown algorithm `powell`",
    );
    refused(
        &args(&log("c.jsonl"), &[("--bound", "W_off_down=0.7:1.0")]),
        "`W_off_down`: bounds [0.7, 1] are outside the swing file's [0.8, 1]",
    );
    refused(
        &args(&log("d.jsonl"), &[("--bound", "wrist=0.8:0.9")]),
        "`wrist` is not a Table-1 variable",
    );
    refused(
        &args(
            &log("e.jsonl"),
            &[("--evals", "10"), ("--local-evals", "9")],
        ),
        "--evals/--local-evals/--starts",
    );
    // The drive's own options are checked as `fairway drive` checks them (the same code).
    refused(
        &args(&log("f.jsonl"), &[("--linear-solver", "cholesky")]),
        "--linear-solver: unknown linear solver `cholesky`",
    );
    refused(
        &args(&log("g.jsonl"), &[("--aero", "magnus")]),
        "--aero: unknown model `magnus`",
    );
    // A log from a different problem (another number of candidates) is refused, by key.
    let first = log("first.jsonl");
    let small = [("--evals", "4"), ("--local-evals", "0")];
    report(&fairway(&args(&first, &small)));
    let f = first.display().to_string();
    let resume = |extra: &[(&'static str, &'static str)]| {
        let mut c: Vec<(&str, &str)> = small.to_vec();
        c.extend_from_slice(extra);
        c.push(("--resume", &f));
        args(&first, &c)
    };
    refused(
        &resume(&[("--candidates", "8")]),
        "the log is from a different problem (`candidates`)",
    );
    refused(
        &resume(&[("--linear-solver", "dense")]),
        "the log is from a different problem (`linear_solver`)",
    );
    // ... and so is one from other settings.
    refused(&resume(&[("--evals", "6")]), "different settings (`evals`)");
    // An existing log is never overwritten.
    refused(&args(&first, &small), "the file exists");
}

#[test]
fn a_time_limit_ends_the_run_with_its_best_swing() {
    let dir = tempfile::tempdir().unwrap();
    let best = dir.path().join("best.toml");
    let v = report(&fairway(&args(
        &dir.path().join("run.jsonl"),
        &[
            ("--evals", "100000"),
            ("--time-limit", "3s"),
            ("--output", &best.display().to_string()),
        ],
    )));
    assert_eq!(v["stopped_early"], true, "{v}");
    let n = v["evaluations"].as_u64().unwrap();
    assert!(n > 0 && n < 100_000, "{n} drives");
    // Stopped by the limit, the run is over: its best swing is written if it has one.
    assert_eq!(best.exists(), v["drive"].is_object(), "{v}");
}

#[test]
fn ctrl_c_keeps_the_log_writes_no_result_and_the_run_resumes() {
    use nix::sys::signal::{kill, Signal};
    use nix::unistd::Pid;

    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("run.jsonl");
    let best = dir.path().join("best.toml");
    let out = best.display().to_string();
    let a = args(&log, &[("--output", &out)]);
    let child = Command::new(BIN)
        .args(&a)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let began = Instant::now();
    while lines(&log) < 11 {
        assert!(
            began.elapsed() < Duration::from_secs(120),
            "no drives logged"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    kill(Pid::from_raw(child.id() as i32), Signal::SIGINT).unwrap();
    let done = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(1), "{err}");
    assert!(err.contains("continue the run with --resume"), "{err}");
    assert!(!best.exists(), "an interrupted run wrote its result");

    let mut resume = a.clone();
    resume.extend(["--resume".to_string(), log.display().to_string()]);
    let resumed = report(&fairway(&resume));
    let whole = report(&fairway(&args(&dir.path().join("whole.jsonl"), &[])));
    assert_eq!(answer(&resumed), answer(&whole));
    assert!(resumed["reused"].as_u64().unwrap() >= 10);
    assert!(best.exists());
}
