//! Regression (found with the actuator library): an event-guarded `if` whose condition sits
//! exactly on its switch at the start (`x < 0` with x(0) = 0) kept the branch of its value at
//! t = 0 although x immediately goes negative, because SUNDIALS reports no root for a function
//! that starts at zero. The simulator now probes one step and fixes such modes.

use std::path::Path;

use fairway::format::Loader;
use fairway::pipeline::compile_file;
use fairway::sim::{simulate, OutputTimes, SimOptions, SolverChoice};

#[test]
fn a_condition_on_its_switch_at_the_start_follows_the_motion() {
    let (_, model) = compile_file(
        &Loader::new(),
        Path::new("tests/models/switch_at_start.toml"),
        None,
    )
    .expect("compile");
    for solver in [SolverChoice::Ida, SolverChoice::CvodeBdf] {
        let opts = SimOptions {
            t_end: 1.0,
            solver,
            output: OutputTimes::Interval(0.1),
            ..SimOptions::default()
        };
        let r = simulate(&model, &model.default_parameters(), &opts).expect("simulate");
        let y = r.series("y").expect("y");
        // The first row is t = 0 itself, where x = 0 and `x < 0` is false; every later row
        // has x < 0 and so y = 1.
        assert!(y[1..].iter().all(|&v| v == 1.0), "{solver:?}: {y:?}");
    }
}
