//! Machine code for Fairway's evaluation tapes, made with the Cranelift JIT.
//!
//! The root crate (`fairway`) forbids `unsafe`; this crate holds the two unsafe things a JIT
//! needs, behind a safe API: executable memory (owned by a [`Library`], freed when it drops) and
//! calls through the generated function pointers (checked against the lengths each function was
//! compiled to read).
//!
//! The input is backend-neutral: a [`TapeDesc`] is a straight-line program over one register
//! file, `[constants | inputs | temporaries]`, with the instruction set of Fairway's interpreter
//! ([`Op`]). The generated function keeps temporaries in machine registers (Cranelift's register
//! allocator spills what does not fit), reads inputs straight from `y`, `y'` and `p`, and writes
//! only the result slots of the register file, so the caller reads results exactly where the
//! interpreter leaves them.
//!
//! Bit-for-bit agreement with the interpreter is by construction: `+ - * /`, negation, `|x|`
//! and `sqrt` are the IEEE-754 operations (one rounding each, no fused multiply-add: Cranelift
//! fuses nothing it is not asked to), comparisons are ordered like Rust's, and every other
//! function (`sin`, `exp`, `pow`, `min`, `atan2`, ...) is a call to the caller's own
//! `extern "C"` function, which calls the same Rust implementation the interpreter calls.
//! The one freedom left is the sign and payload of a NaN computed from two NaNs, which IEEE-754
//! leaves to the implementation (x86 returns the first operand's) and which therefore follows
//! each compiler's choice of operand order.

mod emit;

use std::fmt;

use std::ops::Range;

use cranelift_codegen::ir::{self, Signature};
use cranelift_codegen::isa::OwnedTargetIsa;
use cranelift_codegen::settings::{self, Configurable};
use cranelift_codegen::Context;
use cranelift_frontend::FunctionBuilderContext;
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{default_libcall_names, FuncId, Module};
use thiserror::Error;

/// Index of a register.
pub type Slot = u32;

/// A function of one argument the generated code calls (`sin`, `exp`, ...).
pub type Unary = extern "C" fn(f64) -> f64;
/// A function of two arguments the generated code calls (`atan2`, `pow`, `min`, ...).
pub type Binary = extern "C" fn(f64, f64) -> f64;
/// `x^n` for an integer `n` (the caller's `powi`).
pub type PowI = extern "C" fn(f64, i32) -> f64;

/// One instruction. Operands are register slots; the destination is the instruction's entry in
/// [`TapeDesc::dests`].
#[derive(Clone, Copy, Debug)]
pub enum Op {
    /// `a + b`
    Add(Slot, Slot),
    /// `a - b`
    Sub(Slot, Slot),
    /// `a * b`
    Mul(Slot, Slot),
    /// `a / b`
    Div(Slot, Slot),
    /// `a * b + c`, two roundings
    MulAdd(Slot, Slot, Slot),
    /// `a * b - c`, two roundings
    MulSub(Slot, Slot, Slot),
    /// `c - a * b`, two roundings
    NegMulAdd(Slot, Slot, Slot),
    /// `a + b / c`
    AddDiv(Slot, Slot, Slot),
    /// `a - b / c`
    SubDiv(Slot, Slot, Slot),
    /// `a / b - c`
    DivSub(Slot, Slot, Slot),
    /// `a * (b - c)`
    MulDiff(Slot, Slot, Slot),
    /// `-a` (flips the sign bit)
    Neg(Slot),
    /// `|a|` (clears the sign bit)
    Abs(Slot),
    /// `sqrt a`, correctly rounded
    Sqrt(Slot),
    /// `a * a`
    Square(Slot),
    /// `(a * a) * a`
    Cube(Slot),
    /// `f(a)`
    Call1(Unary, Slot),
    /// `f(a, b)`
    Call2(Binary, Slot, Slot),
    /// `f(a, n)`
    CallPowI(PowI, Slot, i32),
    /// `1.0` if `a < b` else `0.0` (false when either is NaN)
    Lt(Slot, Slot),
    /// `1.0` if `a <= b` else `0.0` (false when either is NaN)
    Le(Slot, Slot),
    /// `t` if `c != 0.0` (NaN included) else `o`: `Select(c, t, o)`
    Select(Slot, Slot, Slot),
    /// `t` if `modes[k]` else `o`: `SelectMode(k, t, o)`
    SelectMode(u32, Slot, Slot),
}

