//! A [`TapeDesc`] → Cranelift IR: one basic block, one SSA value per instruction.
//!
//! Constants become immediates, inputs are loaded from their array where they are read (a load
//! costs what a spill reload costs, and keeps no value alive across the body), temporaries live
//! in SSA values, and a result is stored to its register slot by the last instruction writing
//! that slot, so no value must survive to the end of the function.

use cranelift_codegen::ir::condcodes::FloatCC;
use cranelift_codegen::ir::{types, AbiParam, Function, InstBuilder, MemFlags, Signature, Value};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::JITModule;
use cranelift_module::Module;

use std::ops::Range;

use crate::{Combine, NativeError, Needs, Op, Slot, Source, TapeDesc};

/// What a slot holds before the body runs.
#[derive(Clone, Copy)]
enum Kind {
    Temp,
    Const(f64),
    Input(Source),
}

fn kinds(tape: &TapeDesc<'_>, n_slots: usize) -> Result<Vec<Kind>, NativeError> {
    let mut kinds = vec![Kind::Temp; n_slots];
    for (k, &c) in kinds.iter_mut().zip(tape.consts) {
        *k = Kind::Const(c);
    }
    for &(s, src) in tape.inputs {
        let k = &mut kinds[s as usize];
        if !matches!(k, Kind::Temp) {
            return Err(NativeError::Invalid(format!(
                "input slot {s} is also a constant's or another input's"
            )));
        }
        *k = Kind::Input(src);
    }
    Ok(kinds)
}

/// The register operands of `op`.
fn operands(op: &Op) -> impl Iterator<Item = Slot> {
    use Op::*;
    let v: [Option<Slot>; 3] = match *op {
        Add(a, b) | Sub(a, b) | Mul(a, b) | Div(a, b) | Call2(_, a, b) | Lt(a, b) | Le(a, b) => {
            [Some(a), Some(b), None]
        }
        MulAdd(a, b, c)
        | MulSub(a, b, c)
        | NegMulAdd(a, b, c)
        | AddDiv(a, b, c)
        | SubDiv(a, b, c)
        | DivSub(a, b, c)
        | MulDiff(a, b, c)
        | Select(a, b, c) => [Some(a), Some(b), Some(c)],
        Neg(a) | Abs(a) | Sqrt(a) | Square(a) | Cube(a) | Call1(_, a) | CallPowI(_, a, _) => {
            [Some(a), None, None]
        }
        SelectMode(_, t, o) => [Some(t), Some(o), None],
    };
    v.into_iter().flatten()
}

/// Number of slots the description names (largest slot plus one).
fn n_slots(tape: &TapeDesc<'_>) -> usize {
    let mut n = tape.consts.len();
    let mut see = |s: Slot| n = n.max(s as usize + 1);
    tape.inputs.iter().for_each(|&(s, _)| see(s));
    tape.dests.iter().for_each(|&s| see(s));
    tape.results.iter().for_each(|&s| see(s));
    tape.ops.iter().flat_map(operands).for_each(see);
    n
}

/// Checks the description and returns the slice lengths its function reads and writes.
pub(crate) fn needs(tape: &TapeDesc<'_>) -> Result<Needs, NativeError> {
    if tape.dests.len() != tape.ops.len() {
        return Err(NativeError::Invalid(format!(
            "{} destinations for {} instructions",
            tape.dests.len(),
            tape.ops.len()
        )));
    }
    let n = n_slots(tape);
    let kinds = kinds(tape, n)?;
    let mut written = vec![false; n];
    let mut needs = Needs::default();
    for (op, &d) in tape.ops.iter().zip(tape.dests) {
        for s in operands(op) {
            if matches!(kinds[s as usize], Kind::Temp) && !written[s as usize] {
                return Err(NativeError::Invalid(format!(
                    "slot {s} read before written"
                )));
            }
        }
        if !matches!(kinds[d as usize], Kind::Temp) {
            return Err(NativeError::Invalid(format!(
                "instruction writes constant or input slot {d}"
            )));
        }
        written[d as usize] = true;
        if let Op::SelectMode(k, _, _) = *op {
            needs.modes = needs.modes.max(k as usize + 1);
        }
    }
    for &r in tape.results {
        if matches!(kinds[r as usize], Kind::Temp) && !written[r as usize] {
            return Err(NativeError::Invalid(format!(
                "result slot {r} never written"
            )));
        }
        needs.regs = needs.regs.max(r as usize + 1);
    }
    for &(_, src) in tape.inputs {
        match src {
            Source::Y(i) => needs.y = needs.y.max(i as usize + 1),
            Source::Yp(i) => needs.yp = needs.yp.max(i as usize + 1),
            Source::P(i) => needs.p = needs.p.max(i as usize + 1),
            Source::Time => {}
        }
    }
    Ok(needs)
}

