//! One integrator reused for a new problem (`reinit_with`) runs exactly as a new one would: the
//! same steps, the same work counters and the same bits, for IDA with the dense and the sparse
//! (KLU) linear solver and for CVODE Adams with the fixed-point iteration, after a first
//! problem with different options (tolerances, step limits, order, root directions). Also:
//! what `reinit_with` refuses, and the per-thread creation and reuse counts.

use fairway_solver::{
    integrator_counts, Atol, CallbackError, Cvode, CvodeOptions, DaeSystem, DenseMatMut, Ida,
    IdaOptions, LinearSolver, Method, Mode, NonlinearSolver, OdeSystem, SolverError, Stats,
    StepOutcome, Tolerances,
};

/// Robertson's kinetics as an index-1 DAE, with its Jacobian (dense and on its pattern) and a
/// root where `y1` falls to 0.8.
struct Robertson {
    pattern: Vec<(u32, u32)>,
}

impl Robertson {
    fn new() -> Self {
        Robertson {
            pattern: (0..3).flat_map(|c| (0..3).map(move |r| (r, c))).collect(),
        }
    }

    /// `dF/dy + cj dF/dy'` in column-major order.
    fn entries(cj: f64, y: &[f64]) -> [f64; 9] {
        [
            -0.04 - cj,
            0.04,
            1.0,
            1.0e4 * y[2],
            -1.0e4 * y[2] - 6.0e7 * y[1] - cj,
            1.0,
            1.0e4 * y[1],
            -1.0e4 * y[1],
            1.0,
        ]
    }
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
        true
    }

    fn jacobian(
        &mut self,
        _t: f64,
        cj: f64,
        y: &[f64],
        _yp: &[f64],
        j: &mut DenseMatMut<'_>,
    ) -> Result<(), CallbackError> {
        for (k, v) in Self::entries(cj, y).into_iter().enumerate() {
            j.set(k % 3, k / 3, v);
        }
        Ok(())
    }

    fn jacobian_pattern(&self) -> Option<&[(u32, u32)]> {
        Some(&self.pattern)
    }

    fn jacobian_values(
        &mut self,
        _t: f64,
        cj: f64,
        y: &[f64],
        _yp: &[f64],
        values: &mut [f64],
    ) -> Result<(), CallbackError> {
        values.copy_from_slice(&Self::entries(cj, y));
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
        g[0] = y[0] - 0.8;
        Ok(())
    }
}

/// The state, its derivative and the work of one run to the end of `outs`, stopping at roots
/// on the way (recorded as they come).
#[derive(Debug, PartialEq)]
struct Run {
    points: Vec<(u64, Vec<u64>)>,
    stats: Stats,
}

fn bits(t: f64, y: &[f64], yp: &[f64]) -> (u64, Vec<u64>) {
    (
        t.to_bits(),
        y.iter().chain(yp).map(|v| v.to_bits()).collect(),
    )
}

fn ida_opts(linear_solver: LinearSolver, second: bool) -> IdaOptions {
    if second {
        IdaOptions {
            tol: Tolerances {
                rtol: 1e-6,
                atol: Atol::Vector(vec![1e-8, 1e-12, 1e-8]),
            },
            stop_time: Some(40.0),
            linear_solver,
            ..IdaOptions::default()
        }
    } else {
        IdaOptions {
            tol: Tolerances {
                rtol: 1e-4,
                atol: Atol::Scalar(1e-6),
            },
            max_step: Some(0.5),
            max_num_steps: Some(2000),
            max_order: Some(2),
            init_step: Some(1e-6),
            stop_time: Some(10.0),
            root_directions: Some(vec![1]),
            linear_solver,
        }
    }
}

fn run_ida(ida: &mut Ida<Robertson>, outs: &[f64]) -> Run {
    let mut points = Vec::new();
    for &t in outs {
        while let StepOutcome::Root { t: tr, .. } = ida.solve(t, Mode::Normal).expect("IDA solves")
        {
            points.push(bits(tr, ida.y(), ida.yp()));
        }
        points.push(bits(ida.t(), ida.y(), ida.yp()));
    }
    Run {
        points,
        stats: ida.stats(),
    }
}

const Y0: [f64; 3] = [1.0, 0.0, 0.0];
const YP0: [f64; 3] = [-0.04, 0.04, 0.0];

#[test]
fn ida_reused_runs_as_a_new_integrator_dense_and_sparse() {
    let outs = [0.4, 4.0, 40.0];
    for ls in [LinearSolver::Dense, LinearSolver::Sparse] {
        let (first, second) = (ida_opts(ls, false), ida_opts(ls, true));
        let mut fresh = Ida::new(Robertson::new(), 0.0, &Y0, &YP0, &second).unwrap();
        let expected = run_ida(&mut fresh, &outs);
        assert!(expected.stats.steps > 20, "{ls:?}: {:?}", expected.stats);

        let mut reused = Ida::new(Robertson::new(), 0.0, &Y0, &YP0, &first).unwrap();
        let before = run_ida(&mut reused, &[0.4, 4.0, 10.0]);
        assert_ne!(before.stats.steps, expected.stats.steps, "{ls:?}");
        assert!(reused.accepts(&second));
        reused.reinit_with(0.0, &Y0, &YP0, &second).unwrap();
        assert_eq!(run_ida(&mut reused, &outs), expected, "{ls:?}");
        // And back: the first problem again, as the first run made it.
        reused.reinit_with(0.0, &Y0, &YP0, &first).unwrap();
        assert_eq!(run_ida(&mut reused, &[0.4, 4.0, 10.0]), before, "{ls:?}");
    }
}

