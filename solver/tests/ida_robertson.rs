//! Robertson's chemical kinetics as an index-1 DAE, exactly as SUNDIALS' `idaRoberts_dns` example.
//!
//! Reference output: `examples/ida/serial/idaRoberts_dns.out` of the SUNDIALS 6.4.1 we link
//! (Debian `libsundials-dev`, `/usr/share/doc/libsundials-dev/examples/ida/serial/`). Because we
//! configure IDA identically (dense LU, user Jacobian, default Newton), the run should also take
//! the same number of steps and evaluations, which `work_counts_match_the_c_example` pins.

use fairway_solver::{
    Atol, CallbackError, DaeSystem, DenseMatMut, Ida, IdaOptions, Mode, StepOutcome, Tolerances,
};

/// y1' = -0.04 y1 + 1e4 y2 y3, y2' = 0.04 y1 - 1e4 y2 y3 - 3e7 y2^2, 0 = y1 + y2 + y3 - 1;
/// roots g = (y1 - 1e-4, y3 - 0.01).
#[derive(Default)]
struct Robertson {
    with_jacobian: bool,
    /// Set if a Jacobian call ever found a non-zero entry on entry (SUNDIALS should zero it).
    jac_dirty_on_entry: bool,
}

impl DaeSystem for Robertson {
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
        r[0] = -0.04 * y[0] + 1.0e4 * y[1] * y[2];
        r[1] = -r[0] - 3.0e7 * y[1] * y[1] - yp[1];
        r[0] -= yp[0];
        r[2] = y[0] + y[1] + y[2] - 1.0;
        Ok(())
    }

    fn has_jacobian(&self) -> bool {
        self.with_jacobian
    }

    fn jacobian(
        &mut self,
        _t: f64,
        cj: f64,
        y: &[f64],
        _yp: &[f64],
        j: &mut DenseMatMut<'_>,
    ) -> Result<(), CallbackError> {
        if j.as_col_major().iter().any(|&v| v != 0.0) {
            self.jac_dirty_on_entry = true;
        }
        j.set(0, 0, -0.04 - cj);
        j.set(1, 0, 0.04);
        j.set(2, 0, 1.0);
        j.set(0, 1, 1.0e4 * y[2]);
        j.set(1, 1, -1.0e4 * y[2] - 6.0e7 * y[1] - cj);
        j.set(2, 1, 1.0);
        j.set(0, 2, 1.0e4 * y[1]);
        j.set(1, 2, -1.0e4 * y[1]);
        j.set(2, 2, 1.0);
        Ok(())
    }

    fn num_roots(&self) -> usize {
        2
    }

    fn roots(
        &mut self,
        _t: f64,
        y: &[f64],
        _yp: &[f64],
        g: &mut [f64],
    ) -> Result<(), CallbackError> {
        g[0] = y[0] - 1.0e-4;
        g[1] = y[2] - 0.01;
        Ok(())
    }
}

const Y0: [f64; 3] = [1.0, 0.0, 0.0];
const YP0: [f64; 3] = [-0.04, 0.04, 0.0];

fn example_options() -> IdaOptions {
    IdaOptions {
        tol: Tolerances {
            rtol: 1e-4,
            atol: Atol::Vector(vec![1e-8, 1e-6, 1e-6]),
        },
        ..IdaOptions::default()
    }
}

/// One printed line of the example: `t` and `y` after a return.
#[derive(Debug)]
struct Line {
    t: f64,
    y: [f64; 3],
    roots: Option<Vec<i32>>,
}

/// Runs the example's output loop: tout = 0.4 * 10^k, k = 0..11, printing roots as they come.
fn run(ida: &mut Ida<Robertson>) -> Vec<Line> {
    let mut lines = Vec::new();
    let mut tout = 0.4;
    let mut iout = 0;
    while iout < 12 {
        let outcome = ida.solve(tout, Mode::Normal).expect("IDASolve");
        let y = [ida.y()[0], ida.y()[1], ida.y()[2]];
        match outcome {
            StepOutcome::Root { t, which } => lines.push(Line {
                t,
                y,
                roots: Some(which),
            }),
            StepOutcome::Reached { t } => {
                lines.push(Line { t, y, roots: None });
                iout += 1;
                tout *= 10.0;
            }
            other => panic!("unexpected outcome {other:?}"),
        }
    }
    lines
}

