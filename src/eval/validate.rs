//! Layout checks done once at compile time, so evaluation never meets an index it cannot serve.

use crate::expr::{ExprArena, ExprId, Symbol};

use super::spec::{EvalError, Location};

/// The layout a spec promises: `n_y` unknowns, `n_p` parameters, and whether `Der(_)` may appear.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Layout {
    /// Number of unknowns.
    pub n_y: usize,
    /// Number of parameters.
    pub n_p: usize,
    /// Whether derivatives are inputs (DAE) or forbidden (ODE right-hand side).
    pub allow_der: bool,
}

/// Checks that `ids` belong to `arena` and use only symbols inside `layout`.
pub(crate) fn check(
    arena: &ExprArena,
    ids: &[ExprId],
    layout: Layout,
    location: impl Fn(usize) -> Location,
) -> Result<(), EvalError> {
    for (i, &id) in ids.iter().enumerate() {
        let location = location(i);
        if id.index() >= arena.len() {
            return Err(EvalError::UnknownExpression {
                location,
                id: id.index(),
                len: arena.len(),
            });
        }
        for n in arena.reachable(&[id]) {
            let Some(s) = arena.as_symbol(n) else {
                continue;
            };
            match s {
                Symbol::Time => {}
                Symbol::Var(j) if j as usize >= layout.n_y => {
                    return Err(EvalError::VariableOutOfRange {
                        location,
                        index: j,
                        n_y: layout.n_y,
                    });
                }
                Symbol::Der(j) if j as usize >= layout.n_y => {
                    return Err(EvalError::DerivativeOutOfRange {
                        location,
                        index: j,
                        n_y: layout.n_y,
                    });
                }
                Symbol::Der(j) if !layout.allow_der => {
                    return Err(EvalError::DerivativeInOde { location, index: j });
                }
                Symbol::Var(_) | Symbol::Der(_) => {}
                Symbol::Param(k) if k as usize >= layout.n_p => {
                    return Err(EvalError::ParameterOutOfRange {
                        location,
                        index: k,
                        n_p: layout.n_p,
                    });
                }
                Symbol::Param(_) => {}
                Symbol::Disc(index) => {
                    return Err(EvalError::DiscreteSymbol { location, index });
                }
            }
        }
    }
    Ok(())
}
