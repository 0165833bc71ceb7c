//! `fairway modes` and `sim::linearize`: modes of models with known frequencies.
//!
//! Tolerances: the state matrix comes from exact derivatives, so the only errors are those of
//! dense LU and the QR eigenvalue iteration, a few ε‖A‖ absolute (1e-15 relative to the largest
//! eigenvalue for these well-conditioned 2-6 state systems); 1e-9 relative leaves six decades
//! of margin. The compound pendulum goes through the elimination of its algebraic unknown and
//! its rotation matrices at q = 0, still exact up to round-off, so it gets the same 1e-9.

mod common;

use std::f64::consts::PI;
use std::process::Command;

use common::{assert_abs, assert_rel, compile, repo_path};
use fairway::sim::linearize::{linearize_after, linearize_at_start};
use fairway::sim::Mode;

/// The modes of a model file with parameters overridden by name, at t = 0.
fn modes_of(rel: &str, sets: &[(&str, f64)]) -> Vec<Mode> {
    let (_, model) = compile(rel);
    let mut p = model.param_set();
    for &(name, v) in sets {
        p.set_by_name(name, v).expect("parameter");
    }
    let lin = linearize_at_start(&model, &p.values(), 0.0).expect("linearize");
    lin.modes().expect("modes")
}

#[test]
fn spring_mass_chain_matches_the_closed_form_frequencies() {
    // Fixed-fixed uniform chain of n masses m and n + 1 springs k:
    // omega_j = 2 sqrt(k/m) sin(j pi / (2 (n + 1))).
    let (m, k, n): (f64, f64, usize) = (0.5, 200.0, 3);
    let modes = modes_of("tests/models/spring_mass_chain.toml", &[]);
    assert_eq!(modes.len(), n, "{modes:?}");
    for (j, mode) in modes.iter().enumerate() {
        let j1 = (j + 1) as f64;
        let omega = 2.0 * (k / m).sqrt() * (j1 * PI / (2.0 * (n as f64 + 1.0))).sin();
        assert_rel("frequency", mode.frequency_hz, omega / (2.0 * PI), 1e-9);
        assert_rel("imaginary part", mode.im, omega, 1e-9);
        assert_abs(
            "damping ratio",
            mode.damping_ratio.expect("not rigid"),
            0.0,
            1e-9,
        );
        assert!(!mode.rigid);
    }
    // The first mode moves the middle mass most, the ends by 1/sqrt(2) of it (sin(j i pi/4)).
    let first = &modes[0].dominant_states;
    assert_eq!(first[0].0, "v2", "{first:?}");
    assert_rel("end mass", first[1].1, 0.5f64.sqrt(), 1e-9);
}

#[test]
fn damped_oscillator_has_the_damping_ratio_and_damped_frequency() {
    let (m, k, c): (f64, f64, f64) = (3.0, 500.0, 12.0);
    let modes = modes_of(
        "tests/models/damped_oscillator.toml",
        &[("m", m), ("k", k), ("c", c)],
    );
    assert_eq!(modes.len(), 1, "{modes:?}");
    let omega_n = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    assert_rel(
        "natural frequency",
        modes[0].frequency_hz,
        omega_n / (2.0 * PI),
        1e-9,
    );
    assert_rel("damping ratio", modes[0].damping_ratio.unwrap(), zeta, 1e-9);
    assert_rel(
        "damped frequency",
        modes[0].im,
        omega_n * (1.0 - zeta * zeta).sqrt(),
        1e-9,
    );
    assert_rel("decay rate", -modes[0].re, zeta * omega_n, 1e-9);
}

#[test]
fn compound_pendulum_small_oscillation_frequency_through_the_algebraic_elimination() {
    // models/reference/compound_pendulum.toml: m = 2 kg, d = 0.25 m, I about the axis
    // (1, 1, 0)/sqrt(2) by the parallel-axis theorem; hanging equilibrium q0 = 0.
    let (m, d, g): (f64, f64, f64) = (2.0, 0.25, 9.80665);
    let (i11, i22, i12) = (0.02, 0.03, 0.002);
    let i_axis = (i11 + i22 + 2.0 * i12) / 2.0 + m * d * d;
    let rel = "models/reference/compound_pendulum.toml";
    let (_, model) = compile(rel);
    assert!(
        model.slots().len() > model.n_states(),
        "the test needs algebraic unknowns to eliminate"
    );
    let modes = modes_of(rel, &[("q0", 0.0)]);
    assert_eq!(modes.len(), 1, "{modes:?}");
    let f = (m * g * d / i_axis).sqrt() / (2.0 * PI);
    assert_rel("pendulum frequency", modes[0].frequency_hz, f, 1e-9);
    assert_abs("damping ratio", modes[0].damping_ratio.unwrap(), 0.0, 1e-9);
}

