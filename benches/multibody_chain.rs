//! Multibody chains of N = 2, 4, 8, 16, 32 bodies, each hanging from the previous one by a
//! revolute joint (axes alternating between x and y, so the motion is spatial), generated in
//! Rust with the component builders and taken through the whole pipeline (flatten, reduce,
//! compile). Timed: the compile, one residual evaluation and one dense Jacobian evaluation of the
//! compiled model at a non-trivial state.
//!
//! Baseline: the N = 2 chain of the same run. The question the bench answers is whether the
//! residual grows about linearly with the number of bodies, so it also prints, once per size,
//! the residual tape's instruction count (deterministic) and the number of IDA unknowns (2 states
//! + 1 torn joint acceleration per joint when the tearing finds the compact form).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use fairway::eval::Point;
use fairway::flatten::flatten;
use fairway::library::builtins;
use fairway::model::{ComponentDef, Library, Location};
use fairway::reduce::{reduce, ReduceOptions};
use fairway::sim::CompiledModel;

const SIZES: [usize; 5] = [2, 4, 8, 16, 32];

/// The built-in library plus a `Chain` of `n` links: link k is a Body (0.5 kg, centre of mass
/// 0.15 m down its frame, a full inertia tensor) with a 0.3 m FixedTranslation to the next
/// joint.
fn chain_library(n: usize) -> Library {
    let mut lib = builtins().clone();
    let mut d =
        ComponentDef::new("Chain", "generated multibody chain").component("world", "World", &[]);
    let mut parent = "world.frame_b".to_string();
    for k in 0..n {
        let (nx, ny) = if k % 2 == 0 { ("1", "0") } else { ("0", "1") };
        d = d
            .component(
                &format!("j{k}"),
                "Revolute",
                &[("n_x", nx), ("n_y", ny), ("n_z", "0")],
            )
            .start(&format!("j{k}"), "q", &format!("{}", 0.1 + 0.05 * k as f64))
            .component(
                &format!("b{k}"),
                "Body",
                &[
                    ("m", "0.5 kg"),
                    ("r_cm_z", "-0.15 m"),
                    ("I_11", "0.004"),
                    ("I_22", "0.004"),
                    ("I_33", "0.001"),
                    ("I_12", "0.0002"),
                ],
            )
            .component(&format!("t{k}"), "FixedTranslation", &[("r_z", "-0.3 m")])
            .connect(&[&parent, &format!("j{k}.frame_a")])
            .connect(&[
                &format!("j{k}.frame_b"),
                &format!("b{k}.frame_a"),
                &format!("t{k}.frame_a"),
            ]);
        parent = format!("t{k}.frame_b");
    }
    lib.add_component(d);
    lib
}

fn compile(n: usize) -> CompiledModel {
    let lib = chain_library(n);
    let flat = flatten(&lib, "Chain", &Location::builtin("bench")).expect("flatten");
    CompiledModel::compile(reduce(flat, ReduceOptions::default()).expect("reduce"))
        .expect("compile")
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("multibody_chain");
    g.sample_size(10);
    for &n in &SIZES {
        let model = compile(n);
        let stats = model.dae().stats();
        println!(
            "chain {n:2}: {} IDA unknowns ({} states), residual tape {} instructions, Jacobian tape {}",
            model.slots().len(),
            model.n_states(),
            stats.residual.instructions,
            stats.jacobian.instructions
        );
        g.bench_with_input(BenchmarkId::new("compile", n), &n, |b, &n| {
            b.iter(|| black_box(compile(n)))
        });
        let p = model.default_parameters();
        let ny = model.slots().len();
        // A state with every joint moving and a guess for the accelerations.
        let y: Vec<f64> = (0..ny).map(|i| 0.1 + 0.01 * i as f64).collect();
        let yp: Vec<f64> = (0..ny).map(|i| 0.2 - 0.01 * i as f64).collect();
        let modes = vec![false; model.dae().n_crossings()];
        let mut ws = model.dae().workspace();
        let mut out = vec![0.0; ny];
        let mut jac = vec![0.0; ny * ny];
        g.bench_with_input(BenchmarkId::new("residual", n), &n, |b, _| {
            b.iter(|| {
                let at = Point {
                    t: 0.0,
                    y: &y,
                    yp: &yp,
                    p: &p,
                    modes: &modes,
                };
                model.dae().residual(&mut ws, &at, &mut out);
                black_box(&out);
            })
        });
        g.bench_with_input(BenchmarkId::new("jacobian_dense", n), &n, |b, _| {
            b.iter(|| {
                let at = Point {
                    t: 0.0,
                    y: &y,
                    yp: &yp,
                    p: &p,
                    modes: &modes,
                };
                model.dae().jacobian_dense(&mut ws, &at, 1.0, &mut jac);
                black_box(&jac);
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
