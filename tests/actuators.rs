//! The actuator library (models/library/actuators.toml) run through the engine with the harness
//! models models/reference/actuator_*.toml: the torque-velocity scaling of \[McNally2018] eqs.
//! 4-5 at the paper's Figure 2 example, the activation curve of eq. (1), the shoulder split of
//! eqs. (2)-(3), the double-exponential passive torque, and the energy balance of a driven joint.
//!
//! Reference values are computed here from the published formulas (\[McNally2018] §2.1;
//! golf-data §2 and §4, i.e. docs/golf-data.md), written out independently of the model file,
//! plus a few numbers worked by hand.

mod common;

use common::{assert_abs, assert_rel, compile, options, series, value_at};
use fairway::sim::{simulate, CompiledModel, OutputTimes, SimResult};

const TORQUE_VELOCITY: &str = "models/reference/actuator_torque_velocity.toml";
const ACTIVATION: &str = "models/reference/actuator_activation.toml";
const SHOULDER: &str = "models/reference/actuator_shoulder.toml";
const PASSIVE: &str = "models/reference/actuator_passive.toml";
const JOINT: &str = "models/reference/actuator_joint.toml";
const HOLD: &str = "models/reference/actuator_hold.toml";

// The Figure 2 example of [McNally2018] (section 2.1) and the [vanSoest1993] constants it uses.
const T_FIG2: f64 = 50.0; // N*m
const OMEGA_MAX: f64 = 10.0; // rad/s
const GAMMA: f64 = 3.0;
const S: f64 = 2.0;
const T_R: f64 = 1.5;

/// \[McNally2018] eq. (4) for w >= 0 (clamped to 0 above omega_max, golf-data §2.2) and eq. (5) for
/// w < 0, as published: the torque-velocity factor T_new / T.
fn f_v(w: f64, omega_max: f64) -> f64 {
    if w < 0.0 {
        ((1.0 - T_R) * omega_max + S * w * T_R * (GAMMA + 1.0))
            / ((1.0 - T_R) * omega_max + S * w * (GAMMA + 1.0))
    } else if w < omega_max {
        (omega_max - w) / (omega_max + GAMMA * w)
    } else {
        0.0
    }
}

/// Runs `model` with parameters overridden by flat name, recording at `times` (and t_end).
fn run(model: &CompiledModel, set: &[(&str, f64)], t_end: f64, times: Vec<f64>) -> SimResult {
    let mut overrides = model.param_set();
    for &(name, v) in set {
        let k = model
            .param_id(name)
            .unwrap_or_else(|| panic!("no parameter `{name}` in {}", model.name()));
        overrides.set(k, v).expect("settable");
    }
    let p = overrides.values();
    let o = options(t_end, 1e-10, 1e-12, OutputTimes::Times(times));
    simulate(model, &p, &o).unwrap_or_else(|e| panic!("{} with {set:?}: {e}", model.name()))
}

/// The value of a parameter after defaults and derived values are computed.
fn param(model: &CompiledModel, p: &[f64], name: &str) -> f64 {
    p[model
        .param_id(name)
        .unwrap_or_else(|| panic!("no parameter `{name}`"))
        .index()]
}

/// Torque factor tau / T_m of the fully active Figure 2 generator held at joint rate `w`.
fn factor_at_rest_speed(model: &CompiledModel, t_m: f64, w: f64) -> f64 {
    let r = run(
        model,
        &[("gen.T_m", t_m), ("drive.w0", w), ("drive.alpha", 0.0)],
        0.01,
        vec![],
    );
    value_at(&r, "gen.tau", 0.0) / t_m
}

#[test]
fn generator_creates_no_state() {
    // The harness's only state is the work integral of the prescribed-motion flange.
    let (_, model) = compile(TORQUE_VELOCITY);
    assert_eq!(model.n_states(), 1, "states: {:?}", model.slots());
    assert_eq!(model.slots().as_slice(), vec!["drive.W".to_string()]);
}

