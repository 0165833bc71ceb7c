//! Tests of dimension inference. Symbols: Var(0) = position x [m], Var(1) = velocity v [m/s],
//! Param(0) = mass m [kg], Param(1) = time constant tau [s], Param(2) = ratio k [1],
//! Param(3) = area a [m²].

use super::*;
use crate::expr::{CmpOp, IfKind};

const X: u32 = 0;
const V: u32 = 1;

fn dims(s: Symbol) -> Dimension {
    match s {
        Symbol::Var(0) => Dimension::LENGTH,
        Symbol::Var(1) => Dimension::VELOCITY,
        Symbol::Param(0) => Dimension::MASS,
        Symbol::Param(1) => Dimension::TIME,
        Symbol::Param(3) => Dimension::LENGTH.powi(2),
        _ => Dimension::NONE,
    }
}

fn known(arena: &ExprArena, e: ExprId) -> Dimension {
    match infer(arena, e, &dims) {
        Ok(Dim::Known(d)) => d,
        other => panic!("expected a known dimension, got {other:?}"),
    }
}

fn error(arena: &ExprArena, e: ExprId) -> DimError {
    match infer(arena, e, &dims) {
        Err(err) => err,
        Ok(d) => panic!("expected a dimension error, got {d:?}"),
    }
}

#[test]
fn adding_velocity_to_length_names_both() {
    let mut a = ExprArena::new();
    let (x, v) = (a.var(X), a.var(V));
    let sum = a.add(v, x);
    let err = error(&a, sum);
    assert_eq!(err.node, sum);
    assert_eq!(err.context, DimContext::Sum);
    let pair = (err.left, err.right);
    assert!(
        pair == (Dimension::VELOCITY, Dimension::LENGTH)
            || pair == (Dimension::LENGTH, Dimension::VELOCITY)
    );
    let msg = err.to_string();
    assert!(msg.contains("m/s") && msg.contains(" m"), "{msg}");
    // The error is found deep inside a larger expression too, and points at the sum.
    let s = a.unary(UnaryOp::Abs, sum);
    let m = a.param(0);
    let big = a.mul(m, s);
    assert_eq!(error(&a, big).node, sum);
}

#[test]
fn kinetic_energy_is_joules() {
    let mut a = ExprArena::new();
    let (m, v) = (a.param(0), a.var(V));
    let half = a.constant(0.5);
    let two = a.constant(2.0);
    let v2 = a.pow(v, two);
    let mv2 = a.mul(m, v2);
    let ke = a.mul(half, mv2);
    assert_eq!(known(&a, ke), Dimension::ENERGY);
    // The same through v*v and a division by the literal 2.
    let vv = a.mul(v, v);
    let mvv = a.mul(m, vv);
    let ke2 = a.div(mvv, two);
    assert_eq!(known(&a, ke2), Dimension::ENERGY);
}

#[test]
fn transcendental_functions_need_dimensionless_arguments() {
    let mut a = ExprArena::new();
    let x = a.var(X);
    let s = a.unary(UnaryOp::Sin, x);
    let err = error(&a, s);
    assert_eq!(
        err.context,
        DimContext::FunctionArgument { function: "sin" }
    );
    assert_eq!((err.left, err.right), (Dimension::LENGTH, Dimension::NONE));
    assert_eq!(err.node, s);
    // sin(k) and exp(t / tau) are fine and dimensionless.
    let k = a.param(2);
    let sk = a.unary(UnaryOp::Sin, k);
    assert_eq!(known(&a, sk), Dimension::NONE);
    let (t, tau) = (a.time(), a.param(1));
    let ratio = a.div(t, tau);
    let e = a.unary(UnaryOp::Exp, ratio);
    assert_eq!(known(&a, e), Dimension::NONE);
    // log of a length is wrong too.
    let l = a.unary(UnaryOp::Ln, x);
    assert_eq!(
        error(&a, l).context,
        DimContext::FunctionArgument { function: "log" }
    );
}

