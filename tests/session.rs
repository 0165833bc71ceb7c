//! `sim::Session`: runs on one reused integrator are the runs `sim::simulate` makes, to the bit
//! (times, rows, events, statistics, the solver's name, the stop), whatever ran on the session
//! before: other parameters, other options, the other integrator family, another linear solver,
//! a failed run. A failing run fails with the same message. And the session creates an
//! integrator only when the kept one cannot serve the run.

use std::path::Path;

use fairway::format::Loader;
use fairway::pipeline::compile_file;
use fairway::sim::{
    integrator_counts, simulate, CompiledModel, LinearSolverChoice, OutputTimes, Session,
    SimOptions, SolverChoice,
};

fn model(path: &str) -> CompiledModel {
    compile_file(&Loader::new(), Path::new(path), None)
        .expect("the model compiles")
        .1
}

/// Everything a run returns, printed: `{:?}` of an `f64` is its shortest round-trip form, so
/// equal text means equal bits.
fn fingerprint(r: &Result<fairway::sim::SimResult, fairway::sim::SimError>) -> String {
    match r {
        Ok(r) => format!(
            "{:?} {:?} {:?} {:?} {:?} {} {:?}",
            r.names, r.times, r.rows, r.events, r.stats, r.solver, r.stopped_by
        ),
        Err(e) => format!("error: {e}"),
    }
}

/// Runs each `(parameters, options)` on one session and checks it against a run of its own.
fn check_sequence(model: &CompiledModel, runs: &[(Vec<f64>, SimOptions)]) {
    let mut session = Session::new(model);
    for (k, (p, opts)) in runs.iter().enumerate() {
        let fresh = fingerprint(&simulate(model, p, opts));
        let reused = fingerprint(&session.simulate(p, opts));
        assert_eq!(reused, fresh, "{}: run {k} differs", model.name());
    }
}

fn with_param(model: &CompiledModel, name: &str, value: f64) -> Vec<f64> {
    let mut set = model.param_set();
    set.set_by_name(name, value).expect("the parameter exists");
    set.values()
}

#[test]
fn bouncing_ball_on_both_families_and_other_parameters() {
    let m = model("models/reference/bouncing_ball.toml");
    let base = SimOptions {
        t_end: 3.0,
        rtol: 1e-10,
        atol: 1e-12,
        output: OutputTimes::Interval(0.01),
        ..SimOptions::default()
    };
    let ida = SimOptions {
        solver: SolverChoice::Ida,
        ..base.clone()
    };
    let loose = SimOptions {
        rtol: 1e-6,
        atol: 1e-8,
        max_step: Some(0.05),
        initial_step: Some(1e-4),
        t_end: 2.0,
        output: OutputTimes::Times(vec![0.3, 1.1, 2.0]),
        ..base.clone()
    };
    let d = m.default_parameters();
    check_sequence(
        &m,
        &[
            (d.clone(), base.clone()),
            (with_param(&m, "e", 0.6), loose.clone()),
            (d.clone(), base.clone()),
            (with_param(&m, "e", 0.6), ida.clone()),
            (d.clone(), ida),
            (d.clone(), loose),
            (d, base),
        ],
    );
}

#[test]
fn robertson_through_dense_and_sparse_lu_and_after_a_failure() {
    let m = model("models/reference/robertson.toml");
    let opts = |linear_solver, max_steps| SimOptions {
        t_end: 4e6,
        rtol: 1e-4,
        atol: 1e-6,
        atol_of: vec![("y1".into(), 1e-8)],
        solver: SolverChoice::Ida,
        linear_solver,
        max_steps,
        output: OutputTimes::Times(vec![0.4, 4.0, 40.0, 400.0, 4e3, 4e4, 4e5, 4e6]),
        ..SimOptions::default()
    };
    let p = m.default_parameters();
    let failing = opts(LinearSolverChoice::Dense, 5);
    let failed = fingerprint(&simulate(&m, &p, &failing));
    assert!(failed.starts_with("error: "), "{failed}");
    check_sequence(
        &m,
        &[
            (p.clone(), opts(LinearSolverChoice::Dense, 100_000)),
            (p.clone(), opts(LinearSolverChoice::Sparse, 100_000)),
            (p.clone(), failing),
            (p.clone(), opts(LinearSolverChoice::Sparse, 100_000)),
            (p, opts(LinearSolverChoice::Dense, 100_000)),
        ],
    );
}

