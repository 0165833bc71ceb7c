//! Symbolic expressions: a hash-consed arena ([`arena`]), the model-text parser ([`parse`]),
//! printing back to text ([`display`]) and symbolic differentiation ([`diff`]).

pub mod arena;
pub mod diff;
pub mod display;
pub mod parse;

pub use arena::{BinaryOp, CmpOp, ExprArena, ExprId, IfKind, Node, Symbol, UnaryOp};
