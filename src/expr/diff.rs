//! Symbolic differentiation on the arena.
//!
//! Three entry points:
//! - [`derivative`]: forward mode, one symbol at a time (`d e / d s`).
//! - [`partials`]: reverse accumulation, every first partial of one expression in one backward
//!   sweep over its reachable nodes (decreasing id order, so each node's adjoint is complete
//!   before it is pushed to its children). This is what the Jacobian builder wants: one sweep per
//!   residual instead of one forward pass per unknown.
//! - [`time_derivative`]: `d e / dt` by the chain rule through the variables, used for `der(expr)`
//!   in model text and by index reduction.
//!
//! Both modes use the same local rule for each operator (`chain`), so they agree by
//! construction up to the order of the sums. Results go through the arena constructors, which
//! fold constants and drop `· 0`, `+ 0`, `· 1`; zero partials are recognised structurally (the
//! constant `0`) and never materialise garbage nodes.
//!
//! Non-smooth functions: `abs` differentiates to `sign(x)·dx`, `sign` to 0, `min`/`max` to a
//! `noevent` switch between the branch derivatives (the switch of `min` itself is not
//! event-guarded, so its derivative need not be either), and an `if` to an `if` with the same
//! condition and differentiated branches (the condition is piecewise constant).

use std::collections::HashMap;

use super::arena::{BinaryOp, CmpOp, ExprArena, ExprId, IfKind, Node, Symbol, UnaryOp};

/// Why a derivative could not be formed.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DiffError {
    /// `der()` of an expression that already contains `der(v)`: the model would need second
    /// derivatives, which the engine does not represent (rewrite with an extra variable).
    #[error(
        "der() of an expression that already contains der() of variable {var}: \
         second derivatives are not supported (introduce a variable for the first derivative)"
    )]
    SecondDerivative {
        /// The variable whose derivative appears inside the differentiated expression.
        var: u32,
    },
}

/// `d e / d wrt`, symbolic, forward mode, memoised within the call; the result is simplified by
/// the arena constructors. Every symbol other than `wrt` (including `Der` and `Time`) is treated
/// as independent of `wrt`.
pub fn derivative(arena: &mut ExprArena, e: ExprId, wrt: Symbol) -> ExprId {
    let zero = arena.constant(0.0);
    let one = arena.constant(1.0);
    let mut d: HashMap<ExprId, ExprId> = HashMap::new();
    for id in arena.reachable(&[e]) {
        let node = arena.node(id);
        let dn = match node {
            Node::Const(_) => zero,
            Node::Sym(s) => {
                if s == wrt {
                    one
                } else {
                    zero
                }
            }
            Node::Unary(_, x) => {
                let dx = d[&x];
                if dx == zero {
                    zero
                } else {
                    chain(arena, node, id, 0, dx)
                }
            }
            Node::Binary(op @ (BinaryOp::Min | BinaryOp::Max), a, b) => {
                let (da, db) = (d[&a], d[&b]);
                if da == zero && db == zero {
                    zero
                } else {
                    arena.if_then_else(IfKind::NoEvent, min_max_cmp(op), a, b, da, db)
                }
            }
            Node::Binary(_, a, b) => {
                let (da, db) = (d[&a], d[&b]);
                let ta = if da == zero {
                    zero
                } else {
                    chain(arena, node, id, 0, da)
                };
                let tb = if db == zero {
                    zero
                } else {
                    chain(arena, node, id, 1, db)
                };
                arena.add(ta, tb)
            }
            Node::If {
                kind,
                cmp,
                lhs,
                rhs,
                then,
                otherwise,
            } => {
                let (dt, de) = (d[&then], d[&otherwise]);
                arena.if_then_else(kind, cmp, lhs, rhs, dt, de)
            }
        };
        d.insert(id, dn);
    }
    d[&e]
}