#[test]
fn figure_2_curve_matches_eqs_4_and_5() {
    let (_, model) = compile(TORQUE_VELOCITY);
    // Hand-worked points: eq. (4) at w = 5 gives 5/25 = 0.2; at w = 2.5, 7.5/17.5 = 3/7;
    // eq. (5) at w = -3 gives (-5 - 36)/(-5 - 24) = 41/29; at w = -1, 17/13.
    let hand = [
        (0.0, 1.0),
        (2.5, 3.0 / 7.0),
        (5.0, 0.2),
        (OMEGA_MAX, 0.0),
        (12.0, 0.0),
        (-1.0, 17.0 / 13.0),
        (-3.0, 41.0 / 29.0),
    ];
    for (w, expected) in hand {
        let f = factor_at_rest_speed(&model, T_FIG2, w);
        assert_abs(&format!("f_v at w = {w}"), f, expected, 1e-14);
        assert_abs(
            &format!("formula at w = {w}"),
            f_v(w, OMEGA_MAX),
            expected,
            1e-15,
        );
    }
    for w in [-50.0, -7.5, -0.5, -1e-3, 1e-3, 0.5, 7.5, 9.999] {
        let f = factor_at_rest_speed(&model, T_FIG2, w);
        assert_abs(&format!("f_v at w = {w}"), f, f_v(w, OMEGA_MAX), 1e-14);
    }
    // Towards T_r as w -> -inf: at -1e4 the factor is 120005/80005 = 1.49996...
    let f = factor_at_rest_speed(&model, T_FIG2, -1e4);
    assert_abs("f_v at w = -1e4 against T_r", f, T_R, 1e-3);
    assert_abs("f_v at w = -1e4", f, 120_005.0 / 80_005.0, 1e-14);
}

/// Rates and factors recorded along w = -1 + t at t = 1 - 2h, 1 - h, 1 + h, 1 + 2h, around the
/// zero-speed switch at t = 1.
fn ramp_through_zero(model: &CompiledModel, h: f64) -> (SimResult, Vec<f64>, Vec<f64>) {
    let times = vec![1.0 - 2.0 * h, 1.0 - h, 1.0 + h, 1.0 + 2.0 * h];
    let r = run(
        model,
        &[("drive.w0", -1.0), ("drive.alpha", 1.0)],
        2.0,
        times.clone(),
    );
    let w = times.iter().map(|&t| value_at(&r, "gen.w", t)).collect();
    let f = times
        .iter()
        .map(|&t| value_at(&r, "gen.tau", t) / T_FIG2)
        .collect();
    (r, w, f)
}

#[test]
fn eccentric_slope_is_s_times_concentric_slope_and_the_curve_is_continuous_at_zero() {
    let (_, model) = compile(TORQUE_VELOCITY);
    let h = 1e-3; // s, so |w| = 1e-3 and 2e-3 rad/s
    let (r, w, f) = ramp_through_zero(&model, h);
    let d = w[2]; // the step in w, from the recorded rates
    assert_abs("recorded rate", d, h, 1e-12);
    // One-sided second-order differences with f(0) = 1: f'(0) ~ (-3 f(0) + 4 f(d) - f(2d))/(2d),
    // truncation error |f'''| d^2 / 3 with |f'''| <= 6 (1 + Gamma) Gamma^2 / omega_max^3 ~ 0.22
    // for eq. (4) (about twice that for eq. (5)): below 2e-7 against slopes of 0.4 and 0.8.
    // Extrapolating each side to 0, 2 f(d) - f(2d), has error |f''| d^2 ~ 1e-6.
    let f0_plus = 2.0 * f[2] - f[3];
    let f0_minus = 2.0 * f[1] - f[0];
    assert_abs("eq. (4) extrapolated to 0+", f0_plus, 1.0, 1e-5);
    assert_abs("eq. (5) extrapolated to 0-", f0_minus, 1.0, 1e-5);
    let slope_plus = (-3.0 + 4.0 * f[2] - f[3]) / (2.0 * d);
    let slope_minus = (3.0 - 4.0 * f[1] + f[0]) / (2.0 * d);
    let concentric = -(1.0 + GAMMA) / OMEGA_MAX; // golf-data §2.2
    assert_rel("concentric slope at 0+", slope_plus, concentric, 2e-5);
    assert_rel("eccentric slope at 0-", slope_minus, S * concentric, 2e-5);
    assert_rel("slope factor", slope_minus / slope_plus, S, 2e-5);
    // The switch was located: a record with |w| tiny and the factor 1 there, before and after.
    let ws = series(&r, "gen.w");
    let fs = series(&r, "gen.f_v");
    let at_switch: Vec<usize> = (0..ws.len()).filter(|&k| ws[k].abs() < 1e-9).collect();
    assert_eq!(
        at_switch.len(),
        2,
        "one event, recorded before and after the switch"
    );
    for k in at_switch {
        assert_abs("f_v at the zero-speed switch", fs[k], 1.0, 1e-9);
    }
}

