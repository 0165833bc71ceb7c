//! Dimension inference over expressions of the arena, for the load-time consistency check.
//!
//! # Literals are wildcards
//!
//! A model writes `x + 1`, `v = if t > 1 then 3 else 0` and `0.5*m*v^2`; forcing authors to give
//! every literal a unit would be unbearable, and forcing literals to be dimensionless would reject
//! the first two. So, as in Modelica tools, a number takes whatever dimension its context needs.
//! The rule, precisely: **a subexpression is a [`Dim::Wildcard`] when no symbol determines its
//! dimension**. Leaves: a constant is a wildcard, a symbol is known. Then
//!
//! - `+ - min max` and the two branches of an `if` *unify*: a wildcard takes the other side's
//!   dimension, two known dimensions must be equal. The condition of an `if` is checked the same
//!   way but does not flow into the result, so `if x > 0 then 1 else -1` stays a wildcard.
//! - `* /` combine dimensions, and in a product a wildcard counts as a pure number: `2*x` has the
//!   dimension of `x`, `1/x` the inverse. Only a *whole* operand of a sum can be a free wildcard.
//! - Functions that need a dimensionless argument (`sin`, `exp`, `log`, …) return a known
//!   dimensionless result for a known argument, and a wildcard for a wildcard (as if the arena had
//!   folded them). `sign` returns a pure number, `abs` and `-` keep the dimension, `sqrt` halves
//!   the exponents, `atan2(a, b)` needs `a` and `b` alike and returns a pure number.
//! - `a ^ b`: `b` must be dimensionless. If `a` has a dimension, `b` must be a constant (the arena
//!   folds constant subexpressions, so `x^(1/2)` arrives as `x^0.5`) whose multiple of 1/12 is
//!   exact, and the result is `dim(a)^b`.
//!
//! Angles are dimensionless ([module docs](super)), so `sin(phi)` is fine for `phi` in rad.
//!
//! Inference visits children before parents with an explicit stack, so deep expressions cannot
//! overflow the call stack; a [`DimChecker`] remembers dimensions across expressions.

use super::Dimension;
use crate::expr::{BinaryOp, ExprArena, ExprId, Node, Symbol, UnaryOp};
use std::collections::HashMap;
use std::fmt;

/// The dimension of an expression node during inference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dim {
    /// Determined by the symbols in the subexpression.
    Known(Dimension),
    /// No symbol determines it (a literal, or literals combined): it takes whatever dimension its
    /// context requires.
    Wildcard,
}

/// Which rule two dimensions broke.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DimContext {
    /// The operands of `+` or `-` differ (`left` + `right`).
    Sum,
    /// The sides of an `if` condition differ.
    Comparison,
    /// The `then` (`left`) and `else` (`right`) branches of an `if` differ.
    IfBranches,
    /// The arguments of `min` or `max` differ.
    MinMax,
    /// A function got an argument of the wrong dimension: for `atan2` the two arguments differ
    /// (`left`, `right`); otherwise the argument (`left`) is not dimensionless (`right`).
    FunctionArgument {
        /// The function's name in model text (`sin`, `log`, `atan2`).
        function: &'static str,
    },
    /// The exponent of `^` (`left`) is not dimensionless (`right`).
    PowerExponent,
    /// A base with a dimension (`left`) is raised to an exponent that is not a constant, so the
    /// result would have no fixed dimension; `right` is dimensionless.
    VariableExponent,
    /// `left` raised to `exponent` is not a whole number of twelfths in every base exponent
    /// (`sqrt` reports exponent 0.5); `right` is dimensionless.
    FractionalPower {
        /// The constant exponent.
        exponent: f64,
    },
    /// The two sides of an equation differ (`left` = `right`).
    Equation,
}

/// A dimensional inconsistency: two dimensions that should agree, and where.
#[derive(Clone, Debug, PartialEq)]
pub struct DimError {
    /// The offending node: the sum, call or power whose rule failed; for
    /// [`DimContext::Equation`] the left-hand side.
    pub node: ExprId,
    /// The first dimension involved (see [`DimContext`] for which is which).
    pub left: Dimension,
    /// The second dimension involved.
    pub right: Dimension,
    /// The rule that was broken.
    pub context: DimContext,
}

