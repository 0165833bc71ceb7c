//! CVODE against problems with closed-form solutions.

use std::f64::consts::PI;

use fairway_solver::{
    Atol, CallbackError, Cvode, CvodeOptions, DenseMatMut, Method, Mode, OdeSystem, StepOutcome,
    Tolerances,
};

/// y' = -k y, y(0) = 1: y = exp(-k t).
struct Decay {
    k: f64,
    jac: bool,
}

impl OdeSystem for Decay {
    fn len(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), CallbackError> {
        ydot[0] = -self.k * y[0];
        Ok(())
    }
    fn has_jacobian(&self) -> bool {
        self.jac
    }
    fn jacobian(
        &mut self,
        _t: f64,
        _y: &[f64],
        _fy: &[f64],
        j: &mut DenseMatMut<'_>,
    ) -> Result<(), CallbackError> {
        j.set(0, 0, -self.k);
        Ok(())
    }
}

fn tight(method: Method) -> CvodeOptions {
    CvodeOptions {
        method,
        tol: Tolerances {
            rtol: 1e-10,
            atol: Atol::Scalar(1e-14),
        },
        max_num_steps: Some(100_000),
        ..CvodeOptions::default()
    }
}

fn check_decay(method: Method, jac: bool) {
    let k = 0.7;
    let mut cv = Cvode::new(Decay { k, jac }, 0.0, &[1.0], &tight(method)).unwrap();
    for &t in &[0.1, 1.0, 2.5, 5.0, 10.0] {
        assert_eq!(
            cv.solve(t, Mode::Normal).unwrap(),
            StepOutcome::Reached { t }
        );
        let exact = (-k * t).exp();
        // Global error at rtol 1e-10 stays within a few hundred times rtol over 10 time constants.
        let rel = (cv.y()[0] - exact).abs() / exact;
        assert!(
            rel < 1e-7,
            "{method:?} jac={jac} t={t}: {} vs {exact} ({rel:.1e})",
            cv.y()[0]
        );
    }
    let s = cv.stats();
    assert!(s.steps > 10 && s.residual_evals >= s.steps, "{s:?}");
    assert_eq!(s.jacobian_residual_evals == 0, jac, "{s:?}");
    if method == Method::Adams {
        assert!(
            s.last_order > 5,
            "Adams should use high orders on a smooth problem: {s:?}"
        );
    }
}

#[test]
fn decay_bdf_with_and_without_jacobian() {
    check_decay(Method::Bdf, true);
    check_decay(Method::Bdf, false);
}

#[test]
fn decay_adams() {
    check_decay(Method::Adams, false);
}

/// x'' = -w^2 x as (x, v); x(0) = 1, v(0) = 0: x = cos(w t), v = -w sin(w t). Root g = x.
struct Oscillator {
    w: f64,
}

impl OdeSystem for Oscillator {
    fn len(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), CallbackError> {
        ydot[0] = y[1];
        ydot[1] = -self.w * self.w * y[0];
        Ok(())
    }
    fn num_roots(&self) -> usize {
        1
    }
    fn roots(&mut self, _t: f64, y: &[f64], g: &mut [f64]) -> Result<(), CallbackError> {
        g[0] = y[0];
        Ok(())
    }
}

/// Collects (time, direction) of every root before `tend`.
fn crossings(cv: &mut Cvode<Oscillator>, tend: f64) -> Vec<(f64, i32)> {
    let mut out = Vec::new();
    loop {
        match cv.solve(tend, Mode::Normal).unwrap() {
            StepOutcome::Root { t, which } => out.push((t, which[0])),
            StepOutcome::Reached { .. } => return out,
            other => panic!("{other:?}"),
        }
    }
}

