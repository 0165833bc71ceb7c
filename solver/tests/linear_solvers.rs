//! The band and sparse (KLU) linear solvers against the dense one, the checks on a system's
//! Jacobian pattern, and the fixed-point nonlinear solver. (The engine's tests/linear_solvers.rs
//! runs them through IDA too, on Robertson's kinetics and the golfer.)
//!
//! Every linear solver is given the same iteration matrix (the systems below fill the dense
//! matrix and the pattern's values from one formula), so the runs differ only by the round-off
//! of the different factorisations; the trajectories must agree to well within the integration
//! tolerance.

use fairway_solver::{
    Atol, CallbackError, Cvode, CvodeOptions, DenseMatMut, LinearSolver, Method, Mode,
    NonlinearSolver, OdeSystem, SolverError, StepOutcome, Tolerances,
};

/// A chain of `n` first-order lags, `y_i' = k (y_{i-1} - 2 y_i + y_{i+1})` with `y_{-1} = 1`
/// (the source) and `y_n = 0`: the RC ladder's structure, tridiagonal.
struct Chain {
    n: usize,
    k: f64,
    pattern: Vec<(u32, u32)>,
}

impl Chain {
    fn new(n: usize, k: f64) -> Self {
        let mut pattern = Vec::new();
        for c in 0..n {
            for r in c.saturating_sub(1)..(c + 2).min(n) {
                pattern.push((r as u32, c as u32));
            }
        }
        Chain { n, k, pattern }
    }

    /// `df/dy` at pattern entry `(r, c)`.
    fn entry(&self, r: u32, c: u32) -> f64 {
        if r == c {
            -2.0 * self.k
        } else {
            self.k
        }
    }
}

impl OdeSystem for Chain {
    fn len(&self) -> usize {
        self.n
    }

    fn rhs(&mut self, _t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), CallbackError> {
        for i in 0..self.n {
            let left = if i == 0 { 1.0 } else { y[i - 1] };
            let right = if i + 1 == self.n { 0.0 } else { y[i + 1] };
            ydot[i] = self.k * (left - 2.0 * y[i] + right);
        }
        Ok(())
    }

    fn has_jacobian(&self) -> bool {
        true
    }

    fn jacobian(
        &mut self,
        _t: f64,
        _y: &[f64],
        _fy: &[f64],
        jac: &mut DenseMatMut<'_>,
    ) -> Result<(), CallbackError> {
        for &(r, c) in &self.pattern {
            jac.set(r as usize, c as usize, self.entry(r, c));
        }
        Ok(())
    }

    fn jacobian_pattern(&self) -> Option<&[(u32, u32)]> {
        Some(&self.pattern)
    }

    fn jacobian_values(
        &mut self,
        _t: f64,
        _y: &[f64],
        _fy: &[f64],
        values: &mut [f64],
    ) -> Result<(), CallbackError> {
        for (v, &(r, c)) in values.iter_mut().zip(&self.pattern) {
            *v = self.entry(r, c);
        }
        Ok(())
    }
}

/// BDF with `solver`, tolerances `rtol` and `atol`, and room for many steps.
fn options(rtol: f64, atol: f64, solver: LinearSolver) -> CvodeOptions {
    CvodeOptions {
        tol: Tolerances {
            rtol,
            atol: Atol::Scalar(atol),
        },
        max_num_steps: Some(100_000),
        linear_solver: solver,
        ..CvodeOptions::default()
    }
}

fn chain_run(solver: LinearSolver) -> (Vec<f64>, u64) {
    let n = 60;
    let opts = options(1e-8, 1e-10, solver);
    let mut cv = Cvode::new(Chain::new(n, 1e4), 0.0, &vec![0.0; n], &opts).expect("cvode");
    let mut out = Vec::new();
    for k in 1..=4 {
        let t = 1e-4 * 10f64.powi(k);
        assert_eq!(
            cv.solve(t, Mode::Normal).unwrap(),
            StepOutcome::Reached { t }
        );
        out.extend_from_slice(cv.y());
    }
    (out, cv.stats().jacobian_evals)
}

/// Largest difference between two runs relative to the tolerance scale `rtol |y| + atol`.
fn worst(a: &[f64], b: &[f64], rtol: f64, atol: f64) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / (rtol * x.abs() + atol))
        .fold(0.0, f64::max)
}

#[test]
fn band_and_sparse_give_the_dense_trajectory_on_a_stiff_chain() {
    let (dense, jd) = chain_run(LinearSolver::Dense);
    for solver in [LinearSolver::Band, LinearSolver::Sparse] {
        let (y, j) = chain_run(solver);
        // Same matrices, different LU round-off (about 1e-14 relative): the runs agree far
        // inside one tolerance unit (rtol 1e-8, atol 1e-10) at every output.
        let w = worst(&dense, &y, 1e-8, 1e-10);
        assert!(w < 1.0, "{solver:?}: {w} tolerance units from dense");
        assert!(j > 0 && jd > 0, "{solver:?}: the Jacobian was used");
    }
}

/// `y0' = -y1`, `y1' = y0`: a Jacobian without diagonal, whose sparse structure must get the
/// diagonal CVODE adds `I` to.
struct Rotation([(u32, u32); 2]);

