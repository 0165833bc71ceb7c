//! Algebraic loops: tearing solves linear loops outright and leaves nonlinear ones to the
//! integrator with as few unknowns as possible; either way the physics must come out right.

use std::path::Path;

use fairway::flatten::Redeclare;
use fairway::format::Loader;
use fairway::model::Location;
use fairway::pipeline::{compile_file_with, CompileOptions};
use fairway::reduce::Verdict;
use fairway::sim::{simulate, OutputTimes, SimOptions};

fn options(t_end: f64) -> SimOptions {
    SimOptions {
        t_end,
        rtol: 1e-9,
        atol: 1e-12,
        output: OutputTimes::Interval(t_end / 100.0),
        ..SimOptions::default()
    }
}

#[test]
fn a_linear_loop_is_solved_and_matches_the_thevenin_equivalent() {
    let (_, model) = compile_file_with(
        &Loader::new(),
        Path::new("models/reference/resistor_network.toml"),
        &CompileOptions::default(),
    )
    .expect("compile");
    assert_eq!(
        model.report().verdict,
        Verdict::Ode,
        "the linear loop should be solved symbolically"
    );
    assert_eq!(model.report().torn, 0);
    let r = simulate(&model, &model.default_parameters(), &options(0.05)).expect("simulate");
    // V_th = 12 V * 300/400 = 9 V, R_th = 25 + 100*300/400 = 100 ohm, tau = R_th C = 10 ms.
    let (v_th, tau) = (9.0, 100.0 * 100e-6);
    for (t, v) in r.times.iter().zip(r.series("c.v").expect("c.v")) {
        let exact = v_th * (1.0 - (-t / tau).exp());
        // rtol 1e-9 on a smooth exponential over five time constants: error far below 1e-7 V.
        assert!((v - exact).abs() < 1e-7, "t = {t}: {v} vs {exact}");
    }
}

#[test]
fn a_nonlinear_loop_is_torn_to_one_unknown_and_obeys_kirchhoff() {
    let opts = CompileOptions {
        root: None,
        redeclare: vec![Redeclare {
            path: "r2".into(),
            type_name: "CubicResistor".into(),
            loc: Location::builtin("test"),
        }],
    };
    let (_, model) = compile_file_with(
        &Loader::new(),
        Path::new("tests/models/cubic_network.toml"),
        &opts,
    )
    .expect("compile");
    assert_eq!(
        model.report().torn,
        1,
        "one tearing variable for the nonlinear loop"
    );
    assert_eq!(model.slots().len(), 2, "the state c.v and one torn unknown");
    let r = simulate(&model, &model.default_parameters(), &options(0.2)).expect("simulate");
    let get = |n: &str| r.series(n).unwrap_or_else(|| panic!("{n} recorded"));
    let (i1, i2, i3) = (get("r1.i"), get("r2.i"), get("r3.i"));
    let (va, v2) = (get("r1.n.v"), get("r2.v"));
    for k in 0..r.times.len() {
        // Kirchhoff's current law at node a, and the cubic law of r2, to the solver tolerance.
        assert!(
            (i1[k] - i2[k] - i3[k]).abs() < 1e-9,
            "KCL at t = {}",
            r.times[k]
        );
        assert!((v2[k] - (300.0 * i2[k] + 2e4 * i2[k].powi(3))).abs() < 1e-7);
        assert!((va[k] - v2[k]).abs() < 1e-12);
    }
    // Steady state (20 time constants of the linear circuit): no current in r3, so v_C = v_a
    // where (12 - v_a)/100 = i and v_a = 300 i + 2e4 i^3. Bisection on i in [0, 0.12].
    let f = |i: f64| (12.0 - (300.0 * i + 2e4 * i.powi(3))) / 100.0 - i;
    let (mut lo, mut hi) = (0.0, 0.12);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let i = 0.5 * (lo + hi);
    let v_ss = 300.0 * i + 2e4 * i.powi(3);
    let v_end = r.final_value("c.v").expect("c.v");
    // After 20 (linearised) time constants the transient is below e^-20 ~ 2e-9 of the step.
    assert!(
        (v_end - v_ss).abs() < 1e-6,
        "{v_end} vs steady state {v_ss}"
    );
}