/// The example's published table (4 significant digits each): t, y1, y2, y3.
const PUBLISHED: [[f64; 4]; 14] = [
    [2.6402e-01, 9.8997e-01, 3.4706e-05, 1.0000e-02],
    [4.0000e-01, 9.8517e-01, 3.3864e-05, 1.4794e-02],
    [4.0000e+00, 9.0553e-01, 2.2406e-05, 9.4452e-02],
    [4.0000e+01, 7.1579e-01, 9.1838e-06, 2.8420e-01],
    [4.0000e+02, 4.5044e-01, 3.2218e-06, 5.4956e-01],
    [4.0000e+03, 1.8320e-01, 8.9444e-07, 8.1680e-01],
    [4.0000e+04, 3.8992e-02, 1.6221e-07, 9.6101e-01],
    [4.0000e+05, 4.9369e-03, 1.9842e-08, 9.9506e-01],
    [4.0000e+06, 5.1674e-04, 2.0684e-09, 9.9948e-01],
    [2.0788e+07, 1.0000e-04, 4.0004e-10, 9.9990e-01],
    [4.0000e+07, 5.2009e-05, 2.0805e-10, 9.9995e-01],
    [4.0000e+08, 5.2012e-06, 2.0805e-11, 9.9999e-01],
    [4.0000e+09, 5.1850e-07, 2.0740e-12, 1.0000e+00],
    [4.0000e+10, 4.8641e-08, 1.9456e-13, 1.0000e+00],
];

/// Relative agreement to the printed 5 significant digits: half a unit in the last place of a
/// mantissa in [1, 10) is at most 5e-5 relative; 1e-4 leaves room for the rounding of the print.
fn assert_printed(got: f64, printed: f64, what: &str) {
    let rel = ((got - printed) / printed).abs();
    assert!(
        rel <= 1e-4,
        "{what}: got {got:.6e}, published {printed:.4e} (rel {rel:.1e})"
    );
}

#[test]
fn reproduces_the_published_example_output() {
    let sys = Robertson {
        with_jacobian: true,
        ..Robertson::default()
    };
    let mut ida = Ida::new(sys, 0.0, &Y0, &YP0, &example_options()).unwrap();
    let lines = run(&mut ida);
    assert_eq!(lines.len(), PUBLISHED.len(), "{lines:#?}");
    for (line, row) in lines.iter().zip(PUBLISHED.iter()) {
        assert_printed(line.t, row[0], "t");
        for i in 0..3 {
            assert_printed(
                line.y[i],
                row[i + 1],
                &format!("y{} at t = {}", i + 1, row[0]),
            );
        }
    }
    // rootsfound[] = 0 1 (y3 rising through 0.01), then -1 0 (y1 falling through 1e-4).
    assert_eq!(lines[0].roots.as_deref(), Some(&[0, 1][..]));
    assert_eq!(lines[9].roots.as_deref(), Some(&[-1, 0][..]));
    assert!(lines
        .iter()
        .enumerate()
        .all(|(k, l)| l.roots.is_some() == (k == 0 || k == 9)));
    assert!(
        !ida.system().jac_dirty_on_entry,
        "SUNDIALS did not zero the Jacobian before the call"
    );
}

#[test]
fn work_counts_match_the_c_example() {
    let sys = Robertson {
        with_jacobian: true,
        ..Robertson::default()
    };
    let mut ida = Ida::new(sys, 0.0, &Y0, &YP0, &example_options()).unwrap();
    run(&mut ida);
    let s = ida.stats();
    // "Final Statistics" of idaRoberts_dns.out (SUNDIALS 6.4.1).
    assert_eq!(s.steps, 362);
    assert_eq!(s.residual_evals, 537);
    assert_eq!(s.jacobian_evals, 60);
    assert_eq!(s.linear_setups, 60);
    assert_eq!(s.nonlinear_iterations, 537);
    assert_eq!(s.error_test_failures, 15);
    assert_eq!(s.nonlinear_failures, 5);
    assert_eq!(s.root_evals, 404);
    assert_eq!(s.jacobian_residual_evals, 0);
    assert_eq!(s.last_order, 2);
    assert!((s.last_step - 7548045540.281308).abs() < 1e-3 * 7548045540.0);
    assert!((s.current_time - 41226212070.53522).abs() < 1e-3 * 41226212070.0);
}