/// Where an input slot's value comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// `y[index]`
    Y(u32),
    /// `y'[index]`
    Yp(u32),
    /// `p[index]`
    P(u32),
    /// `t`
    Time,
}

/// A straight-line program over one register file (see the crate docs).
#[derive(Clone, Copy, Debug)]
pub struct TapeDesc<'a> {
    /// Slot `i` holds the constant `consts[i]`.
    pub consts: &'a [f64],
    /// `(slot, source)`: the slot holds that input; each slot at most once, none a constant's.
    pub inputs: &'a [(Slot, Source)],
    /// The body, in order.
    pub ops: &'a [Op],
    /// Destination slot of each op, `dests.len() == ops.len()`.
    pub dests: &'a [Slot],
    /// Slots holding the results, written to the register file.
    pub results: &'a [Slot],
}

/// A pass over a register file a tape has filled: `out[positions[k]] = regs[a] + cj * regs[b]`
/// for term `k = (a, Some(b))`, `out[positions[k]] = regs[a]` for `(a, None)`; one multiply and
/// one add, two roundings, as the interpreter's epilogue (the Jacobian's `∂F/∂y + cj·∂F/∂y'`
/// written into the matrix).
#[derive(Clone, Copy, Debug)]
pub struct Combine<'a> {
    /// `(a, b)` per term.
    pub terms: &'a [(Slot, Option<Slot>)],
    /// Where each term goes in `out`, `positions.len() == terms.len()`.
    pub positions: &'a [u32],
}

/// Why a tape could not be compiled.
#[derive(Debug, Error)]
pub enum NativeError {
    /// This host's instruction set is not one Cranelift generates code for.
    #[error("Cranelift does not support this host: {0}")]
    UnsupportedHost(String),
    /// Cranelift rejected a setting or failed while compiling or mapping the code.
    #[error("Cranelift failed: {0}")]
    Cranelift(String),
    /// The description is inconsistent (an operand read before any instruction wrote it, say).
    #[error("invalid tape: {0}")]
    Invalid(String),
}

/// What a compiled function reads.
#[derive(Clone, Copy, Debug)]
pub struct Inputs<'a> {
    /// The unknowns.
    pub y: &'a [f64],
    /// Their derivatives (may be empty if the tape reads none).
    pub yp: &'a [f64],
    /// The parameters.
    pub p: &'a [f64],
    /// Time.
    pub t: f64,
    /// The held modes of the event conditions.
    pub modes: &'a [bool],
}

/// The smallest slice lengths a compiled function may be called with, found by reading its
/// description (so the safety of a call does not depend on the caller's bookkeeping).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Needs {
    regs: usize,
    y: usize,
    yp: usize,
    p: usize,
    modes: usize,
}

/// The generated function: `(regs, y, yp, p, t, modes)`.
type Entry = unsafe extern "C" fn(*mut f64, *const f64, *const f64, *const f64, f64, *const u8);

/// One tape's code: chunks run in order (see [`CHUNK`]).
struct Function {
    entries: Vec<Entry>,
    needs: Needs,
}

/// A compiled [`Combine`]: `(regs, cj, out)`.
type CombineEntry = unsafe extern "C" fn(*const f64, f64, *mut f64);

/// One combine's code, chunked like a tape's, and the lengths it reads and writes.
struct Combiner {
    entries: Vec<CombineEntry>,
    regs: usize,
    out: usize,
}

/// Instructions per generated function. Cranelift's register allocator costs more than linear
/// time in the size of a function; on the golfer's tapes, 100-instruction chunks compiled 2x
/// faster than 1,000-instruction ones and ran as fast (values crossing a chunk boundary go
/// through the register file, which is what a spill would do anyway).
const CHUNK: usize = 100;

/// Machine code for a set of tapes, compiled together into one block of executable memory.
///
/// Immutable once made: `Send + Sync`, callable from any number of threads at once, and no call
/// allocates.
pub struct Library {
    functions: Vec<Function>,
    combiners: Vec<Combiner>,
    /// Owns the executable memory the entries point into; `None` only while dropping.
    module: Option<JITModule>,
}

// SAFETY: after `Library::compile` returns, the module is never used through `&self` (only the
// finalized, read-only machine code is, by calling `entry`), and it is touched again only by
// `Drop`, which has exclusive access. The generated code itself is reentrant: it keeps no state
// between calls and writes only the caller's `regs` slice.
unsafe impl Send for Library {}
// SAFETY: as for `Send`: shared references only call the immutable machine code.
unsafe impl Sync for Library {}

