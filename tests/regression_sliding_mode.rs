//! Issue 7, item 2: a sliding mode gave a wrong answer silently. `der(x) = if(x < 0, c, -c)`
//! from x = 0.1 (`tests/models/sliding_mode.toml`) returned x(1) = 0.9 with zero events: after
//! the switch at x = 0, x left zero upwards and SUNDIALS does not report a root function that
//! leaves zero, so the branch was never switched back. Now each restart settles such conditions
//! with a probe step, the condition switches back and forth at t = 0.1 s, and the chattering
//! watch stops the run with an error naming the condition and its file and line.

mod common;

use fairway::sim::{simulate, Chatter, OutputTimes, SimError, SolverChoice};

#[test]
fn a_sliding_if_stops_with_an_error_naming_the_condition() {
    for solver in [SolverChoice::CvodeBdf, SolverChoice::Ida] {
        let (_, model) = common::compile("tests/models/sliding_mode.toml");
        let mut opts = common::options(1.0, 1e-8, 1e-10, OutputTimes::Interval(0.01));
        opts.solver = solver;
        match simulate(&model, &model.default_parameters(), &opts) {
            Err(SimError::Chattering {
                what, loc, t, how, ..
            }) => {
                assert!(what.contains("condition `x < 0`"), "{what}");
                assert!(
                    what.contains("equation `der(x) = if(x < 0, c, -c)`"),
                    "{what}"
                );
                let loc = loc.expect("a location").to_string();
                assert!(loc.ends_with("sliding_mode.toml:9:15"), "{loc}");
                assert!((t - 0.1).abs() < 1e-6, "{solver:?}: detected at {t}");
                assert!(
                    matches!(how, Chatter::Switches { count: 20, .. }),
                    "{how:?}"
                );
            }
            other => panic!("{solver:?}: expected a chattering error, got {other:?}"),
        }
    }
}
