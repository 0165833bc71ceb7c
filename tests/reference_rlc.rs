//! Series RLC circuit (models/reference/rlc.toml) against its analytic step response, and the
//! current law that the acausal connections must produce.

mod common;

use common::{assert_abs, compile, options, series};
use fairway::sim::{simulate, OutputTimes, SimResult, SolverChoice};

const MODEL: &str = "models/reference/rlc.toml";

// Component values of the model file.
const V: f64 = 10.0; // V
const R: f64 = 1.0; // ohm
const L: f64 = 1e-3; // H
const C: f64 = 100e-6; // F

/// Analytic capacitor voltage and loop current of the underdamped series RLC step response
/// (Alexander & Sadiku, "Fundamentals of Electric Circuits", 5th ed., section 8.5; the same
/// formulas as the model file's header).
fn analytic(t: f64) -> (f64, f64) {
    let alpha = R / (2.0 * L);
    let w0 = 1.0 / (L * C).sqrt();
    let wd = (w0 * w0 - alpha * alpha).sqrt();
    let decay = (-alpha * t).exp();
    let vc = V * (1.0 - decay * ((wd * t).cos() + alpha / wd * (wd * t).sin()));
    let i = V / (L * wd) * decay * (wd * t).sin();
    (vc, i)
}

/// The file's settings: 10 ms (about five damped periods), rtol 1e-8, atol 1e-10, 0.05 ms
/// outputs.
fn run(solver: SolverChoice) -> SimResult {
    let (_, model) = compile(MODEL);
    let mut o = options(10e-3, 1e-8, 1e-10, OutputTimes::Interval(0.05e-3));
    o.solver = solver;
    match simulate(&model, &model.default_parameters(), &o) {
        Ok(r) => r,
        Err(e) => panic!("{MODEL} with {solver:?}: {e}"),
    }
}

/// Global error of a BDF run is typically 10-100 times the local tolerance; with rtol 1e-8 on
/// values of about 10 V and 3 A this allows 1e-5 V and 3e-6 A (scale x rtol x 100), far below the
/// size of any modelling mistake (a wrong sign or factor changes values by volts and amperes).
const VC_TOL: f64 = 100.0 * 1e-8 * V;
const I_TOL: f64 = 100.0 * 1e-8 * V / (L * 3122.0);

fn check_against_analytic(r: &SimResult) {
    assert_eq!(r.times.len(), 201, "0 to 10 ms every 0.05 ms");
    let vc = series(r, "capacitor.v");
    let il = series(r, "inductor.i");
    for (k, &t) in r.times.iter().enumerate() {
        let (vc_exact, i_exact) = analytic(t);
        assert_abs(&format!("capacitor.v at t = {t}"), vc[k], vc_exact, VC_TOL);
        assert_abs(&format!("inductor.i at t = {t}"), il[k], i_exact, I_TOL);
    }
    // The response really is the underdamped one (overshoot above V near t = pi/wd ~ 1 ms).
    let peak = vc.iter().copied().fold(f64::MIN, f64::max);
    assert!(peak > 1.5 * V, "overshoot expected, peak {peak}");
}

#[test]
fn cvode_matches_the_analytic_step_response() {
    let r = run(SolverChoice::Auto);
    assert_eq!(r.solver, "cvode-bdf", "the RLC circuit reduces to an ODE");
    check_against_analytic(&r);
}

#[test]
fn ida_matches_the_analytic_step_response() {
    let r = run(SolverChoice::Ida);
    assert_eq!(r.solver, "ida");
    check_against_analytic(&r);
}

#[test]
fn one_loop_current_and_no_ground_current() {
    let r = run(SolverChoice::Auto);
    let i_r = series(&r, "resistor.i");
    let i_l = series(&r, "inductor.i");
    let i_c = series(&r, "capacitor.i");
    let i_s = series(&r, "source.i");
    let i_g = series(&r, "ground.p.i");
    // These follow from the connection equations alone (alias elimination), so they hold to
    // rounding: 1e-12 A is a few ulps of currents up to ~3 A.
    let eps = 1e-12;
    for k in 0..r.times.len() {
        let t = r.times[k];
        assert_abs(
            &format!("resistor.i = inductor.i at {t}"),
            i_r[k],
            i_l[k],
            eps,
        );
        assert_abs(
            &format!("capacitor.i = inductor.i at {t}"),
            i_c[k],
            i_l[k],
            eps,
        );
        // source.i flows from p to n through the source, against the loop current.
        assert_abs(
            &format!("source.i = -inductor.i at {t}"),
            i_s[k],
            -i_l[k],
            eps,
        );
        assert_abs(&format!("ground.p.i at {t}"), i_g[k], 0.0, eps);
    }
    // Kirchhoff's voltage law around the loop: source = resistor + inductor + capacitor.
    let v_s = series(&r, "source.v");
    let v_r = series(&r, "resistor.v");
    let v_l = series(&r, "inductor.v");
    let v_c = series(&r, "capacitor.v");
    for k in 0..r.times.len() {
        assert_abs(
            &format!("loop voltages at {}", r.times[k]),
            v_r[k] + v_l[k] + v_c[k],
            v_s[k],
            1e-12 * V,
        );
    }
}
