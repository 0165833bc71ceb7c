//! Solving an equation `e = 0` for one symbol when it is linear in that symbol.
//!
//! Used by the reducer to turn `m·der(v) - f = 0` into the assignment `der(v) = f/m` and to
//! eliminate alias and trivially solvable equations. Linearity is decided symbolically: the
//! coefficient `a = ∂e/∂s` must not mention `s`. Then `e = a·s + e|ₛ₌₀` exactly, wherever `e`
//! is differentiable, and `s = -e|ₛ₌₀ / a`.
//!
//! Two constructs have a derivative that hides their dependence on `s` and are therefore
//! refused: `s` inside the condition of an `if` (the derivative treats the condition as
//! piecewise constant) and `s` under `sign()` (whose derivative is 0). Whether the coefficient
//! is safe to divide by (a non-zero constant, parameters only, ...) is the caller's decision.

use std::collections::HashSet;

use super::arena::{ExprArena, ExprId, Node, Symbol, UnaryOp};
use super::diff::derivative;

/// The solution `s = value` of an equation linear in `s`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LinearSolution {
    /// `-(e with s := 0) / coefficient`.
    pub value: ExprId,
    /// `∂e/∂s`, free of `s`; the value divides by it.
    pub coefficient: ExprId,
}

/// If `e` (meaning the equation `e = 0`) is linear in `s` -- the coefficient `a = ∂e/∂s` does not
/// depend on `s`, is not structurally zero, and `s` occurs neither in an `if` condition nor under
/// `sign()` -- returns `s = -(e with s := 0) / a` and `a`. Otherwise `None`.
pub fn solve_linear(arena: &mut ExprArena, e: ExprId, s: Symbol) -> Option<LinearSolution> {
    if hidden_dependence(arena, e, s) {
        return None;
    }
    let coefficient = derivative(arena, e, s);
    if arena.is_const(coefficient, 0.0) || arena.depends_on(coefficient, s) {
        return None;
    }
    let zero = arena.constant(0.0);
    let rest = arena.substitute(e, &mut |t| (t == s).then_some(zero));
    let minus_rest = arena.neg(rest);
    let value = arena.div(minus_rest, coefficient);
    Some(LinearSolution { value, coefficient })
}

/// Whether `s` occurs in a place where [`derivative`] does not see it: an `if` condition or the
/// argument of `sign()`. One forward sweep marks the nodes that depend on `s` (children come
/// first), so the check is linear in the size of `e`.
fn hidden_dependence(arena: &ExprArena, e: ExprId, s: Symbol) -> bool {
    let mut dep: HashSet<ExprId> = HashSet::new();
    for id in arena.reachable(&[e]) {
        let node = arena.node(id);
        let hidden = match node {
            Node::If { lhs, rhs, .. } => dep.contains(&lhs) || dep.contains(&rhs),
            Node::Unary(UnaryOp::Sign, x) => dep.contains(&x),
            _ => false,
        };
        if hidden {
            return true;
        }
        if node == Node::Sym(s) || node.children().any(|c| dep.contains(&c)) {
            dep.insert(id);
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::arena::{CmpOp, IfKind};

    #[test]
    fn solves_a_product_with_a_parameter() {
        // x·p + 3 = 0  →  x = -3/p
        let mut a = ExprArena::new();
        let x = a.var(0);
        let p = a.param(0);
        let three = a.constant(3.0);
        let xp = a.mul(x, p);
        let e = a.add(xp, three);
        let sol = solve_linear(&mut a, e, Symbol::Var(0)).unwrap();
        assert_eq!(sol.coefficient, p);
        let m3 = a.constant(-3.0);
        assert_eq!(sol.value, a.div(m3, p));
        let v = a.eval(sol.value, &mut |_| 4.0);
        assert_eq!(v, -0.75);
    }

    #[test]
    fn solves_newtons_law_for_the_derivative() {
        // der(v)·m - f = 0  →  der(v) = f/m
        let mut a = ExprArena::new();
        let dv = a.der(0);
        let m = a.param(0);
        let f = a.var(1);
        let dm = a.mul(dv, m);
        let e = a.sub(dm, f);
        let sol = solve_linear(&mut a, e, Symbol::Der(0)).unwrap();
        assert_eq!(sol.value, a.div(f, m));
        assert_eq!(sol.coefficient, m);
    }

    #[test]
    fn solution_satisfies_the_equation() {
        // 2·(x - y)/q + sin(y)·x - if(y > 0, x, 3) = 0, linear in x with a y-dependent slope.
        let mut a = ExprArena::new();
        let (x, y, q) = (a.var(0), a.var(1), a.param(0));
        let (zero, two, three) = (a.constant(0.0), a.constant(2.0), a.constant(3.0));
        let d = a.sub(x, y);
        let t1 = a.mul(two, d);
        let t1 = a.div(t1, q);
        let sy = a.unary(UnaryOp::Sin, y);
        let t2 = a.mul(sy, x);
        let t3 = a.if_then_else(IfKind::Event, CmpOp::Gt, y, zero, x, three);
        let s = a.add(t1, t2);
        let e = a.sub(s, t3);
        let sol = solve_linear(&mut a, e, Symbol::Var(0)).unwrap();
        for yv in [-0.7, 0.4] {
            let xv = a.eval(sol.value, &mut |s| {
                if s == Symbol::Var(1) {
                    yv
                } else {
                    1.5
                }
            });
            let r = a.eval(e, &mut |s| match s {
                Symbol::Var(0) => xv,
                Symbol::Var(1) => yv,
                _ => 1.5,
            });
            assert!(r.abs() < 1e-14, "residual {r} at y = {yv}");
        }
    }

    #[test]
    fn refuses_nonlinear_and_hidden_dependence() {
        let mut a = ExprArena::new();
        let x = a.var(0);
        let y = a.var(1);
        let one = a.constant(1.0);
        let sx = a.unary(UnaryOp::Sin, x);
        assert_eq!(solve_linear(&mut a, sx, Symbol::Var(0)), None);
        let xx = a.mul(x, x);
        assert_eq!(solve_linear(&mut a, xx, Symbol::Var(0)), None);
        // x does not occur: nothing to solve for.
        assert_eq!(solve_linear(&mut a, y, Symbol::Var(0)), None);
        // sign(x) + x - 2 = 0 has derivative 1, but is not linear.
        let sg = a.unary(UnaryOp::Sign, x);
        let e = a.add(sg, x);
        let two = a.constant(2.0);
        let e = a.sub(e, two);
        assert_eq!(solve_linear(&mut a, e, Symbol::Var(0)), None);
        // if(x > 1, y, 2·y) - 1 = 0: x only in the condition.
        let y2 = a.mul(two, y);
        let f = a.if_then_else(IfKind::NoEvent, CmpOp::Gt, x, one, y, y2);
        let f = a.sub(f, one);
        assert_eq!(solve_linear(&mut a, f, Symbol::Var(0)), None);
        // abs and min are not linear either (their derivatives mention x).
        let ab = a.unary(UnaryOp::Abs, x);
        assert_eq!(solve_linear(&mut a, ab, Symbol::Var(0)), None);
        let mn = a.binary(crate::expr::BinaryOp::Min, x, y);
        assert_eq!(solve_linear(&mut a, mn, Symbol::Var(0)), None);
    }
}
