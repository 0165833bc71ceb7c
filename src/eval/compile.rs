//! Arena expressions → [`Tape`].
//!
//! Stages, in order:
//! 1. walk the nodes evaluated for the requested roots (held or direct `if` semantics);
//! 2. count uses, and mark each single-use product feeding a sum or difference for fusion into a
//!    `MulAdd`/`MulSub`/`NegMulAdd` superinstruction (it then gets no slot of its own);
//! 3. give slots to constants, then inputs, then one temporary per emitted instruction;
//! 4. emit instructions in increasing id order (children before parents).
//!
//! Hash-consing already merged equal subexpressions, so each distinct node is emitted once.

use std::collections::HashMap;

use crate::expr::{BinaryOp, CmpOp, ExprArena, ExprId, IfKind, Node, Symbol, UnaryOp};

use super::events::{operands, reachable, Condition, Conditions, IfSemantics};
use super::spec::EvalError;
use super::tape::{Instr, Slot, Tape};

/// How to decide `if`s while compiling: held modes (numbered by `Conditions`) or direct.
#[derive(Clone, Copy)]
pub(crate) enum Ifs<'a> {
    /// Event `if`s read `modes[k]` for their condition's index in the table.
    Held(&'a Conditions),
    /// Every `if` computes its comparison.
    Direct,
}

const NO_SLOT: Slot = Slot::MAX;

/// Compiles `roots` into one tape whose results are the roots, in order.
///
/// Symbols are not checked against a layout here; the caller validates the spec first.
pub(crate) fn compile(arena: &ExprArena, roots: &[ExprId], ifs: Ifs) -> Result<Tape, EvalError> {
    let sem = match ifs {
        Ifs::Held(_) => IfSemantics::Held,
        Ifs::Direct => IfSemantics::Direct,
    };
    let order = reachable(arena, roots, sem);

    // Stage 2: uses and fusion.
    let mut uses = vec![0u32; arena.len()];
    for &id in &order {
        for c in operands(arena.node(id), sem) {
            uses[c.index()] += 1;
        }
    }
    for r in roots {
        uses[r.index()] += 1;
    }
    let fusable = |c: ExprId| -> bool {
        uses[c.index()] == 1 && matches!(arena.node(c), Node::Binary(BinaryOp::Mul, _, _))
    };
    // `fused[id]` = the product operand folded into sum/difference `id`.
    let mut fused: HashMap<ExprId, ExprId> = HashMap::new();
    let mut inlined = vec![false; arena.len()];
    for &id in &order {
        if let Node::Binary(BinaryOp::Add | BinaryOp::Sub, a, b) = arena.node(id) {
            let pick = if fusable(a) {
                Some(a)
            } else if fusable(b) {
                Some(b)
            } else {
                None
            };
            if let Some(m) = pick {
                fused.insert(id, m);
                inlined[m.index()] = true;
            }
        }
    }

    // Stage 3: slots for constants and inputs.
    let mut slot = vec![NO_SLOT; arena.len()];
    let mut tape = Tape::default();
    for &id in &order {
        if let Node::Const(bits) = arena.node(id) {
            slot[id.index()] = tape.consts.len() as Slot;
            tape.consts.push(f64::from_bits(bits));
        }
    }
    let mut next = tape.consts.len();
    for &id in &order {
        if let Node::Sym(s) = arena.node(id) {
            let sl = next as Slot;
            next += 1;
            slot[id.index()] = sl;
            match s {
                Symbol::Var(i) => tape.load_y.push((sl, i)),
                Symbol::Der(i) => tape.load_yp.push((sl, i)),
                Symbol::Param(k) => tape.load_p.push((sl, k)),
                Symbol::Time => tape.load_t = Some(sl),
            }
        }
    }
    tape.first_temp = u32::try_from(next).map_err(|_| EvalError::TooLarge { slots: next })?;

    // Stage 4: emission.
    let mut cmp_memo: HashMap<Condition, Slot> = HashMap::new();
    for &id in &order {
        if inlined[id.index()] {
            continue;
        }
        let s = |x: ExprId| slot[x.index()];
        let instr = match arena.node(id) {
            Node::Const(_) | Node::Sym(_) => continue,
            Node::Unary(op, x) => unary(op, s(x)),
            Node::Binary(op, a, b) => match fused.get(&id) {
                Some(&m) => fused_instr(arena, op, a, b, m, &slot),
                None => binary(arena, op, a, b, &slot),
            },
            Node::If {
                kind,
                cmp,
                lhs,
                rhs,
                then,
                otherwise,
            } => {
                let c = Condition { cmp, lhs, rhs };
                let mode = match (kind, ifs) {
                    (IfKind::Event, Ifs::Held(table)) => {
                        let k = table.mode_of(&c);
                        debug_assert!(k.is_some(), "condition table misses an event if");
                        k
                    }
                    _ => None,
                };
                match mode {
                    Some(k) => {
                        tape.n_modes_read = tape.n_modes_read.max(k as usize + 1);
                        Instr::SelectMode(k, s(then), s(otherwise))
                    }
                    None => {
                        let cs = match cmp_memo.get(&c) {
                            Some(&cs) => cs,
                            None => {
                                let cs = push(&mut tape, compare(cmp, s(lhs), s(rhs)));
                                cmp_memo.insert(c, cs);
                                cs
                            }
                        };
                        Instr::Select(cs, s(then), s(otherwise))
                    }
                }
            }
        };
        let sl = push(&mut tape, instr);
        slot[id.index()] = sl;
    }
    let n = tape.n_slots();
    if u32::try_from(n).is_err() {
        return Err(EvalError::TooLarge { slots: n });
    }
    tape.results = roots.iter().map(|r| slot[r.index()]).collect();
    Ok(tape)
}

