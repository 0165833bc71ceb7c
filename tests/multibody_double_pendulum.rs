//! Double pendulums built from the multibody library:
//! - planar (models/reference/double_pendulum.toml) against the Lagrange equations derived by
//!   hand and integrated here with CVODE, a formulation that shares nothing with the engine;
//! - spatial (models/reference/spatial_double_pendulum.toml, skew axes, full inertia tensors):
//!   the total energy stays constant.

mod common;

use common::{compile, options, series, value_at};
use fairway::sim::{simulate, OutputTimes};
use fairway_solver::{
    Atol, CallbackError, Cvode, CvodeOptions, Method, Mode, OdeSystem, StepOutcome, Tolerances,
};

/// Parameters of models/reference/double_pendulum.toml.
const G: f64 = 9.80665; // World default, standard gravity (3rd CGPM 1901)
const M1: f64 = 1.2;
const L1: f64 = 0.8;
const A1: f64 = 0.35;
const J1: f64 = 0.06;
const M2: f64 = 0.7;
const A2: f64 = 0.4;
const J2: f64 = 0.03;

/// The Lagrange equations of the absolute angles `phi1`, `phi2` (from the downward vertical):
/// with `T = 1/2 (J1 + m1 a1^2 + m2 l1^2) phi1'^2 + m2 l1 a2 cos(phi1 - phi2) phi1' phi2'
/// + 1/2 (J2 + m2 a2^2) phi2'^2` and `V = -(m1 a1 + m2 l1) g cos(phi1) - m2 a2 g cos(phi2)`,
/// `M(phi) phi'' = -c(phi, phi') - dV/dphi` with `M11 = J1 + m1 a1^2 + m2 l1^2`,
/// `M12 = m2 l1 a2 cos(phi1 - phi2)`, `M22 = J2 + m2 a2^2`, and
/// `c = m2 l1 a2 sin(phi1 - phi2) (phi2'^2, -phi1'^2)`. State `[phi1, phi2, w1, w2]`.
struct Lagrange;

impl OdeSystem for Lagrange {
    fn len(&self) -> usize {
        4
    }

    fn rhs(&mut self, _t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), CallbackError> {
        let (p1, p2, w1, w2) = (y[0], y[1], y[2], y[3]);
        let m11 = J1 + M1 * A1 * A1 + M2 * L1 * L1;
        let m12 = M2 * L1 * A2 * (p1 - p2).cos();
        let m22 = J2 + M2 * A2 * A2;
        let s = M2 * L1 * A2 * (p1 - p2).sin();
        let b1 = -s * w2 * w2 - (M1 * A1 + M2 * L1) * G * p1.sin();
        let b2 = s * w1 * w1 - M2 * A2 * G * p2.sin();
        let det = m11 * m22 - m12 * m12;
        ydot[0] = w1;
        ydot[1] = w2;
        ydot[2] = (m22 * b1 - m12 * b2) / det;
        ydot[3] = (m11 * b2 - m12 * b1) / det;
        Ok(())
    }
}

#[test]
fn planar_double_pendulum_matches_the_lagrange_equations() {
    let (_, model) = compile("models/reference/double_pendulum.toml");
    let times = [0.5, 1.0, 2.0, 3.0];
    let opts = options(3.0, 1e-10, 1e-10, OutputTimes::Times(times.to_vec()));
    let r = simulate(&model, &model.default_parameters(), &opts).expect("simulate");
    let deg = std::f64::consts::PI / 180.0;
    // Start of the model file: q1 = 60 deg, q2 = 30 deg (relative), rates 0 and 2 rad/s.
    let y0 = [60.0 * deg, 90.0 * deg, 0.0, 2.0];
    let cv_opts = CvodeOptions {
        method: Method::Adams,
        tol: Tolerances {
            rtol: 1e-12,
            atol: Atol::Scalar(1e-12),
        },
        max_num_steps: Some(100_000),
        ..CvodeOptions::default()
    };
    let mut cv = Cvode::new(Lagrange, 0.0, &y0, &cv_opts).expect("cvode");
    for &t in &times {
        match cv.solve(t, Mode::Normal).expect("integrate") {
            StepOutcome::Reached { .. } => {}
            other => panic!("unexpected {other:?}"),
        }
        let y = cv.y();
        let q1 = value_at(&r, "j1.q", t);
        let q2 = value_at(&r, "j2.q", t);
        let w1 = value_at(&r, "j1.qd", t);
        let w2 = value_at(&r, "j2.qd", t);
        // Both integrations are tolerance-controlled (1e-10 and 1e-12); over 3 s the angles
        // agree to 1.3e-9 rad (measured), so 1e-7 leaves two decades for the integrator while a
        // wrong sign or inertia term would show at order 1e-2 or more.
        for (what, got, want) in [
            ("phi1", q1, y[0]),
            ("phi2", q1 + q2, y[1]),
            ("w1", w1, y[2]),
            ("w2", w1 + w2, y[3]),
        ] {
            assert!(
                (got - want).abs() < 1e-7,
                "{what} at t = {t}: multibody {got}, Lagrange {want}"
            );
        }
    }
}

#[test]
fn spatial_double_pendulum_conserves_energy() {
    let (_, model) = compile("models/reference/spatial_double_pendulum.toml");
    let opts = options(3.0, 1e-11, 1e-11, OutputTimes::Interval(0.01));
    let r = simulate(&model, &model.default_parameters(), &opts).expect("simulate");
    let e = series(&r, "E");
    let k = series(&r, "link1.K");
    let scale = k
        .iter()
        .fold(0.0f64, |m, &v| m.max(v.abs()))
        .max(e[0].abs());
    let drift = e.iter().map(|v| (v - e[0]).abs()).fold(0.0, f64::max);
    // BDF at rtol 1e-11 keeps the energy to about its tolerance: measured 2.4e-10 J on a scale
    // of 8.4 J (3e-11 relative); 1e-8 relative is the target of the brief.
    assert!(
        drift < 1e-8 * scale,
        "energy drift {drift:e} J over 3 s (scale {scale:e} J)"
    );
    // The motion really is spatial: both joints move and the second link leaves any plane.
    let q2 = series(&r, "j2.q");
    assert!(q2.iter().fold(0.0f64, |m, v| m.max((v - q2[0]).abs())) > 0.5);
}
