//! Bouncing ball (models/reference/bouncing_ball.toml): event times against the closed-form
//! bounce sequence, the restitution law at each re-initialisation, and parameter changes through
//! the Rust API.

mod common;

use common::{assert_rel, compile, options, repo_path, series};
use fairway::sim::{simulate, CompiledModel, OutputTimes, SimResult};

const MODEL: &str = "models/reference/bouncing_ball.toml";

/// Standard gravity, m/s^2 (CGPM 1901, as in the model file).
const G: f64 = 9.80665;
/// Drop height of the model file, m.
const H0: f64 = 1.0;

/// The first `n` bounce times of a ball dropped from rest at `h0` with restitution `e`: free fall
/// to t_1 = sqrt(2 h0 / g); the k-th bounce leaves with speed e^k sqrt(2 g h0), so the flight to
/// the next takes 2 e^k sqrt(2 g h0) / g.
fn bounce_times(n: usize, e: f64, h0: f64) -> Vec<f64> {
    let mut t = vec![(2.0 * h0 / G).sqrt()];
    for k in 1..n {
        let flight = 2.0 * e.powi(k as i32) * (2.0 * G * h0).sqrt() / G;
        t.push(t[k - 1] + flight);
    }
    t
}

/// The file's tolerances (rtol 1e-10, atol 1e-12), 10 ms outputs.
fn run(model: &CompiledModel, p: &[f64], t_end: f64) -> SimResult {
    let o = options(t_end, 1e-10, 1e-12, OutputTimes::Interval(0.01));
    match simulate(model, p, &o) {
        Ok(r) => r,
        Err(e) => panic!("{MODEL}: {e}"),
    }
}

/// Between impacts h is a quadratic in t, which BDF of order >= 2 integrates exactly, so the
/// event times are limited by the integrator's tolerance (rtol 1e-10) and root location; errors
/// carried from one bounce to the next (the post-impact speed inherits the pre-impact error)
/// grow them to at most ~100 x rtol = 1e-8 relative after five bounces.
const TIME_TOL: f64 = 1e-8;

/// Checks the first five bounces of `r` against the closed form for restitution `e`: times,
/// impact speed e^(k-1) sqrt(2 g h0), and the reinit v+ = -e v-.
fn check_bounces(r: &SimResult, e: f64, h0: f64) {
    assert!(r.events.len() >= 5, "only {} bounces", r.events.len());
    let expected = bounce_times(5, e, h0);
    let v = series(r, "v");
    let h = series(r, "h");
    for (k, (ev, &t_exact)) in r.events.iter().zip(&expected).enumerate() {
        assert_eq!(ev.name, "bounce");
        assert_rel(&format!("bounce {} time", k + 1), ev.t, t_exact, TIME_TOL);
        // An event with a re-initialisation is recorded twice at its time: before and after.
        let i = r
            .times
            .iter()
            .position(|&t| t == ev.t)
            .unwrap_or_else(|| panic!("bounce {} at {} not recorded", k + 1, ev.t));
        assert_eq!(r.times[i + 1], ev.t, "second record of bounce {}", k + 1);
        let (v_before, v_after) = (v[i], v[i + 1]);
        // Impact speed from energy conservation of the flight before it.
        let impact = e.powi(k as i32) * (2.0 * G * h0).sqrt();
        assert_rel(
            &format!("impact speed {}", k + 1),
            -v_before,
            impact,
            TIME_TOL,
        );
        // The reinit evaluates -e*v from the pre-event value: exact up to one rounding.
        assert_rel(
            &format!("speed after bounce {}", k + 1),
            v_after,
            -e * v_before,
            4.0 * f64::EPSILON,
        );
        // At the root h is zero to the root finder's precision (~ |v| x time tolerance).
        assert!(h[i].abs() < 1e-8, "h at bounce {} is {}", k + 1, h[i]);
    }
}

#[test]
fn bounce_times_and_restitution_match_the_closed_form() {
    let (_, model) = compile(MODEL);
    let r = run(&model, &model.default_parameters(), 3.0);
    // 3 s holds six bounces for e = 0.8 (t_6 = 2.8806 s).
    assert_eq!(r.events.len(), 6, "events: {:?}", r.events);
    check_bounces(&r, 0.8, H0);
    assert_eq!(r.stopped_by, None);
    assert_eq!(*r.times.last().expect("records"), 3.0);
}

#[test]
fn changed_parameters_move_the_bounces_as_predicted() {
    let (_, model) = compile(MODEL);
    let e = model.param_id("e").expect("parameter e");
    let h0 = model.param_id("h0").expect("parameter h0");
    // e = 0.5: bounces accumulate at 3 t_1 = 1.3548 s (Zeno); 1.31 s holds exactly five, so the
    // run stays clear of the accumulation point that no event-driven integrator can pass.
    let r = run(
        &model,
        &model.param_set().set(e, 0.5).expect("settable").values(),
        1.31,
    );
    assert_eq!(r.events.len(), 5, "events: {:?}", r.events);
    check_bounces(&r, 0.5, H0);
    // h0 = 2 m changes the start value h(0) = h0 as well (start values are expressions); the
    // bounces stretch by sqrt(2), so the fifth comes at 3.65 s.
    let r = run(
        &model,
        &model.param_set().set(h0, 2.0).expect("settable").values(),
        4.0,
    );
    assert_rel("h(0)", series(&r, "h")[0], 2.0, 0.0);
    check_bounces(&r, 0.8, 2.0);
}

#[test]
fn cli_set_changes_the_bounces_as_predicted() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_fairway"))
        .arg("simulate")
        .arg(repo_path(MODEL))
        .args(["--set", "e=0.5", "--t-end", "1.31", "--json"])
        .output()
        .expect("run fairway");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    let times: Vec<f64> = json["events"]
        .as_array()
        .expect("events array")
        .iter()
        .map(|e| e["t"].as_f64().expect("event time"))
        .collect();
    let expected = bounce_times(5, 0.5, H0);
    assert_eq!(times.len(), 5, "events: {times:?}");
    for (k, (&t, &t_exact)) in times.iter().zip(&expected).enumerate() {
        // JSON numbers round-trip f64 exactly, so the same tolerance as the API run applies.
        assert_rel(&format!("CLI bounce {}", k + 1), t, t_exact, TIME_TOL);
    }
}
