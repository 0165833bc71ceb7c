//! Compiled evaluator, both backends (native machine code and the tape interpreter), vs the same
//! equations hand-written in Rust.
//!
//! System: a chain of N = 20 masses between two fixed walls, joined by linear springs, with cubic
//! damping and a pendulum-like restoring term. Unknowns `y = [x_0..x_N, v_0..v_N]`, parameters
//! `p = [k, c, g, m]` (runtime inputs for both versions):
//!
//! ```text
//! 0 = der(x_i) - v_i
//! 0 = der(v_i) - (-k (x_i - x_{i-1}) + k (x_{i+1} - x_i) - c v_i^3 - g sin(x_i)) / m
//! ```
//! with `x_{-1} = x_N = 0`. Baselines: `handwritten` is a plain function over slices; the
//! Jacobian baseline fills the dense column-major `J = dF/dy + cj dF/dyp` that IDA's dense solver
//! takes, which is also what `jacobian_dense` produces.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use fairway::eval::{Backend, CompiledDae, DaeSpec, Point};
use fairway::expr::{ExprArena, ExprId, UnaryOp};

const N: usize = 20;

fn build() -> (ExprArena, DaeSpec) {
    let mut a = ExprArena::new();
    let (k, c, g, m) = (a.param(0), a.param(1), a.param(2), a.param(3));
    let zero = a.constant(0.0);
    let three = a.constant(3.0);
    let x: Vec<ExprId> = (0..N as u32).map(|i| a.var(i)).collect();
    let v: Vec<ExprId> = (0..N as u32).map(|i| a.var(N as u32 + i)).collect();
    let mut residuals = Vec::with_capacity(2 * N);
    for (i, &vi) in v.iter().enumerate() {
        let dx = a.der(i as u32);
        residuals.push(a.sub(dx, vi));
    }
    for i in 0..N {
        let xl = if i > 0 { x[i - 1] } else { zero };
        let xr = if i + 1 < N { x[i + 1] } else { zero };
        let left = a.sub(x[i], xl);
        let kl = a.mul(k, left);
        let nkl = a.neg(kl);
        let right = a.sub(xr, x[i]);
        let kr = a.mul(k, right);
        let v3 = a.pow(v[i], three);
        let cv3 = a.mul(c, v3);
        let s = a.unary(UnaryOp::Sin, x[i]);
        let gs = a.mul(g, s);
        let s1 = a.add(nkl, kr);
        let s2 = a.sub(s1, cv3);
        let f = a.sub(s2, gs);
        let acc = a.div(f, m);
        let dv = a.der((N + i) as u32);
        residuals.push(a.sub(dv, acc));
    }
    let spec = DaeSpec {
        n_y: 2 * N,
        n_p: 4,
        residuals,
        roots: vec![],
        outputs: vec![],
    };
    (a, spec)
}

/// The residual as a competent engineer would write it by hand.
fn residual_hand(y: &[f64], yp: &[f64], p: &[f64], out: &mut [f64]) {
    let (x, v) = y.split_at(N);
    let (xp, vp) = yp.split_at(N);
    let (k, c, g, m) = (p[0], p[1], p[2], p[3]);
    let (out_x, out_v) = out.split_at_mut(N);
    for i in 0..N {
        let xl = if i > 0 { x[i - 1] } else { 0.0 };
        let xr = if i + 1 < N { x[i + 1] } else { 0.0 };
        out_x[i] = xp[i] - v[i];
        let f = -k * (x[i] - xl) + k * (xr - x[i]) - c * v[i] * v[i] * v[i] - g * x[i].sin();
        out_v[i] = vp[i] - f / m;
    }
}

/// Dense column-major `dF/dy + cj dF/dyp`, by hand.
fn jacobian_hand(y: &[f64], p: &[f64], cj: f64, out: &mut [f64]) {
    let n = 2 * N;
    let (x, v) = y.split_at(N);
    let (k, c, g, m) = (p[0], p[1], p[2], p[3]);
    out.fill(0.0);
    let km = k / m;
    for i in 0..N {
        // Row i: der(x_i) - v_i.
        out[i * n + i] = cj;
        out[(N + i) * n + i] = -1.0;
        // Row N + i: der(v_i) - f_i / m.
        let r = N + i;
        out[i * n + r] = (2.0 * k + g * x[i].cos()) / m;
        if i > 0 {
            out[(i - 1) * n + r] = -km;
        }
        if i + 1 < N {
            out[(i + 1) * n + r] = -km;
        }
        out[(N + i) * n + r] = cj + 3.0 * c * v[i] * v[i] / m;
    }
}

fn bench(cr: &mut Criterion) {
    let (mut arena, spec) = build();
    let compiled = CompiledDae::compile(&mut arena, &spec).expect("benchmark system compiles");
    let native = compiled.with_backend(Backend::Native);
    assert_eq!(
        native.wait_for_native(),
        Backend::Native,
        "native code is made"
    );
    let interpreter = compiled.with_backend(Backend::Interpreter);
    let dae = &native;
    let mut ws = dae.workspace();
    let n = 2 * N;
    let y: Vec<f64> = (0..n).map(|i| 0.3 * ((i as f64) * 0.7).sin()).collect();
    let yp: Vec<f64> = (0..n).map(|i| 0.2 * ((i as f64) * 1.3).cos()).collect();
    let p = [4.0, 0.5, 9.81, 1.5];
    let cj = 25.0;
    let at = Point {
        t: 0.0,
        y: &y,
        yp: &yp,
        p: &p,
        modes: &[],
    };

    // The two versions must agree before their speed is compared.
    let (mut r1, mut r2) = (vec![0.0; n], vec![0.0; n]);
    dae.residual(&mut ws, &at, &mut r1);
    residual_hand(&y, &yp, &p, &mut r2);
    for (a, b) in r1.iter().zip(&r2) {
        assert!(
            (a - b).abs() <= 1e-12 * b.abs().max(1.0),
            "residual {a} vs {b}"
        );
    }
    let (mut j1, mut j2) = (vec![0.0; n * n], vec![0.0; n * n]);
    dae.jacobian_dense(&mut ws, &at, cj, &mut j1);
    jacobian_hand(&y, &p, cj, &mut j2);
    for (a, b) in j1.iter().zip(&j2) {
        assert!(
            (a - b).abs() <= 1e-12 * b.abs().max(1.0),
            "jacobian {a} vs {b}"
        );
    }
    eprintln!("{:?}", dae.stats());

    let backends = [("native", &native), ("interpreter", &interpreter)];
    let mut g = cr.benchmark_group("residual");
    for (name, dae) in backends {
        g.bench_function(name, |b| {
            b.iter(|| dae.residual(&mut ws, black_box(&at), &mut r1))
        });
    }
    g.bench_function("handwritten", |b| {
        b.iter(|| residual_hand(black_box(&y), black_box(&yp), black_box(&p), &mut r2))
    });
    g.finish();

    let mut g = cr.benchmark_group("jacobian");
    for (name, dae) in backends {
        g.bench_function(name, |b| {
            b.iter(|| dae.jacobian_dense(&mut ws, black_box(&at), black_box(cj), &mut j1))
        });
    }
    g.bench_function("handwritten", |b| {
        b.iter(|| jacobian_hand(black_box(&y), black_box(&p), black_box(cj), &mut j2))
    });
    let mut values = vec![0.0; dae.jacobian_pattern().len()];
    for (name, dae) in backends {
        g.bench_function(format!("{name}_sparse_values"), |b| {
            b.iter(|| dae.jacobian(&mut ws, black_box(&at), black_box(cj), &mut values))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
