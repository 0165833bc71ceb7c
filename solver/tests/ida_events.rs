//! IDA on small DAEs with closed-form solutions: consistent initialisation, dense output, events
//! with reinitialisation, and the stop time.

use fairway_solver::{
    Atol, CallbackError, DaeSystem, Ida, IdaOptions, Mode, StepOutcome, Tolerances,
};

/// Standard acceleration of gravity, m/s^2 (3rd CGPM 1901; ISO 80000-3).
const G: f64 = 9.80665;

fn tight() -> IdaOptions {
    IdaOptions {
        tol: Tolerances {
            rtol: 1e-10,
            atol: Atol::Scalar(1e-12),
        },
        max_num_steps: Some(100_000),
        ..IdaOptions::default()
    }
}

/// Decay with an algebraic companion: y0' = -y0, 0 = y1 - 2 y0.
/// Solution from y0(0) = 1: y0 = exp(-t), y1 = 2 exp(-t).
struct DecayPair;

impl DaeSystem for DecayPair {
    fn len(&self) -> usize {
        2
    }
    fn residual(
        &mut self,
        _t: f64,
        y: &[f64],
        yp: &[f64],
        r: &mut [f64],
    ) -> Result<(), CallbackError> {
        r[0] = yp[0] + y[0];
        r[1] = y[1] - 2.0 * y[0];
        Ok(())
    }
}

#[test]
fn calc_ic_repairs_inconsistent_algebraic_values_and_derivatives() {
    // y1 and y0' are wrong on purpose; only y0 = 1 is trusted.
    let mut ida = Ida::new(DecayPair, 0.0, &[1.0, 0.0], &[0.0, 0.0], &tight()).unwrap();
    ida.set_differential(&[true, false]).unwrap();
    ida.calc_ic(0.1).unwrap();
    assert!(
        (ida.y()[0] - 1.0).abs() < 1e-12,
        "differential value kept: {:?}",
        ida.y()
    );
    assert!(
        (ida.y()[1] - 2.0).abs() < 1e-8,
        "algebraic value solved: {:?}",
        ida.y()
    );
    assert!(
        (ida.yp()[0] + 1.0).abs() < 1e-8,
        "derivative solved: {:?}",
        ida.yp()
    );
    assert_eq!(ida.t(), 0.0);
    ida.set_suppress_alg(true).unwrap();
    ida.solve(3.0, Mode::Normal).unwrap();
    let e = (-3.0f64).exp();
    // rtol 1e-10 over three time constants: global error far below 1e-6.
    assert!((ida.y()[0] - e).abs() < 1e-6 && (ida.y()[1] - 2.0 * e).abs() < 1e-6);
}

/// An algebraic equation without a real solution: y0' = -y0, 0 = y1^2 + 1.
struct Impossible;

impl DaeSystem for Impossible {
    fn len(&self) -> usize {
        2
    }
    fn residual(
        &mut self,
        _t: f64,
        y: &[f64],
        yp: &[f64],
        r: &mut [f64],
    ) -> Result<(), CallbackError> {
        r[0] = yp[0] + y[0];
        r[1] = y[1] * y[1] + 1.0;
        Ok(())
    }
}

#[test]
fn calc_ic_without_a_consistent_point_gives_initial_condition_failed() {
    let mut ida = Ida::new(Impossible, 0.0, &[1.0, 0.5], &[0.0, 0.0], &tight()).unwrap();
    ida.set_differential(&[true, false]).unwrap();
    match ida.calc_ic(0.1) {
        Err(fairway_solver::SolverError::InitialConditionFailed { code, t, message }) => {
            assert!(code < 0);
            assert_eq!(t, 0.0);
            assert!(
                message.contains("IDACalcIC"),
                "SUNDIALS message captured: {message}"
            );
        }
        other => panic!("expected InitialConditionFailed, got {other:?}"),
    }
}

#[test]
fn dky_matches_the_analytic_solution_inside_the_last_step() {
    let mut ida = Ida::new(DecayPair, 0.0, &[1.0, 2.0], &[-1.0, 0.0], &tight()).unwrap();
    while ida.t() < 0.7 {
        ida.solve(5.0, Mode::OneStep).unwrap();
    }
    let tm = ida.t() - 0.3 * ida.stats().last_step;
    let (mut y, mut yd) = ([0.0; 2], [0.0; 2]);
    ida.dky(tm, 0, &mut y).unwrap();
    ida.dky(tm, 1, &mut yd).unwrap();
    let e = (-tm).exp();
    assert!(
        (y[0] - e).abs() < 1e-8 && (y[1] - 2.0 * e).abs() < 1e-8,
        "{y:?} vs {e}"
    );
    assert!((yd[0] + e).abs() < 1e-6, "{yd:?}");
    let err = ida.dky(ida.t() + 1.0, 0, &mut y).unwrap_err();
    assert!(
        matches!(err, fairway_solver::SolverError::BadInput { .. }),
        "{err}"
    );
}

/// A ball as a DAE with an algebraic kinetic-energy variable (to exercise the algebraic part
/// through events): h' = v, v' = -g, 0 = k - v^2 / 2. Root h = 0 (falling).
struct Ball;

