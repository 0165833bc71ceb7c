//! The calibration of the golfer's [P] parameters against the paper's swing
//! (src/golf/swing_calibrate.rs, `fairway fit-swing`): the residual arithmetic on hand-made
//! outcomes, the impact definition on the committed swing, the committed defaults' objective
//! as docs/golf-model.md states it, and the committed point's (near) optimality.
//!
//! The committed values were fitted with the flexible club (docs/golf-model.md section 10), so
//! every swing here is the flexible club's: about 8 s each in a release build, far more in a
//! debug build, so the swing tests run only in release: `cargo test --release --test
//! swing_calibrate`.

use std::sync::OnceLock;

use fairway::golf::swing::{self, SwingModel};
use fairway::golf::swing_calibrate::{
    clamp, FitSettings, Residuals, Sigmas, SwingCalibrateError, SwingCalibration, SwingOutcome,
    N_PARAMS, PARAMETERS, TARGET_IMPACT_SPEED_MPS, TEE_REACH_M,
};

const DOC: &str = "docs/golf-model.md";

fn calibration() -> &'static SwingCalibration {
    static CAL: OnceLock<SwingCalibration> = OnceLock::new();
    CAL.get_or_init(|| {
        let model =
            SwingModel::builtin_flexible().unwrap_or_else(|e| panic!("golfer compiles: {e}"));
        SwingCalibration::new(model, swing::table1().expect("table1.toml reads"))
            .unwrap_or_else(|e| panic!("calibration set-up: {e}"))
    })
}

/// The number after `label` in the docs, up to the next space.
fn doc_number(label: &str) -> String {
    let doc = std::fs::read_to_string(DOC).expect("docs/golf-model.md exists");
    let at = doc
        .find(label)
        .unwrap_or_else(|| panic!("{DOC} has no text `{label}`"));
    doc[at + label.len()..]
        .split_whitespace()
        .next()
        .unwrap_or_default()
        .trim_end_matches(['.', ','])
        .to_string()
}

fn outcome(speed: f64, time: f64, tempo: f64, lowest: f64, excess: f64) -> SwingOutcome {
    outcome_with(speed, time, tempo, lowest, excess, -0.01, 0.0)
}

/// An outcome with the ground depth below the soled height `depth` (m) and the face `face`
/// degrees open relative to a 2-degree club path.
fn outcome_with(
    speed: f64,
    time: f64,
    tempo: f64,
    lowest: f64,
    excess: f64,
    depth: f64,
    face: f64,
) -> SwingOutcome {
    SwingOutcome {
        top_s: 0.7,
        impact_time_s: time,
        impact_speed_mps: speed,
        impact_height_m: TEE_REACH_M,
        attack_angle_deg: 10.0,
        on_tee: true,
        tempo,
        lowest_time_s: time - 0.02,
        lowest_height_m: lowest,
        takeaway_min_height_m: 0.0,
        ground_depth_m: depth,
        face_angle_deg: 2.0 + face,
        club_path_deg: 2.0,
        peak_speed_mps: speed,
        range_excess_deg: excess,
    }
}

#[test]
fn residuals_are_misses_in_units_of_sigma_and_zero_inside_the_tee_reach() {
    let s = Sigmas::default();
    // The paper's outcome exactly, the lowest point anywhere up to the tee's reach, the head
    // never below the soled height by more than the ground rule's 1 mm, the face square to the
    // path: J = 0.
    for z in [0.0, 0.05, TEE_REACH_M] {
        let r = Residuals::of(&outcome(164.0 / 3.6, 0.968, 3.0, z, 0.0), &s);
        assert_eq!(r.objective(), 0.0, "{z}: {r:?}");
    }
    // 1 m/s slow, 10 ms early, tempo 2.7, lowest point 2 cm above the tee, 1 deg past a range.
    let r = Residuals::of(
        &outcome(
            TARGET_IMPACT_SPEED_MPS - 1.0,
            0.958,
            2.7,
            TEE_REACH_M + 0.02,
            1.0,
        ),
        &s,
    );
    let expect = [
        -1.0 / s.speed_mps,
        -0.010 / s.time_s,
        -0.3 / s.tempo,
        0.02 / s.height_m,
        1.0 / s.range_deg,
    ];
    let got = [r.speed, r.time, r.tempo, r.height, r.range];
    for (g, e) in got.iter().zip(expect) {
        assert!((g - e).abs() < 1e-9, "{got:?} vs {expect:?}");
    }
    let j: f64 = expect.iter().map(|e| e * e).sum();
    assert!((r.objective() - j).abs() < 1e-9);
    let r = Residuals::of(
        &outcome_with(164.0 / 3.6, 0.968, 3.0, 0.05, 0.0, 0.001, 0.0),
        &s,
    );
    assert_eq!(r.objective(), 0.0, "within the ground rule's 1 mm: {r:?}");
    // 6 mm below the soled height is 5 mm beyond the tolerance; a face 3 degrees open to the
    // path is 3 degrees of face-to-path, signed.
    let r = Residuals::of(
        &outcome_with(164.0 / 3.6, 0.968, 3.0, 0.05, 0.0, 0.006, -3.0),
        &s,
    );
    assert!((r.ground - 0.005 / s.ground_m).abs() < 1e-9, "{r:?}");
    assert!((r.face + 3.0 / s.face_deg).abs() < 1e-9, "{r:?}");
    assert!((r.objective() - r.ground.powi(2) - r.face.powi(2)).abs() < 1e-9);
    // The height residual measures only a miss above the tee (the ground term covers below).
    let r = Residuals::of(&outcome(45.0, 0.968, 3.0, -0.005, 0.0), &s);
    assert_eq!(r.height, 0.0);
}

