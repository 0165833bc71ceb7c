//! The native backend: a system's tapes translated for `fairway_native`, which compiles them to
//! machine code with Cranelift, and the choice between it and the interpreter.
//!
//! The translation is one-to-one (every [`Instr`] has an [`Op`] of the same arithmetic), and
//! every function that is not a single IEEE operation is one of the `extern "C"` shims below,
//! which call exactly what the interpreter calls (`f64::sin`, [`UnaryOp::apply`],
//! [`crate::expr::arena::pow`], ...). So the two backends give the same bits; the only
//! freedom left is the sign and payload of a NaN made from two NaNs, which IEEE-754 leaves to
//! the implementation (see the crate docs of `fairway_native`).

use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::{Arc, OnceLock};
use std::thread;

use fairway_native::{Combine, Library, NativeError, Op, Source, TapeDesc};

use crate::expr::UnaryOp;

use super::tape::{Instr, Tape};

/// Which code evaluates a compiled system.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Backend {
    /// Machine code made with Cranelift when the system is compiled (the default); falls back
    /// to the interpreter where the host has no code generator.
    #[default]
    Native,
    /// The tape interpreter: the reference, and the fallback.
    Interpreter,
}

/// The process-wide default, `Backend::Native` unless [`set_default_backend`] changed it.
static DEFAULT: AtomicU8 = AtomicU8::new(0);

/// The backend `compile` and `compile_with_events` use when none is given: native, unless
/// [`set_default_backend`] said otherwise (the command line's `--backend` does, so that every
/// model a command compiles, the golfer inside `swing` and `drive` included, follows it).
pub fn default_backend() -> Backend {
    match DEFAULT.load(Ordering::Relaxed) {
        0 => Backend::Native,
        _ => Backend::Interpreter,
    }
}

/// Sets the process-wide default backend (see [`default_backend`]).
pub fn set_default_backend(backend: Backend) {
    let v = match backend {
        Backend::Native => 0,
        Backend::Interpreter => 1,
    };
    DEFAULT.store(v, Ordering::Relaxed);
}

/// Whether this host can run the native backend (`Err` says why not; compiling then falls back
/// to the interpreter).
pub fn native_supported() -> Result<(), String> {
    fairway_native::host_supported().map_err(|e| e.to_string())
}

extern "C" fn sin(x: f64) -> f64 {
    x.sin()
}
extern "C" fn cos(x: f64) -> f64 {
    x.cos()
}
extern "C" fn exp(x: f64) -> f64 {
    x.exp()
}
extern "C" fn powi(x: f64, n: i32) -> f64 {
    x.powi(n)
}
extern "C" fn pow(a: f64, b: f64) -> f64 {
    crate::expr::arena::pow(a, b)
}
extern "C" fn atan2(a: f64, b: f64) -> f64 {
    a.atan2(b)
}
// Rust's `min`/`max` (NaN ignored, either zero for ±0), not Cranelift's `fmin`/`fmax` (NaN
// propagated, -0 < +0), which differ on exactly those inputs.
extern "C" fn min(a: f64, b: f64) -> f64 {
    a.min(b)
}
extern "C" fn max(a: f64, b: f64) -> f64 {
    a.max(b)
}

/// One shim per [`UnaryOp`], each calling [`UnaryOp::apply`] as the interpreter's `Call` does.
macro_rules! unary_shims {
    ($($op:ident),* $(,)?) => {
        fn unary_shim(op: UnaryOp) -> fairway_native::Unary {
            #[allow(non_snake_case)]
            mod shims {
                use crate::expr::UnaryOp;
                $(pub extern "C" fn $op(x: f64) -> f64 {
                    UnaryOp::$op.apply(x)
                })*
            }
            match op {
                $(UnaryOp::$op => shims::$op,)*
            }
        }
    };
}
unary_shims!(Neg, Sqrt, Exp, Ln, Sin, Cos, Tan, Asin, Acos, Atan, Sinh, Cosh, Tanh, Abs, Sign);