/// `(regs, y, yp, p, t, modes)`, nothing returned, in the host's default calling convention.
pub(crate) fn signature(module: &JITModule) -> Signature {
    let ptr = module.target_config().pointer_type();
    let mut sig = module.make_signature();
    for ty in [ptr, ptr, ptr, ptr, types::F64, ptr] {
        sig.params.push(AbiParam::new(ty));
    }
    sig
}

/// Starts the function's one block and returns its parameters.
fn entry_block(b: &mut FunctionBuilder<'_>) -> Vec<Value> {
    let block = b.create_block();
    b.append_block_params_for_function_params(block);
    b.switch_to_block(block);
    b.seal_block(block);
    b.block_params(block).to_vec()
}

/// Byte offset of element `i` of an `f64` array.
fn offset(i: usize) -> Result<i32, NativeError> {
    i.checked_mul(8)
        .and_then(|b| i32::try_from(b).ok())
        .ok_or_else(|| NativeError::Invalid(format!("index {i} too large for an offset")))
}

/// What every chunk of one tape needs to know about the whole tape.
pub(crate) struct Plan {
    kinds: Vec<Kind>,
    is_result: Vec<bool>,
    /// The last instruction writing each slot: the one whose value a result slot keeps.
    last_writer: Vec<usize>,
    /// The last instruction reading the value of each instruction (its own index if none).
    last_read: Vec<usize>,
}

impl Plan {
    pub(crate) fn new(tape: &TapeDesc<'_>) -> Result<Self, NativeError> {
        let n = n_slots(tape);
        let kinds = kinds(tape, n)?;
        let mut is_result = vec![false; n];
        for &r in tape.results {
            is_result[r as usize] = true;
        }
        let mut last_writer = vec![usize::MAX; n];
        let mut last_read: Vec<usize> = (0..tape.ops.len()).collect();
        for (k, (op, &d)) in tape.ops.iter().zip(tape.dests).enumerate() {
            for s in operands(op) {
                if let Some(w) = last_writer
                    .get(s as usize)
                    .copied()
                    .filter(|&w| w != usize::MAX)
                {
                    last_read[w] = k;
                }
            }
            last_writer[d as usize] = k;
        }
        Ok(Self {
            kinds,
            is_result,
            last_writer,
            last_read,
        })
    }
}

