//! The native backend against the interpreter, to the last bit: every model in `models/` and
//! `tests/models/` that compiles (and the golfer with both clubs), on the residual, the
//! Jacobian, the roots, the outputs, the event conditions and the event values at several points,
//! in both forms (DAE and, where there is one, ODE); and generated expressions (proptest).
//!
//! "The last bit" with one exception, made explicit by [`bits`]: every NaN counts as the same
//! value, because IEEE-754 leaves the sign and payload of a NaN computed from two NaNs to the
//! implementation (x86 returns the first operand's), and which operand is first is each
//! compiler's register choice. A NaN against a number is still a mismatch.

use std::path::{Path, PathBuf};

use fairway::eval::{Backend, Compiled, CompiledDae, CompiledOde, DaeSpec, Point, Workspace};
use fairway::expr::{BinaryOp, CmpOp, ExprArena, ExprId, IfKind, Symbol, UnaryOp};
use fairway::format::Loader;
use fairway::golf::swing::SwingModel;
use fairway::pipeline::{builtin_loader, compile_file};
use fairway::sim::CompiledModel;
use proptest::prelude::*;

/// The bits of `x`, every NaN made the same (see the module docs).
fn bits(x: f64) -> u64 {
    if x.is_nan() {
        f64::NAN.to_bits()
    } else {
        x.to_bits()
    }
}

fn same(what: &str, native: &[f64], interp: &[f64]) {
    assert_eq!(native.len(), interp.len(), "{what}: lengths");
    for (k, (a, b)) in native.iter().zip(interp).enumerate() {
        assert_eq!(
            bits(*a),
            bits(*b),
            "{what}[{k}]: native {a:e}, interpreter {b:e}"
        );
    }
}

/// The same compiled system under both backends, the native one ready.
fn pair<K>(c: &Compiled<K>) -> (Compiled<K>, Compiled<K>) {
    let native = c.with_backend(Backend::Native);
    assert_eq!(
        native.wait_for_native(),
        Backend::Native,
        "native code could not be made: {:?}",
        native.native_fallback()
    );
    (native, c.with_backend(Backend::Interpreter))
}

/// The `k`-th point of the golden-ratio sequence in `[0, 1)`: spread out, and deterministic, so a
/// failure reproduces.
fn unit(k: usize) -> f64 {
    (k as f64 * 0.618_033_988_749_895).fract()
}

/// One evaluation point, owned.
struct At {
    t: f64,
    y: Vec<f64>,
    yp: Vec<f64>,
    p: Vec<f64>,
    modes: Vec<bool>,
}

impl At {
    fn point(&self) -> Point<'_> {
        Point {
            t: self.t,
            y: &self.y,
            yp: &self.yp,
            p: &self.p,
            modes: &self.modes,
        }
    }
}

/// Points near the model's start: the start values perturbed by up to 10 % (plus an absolute
/// 0.01, so zeros move too), rates of order one, a few times, and modes both as the conditions
/// say there and at random.
fn points(model: &CompiledModel, n_crossings: usize, n_y: usize) -> Vec<At> {
    let p = model.evaluator_parameters(&model.default_parameters());
    let mut start = model.start_values(&model.default_parameters());
    start.resize(n_y, 0.0);
    let mut k = 0;
    let mut next = || {
        k += 1;
        unit(k)
    };
    (0..4)
        .map(|k| {
            let y = start
                .iter()
                .map(|&v| v * (1.0 + 0.2 * (next() - 0.5)) + 0.02 * (next() - 0.5))
                .collect();
            let yp = (0..n_y).map(|_| 2.0 * next() - 1.0).collect();
            let modes = (0..n_crossings).map(|_| next() < 0.5).collect();
            At {
                t: 0.37 * k as f64,
                y,
                yp,
                p: p.clone(),
                modes,
            }
        })
        .collect()
}

/// What both forms share: roots, outputs, conditions, event values; returns the modes the
/// conditions give at `at` so the caller can evaluate with them too.
fn shared<K>(
    what: &str,
    (n, i): (&Compiled<K>, &Compiled<K>),
    (wn, wi): (&mut Workspace, &mut Workspace),
    at: &Point,
) -> Vec<bool> {
    let mut a = vec![0.0; n.n_roots()];
    let mut b = a.clone();
    n.roots(wn, at, &mut a);
    i.roots(wi, at, &mut b);
    same(&format!("{what} roots"), &a, &b);
    let mut a = vec![0.0; n.n_outputs()];
    let mut b = a.clone();
    n.outputs(wn, at, &mut a);
    i.outputs(wi, at, &mut b);
    same(&format!("{what} outputs"), &a, &b);
    let mut a = vec![0.0; n.n_event_values()];
    let mut b = a.clone();
    n.event_values(wn, at, &mut a);
    i.event_values(wi, at, &mut b);
    same(&format!("{what} event values"), &a, &b);
    let mut ca = vec![false; n.n_crossings()];
    let mut cb = ca.clone();
    n.conditions(wn, at, &mut ca);
    i.conditions(wi, at, &mut cb);
    assert_eq!(ca, cb, "{what} conditions");
    ca
}

