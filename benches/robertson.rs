//! The whole Robertson run (SUNDIALS' `idaRoberts_dns`, `models/reference/robertson.toml`),
//! three ways, all through `fairway_solver::Ida` with the same options:
//!
//! - `engine/simulate`: [`fairway::sim::simulate`] on the compiled model, what a user gets
//!   (validation, start values, event loop, recording every variable at every output);
//! - `engine/adapter`: the compiled model's [`DaeAdapter`] driven by the minimal loop [`drive`]
//!   (isolates the compiled evaluator from the event loop and the recording);
//! - `handwritten` (the baseline): [`Robertson`], the residual, Jacobian and roots written by
//!   hand, driven by the same [`drive`].
//!
//! All three start as `simulate` does: `y0 = (1, 0, 0)`, `yp0 = 0`, `IDACalcIC` towards the first
//! output, stop time 4e10, root directions (−1, +1), rtol 1e-4, atol (1e-8, 1e-6, 1e-6), the 12
//! outputs 0.4·10^k. The model is compiled once, outside the timing loop (compile once, simulate
//! many). Step counts are printed once per variant before timing (`cargo bench` shows them on
//! stderr), after checking that the three runs agree with each other.

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use fairway::format::Loader;
use fairway::pipeline::compile_file;
use fairway::sim::adapter::{DaeAdapter, Inputs};
use fairway::sim::{simulate, CompiledModel, OutputTimes, SimOptions, SolverChoice};
use fairway_solver::{
    Atol, CallbackError, DaeSystem, DenseMatMut, Ida, IdaOptions, Mode, Stats, StepOutcome,
    Tolerances,
};

/// Output times of the C example: 0.4 · 10^k, k = 0..11.
const OUTPUTS: [f64; 12] = [
    0.4, 4.0, 40.0, 400.0, 4e3, 4e4, 4e5, 4e6, 4e7, 4e8, 4e9, 4e10,
];
const T_END: f64 = 4e10;
const RTOL: f64 = 1e-4;
/// Per-unknown absolute tolerances of the C example, in the order (y1, y2, y3).
const ATOL: [f64; 3] = [1e-8, 1e-6, 1e-6];
/// The step budget `simulate` uses by default ([`SimOptions::default`]).
const MAX_STEPS: i64 = 100_000;

/// Robertson (1966) written by hand as a competent engineer would, exactly as SUNDIALS'
/// `idaRoberts_dns.c` resRob/jacRob/grob:
/// `F = (y1' + k1 y1 − k2 y2 y3, y2' − k1 y1 + k2 y2 y3 + k3 y2², y1 + y2 + y3 − 1)`,
/// `g = (y1 − 1e-4, y3 − 0.01)`. Rate constants are Robertson's (k1 = 0.04, k2 = 1e4, k3 = 3e7),
/// passed at run time like the engine's parameters so neither side gets constant folding.
struct Robertson {
    /// `[k1, k2, k3]`, 1/s.
    k: [f64; 3],
}

impl DaeSystem for Robertson {
    fn len(&self) -> usize {
        3
    }

    fn residual(
        &mut self,
        _t: f64,
        y: &[f64],
        yp: &[f64],
        r: &mut [f64],
    ) -> Result<(), CallbackError> {
        let [k1, k2, k3] = self.k;
        let rate = -k1 * y[0] + k2 * y[1] * y[2];
        r[0] = yp[0] - rate;
        r[1] = yp[1] + rate + k3 * y[1] * y[1];
        r[2] = y[0] + y[1] + y[2] - 1.0;
        Ok(())
    }

    fn has_jacobian(&self) -> bool {
        true
    }

    fn jacobian(
        &mut self,
        _t: f64,
        cj: f64,
        y: &[f64],
        _yp: &[f64],
        j: &mut DenseMatMut<'_>,
    ) -> Result<(), CallbackError> {
        // dF/dy + cj dF/dyp; SUNDIALS zeroes the matrix before the call, so only non-zeros.
        let [k1, k2, k3] = self.k;
        j.set(0, 0, k1 + cj);
        j.set(1, 0, -k1);
        j.set(2, 0, 1.0);
        j.set(0, 1, -k2 * y[2]);
        j.set(1, 1, k2 * y[2] + 2.0 * k3 * y[1] + cj);
        j.set(2, 1, 1.0);
        j.set(0, 2, -k2 * y[1]);
        j.set(1, 2, k2 * y[1]);
        j.set(2, 2, 1.0);
        Ok(())
    }

