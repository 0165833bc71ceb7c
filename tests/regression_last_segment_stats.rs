//! Issue 7, item 8: the statistics of the segment that ends on a stopping event are counted even
//! when the event re-initialises a state (the restart zeroes the integrator's counters; the run
//! used to report 0 steps).

mod common;

use common::compile;
use fairway::sim::{simulate, OutputTimes, SimOptions, SolverChoice};

#[test]
fn a_drop_stopped_by_its_impact_reports_the_steps_of_its_fall() {
    let (_, model) = compile("tests/models/drop_stop_reinit.toml");
    let p = model.default_parameters();
    for solver in [SolverChoice::CvodeBdf, SolverChoice::Ida] {
        let opts = SimOptions {
            t_end: 2.0,
            solver,
            output: OutputTimes::Interval(0.01),
            ..SimOptions::default()
        };
        let r = simulate(&model, &p, &opts).expect("simulates");
        assert_eq!(r.stopped_by.as_deref(), Some("floor"), "{solver:?}");
        let t_hit = (2.0 / 9.81f64).sqrt();
        assert!((r.events[0].t - t_hit).abs() < 1e-5, "{solver:?}");
        assert!(r.stats.steps > 0, "{solver:?}: {:?}", r.stats);
        assert!(r.stats.residual_evals >= r.stats.steps, "{solver:?}");
        assert!(r.stats.last_order > 0, "{solver:?}: {:?}", r.stats);
        // The same fall without the re-initialisation takes the same steps: the stopping
        // segment is the whole run, so the sum over segments equals it.
        let no_reinit = SimOptions {
            t_end: r.events[0].t,
            ..opts.clone()
        };
        let plain = simulate(&model, &p, &no_reinit).expect("simulates");
        let diff = (r.stats.steps as i64 - plain.stats.steps as i64).abs();
        assert!(
            diff <= 2,
            "{solver:?}: {} vs {}",
            r.stats.steps,
            plain.stats.steps
        );
    }
}