#[test]
fn oscillator_zero_crossings_are_at_the_analytic_times_with_directions() {
    let w = 2.0;
    for method in [Method::Bdf, Method::Adams] {
        let mut cv = Cvode::new(Oscillator { w }, 0.0, &[1.0, 0.0], &tight(method)).unwrap();
        let found = crossings(&mut cv, 10.0);
        // cos(w t) = 0 at t_k = (k + 1/2) pi / w, falling for even k, rising for odd k.
        let expected: Vec<(f64, i32)> = (0..)
            .map(|k| ((k as f64 + 0.5) * PI / w, if k % 2 == 0 { -1 } else { 1 }))
            .take_while(|(t, _)| *t < 10.0)
            .collect();
        assert_eq!(found.len(), expected.len(), "{method:?}: {found:?}");
        for ((t, d), (te, de)) in found.iter().zip(&expected) {
            assert_eq!(d, de, "{method:?} direction at {te}");
            assert!((t - te).abs() < 1e-7, "{method:?}: root {t} vs {te}");
        }
        assert!((cv.y()[0] - (w * 10.0).cos()).abs() < 1e-7);
    }
}

#[test]
fn root_direction_filter_reports_only_rising_crossings() {
    let w = 1.0;
    let opts = CvodeOptions {
        root_directions: Some(vec![1]),
        ..tight(Method::Bdf)
    };
    let mut cv = Cvode::new(Oscillator { w }, 0.0, &[1.0, 0.0], &opts).unwrap();
    let found = crossings(&mut cv, 12.0);
    // Rising crossings of cos t: 3pi/2, 7pi/2 (= 4.712, 10.996).
    assert_eq!(found.len(), 2, "{found:?}");
    assert!((found[0].0 - 1.5 * PI).abs() < 1e-7 && found[0].1 == 1);
    assert!((found[1].0 - 3.5 * PI).abs() < 1e-7 && found[1].1 == 1);
}

#[test]
fn dky_interpolates_inside_the_last_step() {
    let w = 1.5;
    let mut cv = Cvode::new(Oscillator { w }, 0.0, &[1.0, 0.0], &tight(Method::Bdf)).unwrap();
    // Advance in single steps past t = 1, then interpolate inside the last step.
    while cv.t() < 1.0 {
        cv.solve(2.0, Mode::OneStep).unwrap();
    }
    let h = cv.stats().last_step;
    let tm = cv.t() - 0.5 * h;
    let (mut y, mut yd) = ([0.0; 2], [0.0; 2]);
    cv.dky(tm, 0, &mut y).unwrap();
    cv.dky(tm, 1, &mut yd).unwrap();
    assert!((y[0] - (w * tm).cos()).abs() < 1e-7, "{y:?} at {tm}");
    assert!((y[1] + w * (w * tm).sin()).abs() < 1e-7, "{y:?} at {tm}");
    // First derivative of the interpolant = the ODE's right-hand side.
    assert!(
        (yd[0] - y[1]).abs() < 1e-6 && (yd[1] + w * w * y[0]).abs() < 1e-6,
        "{yd:?}"
    );
    // Outside the step, or a derivative order above the current order: rejected, not UB.
    assert!(cv.dky(cv.t() + 10.0 * h, 0, &mut y).is_err());
    assert!(cv.dky(tm, 9, &mut y).is_err());
    assert!(cv.dky(tm, 0, &mut [0.0; 3]).is_err());
}

/// A ball dropped from height h0: (h, v), h' = v, v' = -g; root h = 0 (falling only).
struct Ball;

/// Standard acceleration of gravity, m/s^2 (3rd CGPM 1901; ISO 80000-3).
const G: f64 = 9.80665;

impl OdeSystem for Ball {
    fn len(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), CallbackError> {
        ydot[0] = y[1];
        ydot[1] = -G;
        Ok(())
    }
    fn num_roots(&self) -> usize {
        1
    }
    fn roots(&mut self, _t: f64, y: &[f64], g: &mut [f64]) -> Result<(), CallbackError> {
        g[0] = y[0];
        Ok(())
    }
}

