//! Large-amplitude pendulum (models/reference/pendulum.toml): energy conservation over 100
//! periods, the period against the elliptic-integral formula, and agreement of the three
//! integrators.

mod common;

use std::f64::consts::PI;

use common::{assert_rel, compile, options, series};
use fairway::sim::{simulate, OutputTimes, SimResult, SolverChoice};

const MODEL: &str = "models/reference/pendulum.toml";

/// Standard gravity, m/s^2 (CGPM 1901, as in the model file).
const G: f64 = 9.80665;
/// Rod length, m, and bob mass, kg, of the model file.
const L: f64 = 1.0;
const M: f64 = 1.0;
/// Initial angle of the model file: 60 degrees.
const PHI0: f64 = PI / 3.0;
/// Output spacing of the model file, s.
const DT: f64 = 0.05;

/// Arithmetic-geometric mean (converges quadratically; 1e-15 relative is the f64 limit).
fn agm(mut a: f64, mut b: f64) -> f64 {
    while (a - b).abs() > 1e-15 * a {
        (a, b) = (0.5 * (a + b), (a * b).sqrt());
    }
    a
}

/// Complete elliptic integral of the first kind with modulus k: K(k) = pi / (2 AGM(1, sqrt(1-k^2)))
/// (Abramowitz & Stegun, Handbook of Mathematical Functions, 17.6).
fn elliptic_k(k: f64) -> f64 {
    PI / (2.0 * agm(1.0, (1.0 - k * k).sqrt()))
}

/// Period of the pendulum released from rest at `phi0`: T = 4 sqrt(L/g) K(sin(phi0/2))
/// (Landau & Lifshitz, Mechanics, section 11).
fn period(phi0: f64) -> f64 {
    4.0 * (L / G).sqrt() * elliptic_k((phi0 / 2.0).sin())
}

