//! Free and spherical joints (quaternion rotation), models/reference/free_body_*.toml:
//! - a spinning body thrown in gravity: the centre of mass follows the parabola and the rotation
//!   is the closed-form torque-free motion of an axisymmetric body;
//! - a torque-free asymmetric body: angular momentum (world) and kinetic energy conserved, body
//!   angular velocity equal to Euler's equations integrated here with CVODE, the tennis-racket
//!   flip about the intermediate axis, and a spin through the Y-X-Z Euler singularity;
//! - |Q| = 1 and R R^T = I along every run;
//! - a heavy top on a `Spherical` joint in steady precession.

mod common;

use common::{assert_abs, compile, options, series};
use fairway::sim::{simulate, CompiledModel, OutputTimes, SimResult};
use fairway_solver::{
    Atol, CallbackError, Cvode, CvodeOptions, Method, Mode, OdeSystem, StepOutcome, Tolerances,
};

type M3 = [[f64; 3]; 3];
type V3 = [f64; 3];

/// Standard gravity (3rd CGPM 1901), the World's default.
const G: f64 = 9.80665;

fn mat_mul(a: &M3, b: &M3) -> M3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn mat_vec(a: &M3, v: &V3) -> V3 {
    [0, 1, 2].map(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

fn transpose(a: &M3) -> M3 {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| a[j][i]))
}

fn cross(a: &V3, b: &V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm(v: &V3) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Active rotation by `angle` about the unit axis `u` (Rodrigues):
/// `cos I + sin [u]x + (1 - cos) u u^T`.
fn rodrigues(u: &V3, angle: f64) -> M3 {
    let (s, c) = angle.sin_cos();
    let k = [[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]];
    [0, 1, 2].map(|i| {
        [0, 1, 2].map(|j| {
            let id = if i == j { 1.0 } else { 0.0 };
            c * id + s * k[i][j] + (1.0 - c) * u[i] * u[j]
        })
    })
}

/// Rotation (body-to-parent) of a unit quaternion, scalar first: the Rodrigues matrix of
/// `(cos(θ/2); sin(θ/2) u)` written in the quaternion's entries (independent of the engine's
/// text, which builds the transpose divided by |Q|^2).
fn quat_to_matrix(q: [f64; 4]) -> M3 {
    let [w, x, y, z] = q;
    [
        [
            w * w + x * x - y * y - z * z,
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            w * w - x * x + y * y - z * z,
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            w * w - x * x - y * y + z * z,
        ],
    ]
}

/// The recorded vector `name_x, name_y, name_z` at row `k`.
fn vec_at(r: &SimResult, name: &str, k: usize) -> V3 {
    ["x", "y", "z"].map(|a| row_value(r, &format!("{name}_{a}"), k))
}

/// The recorded matrix `name_11 .. name_33` at row `k`.
fn mat_at(r: &SimResult, name: &str, k: usize) -> M3 {
    [1, 2, 3].map(|i| [1, 2, 3].map(|j| row_value(r, &format!("{name}_{i}{j}"), k)))
}

fn row_value(r: &SimResult, name: &str, k: usize) -> f64 {
    let j = r
        .column(name)
        .unwrap_or_else(|| panic!("no variable `{name}` in the result"));
    r.rows[k][j]
}

/// Worst `| |Q| - 1 |` and worst entry of `T T^T - I` of the joint `joint` over the run.
fn norm_and_orthogonality(r: &SimResult, joint: &str) -> (f64, f64) {
    let (mut dq, mut dr) = (0.0f64, 0.0f64);
    for k in 0..r.times.len() {
        let q: f64 = (0..4)
            .map(|i| row_value(r, &format!("{joint}.Q_{i}"), k).powi(2))
            .sum();
        dq = dq.max((q.sqrt() - 1.0).abs());
        let t = mat_at(r, &format!("{joint}.T"), k);
        let p = mat_mul(&t, &transpose(&t));
        for (i, row) in p.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                let id = if i == j { 1.0 } else { 0.0 };
                dr = dr.max((v - id).abs());
            }
        }
    }
    (dq, dr)
}

/// |Q| within 1e-9 of 1 (the brief's bound; the stabilisation keeps the drift near the
/// integration tolerance) and `T` orthogonal to 1e-12 (it is exact up to round-off by
/// construction, `A(Q)/|Q|^2`, so only a few ulps remain).
#[track_caller]
fn assert_unit_and_orthogonal(r: &SimResult, joint: &str) {
    let (dq, dr) = norm_and_orthogonality(r, joint);
    eprintln!("{joint}: | |Q| - 1 | <= {dq:e}, |T T^T - I| <= {dr:e}");
    assert!(dq < 1e-9, "{joint}: | |Q| - 1 | reached {dq:e}");
    assert!(dr < 1e-12, "{joint}: T T^T - I reached {dr:e}");
}