#[test]
fn ramp_through_both_switches_follows_the_curve_everywhere() {
    // w = -12 + 12 t over 2 s: eccentric, the zero-speed switch at t = 1, concentric, and the
    // omega_max switch at t = 1 + 10/12; every output must be on the curve, so each held branch
    // was switched at the right place.
    let (_, model) = compile(TORQUE_VELOCITY);
    let times: Vec<f64> = (1..200).map(|k| k as f64 * 0.01).collect();
    let r = run(
        &model,
        &[("drive.w0", -12.0), ("drive.alpha", 12.0)],
        2.0,
        times,
    );
    let ws = series(&r, "gen.w");
    let taus = series(&r, "gen.tau");
    assert!(
        r.times.len() >= 200 + 4,
        "outputs plus two switches recorded twice"
    );
    // 1e-9 N*m: far above the integrator's error on this prescribed motion (the switch is at
    // w = 0 exactly; the bound dates from a shifted switch that allowed up to 4e-10 N*m).
    for k in 0..ws.len() {
        let expected = T_FIG2 * f_v(ws[k], OMEGA_MAX);
        assert_abs(
            &format!("tau at t = {}", r.times[k]),
            taus[k],
            expected,
            1e-9,
        );
    }
}

#[test]
fn backswing_generator_gives_the_mirrored_curve() {
    // A negative T_m works in the negative direction: tau(-T, w) = -tau(T, -w) (w_eff = w sign
    // T_m, golf-data §2.2 [I]).
    let (_, model) = compile(TORQUE_VELOCITY);
    let times: Vec<f64> = (1..100).map(|k| k as f64 * 0.02).collect();
    let down = run(
        &model,
        &[("drive.w0", -12.0), ("drive.alpha", 12.0)],
        2.0,
        times.clone(),
    );
    let back = run(
        &model,
        &[
            ("gen.T_m", -T_FIG2),
            ("drive.w0", 12.0),
            ("drive.alpha", -12.0),
        ],
        2.0,
        times.clone(),
    );
    for &t in &times {
        let w_down = value_at(&down, "gen.w", t);
        let w_back = value_at(&back, "gen.w", t);
        assert_abs(&format!("mirrored rate at {t}"), w_back, -w_down, 1e-12);
        let tau_down = value_at(&down, "gen.tau", t);
        let tau_back = value_at(&back, "gen.tau", t);
        assert_abs(
            &format!("mirrored torque at {t}"),
            tau_back,
            -tau_down,
            1e-9,
        );
        let expected = -T_FIG2 * f_v(-w_back, OMEGA_MAX);
        assert_abs(
            &format!("backswing torque at {t}"),
            tau_back,
            expected,
            1e-9,
        );
    }
    // Eccentric for the backswing generator means turning positive: more than |T_m|.
    let f = factor_at_rest_speed(&model, -T_FIG2, 3.0);
    assert_abs(
        "backswing generator resisting w = +3",
        f,
        41.0 / 29.0,
        1e-14,
    );
}

