//! The backend chosen per model (`pipeline::CompileOptions::backend`, and the golf models'
//! `with_backend` constructors) rather than process-wide: one process holds the same model
//! compiled to machine code and run by the interpreter, side by side, without touching the
//! process default, and both give the same bits (the backends' contract, tests/backends.rs).

use std::path::Path;

use fairway::eval::{default_backend, native_supported, Backend};
use fairway::golf::drive::{DriveOptions, Driver, ImpactKind};
use fairway::golf::flight::{AeroModel, Air, FlightModel, Launch};
use fairway::golf::swing::{table1, SwingModel, CLUB_RIGID};
use fairway::pipeline::{builtin_loader, compile_file_with, CompileOptions};
use fairway::sim::{simulate, CompiledModel, SimOptions};

/// Waits for `model`'s machine code when it was asked for, so that the native run really runs
/// it from the first step (until it is ready the interpreter stands in), and checks that each
/// evaluator has the backend asked for.
fn ready(model: &CompiledModel, backend: Backend) {
    let check = |c: Backend, waited: Backend| {
        assert_eq!(c, backend, "{}", model.name());
        if backend == Backend::Native && native_supported().is_ok() {
            assert_eq!(waited, Backend::Native, "{}", model.name());
        }
    };
    let dae = model.dae();
    check(dae.backend(), dae.wait_for_native());
    if let Some(ode) = model.ode() {
        check(ode.backend(), ode.wait_for_native());
    }
}

const BOTH: [Backend; 2] = [Backend::Native, Backend::Interpreter];

#[test]
fn compile_options_choose_the_backend_of_each_model() {
    let default = default_backend();
    let models: Vec<CompiledModel> = BOTH
        .iter()
        .map(|&b| {
            let opts = CompileOptions {
                backend: Some(b),
                ..CompileOptions::default()
            };
            let path = Path::new("models/reference/bouncing_ball.toml");
            let (_, m) = compile_file_with(&builtin_loader(), path, &opts).expect("compiles");
            ready(&m, b);
            m
        })
        .collect();
    assert_eq!(
        default_backend(),
        default,
        "the process default is untouched"
    );
    let opts = SimOptions {
        t_end: 3.0,
        rtol: 1e-10,
        atol: 1e-12,
        ..SimOptions::default()
    };
    let runs: Vec<String> = models
        .iter()
        .map(|m| {
            let r = simulate(m, &m.default_parameters(), &opts).expect("the ball bounces");
            assert!(r.events.len() > 3, "{:?}", r.events);
            // `{:?}` of an f64 is its shortest round-trip form: equal text, equal bits.
            format!("{:?} {:?} {:?} {:?}", r.times, r.rows, r.events, r.stats)
        })
        .collect();
    assert_eq!(runs[0], runs[1]);
}

#[test]
fn golf_models_compiled_native_and_interpreted_in_one_process_drive_the_same() {
    let club = Path::new(CLUB_RIGID);
    let drivers: Vec<Driver> = BOTH
        .iter()
        .map(|&b| {
            let swing = SwingModel::with_backend(None, Some(club), b).expect("the golfer compiles");
            let flight = FlightModel::with_backend(AeroModel::Calibrated, b).expect("compiles");
            ready(swing.compiled(), b);
            ready(flight.compiled(), b);
            Driver::new(swing, flight)
        })
        .collect();
    let launch = Launch::from_monitor(67.0, 14f64.to_radians(), 0.0, 260.0, 0.0);
    let flights: Vec<_> = drivers
        .iter()
        .map(|d| d.fly(&launch, &Air::default()).expect("the ball flies"))
        .collect();
    assert_eq!(format!("{:?}", flights[0]), format!("{:?}", flights[1]));
    let file = table1().expect("the built-in swing file reads");
    let opts = DriveOptions {
        impact: ImpactKind::Momentum,
        ..DriveOptions::default()
    };
    let drives: Vec<String> = drivers
        .iter()
        .map(|d| {
            let r = d
                .drive(&file, &d.swing_model().params(), &opts)
                .expect("the drive runs");
            assert!(r.best.is_some());
            format!("{:?} {:?}", r.candidates, r.swing.result.rows)
        })
        .collect();
    assert_eq!(drives[0], drives[1]);
}
