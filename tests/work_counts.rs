//! Pinned integrator work: the step, residual/right-hand-side, Jacobian and failure counts of
//! the reference models with the settings of their model files. A change
//! that makes SUNDIALS work harder (or less hard) on these shows up here in review; when a change
//! alters them on purpose, update the numbers in the same commit and say why.
//!
//! The counts are exact for this build (SUNDIALS 6.4.1 from Debian, x86_64); they depend on
//! floating-point rounding only through the step-size controller, so a change of evaluation
//! order in the compiled tapes may move them by a few steps.

use std::path::Path;

use fairway::format::Loader;
use fairway::pipeline::compile_file;
use fairway::sim::{simulate, OutputTimes, SimOptions, SolverChoice};

/// `(steps, residual or rhs evaluations, Jacobian evaluations, error-test failures,
/// nonlinear-solver failures)`.
type Counts = (u64, u64, u64, u64, u64);

fn counts(path: &str, opts: SimOptions) -> Counts {
    let (_, model) = compile_file(&Loader::new(), Path::new(path), None).expect("compile");
    let r = simulate(&model, &model.default_parameters(), &opts).expect("simulate");
    let s = r.stats;
    (
        s.steps,
        s.residual_evals,
        s.jacobian_evals,
        s.error_test_failures,
        s.nonlinear_failures,
    )
}

#[test]
fn robertson_dae_through_ida() {
    // models/reference/robertson.toml's [simulation]: rtol 1e-4, atol 1e-6 (y1: 1e-8), IDA,
    // the twelve output times of idaRoberts_dns, the DAE kept as written.
    let opts = SimOptions {
        t_end: 4e10,
        rtol: 1e-4,
        atol: 1e-6,
        atol_of: vec![("y1".into(), 1e-8)],
        solver: SolverChoice::Ida,
        output: OutputTimes::Times(vec![
            0.4, 4.0, 40.0, 400.0, 4e3, 4e4, 4e5, 4e6, 4e7, 4e8, 4e9, 4e10,
        ]),
        ..SimOptions::default()
    };
    assert_eq!(
        counts("models/reference/robertson.toml", opts),
        (362, 522, 57, 9, 5)
    );
}

#[test]
fn bouncing_ball_through_cvode_bdf() {
    let opts = SimOptions {
        t_end: 3.0,
        rtol: 1e-10,
        atol: 1e-12,
        output: OutputTimes::Interval(0.01),
        ..SimOptions::default()
    };
    assert_eq!(
        counts("models/reference/bouncing_ball.toml", opts),
        (186, 203, 7, 0, 0)
    );
}

#[test]
fn resistor_network_through_cvode_bdf() {
    let opts = SimOptions {
        t_end: 0.05,
        rtol: 1e-9,
        atol: 1e-12,
        output: OutputTimes::Interval(0.5e-3),
        ..SimOptions::default()
    };
    assert_eq!(
        counts("models/reference/resistor_network.toml", opts),
        (163, 183, 3, 2, 0)
    );
}