impl DaeSystem for Ball {
    fn len(&self) -> usize {
        3
    }
    fn residual(
        &mut self,
        _t: f64,
        y: &[f64],
        yp: &[f64],
        r: &mut [f64],
    ) -> Result<(), CallbackError> {
        r[0] = yp[0] - y[1];
        r[1] = yp[1] + G;
        r[2] = y[2] - 0.5 * y[1] * y[1];
        Ok(())
    }
    fn num_roots(&self) -> usize {
        1
    }
    fn roots(
        &mut self,
        _t: f64,
        y: &[f64],
        _yp: &[f64],
        g: &mut [f64],
    ) -> Result<(), CallbackError> {
        g[0] = y[0];
        Ok(())
    }
}

#[test]
fn bouncing_ball_continues_correctly_after_reinit() {
    let (h0, e) = (2.0, 0.7);
    let opts = IdaOptions {
        root_directions: Some(vec![-1]),
        ..tight()
    };
    let mut ida = Ida::new(Ball, 0.0, &[h0, 0.0, 0.0], &[0.0, -G, 0.0], &opts).unwrap();
    ida.set_differential(&[true, true, false]).unwrap();
    let t1 = (2.0 * h0 / G).sqrt();
    let (mut expected_t, mut speed) = (t1, G * t1);
    for bounce in 0..4 {
        let StepOutcome::Root { t, which } = ida.solve(20.0, Mode::Normal).unwrap() else {
            panic!("bounce {bounce}: expected a root");
        };
        assert_eq!(which, vec![-1]);
        assert!(
            (t - expected_t).abs() < 1e-7,
            "bounce {bounce}: {t} vs {expected_t}"
        );
        let v = ida.y()[1];
        assert!((v + speed).abs() < 1e-6, "bounce {bounce}: v = {v}");
        assert!(
            (ida.y()[2] - 0.5 * v * v).abs() < 1e-6,
            "algebraic k consistent"
        );
        // v := -e v; k follows; the derivatives are consistent by construction.
        let vn = -e * v;
        ida.reinit(t, &[0.0, vn, 0.5 * vn * vn], &[vn, -G, 0.0])
            .unwrap();
        speed *= e;
        expected_t += 2.0 * speed / G;
    }
    // Between bounces: the apex of the next flight is at height speed^2 / (2 g).
    let apex_t = expected_t - speed / G;
    assert_eq!(
        ida.solve(apex_t, Mode::Normal).unwrap(),
        StepOutcome::Reached { t: apex_t }
    );
    assert!(
        (ida.y()[0] - speed * speed / (2.0 * G)).abs() < 1e-6,
        "{:?}",
        ida.y()
    );
}

#[test]
fn stop_time_is_honoured_then_cleared() {
    let mut ida = Ida::new(DecayPair, 0.0, &[1.0, 2.0], &[-1.0, 0.0], &tight()).unwrap();
    ida.set_stop_time(0.25).unwrap();
    assert_eq!(
        ida.solve(1.0, Mode::Normal).unwrap(),
        StepOutcome::StopTime { t: 0.25 }
    );
    assert!((ida.y()[0] - (-0.25f64).exp()).abs() < 1e-8);
    assert_eq!(
        ida.solve(1.0, Mode::Normal).unwrap(),
        StepOutcome::Reached { t: 1.0 }
    );
    assert!((ida.y()[0] - (-1.0f64).exp()).abs() < 1e-8);
}

#[test]
fn into_system_and_system_mut_give_the_system_back() {
    struct Counting(usize);
    impl DaeSystem for Counting {
        fn len(&self) -> usize {
            1
        }
        fn residual(
            &mut self,
            _t: f64,
            y: &[f64],
            yp: &[f64],
            r: &mut [f64],
        ) -> Result<(), CallbackError> {
            self.0 += 1;
            r[0] = yp[0] - y[0];
            Ok(())
        }
    }
    let mut ida = Ida::new(Counting(0), 0.0, &[1.0], &[1.0], &IdaOptions::default()).unwrap();
    ida.solve(1.0, Mode::Normal).unwrap();
    // Every call is counted by IDA either as an integrator or a difference-quotient evaluation.
    let total =
        |ida: &Ida<Counting>| ida.stats().residual_evals + ida.stats().jacobian_residual_evals;
    let evals = total(&ida);
    assert_eq!(ida.system().0 as u64, evals);
    ida.system_mut().0 = 0;
    ida.solve(2.0, Mode::Normal).unwrap();
    let more = total(&ida) - evals;
    assert_eq!(ida.into_system().0 as u64, more);
}

#[test]
fn integrators_are_send() {
    fn assert_send<T: Send>() {}
    assert_send::<Ida<DecayPair>>();
    assert_send::<fairway_solver::Cvode<NoopOde>>();
}

struct NoopOde;
impl fairway_solver::OdeSystem for NoopOde {
    fn len(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, _y: &[f64], ydot: &mut [f64]) -> Result<(), CallbackError> {
        ydot[0] = 0.0;
        Ok(())
    }
}
