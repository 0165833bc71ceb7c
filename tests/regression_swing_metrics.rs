//! Issue 7, item 8: `fairway swing` computed the top of the backswing, the lowest clubhead point
//! and the tempo over the whole simulated span, so at `--t-end 1.5` the "lowest point" was in
//! the follow-through (1.463 s, tempo 0.91:1). The metrics now come from the swing window
//! (docs/golf-model.md, "Swing metrics") and do not depend on the stop time.

use std::process::Command;

fn metrics(t_end: &str) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_fairway"))
        .args(["swing", "--json", "--t-end", t_end])
        .output()
        .expect("run the fairway binary");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "--t-end {t_end}: {stderr}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON summary");
    v["metrics"].clone()
}

#[test]
fn swing_metrics_are_the_same_at_every_stop_time() {
    let first = metrics("1.1");
    let top = first["top_of_backswing_s"].as_f64().expect("top");
    let low = first["lowest_time_s"].as_f64().expect("lowest point");
    // The paper's swing: the top near 0.7 s, the lowest point in the downswing before 1 s
    // (docs/golf-model.md section 7: 0.681 s and 0.920 s), both well before the 1.1 s stop, so
    // a longer run must not move them.
    assert!(
        (0.6..0.8).contains(&top) && low > top && low < 1.0,
        "{first}"
    );
    for t_end in ["1.5", "3"] {
        assert_eq!(metrics(t_end), first, "--t-end {t_end}");
    }
}

#[test]
fn a_run_that_ends_before_the_swing_window_closes_says_so() {
    let out = Command::new(env!("CARGO_BIN_EXE_fairway"))
        .args(["swing", "--t-end", "0.93"])
        .output()
        .expect("run the fairway binary");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("the run ends at t = 0.93 s before the clubhead rises 0.2 m"),
        "{stderr}"
    );
}