#[test]
fn literals_take_the_dimension_of_their_context() {
    let mut a = ExprArena::new();
    let x = a.var(X);
    let one = a.constant(1.0);
    let s = a.add(one, x);
    assert_eq!(known(&a, s), Dimension::LENGTH);
    // A purely literal expression is a wildcard.
    assert_eq!(infer(&a, one, &dims), Ok(Dim::Wildcard));
    // if t > 1 then 3 else 0: a wildcard, so it can be a velocity.
    let (t, three, zero) = (a.time(), a.constant(3.0), a.constant(0.0));
    let step = a.if_then_else(IfKind::Event, CmpOp::Gt, t, one, three, zero);
    assert_eq!(infer(&a, step, &dims), Ok(Dim::Wildcard));
    let v = a.var(V);
    assert_eq!(check_equation(&a, v, step, &dims), Ok(()));
    // But 2*x is a length, so 2*x + v fails.
    let two = a.constant(2.0);
    let tx = a.mul(two, x);
    let bad = a.add(tx, v);
    assert_eq!(error(&a, bad).context, DimContext::Sum);
    // 1/tau is a frequency.
    let tau = a.param(1);
    let inv = a.div(one, tau);
    assert_eq!(known(&a, inv), Dimension::FREQUENCY);
}

#[test]
fn square_roots_and_constant_powers() {
    let mut a = ExprArena::new();
    let area = a.param(3);
    let r = a.unary(UnaryOp::Sqrt, area);
    assert_eq!(known(&a, r), Dimension::LENGTH);
    let x = a.var(X);
    let x2 = a.mul(x, x);
    let r2 = a.unary(UnaryOp::Sqrt, x2);
    assert_eq!(known(&a, r2), Dimension::LENGTH);
    // sqrt(m) is m^(1/2), and squaring it gives m back.
    let rx = a.unary(UnaryOp::Sqrt, x);
    let half = Dimension::LENGTH.sqrt().unwrap_or(Dimension::NONE);
    assert_eq!(known(&a, rx), half);
    // x^1.5 and x^(-1/3) are exact rationals.
    let c = a.constant(1.5);
    let p = a.pow(x, c);
    assert_eq!(
        known(&a, p),
        Dimension::LENGTH.pow_ratio(3, 2).unwrap_or(Dimension::NONE)
    );
    let third = a.constant(-1.0 / 3.0);
    let p = a.pow(x, third);
    assert_eq!(
        known(&a, p),
        Dimension::LENGTH
            .pow_ratio(-1, 3)
            .unwrap_or(Dimension::NONE)
    );
    // x^0.3 is not a multiple of 1/12.
    let c = a.constant(0.3);
    let p = a.pow(x, c);
    let err = error(&a, p);
    assert_eq!(err.context, DimContext::FractionalPower { exponent: 0.3 });
    assert_eq!(err.left, Dimension::LENGTH);
    // x^k with k a parameter: no fixed dimension.
    let k = a.param(2);
    let p = a.pow(x, k);
    assert_eq!(error(&a, p).context, DimContext::VariableExponent);
    // 2^k and k^k are dimensionless; x^tau has a dimensional exponent.
    let two = a.constant(2.0);
    let p = a.pow(two, k);
    assert_eq!(known(&a, p), Dimension::NONE);
    let tau = a.param(1);
    let p = a.pow(k, tau);
    let err = error(&a, p);
    assert_eq!(err.context, DimContext::PowerExponent);
    assert_eq!(err.left, Dimension::TIME);
}

#[test]
fn derivatives_time_and_equations() {
    let mut a = ExprArena::new();
    // der(x) = v holds; der(v) = x does not (m/s² vs m).
    let (dx, v) = (a.der(X), a.var(V));
    assert_eq!(check_equation(&a, dx, v, &dims), Ok(()));
    let (dv, x) = (a.der(V), a.var(X));
    let err = check_equation(&a, dv, x, &dims).err();
    let err = err.unwrap_or_else(|| panic!("der(v) = x should fail"));
    assert_eq!(err.context, DimContext::Equation);
    assert_eq!(
        (err.left, err.right),
        (Dimension::ACCELERATION, Dimension::LENGTH)
    );
    assert_eq!(err.node, dv);
    // x = v * time holds.
    let t = a.time();
    let vt = a.mul(v, t);
    assert_eq!(check_equation(&a, x, vt, &dims), Ok(()));
}