fn param(model: &CompiledModel, overrides: &[(&str, f64)]) -> Vec<f64> {
    let mut o = model.param_set();
    for (n, v) in overrides {
        let k = model
            .param_id(n)
            .unwrap_or_else(|| panic!("no parameter `{n}`"));
        o.set(k, *v).expect("settable");
    }
    o.values()
}

#[test]
fn spinning_body_in_free_fall_follows_the_parabola_and_the_torque_free_rotation() {
    let (_, model) = compile("models/reference/free_body_spin.toml");
    let opts = options(2.0, 1e-10, 1e-10, OutputTimes::Interval(0.01));
    let r = simulate(&model, &model.default_parameters(), &opts).expect("simulate");
    // Start values and parameters of the model file.
    let h = 20f64.to_radians();
    let a0 = quat_to_matrix([
        h.cos(),
        h.sin() / 3.0,
        2.0 * h.sin() / 3.0,
        2.0 * h.sin() / 3.0,
    ]);
    let (r0, v0, w0) = ([0.0, 0.0, 1.0], [1.0, 0.5, 4.0], [3.0, -2.0, 20.0]);
    let r_cm = [0.05, -0.02, 0.1];
    let (i1, i3) = (0.02, 0.035);
    // Centre of mass: position and velocity at t = 0, then the parabola.
    let c_off = mat_vec(&a0, &r_cm);
    let c0 = [0, 1, 2].map(|i| r0[i] + c_off[i]);
    let wxc = cross(&w0, &c_off);
    let vc0 = [0, 1, 2].map(|i| v0[i] + wxc[i]);
    let g = [0.0, 0.0, -G];
    // Torque-free axisymmetric body (I_11 = I_22 = i1 about the CoM): with L the constant
    // angular momentum and w3 the constant spin component, the body-to-world rotation is
    // A(t) = Rot(L/|L|, |L| t / i1) A0 Rot(e3, (i1 - i3) w3 t / i1) (Goldstein, Classical
    // Mechanics, 3rd ed., 5.6: precession about L, body-cone rotation about the symmetry axis).
    let wb0 = mat_vec(&transpose(&a0), &w0);
    let lb = [i1 * wb0[0], i1 * wb0[1], i3 * wb0[2]];
    let l = mat_vec(&a0, &lb);
    let ln = norm(&l);
    let l_hat = l.map(|x| x / ln);
    let (prec, body_rate) = (ln / i1, (i1 - i3) * wb0[2] / i1);
    let (mut worst_c, mut worst_r) = (0.0f64, 0.0f64);
    for (k, &t) in r.times.iter().enumerate() {
        let want_c = [0, 1, 2].map(|i| c0[i] + vc0[i] * t + 0.5 * g[i] * t * t);
        let (rr, c) = (vec_at(&r, "joint.r_rel", k), vec_at(&r, "body.c", k));
        for i in 0..3 {
            worst_c = worst_c.max((rr[i] + c[i] - want_c[i]).abs());
        }
        let a = mat_mul(
            &mat_mul(&rodrigues(&l_hat, prec * t), &a0),
            &rodrigues(&[0.0, 0.0, 1.0], body_rate * t),
        );
        let want_t = transpose(&a);
        let got_t = mat_at(&r, "joint.T", k);
        for i in 0..3 {
            for j in 0..3 {
                worst_r = worst_r.max((got_t[i][j] - want_t[i][j]).abs());
            }
        }
    }
    // The CoM moves about 8 m and the body turns about 40 rad in 2 s; at rtol = atol = 1e-10
    // the integration error is 5e-9 m and 8e-9 (measured), while a wrong lever arm, a missing Coriolis term or a
    // wrong quaternion sign would show at order 1e-2 or more.
    assert!(worst_c < 1e-7, "CoM off the parabola by {worst_c:e} m");
    assert!(
        worst_r < 1e-7,
        "rotation off the torque-free motion by {worst_r:e}"
    );
    assert_unit_and_orthogonal(&r, "joint");
    eprintln!("free fall: CoM {worst_c:e} m, rotation {worst_r:e}");
}

/// Principal moments of models/reference/free_body_asymmetric.toml (kg m^2).
const I_ASYM: V3 = [0.01, 0.02, 0.03];

/// Euler's equations of a torque-free rigid body in principal body axes,
/// `I1 w1' = (I2 - I3) w2 w3` and cyclic (Goldstein, Classical Mechanics, 3rd ed., 5.5):
/// a formulation that shares nothing with the engine's quaternion joint.
struct Euler;

