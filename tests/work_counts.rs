//! Pinned integrator work: the step, residual/right-hand-side, Jacobian and failure counts of
//! the reference models with the settings of their model files. A change
//! that makes SUNDIALS work harder (or less hard) on these shows up here in review; when a change
//! alters them on purpose, update the numbers in the same commit and say why.
//!
//! The counts are exact for this build (SUNDIALS 6.4.1 from Debian, x86_64); they depend on
//! floating-point rounding only through the step-size controller, so a change of evaluation
//! order in the compiled tapes may move them by a few steps.
//!
//! Also pinned: the integrators a whole drive creates and reuses (`sim::Session`).

use std::path::Path;

use fairway::format::Loader;
use fairway::golf::drive::{DriveOptions, Driver, ImpactKind, DEFAULT_CANDIDATES};
use fairway::golf::swing::{table1, SwingModel, CLUB_RIGID};
use fairway::golf::{AeroModel, FlightModel};
use fairway::pipeline::compile_file;
use fairway::sim::{
    integrator_counts, simulate, LinearSolverChoice, OutputTimes, SimOptions, SolverChoice,
};

#[path = "common/ladder.rs"]
mod ladder;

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

#[test]
fn pendulum_through_cvode_adams_without_a_jacobian() {
    // Adams runs use the fixed-point nonlinear solver (sim::run): no Jacobian and no linear
    // setup. Newton with the dense solver, on the same settings, took 633 steps, 791
    // right-hand sides, 12 Jacobians, 36 error-test failures and 0 Newton failures: the
    // fixed-point corrector needs more iterations per step and its convergence limits the step
    // a little, which a cheap right-hand side pays back (the ball flight is 15-27 % faster,
    // docs/performance.md).
    let opts = SimOptions {
        t_end: 10.0,
        rtol: 1e-10,
        atol: 1e-12,
        solver: SolverChoice::CvodeAdams,
        output: OutputTimes::Interval(0.01),
        ..SimOptions::default()
    };
    assert_eq!(
        counts("models/reference/pendulum.toml", opts),
        (754, 1218, 0, 33, 0)
    );
}

#[test]
fn rc_ladder_through_cvode_bdf_dense_and_sparse() {
    // The 50-segment ladder of tests/common/ladder.rs to 0.5 ms: KLU factorises the same
    // matrices as dense LU, so both take the same steps.
    let n = 50;
    let path = ladder::ladder_path(n);
    let loader = Loader::new().embed(
        path.clone(),
        Box::leak(ladder::ladder_toml(n).into_boxed_str()),
    );
    let (_, model) = compile_file(&loader, &path, None).expect("compile");
    let run = |linear_solver| {
        let opts = SimOptions {
            t_end: 0.5e-3,
            output: OutputTimes::Interval(1e-5),
            linear_solver,
            ..SimOptions::default()
        };
        let s = simulate(&model, &model.default_parameters(), &opts)
            .expect("simulate")
            .stats;
        (
            s.steps,
            s.residual_evals,
            s.jacobian_evals,
            s.error_test_failures,
            s.nonlinear_failures,
        )
    };
    assert_eq!(run(LinearSolverChoice::Dense), (198, 228, 4, 2, 0));
    assert_eq!(run(LinearSolverChoice::Sparse), (198, 228, 4, 2, 0));
}

#[test]
fn a_drive_creates_one_integrator_per_model_and_reuses_it_for_every_candidate() {
    // The Table-1 drive with the rigid club (the quick one), 16 candidates, counted on this
    // thread (integrator_counts). Each candidate is struck (the volumetric impact) and every
    // one that launches upward is flown; before the sessions of golf::drive a drive created
    // 1 + 16 + (flights) integrators and reused none.
    let club = Path::new(CLUB_RIGID);
    let driver = Driver::new(
        SwingModel::new(None, Some(club)).expect("the golfer compiles"),
        FlightModel::new(AeroModel::Calibrated).expect("the flight model compiles"),
    )
    .with_volumetric_club(Some(club));
    let file = table1().expect("the built-in swing file reads");
    for impact in [ImpactKind::Volumetric, ImpactKind::Momentum] {
        let opts = DriveOptions {
            impact,
            ..DriveOptions::default()
        };
        let before = integrator_counts();
        let d = driver
            .drive(&file, &driver.swing_model().params(), &opts)
            .expect("the drive runs");
        let after = integrator_counts();
        let struck = d.candidates.len() as u64;
        let flown = d.candidates.iter().filter(|c| c.shot.is_some()).count() as u64;
        assert_eq!(struck, DEFAULT_CANDIDATES as u64);
        assert!(flown > 1, "{impact:?}: {flown} flights");
        let (created, reused) = (after.created - before.created, after.reused - before.reused);
        match impact {
            // The swing, the impacts' and the flights' integrators.
            ImpactKind::Volumetric => assert_eq!((created, reused), (3, struck - 1 + flown - 1)),
            // The momentum impact is a formula: the swing's and the flights'.
            ImpactKind::Momentum => assert_eq!((created, reused), (2, flown - 1)),
        }
    }
}
