//! Issue 7, item 1: an event that re-fires on round-off. A one-sided joint stop released when
//! its holding torque reaches zero (`tests/models/joint_stop.toml`): written with a state as
//! its flag and `when = "tau_w < 0"`, it fired 588,333 times by t = 0.15 s (the Zeno check did
//! not trigger) and grew past 15 GB; written with `if(tau_w > 0, ...)` it re-locked 1e-11 s
//! after the release and gave a wrong answer with no event and no warning. Now the natural way,
//! a Boolean discrete mode with `when = "locked and tau_w < 0"`, releases with one event, and
//! both other ways stop at once with a chattering error that names the event or condition and
//! its file and line.

mod common;

use fairway::sim::{simulate, Chatter, OutputTimes, SimError};

/// The release time: `T = T0 cos(omega t)` turns negative at `pi/(2 omega)`, omega = 10/s.
const T_RELEASE: f64 = std::f64::consts::PI / 20.0;

fn run(model: &str) -> Result<fairway::sim::SimResult, SimError> {
    let path = common::repo_path("tests/models/joint_stop.toml");
    let (_, m) =
        fairway::pipeline::compile_file(&fairway::format::Loader::new(), &path, Some(model))
            .expect("compiles");
    let opts = common::options(0.4, 1e-10, 1e-12, OutputTimes::Interval(1e-3));
    simulate(&m, &m.default_parameters(), &opts)
}

#[test]
fn a_discrete_mode_releases_the_stop_with_one_event() {
    let r = run("Natural").expect("simulates");
    assert_eq!(r.events.len(), 1, "{:?}", r.events);
    assert_eq!(r.events[0].name, "release");
    assert!(
        (r.events[0].t - T_RELEASE).abs() < 1e-8,
        "{}",
        r.events[0].t
    );
    assert_eq!(r.final_value("locked"), Some(0.0));
    // Free after the release: w = T0/(J omega) (sin(omega t) - 1), J = 0.3, T0 = 2.
    let w_end = 2.0 / (0.3 * 10.0) * ((10.0f64 * 0.4).sin() - 1.0);
    let w = r.final_value("w").expect("w");
    assert!((w - w_end).abs() < 1e-7, "w = {w}, closed form {w_end}");
}

#[test]
fn a_state_flag_released_by_a_bare_comparison_stops_with_a_chattering_error_naming_the_event() {
    match run("OldWay") {
        Err(SimError::Chattering {
            what, loc, t, how, ..
        }) => {
            assert!(
                what.contains("event `release` (when `tau_w < 0`)"),
                "{what}"
            );
            let loc = loc.expect("a location").to_string();
            assert!(loc.ends_with("joint_stop.toml:51:1"), "{loc}");
            assert!(t > T_RELEASE && t < T_RELEASE + 0.02, "detected at {t}");
            assert!(
                matches!(
                    how,
                    Chatter::Idle { .. } | Chatter::Switches { .. } | Chatter::OnSwitch
                ),
                "{how:?}"
            );
        }
        other => panic!("expected a chattering error, got {other:?}"),
    }
}

#[test]
fn an_if_on_its_own_holding_torque_stops_with_a_chattering_error_naming_the_condition() {
    match run("IfWay") {
        Err(SimError::Chattering { what, loc, t, .. }) => {
            assert!(what.contains("condition `tau_w > 0`"), "{what}");
            assert!(what.contains("der(w) = if(tau_w > 0, 0, T/J)"), "{what}");
            let loc = loc.expect("a location").to_string();
            assert!(loc.contains("joint_stop.toml:68:"), "{loc}");
            // The round-off re-locks start at the release; they are counted within milliseconds.
            assert!(t > T_RELEASE && t < T_RELEASE + 0.02, "detected at {t}");
        }
        other => panic!("expected a chattering error, got {other:?}"),
    }
}