impl OdeSystem for Euler {
    fn len(&self) -> usize {
        3
    }

    fn rhs(&mut self, _t: f64, w: &[f64], wd: &mut [f64]) -> Result<(), CallbackError> {
        let [i1, i2, i3] = I_ASYM;
        wd[0] = (i2 - i3) * w[1] * w[2] / i1;
        wd[1] = (i3 - i1) * w[2] * w[0] / i2;
        wd[2] = (i1 - i2) * w[0] * w[1] / i3;
        Ok(())
    }
}

/// Simulates the asymmetric body from the body-frame angular velocity `w0` and checks the
/// body angular velocity against `Euler` at every output time; returns the result.
fn asymmetric_run(w0: V3, t_end: f64, tol: f64) -> SimResult {
    let (_, model) = compile("models/reference/free_body_asymmetric.toml");
    let p = param(&model, &[("w0_x", w0[0]), ("w0_y", w0[1]), ("w0_z", w0[2])]);
    let opts = options(t_end, 1e-12, 1e-12, OutputTimes::Interval(0.02));
    let r = simulate(&model, &p, &opts).expect("simulate");
    let cv_opts = CvodeOptions {
        method: Method::Adams,
        tol: Tolerances {
            rtol: 1e-13,
            atol: Atol::Scalar(1e-13),
        },
        max_num_steps: Some(1_000_000),
        ..CvodeOptions::default()
    };
    let mut cv = Cvode::new(Euler, 0.0, &w0, &cv_opts).expect("cvode");
    let mut worst = 0.0f64;
    for (k, &t) in r.times.iter().enumerate().skip(1) {
        match cv.solve(t, Mode::Normal).expect("integrate") {
            StepOutcome::Reached { .. } => {}
            other => panic!("unexpected {other:?}"),
        }
        let (got, want) = (vec_at(&r, "body.wb", k), cv.y());
        for i in 0..3 {
            worst = worst.max((got[i] - want[i]).abs());
        }
    }
    eprintln!("w0 = {w0:?}: body angular velocity vs Euler's equations {worst:e} 1/s");
    assert!(
        worst < tol,
        "w0 = {w0:?}: body angular velocity off Euler's equations by {worst:e} 1/s"
    );
    r
}

#[test]
fn torque_free_asymmetric_body_conserves_momentum_and_energy() {
    // About 15 revolutions in 10 s (|w| = 9.6 rad/s).
    let r = asymmetric_run([2.0, 5.0, 8.0], 10.0, 1e-7);
    let l_at = |k: usize| {
        let (t, wb) = (mat_at(&r, "joint.T", k), vec_at(&r, "body.wb", k));
        let lb = [0, 1, 2].map(|i| I_ASYM[i] * wb[i]);
        mat_vec(&transpose(&t), &lb)
    };
    let (l0, k0) = (l_at(0), row_value(&r, "body.K", 0));
    let (mut dl, mut dk) = (0.0f64, 0.0f64);
    for k in 0..r.times.len() {
        let l = l_at(k);
        dl = dl.max(norm(&[0, 1, 2].map(|i| l[i] - l0[i])));
        dk = dk.max((row_value(&r, "body.K", k) - k0).abs());
    }
    eprintln!(
        "L drift {:e} relative, K drift {:e} relative",
        dl / norm(&l0),
        dk / k0
    );
    // IDA at rtol 1e-11: the brief's target is 1e-9 relative over many revolutions.
    assert!(
        dl < 1e-9 * norm(&l0),
        "angular momentum drift {dl:e} (|L| = {:e})",
        norm(&l0)
    );
    assert!(
        dk < 1e-9 * k0,
        "kinetic energy drift {dk:e} J (K = {k0:e} J)"
    );
    assert_unit_and_orthogonal(&r, "joint");
}

#[test]
fn spin_about_the_intermediate_axis_flips() {
    // Nearly pure spin about the intermediate axis y, perturbed by 1 % about x and z. The
    // separatrix makes this motion sensitive: the flip time grows like ln(omega/eps)/lambda
    // (lambda = omega sqrt((I2 - I1)(I3 - I2)/(I1 I3)) = 3.5/s here), so a state error moves
    // it by an amount amplified by 1/eps. Measured against Euler's equations: 3e-8 1/s up to
    // 4 s (the first flip is at 1.86 s), 1.1e-6 1/s by 6 s after the flip back (at 5.2 s),
    // both at IDA rtol = atol = 1e-12, so the comparison to 1e-7 covers the first flip.
    let omega = 6.0;
    let r = asymmetric_run([0.05, omega, 0.05], 4.0, 1e-7);
    let wy = series(&r, "body.wb_y");
    let (lo, hi) = wy
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    // The flip: the y component reverses to nearly -omega (energy and momentum allow
    // |w_y| <= omega up to the small perturbation), crossing zero once in these 4 s.
    assert!(lo < -0.9 * omega, "w_y never reversed (min {lo})");
    assert!(hi > 0.9 * omega, "w_y max {hi}");
    let flips = wy
        .windows(2)
        .filter(|p| p[0].signum() != p[1].signum())
        .count();
    assert_eq!(flips, 1, "w_y changed sign {flips} times");
    assert_unit_and_orthogonal(&r, "joint");
}