/// Writes instructions `range` of `tape` into `func` (whose signature is already
/// [`signature`]). A value read by a later chunk, and a result, is stored to its register
/// slot; a value of an earlier chunk is loaded from its slot (the slots were allocated by
/// liveness, so a slot keeps its value until its last reader has run). The first chunk also
/// stores the results that are constants or inputs.
pub(crate) fn body(
    module: &JITModule,
    tape: &TapeDesc<'_>,
    plan: &Plan,
    range: Range<usize>,
    func: &mut Function,
    fctx: &mut FunctionBuilderContext,
) -> Result<(), NativeError> {
    let ptr_ty = module.target_config().pointer_type();
    let call_conv = module.isa().default_call_conv();
    let Plan {
        kinds,
        is_result,
        last_writer,
        last_read,
    } = plan;
    let n = kinds.len();
    let first = range.start == 0;
    let end = range.end;

    let mut b = FunctionBuilder::new(func, fctx);
    let params = entry_block(&mut b);
    let (regs, y, yp, p, t, modes) = (
        params[0], params[1], params[2], params[3], params[4], params[5],
    );
    let input_flags = MemFlags::trusted().with_readonly();
    let regs_flags = MemFlags::trusted();

    let sig_of = |args: &[types::Type]| {
        let mut s = Signature::new(call_conv);
        s.params.extend(args.iter().map(|&t| AbiParam::new(t)));
        s.returns.push(AbiParam::new(types::F64));
        s
    };
    let sig1 = b.import_signature(sig_of(&[types::F64]));
    let sig2 = b.import_signature(sig_of(&[types::F64, types::F64]));
    let sig_powi = b.import_signature(sig_of(&[types::F64, types::I32]));

    let inputs = Inputs {
        kinds,
        regs,
        y,
        yp,
        p,
        t,
        flags: input_flags,
    };
    let mut temps: Vec<Option<Value>> = vec![None; n];

    // Results that are constants or inputs are stored first.
    for (s, &r) in is_result.iter().enumerate() {
        if first && r && !matches!(kinds[s], Kind::Temp) {
            let v = inputs.read(&mut b, &mut temps, s as Slot)?;
            b.ins().store(regs_flags, v, regs, offset(s)?);
        }
    }

    for k in range {
        let (op, d) = (&tape.ops[k], tape.dests[k]);
        macro_rules! r {
            ($s:expr) => {
                inputs.read(&mut b, &mut temps, $s)
            };
        }
        let v = match *op {
            Op::Add(a0, a1) => {
                let (x, y) = (r!(a0)?, r!(a1)?);
                b.ins().fadd(x, y)
            }
            Op::Sub(a0, a1) => {
                let (x, y) = (r!(a0)?, r!(a1)?);
                b.ins().fsub(x, y)
            }
            Op::Mul(a0, a1) => {
                let (x, y) = (r!(a0)?, r!(a1)?);
                b.ins().fmul(x, y)
            }
            Op::Div(a0, a1) => {
                let (x, y) = (r!(a0)?, r!(a1)?);
                b.ins().fdiv(x, y)
            }
            Op::MulAdd(a0, a1, a2) => {
                let (x, y, z) = (r!(a0)?, r!(a1)?, r!(a2)?);
                let m = b.ins().fmul(x, y);
                b.ins().fadd(m, z)
            }
            Op::MulSub(a0, a1, a2) => {
                let (x, y, z) = (r!(a0)?, r!(a1)?, r!(a2)?);
                let m = b.ins().fmul(x, y);
                b.ins().fsub(m, z)
            }
            Op::NegMulAdd(a0, a1, a2) => {
                let (x, y, z) = (r!(a0)?, r!(a1)?, r!(a2)?);
                let m = b.ins().fmul(x, y);
                b.ins().fsub(z, m)
            }
            Op::AddDiv(a0, a1, a2) => {
                let (x, y, z) = (r!(a0)?, r!(a1)?, r!(a2)?);
                let q = b.ins().fdiv(y, z);
                b.ins().fadd(x, q)
            }
            Op::SubDiv(a0, a1, a2) => {
                let (x, y, z) = (r!(a0)?, r!(a1)?, r!(a2)?);
                let q = b.ins().fdiv(y, z);
                b.ins().fsub(x, q)
            }
            Op::DivSub(a0, a1, a2) => {
                let (x, y, z) = (r!(a0)?, r!(a1)?, r!(a2)?);
                let q = b.ins().fdiv(x, y);
                b.ins().fsub(q, z)
            }
            Op::MulDiff(a0, a1, a2) => {
                let (x, y, z) = (r!(a0)?, r!(a1)?, r!(a2)?);
                let dlt = b.ins().fsub(y, z);
                b.ins().fmul(x, dlt)
            }
            Op::Neg(a0) => {
                let x = r!(a0)?;
                b.ins().fneg(x)
            }
            Op::Abs(a0) => {
                let x = r!(a0)?;
                b.ins().fabs(x)
            }
            Op::Sqrt(a0) => {
                let x = r!(a0)?;
                b.ins().sqrt(x)
            }
            Op::Square(a0) => {
                let x = r!(a0)?;
                b.ins().fmul(x, x)
            }
            Op::Cube(a0) => {
                let x = r!(a0)?;
                let sq = b.ins().fmul(x, x);
                b.ins().fmul(sq, x)
            }
            Op::Call1(f, a0) => {
                let x = r!(a0)?;
                let callee = b.ins().iconst(ptr_ty, f as usize as i64);
                let call = b.ins().call_indirect(sig1, callee, &[x]);
                b.inst_results(call)[0]
            }
            Op::Call2(f, a0, a1) => {
                let (x, y) = (r!(a0)?, r!(a1)?);
                let callee = b.ins().iconst(ptr_ty, f as usize as i64);
                let call = b.ins().call_indirect(sig2, callee, &[x, y]);
                b.inst_results(call)[0]
            }
            Op::CallPowI(f, a0, e) => {
                let x = r!(a0)?;
                let e = b.ins().iconst(types::I32, i64::from(e));
                let callee = b.ins().iconst(ptr_ty, f as usize as i64);
                let call = b.ins().call_indirect(sig_powi, callee, &[x, e]);
                b.inst_results(call)[0]
            }
            Op::Lt(a0, a1) | Op::Le(a0, a1) => {
                let cc = if matches!(op, Op::Lt(..)) {
                    FloatCC::LessThan
                } else {
                    FloatCC::LessThanOrEqual
                };
                let (x, y) = (r!(a0)?, r!(a1)?);
                let c = b.ins().fcmp(cc, x, y);
                let one = b.ins().f64const(1.0);
                let zero = b.ins().f64const(0.0);
                b.ins().select(c, one, zero)
            }
            Op::Select(a0, a1, a2) => {
                let (c, x, y) = (r!(a0)?, r!(a1)?, r!(a2)?);
                let zero = b.ins().f64const(0.0);
                // `NotEqual` is "unordered or not equal", Rust's `!=`: a NaN condition picks
                // `then`, as in the interpreter.
                let ne = b.ins().fcmp(FloatCC::NotEqual, c, zero);
                b.ins().select(ne, x, y)
            }
            Op::SelectMode(m, a1, a2) => {
                let (x, y) = (r!(a1)?, r!(a2)?);
                let off = i32::try_from(m)
                    .map_err(|_| NativeError::Invalid(format!("mode {m} too large")))?;
                let flag = b.ins().load(types::I8, input_flags, modes, off);
                b.ins().select(flag, x, y)
            }
        };
        temps[d as usize] = Some(v);
        let kept = is_result[d as usize] && last_writer[d as usize] == k;
        if kept || last_read[k] >= end {
            b.ins().store(regs_flags, v, regs, offset(d as usize)?);
        }
    }
    b.ins().return_(&[]);
    b.finalize();
    Ok(())
}