impl fmt::Debug for Library {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Library")
            .field("functions", &self.functions.len())
            .finish_non_exhaustive()
    }
}

impl Drop for Library {
    fn drop(&mut self) {
        if let Some(module) = self.module.take() {
            self.functions.clear();
            self.combiners.clear();
            // SAFETY: the entries pointing into this memory were just dropped, and no call can be
            // running (`drop` has exclusive access to the library).
            unsafe { module.free_memory() };
        }
    }
}

/// The host's code generator, or why there is none.
fn host_isa() -> Result<OwnedTargetIsa, NativeError> {
    let mut flags = settings::builder();
    let set = |f: &mut settings::Builder, k: &str, v: &str| {
        f.set(k, v)
            .map_err(|e| NativeError::Cranelift(format!("{k}={v}: {e}")))
    };
    // Required by cranelift-jit (absolute relocations, long-range calls).
    set(&mut flags, "use_colocated_libcalls", "false")?;
    set(&mut flags, "is_pic", "false")?;
    // The tapes are already optimized (hash-consed, fused, constants folded); on the golfer,
    // Cranelift's optimizing level made the swing no faster (within the noise) and the compile
    // 2.6x slower.
    set(&mut flags, "opt_level", "none")?;
    // The verifier checks Cranelift's own invariants and costs compile time on every model;
    // the tests cover the generated code against the interpreter instead.
    set(&mut flags, "enable_verifier", "false")?;
    let isa = cranelift_native::builder().map_err(|m| NativeError::UnsupportedHost(m.into()))?;
    isa.finish(settings::Flags::new(flags))
        .map_err(|e| NativeError::Cranelift(e.to_string()))
}

/// Defines one function of signature `sig` per [`CHUNK`] of `n` items (one function if `n` is
/// 0), the body of each written by `body(module, range, func, fctx)`.
fn define_chunks(
    module: &mut JITModule,
    ctx: &mut Context,
    fctx: &mut FunctionBuilderContext,
    n: usize,
    sig: &Signature,
    mut body: impl FnMut(
        &JITModule,
        Range<usize>,
        &mut ir::Function,
        &mut FunctionBuilderContext,
    ) -> Result<(), NativeError>,
) -> Result<Vec<FuncId>, NativeError> {
    let mut ids = Vec::new();
    for start in (0..n.max(1)).step_by(CHUNK) {
        ctx.func.signature = sig.clone();
        body(module, start..(start + CHUNK).min(n), &mut ctx.func, fctx)?;
        let id = module
            .declare_anonymous_function(&ctx.func.signature)
            .map_err(|e| NativeError::Cranelift(e.to_string()))?;
        module
            .define_function(id, ctx)
            .map_err(|e| NativeError::Cranelift(format!("{e:?}")))?;
        module.clear_context(ctx);
        ids.push(id);
    }
    Ok(ids)
}

/// Whether machine code can be made on this host (`Err` says why not).
pub fn host_supported() -> Result<(), NativeError> {
    host_isa().map(drop)
}