#[test]
fn activation_follows_eq_1() {
    let (_, model) = compile(ACTIVATION);
    let (t_m, t_on, t_off, tau_act, tau_deact) = (120.0, 0.1, 0.3, 0.04, 0.06);
    let times = vec![0.05, t_on + tau_act, 0.2, t_off + tau_deact, 0.45];
    let r = run(&model, &[], 0.6, times);
    assert_abs("before t_on", value_at(&r, "gen.tau", 0.05), 0.0, 1e-15);
    // At t_on + tau_act: T_m (1 - 1/e) = 75.8545...
    let one_tau = value_at(&r, "gen.tau", t_on + tau_act);
    assert_abs(
        "at t_on + tau_act",
        one_tau,
        t_m * (1.0 - (-1.0f64).exp()),
        1e-9,
    );
    assert_abs("at t_on + tau_act (hand)", one_tau, 75.854_467_8, 1e-6);
    let on = |t: f64| t_m * (1.0 - (-(t - t_on) / tau_act).exp());
    let after = |t: f64| on(t) - t_m * (1.0 - (-(t - t_off) / tau_deact).exp());
    assert_abs("while on", value_at(&r, "gen.tau", 0.2), on(0.2), 1e-9);
    for t in [t_off + tau_deact, 0.45, 0.6] {
        assert_abs(
            &format!("after t_off at {t}"),
            value_at(&r, "gen.tau", t),
            after(t),
            1e-9,
        );
    }
    // After t_off it equals T_m (exp(-t'/tau_deact) - exp(-t/tau_act)) (golf-data §2.1).
    let t = 0.45;
    let alt = t_m * ((-(t - t_off) / tau_deact).exp() - (-(t - t_on) / tau_act).exp());
    assert_abs("the decaying form", value_at(&r, "gen.tau", t), alt, 1e-9);
    // Both switches were located in time, and the torque is continuous across each.
    let ts = &r.times;
    let tau = series(&r, "gen.tau");
    for (name, t_switch, value) in [("t_on", t_on, 0.0), ("t_off", t_off, on(t_off))] {
        let ks: Vec<usize> = (0..ts.len())
            .filter(|&k| (ts[k] - t_switch).abs() < 1e-9)
            .collect();
        assert_eq!(ks.len(), 2, "{name} recorded before and after the switch");
        for k in ks {
            assert_abs(&format!("torque at {name}"), tau[k], value, 1e-9);
        }
    }
}

#[test]
fn shoulder_split_at_the_optimal_ratio() {
    let (_, model) = compile(SHOULDER);
    let p = model.default_parameters();
    let (t_s, r) = (param(&model, &p, "split.T_s"), param(&model, &p, "split.r"));
    assert_eq!((t_s, r), (100.0, 0.856));
    let t_h = param(&model, &p, "split.T_h");
    let t_v = param(&model, &p, "split.T_v");
    // golf-data §2.4: T_h = 0.760 T_s, T_v = 0.650 T_s (to the three digits given).
    assert_abs("T_h / T_s", t_h / t_s, 0.760, 5e-4);
    assert_abs("T_v / T_s", t_v / t_s, 0.650, 5e-4);
    assert_abs("T_h", t_h, (t_s * t_s / (1.0 + r * r)).sqrt(), 1e-12);
    assert_abs("T_v = r T_h", t_v, r * t_h, 1e-12);
    assert_abs(
        "T_h^2 + T_v^2 = T_s^2",
        t_h * t_h + t_v * t_v,
        t_s * t_s,
        1e-9,
    );
    // The generators take their maximum torques from the split.
    assert_eq!(param(&model, &p, "horizontal.T_m"), t_h);
    assert_eq!(param(&model, &p, "vertical.T_m"), t_v);
    // A changed ratio propagates: r = 1 splits evenly.
    let k = model.param_id("split.r").expect("split.r");
    let p1 = model.param_set().set(k, 1.0).expect("settable").values();
    assert_abs(
        "T_h at r = 1",
        param(&model, &p1, "split.T_h"),
        t_s / 2f64.sqrt(),
        1e-12,
    );
    assert_abs(
        "T_v at r = 1",
        param(&model, &p1, "vertical.T_m"),
        t_s / 2f64.sqrt(),
        1e-12,
    );
    // And the generators really apply them: activation at t = 0.3 s with tau_act = 40 ms.
    let run = run(&model, &[], 0.3, vec![]);
    let a = 1.0 - (-0.3f64 / 0.04).exp();
    assert_abs(
        "horizontal T_a",
        value_at(&run, "horizontal.T_a", 0.3),
        t_h * a,
        1e-9,
    );
    assert_abs(
        "vertical T_a",
        value_at(&run, "vertical.T_a", 0.3),
        t_v * a,
        1e-9,
    );
}