#[test]
fn spin_through_the_yxz_euler_singularity() {
    // Spin about the body's minor axis x (stable), starting at the identity (a singular
    // attitude of Z-X-Z angles, middle angle 0): the body passes 90 deg about x, where the
    // Y-X-Z angles are singular (beta = +-90 deg), at t = pi/(2 omega).
    let omega = 3.0;
    let r = asymmetric_run([omega, 0.0, 0.0], 4.0, 1e-9);
    let beta = series(&r, "euler.beta");
    let top = beta.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    // Output every 20 ms at 3 rad/s: some sample lies within 0.03 rad of the singular attitude.
    assert!(
        top > std::f64::consts::FRAC_PI_2 - 0.03,
        "beta only reached {top} rad"
    );
    // Exact motion: Q = (cos(omega t/2), sin(omega t/2), 0, 0).
    let mut worst = 0.0f64;
    for (k, &t) in r.times.iter().enumerate() {
        let half = 0.5 * omega * t;
        let want = [half.cos(), half.sin(), 0.0, 0.0];
        for (i, w) in want.iter().enumerate() {
            worst = worst.max((row_value(&r, &format!("joint.Q_{i}"), k) - w).abs());
        }
    }
    eprintln!("spin through the singularity: Q error {worst:e}");
    assert_abs("quaternion error", worst, 0.0, 1e-8);
    assert_unit_and_orthogonal(&r, "joint");
}

#[test]
fn heavy_top_on_a_spherical_joint_precesses_steadily() {
    // Parameters of the model file (as models/reference/heavy_top.toml).
    let (m, d, i3, omega3) = (0.5, 0.04, 4e-4, 150.0);
    let i1 = 2e-4 + m * d * d; // about the fixed point (parallel-axis theorem)
    let theta0 = 30f64.to_radians();
    // Slow root of m g d = W (I3 omega3 - I1 W cos(theta0)) (Goldstein, 3rd ed., 5.7), written
    // without cancellation.
    let (a, b, c) = (i1 * theta0.cos(), -i3 * omega3, m * G * d);
    let w = 2.0 * c / (-b + (b * b - 4.0 * a * c).sqrt());
    let (_, model) = compile("models/reference/free_body_spherical_top.toml");
    let mut opts = options(2.0, 1e-12, 1e-12, OutputTimes::Interval(0.01));
    // As the model file: the torn accelerations get their own tolerance (see there).
    opts.atol_of = ["x", "y", "z"]
        .map(|a| (format!("ball.frame_b.al_{a}"), 1e-6))
        .to_vec();
    let r = simulate(&model, &model.default_parameters(), &opts).expect("simulate");
    eprintln!("spherical top: {} steps", r.stats.steps);
    // The symmetry axis e3 (row 3 of T, the world-to-body transform) precesses about the
    // vertical at the rate W with constant tilt theta0: e3(t) = Rz(W t) (0, -sin, cos).
    let (s, co) = theta0.sin_cos();
    let (mut worst_tilt, mut worst_axis) = (0.0f64, 0.0f64);
    for (k, &t) in r.times.iter().enumerate() {
        let e3 = mat_at(&r, "ball.T", k)[2];
        let want = [s * (w * t).sin(), -s * (w * t).cos(), co];
        worst_tilt = worst_tilt.max((e3[2] - co).abs());
        for i in 0..3 {
            worst_axis = worst_axis.max((e3[i] - want[i]).abs());
        }
    }
    eprintln!("spherical top: tilt {worst_tilt:e}, axis {worst_axis:e}");
    // IDA at rtol 1e-12 over 6.5 rad of precession and 300 rad of spin: measured 6e-10 (tilt)
    // and 1e-9 (axis); 1e-8 leaves a decade, while the gyroscopic approximation of the rate
    // (4.7 % low) or a wrong inertia about the pivot would show at order 1e-2.
    assert!(
        worst_tilt < 1e-8,
        "tilt of the symmetry axis wandered by {worst_tilt:e}"
    );
    assert!(
        worst_axis < 1e-8,
        "symmetry axis off the steady precession by {worst_axis:e}"
    );
    assert_unit_and_orthogonal(&r, "ball");
}