/// Compares everything at `at`, then again with the modes the conditions hold there. `main`
/// evaluates the form's own functions (residual or right-hand side, Jacobian), named.
fn compare<K>(
    what: &str,
    c: &Compiled<K>,
    at: &mut At,
    main: impl Fn(&Compiled<K>, &mut Workspace, &Point) -> Vec<(String, Vec<f64>)>,
) {
    let (n, i) = pair(c);
    let (mut wn, mut wi) = (n.workspace(), i.workspace());
    for round in 0..2 {
        let held = shared(what, (&n, &i), (&mut wn, &mut wi), &at.point());
        let pt = at.point();
        for ((name, a), (_, b)) in main(&n, &mut wn, &pt).iter().zip(main(&i, &mut wi, &pt)) {
            same(&format!("{what} {name}"), a, &b);
        }
        if round == 0 {
            at.modes = held;
        }
    }
}

fn compare_dae(what: &str, dae: &CompiledDae, at: &mut At) {
    compare(what, dae, at, |c, ws, pt| {
        let mut r = vec![0.0; c.n_y()];
        c.residual(ws, pt, &mut r);
        let mut out = vec![("residual".to_string(), r)];
        for cj in [0.0, 1.0, 37.5] {
            let mut v = vec![0.0; c.jacobian_pattern().len()];
            c.jacobian(ws, pt, cj, &mut v);
            out.push((format!("jacobian (cj = {cj})"), v));
        }
        out
    });
}

fn compare_ode(what: &str, ode: &CompiledOde, at: &mut At) {
    compare(what, ode, at, |c, ws, pt| {
        let mut f = vec![0.0; c.n_y()];
        c.rhs(ws, pt, &mut f);
        let mut v = vec![0.0; c.jacobian_pattern().len()];
        c.jacobian(ws, pt, &mut v);
        vec![("rhs".to_string(), f), ("jacobian".to_string(), v)]
    });
}

fn compare_model(what: &str, model: &CompiledModel) {
    let dae = model.dae();
    for mut at in points(model, dae.n_crossings(), dae.n_y()) {
        compare_dae(&format!("{what} (DAE)"), dae, &mut at);
    }
    if let Some(ode) = model.ode() {
        for mut at in points(model, ode.n_crossings(), ode.n_y()) {
            compare_ode(&format!("{what} (ODE)"), ode, &mut at);
        }
    }
}

fn toml_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<PathBuf> = entries.flatten().map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            toml_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "toml") {
            out.push(p);
        }
    }
}

/// Every root each file offers: its `model`, or else each of its components (a library file).
fn compiled_models(loader: &Loader, path: &Path) -> Vec<(String, CompiledModel)> {
    let Ok(file) = loader.load(path) else {
        return Vec::new(); // not a model file (a swing file, a deliberately broken model)
    };
    let roots: Vec<Option<String>> = match &file.root {
        Some(_) => vec![None],
        None => file.library.components.keys().cloned().map(Some).collect(),
    };
    roots
        .into_iter()
        .filter_map(|root| {
            let (_, m) = compile_file(loader, path, root.as_deref()).ok()?;
            let name = format!(
                "{}{}",
                path.display(),
                root.map(|r| format!(":{r}")).unwrap_or_default()
            );
            Some((name, m))
        })
        .collect()
}

#[test]
fn every_model_gives_the_same_bits_on_both_backends() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    toml_files(&root.join("models"), &mut files);
    toml_files(&root.join("tests/models"), &mut files);
    let loader = builtin_loader();
    let mut compared = 0;
    for path in &files {
        for (name, model) in compiled_models(&loader, path) {
            compare_model(&name, &model);
            compared += 1;
        }
    }
    for (name, swing) in [
        ("golfer, rigid club", SwingModel::builtin()),
        ("golfer, flexible club", SwingModel::builtin_flexible()),
    ] {
        compare_model(name, swing.expect("the golfer compiles").compiled());
        compared += 1;
    }
    eprintln!("{compared} models compared on both backends");
    // models/reference alone has 21 files; fewer compared means files stopped compiling here.
    assert!(compared >= 40, "only {compared} models compared");
}

// ---- generated expressions ----

