//! The double-pendulum golf swing of reference-problems §2 (docs/reference-problems.md), built
//! from the multibody library in models/reference/double_pendulum_swing.toml, against the
//! published clubhead speeds and event times (four independent codes agree to 3e-11 m/s).

mod common;

use common::{assert_abs, assert_rel, compile, value_at};
use fairway::sim::{simulate, OutputTimes, SimOptions, SimResult};

const MODEL: &str = "models/reference/double_pendulum_swing.toml";

fn run() -> SimResult {
    let (_, model) = compile(MODEL);
    let opts = SimOptions {
        t_end: 0.4,
        // rtol 1e-11: the global error of the speeds stays near 1e-9 relative, three orders
        // below the 1e-6 asked for.
        rtol: 1e-11,
        atol: 1e-12,
        // As in the model file: the joint accelerations (IDA's algebraic unknowns, guessed 0)
        // need a looser absolute tolerance for the consistent initialisation to converge.
        atol_of: vec![("shoulder.qdd".into(), 1e-8), ("wrist.qdd".into(), 1e-8)],
        output: OutputTimes::Times(vec![0.1, 0.2, 0.25]),
        ..SimOptions::default()
    };
    simulate(&model, &model.default_parameters(), &opts).expect("simulate")
}

/// The time of the one event called `name`.
fn event(r: &SimResult, name: &str) -> f64 {
    let t: Vec<f64> = r
        .events
        .iter()
        .filter(|e| e.name == name)
        .map(|e| e.t)
        .collect();
    assert_eq!(
        t.len(),
        1,
        "expected one `{name}` event, got {:?}",
        r.events
    );
    t[0]
}

#[test]
fn clubhead_speeds_match_the_reference() {
    let r = run();
    for (t, v) in [(0.10, 5.33758299), (0.20, 6.44970309), (0.25, 8.69406135)] {
        assert_rel(
            &format!("clubhead speed at {t} s"),
            value_at(&r, "speed", t),
            v,
            1e-6,
        );
    }
}

#[test]
fn arm_and_club_vertical_at_the_reference_times() {
    let r = run();
    let t_arm = event(&r, "arm_vertical");
    let t_club = event(&r, "club_vertical");
    assert_abs("arm vertical time", t_arm, 0.220532300, 1e-6);
    assert_abs("club vertical time", t_club, 0.341361563, 1e-6);
    // The speeds there (published to 1e-8 m/s).
    assert_rel(
        "speed, arm vertical",
        value_at(&r, "speed", t_arm),
        7.14336310,
        1e-6,
    );
    assert_rel(
        "speed, club vertical",
        value_at(&r, "speed", t_club),
        12.54234521,
        1e-6,
    );
    assert_abs(
        "theta1 at the event",
        value_at(&r, "theta1", t_arm),
        0.0,
        1e-9,
    );
    assert_abs(
        "theta2 at the event",
        value_at(&r, "theta2", t_club),
        0.0,
        1e-9,
    );
}

#[test]
fn the_shoulder_torque_reacts_on_the_world() {
    // The drive applies +100 N m to the arm about +z; the world takes the reaction.
    let r = run();
    let t = value_at(&r, "world.frame_b.t_z", 0.2);
    // The axial balance is an IDA residual, met to the Newton tolerance (~1e-12 relative here).
    assert_rel("world reaction torque", t, -100.0, 1e-9);
}
