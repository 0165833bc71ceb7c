//! Robertson's stiff kinetics (models/reference/robertson.toml) against SUNDIALS' published run
//! of `examples/ida/serial/idaRoberts_dns.c` and a high-accuracy solution, as a DAE with IDA and
//! as an ODE with CVODE BDF.
//!
//! Reference data: reference-problems §1 (docs/reference-problems.md): the published
//! `idaRoberts_dns.out` of SUNDIALS v7.5.0 (\[idaRoberts_dns]), and a solution computed with IDA
//! and Radau at rtol 1e-12 that agree to at least 10 digits.

mod common;

use common::{assert_abs, assert_rel, compile, series, value_at};
use fairway::sim::{simulate, CompiledModel, OutputTimes, SimOptions, SimResult, SolverChoice};

const DAE_MODEL: &str = "models/reference/robertson.toml";
/// The same equations with `solve_explicit` left on: the conservation law is solved for y3 and
/// the model becomes a two-state ODE.
const ODE_MODEL: &str = "tests/models/robertson_ode.toml";

/// Output times 0.4 * 10^k, k = 0..11, as in the C example.
const TIMES: [f64; 12] = [
    0.4, 4.0, 40.0, 400.0, 4e3, 4e4, 4e5, 4e6, 4e7, 4e8, 4e9, 4e10,
];

/// High-accuracy (y1, y2, y3) at each of `TIMES` (reference-problems §1).
const EXACT: [[f64; 3]; 12] = [
    [9.851721138610e-01, 3.386395378975e-05, 1.479402218521e-02],
    [9.055186785864e-01, 2.240475687585e-05, 9.445891665672e-02],
    [7.158270687226e-01, 9.185534764683e-06, 2.841637457426e-01],
    [4.505186684755e-01, 3.222901441731e-06, 5.494781086230e-01],
    [1.832022577802e-01, 8.942371252983e-07, 8.167968479827e-01],
    [3.898337708662e-02, 1.621768315958e-07, 9.610164607366e-01],
    [4.938274521134e-03, 1.984994088017e-08, 9.950617056289e-01],
    [5.168096015187e-04, 2.068294491330e-09, 9.994831883302e-01],
    [5.203071844346e-05, 2.081335731983e-10, 9.999479690734e-01],
    [5.207702103827e-06, 2.083091559515e-11, 9.999947922771e-01],
    [5.208276611692e-07, 2.083311716707e-12, 9.999994791703e-01],
    [5.208345177001e-08, 2.083338178006e-13, 9.999999479163e-01],
];

/// SUNDIALS' published (y1, y2, y3) of `idaRoberts_dns.out` at the first seven output times
/// (0.4 to 4e5), printed to five digits (reference-problems §1).
const PUBLISHED: [[f64; 3]; 7] = [
    [9.8517e-01, 3.3864e-05, 1.4794e-02],
    [9.0553e-01, 2.2406e-05, 9.4452e-02],
    [7.1579e-01, 9.1838e-06, 2.8420e-01],
    [4.5044e-01, 3.2218e-06, 5.4956e-01],
    [1.8320e-01, 8.9444e-07, 8.1680e-01],
    [3.8992e-02, 1.6221e-07, 9.6101e-01],
    [4.9369e-03, 1.9842e-08, 9.9506e-01],
];

/// Root times of the high-accuracy solution, s.
const T_Y3_ROOT: f64 = 0.26401907818755;
const T_Y1_ROOT: f64 = 2.0795496883e7;

const NAMES: [&str; 3] = ["y1", "y2", "y3"];

fn run(model: &CompiledModel, o: &SimOptions) -> SimResult {
    match simulate(model, &model.default_parameters(), o) {
        Ok(r) => r,
        Err(e) => panic!("{}: {e}", model.name()),
    }
}

/// The C example's settings (also the model file's): rtol 1e-4, atol (1e-8, 1e-6, 1e-6).
fn example_options(solver: SolverChoice) -> SimOptions {
    SimOptions {
        t_start: 0.0,
        t_end: 4e10,
        rtol: 1e-4,
        atol: 1e-6,
        atol_of: vec![("y1".into(), 1e-8)],
        solver,
        output: OutputTimes::Times(TIMES.to_vec()),
        ..SimOptions::default()
    }
}

/// Tight settings. rtol 1e-10 controls every value above atol / rtol. The absolute tolerances
/// sit well below the smallest value checked to 1e-6 relative, so that the relative part
/// governs throughout: y1 falls to 5.2e-8 (atol 1e-18 < 5.2e-8 x 1e-10), y2 to 2.1e-13
/// (atol 1e-24 < 2.1e-13 x 1e-10), and y3 is at least 1e-2 from the first output on
/// (atol 1e-14).
fn tight_options(solver: SolverChoice) -> SimOptions {
    SimOptions {
        rtol: 1e-10,
        atol: 1e-14,
        atol_of: vec![("y1".into(), 1e-18), ("y2".into(), 1e-24)],
        max_steps: 100_000,
        ..example_options(solver)
    }
}

