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

use super::arena::{BinaryOp, ExprArena, ExprId, IfKind, Node, Symbol, UnaryOp};

/// Prints `e` as model text with minimal parentheses.
///
/// `name` gives the text of each `Var` and `Param` symbol; `Der(v)` prints as
/// `der(<name of Var(v)>)` and `Time` as `time`.
pub fn to_text(arena: &ExprArena, e: ExprId, name: &dyn Fn(Symbol) -> String) -> String {
    let mut out = String::new();
    let mut stack = vec![Item::Expr {
        id: e,
        min: 0,
        first: true,
    }];
    while let Some(item) = stack.pop() {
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