// The [P] torso profile of golf-data §4.3, the library's defaults.
const K: [f64; 4] = [-0.25, 20.0, 0.25, -20.0];
const THETA_UP: f64 = 0.87;
const THETA_LOW: f64 = -0.87;
const C: f64 = 0.5;

/// golf-data §4.2: K1 exp(K2 (q - theta_up)) + K3 exp(K4 (q - theta_low)) - c qd.
fn passive(q: f64, qd: f64) -> f64 {
    K[0] * (K[1] * (q - THETA_UP)).exp() + K[2] * (K[3] * (q - THETA_LOW)).exp() - C * qd
}

#[test]
fn passive_torque_matches_the_double_exponential() {
    let (_, model) = compile(PASSIVE);
    // q = -1.2 + 1.2 t: the angles -1.2, theta_low, 0, 0.5, theta_up, 1.1 and 1.2 rad.
    let angles = [-1.2, THETA_LOW, 0.0, 0.5, THETA_UP, 1.1];
    let times: Vec<f64> = angles.iter().map(|q| (q + 1.2) / 1.2).collect();
    let r = run(&model, &[], 2.0, times[1..].to_vec());
    for (&q, &t) in angles.iter().zip(&times) {
        let q_rec = value_at(&r, "passive.q", t);
        assert_abs(&format!("angle at {t}"), q_rec, q, 1e-12);
        let tau = value_at(&r, "passive.tau", t);
        assert_rel(
            &format!("passive torque at q = {q}"),
            tau,
            passive(q_rec, 1.2),
            1e-12,
        );
    }
    // Hand values: at theta_up the upper term is K1 = -0.25 and the lower one 0.25 e^-34.8,
    // damping -0.6, so -0.85; at 1.2 rad, -0.25 e^6.6 - 0.6 = -184.3738.
    assert_abs(
        "at theta_up",
        value_at(&r, "passive.tau", times[4]),
        -0.85,
        1e-12,
    );
    assert_abs(
        "at 1.2 rad",
        value_at(&r, "passive.tau", 2.0),
        -184.373_797,
        1e-5,
    );
    // The elastic part is conservative and the sweep symmetric, so the net work on the joint is
    // the damping's alone: -c w^2 T = -0.5 * 1.44 * 2 = -1.44 J.
    let w = r.final_value("drive.W").expect("drive.W");
    assert_abs("work of the sweep", w, -1.44, 1e-6);
}

#[test]
fn passive_damping_opposes_motion() {
    let (_, model) = compile(PASSIVE);
    let times: Vec<f64> = (1..20).map(|k| k as f64 * 0.1).collect();
    let no_stiffness = [("passive.K1", 0.0), ("passive.K3", 0.0)];
    for (phi0, w0) in [(-1.2, 1.2), (1.2, -1.2), (0.0, 0.3)] {
        let mut set = no_stiffness.to_vec();
        set.extend([("drive.phi0", phi0), ("drive.w0", w0)]);
        let r = run(&model, &set, 2.0, times.clone());
        for (&tau, &w) in series(&r, "passive.tau").iter().zip(&series(&r, "drive.w")) {
            assert!(
                tau * w < 0.0,
                "damping torque {tau} at rate {w} must oppose it"
            );
            assert_abs("pure damping", tau, -C * w, 1e-14);
        }
    }
    // With the full profile, near the middle of the range the damping dominates the sign too.
    let r = run(
        &model,
        &[("drive.phi0", 0.0), ("drive.w0", 2.0)],
        0.1,
        vec![],
    );
    let tau = value_at(&r, "passive.tau", 0.0);
    assert!(tau < 0.0, "moving positively at q = 0: {tau}");
}

