//! The 6-DOF golfer (models/golf/golfer.toml) swinging the rigid club through the Table-1 swing
//! of McNally & McPhee (2018): energy balance, physiological joint ranges, the swing's events
//! next to the paper's, the swing-file reader's errors, and the grip kinematics drawn as the
//! paper's Figure 3 (into a temporary directory; `cargo run --release --example grip_figure`
//! writes docs/figures/grip_kinematics.svg).
//!
//! The paper's numbers (3:1 tempo, impact at 0.968 s, 164 km/h) are printed beside ours (run
//! with `--nocapture`) and tabulated in docs/golf-model.md. They are not asserted here: the [P]
//! parameters were calibrated towards them (`fairway fit-swing`, docs/golf-model.md section 10)
//! without reaching them within plausible bounds, and tests/swing_calibrate.rs pins what the
//! calibration does reach.

use std::path::Path;
use std::sync::OnceLock;

use fairway::golf::swing::{self, Swing, SwingFile, SwingModel};

mod common;

use common::swing_series as series;

/// The Table-1 swing, simulated once for all tests of this file (1.1 s: past the lowest point).
fn table1_swing() -> &'static Swing {
    static SWING: OnceLock<Swing> = OnceLock::new();
    SWING.get_or_init(|| common::simulate_table1(SwingModel::builtin(), "the golfer"))
}

#[test]
fn work_of_the_joint_torques_equals_the_change_of_mechanical_energy() {
    let s = table1_swing();
    let m = &s.metrics;
    // W is integrated by IDA next to the motion (der(W_joints) = sum tau qd) at rtol 1e-8; the
    // global error of a BDF run is typically 10-100 rtol, so 1e-6 relative to the largest
    // energy change (over 300 J) is the integrator's tolerance with a margin, and far below any
    // modelling error (a missing torque or a sign slip gives O(1)).
    assert!(
        m.energy_balance_error < 1e-6,
        "energy balance error {:.3e} of {:.1} J",
        m.energy_balance_error,
        m.energy_change_j
    );
    assert!(
        m.energy_change_j > 100.0,
        "the swing does real work: {} J",
        m.energy_change_j
    );
    // Independent check of the last record: the same balance from the recorded columns, with
    // the energy the turf under the sole took (W_loss: zero dissipation in the rigid club).
    let w = series(s, "W_joints");
    let e = series(s, "E_mech");
    let loss = series(s, "W_loss");
    let turf = series(s, "W_turf");
    let last = w.len() - 1;
    assert_eq!(loss[last], turf[last]);
    assert!((w[last] - (e[last] - e[0]) - loss[last]).abs() < 1e-6 * m.energy_change_j);
}

// The physiological ranges (`golf::swing_calibrate::JOINT_RANGES_DEG`, asserted by
// `common::assert_joint_ranges`), degrees, in the golfer model's joint angles (all + in the downswing
// direction), with their sources (docs/golf-model.md, "Joint ranges"):
// - pelvis about the vertical: elite pelvis turn at the top 40-60 deg, at impact ~40 deg open
//   (\[Myers2008] [R]); hips and knees allow about 70 deg: +-70;
// - torso relative to the pelvis (X-factor): elite maxima 45-60 deg (\[Myers2008] [R]);
//   thoraco-lumbar axial rotation about 60-70 deg each way: +-70;
// - shoulder horizontal: adduction across the chest to about 130-140 deg from the abducted arm
//   (\[AAOS] normal range of motion [R]; golf-data §4.3: 2.3 rad) and abduction to about 30 deg
//   behind the frontal plane: in this model's angle, 90 - 145 = -55 to 90 + 30 = 120;
// - shoulder vertical: flexion 0-180 deg (\[AAOS] [R]), arm above the head impossible for a golf
//   swing; extension 50 deg: 90 - 170 = -80 to 90 + 50 = 140;
// - arm long-axis rotation of a straight arm: forearm pronation/supination about +-80 deg plus
//   humeral internal/external rotation about +-70 deg (\[AAOS] [R]): +-150 from the address;
// - wrist: club-lead-arm angle from about 60 deg (the most lag measured in elite downswings
//   [R]) to 180 deg (club in line with the arm; ulnar deviation of ~30 deg past it would be
//   anatomically possible but never used before impact).
#[test]
fn joint_angles_stay_in_their_physiological_ranges_from_address_to_the_lowest_point() {
    common::assert_joint_ranges(table1_swing());
}

