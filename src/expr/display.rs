//! Printing expressions back as model text, with minimal parentheses.
//!
//! The output is in the grammar of [`parse`](super::parse) and round-trips: parsing the text
//! of a node with the same names gives back the same [`ExprId`] in the same arena (the parser
//! calls the same folding constructors on the same children, and hash-consing does the rest).
//! For that, the printer follows the parser's precedence exactly:
//!
//! | level | forms                          | operand rules                                   |
//! |-------|--------------------------------|-------------------------------------------------|
//! | 1     | `a + b`, `a - b`               | right operand at level ≥ 2 (left-associative)   |
//! | 2     | `a * b`, `a / b`               | right operand at level ≥ 3                      |
//! | 3     | `-x`, negative numbers         | operand at level ≥ 4 (`-x^2` is `-(x^2)`)       |
//! | 4     | `a ^ b`                        | base at level 5, exponent at level ≥ 4 (right-associative) |
//! | 5     | numbers ≥ 0, names, calls      |                                                 |
//!
//! A negated operand anywhere but first is parenthesised (`x * (-y)`, `x - (-3)`): the parser
//! would accept `x * -y`, but the parentheses read better.
//!
//! Numbers are printed with Rust's shortest round-trip formatting (plain for magnitudes in
//! `[1e-5, 1e16)`, exponent form such as `1e-20` otherwise), so they parse back to the same
//! `f64`. Non-finite constants (never produced by parsing or folding) print as expressions with
//! that value: `(1/0)`, `(-1/0)`, `sqrt(-1)`.
//!
//! The printer is iterative (an explicit work stack), so very deep expressions, such as long
//! left-nested sums, cannot overflow the call stack.
//!
//! The text is the expression's *tree*: a node shared by several parents (the arena is a DAG)
//! is printed at each use. After the reduction has substituted the solved unknowns, a quantity
//! at the end of a kinematic chain (the contact's penetration of a ball on the flexible club's
//! face, say) shares each joint's rotation among many products, and its tree grows
//! exponentially with the chain's length: 9.7 GB of text for one condition of the flexible
//! club's impact model. Messages therefore print with [`to_text_bounded`], which stops after a
//! given length, so its cost is bounded by that length and the expression's depth.

use super::arena::{BinaryOp, ExprArena, ExprId, IfKind, Node, Symbol, UnaryOp};

/// Prints `e` as model text with minimal parentheses.
///
/// `name` gives the text of each `Var` and `Param` symbol; `Der(v)` prints as
/// `der(<name of Var(v)>)` and `Time` as `time`.
pub fn to_text(arena: &ExprArena, e: ExprId, name: &dyn Fn(Symbol) -> String) -> String {
    print(arena, e, name, usize::MAX)
}

/// Longest expression text in a message, bytes: [`to_text_bounded`] stops there. Longer than
/// any condition or term written by hand in a model file, short enough to read in one line.
pub const MESSAGE_TEXT_MAX: usize = 200;

/// [`to_text`] for messages: the same text when it has at most `max_len` bytes; otherwise its
/// first `max_len` bytes (cut at a character boundary) followed by `…`, which no longer parses.
/// It stops printing there, so the cost is bounded even when the tree behind a shared
/// expression is astronomically long (see the module docs).
pub fn to_text_bounded(
    arena: &ExprArena,
    e: ExprId,
    name: &dyn Fn(Symbol) -> String,
    max_len: usize,
) -> String {
    print(arena, e, name, max_len)
}

/// The printer of [`to_text`], stopping (with `…`) once the text passes `max_len` bytes.
fn print(arena: &ExprArena, e: ExprId, name: &dyn Fn(Symbol) -> String, max_len: usize) -> String {
    let mut out = String::new();
    let mut stack = vec![Item::Expr {
        id: e,
        min: 0,
        first: true,
    }];
    while let Some(item) = stack.pop() {
        if out.len() > max_len {
            break;
        }
        match item {
            Item::Text(t) => out.push_str(t),
            Item::Owned(t) => out.push_str(&t),
            Item::Expr { id, min, first } => {
                let (level, negated) = level(arena, id);
                if level < min || (negated && !first) {
                    stack.push(Item::Text(")"));
                    stack.push(Item::Expr {
                        id,
                        min: 0,
                        first: true,
                    });
                    out.push('(');
                } else {
                    expand(arena, id, first, name, &mut out, &mut stack);
                }
            }
        }
    }
    if out.len() > max_len {
        let mut cut = max_len;
        while !out.is_char_boundary(cut) {
            cut -= 1;
        }
        out.truncate(cut);
        out.push('…');
    }
    out
}