/// The time of the event called `name`.
fn event_time(r: &SimResult, name: &str) -> f64 {
    let hits: Vec<f64> = r
        .events
        .iter()
        .filter(|e| e.name == name)
        .map(|e| e.t)
        .collect();
    assert_eq!(hits.len(), 1, "event `{name}`: {:?}", r.events);
    hits[0]
}

#[test]
fn example_tolerances_are_as_accurate_as_sundials_published_run() {
    let (_, model) = compile(DAE_MODEL);
    let r = run(&model, &example_options(SolverChoice::Ida));
    assert_eq!(r.solver, "ida");
    for (k, published) in PUBLISHED.iter().enumerate() {
        let t = TIMES[k];
        for (j, name) in NAMES.iter().enumerate() {
            let ours = value_at(&r, name, t);
            let exact = EXACT[k][j];
            // At least as accurate as the C example's own run (a factor 3 allows for the
            // different rounding of a residual with other row order and signs), or within
            // 5e-4 relative (five times rtol) where the printed five digits hide its error.
            let bound = (3.0 * (published[j] - exact).abs()).max(5e-4 * exact.abs());
            let err = (ours - exact).abs();
            assert!(
                err <= bound,
                "{name} at t = {t}: {ours:.6e}, exact {exact:.6e}, error {err:.2e} > {bound:.2e}"
            );
        }
    }
    // The root is located to the tolerance of the solution it is a root of: y3 has error
    // ~1e-5 relative near t = 0.26 (rtol 1e-4), and y3' ~ 0.035, so the time is good to 1e-4.
    assert_rel(
        "y3 = 0.01 root",
        event_time(&r, "y3 = 0.01"),
        T_Y3_ROOT,
        1e-4,
    );
    // The conservation law holds at every record (it is solved as an algebraic equation to the
    // Newton tolerance, far below atol 1e-6 of y3).
    let (y1, y2, y3) = (series(&r, "y1"), series(&r, "y2"), series(&r, "y3"));
    for k in 0..r.times.len() {
        let sum = y1[k] + y2[k] + y3[k];
        assert!((sum - 1.0).abs() < 1e-6, "sum {sum} at {}", r.times[k]);
    }
}

/// Checks a tight run against the whole high-accuracy table and both root times. rtol 1e-10
/// with the absolute tolerances above gives a global error of ~1e-8 relative on this problem
/// (the solution is smooth and decays: errors do not grow); 1e-6 leaves the margin that a
/// 12-digit table allows.
fn check_tight(r: &SimResult) {
    for (k, &t) in TIMES.iter().enumerate() {
        for (j, name) in NAMES.iter().enumerate() {
            assert_rel(
                &format!("{name} at t = {t} ({})", r.solver),
                value_at(r, name, t),
                EXACT[k][j],
                1e-6,
            );
        }
    }
    assert_rel(
        "y3 = 0.01 root",
        event_time(r, "y3 = 0.01"),
        T_Y3_ROOT,
        1e-6,
    );
    assert_rel(
        "y1 = 1e-4 root",
        event_time(r, "y1 = 1e-4"),
        T_Y1_ROOT,
        1e-6,
    );
}

#[test]
fn tight_tolerances_reproduce_the_high_accuracy_solution() {
    let (_, model) = compile(DAE_MODEL);
    assert_eq!(model.n_states(), 2);
    assert_eq!(model.slots().len(), 3, "y3 stays an algebraic unknown");
    let r = run(&model, &tight_options(SolverChoice::Ida));
    check_tight(&r);
}

#[test]
fn ode_form_with_cvode_bdf_gives_the_same_answers() {
    let (_, model) = compile(ODE_MODEL);
    assert!(
        model.ode().is_some(),
        "solve_explicit turns the DAE into an ODE"
    );
    assert_eq!(model.slots().len(), 2, "y3 is substituted away");
    let mut o = tight_options(SolverChoice::CvodeBdf);
    o.atol_of.retain(|(n, _)| n != "y3");
    let r = run(&model, &o);
    assert_eq!(r.solver, "cvode-bdf");
    check_tight(&r);

    // At the example tolerances the two forms agree to the tolerance scale. y3 = 1 - y1 - y2 in
    // the ODE form inherits the absolute error of y1 ~ 1, so both are compared in absolute terms:
    // rtol 1e-4 on a total concentration of 1, times 10 for global error growth (measured
    // difference 2.3e-4 at t = 4). y2 is a fast quasi-steady species; it is checked by the
    // tight runs above.
    let (_, dae) = compile(DAE_MODEL);
    let a = run(&dae, &example_options(SolverChoice::Ida));
    let mut o = example_options(SolverChoice::CvodeBdf);
    o.atol_of.retain(|(n, _)| n != "y3");
    let b = run(&model, &o);
    for &t in &TIMES[..7] {
        for name in ["y1", "y3"] {
            let (x, y) = (value_at(&a, name, t), value_at(&b, name, t));
            assert_abs(&format!("{name} at {t}: ODE vs DAE"), y, x, 1e-3);
        }
    }
}