/// The times where phi crosses zero upwards. Between two samples phi is replaced by the cubic
/// Hermite interpolant of (phi, w = phi') at both ends, whose error is at most
/// dt^4/384 max|phi''''| (~ 5e-7 rad over a sample interval next to phi = 0, and much less at
/// the crossing itself, where phi'''' = (g/L)(w^2 + g/L) sin(phi) vanishes): measured 1.3e-8 s
/// in time. Its root is found by bisection.
fn upward_crossings(r: &SimResult) -> Vec<f64> {
    let (t, phi, w) = (&r.times, series(r, "phi"), series(r, "w"));
    let mut out = Vec::new();
    for k in 1..t.len() {
        let (t0, t1) = (t[k - 1], t[k]);
        if !(phi[k - 1] < 0.0 && phi[k] >= 0.0) || t1 <= t0 {
            continue;
        }
        let h = t1 - t0;
        let hermite = |s: f64| {
            let (s2, s3) = (s * s, s * s * s);
            (2.0 * s3 - 3.0 * s2 + 1.0) * phi[k - 1]
                + (s3 - 2.0 * s2 + s) * h * w[k - 1]
                + (-2.0 * s3 + 3.0 * s2) * phi[k]
                + (s3 - s2) * h * w[k]
        };
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if hermite(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        out.push(t0 + 0.5 * (lo + hi) * h);
    }
    out
}

/// 100 periods plus a little, so that 100 upward crossings (the first is after 3/4 T) fit.
fn t_end() -> f64 {
    101.0 * period(PHI0)
}

fn run(solver: SolverChoice) -> SimResult {
    let (_, model) = compile(MODEL);
    let mut o = options(t_end(), 1e-10, 1e-12, OutputTimes::Interval(DT));
    o.solver = solver;
    o.max_steps = 1_000_000;
    match simulate(&model, &model.default_parameters(), &o) {
        Ok(r) => r,
        Err(e) => panic!("{MODEL} with {solver:?}: {e}"),
    }
}

/// Energy and period of one run.
fn check_run(r: &SimResult, energy_tol: f64) {
    let e0 = M * G * L * (1.0 - PHI0.cos());
    let e = series(r, "E");
    assert_rel("E(0)", e[0], e0, 1e-15);
    let worst = e.iter().map(|&x| ((x - e0) / e0).abs()).fold(0.0, f64::max);
    assert!(
        worst <= energy_tol,
        "{}: energy drifts by {worst:.3e} relative (allowed {energy_tol:.1e})",
        r.solver
    );

    let t = period(PHI0);
    let crossings = upward_crossings(r);
    assert!(crossings.len() >= 100, "{} crossings", crossings.len());
    // The first upward crossing comes three quarters of a period after the release from rest.
    assert_rel("first upward crossing", crossings[0], 0.75 * t, 1e-7);
    // Each single period: an rtol 1e-10 run's phase error grows by ~1e-8 of a period per period
    // (measured: at most 1.7e-8 for any solver) and the interpolated crossings are good to
    // ~1e-8 s, so 1e-7 relative is a safe bound.
    for (k, pair) in crossings.windows(2).enumerate() {
        assert_rel(&format!("period {}", k + 1), pair[1] - pair[0], t, 1e-7);
    }
    // Over 100 periods the phase error accumulates (measured: 7e-7 T for CVODE BDF, 1e-7 T for
    // Adams); PHASE_TOL periods bounds it, so the mean period is good to PHASE_TOL / 100.
    let mean = (crossings[100] - crossings[0]) / 100.0;
    assert_rel("mean period over 100 periods", mean, t, PHASE_TOL / 100.0);
}

/// Accumulated phase error allowed after 100 periods, in periods.
const PHASE_TOL: f64 = 2e-6;

#[test]
fn elliptic_integral_by_agm_matches_known_values() {
    // K(0) = pi/2; K(sin 30 deg) = 1.685750354812596 (Abramowitz & Stegun, table 17.1,
    // modular angle 30 deg); small-amplitude limit of the period is 2 pi sqrt(L/g).
    assert_rel("K(0)", elliptic_k(0.0), PI / 2.0, 1e-15);
    assert_rel("K(1/2)", elliptic_k(0.5), 1.685750354812596, 1e-14);
    assert_rel("T(1e-4)", period(1e-4), 2.0 * PI * (L / G).sqrt(), 1e-8);
}

#[test]
fn cvode_bdf_conserves_energy_and_has_the_elliptic_period() {
    let r = run(SolverChoice::Auto);
    assert_eq!(r.solver, "cvode-bdf");
    // BDF damps oscillations slightly (its local error on a rotation always shrinks the
    // amplitude), so the energy error grows linearly over the ~4e4 steps of 100 periods, each
    // contributing a few times 1e-12: measured 1.7e-7 relative. 3e-7 bounds it.
    check_run(&r, 3e-7);
}

#[test]
fn adams_and_ida_agree_with_bdf() {
    let bdf = run(SolverChoice::CvodeBdf);
    let adams = run(SolverChoice::CvodeAdams);
    let ida = run(SolverChoice::Ida);
    assert_eq!(adams.solver, "cvode-adams");
    assert_eq!(ida.solver, "ida");
    // Adams-Moulton barely damps this oscillation (measured energy drift 3.4e-8 relative) and
    // IDA's BDF, with its own step-size choices, drifts by 6.5e-8: both within 1e-7.
    check_run(&adams, 1e-7);
    check_run(&ida, 1e-7);
    // The three runs record the same times and agree on the angle: each is at most PHASE_TOL
    // periods off in phase after 100 periods, so two differ by at most
    // 2 x PHASE_TOL x T x max|w| = 2 x 2e-6 x 2.15 s x 3.13 rad/s = 2.7e-5 rad.
    let max_w = (2.0 * G / L * (1.0 - PHI0.cos())).sqrt();
    let phi_tol = 2.0 * PHASE_TOL * period(PHI0) * max_w;
    assert_eq!(bdf.times, adams.times);
    assert_eq!(bdf.times, ida.times);
    let (p_bdf, p_adams, p_ida) = (
        series(&bdf, "phi"),
        series(&adams, "phi"),
        series(&ida, "phi"),
    );
    for k in 0..bdf.times.len() {
        let t = bdf.times[k];
        assert!(
            (p_adams[k] - p_bdf[k]).abs() < phi_tol,
            "phi at {t}: adams {} vs bdf {}",
            p_adams[k],
            p_bdf[k]
        );
        assert!(
            (p_ida[k] - p_bdf[k]).abs() < phi_tol,
            "phi at {t}: ida {} vs bdf {}",
            p_ida[k],
            p_bdf[k]
        );
    }
}
