//! The same trajectories with each linear solver (dense, band, sparse KLU) on the reference
//! problems: Robertson's kinetics through IDA, the RC ladder through CVODE BDF, and the golfer's
//! Table-1 swing through IDA.
//!
//! Every solver is handed the same iteration matrix (the compiled Jacobian's values), so the runs
//! differ only by the round-off of their factorisations; where the problem amplifies that
//! round-off into different step-size decisions, the runs still carry the same global error.

mod common;
#[path = "common/ladder.rs"]
mod ladder;

use common::{compile, tolerance_units};
use fairway::format::Loader;
use fairway::pipeline::compile_file;
use fairway::sim::{
    simulate, LinearSolverChoice, OutputTimes, RestartPolicy, SimOptions, SimResult, SolverChoice,
};

const SOLVERS: [LinearSolverChoice; 3] = [
    LinearSolverChoice::Dense,
    LinearSolverChoice::Band,
    LinearSolverChoice::Sparse,
];

#[test]
fn robertson_through_ida_with_each_linear_solver() {
    let (_, model) = compile("models/reference/robertson.toml");
    let times = vec![
        0.4, 4.0, 40.0, 400.0, 4e3, 4e4, 4e5, 4e6, 4e7, 4e8, 4e9, 4e10,
    ];
    let opts = |ls, scale: f64| SimOptions {
        t_end: 4e10,
        rtol: 1e-4 * scale,
        atol: 1e-6 * scale,
        atol_of: vec![("y1".into(), 1e-8 * scale)],
        solver: SolverChoice::Ida,
        linear_solver: ls,
        max_steps: 100_000,
        output: OutputTimes::Times(times.clone()),
        ..SimOptions::default()
    };
    let p = model.default_parameters();
    let run = |ls, scale| simulate(&model, &p, &opts(ls, scale)).expect("robertson simulates");
    // The reference: tolerances a million times tighter.
    let exact = run(LinearSolverChoice::Dense, 1e-6);
    let names = ["y1", "y2", "y3"];
    let dense = tolerance_units(
        &run(LinearSolverChoice::Dense, 1.0),
        &exact,
        &names,
        (1e-4, 1e-8),
        false,
    );
    for ls in SOLVERS {
        let r = run(ls, 1.0);
        // Robertson amplifies round-off into moved step-size decisions, so the runs are not
        // equal to the bit; each carries the dense run's global error (its distance from the
        // reference, in tolerance units at the model's rtol 1e-4 and smallest atol 1e-8) plus at
        // most one unit for the local errors the moved steps commit differently.
        let w = tolerance_units(&r, &exact, &names, (1e-4, 1e-8), false);
        assert!(w <= dense + 1.0, "{}: {w} units (dense {dense})", ls.name());
    }
}

#[test]
fn rc_ladder_through_cvode_with_each_linear_solver() {
    let n = 50;
    let path = ladder::ladder_path(n);
    let toml: &'static str = Box::leak(ladder::ladder_toml(n).into_boxed_str());
    let loader = Loader::new().embed(path.clone(), toml);
    let (_, model) = compile_file(&loader, &path, None).expect("ladder compiles");
    let p = model.default_parameters();
    let t_end = 0.5e-3;
    let mut runs = Vec::new();
    for ls in SOLVERS {
        let opts = SimOptions {
            t_end,
            output: OutputTimes::Interval(t_end / 50.0),
            linear_solver: ls,
            ..SimOptions::default()
        };
        let r = simulate(&model, &p, &opts).expect("ladder simulates");
        assert_eq!(r.solver, "cvode-bdf");
        // The default rtol 1e-6 over a few hundred steps: the exact modal solution to 1e-5 V
        // (1e-5 of the source), far below what a wrong matrix entry would cost.
        for j in [1, n / 2, n] {
            let got = r.final_value(&format!("c{j}.v")).expect("recorded");
            let want = ladder::ladder_exact(n, j, t_end);
            assert!(
                (got - want).abs() < 1e-5,
                "{}: c{j}.v = {got}, exact {want}",
                ls.name()
            );
        }
        runs.push(r);
    }
    let names: Vec<String> = (1..=n).map(|j| format!("c{j}.v")).collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    for (ls, r) in SOLVERS.iter().zip(&runs).skip(1) {
        // The ladder is well conditioned: the factorisations' round-off (1e-15) stays far
        // inside one tolerance unit (rtol 1e-6, atol 1e-8) of the dense run at every output.
        let w = tolerance_units(&runs[0], r, &names, (1e-6, 1e-8), false);
        assert!(w < 1.0, "{}: {w} tolerance units from dense", ls.name());
    }
}

#[test]
fn golfer_table1_swing_with_each_linear_solver() {
    let golfer = common::Table1Golfer::new();
    let policy = RestartPolicy::AtDiscontinuities;
    let runs: Vec<SimResult> = SOLVERS
        .iter()
        .map(|&ls| golfer.run((1e-8, 1e-10), ls, policy))
        .collect();
    // A reference a thousand times tighter (rtol 1e-11; IDA's initialisation fails at 1e-12).
    let reference = golfer.run((1e-11, 1e-13), LinearSolverChoice::Dense, policy);
    let states = common::Table1Golfer::joint_states();
    let names: Vec<&str> = states.iter().map(String::as_str).collect();
    // The global error of an rtol 1e-8 swing, in tolerance units of each variable's peak (up to
    // 30 rad/s): measured 126-297 units against the reference, with either restart policy
    // (docs/performance.md, "Restarts only at discontinuities"), since errors accumulate over
    // some 4,000 steps and the turf's and the generators' switches. Every solver's run must
    // carry no more than twice that; two runs whose round-off differs then differ by at most
    // the sum of their errors.
    for (ls, r) in SOLVERS.iter().zip(&runs) {
        let e = tolerance_units(&reference, r, &names, (1e-8, 1e-10), true);
        assert!(
            e < 600.0,
            "{}: {e} tolerance units from the reference",
            ls.name()
        );
    }
    for (ls, r) in SOLVERS.iter().zip(&runs).skip(1) {
        let w = tolerance_units(&runs[0], r, &names, (1e-8, 1e-10), true);
        assert!(w < 1200.0, "{}: {w} tolerance units from dense", ls.name());
        let (a, b) = (runs[0].stats.steps as f64, r.stats.steps as f64);
        assert!(
            (a - b).abs() < 0.02 * a,
            "{}: {b} steps against {a}",
            ls.name()
        );
    }
}