#[test]
fn linearizing_after_a_run_uses_the_state_reached() {
    // The simple pendulum released at 0.1 rad: the linearization at the state reached is
    // omega^2 = (g/L) cos(phi(T)); at T = half a small-amplitude period phi ~ -phi0.
    let (_, model) = compile("models/reference/pendulum.toml");
    let mut p = model.param_set();
    p.set_by_name("phi0", 0.1).unwrap();
    let opts = fairway::sim::SimOptions {
        t_end: 0.7,
        rtol: 1e-10,
        atol: 1e-12,
        ..Default::default()
    };
    let lin = linearize_after(&model, &p.values(), &opts).expect("linearize");
    assert_rel("time", lin.t, 0.7, 1e-12);
    let phi = lin.y[model.slots().get("phi").unwrap().index()];
    assert!(phi.abs() > 0.05 && phi.abs() < 0.1, "phi(0.7) = {phi}");
    let modes = lin.modes().unwrap();
    let omega = (9.80665 * phi.cos()).sqrt();
    assert_rel("frequency at T", modes[0].im, omega, 1e-9);
}

fn fairway(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fairway"))
        .args(args)
        .current_dir(repo_path(""))
        .output()
        .expect("run fairway")
}

#[test]
fn cli_json_parses_and_bad_values_exit_2() {
    let out = fairway(&[
        "modes",
        "tests/models/damped_oscillator.toml",
        "--set",
        "c=16 N*s/m",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let mode = &v["modes"][0];
    // m = 2 kg, k = 800 N/m: omega_n = 20 rad/s; c = 16: zeta = 16 / (2 * 40) = 0.2.
    assert_rel(
        "frequency_hz",
        mode["frequency_hz"].as_f64().unwrap(),
        20.0 / (2.0 * PI),
        1e-9,
    );
    assert_rel(
        "damping_ratio",
        mode["damping_ratio"].as_f64().unwrap(),
        0.2,
        1e-9,
    );
    assert_rel(
        "eigenvalue_re",
        mode["eigenvalue_re_per_s"].as_f64().unwrap(),
        -4.0,
        1e-9,
    );
    assert_eq!(v["states"], serde_json::json!(["x", "v"]));
    assert_eq!(mode["dominant_states"][0]["state"], "v");

    let text = fairway(&["modes", "tests/models/damped_oscillator.toml"]);
    assert!(text.status.success());
    assert!(String::from_utf8_lossy(&text.stdout).contains("0.100000"));

    for bad in [
        vec!["--set", "nosuch=1"],
        vec!["--set", "k=3 s"],
        vec!["--set", "k"],
        vec!["--at", "-1 s"],
        vec!["--at", "soon"],
        vec!["--model", "NoSuchType"],
    ] {
        let mut args = vec!["modes", "tests/models/damped_oscillator.toml"];
        args.extend(&bad);
        let out = fairway(&args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{bad:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // A model error exits 1: --at on a model with discrete variables.
    let discrete = fairway(&["modes", "tests/models/clutch.toml", "--at", "0.1 s"]);
    assert_eq!(discrete.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&discrete.stderr).contains("discrete variables"));
    let missing = fairway(&["modes", "tests/models/no_such_file.toml"]);
    assert_eq!(missing.status.code(), Some(1));
}

#[test]
fn the_example_of_docs_linear_analysis_is_what_the_command_prints() {
    let doc = std::fs::read_to_string(repo_path("docs/linear-analysis.md")).expect("read doc");
    let prompt = "$ fairway modes tests/models/damped_oscillator.toml\n";
    let start = doc.find(prompt).expect("the example in the doc") + prompt.len();
    let shown = &doc[start..start + doc[start..].find("```").expect("end of block")];
    let out = fairway(&["modes", "tests/models/damped_oscillator.toml"]);
    assert!(out.status.success());
    assert_eq!(String::from_utf8_lossy(&out.stdout), shown);
}

#[test]
fn free_fall_has_two_rigid_body_modes_without_damping_ratio() {
    // The bouncing ball between bounces: h' = v, v' = -g, so A = [[0, 1], [0, 0]] (a double
    // zero eigenvalue): rigid-body modes, `damping_ratio` null in JSON.
    let out = fairway(&["modes", "models/reference/bouncing_ball.toml", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let modes = v["modes"].as_array().expect("modes");
    assert_eq!(modes.len(), 2);
    for m in modes {
        assert_eq!(m["rigid"], true);
        assert!(m["damping_ratio"].is_null());
        assert_eq!(m["frequency_hz"].as_f64(), Some(0.0));
    }
}

#[test]
fn rigid_body_modes_come_first_then_ascending_frequency() {
    // The damped oscillator without its spring (k = 0) is a free mass with a damper:
    // eigenvalues 0 (position, no restoring force) and -c/m (m = 2 kg, c = 8 N s/m).
    let modes = modes_of("tests/models/damped_oscillator.toml", &[("k", 0.0)]);
    assert_eq!(modes.len(), 2, "{modes:?}");
    assert!(
        modes[0].rigid && modes[0].damping_ratio.is_none(),
        "{modes:?}"
    );
    // The other: a real eigenvalue -c/m = -4 1/s, damping ratio 1.
    assert!(!modes[1].rigid);
    assert_rel("decay", modes[1].re, -8.0 / 2.0, 1e-12);
    assert_eq!(modes[1].im, 0.0);
    assert_rel("damping ratio", modes[1].damping_ratio.unwrap(), 1.0, 1e-12);
    let chain = modes_of("tests/models/spring_mass_chain.toml", &[]);
    assert!(chain
        .windows(2)
        .all(|w| w[0].frequency_hz < w[1].frequency_hz));
}