#[test]
fn driven_joint_work_equals_kinetic_energy_change() {
    let (_, model) = compile(JOINT);
    let times: Vec<f64> = (1..240).map(|k| k as f64 * 0.005).collect();
    let r = run(&model, &[], 1.2, times);
    let j = 1.0; // kg*m^2, the harness's inertia
    let w = series(&r, "body.w");
    let works = ["W_back", "W_down", "W_passive"].map(|n| series(&r, n));
    let ke: Vec<f64> = w.iter().map(|w| 0.5 * j * w * w).collect();
    let ke_max = ke.iter().copied().fold(0.0, f64::max);
    assert!(
        ke_max > 50.0,
        "the joint was really driven (peak KE {ke_max} J)"
    );
    // rtol 1e-10: a global error of 1e-8 relative to the energies involved is ample.
    for k in 0..w.len() {
        let work: f64 = works.iter().map(|s| s[k]).sum();
        assert_abs(
            &format!("energy at t = {}", r.times[k]),
            work,
            ke[k],
            1e-8 * ke_max,
        );
    }
    // The run covers every regime: both generators concentric and eccentric, and the passive
    // torque beyond a limit.
    let regimes = |g: &str| {
        let we = series(&r, &format!("{g}.w_eff"));
        let tau = series(&r, &format!("{g}.tau"));
        let ecc = (0..we.len()).any(|k| we[k] < -0.1 && tau[k].abs() > 1.0);
        let con = (0..we.len()).any(|k| we[k] > 0.1 && tau[k].abs() > 1.0);
        (ecc, con)
    };
    assert_eq!(regimes("backswing"), (true, true));
    assert_eq!(regimes("downswing"), (true, true));
    let q = series(&r, "passive.q");
    assert!(q.iter().any(|&q| q < THETA_LOW) && q.iter().any(|&q| q > THETA_UP));
    // Every generator output is on its curve, in particular the downswing generator, which
    // starts at rest and is first driven eccentrically (the case a zero-speed switch exactly at
    // 0 would get wrong: see docs/components/actuators.md).
    for (g, omega_max) in [("backswing", 0.07 * 30.0), ("downswing", 30.0)] {
        let we = series(&r, &format!("{g}.w_eff"));
        let fv = series(&r, &format!("{g}.f_v"));
        for k in 0..we.len() {
            let what = format!("{g}.f_v at t = {}", r.times[k]);
            assert_abs(&what, fv[k], f_v(we[k], omega_max), 1e-9);
        }
    }
}