    fn num_roots(&self) -> usize {
        2
    }

    fn roots(
        &mut self,
        _t: f64,
        y: &[f64],
        _yp: &[f64],
        g: &mut [f64],
    ) -> Result<(), CallbackError> {
        g[0] = y[0] - 1.0e-4;
        g[1] = y[2] - 0.01;
        Ok(())
    }
}

/// What one run produced: the state at each output, the root times, the solver's work.
struct Run {
    /// `y` at the 12 outputs, each shape `[3]` in the (y1, y2, y3) order.
    y: Vec<[f64; 3]>,
    /// Times at which roots were found.
    roots: Vec<f64>,
    stats: Stats,
}

/// IDA options `simulate` builds for this model (see `src/sim/run.rs`), with the absolute
/// tolerances in the slot order `order` (`order[k]` is the slot of y_{k+1}).
fn ida_options(order: [usize; 3]) -> IdaOptions {
    let mut atol = vec![0.0; 3];
    for (k, &slot) in order.iter().enumerate() {
        atol[slot] = ATOL[k];
    }
    IdaOptions {
        tol: Tolerances {
            rtol: RTOL,
            atol: Atol::Vector(atol),
        },
        max_num_steps: Some(MAX_STEPS),
        stop_time: Some(T_END),
        // −1: y1 falls through 1e-4; +1: y3 rises through 0.01 (the model's `<` and `>`).
        root_directions: Some(vec![-1, 1]),
        ..IdaOptions::default()
    }
}

/// The minimal output loop: start as `simulate` does, then integrate output to output and note
/// roots (no event here changes the state, so no restart). `order` maps y1..y3 to slots.
fn drive<S: DaeSystem>(sys: S, order: [usize; 3], opts: &IdaOptions) -> Run {
    let mut y0 = [0.0; 3];
    y0[order[0]] = 1.0;
    let yp0 = [0.0; 3];
    let mut ida = Ida::new(sys, 0.0, &y0, &yp0, opts).expect("IDA accepts the Robertson setup");
    // y1 and y2 are differential, y3 algebraic.
    let mut diff = [false; 3];
    diff[order[0]] = true;
    diff[order[1]] = true;
    ida.set_differential(&diff)
        .expect("three flags for three unknowns");
    ida.calc_ic(OUTPUTS[0]).expect("consistent initial values");
    let mut run = Run {
        y: Vec::with_capacity(OUTPUTS.len()),
        roots: Vec::with_capacity(2),
        stats: Stats::default(),
    };
    let mut next = 0;
    while next < OUTPUTS.len() {
        match ida.solve(OUTPUTS[next], Mode::Normal).expect("IDASolve") {
            StepOutcome::Root { t, .. } => run.roots.push(t),
            StepOutcome::Reached { .. } | StepOutcome::StopTime { .. } => {
                let y = ida.y();
                run.y.push([y[order[0]], y[order[1]], y[order[2]]]);
                next += 1;
            }
        }
    }
    run.stats = ida.stats();
    run
}

fn compiled() -> CompiledModel {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/reference/robertson.toml");
    let (_, model) = compile_file(&Loader::new(), &path, None).expect("robertson.toml compiles");
    model
}

/// The settings of `robertson.toml`'s `[simulation]` table, as the CLI would build them.
fn sim_options() -> SimOptions {
    SimOptions {
        t_start: 0.0,
        t_end: T_END,
        rtol: RTOL,
        atol: ATOL[1],
        atol_of: vec![("y1".into(), ATOL[0])],
        solver: SolverChoice::Ida,
        output: OutputTimes::Times(OUTPUTS.to_vec()),
        max_step: None,
        max_steps: MAX_STEPS,
        algebraic_error_test: true,
        ..SimOptions::default()
    }
}