/// Van der Pol's oscillator at `mu = 1` (not stiff), with a root at each zero of `y0`.
struct VanDerPol;

impl OdeSystem for VanDerPol {
    fn len(&self) -> usize {
        2
    }

    fn rhs(&mut self, _t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), CallbackError> {
        ydot[0] = y[1];
        ydot[1] = (1.0 - y[0] * y[0]) * y[1] - y[0];
        Ok(())
    }

    fn num_roots(&self) -> usize {
        1
    }

    fn roots(&mut self, _t: f64, y: &[f64], out: &mut [f64]) -> Result<(), CallbackError> {
        out[0] = y[0];
        Ok(())
    }
}

fn run_cvode(cv: &mut Cvode<VanDerPol>, t_end: f64) -> Run {
    let mut points = Vec::new();
    while let StepOutcome::Root { t, .. } = cv.solve(t_end, Mode::Normal).expect("CVODE solves") {
        points.push(bits(t, cv.y(), &[]));
    }
    points.push(bits(cv.t(), cv.y(), &[]));
    Run {
        points,
        stats: cv.stats(),
    }
}

fn adams(rtol: f64) -> CvodeOptions {
    CvodeOptions {
        method: Method::Adams,
        tol: Tolerances {
            rtol,
            atol: Atol::Scalar(rtol),
        },
        nonlinear_solver: NonlinearSolver::FixedPoint { acceleration: 0 },
        ..CvodeOptions::default()
    }
}

#[test]
fn cvode_adams_fixed_point_reused_runs_as_a_new_integrator() {
    let second = adams(1e-9);
    let first = CvodeOptions {
        max_order: Some(3),
        init_step: Some(1e-3),
        max_step: Some(0.1),
        stop_time: Some(3.0),
        root_directions: Some(vec![-1]),
        ..adams(1e-5)
    };
    let y0 = [2.0, 0.0];
    let expected = run_cvode(&mut Cvode::new(VanDerPol, 0.0, &y0, &second).unwrap(), 12.0);
    assert!(expected.points.len() > 3, "roots on the way: {expected:?}");
    let mut cv = Cvode::new(VanDerPol, 0.0, &[1.0, 1.0], &first).unwrap();
    let before = run_cvode(&mut cv, 3.0);
    assert_ne!(before.stats.steps, expected.stats.steps);
    cv.reinit_with(0.0, &y0, &second).unwrap();
    assert_eq!(run_cvode(&mut cv, 12.0), expected);
}

#[test]
fn reinit_with_refuses_what_creation_fixed_and_bad_options() {
    let dense = ida_opts(LinearSolver::Dense, true);
    let mut ida = Ida::new(Robertson::new(), 0.0, &Y0, &YP0, &dense).unwrap();
    let sparse = ida_opts(LinearSolver::Sparse, true);
    assert!(!ida.accepts(&sparse));
    let err = ida.reinit_with(0.0, &Y0, &YP0, &sparse).unwrap_err();
    assert!(matches!(err, SolverError::BadInput { .. }), "{err}");
    assert!(err.to_string().contains("Sparse"), "{err}");
    let bad = IdaOptions {
        max_order: Some(6),
        ..dense.clone()
    };
    let err = ida.reinit_with(0.0, &Y0, &YP0, &bad).unwrap_err();
    assert!(err.to_string().contains("max_order"), "{err}");
    let err = ida.reinit_with(0.0, &Y0[..2], &YP0, &dense).unwrap_err();
    assert!(matches!(err, SolverError::BadInput { .. }), "{err}");

    let mut cv = Cvode::new(VanDerPol, 0.0, &[1.0, 0.0], &adams(1e-6)).unwrap();
    let newton = CvodeOptions {
        nonlinear_solver: NonlinearSolver::Newton,
        ..adams(1e-6)
    };
    let bdf = CvodeOptions {
        method: Method::Bdf,
        ..adams(1e-6)
    };
    assert!(!cv.accepts(&newton) && !cv.accepts(&bdf) && cv.accepts(&adams(1e-3)));
    assert!(cv.reinit_with(0.0, &[1.0, 0.0], &bdf).is_err());
    // The refused calls left the integrator usable.
    cv.reinit_with(0.0, &[1.0, 0.0], &adams(1e-6)).unwrap();
    assert!(cv.solve(1.0, Mode::Normal).is_ok());
}

#[test]
fn creations_and_reuses_are_counted_per_thread() {
    let before = integrator_counts();
    let opts = adams(1e-6);
    let mut cv = Cvode::new(VanDerPol, 0.0, &[1.0, 0.0], &opts).unwrap();
    for _ in 0..3 {
        cv.reinit_with(0.0, &[1.0, 0.0], &opts).unwrap();
    }
    // A restart within a run (after an event) is neither.
    cv.reinit(0.0, &[1.0, 0.0]).unwrap();
    // Another thread's integrators are its own.
    std::thread::spawn(|| Cvode::new(VanDerPol, 0.0, &[1.0, 0.0], &adams(1e-6)).map(drop))
        .join()
        .unwrap()
        .unwrap();
    let after = integrator_counts();
    assert_eq!(after.created - before.created, 1);
    assert_eq!(after.reused - before.reused, 3);
}