/// All first partials of `e` at once by symbolic reverse accumulation (one backward sweep over
/// the reachable nodes in decreasing id order). Returns `(symbol, d e / d symbol)` for every
/// symbol with a structurally non-zero partial, sorted by symbol. Agrees numerically with
/// [`derivative`] for every symbol (tested).
pub fn partials(arena: &mut ExprArena, e: ExprId) -> Vec<(Symbol, ExprId)> {
    let zero = arena.constant(0.0);
    let one = arena.constant(1.0);
    let order = arena.reachable(&[e]);
    let mut adj: HashMap<ExprId, ExprId> = HashMap::with_capacity(order.len());
    adj.insert(e, one);
    let mut out = Vec::new();
    for &id in order.iter().rev() {
        let Some(&a) = adj.get(&id) else { continue };
        if a == zero {
            continue;
        }
        let node = arena.node(id);
        match node {
            Node::Const(_) => {}
            Node::Sym(s) => out.push((s, a)),
            Node::Unary(_, x) => {
                if arena.as_const(x).is_none() {
                    let t = chain(arena, node, id, 0, a);
                    accumulate(arena, &mut adj, x, t);
                }
            }
            Node::Binary(op @ (BinaryOp::Min | BinaryOp::Max), p, q) => {
                let cmp = min_max_cmp(op);
                let tp = arena.if_then_else(IfKind::NoEvent, cmp, p, q, a, zero);
                let tq = arena.if_then_else(IfKind::NoEvent, cmp, p, q, zero, a);
                accumulate(arena, &mut adj, p, tp);
                accumulate(arena, &mut adj, q, tq);
            }
            Node::Binary(_, p, q) => {
                // `p == q` (e.g. `x * x`) visits the child twice, which sums both contributions.
                for (k, c) in [(0, p), (1, q)] {
                    if arena.as_const(c).is_none() {
                        let t = chain(arena, node, id, k, a);
                        accumulate(arena, &mut adj, c, t);
                    }
                }
            }
            Node::If {
                kind,
                cmp,
                lhs,
                rhs,
                then,
                otherwise,
            } => {
                let tt = arena.if_then_else(kind, cmp, lhs, rhs, a, zero);
                let to = arena.if_then_else(kind, cmp, lhs, rhs, zero, a);
                accumulate(arena, &mut adj, then, tt);
                accumulate(arena, &mut adj, otherwise, to);
            }
        }
    }
    out.sort_by_key(|&(s, _)| s);
    out
}

/// Total time derivative `d e / dt = Σ_v (∂e/∂v)·der(v) + ∂e/∂time`. Parameters are constant
/// during a simulation and contribute nothing.
///
/// # Errors
/// [`DiffError::SecondDerivative`] if `e` already contains `der(v)` for some `v`.
pub fn time_derivative(arena: &mut ExprArena, e: ExprId) -> Result<ExprId, DiffError> {
    if let Some(v) = arena.symbols(e).into_iter().find_map(|s| match s {
        Symbol::Der(v) => Some(v),
        _ => None,
    }) {
        return Err(DiffError::SecondDerivative { var: v });
    }
    let mut terms = Vec::new();
    for (s, p) in partials(arena, e) {
        match s {
            Symbol::Time => terms.push(p),
            Symbol::Var(v) => {
                let dv = arena.der(v);
                terms.push(arena.mul(p, dv));
            }
            Symbol::Param(_) | Symbol::Disc(_) | Symbol::Der(_) => {}
        }
    }
    Ok(arena.sum(terms))
}

/// Adds `t` to the adjoint of `c` (skipping structural zeros).
fn accumulate(arena: &mut ExprArena, adj: &mut HashMap<ExprId, ExprId>, c: ExprId, t: ExprId) {
    if arena.is_const(t, 0.0) {
        return;
    }
    let new = match adj.get(&c) {
        Some(&old) => arena.add(old, t),
        None => t,
    };
    adj.insert(c, new);
}

/// The comparison under which `min`/`max` picks its first operand.
fn min_max_cmp(op: BinaryOp) -> CmpOp {
    if op == BinaryOp::Max {
        CmpOp::Ge
    } else {
        CmpOp::Le
    }
}

