//! With `RestartPolicy::AtDiscontinuities` (the default) the integrator restarts only where a
//! switch makes the model discontinuous (`sim::continuity` measures each switch in the units
//! of the integrator's error test), and the answers are those of restarting at every switch
//! (`RestartPolicy::EverySwitch`).
//!
//! Three problems:
//! - `tests/models/soft_ground.toml`: a mass bouncing on ground whose force grows as the square
//!   of the penetration, so the switch at the surface is continuous: the default integrates
//!   through it at least once per solver, and the motion keeps its energy (a physical law with
//!   no reference to the restart policy);
//! - `tests/models/step_ground.toml`: the same drop onto ground that pushes back with a constant
//!   acceleration, a jump of the residual: every switch still restarts, and the state at 3 s is
//!   the closed-form one;
//! - the golfer's Table-1 swing (rigid club), whose muscle torques and contacts are all
//!   continuous at their switches: the same clubhead speed with fewer Jacobians.

mod common;

use fairway::golf::swing::{table1, SwingModel};
use fairway::sim::{
    simulate, LinearSolverChoice, OutputTimes, RestartPolicy, SimOptions, SimResult, SolverChoice,
};

const G: f64 = 9.81;

fn run(rel: &str, solver: SolverChoice, restarts: RestartPolicy) -> SimResult {
    let (_, model) = common::compile(rel);
    // Set explicitly: the golfer test below changes the process default for its second swing.
    let opts = SimOptions {
        solver,
        restarts,
        ..common::options(3.0, 1e-8, 1e-10, OutputTimes::Interval(1e-3))
    };
    simulate(&model, &model.default_parameters(), &opts).expect("simulates")
}

#[test]
fn a_continuous_switch_is_integrated_through_and_the_energy_is_kept() {
    for solver in [SolverChoice::Ida, SolverChoice::CvodeBdf] {
        let smooth = run(
            "tests/models/soft_ground.toml",
            solver,
            RestartPolicy::AtDiscontinuities,
        );
        let every = run(
            "tests/models/soft_ground.toml",
            solver,
            RestartPolicy::EverySwitch,
        );
        // Two bounces in 3 s: four switches at the surface.
        assert!(
            smooth.restarts.continued >= 1,
            "{solver:?}: {:?}",
            smooth.restarts
        );
        assert_eq!(every.restarts.continued, 0, "{solver:?}");
        assert!(
            smooth.restarts.restarts < every.restarts.restarts,
            "{solver:?}: {:?} against {:?}",
            smooth.restarts,
            every.restarts
        );
        // Energy g h = 9.81 m²/s² at every output: a run at rtol 1e-8 keeps it to about 2e-7
        // relative with either policy (measured at 3 s: 2.0e-7 and 1.6e-7 with IDA, 5e-7 and
        // 9e-8 with CVODE); 2e-6 bounds that with room for another machine's round-off.
        for r in [&smooth, &every] {
            let worst = common::series(r, "E")
                .iter()
                .fold(0.0f64, |w, e| w.max((e - G).abs() / G));
            assert!(worst < 2e-6, "{solver:?}: energy drift {worst:e}");
        }
        // The two runs follow the same motion to their global error (1e-6 m and 4e-6 m/s
        // apart at 3 s with CVODE, less with IDA): 1e-5 of the 1 m drop.
        for name in ["x", "v"] {
            let (a, b) = (
                smooth.final_value(name).expect("recorded"),
                every.final_value(name).expect("recorded"),
            );
            common::assert_abs(&format!("{solver:?} {name}"), a, b, 1e-5);
        }
    }
}

#[test]
fn a_jump_still_restarts_and_matches_the_closed_form() {
    let (h, a) = (1.0, 20.0);
    // Free fall for t1, a constant deceleration a for 2 v1/a below the ground, the fall mirrored.
    let t1 = (2.0 * h / G).sqrt();
    let v1 = (2.0 * G * h).sqrt();
    let period = 2.0 * t1 + 2.0 * v1 / a;
    let tau = 3.0 - 2.0 * period;
    assert!(tau > 0.0 && tau < t1, "3 s falls in the third free fall");
    let (x_end, v_end) = (h - G * tau * tau / 2.0, -G * tau);
    for solver in [SolverChoice::Ida, SolverChoice::CvodeBdf] {
        let smooth = run(
            "tests/models/step_ground.toml",
            solver,
            RestartPolicy::AtDiscontinuities,
        );
        let every = run(
            "tests/models/step_ground.toml",
            solver,
            RestartPolicy::EverySwitch,
        );
        assert_eq!(smooth.restarts.continued, 0, "{solver:?}");
        assert_eq!(smooth.restarts, every.restarts, "{solver:?}");
        // The same restarts at the same points: the same run, bit for bit.
        assert_eq!(smooth.rows, every.rows, "{solver:?}");
        // rtol 1e-8 over 4 switches and ~150 steps: measured 3e-12 m (IDA) and 4e-8 m (CVODE)
        // from the closed form; 1e-6 bounds the global error of such a run.
        common::assert_abs("x(3 s)", smooth.final_value("x").expect("x"), x_end, 1e-6);
        common::assert_abs("v(3 s)", smooth.final_value("v").expect("v"), v_end, 1e-6);
    }
}

