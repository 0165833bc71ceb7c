//! Solving inside BLT blocks: one equation for its one unknown when that is safe, and the
//! tearing of algebraic loops (`structure::tearing` decides, this applies), with loops torn to a
//! few unknowns of a parameter-only linear system solved outright by Cramer's rule.

use std::collections::HashMap;

use crate::expr::solve::solve_linear;
use crate::expr::{ExprArena, ExprId, Symbol};
use crate::structure::{tear_preferring, EqIdx, VarIdx};

/// `e = 0` solved for `u`, if it is linear in `u` with a coefficient that cannot vanish during a
/// simulation (a non-zero constant, or an expression of parameters only). State-dependent
/// coefficients (`cos(q)·a = …`) are left to the iterative solver, which copes with them passing
/// through zero.
///
/// `e` is the equation before the solutions `known` of earlier unknowns are substituted (they do
/// not contain `u`, so linearity in `u` is the same); the returned value and coefficient have them
/// substituted.
pub(super) fn explicit_solution(
    arena: &mut ExprArena,
    e: ExprId,
    u: Symbol,
    known: &HashMap<Symbol, ExprId>,
) -> Option<ExprId> {
    let (value, coefficient) = linear_solution(arena, e, u, known)?;
    let params_only = arena
        .symbols(coefficient)
        .iter()
        .all(|s| matches!(s, Symbol::Param(_)));
    let nonzero = arena.as_const(coefficient).is_none_or(|c| c != 0.0);
    (params_only && nonzero).then_some(value)
}

/// `e = 0` solved for `u` as `(value, coefficient)`, with `known` substituted into both.
fn linear_solution(
    arena: &mut ExprArena,
    e: ExprId,
    u: Symbol,
    known: &HashMap<Symbol, ExprId>,
) -> Option<(ExprId, ExprId)> {
    let sol = solve_linear(arena, e, u)?;
    let value = arena.substitute(sol.value, &mut |s| known.get(&s).copied());
    let coefficient = arena.substitute(sol.coefficient, &mut |s| known.get(&s).copied());
    Some((value, coefficient))
}

/// Whether `e = 0` is linear in `u` with a non-zero constant coefficient (after substituting
/// `known`).
fn constant_coefficient(
    arena: &mut ExprArena,
    e: ExprId,
    u: Symbol,
    known: &HashMap<Symbol, ExprId>,
) -> bool {
    linear_solution(arena, e, u, known)
        .and_then(|(_, c)| arena.as_const(c))
        .is_some_and(|c| c != 0.0)
}

/// What tearing leaves of a block.
pub(super) struct TornBlock {
    /// Residuals in the tearing variables (solutions substituted).
    pub(super) residuals: Vec<ExprId>,
    /// The tearing variables.
    pub(super) tearing_vars: Vec<Symbol>,
}

/// Tears a block (see `structure::tearing`): assigned unknowns go into `solution`, already
/// expressed in the tearing variables and earlier knowns.
pub(super) fn tear_block(
    arena: &mut ExprArena,
    residuals: &[ExprId],
    unknowns: &[Symbol],
    solution: &mut HashMap<Symbol, ExprId>,
) -> TornBlock {
    let cols: Vec<VarIdx> = (0..unknowns.len() as u32).map(VarIdx).collect();
    let eqs: Vec<EqIdx> = (0..residuals.len() as u32).map(EqIdx).collect();
    let col_of: HashMap<Symbol, VarIdx> =
        unknowns.iter().copied().zip(cols.iter().copied()).collect();
    let vars_of: Vec<Vec<VarIdx>> = residuals
        .iter()
        .map(|&r| {
            arena
                .symbols(r)
                .into_iter()
                .filter_map(|s| col_of.get(&s).copied())
                .collect()
        })
        .collect();
    // Every explicit solution the tearing may use, computed once, and which of them have a
    // non-zero *constant* coefficient. Inside a loop the heuristic chooses which unknown an
    // equation gives, so those are preferred: a parameter coefficient may be zero at run time (a
    // zero offset, a zero product of inertia), and solving `I_12*x + ... = 0` for `x` would
    // divide by it. Parameter coefficients are used only when no preferred solution is left (a
    // resistor's `v = R*i` in a linear network). (A scalar block has no such choice: its
    // coefficient vanishing means the model itself is singular.)
    let mut solutions: HashMap<(EqIdx, VarIdx), ExprId> = HashMap::new();
    let mut constant: std::collections::HashSet<(EqIdx, VarIdx)> = Default::default();
    for (i, vs) in vars_of.iter().enumerate() {
        for &c in vs {
            let key = (EqIdx(i as u32), c);
            if let Some(value) =
                explicit_solution(arena, residuals[i], unknowns[c.index()], solution)
            {
                solutions.insert(key, value);
                if constant_coefficient(arena, residuals[i], unknowns[c.index()], solution) {
                    constant.insert(key);
                }
            }
        }
    }
    let t = tear_preferring(
        &eqs,
        &cols,
        &vars_of,
        &|e, v| constant.contains(&(e, v)),
        &|e, v| solutions.contains_key(&(e, v)),
    );
    for &(e, c) in &t.assignments {
        let value = solutions[&(e, c)];
        let value = arena.substitute(value, &mut |s| solution.get(&s).copied());
        solution.insert(unknowns[c.index()], value);
    }
    let mut torn = TornBlock {
        residuals: t
            .residuals
            .iter()
            .map(|e| arena.substitute(residuals[e.index()], &mut |s| solution.get(&s).copied()))
            .collect(),
        tearing_vars: t.tearing_vars.iter().map(|c| unknowns[c.index()]).collect(),
    };
    // A loop torn down to at most three unknowns whose residuals are linear in them with a
    // parameter-only coefficient matrix (every linear network; a body's Euler equations with a
    // constant inertia) is solved outright by Cramer's rule; the assigned unknowns are then
    // re-expressed without the tearing variables.
    if let Some(values) = solve_small_linear(arena, &torn.residuals, &torn.tearing_vars) {
        let map: HashMap<Symbol, ExprId> = torn
            .tearing_vars
            .iter()
            .copied()
            .zip(values.iter().copied())
            .collect();
        for &(_, c) in &t.assignments {
            let a = unknowns[c.index()];
            let e = solution[&a];
            let e = arena.substitute(e, &mut |s| map.get(&s).copied());
            solution.insert(a, e);
        }
        solution.extend(map);
        torn.residuals.clear();
        torn.tearing_vars.clear();
    }
    torn
}

