//! Zeno behaviour is detected: a ball bouncing with restitution e < 1 bounces infinitely often
//! before t_inf = t_1 (1 + 2e/(1 - e)), t_1 = sqrt(2 h0/g) (geometric series of the flight
//! times 2 e^k v_1/g). The simulation must stop there with an error naming the event, not let the
//! ball fall through the floor; periodic events, however many, must not trip the detector.

use std::path::Path;

use fairway::format::Loader;
use fairway::pipeline::compile_file;
use fairway::sim::{simulate, OutputTimes, SimError, SimOptions};

#[test]
fn an_accumulating_bounce_stops_with_a_zeno_error_at_the_accumulation_point() {
    let (_, model) = compile_file(
        &Loader::new(),
        Path::new("models/reference/bouncing_ball.toml"),
        None,
    )
    .expect("compile");
    let e = 0.5;
    let k = model.param_id("e").expect("parameter e");
    let p = model.param_set().set(k, e).expect("settable").values();
    let opts = SimOptions {
        t_end: 3.0,
        rtol: 1e-10,
        atol: 1e-12,
        output: OutputTimes::Interval(0.01),
        ..SimOptions::default()
    };
    match simulate(&model, &p, &opts) {
        Err(SimError::Zeno { event, t, .. }) => {
            assert_eq!(event, "bounce");
            let t1 = (2.0 * 1.0 / 9.80665f64).sqrt();
            let t_inf = t1 * (1.0 + 2.0 * e / (1.0 - e));
            // Detected once the intervals are below 1e-6 of the span (3 us): within that of t_inf.
            assert!(
                (t - t_inf).abs() < 1e-5,
                "detected at {t}, accumulation at {t_inf}"
            );
        }
        other => panic!("expected a Zeno error, got {other:?}"),
    }
}

#[test]
fn a_periodic_event_never_counts_as_zeno() {
    // The pendulum crosses phi = 0 downwards once per period for ~100 periods: constant intervals.
    let text = std::fs::read_to_string("models/reference/pendulum.toml").expect("read");
    let text =
        format!("{text}\n[[component.Pendulum.events]]\nname = \"down\"\nwhen = \"phi < 0\"\n");
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("pendulum_events.toml");
    std::fs::write(&path, text).expect("write");
    let (_, model) = compile_file(&Loader::new(), &path, None).expect("compile");
    let opts = SimOptions {
        t_end: 210.0,
        rtol: 1e-8,
        atol: 1e-10,
        output: OutputTimes::Interval(1.0),
        ..SimOptions::default()
    };
    let r = simulate(&model, &model.default_parameters(), &opts).expect("no Zeno error");
    // One downward crossing per period, T = 2.153 s at 60 deg amplitude: 97 in 210 s.
    assert!(r.events.len() >= 95, "{} crossings", r.events.len());
}