/// Reads slot values inside the body being built.
struct Inputs<'k> {
    kinds: &'k [Kind],
    regs: Value,
    y: Value,
    yp: Value,
    p: Value,
    t: Value,
    flags: MemFlags,
}

impl Inputs<'_> {
    /// The current value of slot `s`: an immediate, a load from an input array, or the SSA value
    /// of the last instruction that wrote it.
    fn read(
        &self,
        b: &mut FunctionBuilder<'_>,
        temps: &mut [Option<Value>],
        s: Slot,
    ) -> Result<Value, NativeError> {
        if let Some(v) = temps[s as usize] {
            return Ok(v);
        }
        let v = match self.kinds[s as usize] {
            Kind::Const(c) => b.ins().f64const(c),
            Kind::Input(Source::Time) => self.t,
            Kind::Input(Source::Y(i)) => self.load(b, self.y, i)?,
            Kind::Input(Source::Yp(i)) => self.load(b, self.yp, i)?,
            Kind::Input(Source::P(i)) => self.load(b, self.p, i)?,
            // Not written by this chunk, so by an earlier one, which stored it.
            Kind::Temp => return self.load(b, self.regs, s),
        };
        // A constant or input is materialized once per chunk.
        temps[s as usize] = Some(v);
        Ok(v)
    }

    fn load(&self, b: &mut FunctionBuilder<'_>, base: Value, i: u32) -> Result<Value, NativeError> {
        Ok(b.ins()
            .load(types::F64, self.flags, base, offset(i as usize)?))
    }
}

/// Checks a combine and returns the register-file and output lengths it reads and writes.
pub(crate) fn combine_needs(c: &Combine<'_>) -> Result<(usize, usize), NativeError> {
    if c.positions.len() != c.terms.len() {
        return Err(NativeError::Invalid(format!(
            "{} positions for {} terms",
            c.positions.len(),
            c.terms.len()
        )));
    }
    let regs = c
        .terms
        .iter()
        .flat_map(|&(a, b)| [Some(a), b])
        .flatten()
        .map(|s| s as usize + 1)
        .max()
        .unwrap_or(0);
    let out = c
        .positions
        .iter()
        .map(|&p| p as usize + 1)
        .max()
        .unwrap_or(0);
    Ok((regs, out))
}

/// `(regs, cj, out)`, nothing returned.
pub(crate) fn combine_signature(module: &JITModule) -> Signature {
    let ptr = module.target_config().pointer_type();
    let mut sig = module.make_signature();
    for ty in [ptr, types::F64, ptr] {
        sig.params.push(AbiParam::new(ty));
    }
    sig
}

/// Writes terms `range` of `c` into `func` (whose signature is already [`combine_signature`]).
pub(crate) fn combine_body(
    c: &Combine<'_>,
    range: Range<usize>,
    func: &mut Function,
    fctx: &mut FunctionBuilderContext,
) -> Result<(), NativeError> {
    let mut b = FunctionBuilder::new(func, fctx);
    let params = entry_block(&mut b);
    let (regs, cj, out) = (params[0], params[1], params[2]);
    let flags = MemFlags::trusted();
    for k in range {
        let (a, bs) = c.terms[k];
        let va = b.ins().load(types::F64, flags, regs, offset(a as usize)?);
        let v = match bs {
            Some(s) => {
                let vb = b.ins().load(types::F64, flags, regs, offset(s as usize)?);
                let m = b.ins().fmul(cj, vb);
                b.ins().fadd(va, m)
            }
            None => va,
        };
        b.ins()
            .store(flags, v, out, offset(c.positions[k] as usize)?);
    }
    b.ins().return_(&[]);
    b.finalize();
    Ok(())
}