fn op(ins: Instr) -> Op {
    match ins {
        Instr::Add(a, b) => Op::Add(a, b),
        Instr::Sub(a, b) => Op::Sub(a, b),
        Instr::Mul(a, b) => Op::Mul(a, b),
        Instr::Div(a, b) => Op::Div(a, b),
        Instr::MulAdd(a, b, c) => Op::MulAdd(a, b, c),
        Instr::MulSub(a, b, c) => Op::MulSub(a, b, c),
        Instr::NegMulAdd(a, b, c) => Op::NegMulAdd(a, b, c),
        Instr::AddDiv(a, b, c) => Op::AddDiv(a, b, c),
        Instr::SubDiv(a, b, c) => Op::SubDiv(a, b, c),
        Instr::DivSub(a, b, c) => Op::DivSub(a, b, c),
        Instr::MulDiff(a, b, c) => Op::MulDiff(a, b, c),
        Instr::Neg(a) => Op::Neg(a),
        Instr::Square(a) => Op::Square(a),
        Instr::Cube(a) => Op::Cube(a),
        Instr::PowI(a, n) => Op::CallPowI(powi, a, n),
        Instr::Pow(a, b) => Op::Call2(pow, a, b),
        Instr::Sin(a) => Op::Call1(sin, a),
        Instr::Cos(a) => Op::Call1(cos, a),
        // `f64::sqrt` and `f64::abs` are the IEEE operations, which Cranelift emits inline.
        Instr::Sqrt(a) => Op::Sqrt(a),
        Instr::Exp(a) => Op::Call1(exp, a),
        Instr::Abs(a) => Op::Abs(a),
        Instr::Call(f, a) => Op::Call1(unary_shim(f), a),
        Instr::Atan2(a, b) => Op::Call2(atan2, a, b),
        Instr::Min(a, b) => Op::Call2(min, a, b),
        Instr::Max(a, b) => Op::Call2(max, a, b),
        Instr::Lt(a, b) => Op::Lt(a, b),
        Instr::Le(a, b) => Op::Le(a, b),
        Instr::Select(c, t, o) => Op::Select(c, t, o),
        Instr::SelectMode(k, t, o) => Op::SelectMode(k, t, o),
    }
}

/// A tape in `fairway_native`'s terms (owned, so the descriptions can be borrowed together).
struct Translated {
    inputs: Vec<(u32, Source)>,
    ops: Vec<Op>,
}

fn translate(tape: &Tape) -> Translated {
    let mut inputs = Vec::new();
    let runs = [
        (&tape.load_y, Source::Y as fn(u32) -> Source),
        (&tape.load_yp, Source::Yp),
        (&tape.load_p, Source::P),
    ];
    for (runs, source) in runs {
        for r in runs {
            inputs.extend((0..r.len).map(|i| (r.slot + i, source(r.start + i))));
        }
    }
    inputs.extend(tape.load_t.map(|s| (s, Source::Time)));
    Translated {
        inputs,
        ops: tape.instrs.iter().map(|&i| op(i)).collect(),
    }
}

/// What a system's machine code is made from: its six tapes (function `i` is tape `i`) and the
/// Jacobian's `∂F/∂y + cj·∂F/∂y'` pairs, combined into the pattern's values ([`VALUES`]) or
/// into the dense column-major matrix ([`DENSE`]).
#[derive(Clone, Debug)]
pub(crate) struct NativeInput {
    pub tapes: Vec<Tape>,
    /// `(∂F/∂y slot, ∂F/∂y' slot)` per pattern entry (no second slot for an ODE).
    pub terms: Vec<(u32, Option<u32>)>,
    /// Position of each pattern entry in the dense matrix.
    pub dense: Vec<u32>,
}

/// Combine writing the pattern's values.
pub(crate) const VALUES: usize = 0;
/// Combine writing the dense matrix.
pub(crate) const DENSE: usize = 1;

/// Machine code of a system, made once, by whichever thread gets there first.
#[derive(Debug, Default)]
pub(crate) struct NativeCode {
    cell: OnceLock<Result<Library, String>>,
}

impl NativeCode {
    /// Starts compiling `input` on a background thread. If no thread can be started, the
    /// interpreter runs until [`finish`](Self::finish) is called.
    pub fn start(input: NativeInput) -> Arc<Self> {
        let code = Arc::new(Self::default());
        let background = Arc::clone(&code);
        // A failed spawn drops the input; `finish` makes it again.
        let _ = thread::Builder::new()
            .name("fairway-jit".into())
            .spawn(move || {
                background.finish(|| input);
            });
        code
    }

    /// The machine code, compiled here from `input()` if no thread has begun yet, else waited
    /// for.
    pub fn finish(&self, input: impl FnOnce() -> NativeInput) -> &Result<Library, String> {
        self.cell
            .get_or_init(|| compile(&input()).map_err(|e| e.to_string()))
    }

    /// The machine code, if it is ready (one atomic load: this is on every evaluation's path).
    #[inline]
    pub fn ready(&self) -> Option<&Library> {
        self.cell.get()?.as_ref().ok()
    }

    /// Why compiling failed, once it has.
    pub fn failure(&self) -> Option<&str> {
        self.cell.get()?.as_ref().err().map(String::as_str)
    }
}

/// Compiles `input`.
fn compile(input: &NativeInput) -> Result<Library, NativeError> {
    let translated: Vec<Translated> = input.tapes.iter().map(translate).collect();
    let descs: Vec<TapeDesc<'_>> = input
        .tapes
        .iter()
        .zip(&translated)
        .map(|(t, tr)| TapeDesc {
            consts: &t.consts,
            inputs: &tr.inputs,
            ops: &tr.ops,
            dests: &t.dests,
            results: &t.results,
        })
        .collect();
    let values: Vec<u32> = (0..input.terms.len() as u32).collect();
    let combines = [
        Combine {
            terms: &input.terms,
            positions: &values,
        },
        Combine {
            terms: &input.terms,
            positions: &input.dense,
        },
    ];
    Library::compile_with(&descs, &combines)
}
