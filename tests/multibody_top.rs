//! Heavy symmetric top (models/reference/heavy_top.toml): three revolutes in series (Z-X-Z Euler
//! angles) and a Body, started in steady precession. The nutation angle must stay constant and
//! the precession rate must be the slow root of the steady-precession condition; the
//! gyroscopic approximation m g d / (I3 omega3) must be off by the predicted first-order term.

mod common;

use common::{assert_rel, compile, options, series};
use fairway::sim::{simulate, OutputTimes};

/// Parameters of the model file.
const G: f64 = 9.80665;
const M: f64 = 0.5;
const D: f64 = 0.04;
const I1: f64 = 2e-4 + M * D * D; // about the fixed point (parallel-axis theorem)
const I3: f64 = 4e-4;
const OMEGA3: f64 = 150.0;

fn theta0() -> f64 {
    30f64.to_radians()
}

/// Slow root of m g d = W (I3 omega3 - I1 W cos(theta0)) (Goldstein, Classical Mechanics,
/// 3rd ed., section 5.7).
fn steady_precession() -> f64 {
    let (a, b, c) = (I1 * theta0().cos(), -I3 * OMEGA3, M * G * D);
    // a W^2 + b W + c = 0, slow root; written without cancellation.
    2.0 * c / (-b + (b * b - 4.0 * a * c).sqrt())
}

#[test]
fn heavy_top_precesses_at_the_steady_rate() {
    let (_, model) = compile("models/reference/heavy_top.toml");
    let opts = options(2.0, 1e-10, 1e-10, OutputTimes::Interval(0.01));
    let r = simulate(&model, &model.default_parameters(), &opts).expect("simulate");
    let (t, phi, theta) = (
        &r.times,
        series(&r, "precession.q"),
        series(&r, "nutation.q"),
    );
    let exact = steady_precession();
    // No nutation: started exactly on the steady solution, theta stays at theta0 up to the
    // integration error (rtol 1e-10).
    let dev = theta
        .iter()
        .map(|v| (v - theta0()).abs())
        .fold(0.0, f64::max);
    assert!(dev < 1e-7, "nutation angle wandered by {dev:e} rad");
    // Uniform precession at the exact rate.
    let last = t.len() - 1;
    assert_rel("precession rate", phi[last] / t[last], exact, 1e-7);
    // Gyroscopic approximation: with eps = I1 m g d cos(theta0) / (I3 omega3)^2 (= 0.047 here),
    // the slow root is W = W_gyro (1 + eps + 2 eps^2 + ...), so the approximation is low by
    // about eps; the measured ratio must match 1 + eps to within 3 eps^2.
    let gyro = M * G * D / (I3 * OMEGA3);
    let eps = I1 * M * G * D * theta0().cos() / (I3 * OMEGA3).powi(2);
    let ratio = (phi[last] / t[last]) / gyro;
    assert!(
        (ratio - (1.0 + eps)).abs() < 3.0 * eps * eps,
        "rate / gyroscopic rate = {ratio}, first-order prediction {}",
        1.0 + eps
    );
}
