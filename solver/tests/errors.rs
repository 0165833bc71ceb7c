//! Failure paths: every failure is a `SolverError` with context, never an abort or a print.

use fairway_solver::{
    Atol, Callback, CallbackError, Cvode, CvodeOptions, DaeSystem, DenseMatMut, Ida, IdaOptions,
    Mode, OdeSystem, SolverError, Tolerances,
};

/// What the test residual does once `t` passes `after`.
#[derive(Clone, Copy)]
enum Misbehave {
    Nothing,
    Fatal,
    Recoverable,
    Panic,
    NaN,
    FatalJacobian,
    PanicInRoots,
}

/// y' = -y (one unknown) that misbehaves after time `after`.
struct Faulty {
    how: Misbehave,
    after: f64,
}

impl DaeSystem for Faulty {
    fn len(&self) -> usize {
        1
    }
    fn residual(
        &mut self,
        t: f64,
        y: &[f64],
        yp: &[f64],
        r: &mut [f64],
    ) -> Result<(), CallbackError> {
        r[0] = yp[0] + y[0];
        if t > self.after {
            match self.how {
                Misbehave::Fatal => return Err(CallbackError::Fatal),
                Misbehave::Recoverable => return Err(CallbackError::Recoverable),
                Misbehave::Panic => panic!("residual exploded at t = {t}"),
                Misbehave::NaN => r[0] = f64::NAN,
                _ => {}
            }
        }
        Ok(())
    }
    fn has_jacobian(&self) -> bool {
        matches!(self.how, Misbehave::FatalJacobian)
    }
    fn jacobian(
        &mut self,
        t: f64,
        cj: f64,
        _y: &[f64],
        _yp: &[f64],
        j: &mut DenseMatMut<'_>,
    ) -> Result<(), CallbackError> {
        if t > self.after {
            return Err(CallbackError::Fatal);
        }
        j.set(0, 0, 1.0 + cj);
        Ok(())
    }
    fn num_roots(&self) -> usize {
        1
    }
    fn roots(
        &mut self,
        t: f64,
        y: &[f64],
        _yp: &[f64],
        g: &mut [f64],
    ) -> Result<(), CallbackError> {
        if matches!(self.how, Misbehave::PanicInRoots) && t > self.after {
            panic!("root function exploded");
        }
        g[0] = y[0] - 1e-9; // never crosses before t ~ 20
        Ok(())
    }
}

fn ida(how: Misbehave) -> Ida<Faulty> {
    Ida::new(
        Faulty { how, after: 0.5 },
        0.0,
        &[1.0],
        &[-1.0],
        &IdaOptions::default(),
    )
    .unwrap()
}

#[test]
fn fatal_residual_gives_residual_failed() {
    let err = ida(Misbehave::Fatal).solve(1.0, Mode::Normal).unwrap_err();
    match &err {
        SolverError::ResidualFailed {
            t,
            recoverable,
            callback,
            ..
        } => {
            assert!(*t > 0.5 && *t < 1.5, "{err}");
            assert!(!recoverable);
            assert_eq!(*callback, Callback::Residual);
        }
        other => panic!("expected ResidualFailed, got {other:?}"),
    }
    assert!(
        err.to_string().contains("residual callback failed"),
        "{err}"
    );
}

