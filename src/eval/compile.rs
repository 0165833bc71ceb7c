//! Arena expressions → [`Tape`].
//!
//! Stages, in order:
//! 1. walk the nodes evaluated for the requested roots (held or direct `if` semantics);
//! 2. count uses, and fold single-use operands into superinstructions (`a*b ± c`, `c ± a/b`,
//!    `a*(b - c)`); a folded node gets no slot of its own;
//! 3. give slots to constants, then inputs, then one temporary per emitted instruction;
//! 4. emit instructions in increasing id order (children before parents).
//!
//! Hash-consing already merged equal subexpressions, so each distinct node is emitted once.

use std::collections::HashMap;

use crate::expr::{BinaryOp, CmpOp, ExprArena, ExprId, IfKind, Node, Symbol, UnaryOp};

use super::events::{operands, reachable, Condition, Conditions, IfSemantics};
use super::spec::EvalError;
use super::tape::{push_load, Instr, Slot, Tape};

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
    let (fused, inlined) = plan_fusion(arena, &order, &uses);

    // Stage 3: slots for constants and inputs.
    let mut slot = vec![NO_SLOT; arena.len()];
    let mut tape = Tape::default();
    for &id in &order {
        if let Node::Const(bits) = arena.node(id) {
            slot[id.index()] = tape.consts.len() as Slot;
            tape.consts.push(f64::from_bits(bits));
        }
    }
    // Inputs in symbol order (time, y, yp, p, each by index) so they load as contiguous runs.
    let mut inputs: Vec<(Symbol, ExprId)> = order
        .iter()
        .filter_map(|&id| arena.as_symbol(id).map(|s| (s, id)))
        .collect();
    inputs.sort_unstable();
    let mut next = tape.consts.len();
    for (s, id) in inputs {
        let sl = next as Slot;
        next += 1;
        slot[id.index()] = sl;
        match s {
            Symbol::Var(i) => push_load(&mut tape.load_y, sl, i),
            Symbol::Der(i) => push_load(&mut tape.load_yp, sl, i),
            Symbol::Param(k) => push_load(&mut tape.load_p, sl, k),
            Symbol::Time => tape.load_t = Some(sl),
            // Rejected by the spec check (the layout maps discrete values onto parameters); a
            // parameter program never contains one either. The slot keeps its zero.
            Symbol::Disc(_) => {}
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
    tape.compact();
    Ok(tape)
}

/// Chooses superinstructions. Returns `fused[parent] = child` and `inlined[child]`.
///
/// Only a child with exactly one use may be folded into its parent (otherwise its value is
/// needed elsewhere and must live in a slot). Two passes, in priority order:
/// 1. a sum or difference absorbs a product (`a*b ± c`) or else a quotient (`c ± a/b`);
/// 2. a product not already absorbed absorbs a plain difference (`a * (b - c)`, the spring and
///    damper shape).
fn plan_fusion(
    arena: &ExprArena,
    order: &[ExprId],
    uses: &[u32],
) -> (HashMap<ExprId, ExprId>, Vec<bool>) {
    let single_of = |c: ExprId, op: BinaryOp| -> bool {
        uses[c.index()] == 1 && matches!(arena.node(c), Node::Binary(o, _, _) if o == op)
    };
    let mut fused: HashMap<ExprId, ExprId> = HashMap::new();
    let mut inlined = vec![false; arena.len()];
    for &id in order {
        if let Node::Binary(BinaryOp::Add | BinaryOp::Sub, a, b) = arena.node(id) {
            let pick = [BinaryOp::Mul, BinaryOp::Div]
                .into_iter()
                .find_map(|op| [a, b].into_iter().find(|&c| single_of(c, op)));
            if let Some(c) = pick {
                fused.insert(id, c);
                inlined[c.index()] = true;
            }
        }
    }
    for &id in order {
        if inlined[id.index()] {
            continue;
        }
        if let Node::Binary(BinaryOp::Mul, a, b) = arena.node(id) {
            let pick = [a, b].into_iter().find(|&c| {
                single_of(c, BinaryOp::Sub) && !fused.contains_key(&c) && !inlined[c.index()]
            });
            if let Some(c) = pick {
                fused.insert(id, c);
                inlined[c.index()] = true;
            }
        }
    }
    (fused, inlined)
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
            Some(2.0) => Instr::Square(sa),
            // `powi(3)` computes `x * (x * x)`, which equals `(x * x) * x` exactly.
            Some(3.0) => Instr::Cube(sa),
            Some(n) if n.fract() == 0.0 && n.abs() <= 16.0 => Instr::PowI(sa, n as i32),
            _ => Instr::Pow(sa, sb),
        },
        BinaryOp::Atan2 => Instr::Atan2(sa, sb),
        BinaryOp::Min => Instr::Min(sa, sb),
        BinaryOp::Max => Instr::Max(sa, sb),
    }
}

/// Parent `op(a, b)` with its single-use operand `child` (one of `a`, `b`) folded in, as chosen by
/// [`plan_fusion`]. Every form performs the same roundings in the same order as the unfused
/// pair (`+` and `*` are commutative in IEEE arithmetic, so operand order may change).
fn fused_instr(
    arena: &ExprArena,
    op: BinaryOp,
    a: ExprId,
    b: ExprId,
    child: ExprId,
    slot: &[Slot],
) -> Instr {
    let Node::Binary(cop, ca, cb) = arena.node(child) else {
        return binary(arena, op, a, b, slot);
    };
    let s = |x: ExprId| slot[x.index()];
    let other = if child == a { b } else { a };
    let (x, y, o) = (s(ca), s(cb), s(other));
    match (op, cop, child == a) {
        (BinaryOp::Add, BinaryOp::Mul, _) => Instr::MulAdd(x, y, o),
        (BinaryOp::Sub, BinaryOp::Mul, true) => Instr::MulSub(x, y, o),
        (BinaryOp::Sub, BinaryOp::Mul, false) => Instr::NegMulAdd(x, y, o),
        (BinaryOp::Add, BinaryOp::Div, _) => Instr::AddDiv(o, x, y),
        (BinaryOp::Sub, BinaryOp::Div, true) => Instr::DivSub(x, y, o),
        (BinaryOp::Sub, BinaryOp::Div, false) => Instr::SubDiv(o, x, y),
        (BinaryOp::Mul, BinaryOp::Sub, _) => Instr::MulDiff(o, x, y),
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
