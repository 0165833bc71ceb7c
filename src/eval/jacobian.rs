//! The Jacobian's structure: which entries are structural non-zeros, and which partial
//! expressions make up each.
//!
//! For a DAE the matrix IDA wants is `J = dF/dy + cj·dF/dyp`; entry `(i, j)` combines
//! `∂F_i/∂Var(j)` and `∂F_i/∂Der(j)`. The partials come from reverse accumulation
//! ([`crate::expr::diff::partials`]), one backward sweep per residual; all of them are then
//! compiled into one tape so subexpressions shared between rows (and with the residuals) are
//! computed once. `cj` is not a symbol of the arena, so it is applied in the epilogue.

use std::collections::BTreeMap;

use crate::expr::diff::partials;
use crate::expr::{ExprArena, ExprId, Symbol};

/// The structural non-zeros and the expressions behind them, aligned.
#[derive(Clone, Debug)]
pub(crate) struct JacobianPlan {
    /// `(row, col)` pairs in column-major order, no duplicates.
    pub pattern: Vec<(u32, u32)>,
    /// `∂F_row/∂Var(col)` per entry (the constant 0 where there is none).
    pub dy: Vec<ExprId>,
    /// `∂F_row/∂Der(col)` per entry (the constant 0 where there is none).
    pub dyp: Vec<ExprId>,
    /// The constant 0 node.
    pub zero: ExprId,
}

impl JacobianPlan {
    /// Differentiates each of `funcs` with respect to the unknowns (parameters and time are not
    /// unknowns and are skipped). Entries whose partials are both the constant 0 are dropped.
    pub fn new(arena: &mut ExprArena, funcs: &[ExprId]) -> Self {
        let zero = arena.constant(0.0);
        // Keyed by (col, row) so iteration order is column-major.
        let mut entries: BTreeMap<(u32, u32), (ExprId, ExprId)> = BTreeMap::new();
        for (row, &f) in funcs.iter().enumerate() {
            let row = row as u32;
            for (s, d) in partials(arena, f) {
                if d == zero {
                    continue;
                }
                let (col, is_der) = match s {
                    Symbol::Var(j) => (j, false),
                    Symbol::Der(j) => (j, true),
                    Symbol::Param(_) | Symbol::Disc(_) | Symbol::Time => continue,
                };
                let e = entries.entry((col, row)).or_insert((zero, zero));
                if is_der {
                    e.1 = d;
                } else {
                    e.0 = d;
                }
            }
        }
        let mut plan = Self {
            pattern: Vec::with_capacity(entries.len()),
            dy: Vec::with_capacity(entries.len()),
            dyp: Vec::with_capacity(entries.len()),
            zero,
        };
        for ((col, row), (dy, dyp)) in entries {
            plan.pattern.push((row, col));
            plan.dy.push(dy);
            plan.dyp.push(dyp);
        }
        plan
    }
}