#[test]
fn table1_swing_is_a_golf_swing_and_is_reported_beside_the_paper() {
    let s = table1_swing();
    let m = &s.metrics;
    println!("quantity                     this model   paper (McNally & McPhee 2018)");
    println!(
        "top of backswing [s]         {:10.3}   not reported",
        m.top_of_backswing_s
    );
    println!("tempo (back:down)            {:10.2}   ~3:1", m.tempo);
    println!(
        "address to lowest point [s]  {:10.3}   impact at 0.968",
        m.lowest_time_s
    );
    println!(
        "peak clubhead speed [km/h]   {:10.1}   164 at impact",
        m.peak_speed_mps * 3.6
    );
    println!(
        "peak speed time [s]          {:10.3}   (impact 0.968)",
        m.peak_speed_time_s
    );
    println!(
        "lowest point height [m]      {:10.3}   ball teed, <= 0.1016 m tee",
        m.lowest_height_m
    );
    println!(
        "speed at lowest [km/h]       {:10.1}",
        m.lowest_speed_mps * 3.6
    );
    println!(
        "X-factor at top [deg]        {:10.1}   not reported",
        m.x_factor_top_deg
    );
    println!(
        "energy balance error         {:10.2e}",
        m.energy_balance_error
    );
    // Physical sanity, not the paper's numbers: the top comes after the torso/shoulder
    // backswing generators switch off (0.619 s) has decelerated the turn and before the
    // downswing is under way; a backswing longer than the downswing; the head fast through the
    // bottom (an elite driver swing is 40-55 m/s, TrackMan tour average 113 mph = 50.5 m/s).
    assert!(
        (0.5..0.85).contains(&m.top_of_backswing_s),
        "top {}",
        m.top_of_backswing_s
    );
    assert!((1.5..5.0).contains(&m.tempo), "tempo {}", m.tempo);
    assert!(
        m.lowest_time_s > m.top_of_backswing_s && m.lowest_time_s < 1.1,
        "lowest {}",
        m.lowest_time_s
    );
    assert!(
        (30.0..60.0).contains(&m.peak_speed_mps),
        "peak speed {}",
        m.peak_speed_mps
    );
    assert!(m.peak_speed_time_s > m.top_of_backswing_s);
    // The golfer is calibrated with the flexible club (docs/golf-model.md section 10); with
    // this rigid one its head comes down onto the turf at the bottom of the arc (section 13: a
    // fat shot, which the drive discards), and the turf takes energy from it there: tens of
    // joules in the downswing (measured 70 J, against 0.03 J by the end of the soled takeaway),
    // which is why the head is slower at its lowest point than at its peak.
    let w_turf = series(s, "W_turf");
    let top = s
        .result
        .times
        .partition_point(|&t| t < m.top_of_backswing_s);
    assert!(w_turf[top] < 0.1, "takeaway on the turf: {} J", w_turf[top]);
    assert!(
        w_turf[w_turf.len() - 1] - w_turf[top] > 10.0,
        "the downswing strikes the turf: {} J",
        w_turf[w_turf.len() - 1] - w_turf[top]
    );
    assert!(m.lowest_speed_mps < m.peak_speed_mps);
    // Address: the sole's lowest point starts exactly `sole_clearance` above the turf (the
    // address wrist angle solved with the club's sole geometry, golfer.toml) and the face
    // centre at the `z_face_address` that follows from it (1e-9 m bounds the round-off of the
    // chain of frames), at rest.
    let z = series(s, "head_pos.r_z");
    let v = series(s, "head_vel.speed");
    let gap = series(s, "turf.delta");
    let model = SwingModel::builtin().expect("golfer");
    let c = model.compiled();
    let param = |name: &str| c.default_parameters()[c.param_id(name).expect("param").index()];
    let (z_address, clearance) = (param("z_face_address"), param("sole_clearance"));
    assert!(
        (z[0] - z_address).abs() < 1e-9,
        "face centre at address {} (posed at {z_address})",
        z[0]
    );
    assert!(
        (-gap[0] - clearance).abs() < 1e-9,
        "sole {} m above the turf at address (posed at {clearance})",
        -gap[0]
    );
    assert!(v[0].abs() < 1e-9);
}

#[test]
fn the_face_looks_at_the_target_with_its_loft_at_address() {
    let s = table1_swing();
    let n = ["face_rot.R_11", "face_rot.R_12", "face_rot.R_13"].map(|c| series(s, c)[0]);
    let norm = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    assert!((norm - 1.0).abs() < 1e-12, "unit normal {norm}");
    // Towards the target (+x), tilted up: the loft (9.8 deg) measured from a shaft that is not
    // at its 58 deg lie (the hands are lower), so the up-tilt is near but not exactly the loft.
    assert!(n[0] > 0.95, "{n:?}");
    let up = n[2].asin().to_degrees();
    assert!(
        (5.0..20.0).contains(&up),
        "face normal {up} deg above horizontal"
    );
}

#[test]
fn a_bad_swing_file_names_the_file_line_and_variable() {
    let text = swing::TABLE1.replace("value = 0.103", "value = 0.75");
    let line = text
        .lines()
        .position(|l| l.starts_with("A_off_back"))
        .expect("A_off_back line")
        + 1;
    let e = SwingFile::parse(Path::new("bad_swing.toml"), text)
        .expect_err("0.75 is outside [0.0, 0.6]")
        .to_string();
    assert!(e.starts_with(&format!("bad_swing.toml:{line}:")), "{e}");
    assert!(
        e.contains("`A_off_back` = 0.75 is outside its bounds [0, 0.6]"),
        "{e}"
    );
    let text = swing::TABLE1.replace("[variables]", "tempo = 3\n[variables]");
    let e = SwingFile::parse(Path::new("bad_swing.toml"), text)
        .expect_err("unknown key")
        .to_string();
    assert!(e.contains("bad_swing.toml:") && e.contains("tempo"), "{e}");
}