/// Pending output: literal text, or an expression to print at a position.
enum Item {
    Text(&'static str),
    Owned(String),
    /// `min`: the lowest precedence level printable here without parentheses; `first`: whether
    /// the expression starts its parenthesised group (only there may it start with a minus).
    Expr {
        id: ExprId,
        min: u8,
        first: bool,
    },
}

fn sub(id: ExprId, min: u8, first: bool) -> Item {
    Item::Expr { id, min, first }
}

/// The precedence level of a node (see the module table) and whether its text starts with `-`.
fn level(arena: &ExprArena, id: ExprId) -> (u8, bool) {
    match arena.node(id) {
        Node::Binary(BinaryOp::Add | BinaryOp::Sub, ..) => (1, false),
        Node::Binary(BinaryOp::Mul | BinaryOp::Div, ..) => (2, false),
        Node::Unary(UnaryOp::Neg, _) => (3, true),
        Node::Binary(BinaryOp::Pow, ..) => (4, false),
        Node::Const(bits) => {
            let v = f64::from_bits(bits);
            if v.is_finite() && v < 0.0 {
                (3, true)
            } else {
                (5, false)
            }
        }
        _ => (5, false),
    }
}

/// Formats a finite, non-negative number so that it parses back to the same `f64`.
fn number(v: f64) -> String {
    if v == 0.0 {
        "0".to_owned()
    } else if (1e-5..1e16).contains(&v) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Writes the head of node `id` and pushes its operands (in reverse, so they pop in order).
/// `first`: whether `id` starts its parenthesised group, which its left operand inherits.
fn expand(
    arena: &ExprArena,
    id: ExprId,
    first: bool,
    name: &dyn Fn(Symbol) -> String,
    out: &mut String,
    stack: &mut Vec<Item>,
) {
    let mut push = |items: Vec<Item>| stack.extend(items.into_iter().rev());
    match arena.node(id) {
        Node::Const(bits) => {
            let v = f64::from_bits(bits);
            if v.is_nan() {
                out.push_str("sqrt(-1)");
            } else if v.is_infinite() {
                out.push_str(if v > 0.0 { "(1/0)" } else { "(-1/0)" });
            } else if v < 0.0 {
                out.push('-');
                out.push_str(&number(-v));
            } else {
                out.push_str(&number(v));
            }
        }
        Node::Sym(Symbol::Time) => out.push_str("time"),
        Node::Sym(Symbol::Der(v)) => {
            out.push_str("der(");
            out.push_str(&name(Symbol::Var(v)));
            out.push(')');
        }
        Node::Sym(s) => out.push_str(&name(s)),
        Node::Unary(UnaryOp::Neg, x) => {
            out.push('-');
            push(vec![sub(x, 4, false)]);
        }
        Node::Unary(op, x) => {
            out.push_str(op.name());
            out.push('(');
            push(vec![sub(x, 0, true), Item::Text(")")]);
        }
        Node::Binary(op, a, b) => {
            let (sym, left, right) = match op {
                BinaryOp::Add => (" + ", 1, 2),
                BinaryOp::Sub => (" - ", 1, 2),
                BinaryOp::Mul => (" * ", 2, 3),
                BinaryOp::Div => (" / ", 2, 3),
                BinaryOp::Pow => ("^", 5, 4),
                BinaryOp::Atan2 | BinaryOp::Min | BinaryOp::Max => {
                    out.push_str(match op {
                        BinaryOp::Atan2 => "atan2(",
                        BinaryOp::Min => "min(",
                        _ => "max(",
                    });
                    push(vec![
                        sub(a, 0, true),
                        Item::Text(", "),
                        sub(b, 0, true),
                        Item::Text(")"),
                    ]);
                    return;
                }
            };
            push(vec![
                sub(a, left, first),
                Item::Text(sym),
                sub(b, right, false),
            ]);
        }
        Node::If {
            kind,
            cmp,
            lhs,
            rhs,
            then,
            otherwise,
        } => {
            let noevent = kind == IfKind::NoEvent;
            out.push_str(if noevent { "if(noevent(" } else { "if(" });
            push(vec![
                sub(lhs, 0, true),
                Item::Owned(format!(" {} ", cmp.symbol())),
                sub(rhs, 0, true),
                Item::Text(if noevent { "), " } else { ", " }),
                sub(then, 0, true),
                Item::Text(", "),
                sub(otherwise, 0, true),
                Item::Text(")"),
            ]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::arena::CmpOp;
    use crate::expr::parse::{parse_expr, Span};
    use proptest::prelude::*;

    const NAMES: [&str; 5] = ["x", "y", "z", "p", "body.m"];

    fn name(s: Symbol) -> String {
        match s {
            Symbol::Var(i) => NAMES[i as usize].to_owned(),
            Symbol::Param(i) => NAMES[3 + i as usize].to_owned(),
            _ => unreachable!("to_text names only Var and Param"),
        }
    }

    fn resolve(n: &str, _: Span, arena: &mut ExprArena) -> Result<ExprId, String> {
        match NAMES.iter().position(|&m| m == n) {
            Some(i @ 0..=2) => Ok(arena.var(i as u32)),
            Some(i) => Ok(arena.param(i as u32 - 3)),
            None => Err("unknown".to_owned()),
        }
    }

    fn reprint(text: &str) -> String {
        let mut a = ExprArena::new();
        let e = parse_expr(text, &mut a, &mut resolve).unwrap();
        let out = to_text(&a, e, &name);
        let back = parse_expr(&out, &mut a, &mut resolve).unwrap();
        assert_eq!(back, e, "{text} -> {out}");
        out
    }

    #[test]
    fn minimal_parentheses() {
        let cases = [
            ("x + y*z", "x + y * z"),
            ("(x+y)*z", "(x + y) * z"),
            ("x - (y - z)", "x - (y - z)"),
            ("(x - y) - z", "x - y - z"),
            ("x / (y * z)", "x / (y * z)"),
            ("x / y / z", "x / y / z"),
            ("-x^2", "-x^2"),
            ("(-x)^2", "(-x)^2"),
            ("2^3^x", "2^3^x"),
            ("(2^x)^3", "(2^x)^3"),
            ("x^-y", "x^(-y)"),
            ("x^-2", "x^(-2)"),
            ("x * -y", "x * (-y)"),
            ("-x * y", "-x * y"),
            ("-(x * y)", "-(x * y)"),
            ("-(x + y)", "-(x + y)"),
            ("x - -3", "x - (-3)"),
            ("-2 * x", "-2 * x"),
            ("z + -(x*y)", "z - x * y"),
            ("z + (-x)*y", "z + (-x) * y"),
            ("sin(x + y)^2", "sin(x + y)^2"),
            ("der(x) * p", "der(x) * p"),
            ("body.m * time", "body.m * time"),
            (
                "atan2(y, x) + min(x, 1) - max(p, z)",
                "atan2(y, x) + min(x, 1) - max(p, z)",
            ),
            ("if(x < 1, y, 2)", "if(x < 1, y, 2)"),
            (
                "if(noevent(x + 1 >= y*2), -y, 2)",
                "if(noevent(x + 1 >= y * 2), -y, 2)",
            ),
            ("log(x) + pow(x, 3)", "log(x) + x^3"),
        ];
        for (text, want) in cases {
            assert_eq!(reprint(text), want, "{text}");
        }
    }

    #[test]
    fn numbers_round_trip() {
        for (text, want) in [
            ("1e-20 * x", "1e-20 * x"),
            ("2.5e+4 * x", "25000 * x"),
            ("0.1 + x", "0.1 + x"),
            ("123456789012345678 * x", "1.2345678901234568e17 * x"),
            ("x * 5e-324", "x * 5e-324"),
            ("x * 0.00001", "x * 0.00001"),
            ("x * 0.000001", "x * 1e-6"),
        ] {
            assert_eq!(reprint(text), want, "{text}");
        }
        let mut a = ExprArena::new();
        let pi = parse_expr("pi", &mut a, &mut resolve).unwrap();
        assert_eq!(to_text(&a, pi, &name), "3.141592653589793");
        let inf = a.constant(f64::INFINITY);
        let nan = a.constant(f64::NAN);
        let ninf = a.constant(f64::NEG_INFINITY);
        for (c, want) in [(inf, f64::INFINITY), (ninf, f64::NEG_INFINITY)] {
            let back = parse_expr(&to_text(&a, c, &name), &mut a, &mut resolve).unwrap();
            assert_eq!(a.eval(back, &mut |_| 0.0), want);
        }
        let back = parse_expr(&to_text(&a, nan, &name), &mut a, &mut resolve).unwrap();
        assert!(a.eval(back, &mut |_| 0.0).is_nan());
    }

    #[test]
    fn very_deep_sums_print_and_parse_back() {
        let mut a = ExprArena::new();
        let mut acc = a.var(0);
        for k in 0..50_000 {
            let v = a.symbol(if k % 2 == 0 {
                Symbol::Var(1)
            } else {
                Symbol::Param(0)
            });
            let c = a.constant(f64::from(k));
            let t = a.mul(c, v);
            acc = a.add(acc, t);
        }
        let text = to_text(&a, acc, &name);
        // 0·y folds away; the rest is one flat, parenthesis-free sum.
        assert!(
            text.starts_with("x + p + y * 2 + p * 3 + "),
            "{}",
            &text[..40]
        );
        assert!(!text.contains('('));
        let back = parse_expr(&text, &mut a, &mut resolve).unwrap();
        assert_eq!(back, acc);
    }

    #[test]
    fn bounded_text_of_an_exponential_tree_stops_at_its_length() {
        // e_{k+1} = sin(e_k) * cos(e_k): 61 nodes in the arena, a tree of 2^60 leaves, as a
        // quantity at the end of a long kinematic chain is after the reduction's substitution.
        let mut a = ExprArena::new();
        let mut e = a.var(0);
        for _ in 0..60 {
            let s = a.unary(UnaryOp::Sin, e);
            let c = a.unary(UnaryOp::Cos, e);
            e = a.mul(s, c);
        }
        let text = to_text_bounded(&a, e, &name, MESSAGE_TEXT_MAX);
        assert!(text.starts_with("sin(sin(sin("), "{text}");
        assert!(text.ends_with('…'), "{text}");
        assert_eq!(text.len(), MESSAGE_TEXT_MAX + '…'.len_utf8());
        // A text within the bound is the unbounded text, which parses back.
        let short = reprint("x + y * z");
        let x = parse_expr("x + y * z", &mut a, &mut resolve).unwrap();
        assert_eq!(to_text_bounded(&a, x, &name, short.len()), short);
    }

    #[test]
    fn bounded_text_cuts_at_a_character_boundary() {
        let mut a = ExprArena::new();
        let x = a.var(0);
        let wide = |_: Symbol| "αβγ".to_owned();
        // "αβγ" is 6 bytes: a cut at 3 falls inside β and moves back to 2.
        assert_eq!(to_text_bounded(&a, x, &wide, 3), "α…");
    }

    /// A random expression built directly with the arena constructors (every operator, both
    /// `if` kinds, derivatives, time, negative and extreme constants).
    #[derive(Clone, Debug)]
    enum Ast {
        Sym(u8),
        Const(f64),
        Un(usize, Box<Ast>),
        Bin(u8, Box<Ast>, Box<Ast>),
        If(bool, u8, Box<[Ast; 4]>),
    }

    fn ast() -> impl Strategy<Value = Ast> {
        let leaf = prop_oneof![
            (0u8..8).prop_map(Ast::Sym),
            prop_oneof![
                prop::sample::select(vec![0.0, 1.0, -1.0, 2.0, 0.5, -3.25, 1e-20, -7e300]),
                prop::num::f64::NORMAL | prop::num::f64::SUBNORMAL,
            ]
            .prop_map(Ast::Const),
        ];
        leaf.prop_recursive(5, 40, 4, |inner| {
            prop_oneof![
                (0usize..15, inner.clone()).prop_map(|(k, a)| Ast::Un(k, Box::new(a))),
                (0u8..8, inner.clone(), inner.clone()).prop_map(|(k, a, b)| Ast::Bin(
                    k,
                    Box::new(a),
                    Box::new(b)
                )),
                (
                    any::<bool>(),
                    0u8..4,
                    [inner.clone(), inner.clone(), inner.clone(), inner]
                )
                    .prop_map(|(ev, c, xs)| Ast::If(ev, c, Box::new(xs))),
            ]
        })
    }

    fn build(a: &mut ExprArena, t: &Ast) -> ExprId {
        match t {
            Ast::Sym(k) => a.symbol(match k {
                0..=2 => Symbol::Var(u32::from(*k)),
                3 | 4 => Symbol::Param(u32::from(k - 3)),
                5 | 6 => Symbol::Der(u32::from(k - 5)),
                _ => Symbol::Time,
            }),
            Ast::Const(c) => a.constant(*c),
            Ast::Un(k, x) => {
                let x = build(a, x);
                let op = if *k == 14 {
                    UnaryOp::Neg
                } else {
                    UnaryOp::NAMED[*k]
                };
                a.unary(op, x)
            }
            Ast::Bin(k, x, y) => {
                let (x, y) = (build(a, x), build(a, y));
                let op = [
                    BinaryOp::Add,
                    BinaryOp::Sub,
                    BinaryOp::Mul,
                    BinaryOp::Div,
                    BinaryOp::Pow,
                    BinaryOp::Atan2,
                    BinaryOp::Min,
                    BinaryOp::Max,
                ][usize::from(*k)];
                a.binary(op, x, y)
            }
            Ast::If(ev, c, xs) => {
                let [l, r, t, o] = [0, 1, 2, 3].map(|i| build(a, &xs[i]));
                let kind = if *ev { IfKind::Event } else { IfKind::NoEvent };
                let cmp = [CmpOp::Lt, CmpOp::Le, CmpOp::Gt, CmpOp::Ge][usize::from(*c)];
                a.if_then_else(kind, cmp, l, r, t, o)
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(500))]
        #[test]
        fn printed_text_parses_back_to_the_same_node(t in ast()) {
            let mut a = ExprArena::new();
            let e = build(&mut a, &t);
            let text = to_text(&a, e, &name);
            let back = parse_expr(&text, &mut a, &mut resolve);
            prop_assert_eq!(back, Ok(e), "{}", text);
        }
    }
}
