//! 3-D compound pendulum (models/reference/compound_pendulum.toml) built from World, Revolute
//! and Body: a full inertia tensor, a horizontal axis along no world axis and a centre of mass
//! with an axial offset. Its period must be that of I_axis q'' = -m g d sin q.

mod common;

use std::f64::consts::PI;

use common::{assert_rel, compile, options};
use fairway::sim::{simulate, OutputTimes};

const MODEL: &str = "models/reference/compound_pendulum.toml";

/// Standard gravity, m/s^2 (the World's default; 3rd CGPM 1901).
const G: f64 = 9.80665;
/// Mass, kg, and distance of the centre of mass from the axis, m (model file).
const M: f64 = 2.0;
const D: f64 = 0.25;
/// Release angle: 0.5 degrees.
const Q0: f64 = 0.5 * PI / 180.0;

/// Moment of inertia about the joint axis, kg m^2, by the parallel-axis theorem:
/// u^T I_cm u + m d^2 with u = (1, 1, 0)/sqrt(2) and the tensor of the model file.
fn i_axis() -> f64 {
    let (i11, i22, i12) = (0.02, 0.03, 0.002);
    let u = [1.0 / 2f64.sqrt(), 1.0 / 2f64.sqrt(), 0.0];
    let quad = i11 * u[0] * u[0] + i22 * u[1] * u[1] + 2.0 * i12 * u[0] * u[1];
    quad + M * D * D
}

/// Arithmetic-geometric mean (quadratic convergence to the f64 limit).
fn agm(mut a: f64, mut b: f64) -> f64 {
    while (a - b).abs() > 1e-15 * a {
        (a, b) = (0.5 * (a + b), (a * b).sqrt());
    }
    a
}

/// Complete elliptic integral of the first kind, K(k) = pi / (2 AGM(1, sqrt(1 - k^2)))
/// (Abramowitz & Stegun 17.6).
fn elliptic_k(k: f64) -> f64 {
    PI / (2.0 * agm(1.0, (1.0 - k * k).sqrt()))
}

#[test]
fn compound_pendulum_period_matches_the_parallel_axis_formula() {
    let (_, model) = compile(MODEL);
    let opts = options(5.0, 1e-10, 1e-12, OutputTimes::Interval(0.01));
    let r = simulate(&model, &model.default_parameters(), &opts).expect("simulate");
    let t: Vec<f64> = r
        .events
        .iter()
        .filter(|e| e.name == "upward")
        .map(|e| e.t)
        .collect();
    assert!(
        t.len() >= 4,
        "expected 4 upward crossings in 5 s, got {t:?}"
    );
    let omega2 = M * G * D / i_axis();
    let linear = 2.0 * PI / omega2.sqrt();
    let exact = 4.0 / omega2.sqrt() * elliptic_k((Q0 / 2.0).sin());
    for w in t.windows(2) {
        let period = w[1] - w[0];
        // Exact period: events are located to ~1e-12 s and rtol 1e-10 keeps the phase error
        // over a period near 1e-9 relative; 1e-8 leaves a margin.
        assert_rel("period vs elliptic formula", period, exact, 1e-8);
        // Small-oscillation formula: differs by the amplitude term q0^2/16 = 4.76e-6.
        assert_rel("period vs 2 pi sqrt(I/(m g d))", period, linear, 1e-5);
    }
    // Released from rest at +q0, the angle falls through zero first and rises through it three
    // quarters of a period after release.
    assert_rel("first upward crossing", t[0], 0.75 * exact, 1e-8);
    // Energy is conserved (no damping): K + U at the end equals U at release.
    let e = |k: usize| {
        r.rows[k][r.column("body.K").expect("K")] + r.rows[k][r.column("body.U").expect("U")]
    };
    let scale = M * G * D * (1.0 - Q0.cos());
    let drift = (e(r.rows.len() - 1) - e(0)).abs();
    assert!(
        drift < 1e-6 * scale,
        "energy drift {drift:e} J vs swing energy {scale:e} J"
    );
}
