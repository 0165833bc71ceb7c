//! Issue 7, item 8: a model without states simulates, and `fairway check` says what it is.
//! `x^2 + x = c t` stays an algebraic unknown for IDA; `2 x = c t, y = x^2` is solved
//! explicitly and has no integrator unknown at all. Both must match their analytic solutions.

mod common;

use std::process::Command;

use common::compile;
use fairway::reduce::Verdict;
use fairway::sim::{simulate, OutputTimes, SimOptions, SolverChoice};

fn options(solver: SolverChoice) -> SimOptions {
    SimOptions {
        t_end: 2.0,
        // (With atol well below 1e-8 IDA fails its first error test: it starts the algebraic
        // unknown's derivative at zero, far from dx/dt = 1; docs/model-format.md, Limitations.)
        rtol: 1e-8,
        atol: 1e-8,
        solver,
        output: OutputTimes::Interval(0.25),
        ..SimOptions::default()
    }
}

#[test]
fn an_algebraic_model_follows_its_root() {
    let (_, model) = compile("tests/models/no_states.toml");
    assert_eq!(model.report().states, 0);
    assert_eq!(model.report().verdict, Verdict::IndexOneDae);
    let p = model.default_parameters();
    let r = simulate(&model, &p, &options(SolverChoice::Auto)).expect("simulates");
    let x = r.series("x").expect("x recorded");
    assert!(r.times.len() >= 9);
    for (t, x) in r.times.iter().zip(&x) {
        let exact = ((1.0 + 4.0 * t).sqrt() - 1.0) / 2.0;
        assert!((x - exact).abs() < 1e-7, "x({t}) = {x}, exact {exact}");
    }
}

#[test]
fn an_explicit_model_without_unknowns_simulates_with_either_integrator() {
    let (_, model) = compile("tests/models/no_states_explicit.toml");
    assert_eq!(model.report().verdict, Verdict::Explicit);
    assert_eq!(model.report().residuals, 0);
    let p = model.default_parameters();
    for solver in [
        SolverChoice::Auto,
        SolverChoice::Ida,
        SolverChoice::CvodeAdams,
    ] {
        let r = simulate(&model, &p, &options(solver)).expect("simulates");
        assert_eq!(r.times.last().copied(), Some(2.0), "{solver:?}");
        let (x, y) = (r.series("x").expect("x"), r.series("y").expect("y"));
        for ((t, x), y) in r.times.iter().zip(&x).zip(&y) {
            assert!((x - t / 2.0).abs() < 1e-12, "{solver:?}: x({t}) = {x}");
            assert!((y - t * t / 4.0).abs() < 1e-12, "{solver:?}: y({t}) = {y}");
        }
        // Only the model's variables are recorded, not the integrator's placeholder.
        assert_eq!(r.names, ["x", "y"]);
    }
}

#[test]
fn check_and_simulate_agree_on_a_model_without_states() {
    let bin = env!("CARGO_BIN_EXE_fairway");
    let dir = env!("CARGO_MANIFEST_DIR");
    let check = Command::new(bin)
        .args(["check", "tests/models/no_states_explicit.toml"])
        .current_dir(dir)
        .output()
        .expect("run check");
    let text = String::from_utf8_lossy(&check.stdout);
    assert!(check.status.success(), "{text}");
    assert!(text.contains("explicit (no states"), "{text}");
    assert!(!text.contains("ODE"), "{text}");
    let sim = Command::new(bin)
        .args([
            "simulate",
            "tests/models/no_states_explicit.toml",
            "--t-end",
            "2",
        ])
        .current_dir(dir)
        .output()
        .expect("run simulate");
    let out = String::from_utf8_lossy(&sim.stdout);
    assert!(
        sim.status.success(),
        "{}",
        String::from_utf8_lossy(&sim.stderr)
    );
    assert!(out.contains("x = 1\n"), "{out}");
    assert!(out.contains("y = 1\n"), "{out}");
}