#[test]
fn bouncing_ball_reinit_after_each_impact() {
    let (h0, e) = (1.0, 0.8);
    let opts = CvodeOptions {
        root_directions: Some(vec![-1]),
        ..tight(Method::Bdf)
    };
    let mut cv = Cvode::new(Ball, 0.0, &[h0, 0.0], &opts).unwrap();
    // Analytic impacts: t1 = sqrt(2 h0 / g), impact speed u1 = g t1; each bounce multiplies the
    // speed by e and lasts 2 u / g.
    let t1 = (2.0 * h0 / G).sqrt();
    let mut expected_t = t1;
    let mut speed = G * t1;
    for bounce in 0..4 {
        match cv.solve(10.0, Mode::Normal).unwrap() {
            StepOutcome::Root { t, which } => {
                assert_eq!(which, vec![-1]);
                assert!(
                    (t - expected_t).abs() < 1e-7,
                    "bounce {bounce}: {t} vs {expected_t}"
                );
                assert!(
                    (cv.y()[1] + speed).abs() < 1e-6,
                    "bounce {bounce}: v = {}",
                    cv.y()[1]
                );
                let v = -e * cv.y()[1];
                cv.reinit(t, &[0.0, v]).unwrap();
                assert_eq!(cv.stats().steps, 0, "counters restart at reinit");
            }
            other => panic!("bounce {bounce}: {other:?}"),
        }
        speed *= e;
        expected_t += 2.0 * speed / G;
    }
}

#[test]
fn stop_time_is_honoured_then_cleared() {
    let opts = CvodeOptions {
        stop_time: Some(0.5),
        ..tight(Method::Bdf)
    };
    let mut cv = Cvode::new(Decay { k: 1.0, jac: true }, 0.0, &[1.0], &opts).unwrap();
    assert_eq!(
        cv.solve(1.0, Mode::Normal).unwrap(),
        StepOutcome::StopTime { t: 0.5 }
    );
    assert!((cv.y()[0] - (-0.5f64).exp()).abs() < 1e-8);
    assert_eq!(
        cv.solve(1.0, Mode::Normal).unwrap(),
        StepOutcome::Reached { t: 1.0 }
    );
    cv.set_stop_time(2.0).unwrap();
    assert_eq!(
        cv.solve(3.0, Mode::Normal).unwrap(),
        StepOutcome::StopTime { t: 2.0 }
    );
    assert!((cv.y()[0] - (-2.0f64).exp()).abs() < 1e-8);
}

/// The oscillator with its Jacobian [[0, 1], [-w^2, 0]], checking what CVODE hands over.
struct OscillatorJac {
    w: f64,
    calls: usize,
    dirty_on_entry: bool,
}

impl OdeSystem for OscillatorJac {
    fn len(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), CallbackError> {
        ydot[0] = y[1];
        ydot[1] = -self.w * self.w * y[0];
        Ok(())
    }
    fn has_jacobian(&self) -> bool {
        true
    }
    fn jacobian(
        &mut self,
        _t: f64,
        y: &[f64],
        fy: &[f64],
        j: &mut DenseMatMut<'_>,
    ) -> Result<(), CallbackError> {
        self.calls += 1;
        self.dirty_on_entry |= j.as_col_major().iter().any(|&v| v != 0.0);
        // fy really is f(t, y).
        assert!((fy[0] - y[1]).abs() < 1e-12 && (fy[1] + self.w * self.w * y[0]).abs() < 1e-9);
        j.set(0, 1, 1.0);
        j.set(1, 0, -self.w * self.w);
        Ok(())
    }
}

#[test]
fn jacobian_matrix_arrives_zeroed() {
    let sys = OscillatorJac {
        w: 3.0,
        calls: 0,
        dirty_on_entry: false,
    };
    let mut cv = Cvode::new(sys, 0.0, &[1.0, 0.0], &tight(Method::Bdf)).unwrap();
    cv.solve(5.0, Mode::Normal).unwrap();
    assert!((cv.y()[0] - 15.0f64.cos()).abs() < 1e-6, "{:?}", cv.y());
    let s = cv.stats();
    assert_eq!(cv.system().calls as u64, s.jacobian_evals);
    assert!(
        s.jacobian_evals > 1 && s.jacobian_residual_evals == 0,
        "{s:?}"
    );
    assert!(
        !cv.system().dirty_on_entry,
        "CVODE did not zero the matrix before the Jacobian call"
    );
}
