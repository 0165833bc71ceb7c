//! One golf swing per iteration: the 6-DOF golfer with the rigid club, driven by the paper's
//! Table 1 timings (models/golf/swings/table1.toml), simulated from address to 1.1 s with the
//! model file's tolerances and 1 ms output spacing -- what `fairway swing` pays after compiling.
//! The model is compiled once, outside the timing loop. The project's target for a whole drive
//! (swing, impact, flight) is about 10 ms on one core; this measures how far the swing alone is
//! from it. The compile step is timed separately.
//!
//! No hand-written baseline: the golfer's equations exist only as components (by design), so the
//! comparison with hand-written Rust is made on the residual level (benches/eval.rs,
//! benches/multibody_chain.rs).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use fairway::golf::swing::{table1, SwingModel};

fn swing(c: &mut Criterion) {
    let model = SwingModel::builtin().expect("the built-in golfer compiles");
    let file = table1().expect("the built-in swing file reads");
    let mut g = c.benchmark_group("swing");
    g.sample_size(10);
    g.bench_function("table1_simulate", |b| {
        b.iter(|| {
            black_box(
                model
                    .simulate(&file, 1.1, 1e-3, &model.params())
                    .expect("the swing runs"),
            )
        })
    });
    g.bench_function("compile", |b| {
        b.iter(|| black_box(SwingModel::builtin().expect("compiles")))
    });
    g.finish();
}

criterion_group!(benches, swing);
criterion_main!(benches);