/// The local chain rule: `(∂ node / ∂ child_k) · t`, where `id` is the node itself (reused where
/// the derivative mentions the function's own value, e.g. `exp`, `sqrt`, `tan`, `tanh`).
///
/// Not used for `min`, `max` and `if`, whose derivatives are switches handled by the callers.
fn chain(arena: &mut ExprArena, node: Node, id: ExprId, k: usize, t: ExprId) -> ExprId {
    match node {
        Node::Unary(op, x) => chain_unary(arena, op, x, id, t),
        Node::Binary(op, a, b) => chain_binary(arena, op, a, b, id, k, t),
        // Leaves have no children, and `if` is handled by the callers.
        Node::Const(_) | Node::Sym(_) | Node::If { .. } => arena.constant(0.0),
    }
}

fn chain_unary(arena: &mut ExprArena, op: UnaryOp, x: ExprId, n: ExprId, t: ExprId) -> ExprId {
    let one = arena.constant(1.0);
    let two = arena.constant(2.0);
    match op {
        UnaryOp::Neg => arena.neg(t),
        UnaryOp::Sqrt => {
            // d sqrt(x) = dx / (2 sqrt(x))
            let den = arena.mul(two, n);
            arena.div(t, den)
        }
        UnaryOp::Exp => arena.mul(n, t),
        UnaryOp::Ln => arena.div(t, x),
        UnaryOp::Sin => {
            let c = arena.unary(UnaryOp::Cos, x);
            arena.mul(c, t)
        }
        UnaryOp::Cos => {
            let s = arena.unary(UnaryOp::Sin, x);
            let st = arena.mul(s, t);
            arena.neg(st)
        }
        UnaryOp::Tan => {
            // d tan(x) = (1 + tan²x) dx
            let sq = arena.pow(n, two);
            let f = arena.add(one, sq);
            arena.mul(f, t)
        }
        UnaryOp::Asin | UnaryOp::Acos => {
            // d asin(x) = dx / sqrt(1 - x²) = -d acos(x)
            let sq = arena.pow(x, two);
            let r = arena.sub(one, sq);
            let den = arena.unary(UnaryOp::Sqrt, r);
            let q = arena.div(t, den);
            if op == UnaryOp::Acos {
                arena.neg(q)
            } else {
                q
            }
        }
        UnaryOp::Atan => {
            let sq = arena.pow(x, two);
            let den = arena.add(one, sq);
            arena.div(t, den)
        }
        UnaryOp::Sinh => {
            let c = arena.unary(UnaryOp::Cosh, x);
            arena.mul(c, t)
        }
        UnaryOp::Cosh => {
            let s = arena.unary(UnaryOp::Sinh, x);
            arena.mul(s, t)
        }
        UnaryOp::Tanh => {
            // d tanh(x) = (1 - tanh²x) dx
            let sq = arena.pow(n, two);
            let f = arena.sub(one, sq);
            arena.mul(f, t)
        }
        UnaryOp::Abs => {
            let s = arena.unary(UnaryOp::Sign, x);
            arena.mul(s, t)
        }
        UnaryOp::Sign => arena.constant(0.0),
    }
}