/// A generated expression: leaves are inputs and constants, nodes every operation the
/// compiler has an instruction for (the shapes that fuse into superinstructions included:
/// products and quotients under sums, differences under products) and both kinds of `if`.
#[derive(Clone, Debug)]
enum Gen {
    Sym(Symbol),
    Const(f64),
    Unary(UnaryOp, Box<Gen>),
    Binary(BinaryOp, Box<Gen>, Box<Gen>),
    If(IfKind, CmpOp, Box<[Gen; 4]>),
}

fn leaf() -> impl Strategy<Value = Gen> {
    prop_oneof![
        (0u32..3).prop_map(|i| Gen::Sym(Symbol::Var(i))),
        (0u32..3).prop_map(|i| Gen::Sym(Symbol::Der(i))),
        (0u32..2).prop_map(|i| Gen::Sym(Symbol::Param(i))),
        Just(Gen::Sym(Symbol::Time)),
        prop_oneof![
            Just(0.0),
            Just(-0.0),
            Just(1.0),
            Just(2.0),
            Just(3.0),
            Just(-4.0),
            Just(0.5),
            -10.0..10.0f64
        ]
        .prop_map(Gen::Const),
    ]
}

fn unary_op() -> impl Strategy<Value = UnaryOp> {
    use UnaryOp::*;
    prop::sample::select(vec![
        Neg, Sqrt, Exp, Ln, Sin, Cos, Tan, Asin, Acos, Atan, Sinh, Cosh, Tanh, Abs, Sign,
    ])
}

fn binary_op() -> impl Strategy<Value = BinaryOp> {
    use BinaryOp::*;
    prop::sample::select(vec![
        Add, Sub, Mul, Div, Pow, Atan2, Min, Max, Add, Sub, Mul,
    ])
}

fn expr() -> impl Strategy<Value = Gen> {
    leaf().prop_recursive(5, 48, 4, |inner| {
        prop_oneof![
            (unary_op(), inner.clone()).prop_map(|(o, a)| Gen::Unary(o, Box::new(a))),
            (binary_op(), inner.clone(), inner.clone()).prop_map(|(o, a, b)| Gen::Binary(
                o,
                Box::new(a),
                Box::new(b)
            )),
            (
                prop::sample::select(vec![IfKind::Event, IfKind::NoEvent]),
                prop::sample::select(vec![CmpOp::Lt, CmpOp::Le, CmpOp::Gt, CmpOp::Ge]),
                [inner.clone(), inner.clone(), inner.clone(), inner],
            )
                .prop_map(|(k, c, parts)| Gen::If(k, c, Box::new(parts))),
        ]
    })
}

fn build(a: &mut ExprArena, g: &Gen) -> ExprId {
    match g {
        Gen::Sym(s) => a.symbol(*s),
        Gen::Const(c) => a.constant(*c),
        Gen::Unary(o, x) => {
            let x = build(a, x);
            a.unary(*o, x)
        }
        Gen::Binary(o, x, y) => {
            let (x, y) = (build(a, x), build(a, y));
            a.binary(*o, x, y)
        }
        Gen::If(kind, cmp, parts) => {
            let [l, r, t, o] = &**parts;
            let (l, r, t, o) = (build(a, l), build(a, r), build(a, t), build(a, o));
            a.if_then_else(*kind, *cmp, l, r, t, o)
        }
    }
}

fn input() -> impl Strategy<Value = f64> {
    prop_oneof![
        -3.0..3.0f64,
        Just(0.0),
        Just(-0.0),
        Just(1.0),
        Just(f64::INFINITY),
        Just(f64::NAN),
        Just(1e-300),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    /// Three residuals, two roots and two outputs made of generated expressions, at generated
    /// points (infinities, NaN and signed zeros among them): both backends, same bits.
    #[test]
    fn generated_expressions_give_the_same_bits(
        gens in prop::collection::vec(expr(), 7),
        y in prop::collection::vec(input(), 3),
        yp in prop::collection::vec(input(), 3),
        p in prop::collection::vec(input(), 2),
        t in input(),
        mode_bits in any::<u64>(),
    ) {
        let mut a = ExprArena::new();
        let ids: Vec<ExprId> = gens.iter().map(|g| build(&mut a, g)).collect();
        let spec = DaeSpec {
            n_y: 3,
            n_p: 2,
            residuals: ids[..3].to_vec(),
            roots: ids[3..5].to_vec(),
            outputs: ids[5..].to_vec(),
        };
        let dae = CompiledDae::compile_with_backend(&mut a, &spec, &ids[5..], Backend::Interpreter)
            .expect("generated system compiles");
        let modes = (0..dae.n_crossings()).map(|k| mode_bits >> (k % 64) & 1 == 1).collect();
        let mut at = At { t, y, yp, p, modes };
        compare_dae("generated", &dae, &mut at);
    }
}