fn adapter<'m>(model: &'m CompiledModel, p: &[f64]) -> DaeAdapter<'m> {
    DaeAdapter {
        model: model.dae(),
        inputs: Inputs {
            p: p.to_vec(),
            modes: vec![false; model.dae().n_crossings()],
            ws: model.dae().workspace(),
        },
    }
}

/// Relative difference, guarded for values near zero by the absolute tolerance `floor`.
fn close(a: f64, b: f64, rel: f64, floor: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(floor)
}

fn print_stats(name: &str, s: &Stats) {
    eprintln!(
        "{name:>16}: steps {} res {} jac {} setups {} nl-iters {} err-fails {} nl-fails {} root-evals {}",
        s.steps,
        s.residual_evals,
        s.jacobian_evals,
        s.linear_setups,
        s.nonlinear_iterations,
        s.error_test_failures,
        s.nonlinear_failures,
        s.root_evals
    );
}

fn bench(c: &mut Criterion) {
    let model = compiled();
    let slot = |name: &str| {
        model
            .slots()
            .get(name)
            .expect("Robertson keeps y1, y2, y3 as unknowns")
            .index()
    };
    let order = [slot("y1"), slot("y2"), slot("y3")];
    let p = model.default_parameters();
    let k = ["k1", "k2", "k3"].map(|n| p[model.param_id(n).expect("rate constant").index()]);
    assert_eq!(k, [0.04, 1e4, 3e7], "the file's rate constants");
    let sim_opts = sim_options();
    let ida_opts = ida_options(order);

    // The three runs must agree before their speed is compared: to 1e-3 relative, well inside
    // what rtol 1e-4 lets two slightly different floating-point evaluations drift apart over
    // 362+ steps, and with a floor of 1e-6 (the absolute tolerance of y2, y3).
    let res = simulate(&model, &p, &sim_opts).expect("simulate");
    let eng = drive(adapter(&model, &p), order, &ida_opts);
    let hand = drive(Robertson { k }, order, &ida_opts);
    let cols = ["y1", "y2", "y3"].map(|n| res.column(n).expect("recorded"));
    let sim_rows: Vec<[f64; 3]> = OUTPUTS
        .iter()
        .map(|&t| {
            let k = res
                .times
                .iter()
                .rposition(|&s| s == t)
                .expect("each output is recorded");
            cols.map(|j| res.rows[k][j])
        })
        .collect();
    for (run, name) in [(&sim_rows, "simulate"), (&eng.y, "adapter")] {
        for (i, (a, b)) in run.iter().zip(&hand.y).enumerate() {
            for v in 0..3 {
                assert!(
                    close(a[v], b[v], 1e-3, ATOL[v].max(1e-6)),
                    "{name} y{} at {}: {} vs handwritten {}",
                    v + 1,
                    OUTPUTS[i],
                    a[v],
                    b[v]
                );
            }
        }
    }
    let sim_roots: Vec<f64> = res.events.iter().map(|e| e.t).collect();
    assert_eq!(hand.roots.len(), 2);
    for roots in [&sim_roots, &eng.roots] {
        assert_eq!(roots.len(), 2);
        for (a, b) in roots.iter().zip(&hand.roots) {
            assert!(close(*a, *b, 1e-3, 0.0), "root at {a} vs {b}");
        }
    }
    print_stats("engine/simulate", &res.stats);
    print_stats("engine/adapter", &eng.stats);
    print_stats("handwritten", &hand.stats);

    let mut g = c.benchmark_group("robertson");
    g.bench_function("engine/simulate", |b| {
        b.iter(|| simulate(black_box(&model), black_box(&p), &sim_opts).expect("simulate"))
    });
    g.bench_function("engine/adapter", |b| {
        b.iter(|| drive(adapter(black_box(&model), black_box(&p)), order, &ida_opts).stats)
    });
    g.bench_function("handwritten", |b| {
        b.iter(|| drive(Robertson { k: black_box(k) }, order, &ida_opts).stats)
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