/// The same example built from the installed C source with `IDASetJacFn` removed (difference
/// quotient Jacobian) prints these lines and then fails with
/// "At t = 2.95597e+06, mxstep steps taken before reaching tout" at nst = 773: with atol 1e-6 on
/// y2 ~ 1e-9 the difference increment swamps y2, so the Jacobian is poor at large t. Our wrapper
/// must fail the same way at the same place.
const C_DQ_RUN: [[f64; 4]; 8] = [
    [2.6402e-01, 9.8997e-01, 3.4706e-05, 1.0000e-02],
    [4.0000e-01, 9.8517e-01, 3.3864e-05, 1.4794e-02],
    [4.0000e+00, 9.0553e-01, 2.2406e-05, 9.4451e-02],
    [4.0000e+01, 7.1582e-01, 9.1842e-06, 2.8417e-01],
    [4.0000e+02, 4.5056e-01, 3.2235e-06, 5.4943e-01],
    [4.0000e+03, 1.8323e-01, 8.9441e-07, 8.1677e-01],
    [4.0000e+04, 3.8978e-02, 1.6216e-07, 9.6102e-01],
    [4.0000e+05, 4.9381e-03, 1.9849e-08, 9.9506e-01],
];

#[test]
fn difference_quotient_jacobian_matches_the_c_baseline_including_its_failure() {
    let mut ida = Ida::new(Robertson::default(), 0.0, &Y0, &YP0, &example_options()).unwrap();
    let mut tout = 0.4;
    let mut lines = Vec::new();
    let err = loop {
        match ida.solve(tout, Mode::Normal) {
            Ok(StepOutcome::Root { t, .. }) => lines.push((t, ida.y().to_vec())),
            Ok(StepOutcome::Reached { t }) => {
                lines.push((t, ida.y().to_vec()));
                tout *= 10.0;
            }
            Ok(other) => panic!("unexpected {other:?}"),
            Err(e) => break e,
        }
    };
    assert_eq!(lines.len(), C_DQ_RUN.len());
    for ((t, y), row) in lines.iter().zip(C_DQ_RUN.iter()) {
        assert_printed(*t, row[0], "t");
        for i in 0..3 {
            assert_printed(y[i], row[i + 1], &format!("y{} at t = {t}", i + 1));
        }
    }
    match err {
        fairway_solver::SolverError::TooMuchWork { t, steps, message } => {
            assert_printed(t, 2.95597e6, "failure time");
            assert_eq!(steps, 773);
            assert!(message.contains("mxstep steps taken"), "{message}");
        }
        other => panic!("expected TooMuchWork, got {other:?}"),
    }
    assert!(ida.stats().jacobian_residual_evals > 0);
}

#[test]
fn tight_tolerances_match_the_high_accuracy_reference() {
    // Reference values computed with rtol 1e-12 (given in the brief). At rtol 1e-10 the global
    // error stays well below 1e-6 relative on these components.
    let opts = IdaOptions {
        tol: Tolerances {
            rtol: 1e-10,
            atol: Atol::Vector(vec![1e-16, 1e-20, 1e-14]),
        },
        max_num_steps: Some(100_000),
        ..IdaOptions::default()
    };
    let sys = Robertson {
        with_jacobian: true,
        ..Robertson::default()
    };
    let mut ida = Ida::new(sys, 0.0, &Y0, &YP0, &opts).unwrap();
    let lines = run(&mut ida);
    let at = |t: f64| {
        lines
            .iter()
            .find(|l| l.roots.is_none() && (l.t - t).abs() <= 1e-12 * t)
            .unwrap()
    };
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    assert!(
        rel(at(0.4).y[0], 9.851721138610e-01) < 1e-6,
        "{:?}",
        at(0.4)
    );
    assert!(
        rel(at(0.4).y[1], 3.386395378975e-05) < 1e-6,
        "{:?}",
        at(0.4)
    );
    assert!(
        rel(at(4e10).y[0], 5.208345177001e-08) < 1e-6,
        "{:?}",
        at(4e10)
    );
    // Exact root times: y3 = 0.01 at 0.26401907818755, y1 = 1e-4 at 2.0795496883e7.
    let roots: Vec<f64> = lines
        .iter()
        .filter(|l| l.roots.is_some())
        .map(|l| l.t)
        .collect();
    assert_eq!(roots.len(), 2);
    assert!(rel(roots[0], 0.26401907818755) < 1e-6, "{roots:?}");
    assert!(rel(roots[1], 2.0795496883e7) < 1e-6, "{roots:?}");
}
