//! Symbolic expressions: a hash-consed arena ([`arena`]), the model-text parser ([`parse`]),
//! printing back to text ([`display`]), symbolic differentiation ([`diff`]) and solving an
//! equation that is linear in one symbol ([`solve`]).

pub mod arena;
pub mod diff;
pub mod display;
mod lex;
pub mod parse;
pub mod solve;

pub use arena::{BinaryOp, CmpOp, ExprArena, ExprId, IfKind, Node, Symbol, UnaryOp};
pub use diff::{derivative, partials, time_derivative, DiffError};
pub use parse::{
    parse_condition, parse_condition_value, parse_equation, parse_expr, referenced_names,
    ParseError, ParseErrorKind, Resolve, Resolver, Span,
};
pub use solve::{solve_linear, LinearSolution};