/// Largest linear system solved symbolically (Cramer's rule grows as n!; beyond 3 the
/// expressions are no cheaper than a numeric solve by the integrator's Newton iteration).
const MAX_SYMBOLIC_LINEAR: usize = 3;

/// Solves `residuals = 0` for `unknowns` when the system is linear in them with a coefficient
/// matrix of parameters and constants only (so it cannot become singular during a simulation)
/// and at most [`MAX_SYMBOLIC_LINEAR`] unknowns; returns the values in the order of `unknowns`.
fn solve_small_linear(
    arena: &mut ExprArena,
    residuals: &[ExprId],
    unknowns: &[Symbol],
) -> Option<Vec<ExprId>> {
    let n = unknowns.len();
    if n == 0 || n > MAX_SYMBOLIC_LINEAR || residuals.len() != n {
        return None;
    }
    // r_i = sum_j A_ij u_j + b_i.
    let mut a = vec![vec![arena.constant(0.0); n]; n];
    for (i, &r) in residuals.iter().enumerate() {
        let present = arena.symbols(r);
        for (j, &u) in unknowns.iter().enumerate() {
            if !present.contains(&u) {
                continue;
            }
            let sol = solve_linear(arena, r, u)?;
            let params_only = arena
                .symbols(sol.coefficient)
                .iter()
                .all(|s| matches!(s, Symbol::Param(_)));
            if !params_only {
                return None;
            }
            a[i][j] = sol.coefficient;
        }
    }
    let zero = arena.constant(0.0);
    let b: Vec<ExprId> = residuals
        .iter()
        .map(|&r| {
            let b = arena.substitute(r, &mut |s| unknowns.contains(&s).then_some(zero));
            arena.neg(b)
        })
        .collect();
    let det = determinant(arena, &a);
    if arena.as_const(det) == Some(0.0) {
        return None;
    }
    // Cramer: u_j = det(A with column j replaced by -b) / det(A).
    let mut values = Vec::with_capacity(n);
    for j in 0..n {
        let mut aj = a.clone();
        for i in 0..n {
            aj[i][j] = b[i];
        }
        let dj = determinant(arena, &aj);
        values.push(arena.div(dj, det));
    }
    Some(values)
}

/// Determinant of a 1x1, 2x2 or 3x3 matrix of expressions (cofactor expansion).
fn determinant(arena: &mut ExprArena, m: &[Vec<ExprId>]) -> ExprId {
    let det2 = |arena: &mut ExprArena, a: ExprId, b: ExprId, c: ExprId, d: ExprId| {
        let ad = arena.mul(a, d);
        let bc = arena.mul(b, c);
        arena.sub(ad, bc)
    };
    match m.len() {
        1 => m[0][0],
        2 => det2(arena, m[0][0], m[0][1], m[1][0], m[1][1]),
        _ => {
            let c0 = det2(arena, m[1][1], m[1][2], m[2][1], m[2][2]);
            let c1 = det2(arena, m[1][0], m[1][2], m[2][0], m[2][2]);
            let c2 = det2(arena, m[1][0], m[1][1], m[2][0], m[2][1]);
            let t0 = arena.mul(m[0][0], c0);
            let t1 = arena.mul(m[0][1], c1);
            let t2 = arena.mul(m[0][2], c2);
            let s = arena.sub(t0, t1);
            arena.add(s, t2)
        }
    }
}