#[test]
fn min_max_if_atan2_sign_and_abs() {
    let mut a = ExprArena::new();
    let (x, v, tau) = (a.var(X), a.var(V), a.param(1));
    let mm = a.binary(BinaryOp::Max, x, v);
    assert_eq!(error(&a, mm).context, DimContext::MinMax);
    let vt = a.mul(v, tau);
    let ok = a.binary(BinaryOp::Min, x, vt);
    assert_eq!(known(&a, ok), Dimension::LENGTH);
    let ang = a.binary(BinaryOp::Atan2, x, vt);
    assert_eq!(known(&a, ang), Dimension::NONE);
    let bad = a.binary(BinaryOp::Atan2, x, v);
    assert_eq!(
        error(&a, bad).context,
        DimContext::FunctionArgument { function: "atan2" }
    );
    let zero = a.constant(0.0);
    let cmp = a.if_then_else(IfKind::NoEvent, CmpOp::Lt, x, v, x, zero);
    assert_eq!(error(&a, cmp).context, DimContext::Comparison);
    let branches = a.if_then_else(IfKind::Event, CmpOp::Lt, x, zero, x, v);
    let err = error(&a, branches);
    assert_eq!(err.context, DimContext::IfBranches);
    assert_eq!(
        (err.left, err.right),
        (Dimension::LENGTH, Dimension::VELOCITY)
    );
    let sg = a.unary(UnaryOp::Sign, v);
    assert_eq!(known(&a, sg), Dimension::NONE);
    let ab = a.unary(UnaryOp::Abs, v);
    assert_eq!(known(&a, ab), Dimension::VELOCITY);
    let ng = a.neg(v);
    assert_eq!(known(&a, ng), Dimension::VELOCITY);
}

#[test]
fn deep_expressions_do_not_overflow_the_stack() {
    let mut a = ExprArena::new();
    let x = a.var(X);
    let mut e = x;
    for i in 0..100_000 {
        let c = a.constant(f64::from(i) + 0.5);
        let t = a.mul(c, x);
        e = a.add(e, t);
    }
    assert_eq!(known(&a, e), Dimension::LENGTH);
}

#[test]
fn a_checker_shares_work_across_equations_and_agrees_with_infer() {
    let mut a = ExprArena::new();
    let (x, v, m, tau) = (a.var(X), a.var(V), a.param(0), a.param(1));
    let (dx, dv) = (a.der(X), a.der(V));
    let vt = a.mul(v, tau);
    let shared = a.add(x, vt); // m, used by all three equations below
    let over_tau = a.div(shared, tau); // m/s
    let mv = a.mul(m, v);
    let bad = a.add(mv, shared); // kg*m/s + m
    let mut checker = DimChecker::new(&a, &dims);
    assert_eq!(checker.check_equation(dx, over_tau), Ok(()));
    let err = checker.check_equation(dv, bad).err();
    assert_eq!(
        err.map(|e| (e.node, e.context)),
        Some((bad, DimContext::Sum))
    );
    // The failure does not poison later checks; results match the free functions.
    let over_tau2 = a.div(over_tau, tau);
    let mut checker = DimChecker::new(&a, &dims);
    assert_eq!(checker.check_equation(dx, over_tau), Ok(()));
    assert!(checker.check_equation(dv, bad).is_err());
    assert_eq!(checker.check_equation(dv, over_tau2), Ok(()));
    for e in [shared, over_tau, over_tau2, mv] {
        assert_eq!(checker.infer(e), infer(&a, e, &dims));
    }
    assert_eq!(
        checker.infer(over_tau2),
        Ok(Dim::Known(Dimension::ACCELERATION))
    );
}
