//! One golf swing per iteration: the 6-DOF golfer with the rigid club and with the flexible club
//! (models/golf/club_flexible.toml), driven by the paper's Table 1 timings
//! (models/golf/swings/table1.toml), simulated from address to 1.1 s with the model file's
//! tolerances and 1 ms output spacing -- what `fairway swing` pays after compiling. Each model is
//! compiled once, outside the timing loop; before timing, one swing of each prints its
//! integrator steps and Jacobian evaluations (docs/performance.md records them beside the
//! times). The project's target for a whole drive (swing, impact, flight) is about 10 ms on one
//! core; this measures how far the swing alone is from it, and what the flexible shaft costs
//! (the target: at most 3x the rigid swing). The compile step is timed separately.
//!
//! No hand-written baseline: the golfer's equations exist only as components (by design), so the
//! comparison with hand-written Rust is made on the residual level (benches/eval.rs,
//! benches/multibody_chain.rs). Every swing runs on both backends (native machine code, waited
//! for before timing, and the tape interpreter) in the same run.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use fairway::eval::{set_default_backend, Backend};
use fairway::golf::swing::{table1, SwingModel};
use fairway::sim::RestartPolicy;

/// Each case: its name, the backend, and where the integrator restarts (the default restarts
/// only at switches that make the residual jump; `native_every_switch` is the same native
/// swing restarting at every switch, for the comparison of docs/performance.md, "Restarts only
/// at discontinuities").
const CASES: [(&str, Backend, RestartPolicy); 3] = [
    ("native", Backend::Native, RestartPolicy::AtDiscontinuities),
    (
        "native_every_switch",
        Backend::Native,
        RestartPolicy::EverySwitch,
    ),
    (
        "interpreter",
        Backend::Interpreter,
        RestartPolicy::AtDiscontinuities,
    ),
];

/// The golfer (rigid or flexible club) compiled for `backend`, its machine code ready.
fn golfer(flexible: bool, backend: Backend) -> SwingModel {
    set_default_backend(backend);
    let m = if flexible {
        SwingModel::builtin_flexible()
    } else {
        SwingModel::builtin()
    }
    .expect("the golfer compiles");
    wait(&m, backend);
    m
}

fn wait(m: &SwingModel, backend: Backend) {
    let c = m.compiled();
    assert_eq!(c.dae().wait_for_native(), backend);
    if let Some(ode) = c.ode() {
        assert_eq!(ode.wait_for_native(), backend);
    }
}

fn swing(c: &mut Criterion) {
    let file = table1().expect("the built-in swing file reads");
    let mut g = c.benchmark_group("swing");
    g.sample_size(10);
    for (flexible, case) in [
        (false, "table1_simulate"),
        (true, "table1_simulate_flexible"),
    ] {
        for (name, backend, restarts) in CASES {
            let model = golfer(flexible, backend);
            restarts.set_process_default();
            let s = model
                .simulate(&file, 1.1, 1e-3, &model.params())
                .expect("the swing runs");
            let stats = &s.result.stats;
            eprintln!(
                "swing/{case}/{name}: {} states, {} steps, {} Jacobian evaluations, {} residual \
                 evaluations, {} restarts, {} switches integrated through, peak clubhead speed \
                 {:.6} m/s",
                model.compiled().n_states(),
                stats.steps,
                stats.jacobian_evals,
                stats.residual_evals,
                s.result.restarts.restarts,
                s.result.restarts.continued,
                s.metrics.peak_speed_mps
            );
            g.bench_function(format!("{case}/{name}"), |b| {
                b.iter(|| {
                    black_box(
                        model
                            .simulate(&file, 1.1, 1e-3, &model.params())
                            .expect("the swing runs"),
                    )
                })
            });
            RestartPolicy::AtDiscontinuities.set_process_default();
        }
    }
    // File to first step (the native backend's machine code is made in the background, so this
    // is the same for both), and file to machine code ready.
    set_default_backend(Backend::Interpreter);
    g.bench_function("compile", |b| {
        b.iter(|| black_box(SwingModel::builtin().expect("compiles")))
    });
    // With the native backend, file to first step: the compile is timed, and the machine code
    // is waited for outside the timing so each iteration starts on an idle machine.
    g.bench_function("compile_native_first_step", |b| {
        b.iter_custom(|iters| {
            set_default_backend(Backend::Native);
            let mut total = std::time::Duration::ZERO;
            for _ in 0..iters {
                let start = std::time::Instant::now();
                let m = SwingModel::builtin().expect("compiles");
                total += start.elapsed();
                wait(&m, Backend::Native);
            }
            set_default_backend(Backend::Interpreter);
            total
        })
    });
    g.bench_function("compile_native_ready", |b| {
        b.iter(|| black_box(golfer(false, Backend::Native)))
    });
    g.bench_function("compile_native_ready_flexible", |b| {
        b.iter(|| black_box(golfer(true, Backend::Native)))
    });
    g.finish();
    set_default_backend(Backend::Native);
}

criterion_group!(benches, swing);
criterion_main!(benches);