fn chain_binary(
    arena: &mut ExprArena,
    op: BinaryOp,
    a: ExprId,
    b: ExprId,
    n: ExprId,
    k: usize,
    t: ExprId,
) -> ExprId {
    let two = arena.constant(2.0);
    match (op, k) {
        (BinaryOp::Add, _) | (BinaryOp::Sub, 0) => t,
        (BinaryOp::Sub, _) => arena.neg(t),
        (BinaryOp::Mul, 0) => arena.mul(t, b),
        (BinaryOp::Mul, _) => arena.mul(a, t),
        (BinaryOp::Div, 0) => arena.div(t, b),
        (BinaryOp::Div, _) => {
            // d(a/b)/db = -(a/b)/b
            let nt = arena.mul(n, t);
            let q = arena.div(nt, b);
            arena.neg(q)
        }
        (BinaryOp::Pow, 0) => {
            if let Some(c) = arena.as_const(b) {
                // c · a^(c-1) · da
                let cm1 = arena.constant(c - 1.0);
                let p = arena.pow(a, cm1);
                let cc = arena.constant(c);
                let f = arena.mul(cc, p);
                arena.mul(f, t)
            } else {
                // a^b · b · da / a
                let nb = arena.mul(n, b);
                let f = arena.div(nb, a);
                arena.mul(f, t)
            }
        }
        (BinaryOp::Pow, _) => {
            // a^b · ln(a) · db
            let l = arena.unary(UnaryOp::Ln, a);
            let f = arena.mul(n, l);
            arena.mul(f, t)
        }
        (BinaryOp::Atan2, _) => {
            // atan2(y, x): d = (x dy - y dx) / (x² + y²)
            let (y, x) = (a, b);
            let x2 = arena.pow(x, two);
            let y2 = arena.pow(y, two);
            let r2 = arena.add(x2, y2);
            if k == 0 {
                let xt = arena.mul(x, t);
                arena.div(xt, r2)
            } else {
                let yt = arena.mul(y, t);
                let q = arena.div(yt, r2);
                arena.neg(q)
            }
        }
        // Switches; handled by the callers.
        (BinaryOp::Min | BinaryOp::Max, _) => arena.constant(0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn at(arena: &ExprArena, e: ExprId, x: f64, y: f64, p: f64) -> f64 {
        arena.eval(e, &mut |s| match s {
            Symbol::Var(0) => x,
            Symbol::Var(1) => y,
            Symbol::Param(0) => p,
            Symbol::Time => 0.25,
            _ => f64::NAN,
        })
    }

    /// A random expression over x = Var(0), y = Var(1), p = Param(0), built so that every
    /// function is applied inside its smooth domain (log/sqrt of `g² + 1`, asin of `sin(g)/2`,
    /// division by `g² + 1`, ...). Kinks (abs, min, max, if) are tested separately at points
    /// away from their switches.
    #[derive(Clone, Debug)]
    enum Ast {
        Leaf(u8),
        Const(f64),
        Un(u8, Box<Ast>),
        Bin(u8, Box<Ast>, Box<Ast>),
    }

    fn ast() -> impl Strategy<Value = Ast> {
        let leaf = prop_oneof![
            (0u8..3).prop_map(Ast::Leaf),
            prop::sample::select(vec![-2.0, -0.5, 0.5, 1.0, 3.0]).prop_map(Ast::Const),
        ];
        leaf.prop_recursive(4, 24, 2, |inner| {
            prop_oneof![
                (0u8..14, inner.clone()).prop_map(|(k, a)| Ast::Un(k, Box::new(a))),
                (0u8..8, inner.clone(), inner).prop_map(|(k, a, b)| Ast::Bin(
                    k,
                    Box::new(a),
                    Box::new(b)
                )),
            ]
        })
    }

    fn build(arena: &mut ExprArena, t: &Ast) -> ExprId {
        let one = arena.constant(1.0);
        let half = arena.constant(0.5);
        let two = arena.constant(2.0);
        match t {
            Ast::Leaf(0) => arena.var(0),
            Ast::Leaf(1) => arena.var(1),
            Ast::Leaf(_) => arena.param(0),
            Ast::Const(c) => arena.constant(*c),
            Ast::Un(k, a) => {
                let g = build(arena, a);
                let g2p1 = {
                    let sq = arena.pow(g, two);
                    arena.add(sq, one)
                };
                let sin_g = arena.unary(UnaryOp::Sin, g);
                let half_sin = arena.mul(half, sin_g);
                let two_plus_sin = arena.add(two, sin_g);
                let (op, arg) = match k {
                    0 => (UnaryOp::Neg, g),
                    1 => (UnaryOp::Sqrt, g2p1),
                    2 => (UnaryOp::Exp, sin_g),
                    3 => (UnaryOp::Ln, g2p1),
                    4 => (UnaryOp::Sin, g),
                    5 => (UnaryOp::Cos, g),
                    6 => (UnaryOp::Tan, half_sin),
                    7 => (UnaryOp::Asin, half_sin),
                    8 => (UnaryOp::Acos, half_sin),
                    9 => (UnaryOp::Atan, g),
                    10 => (UnaryOp::Sinh, sin_g),
                    11 => (UnaryOp::Cosh, sin_g),
                    12 => (UnaryOp::Tanh, g),
                    _ => (UnaryOp::Abs, two_plus_sin),
                };
                arena.unary(op, arg)
            }
            Ast::Bin(k, a, b) => {
                let (ga, gb) = (build(arena, a), build(arena, b));
                let sq = arena.pow(gb, two);
                let gb2p1 = arena.add(sq, one);
                let sqa = arena.pow(ga, two);
                let ga2p1 = arena.add(sqa, one);
                match k {
                    0 => arena.add(ga, gb),
                    1 => arena.sub(ga, gb),
                    2 => arena.mul(ga, gb),
                    3 => arena.div(ga, gb2p1),
                    4 => {
                        let c = arena.constant(-1.5);
                        arena.pow(ga2p1, c)
                    }
                    5 => arena.pow(ga, two),
                    6 => {
                        let e = arena.unary(UnaryOp::Sin, gb);
                        arena.pow(ga2p1, e)
                    }
                    _ => arena.binary(BinaryOp::Atan2, ga, gb2p1),
                }
            }
        }
    }

    /// Five-point central difference of `f` at `v` with step `h`: truncation error
    /// `h⁴ f⁽⁵⁾ / 30`, rounding error about `1.5 ε |f| / h`.
    fn fd5(f: &impl Fn(f64) -> f64, v: f64, h: f64) -> f64 {
        (f(v - 2.0 * h) - 8.0 * f(v - h) + 8.0 * f(v + h) - f(v + 2.0 * h)) / (12.0 * h)
    }

    /// A finite-difference derivative and a bound on its own error. With h = 1e-3 rounding is
    /// ≈ 3e-13·|f|; the truncation error of the h/2 estimate is 1/16 of the h one, so the
    /// difference of the two bounds it (Richardson). That matters only for the rare generated
    /// expressions that oscillate fast (sin of a large argument), where `f⁽⁵⁾` is huge.
    fn fd(f: impl Fn(f64) -> f64, v: f64) -> (f64, f64) {
        let (a, b) = (fd5(&f, v, 1e-3), fd5(&f, v, 5e-4));
        (b, (a - b).abs())
    }

    /// Relative agreement to 1e-6 of the larger of 1, |f| and |f'| (so a derivative that is
    /// tiny next to the function's value is compared on the scale of the rounding in `f`),
    /// widened by the finite difference's own error estimate.
    fn close(sym: f64, (num, err): (f64, f64), scale: f64) -> bool {
        (sym - num).abs() <= 1e-6 * scale.max(sym.abs()).max(1.0) + 2.0 * err
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]
        #[test]
        fn derivative_and_partials_match_finite_differences(
            t in ast(),
            x in -1.5f64..1.5,
            y in -1.5f64..1.5,
            p in -1.5f64..1.5,
        ) {
            let mut arena = ExprArena::new();
            let e = build(&mut arena, &t);
            let f0 = at(&arena, e, x, y, p);
            prop_assume!(f0.is_finite());
            let parts = partials(&mut arena, e);
            let syms = [Symbol::Var(0), Symbol::Var(1), Symbol::Param(0)];
            for (i, &s) in syms.iter().enumerate() {
                let d = derivative(&mut arena, e, s);
                let num = fd(
                    |v| {
                        let mut q = [x, y, p];
                        q[i] = v;
                        at(&arena, e, q[0], q[1], q[2])
                    },
                    [x, y, p][i],
                );
                let dv = at(&arena, d, x, y, p);
                prop_assert!(close(dv, num, f0.abs()), "{s:?}: symbolic {dv} vs FD {num:?}");
                let rv = parts
                    .iter()
                    .find(|(ps, _)| *ps == s)
                    .map_or(0.0, |&(_, pe)| at(&arena, pe, x, y, p));
                prop_assert!(close(rv, num, f0.abs()), "{s:?}: reverse {rv} vs FD {num:?}");
                // A structurally zero forward derivative means no entry from `partials`.
                if arena.is_const(d, 0.0) {
                    prop_assert!(parts.iter().all(|(ps, _)| *ps != s));
                }
            }
            prop_assert!(parts.windows(2).all(|w| w[0].0 < w[1].0), "sorted, no duplicates");
        }
    }

    #[test]
    fn elementary_rules_give_known_values() {
        let mut a = ExprArena::new();
        let x = a.var(0);
        let y = a.var(1);
        let three = a.constant(3.0);
        // d/dx x^3 = 3x^2 = 12 at x = 2.
        let cube = a.pow(x, three);
        let d = derivative(&mut a, cube, Symbol::Var(0));
        assert_eq!(at(&a, d, 2.0, 0.0, 0.0), 12.0);
        // d/dy x^y = x^y ln x = 8 ln 2 at (2, 3).
        let g = a.pow(x, y);
        let d = derivative(&mut a, g, Symbol::Var(1));
        assert!((at(&a, d, 2.0, 3.0, 0.0) - 8.0 * 2f64.ln()).abs() < 1e-14);
        // atan2(y, x) at (x, y) = (1, 1): d/dx = -1/2, d/dy = 1/2.
        let th = a.binary(BinaryOp::Atan2, y, x);
        let dx = derivative(&mut a, th, Symbol::Var(0));
        let dy = derivative(&mut a, th, Symbol::Var(1));
        assert_eq!(at(&a, dx, 1.0, 1.0, 0.0), -0.5);
        assert_eq!(at(&a, dy, 1.0, 1.0, 0.0), 0.5);
        // d/dx tan x = 1/cos^2 x.
        let tn = a.unary(UnaryOp::Tan, x);
        let d = derivative(&mut a, tn, Symbol::Var(0));
        assert!((at(&a, d, 0.7, 0.0, 0.0) - 1.0 / 0.7f64.cos().powi(2)).abs() < 1e-14);
        // The derivative of a constant, of another symbol and of sign() are structural zeros.
        let s = a.unary(UnaryOp::Sign, x);
        let ds = derivative(&mut a, s, Symbol::Var(0));
        let dyx = derivative(&mut a, y, Symbol::Var(0));
        assert!(a.is_const(ds, 0.0));
        assert!(a.is_const(dyx, 0.0));
        assert!(partials(&mut a, s).is_empty());
    }

    #[test]
    fn non_smooth_functions_switch_between_branch_derivatives() {
        let mut a = ExprArena::new();
        let x = a.var(0);
        let y = a.var(1);
        let ab = a.unary(UnaryOp::Abs, x);
        let d = derivative(&mut a, ab, Symbol::Var(0));
        assert_eq!(at(&a, d, -2.0, 0.0, 0.0), -1.0);
        assert_eq!(at(&a, d, 3.0, 0.0, 0.0), 1.0);
        // min(x, 2y): d/dx is 1 where x < 2y and 0 elsewhere; d/dy is the complement times 2.
        let two = a.constant(2.0);
        let y2 = a.mul(two, y);
        for op in [BinaryOp::Min, BinaryOp::Max] {
            let m = a.binary(op, x, y2);
            let dx = derivative(&mut a, m, Symbol::Var(0));
            let dy = derivative(&mut a, m, Symbol::Var(1));
            assert!(matches!(
                a.node(dx),
                Node::If {
                    kind: IfKind::NoEvent,
                    ..
                }
            ));
            let parts = partials(&mut a, m);
            let (lo, hi) = if op == BinaryOp::Min {
                (1.0, 0.0)
            } else {
                (0.0, 1.0)
            };
            for (xv, yv, ddx, ddy) in [(0.0, 1.0, lo, 2.0 * hi), (3.0, 1.0, hi, 2.0 * lo)] {
                assert_eq!(at(&a, dx, xv, yv, 0.0), ddx);
                assert_eq!(at(&a, dy, xv, yv, 0.0), ddy);
                assert_eq!(at(&a, parts[0].1, xv, yv, 0.0), ddx);
                assert_eq!(at(&a, parts[1].1, xv, yv, 0.0), ddy);
            }
        }
        // if(x > 0, x^2, -y): the condition is kept, the branches are differentiated.
        let zero = a.constant(0.0);
        let x2 = a.pow(x, two);
        let ny = a.neg(y);
        let f = a.if_then_else(IfKind::Event, CmpOp::Gt, x, zero, x2, ny);
        let dx = derivative(&mut a, f, Symbol::Var(0));
        let dy = derivative(&mut a, f, Symbol::Var(1));
        assert!(matches!(
            a.node(dx),
            Node::If {
                kind: IfKind::Event,
                cmp: CmpOp::Gt,
                ..
            }
        ));
        assert_eq!(at(&a, dx, 1.5, 7.0, 0.0), 3.0);
        assert_eq!(at(&a, dx, -1.5, 7.0, 0.0), 0.0);
        assert_eq!(at(&a, dy, 1.5, 7.0, 0.0), 0.0);
        assert_eq!(at(&a, dy, -1.5, 7.0, 0.0), -1.0);
        let parts = partials(&mut a, f);
        assert_eq!(parts.len(), 2);
        assert_eq!(at(&a, parts[0].1, 1.5, 7.0, 0.0), 3.0);
        assert_eq!(at(&a, parts[1].1, -1.5, 7.0, 0.0), -1.0);
    }

    #[test]
    fn partials_of_a_shared_square_count_both_factors() {
        let mut a = ExprArena::new();
        let x = a.var(0);
        let sq = a.mul(x, x);
        let parts = partials(&mut a, sq);
        assert_eq!(parts.len(), 1);
        assert_eq!(at(&a, parts[0].1, 3.0, 0.0, 0.0), 6.0);
    }

    #[test]
    fn time_derivative_applies_the_product_rule_through_der() {
        let mut a = ExprArena::new();
        let x = a.var(0);
        let y = a.var(1);
        let p = a.param(0);
        let t = a.time();
        // d/dt (x·y·p + sin(time)) = (der(x)·y + x·der(y))·p + cos(time)
        let xy = a.mul(x, y);
        let xyp = a.mul(xy, p);
        let st = a.unary(UnaryOp::Sin, t);
        let e = a.add(xyp, st);
        let d = time_derivative(&mut a, e).unwrap();
        let (xv, yv, pv, tv, dxv, dyv) = (1.5, -0.25, 2.0, 0.3, 0.7, -1.1);
        let got = a.eval(d, &mut |s| match s {
            Symbol::Var(0) => xv,
            Symbol::Var(1) => yv,
            Symbol::Der(0) => dxv,
            Symbol::Der(1) => dyv,
            Symbol::Param(0) => pv,
            Symbol::Time => tv,
            _ => f64::NAN,
        });
        let want = (dxv * yv + xv * dyv) * pv + f64::cos(tv);
        assert!((got - want).abs() < 1e-15, "{got} vs {want}");
        // der of a parameter or constant is zero; der of a variable is the Der leaf.
        let dp = time_derivative(&mut a, p).unwrap();
        assert!(a.is_const(dp, 0.0));
        let dx = time_derivative(&mut a, x).unwrap();
        assert_eq!(dx, a.der(0));
    }

    #[test]
    fn time_derivative_refuses_second_derivatives() {
        let mut a = ExprArena::new();
        let x = a.var(0);
        let dy = a.der(1);
        let e = a.mul(x, dy);
        assert_eq!(
            time_derivative(&mut a, e),
            Err(DiffError::SecondDerivative { var: 1 })
        );
    }
}