#[test]
fn persistently_recoverable_residual_gives_recoverable_residual_failed() {
    let err = ida(Misbehave::Recoverable)
        .solve(1.0, Mode::Normal)
        .unwrap_err();
    assert!(
        matches!(
            err,
            SolverError::ResidualFailed {
                recoverable: true,
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn panicking_residual_is_caught_and_reported() {
    let mut solver = ida(Misbehave::Panic);
    let err = solver.solve(1.0, Mode::Normal).unwrap_err();
    match &err {
        SolverError::CallbackPanicked {
            t,
            callback,
            message,
        } => {
            assert!(*t > 0.5, "{err}");
            assert_eq!(*callback, Callback::Residual);
            assert!(message.starts_with("residual exploded"), "{message}");
        }
        other => panic!("expected CallbackPanicked, got {other:?}"),
    }
    // The integrator is still usable: back up before the failing time and integrate normally.
    solver.system_mut().how = Misbehave::Nothing;
    solver.reinit(0.0, &[1.0], &[-1.0]).unwrap();
    solver.solve(1.0, Mode::Normal).unwrap();
    assert!((solver.y()[0] - (-1.0f64).exp()).abs() < 1e-4);
}

#[test]
fn panicking_root_function_is_caught() {
    let err = ida(Misbehave::PanicInRoots)
        .solve(1.0, Mode::Normal)
        .unwrap_err();
    assert!(
        matches!(
            err,
            SolverError::CallbackPanicked {
                callback: Callback::Roots,
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn nan_residual_is_reported_as_non_finite_with_the_component() {
    let err = ida(Misbehave::NaN).solve(1.0, Mode::Normal).unwrap_err();
    match err {
        SolverError::NonFinite { what, index, t, .. } => {
            assert_eq!((what, index), ("residual", 0));
            assert!(t > 0.5);
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
}

#[test]
fn failing_jacobian_gives_jacobian_failed() {
    let err = ida(Misbehave::FatalJacobian)
        .solve(1.0, Mode::Normal)
        .unwrap_err();
    assert!(matches!(err, SolverError::JacobianFailed { .. }), "{err:?}");
}

#[test]
fn tiny_max_num_steps_gives_too_much_work_with_the_step_count() {
    let opts = IdaOptions {
        max_num_steps: Some(5),
        ..IdaOptions::default()
    };
    let mut s = Ida::new(
        Faulty {
            how: Misbehave::Nothing,
            after: 0.0,
        },
        0.0,
        &[1.0],
        &[-1.0],
        &opts,
    )
    .unwrap();
    let err = s.solve(10.0, Mode::Normal).unwrap_err();
    match &err {
        SolverError::TooMuchWork { t, steps, message } => {
            assert_eq!(*steps, 5);
            assert!(*t > 0.0 && *t < 10.0);
            assert!(
                message.contains("mxstep"),
                "SUNDIALS message captured: {message}"
            );
        }
        other => panic!("expected TooMuchWork, got {other:?}"),
    }
    assert!(
        err.to_string().contains("max_num_steps"),
        "actionable message: {err}"
    );
}

#[test]
fn bad_inputs_are_rejected_before_reaching_sundials() {
    let f = || Faulty {
        how: Misbehave::Nothing,
        after: 0.0,
    };
    let d = IdaOptions::default();
    let bad = |r: Result<Ida<Faulty>, SolverError>| match r {
        Err(SolverError::BadInput { what }) => what,
        other => panic!("expected BadInput, got {:?}", other.map(|_| ())),
    };
    assert!(bad(Ida::new(f(), 0.0, &[1.0, 2.0], &[0.0], &d)).contains("y0 has length 2"));
    assert!(bad(Ida::new(f(), 0.0, &[1.0], &[], &d)).contains("yp0"));
    assert!(bad(Ida::new(f(), f64::NAN, &[1.0], &[0.0], &d)).contains("t0"));
    assert!(bad(Ida::new(f(), 0.0, &[f64::INFINITY], &[0.0], &d)).contains("y0[0]"));
    let neg = IdaOptions {
        tol: Tolerances {
            rtol: 1e-6,
            atol: Atol::Scalar(-1.0),
        },
        ..d.clone()
    };
    assert!(bad(Ida::new(f(), 0.0, &[1.0], &[0.0], &neg)).contains("atol"));
    let dirs = IdaOptions {
        root_directions: Some(vec![1, 1]),
        ..d.clone()
    };
    assert!(bad(Ida::new(f(), 0.0, &[1.0], &[0.0], &dirs)).contains("root_directions"));
    let order = IdaOptions {
        max_order: Some(9),
        ..d.clone()
    };
    assert!(bad(Ida::new(f(), 0.0, &[1.0], &[0.0], &order)).contains("max_order"));

    let mut s = Ida::new(f(), 0.0, &[1.0], &[-1.0], &d).unwrap();
    assert!(
        matches!(s.calc_ic(1.0), Err(SolverError::BadInput { .. })),
        "needs set_differential"
    );
    assert!(matches!(
        s.set_suppress_alg(true),
        Err(SolverError::BadInput { .. })
    ));
    assert!(matches!(
        s.set_differential(&[true, false]),
        Err(SolverError::BadInput { .. })
    ));
    assert!(matches!(
        s.solve(f64::NAN, Mode::Normal),
        Err(SolverError::BadInput { .. })
    ));
    assert!(matches!(
        s.set_max_step(0.0),
        Err(SolverError::BadInput { .. })
    ));
    assert!(matches!(
        s.reinit(0.0, &[1.0, 1.0], &[0.0]),
        Err(SolverError::BadInput { .. })
    ));
    // tout equal to t0 is SUNDIALS' "too close" input error, surfaced as BadInput with its text.
    match s.solve(0.0, Mode::Normal) {
        Err(SolverError::BadInput { what }) => assert!(what.contains("IDASolve"), "{what}"),
        other => panic!("{other:?}"),
    }
    // The integrator is unharmed by rejected calls.
    s.solve(1.0, Mode::Normal).unwrap();
}

/// y' = -y whose right-hand side panics or fails after t = 0.5.
struct FaultyOde(Misbehave);

impl OdeSystem for FaultyOde {
    fn len(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), CallbackError> {
        ydot[0] = -y[0];
        if t > 0.5 {
            match self.0 {
                Misbehave::Panic => panic!("rhs exploded"),
                Misbehave::Fatal => return Err(CallbackError::Fatal),
                _ => {}
            }
        }
        Ok(())
    }
}

#[test]
fn cvode_failures_are_reported_the_same_way() {
    let d = CvodeOptions::default();
    let mut cv = Cvode::new(FaultyOde(Misbehave::Panic), 0.0, &[1.0], &d).unwrap();
    let err = cv.solve(1.0, Mode::Normal).unwrap_err();
    assert!(
        matches!(
            err,
            SolverError::CallbackPanicked {
                callback: Callback::Rhs,
                ..
            }
        ),
        "{err:?}"
    );

    let mut cv = Cvode::new(FaultyOde(Misbehave::Fatal), 0.0, &[1.0], &d).unwrap();
    let err = cv.solve(1.0, Mode::Normal).unwrap_err();
    assert!(
        matches!(
            err,
            SolverError::ResidualFailed {
                callback: Callback::Rhs,
                recoverable: false,
                ..
            }
        ),
        "{err:?}"
    );

    let opts = CvodeOptions {
        max_num_steps: Some(3),
        ..d.clone()
    };
    let mut cv = Cvode::new(FaultyOde(Misbehave::Nothing), 0.0, &[1.0], &opts).unwrap();
    assert!(matches!(
        cv.solve(100.0, Mode::Normal),
        Err(SolverError::TooMuchWork { steps: 3, .. })
    ));

    assert!(matches!(
        Cvode::new(FaultyOde(Misbehave::Nothing), 0.0, &[1.0, 2.0], &d),
        Err(SolverError::BadInput { .. })
    ));
    let adams13 = CvodeOptions {
        method: fairway_solver::Method::Adams,
        max_order: Some(13),
        ..d
    };
    assert!(matches!(
        Cvode::new(FaultyOde(Misbehave::Nothing), 0.0, &[1.0], &adams13),
        Err(SolverError::BadInput { .. })
    ));
}