#[test]
fn a_start_outside_the_bounds_names_the_parameter() {
    let cal = calibration();
    let mut x = cal.committed();
    x[2] = 1000.0;
    match cal.fit(&x, &FitSettings::default()) {
        Err(SwingCalibrateError::BadInput { what }) => {
            assert!(what.contains(PARAMETERS[2].name), "{what}")
        }
        other => panic!("expected a bad start, got {other:?}"),
    }
    // clamp makes any start valid.
    let c = clamp(&x);
    assert_eq!(c[2], PARAMETERS[2].upper);
}

/// The committed swing: impact is after the lowest point with the face centre at the tee's
/// reach (the interpolated height from the recorded trajectory agrees to 0.1 mm), the head
/// rising; the committed values are inside their bounds; the objective and the headline
/// numbers are the ones docs/golf-model.md quotes.
#[test]
#[cfg_attr(debug_assertions, ignore = "a flexible-club swing: run with --release")]
fn committed_defaults_score_what_the_docs_say() {
    let cal = calibration();
    let values = cal.committed();
    for (v, p) in values.iter().zip(PARAMETERS) {
        assert!(
            *v >= p.lower && *v <= p.upper,
            "{} = {v} outside its bounds",
            p.name
        );
    }
    let s = cal.swing(&values).unwrap();
    let o = cal.outcome(&s);
    assert!(o.on_tee && o.impact_time_s > o.lowest_time_s, "{o:?}");
    assert!(o.attack_angle_deg > 0.0, "rising at impact: {o:?}");
    let t = &s.result.times;
    let z = s.series("head_pos.r_z").unwrap();
    let k = t.partition_point(|&x| x <= o.impact_time_s);
    let f = (o.impact_time_s - t[k - 1]) / (t[k] - t[k - 1]);
    let z_imp = z[k - 1] + f * (z[k] - z[k - 1]);
    assert!((z_imp - TEE_REACH_M).abs() < 1e-4, "{z_imp}");
    let j = Residuals::of(&o, &Sigmas::default()).objective();
    println!("committed outcome {o:#?}\nobjective {j}");
    assert_eq!(format!("{j:.2}"), doc_number("Committed objective: J = "));
    assert_eq!(
        format!("{:.1}", o.impact_speed_mps * 3.6),
        doc_number("Clubhead speed at impact after the calibration: ")
    );
    assert_eq!(
        format!("{:.4}", o.impact_time_s),
        doc_number("Impact after the calibration: t = ")
    );
}

/// A short BOBYQA polish from a perturbed start does not find a much better point than the
/// committed one. 20 flexible-club swings (about 3 min in release). "Much better" is 2 units of
/// J, about 1 % of the committed objective: the committed point came from a budget-limited run
/// that stopped at its evaluation limit (docs), so a polish can still shave a little off.
#[test]
#[cfg_attr(debug_assertions, ignore = "20 swings: run with --release")]
fn a_short_polish_from_a_perturbed_start_finds_nothing_much_better() {
    let cal = calibration();
    let settings = FitSettings {
        local_evals: 20,
        step_fraction: 0.05,
        ..FitSettings::default()
    };
    let committed = cal.committed();
    let j_committed = cal.objective(&committed, &settings.sigmas);
    // Move the parameters that are not on a bound by 8 % of their range, alternately up and
    // down; those on a bound are moved inwards.
    let start: [f64; N_PARAMS] = clamp(&std::array::from_fn(|i| {
        let p = PARAMETERS[i];
        let step = 0.08 * (p.upper - p.lower);
        if committed[i] >= p.upper {
            p.upper - step
        } else if committed[i] <= p.lower {
            p.lower + step
        } else if i % 2 == 0 {
            committed[i] + step
        } else {
            committed[i] - step
        }
    }));
    let j_start = cal.objective(&start, &settings.sigmas);
    assert!(
        j_start > j_committed + 2.0,
        "perturbation too small: {j_start} vs {j_committed}"
    );
    let fit = cal.fit(&start, &settings).unwrap();
    println!(
        "committed J {j_committed}, start {j_start}, polish {}",
        fit.objective
    );
    assert!(
        fit.objective > j_committed - 2.0,
        "a short polish beats the committed values by more than 2: {} < {j_committed} at {:?}",
        fit.objective,
        fit.values
    );
}