#[test]
fn a_taller_golfer_is_a_parameter_change() {
    // H is a parameter of the model file; every segment length and the address posture follow
    // from it (the compiled model is not rebuilt). The hip height is h_p H.
    let model = SwingModel::builtin().expect("golfer compiles");
    let c = model.compiled();
    let k = c.param_id("H").expect("H");
    let p = c.param_set().set(k, 1.90).expect("settable").values();
    let get = |n: &str| p[c.param_id(n).unwrap_or_else(|| panic!("{n}")).index()];
    assert!(
        (get("L_arm") / c.default_parameters()[c.param_id("L_arm").unwrap().index()] - 1.90 / 1.80)
            .abs()
            < 1e-12
    );
    assert!((get("hip.r_z") - 0.496 * 1.90).abs() < 1e-12);
}

/// The figure's drawing code (the `grip_figure` example writes docs/figures/grip_kinematics.svg;
/// `.ci/run` checks that the committed file is current).
#[path = "../examples/grip_figure/plot.rs"]
mod grip_plot;

#[test]
fn grip_kinematics_figure() {
    let g = grip_plot::GripSeries::of(table1_swing()).unwrap_or_else(|e| panic!("{e}"));
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("grip_kinematics.svg");
    grip_plot::plot(&out, &g).expect("plot");
    let svg = std::fs::read_to_string(&out).expect("svg written");
    assert!(
        svg.contains("<svg") && svg.contains("grip x"),
        "figure has its curves"
    );
    // The grip rises from address to the top and comes back down near its address height.
    let z = &g.pos[2];
    let top = z.iter().cloned().fold(f64::MIN, f64::max);
    assert!(top > z[0] + 0.4, "grip rises {:.2} -> {top:.2} m", z[0]);
}

#[test]
fn fairway_swing_reports_a_bad_swing_file_with_its_line_and_exit_code_1() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("late.toml");
    let text = swing::TABLE1.replace("value = 0.771", "value = 0.9");
    let line = text
        .lines()
        .position(|l| l.starts_with("W_off_back"))
        .expect("W_off_back line")
        + 1;
    std::fs::write(&path, text).expect("write");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_fairway"))
        .args(["swing", "--swing"])
        .arg(&path)
        .output()
        .expect("run fairway");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains(&format!("late.toml:{line}:")), "{err}");
    assert!(
        err.contains("`W_off_back` = 0.9 is outside its bounds [0.4, 0.8]"),
        "{err}"
    );
}

/// The generators' deactivation time constant, s: 40 ms [McNally2018] §2.3 (golfer.toml
/// `tau_deact`), which the address hold releases with.
const TAU_DEACT_S: f64 = 0.040;

#[test]
fn the_wrist_keeps_its_address_set_until_its_backswing_generator_switches_on() {
    // The address hold (docs/golf-model.md, "The address hold"): the wrist is the one joint with
    // no generator at address (W_on,back = 0.252 s); its muscles hold the club's set. Sized so
    // the two wrists' isometric deviation strength, about 2 x 10 N*m [Delp1996], is reached
    // 0.1 rad off the set: over the takeaway the wrist must stay within that 0.1 rad and the
    // hold within that strength, or the hold is not a physiological one.
    let s = table1_swing();
    let t = &s.result.times;
    let q = series(s, "j_wrist.q");
    let tau = series(s, "hold_wrist.tau");
    let w_on_back = s.timings.wrist.back.on; // Table 1: 0.252 s
    let until = t.partition_point(|&x| x < w_on_back);
    let drift = q[..until]
        .iter()
        .map(|x| (x - q[0]).abs())
        .fold(0.0, f64::max);
    let peak = tau[..until].iter().map(|x| x.abs()).fold(0.0, f64::max);
    println!("wrist drift from its address set {drift:.4} rad, peak hold torque {peak:.2} N*m");
    assert!(drift < 0.1, "the wrist leaves its set by {drift} rad");
    assert!(
        peak < 20.0,
        "hold torque {peak} N*m beyond two wrists' strength"
    );
    // Released with the deactivation law: 0.3 s after the switch-on (7.5 tau_deact = 40 ms) the
    // hold's level is e^-7.5 = 5.5e-4 (1e-6: the output time sits within a sample of 0.552 s).
    let f = series(s, "hold_wrist.f");
    let late = t.partition_point(|&x| x < w_on_back + 0.3);
    let expected = (-(t[late] - w_on_back) / TAU_DEACT_S).exp();
    assert!(
        (f[late] - expected).abs() < 1e-6,
        "hold level {} at {} s, expected {expected}",
        f[late],
        t[late]
    );
}