impl fmt::Display for DimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (l, r) = (self.left, self.right);
        match self.context {
            DimContext::Sum => write!(f, "cannot add or subtract {l} and {r}"),
            DimContext::Comparison => write!(f, "cannot compare {l} with {r}"),
            DimContext::IfBranches => write!(f, "if-branches differ in dimension: {l} and {r}"),
            DimContext::MinMax => write!(f, "min/max of different dimensions: {l} and {r}"),
            DimContext::FunctionArgument { function: "atan2" } => {
                write!(f, "atan2 needs arguments of one dimension, got {l} and {r}")
            }
            DimContext::FunctionArgument { function } => {
                write!(f, "{function} needs a dimensionless argument, got {l}")
            }
            DimContext::PowerExponent => write!(f, "exponent must be dimensionless, got {l}"),
            DimContext::VariableExponent => write!(
                f,
                "a base of dimension {l} needs a constant exponent (the result has no fixed dimension)"
            ),
            DimContext::FractionalPower { exponent } => {
                write!(f, "{l} to the power {exponent} has no representable dimension")
            }
            DimContext::Equation => {
                write!(f, "the sides of the equation differ in dimension: {l} = {r}")
            }
        }
    }
}

impl std::error::Error for DimError {}

/// Infers the dimension of `e`.
///
/// `dim_of` gives the dimension of each symbol. It is never asked about `Der(v)`, whose dimension
/// is `dim_of(Var(v)) / s`, nor about `Time`, which is in s. Errors name the two dimensions that
/// disagree and the offending subexpression. To check many expressions of one arena, use a
/// [`DimChecker`], which shares work between them.
pub fn infer(
    arena: &ExprArena,
    e: ExprId,
    dim_of: &dyn Fn(Symbol) -> Dimension,
) -> Result<Dim, DimError> {
    DimChecker::new(arena, dim_of).infer(e)
}

/// Checks `lhs = rhs`: both sides' dimensions agree (a wildcard agrees with anything).
pub fn check_equation(
    arena: &ExprArena,
    lhs: ExprId,
    rhs: ExprId,
    dim_of: &dyn Fn(Symbol) -> Dimension,
) -> Result<(), DimError> {
    DimChecker::new(arena, dim_of).check_equation(lhs, rhs)
}

/// Dimension inference over many expressions of one arena, remembering every node's dimension.
///
/// Equations of a flattened model share most of their subexpressions (the arena is
/// hash-consed), so checking them one by one with [`check_equation`] would revisit shared nodes
/// for every equation. A checker visits each node once over its whole lifetime: checking a model
/// is linear in the number of distinct nodes.
pub struct DimChecker<'a> {
    arena: &'a ExprArena,
    dim_of: &'a dyn Fn(Symbol) -> Dimension,
    /// Dimensions of the nodes inferred so far (failures are not stored).
    memo: HashMap<ExprId, Dim>,
}

impl<'a> DimChecker<'a> {
    /// A checker for expressions of `arena`, with symbol dimensions from `dim_of` (see [`infer`]).
    pub fn new(arena: &'a ExprArena, dim_of: &'a dyn Fn(Symbol) -> Dimension) -> Self {
        Self {
            arena,
            dim_of,
            memo: HashMap::new(),
        }
    }

    /// Infers the dimension of `e` (see [`infer`]).
    pub fn infer(&mut self, e: ExprId) -> Result<Dim, DimError> {
        if let Some(&d) = self.memo.get(&e) {
            return Ok(d);
        }
        // Iterative post-order over the nodes not yet inferred: a node is computed once all its
        // children are, so deep expressions cannot overflow the call stack.
        let mut stack = vec![e];
        while let Some(&id) = stack.last() {
            if self.memo.contains_key(&id) {
                stack.pop();
                continue;
            }
            let before = stack.len();
            let memo = &self.memo;
            stack.extend(
                self.arena
                    .node(id)
                    .children()
                    .filter(|c| !memo.contains_key(c)),
            );
            if stack.len() == before {
                stack.pop();
                let d = node_dim(self.arena, id, &self.memo, self.dim_of)?;
                self.memo.insert(id, d);
            }
        }
        Ok(self.memo[&e])
    }

    /// Checks `lhs = rhs` (see [`check_equation`]).
    pub fn check_equation(&mut self, lhs: ExprId, rhs: ExprId) -> Result<(), DimError> {
        let l = self.infer(lhs)?;
        let r = self.infer(rhs)?;
        unify(l, r, lhs, DimContext::Equation).map(|_| ())
    }
}

/// The dimension of node `id`, given the dimensions of its children in `dims`.
fn node_dim(
    arena: &ExprArena,
    id: ExprId,
    dims: &HashMap<ExprId, Dim>,
    dim_of: &dyn Fn(Symbol) -> Dimension,
) -> Result<Dim, DimError> {
    let of = |c: ExprId| dims[&c];
    Ok(match arena.node(id) {
        Node::Const(_) => Dim::Wildcard,
        Node::Sym(Symbol::Time) => Dim::Known(Dimension::TIME),
        Node::Sym(Symbol::Der(v)) => Dim::Known(dim_of(Symbol::Var(v)) / Dimension::TIME),
        Node::Sym(s) => Dim::Known(dim_of(s)),
        Node::Unary(op, x) => unary_dim(op, of(x), id)?,
        Node::Binary(op, a, b) => binary_dim(arena, op, of(a), (b, of(b)), id)?,
        Node::If {
            lhs,
            rhs,
            then,
            otherwise,
            ..
        } => {
            unify(of(lhs), of(rhs), id, DimContext::Comparison)?;
            unify(of(then), of(otherwise), id, DimContext::IfBranches)?
        }
    })
}