/// Appends `instr` and returns the slot it writes.
fn push(tape: &mut Tape, instr: Instr) -> Slot {
    let s = tape.first_temp.wrapping_add(tape.instrs.len() as u32);
    tape.instrs.push(instr);
    s
}

fn unary(op: UnaryOp, a: Slot) -> Instr {
    match op {
        UnaryOp::Neg => Instr::Neg(a),
        UnaryOp::Sin => Instr::Sin(a),
        UnaryOp::Cos => Instr::Cos(a),
        UnaryOp::Sqrt => Instr::Sqrt(a),
        UnaryOp::Exp => Instr::Exp(a),
        UnaryOp::Abs => Instr::Abs(a),
        other => Instr::Call(other, a),
    }
}

fn binary(arena: &ExprArena, op: BinaryOp, a: ExprId, b: ExprId, slot: &[Slot]) -> Instr {
    let (sa, sb) = (slot[a.index()], slot[b.index()]);
    match op {
        BinaryOp::Add => Instr::Add(sa, sb),
        BinaryOp::Sub => Instr::Sub(sa, sb),
        BinaryOp::Mul => Instr::Mul(sa, sb),
        BinaryOp::Div => Instr::Div(sa, sb),
        // Same case split as `expr::arena::pow`, decided once here instead of per call.
        BinaryOp::Pow => match arena.as_const(b) {
            Some(n) if n == 2.0 => Instr::Square(sa),
            Some(n) if n.fract() == 0.0 && n.abs() <= 16.0 => Instr::PowI(sa, n as i32),
            _ => Instr::Pow(sa, sb),
        },
        BinaryOp::Atan2 => Instr::Atan2(sa, sb),
        BinaryOp::Min => Instr::Min(sa, sb),
        BinaryOp::Max => Instr::Max(sa, sb),
    }
}

/// A sum or difference with the single-use product `m` (one of `a`, `b`) folded in.
fn fused_instr(
    arena: &ExprArena,
    op: BinaryOp,
    a: ExprId,
    b: ExprId,
    m: ExprId,
    slot: &[Slot],
) -> Instr {
    let Node::Binary(BinaryOp::Mul, ma, mb) = arena.node(m) else {
        return binary(arena, op, a, b, slot);
    };
    let s = |x: ExprId| slot[x.index()];
    match op {
        BinaryOp::Add if m == a => Instr::MulAdd(s(ma), s(mb), s(b)),
        BinaryOp::Add => Instr::MulAdd(s(ma), s(mb), s(a)),
        BinaryOp::Sub if m == a => Instr::MulSub(s(ma), s(mb), s(b)),
        BinaryOp::Sub => Instr::NegMulAdd(s(ma), s(mb), s(a)),
        _ => binary(arena, op, a, b, slot),
    }
}

/// `lhs cmp rhs` as 1.0/0.0; `>` and `>=` swap operands (exact, NaN included: both are false).
fn compare(cmp: CmpOp, l: Slot, r: Slot) -> Instr {
    match cmp {
        CmpOp::Lt => Instr::Lt(l, r),
        CmpOp::Le => Instr::Le(l, r),
        CmpOp::Gt => Instr::Lt(r, l),
        CmpOp::Ge => Instr::Le(r, l),
    }
}
