//! The hot path never allocates: residual, iteration matrix, roots and outputs of compiled
//! models, called the way the integrator calls them (through the engine's `DaeSystem` and
//! `OdeSystem` adapters), run inside `assert_no_alloc`, which aborts the test process on any heap
//! allocation or deallocation (release builds included: `disable_release` is off). Both
//! backends: the machine code (waited for, so it is what runs) and the interpreter.

use std::path::Path;

use assert_no_alloc::{assert_no_alloc, AllocDisabler};
use fairway::eval::Backend;
use fairway::format::Loader;
use fairway::pipeline::compile_file;
use fairway::sim::adapter::{DaeAdapter, FaultPoint, Inputs, OdeAdapter};
use fairway::sim::CompiledModel;
use fairway_solver::{DaeSystem, DenseMatMut, OdeSystem};

#[global_allocator]
static ALLOCATOR: AllocDisabler = AllocDisabler;

fn compiled(path: &str) -> CompiledModel {
    compile_file(&Loader::new(), Path::new(path), None)
        .expect("compile")
        .1
}

fn exercise_dae(model: &CompiledModel) {
    for backend in BACKENDS {
        exercise_dae_on(model, &model.dae().with_backend(backend), backend);
    }
}

/// Both backends; the native one checked ready before the calls.
const BACKENDS: [Backend; 2] = [Backend::Native, Backend::Interpreter];

fn exercise_dae_on(model: &CompiledModel, dae: &fairway::eval::CompiledDae, backend: Backend) {
    assert_eq!(dae.wait_for_native(), backend);
    let p = model.default_parameters();
    let n = dae.n_y();
    let mut sys = DaeAdapter {
        model: dae,
        inputs: Inputs {
            p,
            modes: vec![false; dae.n_crossings()],
            ws: dae.workspace(),
            fault: FaultPoint::new(n, dae.n_crossings()),
        },
    };
    let y: Vec<f64> = (0..n).map(|i| 0.1 + 0.01 * i as f64).collect();
    let yp = vec![0.05; n];
    let mut res = vec![0.0; n];
    let mut jac = vec![0.0; n * n];
    let mut roots = vec![0.0; dae.n_roots()];
    let mut outs = vec![0.0; dae.n_outputs()];
    assert_no_alloc(|| {
        for k in 0..100 {
            let t = 0.01 * k as f64;
            sys.residual(t, &y, &yp, &mut res).expect("residual");
            let mut m = DenseMatMut::new(&mut jac, n, n);
            sys.jacobian(t, 10.0, &y, &yp, &mut m).expect("jacobian");
            sys.roots(t, &y, &yp, &mut roots).expect("roots");
            let at = fairway::eval::Point {
                t,
                y: &y,
                yp: &yp,
                p: &sys.inputs.p,
                modes: &sys.inputs.modes,
            };
            dae.outputs(&mut sys.inputs.ws, &at, &mut outs);
        }
    });
    assert!(res.iter().all(|v| v.is_finite()));
}

fn exercise_ode(model: &CompiledModel) {
    let ode = model.ode().expect("the model is an ODE");
    for backend in BACKENDS {
        exercise_ode_on(model, &ode.with_backend(backend), backend);
    }
}

fn exercise_ode_on(model: &CompiledModel, ode: &fairway::eval::CompiledOde, backend: Backend) {
    assert_eq!(ode.wait_for_native(), backend);
    let n = ode.n_y();
    let mut sys = OdeAdapter {
        model: ode,
        inputs: Inputs {
            p: model.default_parameters(),
            modes: vec![false; ode.n_crossings()],
            ws: ode.workspace(),
            fault: FaultPoint::new(n, ode.n_crossings()),
        },
    };
    let y: Vec<f64> = (0..n).map(|i| 0.2 + 0.01 * i as f64).collect();
    let mut f = vec![0.0; n];
    let mut jac = vec![0.0; n * n];
    let mut roots = vec![0.0; ode.n_roots()];
    assert_no_alloc(|| {
        for k in 0..100 {
            let t = 0.01 * k as f64;
            sys.rhs(t, &y, &mut f).expect("rhs");
            let mut m = DenseMatMut::new(&mut jac, n, n);
            sys.jacobian(t, &y, &f, &mut m).expect("jacobian");
            sys.roots(t, &y, &mut roots).expect("roots");
        }
    });
    assert!(f.iter().all(|v| v.is_finite()));
}

#[test]
fn dae_callbacks_do_not_allocate() {
    // Robertson (kept as a DAE), the RLC circuit and the bouncing ball (with an event root).
    exercise_dae(&compiled("models/reference/robertson.toml"));
    exercise_dae(&compiled("models/reference/rlc.toml"));
    exercise_dae(&compiled("models/reference/bouncing_ball.toml"));
}

#[test]
fn ode_callbacks_do_not_allocate() {
    exercise_ode(&compiled("models/reference/pendulum.toml"));
    exercise_ode(&compiled("models/reference/rlc.toml"));
}