impl OdeSystem for Rotation {
    fn len(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), CallbackError> {
        ydot[0] = -y[1];
        ydot[1] = y[0];
        Ok(())
    }
    fn has_jacobian(&self) -> bool {
        true
    }
    fn jacobian_pattern(&self) -> Option<&[(u32, u32)]> {
        Some(&self.0)
    }
    fn jacobian_values(
        &mut self,
        _t: f64,
        _y: &[f64],
        _fy: &[f64],
        values: &mut [f64],
    ) -> Result<(), CallbackError> {
        // Pattern order: (1, 0) = d(y1')/dy0 = 1, (0, 1) = d(y0')/dy1 = -1.
        values.copy_from_slice(&[1.0, -1.0]);
        Ok(())
    }
}

#[test]
fn sparse_and_band_solve_a_jacobian_without_diagonal() {
    for solver in [LinearSolver::Sparse, LinearSolver::Band] {
        let opts = options(1e-10, 1e-12, solver);
        let mut cv = Cvode::new(Rotation([(1, 0), (0, 1)]), 0.0, &[1.0, 0.0], &opts).unwrap();
        cv.solve(2.0, Mode::Normal).unwrap();
        // BDF at rtol 1e-10 over a third of a period: the global error is a few 1e-9.
        let (c, s) = (2f64.cos(), 2f64.sin());
        assert!((cv.y()[0] - c).abs() < 1e-7, "{solver:?}: {:?}", cv.y());
        assert!((cv.y()[1] - s).abs() < 1e-7, "{solver:?}: {:?}", cv.y());
        assert!(cv.stats().jacobian_evals > 0);
    }
}

fn bad_pattern(pattern: Vec<(u32, u32)>, solver: LinearSolver) -> SolverError {
    let mut chain = Chain::new(3, 1.0);
    chain.pattern = pattern;
    let opts = CvodeOptions {
        linear_solver: solver,
        ..CvodeOptions::default()
    };
    Cvode::new(chain, 0.0, &[0.0; 3], &opts).unwrap_err()
}

#[test]
fn a_wrong_pattern_entry_is_an_error() {
    for solver in [LinearSolver::Band, LinearSolver::Sparse] {
        let err = bad_pattern(vec![(0, 0), (3, 0)], solver);
        assert!(
            matches!(err, SolverError::BadInput { .. }) && err.to_string().contains("(3, 0)"),
            "{err}"
        );
        let err = bad_pattern(vec![(1, 0), (0, 0)], solver);
        assert!(err.to_string().contains("column-major"), "{err}");
        let err = bad_pattern(vec![(0, 1), (0, 1)], solver);
        assert!(err.to_string().contains("repeats"), "{err}");
    }
    // The dense solver does not read the pattern.
    let mut chain = Chain::new(3, 1.0);
    chain.pattern.push((7, 7));
    assert!(Cvode::new(chain, 0.0, &[0.0; 3], &CvodeOptions::default()).is_ok());
}

#[test]
fn band_needs_a_pattern_and_sparse_a_jacobian() {
    struct NoPattern;
    impl OdeSystem for NoPattern {
        fn len(&self) -> usize {
            1
        }
        fn rhs(&mut self, _t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), CallbackError> {
            ydot[0] = -y[0];
            Ok(())
        }
    }
    for solver in [LinearSolver::Band, LinearSolver::Sparse] {
        let opts = CvodeOptions {
            linear_solver: solver,
            ..CvodeOptions::default()
        };
        let err = Cvode::new(NoPattern, 0.0, &[1.0], &opts).unwrap_err();
        let need = match solver {
            LinearSolver::Sparse => "needs the system's Jacobian",
            _ => "Jacobian pattern",
        };
        assert!(err.to_string().contains(need), "{err}");
    }
}

#[test]
fn fixed_point_adams_needs_no_jacobian() {
    let run = |nls: NonlinearSolver| {
        let opts = CvodeOptions {
            method: Method::Adams,
            nonlinear_solver: nls,
            ..options(1e-10, 1e-12, LinearSolver::Sparse)
        };
        let mut cv = Cvode::new(Rotation([(1, 0), (0, 1)]), 0.0, &[1.0, 0.0], &opts).unwrap();
        cv.solve(2.0, Mode::Normal).unwrap();
        (cv.y().to_vec(), cv.stats())
    };
    let (newton, sn) = run(NonlinearSolver::Newton);
    for acceleration in [0, 3] {
        let (fp, s) = run(NonlinearSolver::FixedPoint { acceleration });
        assert_eq!((s.jacobian_evals, s.linear_setups), (0, 0), "{s:?}");
        // Adams at rtol 1e-10 over a third of a period: both within a few 1e-9 of the exact
        // rotation, whichever iteration solves the corrector.
        for ((y, yn), exact) in fp.iter().zip(&newton).zip([2f64.cos(), 2f64.sin()]) {
            assert!(
                (y - exact).abs() < 1e-7 && (yn - exact).abs() < 1e-7,
                "{fp:?} {newton:?}"
            );
        }
    }
    assert!(sn.jacobian_evals > 0, "Newton uses its Jacobian: {sn:?}");
    let opts = CvodeOptions {
        method: Method::Adams,
        nonlinear_solver: NonlinearSolver::FixedPoint { acceleration: 65 },
        ..CvodeOptions::default()
    };
    let err = Cvode::new(Rotation([(1, 0), (0, 1)]), 0.0, &[1.0, 0.0], &opts).unwrap_err();
    assert!(matches!(err, SolverError::BadInput { .. }), "{err}");
}