impl Library {
    /// Compiles each of `tapes` to one function (function `i` is tape `i`).
    ///
    /// # Errors
    /// [`NativeError::UnsupportedHost`] on a host Cranelift cannot generate code for;
    /// [`NativeError::Invalid`] for an inconsistent description; [`NativeError::Cranelift`] if
    /// code generation or mapping the memory fails.
    pub fn compile(tapes: &[TapeDesc<'_>]) -> Result<Self, NativeError> {
        Self::compile_with(tapes, &[])
    }

    /// [`compile`](Self::compile), plus one function per combine (run by
    /// [`combine`](Self::combine), combine `j` is `combines[j]`).
    ///
    /// # Errors
    /// As [`compile`](Self::compile).
    pub fn compile_with(
        tapes: &[TapeDesc<'_>],
        combines: &[Combine<'_>],
    ) -> Result<Self, NativeError> {
        let isa = host_isa()?;
        let mut module = JITModule::new(JITBuilder::with_isa(isa, default_libcall_names()));
        let mut ctx = module.make_context();
        let mut fctx = cranelift_frontend::FunctionBuilderContext::new();
        let mut tape_ids = Vec::with_capacity(tapes.len());
        for tape in tapes {
            let needs = emit::needs(tape)?;
            let plan = emit::Plan::new(tape)?;
            let sig = emit::signature(&module);
            let chunks = define_chunks(&mut module, &mut ctx, &mut fctx, tape.ops.len(), &sig, {
                |m, range, func, fctx| emit::body(m, tape, &plan, range, func, fctx)
            })?;
            tape_ids.push((chunks, needs));
        }
        let mut combine_ids = Vec::with_capacity(combines.len());
        for c in combines {
            let (regs, out) = emit::combine_needs(c)?;
            let sig = emit::combine_signature(&module);
            let chunks = define_chunks(&mut module, &mut ctx, &mut fctx, c.terms.len(), &sig, {
                |_, range, func, fctx| emit::combine_body(c, range, func, fctx)
            })?;
            combine_ids.push((chunks, regs, out));
        }
        module
            .finalize_definitions()
            .map_err(|e| NativeError::Cranelift(e.to_string()))?;
        let address = |id| module.get_finalized_function(id);
        let functions = tape_ids
            .into_iter()
            .map(|(chunks, needs)| Function {
                // SAFETY: each address is the finalized code of a function whose Cranelift
                // signature (`emit::signature`) is `Entry`'s in the host's default calling
                // convention, the C convention `extern "C"` means here.
                entries: chunks
                    .into_iter()
                    .map(|id| unsafe { std::mem::transmute::<*const u8, Entry>(address(id)) })
                    .collect(),
                needs,
            })
            .collect();
        let combiners = combine_ids
            .into_iter()
            .map(|(chunks, regs, out)| Combiner {
                // SAFETY: as above, with `emit::combine_signature`, which is `CombineEntry`'s.
                entries: chunks
                    .into_iter()
                    .map(|id| unsafe {
                        std::mem::transmute::<*const u8, CombineEntry>(address(id))
                    })
                    .collect(),
                regs,
                out,
            })
            .collect();
        Ok(Self {
            functions,
            combiners,
            module: Some(module),
        })
    }

    /// Number of compiled functions.
    pub fn len(&self) -> usize {
        self.functions.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.functions.is_empty()
    }

    /// Runs function `i`: reads `inputs` and writes the result slots of `regs` (the other slots
    /// are left as they were).
    ///
    /// # Panics
    /// If `i` is out of range, or a slice is shorter than what function `i` reads or writes.
    #[inline]
    pub fn run(&self, i: usize, regs: &mut [f64], inputs: &Inputs<'_>) {
        let Inputs { y, yp, p, t, modes } = *inputs;
        let f = &self.functions[i];
        let n = f.needs;
        assert!(
            regs.len() >= n.regs
                && y.len() >= n.y
                && yp.len() >= n.yp
                && p.len() >= n.p
                && modes.len() >= n.modes,
            "native tape {i} called with slices shorter than it reads or writes: {n:?}"
        );
        // SAFETY: the code only reads `y[..n.y]`, `yp[..n.yp]`, `p[..n.p]`, `modes[..n.modes]`
        // (one byte per `bool`, 0 or 1) and writes `regs[..n.regs]` (`emit::needs` computed
        // these bounds from the same description `emit::body` generated the code from), all
        // checked just above; it keeps no pointer after returning. The memory it lives in is
        // owned by `self`, so it is still mapped.
        for entry in &f.entries {
            unsafe {
                entry(
                    regs.as_mut_ptr(),
                    y.as_ptr(),
                    yp.as_ptr(),
                    p.as_ptr(),
                    t,
                    modes.as_ptr().cast::<u8>(),
                )
            }
        }
    }
}

impl Library {
    /// Runs combine `j` on `regs` (filled by a tape) with `cj`, writing its positions of `out`
    /// (the others are left as they were).
    ///
    /// # Panics
    /// If `j` is out of range, or a slice is shorter than what combine `j` reads or writes.
    #[inline]
    pub fn combine(&self, j: usize, regs: &[f64], cj: f64, out: &mut [f64]) {
        let c = &self.combiners[j];
        assert!(
            regs.len() >= c.regs && out.len() >= c.out,
            "native combine {j} called with slices shorter than it reads ({}) or writes ({})",
            c.regs,
            c.out
        );
        for entry in &c.entries {
            // SAFETY: the code reads only `regs[..c.regs]` and writes only `out[..c.out]`
            // (`emit::combine_needs` computed both from the description the code was made
            // from), checked above; the memory it lives in is owned by `self`.
            unsafe { entry(regs.as_ptr(), cj, out.as_mut_ptr()) }
        }
    }
}

#[cfg(test)]
mod tests;