/// The `# example:` block of docs/components/actuators.md, run as the CLI runs it (the same
/// markers as docs/model-format.md): written next to a copy of the library, simulated with
/// `fairway simulate --json`, and each `# expect: NAME = VALUE +- TOL` checked.
#[test]
fn documentation_example_runs_as_documented() {
    let md = std::fs::read_to_string(common::repo_path("docs/components/actuators.md"))
        .expect("docs/components/actuators.md");
    let start = md
        .find("```toml\n# example: actuated_rotor\n")
        .expect("the example block")
        + "```toml\n".len();
    let block = &md[start..start + md[start..].find("```").expect("end of the block")];
    let dir = tempfile::tempdir().expect("a temporary directory");
    let lib = dir.path().join("models/library");
    std::fs::create_dir_all(&lib).expect("models/library");
    std::fs::copy(
        common::repo_path("models/library/actuators.toml"),
        lib.join("actuators.toml"),
    )
    .expect("copy the library");
    let file = dir.path().join("actuated_rotor.toml");
    std::fs::write(&file, block).expect("write the example");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_fairway"))
        .arg("simulate")
        .arg(&file)
        .arg("--json")
        .output()
        .expect("run fairway");
    assert!(
        out.status.success(),
        "the example failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON summary");
    let mut checked = 0;
    for line in block.lines() {
        let Some(expect) = line.strip_prefix("# expect: ") else {
            continue;
        };
        let (name, rest) = expect.split_once(" = ").expect("NAME = VALUE +- TOL");
        let (value, tol) = rest.split_once(" +- ").expect("VALUE +- TOL");
        let (value, tol): (f64, f64) = (value.parse().expect("value"), tol.parse().expect("tol"));
        let got = json["final"][name]
            .as_f64()
            .unwrap_or_else(|| panic!("no final value of `{name}`"));
        assert_abs(&format!("documented {name}"), got, value, tol);
        checked += 1;
    }
    assert_eq!(checked, 2, "both documented expectations were checked");
}

#[test]
fn address_hold_holds_then_fades_with_the_deactivation_law() {
    // models/reference/actuator_hold.toml: K = 200 N*m/rad, c = 10 N*m*s/rad, q_ref = 0.3 rad,
    // released at 0.5 s with tau_deact = 40 ms, on a 0.3 kg*m^2 rotor loaded by 2 N*m.
    const K: f64 = 200.0;
    const C: f64 = 10.0;
    const Q_REF: f64 = 0.3;
    const T_RELEASE: f64 = 0.5;
    const TAU_DEACT: f64 = 0.04;
    const J: f64 = 0.3;
    const LOAD: f64 = 2.0;
    let (_, model) = compile(HOLD);
    let times: Vec<f64> = (1..160).map(|k| k as f64 * 0.005).collect();
    let r = run(&model, &[], 0.8, times.clone());
    // Before the release the hold is a damped spring (zeta = c / (2 sqrt(K J)) = 0.65, decay
    // rate zeta * omega_n = 16.7 /s): by 0.5 s the start transient (0.01 rad) has shrunk to
    // 0.01 e^-8.3 = 2.5e-6 rad, so the rotor sits at q_ref + load / K to within 1e-5 rad.
    assert_abs(
        "static deflection under the load",
        value_at(&r, "hold.q", T_RELEASE),
        Q_REF + LOAD / K,
        1e-5,
    );
    // The torque is the formula at every output time, from the recorded angle and rate (1e-9:
    // round-off of the recorded values; the release switch at 0.5 s is an event).
    for &t in &times {
        let q = value_at(&r, "hold.q", t);
        let w = value_at(&r, "hold.w", t);
        let f = if t < T_RELEASE {
            1.0
        } else {
            (-(t - T_RELEASE) / TAU_DEACT).exp()
        };
        assert_abs(
            &format!("hold level at {t}"),
            value_at(&r, "hold.f", t),
            f,
            1e-12,
        );
        assert_abs(
            &format!("hold torque at {t}"),
            value_at(&r, "hold.tau", t),
            f * (-K * (q - Q_REF) - C * w),
            1e-9,
        );
    }
    // After the release the load wins: the rotor spins up, and 300 ms (7.5 tau_deact) later the
    // hold is down to e^-7.5 = 5.5e-4 of its level.
    assert!(
        value_at(&r, "body.w", 0.8) > 1.0,
        "the released rotor must spin up"
    );
    // Energy: the work of the hold and of the load equals the rotor's kinetic energy (1e-6 J
    // bounds the integration error of the work integrals at rtol 1e-10).
    let w = r.final_value("body.w").expect("body.w");
    let work = r.final_value("W_hold").expect("W_hold") + r.final_value("W_load").expect("W_load");
    assert_abs("work = kinetic energy", work, 0.5 * J * w * w, 1e-6);
}