#[test]
fn pendulum_through_cvode_adams_and_bdf() {
    let m = model("models/reference/pendulum.toml");
    let adams = |t_end| SimOptions {
        t_end,
        rtol: 1e-10,
        atol: 1e-12,
        solver: SolverChoice::CvodeAdams,
        output: OutputTimes::Interval(0.01),
        ..SimOptions::default()
    };
    let bdf = SimOptions {
        solver: SolverChoice::CvodeBdf,
        ..adams(3.0)
    };
    let p = m.default_parameters();
    check_sequence(
        &m,
        &[
            (p.clone(), adams(10.0)),
            (with_param(&m, "L", 2.0), adams(4.0)),
            (p.clone(), bdf),
            (p, adams(10.0)),
        ],
    );
}

#[test]
fn a_session_creates_an_integrator_only_when_the_kept_one_cannot_serve() {
    let m = model("models/reference/bouncing_ball.toml");
    let p = m.default_parameters();
    let cvode = SimOptions {
        t_end: 1.0,
        ..SimOptions::default()
    };
    let ida = SimOptions {
        solver: SolverChoice::Ida,
        ..cvode.clone()
    };
    let mut session = Session::new(&m);
    let before = integrator_counts();
    for opts in [&cvode, &cvode, &cvode, &ida, &ida, &cvode] {
        session.simulate(&p, opts).expect("the ball bounces");
    }
    let after = integrator_counts();
    // Created: the first CVODE, IDA, CVODE again; reused: the second and third CVODE runs and
    // the second IDA run. (The bounces' restarts within a run are neither.)
    assert_eq!(after.created - before.created, 3);
    assert_eq!(after.reused - before.reused, 3);
}

#[test]
fn a_session_moves_to_another_thread_and_a_driver_is_shared_by_threads() {
    fn shared<T: Send + Sync>(_: &T) {}
    let m = model("models/reference/bouncing_ball.toml");
    let p = m.default_parameters();
    let opts = SimOptions {
        t_end: 2.0,
        ..SimOptions::default()
    };
    let fresh = fingerprint(&simulate(&m, &p, &opts));
    let mut session = Session::new(&m);
    assert_eq!(fingerprint(&session.simulate(&p, &opts)), fresh);
    // The kept integrator goes with the session (one per thread, no lock), and the model stays
    // shared: a second session runs beside it.
    std::thread::scope(|s| {
        let moved = s.spawn(|| fingerprint(&session.simulate(&p, &opts)));
        let beside = s.spawn(|| fingerprint(&Session::new(&m).simulate(&p, &opts)));
        assert_eq!(moved.join().expect("the thread runs"), fresh);
        assert_eq!(beside.join().expect("the thread runs"), fresh);
    });
    // The drive's types stay shareable by the optimizer's threads.
    let flight = fairway::golf::FlightModel::new(fairway::golf::AeroModel::Calibrated)
        .expect("the flight model compiles");
    shared(&flight);
    shared(&fairway::golf::drive::Driver::new(
        fairway::golf::swing::SwingModel::builtin().expect("the golfer compiles"),
        flight.clone(),
    ));
    let mut flights = flight.session();
    let launch = fairway::golf::Launch::from_monitor(67.0, 0.25, 0.0, 260.0, 0.0);
    let air = fairway::golf::Air::default();
    let here = flights.fly(&launch, &air).expect("the ball flies");
    let there = std::thread::scope(|s| {
        s.spawn(|| flights.fly(&launch, &air).expect("the ball flies"))
            .join()
            .expect("the thread runs")
    });
    assert_eq!(format!("{here:?}"), format!("{there:?}"));
}