#[test]
fn the_golfer_swings_the_same_with_fewer_jacobians() {
    let model = SwingModel::builtin().expect("the golfer compiles");
    let file = table1().expect("the built-in swing file reads");
    RestartPolicy::AtDiscontinuities.set_process_default();
    let smooth = model
        .simulate(&file, 1.1, 1e-3, &model.params())
        .expect("the swing runs");
    RestartPolicy::EverySwitch.set_process_default();
    let every = model.simulate(&file, 1.1, 1e-3, &model.params());
    RestartPolicy::AtDiscontinuities.set_process_default();
    let every = every.expect("the swing runs");
    let (s, e) = (&smooth.result, &every.result);
    // Every switch of the swing is continuous at the switch (measured: at most 2e-6 of one
    // step's error); the ones the integrator stepped far past still restart.
    assert!(
        s.restarts.continued > 10,
        "switches integrated through: {:?}",
        s.restarts
    );
    assert!(
        s.stats.jacobian_evals < e.stats.jacobian_evals,
        "Jacobians {} against {}",
        s.stats.jacobian_evals,
        e.stats.jacobian_evals
    );
    // rtol 1e-8: the two runs' peak clubhead speeds differ by the integrator's own error
    // (measured 2.7e-8 relative); 1e-6 is well above that and far below any physical effect.
    common::assert_rel(
        "peak clubhead speed",
        smooth.metrics.peak_speed_mps,
        every.metrics.peak_speed_mps,
        1e-6,
    );
}

/// The measurement behind docs/performance.md, "Restarts only at discontinuities": the rigid
/// swing's joint states at rtol 1e-8, 1e-9, 1e-10 with each policy and with dense and sparse
/// LU, against a reference at rtol 1e-11, in tolerance units (`rtol · peak + atol`). It prints
/// the table and asserts nothing beyond the runs succeeding (a measurement, run with
/// `cargo test --release --test switch_restarts -- --ignored --nocapture`).
#[test]
#[ignore = "a measurement: 13 swings, about 15 s in release"]
fn accuracy_against_a_tight_reference() {
    let golfer = common::Table1Golfer::new();
    let run = |rtol: f64, atol: f64, pol: RestartPolicy, ls: LinearSolverChoice| {
        golfer.run((rtol, atol), ls, pol)
    };
    let states = common::Table1Golfer::joint_states();
    let names: Vec<&str> = states.iter().map(String::as_str).collect();
    let reference = run(
        1e-11,
        1e-13,
        RestartPolicy::EverySwitch,
        LinearSolverChoice::Dense,
    );
    for (rtol, atol) in [(1e-8, 1e-10), (1e-9, 1e-11), (1e-10, 1e-12)] {
        for pol in [RestartPolicy::EverySwitch, RestartPolicy::AtDiscontinuities] {
            let rs: Vec<SimResult> = [LinearSolverChoice::Dense, LinearSolverChoice::Sparse]
                .iter()
                .map(|&ls| run(rtol, atol, pol, ls))
                .collect();
            let e: Vec<f64> = rs
                .iter()
                .map(|r| common::tolerance_units(&reference, r, &names, (rtol, atol), true))
                .collect();
            let spread = common::tolerance_units(&rs[0], &rs[1], &names, (rtol, atol), true);
            println!("rtol {rtol:e} {pol:?}: err vs ref dense {:.1} sparse {:.1} units; dense-sparse {:.1}; steps {} {} jac {} {} restarts {:?} {:?}",
                e[0], e[1], spread, rs[0].stats.steps, rs[1].stats.steps, rs[0].stats.jacobian_evals, rs[1].stats.jacobian_evals, rs[0].restarts, rs[1].restarts);
        }
    }
}
