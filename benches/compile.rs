//! Model file → ready evaluator ([`compile_file`]: load, flatten, reduce, compile), for the
//! reference models and for a generated RC ladder of N = 10, 50, 200 segments, so that the
//! scaling of compile time with model size is visible; then `simulate` of the 200-segment ladder
//! once compiled.
//!
//! The ladder, built from `models/library/electrical.toml` components:
//!
//! ```text
//! source.p ─ r1 ─┬─ r2 ─┬─ … ─ rN ─┐
//!                c1     c2         cN        (every c_k.n, source.n and ground.p joined)
//! ```
//!
//! Each segment adds a resistor and a capacitor, 2 pins × 2 variables and 3 + 1 equations per
//! component (OnePort plus its law), so the flat model grows linearly: about 16 N unknowns before
//! alias elimination, N states after.
//!
//! Baseline for the simulation: the ladder's exact modal solution ([`ladder_exact`]).

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use fairway::format::Loader;
use fairway::pipeline::compile_file;
use fairway::sim::{simulate, OutputTimes, SimOptions};

/// Segment resistance, Ω, and capacitance, F: τ = RC = 1 µs per segment.
const R: f64 = 1.0;
const C: f64 = 1e-6;
/// Source voltage, V.
const V: f64 = 1.0;
const SIZES: [usize; 3] = [10, 50, 200];

/// The model file of an N-segment RC ladder. Its path is inside `models/reference/` so that
/// `uses` finds the electrical library next to the real reference models.
fn ladder_toml(n: usize) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "uses = [\"../library/electrical.toml\"]");
    let _ = writeln!(s, "model = \"RcLadder\"\n");
    let _ = writeln!(s, "[component.RcLadder]");
    let _ = writeln!(s, "description = \"{n}-segment RC ladder (generated)\"");
    let _ = writeln!(
        s,
        "components.source = {{ type = \"ConstantVoltage\", parameters = {{ V = \"{V} V\" }} }}"
    );
    let _ = writeln!(s, "components.ground = {{ type = \"Ground\" }}");
    for k in 1..=n {
        let _ = writeln!(
            s,
            "components.r{k} = {{ type = \"Resistor\", parameters = {{ R = \"{R} ohm\" }} }}"
        );
        let _ = writeln!(
            s,
            "components.c{k} = {{ type = \"Capacitor\", parameters = {{ C = \"{C} F\" }}, start = {{ v = \"0 V\" }} }}"
        );
    }
    let _ = writeln!(s, "connections = [");
    let _ = writeln!(s, "  [\"source.p\", \"r1.p\"],");
    for k in 1..=n {
        if k < n {
            let _ = writeln!(s, "  [\"r{k}.n\", \"c{k}.p\", \"r{}.p\"],", k + 1);
        } else {
            let _ = writeln!(s, "  [\"r{k}.n\", \"c{k}.p\"],");
        }
    }
    let grounded: Vec<String> = (1..=n).map(|k| format!("\"c{k}.n\"")).collect();
    let _ = writeln!(
        s,
        "  [\"source.n\", \"ground.p\", {}],\n]",
        grounded.join(", ")
    );
    s
}

fn ladder_path(n: usize) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("models/reference/rc_ladder_{n}.toml"))
}

/// Capacitor voltage `v_j(t)` of the N-segment ladder charged from zero by a step of `V`.
///
/// With `e_j = V − v_j` and `τ = RC`, Kirchhoff's current law gives
/// `τ e_j' = e_{j−1} − 2 e_j + e_{j+1}` with `e_0 = 0` (the source) and `e_{N+1} = e_N` (no
/// current beyond the last capacitor). Its eigenvectors are `sin(θ_k j)` with
/// `θ_k = (2k − 1)π / (2N + 1)`, `k = 1..N` (the end condition `sin(θ(N+1)) = sin(θN)`), and
/// eigenvalues `−λ_k / τ`, `λ_k = 4 sin²(θ_k / 2)`; projecting `e(0) = V` onto them (they are
/// orthogonal) gives the coefficients.
fn ladder_exact(n: usize, j: usize, t: f64) -> f64 {
    let tau = R * C;
    let mut e = 0.0;
    for k in 1..=n {
        let theta = (2 * k - 1) as f64 * PI / (2 * n + 1) as f64;
        let (mut num, mut den) = (0.0, 0.0);
        for i in 1..=n {
            let s = (theta * i as f64).sin();
            num += s;
            den += s * s;
        }
        let lambda = 4.0 * (theta / 2.0).sin().powi(2);
        e += V * num / den * (theta * j as f64).sin() * (-lambda * t / tau).exp();
    }
    V - e
}

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut loader = Loader::new();
    for n in SIZES {
        // The loader keeps `&'static str`; one leaked string per size, made once per process.
        loader = loader.embed(ladder_path(n), Box::leak(ladder_toml(n).into_boxed_str()));
    }

    for n in SIZES {
        let (_, m) = compile_file(&loader, &ladder_path(n), None).expect("ladder compiles");
        eprintln!(
            "rc_ladder_{n}: {} unknowns ({} states), {} recorded variables, tape {:?}",
            m.slots().len(),
            m.n_states(),
            m.n_vars(),
            m.dae().stats()
        );
    }

    let mut g = c.benchmark_group("compile");
    for name in ["rlc", "robertson"] {
        let path = root.join(format!("models/reference/{name}.toml"));
        g.bench_function(name, |b| {
            b.iter(|| compile_file(&loader, black_box(&path), None).expect("compiles"))
        });
    }
    g.finish();

    let mut g = c.benchmark_group("compile/rc_ladder");
    g.sample_size(10);
    for n in SIZES {
        let path = ladder_path(n);
        g.bench_with_input(BenchmarkId::from_parameter(n), &path, |b, path| {
            b.iter(|| compile_file(&loader, black_box(path), None).expect("compiles"))
        });
    }
    g.finish();

    // Simulate the largest ladder once compiled: 50 ms (about three of its slowest time
    // constants, 16 ms) with SimOptions' default tolerances and 100 outputs.
    let n = 200;
    let (_, model) = compile_file(&loader, &ladder_path(n), None).expect("ladder compiles");
    let p = model.default_parameters();
    let opts = SimOptions {
        t_end: 0.05,
        output: OutputTimes::Interval(0.5e-3),
        ..SimOptions::default()
    };
    let res = simulate(&model, &p, &opts).expect("ladder simulates");
    // rtol 1e-6 per step over ~hundreds of steps: 1e-4 V (1e-4 of the source) is ample and still
    // catches a wrong sign or a missing segment, which would be off by percents.
    for j in [1, n / 2, n] {
        let got = res.final_value(&format!("c{j}.v")).expect("recorded");
        let want = ladder_exact(n, j, opts.t_end);
        assert!(
            (got - want).abs() < 1e-4 * V,
            "c{j}.v(50 ms) = {got}, exact {want}"
        );
    }
    let s = &res.stats;
    eprintln!(
        "rc_ladder_{n} simulate ({}): steps {} rhs/res {} jac {} err-fails {} nl-fails {}",
        res.solver,
        s.steps,
        s.residual_evals,
        s.jacobian_evals,
        s.error_test_failures,
        s.nonlinear_failures
    );
    let mut g = c.benchmark_group("simulate");
    g.sample_size(10);
    g.bench_function("rc_ladder_200", |b| {
        b.iter(|| simulate(black_box(&model), black_box(&p), &opts).expect("simulates"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