fn unary_dim(op: UnaryOp, x: Dim, id: ExprId) -> Result<Dim, DimError> {
    Ok(match (op, x) {
        (UnaryOp::Neg | UnaryOp::Abs, x) => x,
        (_, Dim::Wildcard) => Dim::Wildcard,
        (UnaryOp::Sign, Dim::Known(_)) => Dim::Known(Dimension::NONE),
        (UnaryOp::Sqrt, Dim::Known(d)) => Dim::Known(d.sqrt().ok_or(DimError {
            node: id,
            left: d,
            right: Dimension::NONE,
            context: DimContext::FractionalPower { exponent: 0.5 },
        })?),
        (_, Dim::Known(d)) => {
            require_dimensionless(
                d,
                id,
                DimContext::FunctionArgument {
                    function: op.name(),
                },
            )?;
            Dim::Known(Dimension::NONE)
        }
    })
}

fn binary_dim(
    arena: &ExprArena,
    op: BinaryOp,
    da: Dim,
    (b, db): (ExprId, Dim),
    id: ExprId,
) -> Result<Dim, DimError> {
    use Dim::{Known, Wildcard};
    Ok(match op {
        BinaryOp::Add | BinaryOp::Sub => unify(da, db, id, DimContext::Sum)?,
        BinaryOp::Min | BinaryOp::Max => unify(da, db, id, DimContext::MinMax)?,
        BinaryOp::Atan2 => {
            let context = DimContext::FunctionArgument { function: "atan2" };
            match unify(da, db, id, context)? {
                Wildcard => Wildcard,
                Known(_) => Known(Dimension::NONE),
            }
        }
        BinaryOp::Mul => match (da, db) {
            (Wildcard, Wildcard) => Wildcard,
            (Known(x), Wildcard) | (Wildcard, Known(x)) => Known(x),
            (Known(x), Known(y)) => Known(x * y),
        },
        BinaryOp::Div => match (da, db) {
            (Wildcard, Wildcard) => Wildcard,
            (Known(x), Wildcard) => Known(x),
            (Wildcard, Known(y)) => Known(Dimension::NONE / y),
            (Known(x), Known(y)) => Known(x / y),
        },
        BinaryOp::Pow => {
            if let Known(e) = db {
                require_dimensionless(e, id, DimContext::PowerExponent)?;
            }
            match (da, arena.as_const(b)) {
                (Wildcard, _) if db == Wildcard => Wildcard,
                (Wildcard, _) => Known(Dimension::NONE),
                (Known(d), _) if d.is_dimensionless() => Known(Dimension::NONE),
                (Known(d), Some(c)) => Known(const_power(d, c).ok_or(DimError {
                    node: id,
                    left: d,
                    right: Dimension::NONE,
                    context: DimContext::FractionalPower { exponent: c },
                })?),
                (Known(d), None) => {
                    return Err(DimError {
                        node: id,
                        left: d,
                        right: Dimension::NONE,
                        context: DimContext::VariableExponent,
                    })
                }
            }
        }
    })
}

/// `d^c` if `c` is (within rounding) a whole number of twelfths and the result representable.
fn const_power(d: Dimension, c: f64) -> Option<Dimension> {
    let den = Dimension::DENOMINATOR;
    let t = c * f64::from(den);
    // 1e-9 absorbs the rounding of decimal literals like 0.333333333333 or 1/3 folded to f64;
    // the magnitude bound keeps the cast exact and rejects absurd exponents.
    if !t.is_finite() || t.abs() > 1e6 || (t - t.round()).abs() > 1e-9 {
        return None;
    }
    d.pow_ratio(t.round() as i32, den)
}

fn require_dimensionless(d: Dimension, node: ExprId, context: DimContext) -> Result<(), DimError> {
    if d.is_dimensionless() {
        Ok(())
    } else {
        Err(DimError {
            node,
            left: d,
            right: Dimension::NONE,
            context,
        })
    }
}

/// The common dimension of two operands that must agree; a wildcard takes the other's.
fn unify(a: Dim, b: Dim, node: ExprId, context: DimContext) -> Result<Dim, DimError> {
    match (a, b) {
        (Dim::Wildcard, x) | (x, Dim::Wildcard) => Ok(x),
        (Dim::Known(x), Dim::Known(y)) if x == y => Ok(a),
        (Dim::Known(left), Dim::Known(right)) => Err(DimError {
            node,
            left,
            right,
            context,
        }),
    }
}

#[cfg(test)]
#[path = "check_tests.rs"]
mod tests;
