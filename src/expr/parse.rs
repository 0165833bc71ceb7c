//! The expression text used in model files, parsed straight into the arena.
//!
//! Grammar (lowest to highest precedence):
//! ```text
//! equation   := expr '=' expr
//! condition  := conj ('or' conj)*
//! conj       := neg ('and' neg)*
//! neg        := 'not' neg | catom
//! catom      := 'true' | 'false' | boolean | '(' condition ')' | expr cmp expr
//! boolean    := name | 'pre' '(' name ')'            (a name the resolver knows as a Boolean)
//! cmp        := '<' | '<=' | '>' | '>='
//! expr       := term (('+' | '-') term)*            left-associative
//! term       := unary (('*' | '/') unary)*          left-associative
//! unary      := ('-' | '+') unary | power           -a*b = (-a)*b, but -x^2 = -(x^2)
//! power      := primary ('^' unary)?                right-associative: 2^3^2 = 2^9
//! primary    := number | name | name '(' args ')' | '(' expr ')'
//! number     := digits ['.' digits] [('e'|'E') ['+'|'-'] digits]   (or '.' digits ...)
//! name       := ident ('.' ident)*                  ident := [A-Za-z_][A-Za-z0-9_]*
//! ```
//! Builtin names: `time`, `pi`; functions `sqrt exp log sin cos tan asin acos atan sinh cosh
//! tanh abs sign` (one argument), `atan2 min max pow` (two), `der(e)` (the time derivative of any
//! expression; `der` of a variable is the `Der` leaf), `pre(name)` (the value before the current
//! event, from the resolver) and `if(cond, a, b)` where `cond` is a condition (event-guarded) or
//! `noevent(condition)`. Every other name goes to the caller's resolver ([`Resolve`]), so the
//! parser knows nothing about components or units. `and`, `or`, `not`, `true` and `false` are
//! words of conditions only.
//!
//! A condition is lowered into `if` nodes with a single comparison each, so the arena and the
//! evaluator know only comparisons: `if(p and q, a, b)` is `if(p, if(q, a, b), b)`, `or` and
//! `not` likewise, and a Boolean `v` (its value 1 or 0) is the comparison `v > 0.5`. A condition
//! written on its own (an event's `when`) is its truth value `if(condition, 1, 0)`.
//!
//! Errors carry the byte span of the offending token. Nesting is limited to
//! [`MAX_DEPTH`] levels so hostile input cannot overflow the stack.

use super::arena::{BinaryOp, CmpOp, ExprArena, ExprId, IfKind, UnaryOp};
use super::diff::{time_derivative, DiffError};
use super::lex::{lex, Tok, Token};

pub use super::lex::Span;

/// Deepest nesting of parentheses, calls, unary signs and powers the parser accepts.
pub const MAX_DEPTH: usize = 200;

/// A parse failure: what went wrong and where.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{kind} (at bytes {}..{})", span.start, span.end)]
pub struct ParseError {
    /// Byte range of the offending token in the text.
    pub span: Span,
    /// What went wrong.
    pub kind: ParseErrorKind,
}

/// The kinds of [`ParseError`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ParseErrorKind {
    /// A character that starts no token.
    #[error("unexpected character {ch:?}")]
    UnexpectedChar {
        /// The character.
        ch: char,
    },
    /// A malformed number literal, or one too large for an f64.
    #[error("invalid number `{text}`: {reason}")]
    BadNumber {
        /// The literal as written.
        text: String,
        /// Why it was refused.
        reason: &'static str,
    },
    /// A malformed dotted name such as `a.` or `a..b`.
    #[error("invalid name `{text}`: each part of a dotted name must start with a letter or `_`")]
    BadName {
        /// The text as written.
        text: String,
    },
    /// A token where something else was required.
    #[error("expected {expected}, found `{found}`")]
    Unexpected {
        /// The token found.
        found: String,
        /// What the grammar wanted there.
        expected: &'static str,
    },
    /// The text ended where more was required.
    #[error("unexpected end of text: expected {expected}")]
    UnexpectedEnd {
        /// What the grammar wanted there.
        expected: &'static str,
    },
    /// A `(` without its `)` (the span is the `(`).
    #[error("unclosed `(`")]
    UnclosedParen,
    /// A `)` without a matching `(`.
    #[error("unmatched `)`")]
    UnmatchedParen,
    /// A call of a function that does not exist.
    #[error("unknown function `{name}`")]
    UnknownFunction {
        /// The name called.
        name: String,
    },
    /// A call with the wrong number of arguments.
    #[error("`{name}` takes {expected} argument(s), found {found}")]
    WrongArity {
        /// The function.
        name: &'static str,
        /// How many it takes.
        expected: usize,
        /// How many were given.
        found: usize,
    },
    /// A comparison where a value is required.
    #[error("comparison `{op}` is only allowed as the condition of if() or of an event")]
    ComparisonOutsideCondition {
        /// The comparison operator.
        op: &'static str,
    },
    /// A condition operand that is neither a comparison nor a Boolean.
    #[error(
        "a condition must be a comparison `a < b` (or <=, >, >=) or a Boolean, combined with \
         and, or, not"
    )]
    MissingComparison,
    /// `and`, `or`, `not`, `true` or `false` where a value is required.
    #[error("`{word}` belongs in a condition (of if() or of an event), not in a value")]
    LogicOutsideCondition {
        /// The word.
        word: String,
    },
    /// A chain such as `a < b < c`.
    #[error("comparisons cannot be chained")]
    ChainedComparison,
    /// `noevent(...)` anywhere but as the condition of `if()`.
    #[error("noevent(...) is only allowed as the condition of if()")]
    NoeventOutsideIf,
    /// `=` inside an expression, or a second `=` in an equation.
    #[error("`=` is only allowed once, between the two sides of an equation")]
    Equals,
    /// An equation without `=`.
    #[error("an equation needs `=` between its two sides")]
    MissingEquals,
    /// The resolver did not know a name.
    #[error("cannot resolve `{name}`: {message}")]
    Unresolved {
        /// The (dotted) name.
        name: String,
        /// The resolver's explanation.
        message: String,
    },
    /// `der(...)` of an expression that cannot be differentiated in time.
    #[error("{0}")]
    Derivative(DiffError),
    /// Nesting deeper than [`MAX_DEPTH`].
    #[error("expression nested too deeply (more than {MAX_DEPTH} levels)")]
    TooDeep,
}

/// Turns the names of a text into expressions. Each method gets the arena to build in and the
/// name's span for its own bookkeeping, and returns a message saying why not if it cannot.
///
/// Any closure `FnMut(&str, Span, &mut ExprArena) -> Result<ExprId, String>` is a resolver of
/// values that knows no `pre()` and no Booleans.
pub trait Resolve {
    /// A (dotted) name used as a value: usually a symbol leaf, but a constant or any expression
    /// is fine.
    fn value(&mut self, name: &str, span: Span, arena: &mut ExprArena) -> Result<ExprId, String>;

    /// `pre(name)`: the value of `name` before the current event.
    fn pre(&mut self, name: &str, span: Span, arena: &mut ExprArena) -> Result<ExprId, String> {
        let _ = (span, arena);
        Err(format!("pre({name}) is not available here"))
    }

    /// A name used as a condition on its own (`locked`, or `pre(locked)` when `pre`): its truth
    /// value, an expression that is 1 where it holds and 0 elsewhere.
    fn truth(
        &mut self,
        name: &str,
        pre: bool,
        span: Span,
        arena: &mut ExprArena,
    ) -> Result<ExprId, String> {
        let _ = (pre, span, arena);
        Err(format!(
            "`{name}` is not a Boolean; a condition needs a comparison such as `{name} > 0`"
        ))
    }
}

impl<F> Resolve for F
where
    F: FnMut(&str, Span, &mut ExprArena) -> Result<ExprId, String>,
{
    fn value(&mut self, name: &str, span: Span, arena: &mut ExprArena) -> Result<ExprId, String> {
        self(name, span, arena)
    }
}

/// The resolver a parse function takes.
pub type Resolver<'a> = dyn Resolve + 'a;

/// Parses an expression.
///
/// # Errors
/// Any syntax error, an unresolved name, a comparison or `=` outside its place, a failed `der()`.
pub fn parse_expr(
    text: &str,
    arena: &mut ExprArena,
    resolve: &mut Resolver,
) -> Result<ExprId, ParseError> {
    let mut p = Parser::new(text, arena, resolve)?;
    let e = p.expr()?;
    p.expect_end()?;
    Ok(e)
}

/// Parses `lhs = rhs` (exactly one top-level `=`) and returns both sides.
///
/// # Errors
/// As [`parse_expr`], plus [`ParseErrorKind::MissingEquals`] and [`ParseErrorKind::Equals`] for
/// a second `=`.
pub fn parse_equation(
    text: &str,
    arena: &mut ExprArena,
    resolve: &mut Resolver,
) -> Result<(ExprId, ExprId), ParseError> {
    let mut p = Parser::new(text, arena, resolve)?;
    let lhs = p.expr()?;
    match p.peek().tok {
        Tok::Eq => p.pos += 1,
        Tok::End => return Err(p.err_at(p.whole(), ParseErrorKind::MissingEquals)),
        _ => return Err(p.unexpected("`=` or an operator")),
    }
    let rhs = p.expr()?;
    p.expect_end()?;
    Ok((lhs, rhs))
}

/// Parses a condition `a < b` (also `<=`, `>`, `>=`), as used for events.
///
/// # Errors
/// As [`parse_expr`], plus [`ParseErrorKind::MissingComparison`] and
/// [`ParseErrorKind::ChainedComparison`].
pub fn parse_condition(
    text: &str,
    arena: &mut ExprArena,
    resolve: &mut Resolver,
) -> Result<(CmpOp, ExprId, ExprId), ParseError> {
    let mut p = Parser::new(text, arena, resolve)?;
    let start = p.peek().span;
    let c = p.comparison(start)?;
    p.expect_end()?;
    Ok(c)
}

/// Parses a condition (comparisons, Booleans, `true`/`false`, combined with `and`, `or`, `not`
/// and parentheses) into its truth value: an expression that is 1 where the condition holds and
/// 0 elsewhere, its comparisons event-guarded (see the module docs for the lowering).
///
/// # Errors
/// As [`parse_expr`], plus [`ParseErrorKind::MissingComparison`] for an operand that is neither
/// a comparison nor a Boolean, and [`ParseErrorKind::ChainedComparison`].
pub fn parse_condition_value(
    text: &str,
    arena: &mut ExprArena,
    resolve: &mut Resolver,
) -> Result<ExprId, ParseError> {
    let mut p = Parser::new(text, arena, resolve)?;
    let c = p.condition()?;
    p.expect_end()?;
    let (one, zero) = (p.arena.constant(1.0), p.arena.constant(0.0));
    Ok(p.lower(IfKind::Event, &c, one, zero))
}

/// The names an expression text references, each occurrence with its span, in text order
/// (duplicates kept), without resolving them. Builtins (`time`, `pi`, function names in calls)
/// are excluded. Used to order parameter definitions by dependency.
///
/// # Errors
/// Any syntax error (the text is fully checked, except for name resolution). `=` and
/// comparisons are accepted where [`parse_equation`] and [`parse_condition`] accept them, so one
/// function serves all three kinds of text.
pub fn referenced_names(text: &str) -> Result<Vec<(String, Span)>, ParseError> {
    let mut names = Vec::new();
    let mut scratch = ExprArena::new();
    // Every name becomes its own parameter leaf: no folding between names, and der() of a
    // parameter is 0, so no error depends on what the names mean.
    let mut record = |name: &str, span: Span, arena: &mut ExprArena| {
        names.push((name.to_owned(), span));
        Ok(arena.param(names.len() as u32))
    };
    {
        let mut p = Parser::new(text, &mut scratch, &mut record)?;
        p.expr()?;
        if matches!(p.peek().tok, Tok::Eq | Tok::Cmp(_)) {
            p.pos += 1;
            p.expr()?;
        }
        p.expect_end()?;
    }
    Ok(names)
}

/// The functions callable by name with a fixed number of value arguments.
enum Func {
    Unary(UnaryOp),
    Binary(BinaryOp, &'static str),
}

fn lookup(name: &str) -> Option<Func> {
    if let Some(&op) = UnaryOp::NAMED.iter().find(|op| op.name() == name) {
        return Some(Func::Unary(op));
    }
    Some(match name {
        "atan2" => Func::Binary(BinaryOp::Atan2, "atan2"),
        "min" => Func::Binary(BinaryOp::Min, "min"),
        "max" => Func::Binary(BinaryOp::Max, "max"),
        "pow" => Func::Binary(BinaryOp::Pow, "pow"),
        _ => return None,
    })
}

/// A parsed condition before it is lowered into `if` nodes.
enum Cond {
    /// `lhs cmp rhs`.
    Rel(CmpOp, ExprId, ExprId),
    /// A truth value (1 or 0) from the resolver: holds when it is above one half.
    Truth(ExprId),
    /// `true` or `false`.
    Const(bool),
    /// `not c`.
    Not(Box<Cond>),
    /// `a and b`.
    And(Box<Cond>, Box<Cond>),
    /// `a or b`.
    Or(Box<Cond>, Box<Cond>),
}

/// Whether `name` is one of the words of conditions.
fn is_logic_word(name: &str) -> bool {
    matches!(name, "and" | "or" | "not" | "true" | "false")
}

struct Parser<'t, 'a, 'r> {
    text: &'t str,
    toks: Vec<Token>,
    pos: usize,
    depth: usize,
    arena: &'a mut ExprArena,
    resolve: &'a mut Resolver<'r>,
}

impl<'t, 'a, 'r> Parser<'t, 'a, 'r> {
    fn new(
        text: &'t str,
        arena: &'a mut ExprArena,
        resolve: &'a mut Resolver<'r>,
    ) -> Result<Self, ParseError> {
        let toks = lex(text)?;
        Ok(Self {
            text,
            toks,
            pos: 0,
            depth: 0,
            arena,
            resolve,
        })
    }

    fn peek(&self) -> Token {
        // The lexer always ends the list with `End`, and `pos` never passes it.
        self.toks[self.pos.min(self.toks.len() - 1)]
    }

    fn bump(&mut self) -> Token {
        let t = self.peek();
        if t.tok != Tok::End {
            self.pos += 1;
        }
        t
    }

    fn whole(&self) -> Span {
        Span {
            start: 0,
            end: self.text.len(),
        }
    }

    fn err_at(&self, span: Span, kind: ParseErrorKind) -> ParseError {
        ParseError { span, kind }
    }

    /// The error for the current token when the grammar wanted `expected`, naming the common
    /// mistakes (a comparison or `=` in a value, an unmatched `)`) specifically.
    fn unexpected(&self, expected: &'static str) -> ParseError {
        let t = self.peek();
        let kind = match t.tok {
            Tok::End => ParseErrorKind::UnexpectedEnd { expected },
            Tok::Cmp(op) => ParseErrorKind::ComparisonOutsideCondition { op: op.symbol() },
            Tok::Eq => ParseErrorKind::Equals,
            Tok::RParen => ParseErrorKind::UnmatchedParen,
            _ => ParseErrorKind::Unexpected {
                found: self.text[t.span.start..t.span.end].to_owned(),
                expected,
            },
        };
        self.err_at(t.span, kind)
    }

    fn expect_end(&self) -> Result<(), ParseError> {
        if self.peek().tok == Tok::End {
            Ok(())
        } else {
            Err(self.unexpected("an operator or the end of the text"))
        }
    }

    fn enter(&mut self) -> Result<(), ParseError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            Err(self.err_at(self.peek().span, ParseErrorKind::TooDeep))
        } else {
            Ok(())
        }
    }

    /// `expr cmp expr`; `start` is the span reported when the comparison is missing.
    fn comparison(&mut self, start: Span) -> Result<(CmpOp, ExprId, ExprId), ParseError> {
        let lhs = self.expr()?;
        let Tok::Cmp(op) = self.peek().tok else {
            let t = self.peek();
            let span = Span {
                start: start.start,
                end: t.span.start.max(start.end),
            };
            return Err(match t.tok {
                Tok::Eq => self.err_at(t.span, ParseErrorKind::Equals),
                Tok::Comma | Tok::RParen | Tok::End => {
                    self.err_at(span, ParseErrorKind::MissingComparison)
                }
                _ => self.unexpected("a comparison (<, <=, >, >=) or an operator"),
            });
        };
        self.pos += 1;
        let rhs = self.expr()?;
        if let Tok::Cmp(_) = self.peek().tok {
            return Err(self.err_at(self.peek().span, ParseErrorKind::ChainedComparison));
        }
        Ok((op, lhs, rhs))
    }

    fn expr(&mut self) -> Result<ExprId, ParseError> {
        let mut acc = self.term()?;
        loop {
            let op = match self.peek().tok {
                Tok::Plus => BinaryOp::Add,
                Tok::Minus => BinaryOp::Sub,
                _ => return Ok(acc),
            };
            self.pos += 1;
            let rhs = self.term()?;
            acc = self.arena.binary(op, acc, rhs);
        }
    }

    fn term(&mut self) -> Result<ExprId, ParseError> {
        let mut acc = self.unary()?;
        loop {
            let op = match self.peek().tok {
                Tok::Star => BinaryOp::Mul,
                Tok::Slash => BinaryOp::Div,
                _ => return Ok(acc),
            };
            self.pos += 1;
            let rhs = self.unary()?;
            acc = self.arena.binary(op, acc, rhs);
        }
    }

    fn unary(&mut self) -> Result<ExprId, ParseError> {
        self.enter()?;
        let r = match self.peek().tok {
            Tok::Minus => {
                self.pos += 1;
                self.unary().map(|x| self.arena.neg(x))
            }
            Tok::Plus => {
                self.pos += 1;
                self.unary()
            }
            _ => self.power(),
        };
        self.depth -= 1;
        r
    }

    fn power(&mut self) -> Result<ExprId, ParseError> {
        let base = self.primary()?;
        if self.peek().tok != Tok::Caret {
            return Ok(base);
        }
        self.pos += 1;
        let exp = self.unary()?;
        Ok(self.arena.pow(base, exp))
    }

    fn primary(&mut self) -> Result<ExprId, ParseError> {
        let t = self.peek();
        match t.tok {
            Tok::Num(v) => {
                self.pos += 1;
                Ok(self.arena.constant(v))
            }
            Tok::LParen => {
                self.pos += 1;
                let e = self.expr()?;
                self.close(t.span)?;
                Ok(e)
            }
            Tok::Name => {
                self.pos += 1;
                let name = &self.text[t.span.start..t.span.end];
                if self.peek().tok == Tok::LParen {
                    return self.call(name, t.span);
                }
                match name {
                    "time" => Ok(self.arena.time()),
                    "pi" => Ok(self.arena.constant(std::f64::consts::PI)),
                    _ if is_logic_word(name) => Err(self.err_at(
                        t.span,
                        ParseErrorKind::LogicOutsideCondition {
                            word: name.to_owned(),
                        },
                    )),
                    _ => {
                        let r = self.resolve.value(name, t.span, self.arena);
                        r.map_err(|message| self.unresolved(name, t.span, message))
                    }
                }
            }
            _ => Err(self.unexpected("a number, a name or `(`")),
        }
    }

    fn unresolved(&self, name: &str, span: Span, message: String) -> ParseError {
        self.err_at(
            span,
            ParseErrorKind::Unresolved {
                name: name.to_owned(),
                message,
            },
        )
    }

    /// Whether the current token is the word `w`.
    fn at_word(&self, w: &str) -> bool {
        let t = self.peek();
        t.tok == Tok::Name && &self.text[t.span.start..t.span.end] == w
    }

    /// Whether token `i` ends a condition operand: `and`, `or`, `)`, `,` or the end.
    fn ends_operand(&self, i: usize) -> bool {
        let Some(t) = self.toks.get(i) else {
            return true;
        };
        match t.tok {
            Tok::RParen | Tok::Comma | Tok::End => true,
            Tok::Name => matches!(&self.text[t.span.start..t.span.end], "and" | "or"),
            _ => false,
        }
    }

    /// `conj ('or' conj)*`.
    fn condition(&mut self) -> Result<Cond, ParseError> {
        let mut c = self.conjunction()?;
        while self.at_word("or") {
            self.pos += 1;
            let r = self.conjunction()?;
            c = Cond::Or(Box::new(c), Box::new(r));
        }
        Ok(c)
    }

    /// `neg ('and' neg)*`.
    fn conjunction(&mut self) -> Result<Cond, ParseError> {
        let mut c = self.negation()?;
        while self.at_word("and") {
            self.pos += 1;
            let r = self.negation()?;
            c = Cond::And(Box::new(c), Box::new(r));
        }
        Ok(c)
    }

    /// `'not' neg | catom`.
    fn negation(&mut self) -> Result<Cond, ParseError> {
        self.enter()?;
        let r = if self.at_word("not") {
            self.pos += 1;
            self.negation().map(|c| Cond::Not(Box::new(c)))
        } else {
            self.condition_atom()
        };
        self.depth -= 1;
        r
    }

    /// `true`, `false`, a Boolean, a parenthesised condition or a comparison. A `(` opens a
    /// condition when the token after its `)` ends the operand (`(a < b) and c`); otherwise it
    /// belongs to the left side of a comparison (`(a + b) < c`).
    fn condition_atom(&mut self) -> Result<Cond, ParseError> {
        let t = self.peek();
        if t.tok == Tok::Name && self.ends_operand(self.pos + 1) {
            let name = &self.text[t.span.start..t.span.end];
            match name {
                "true" | "false" => {
                    self.pos += 1;
                    return Ok(Cond::Const(name == "true"));
                }
                _ if !is_logic_word(name) => {
                    self.pos += 1;
                    let r = self.resolve.truth(name, false, t.span, self.arena);
                    return r
                        .map(Cond::Truth)
                        .map_err(|m| self.unresolved(name, t.span, m));
                }
                _ => {}
            }
        }
        if self.at_word("pre")
            && self.toks.get(self.pos + 1).map(|n| n.tok) == Some(Tok::LParen)
            && self.toks.get(self.pos + 2).map(|n| n.tok) == Some(Tok::Name)
            && self.toks.get(self.pos + 3).map(|n| n.tok) == Some(Tok::RParen)
            && self.ends_operand(self.pos + 4)
        {
            let n = self.toks[self.pos + 2].span;
            let name = &self.text[n.start..n.end];
            let span = Span {
                start: t.span.start,
                end: self.toks[self.pos + 3].span.end,
            };
            self.pos += 4;
            let r = self.resolve.truth(name, true, span, self.arena);
            return r
                .map(Cond::Truth)
                .map_err(|m| self.unresolved(name, span, m));
        }
        if t.tok == Tok::LParen {
            if let Some(close) = self.matching_paren(self.pos) {
                if self.ends_operand(close + 1) {
                    self.pos += 1;
                    let c = self.condition()?;
                    self.close(t.span)?;
                    return Ok(c);
                }
            }
        }
        let (cmp, lhs, rhs) = self.comparison(t.span)?;
        Ok(Cond::Rel(cmp, lhs, rhs))
    }

    /// The index of the `)` matching the `(` at token `open`, if there is one.
    fn matching_paren(&self, open: usize) -> Option<usize> {
        let mut depth = 0usize;
        for (i, t) in self.toks.iter().enumerate().skip(open) {
            match t.tok {
                Tok::LParen => depth += 1,
                Tok::RParen => {
                    depth -= 1;
                    if depth == 0 {
                        return Some(i);
                    }
                }
                _ => {}
            }
        }
        None
    }

    /// `if(c, a, b)` as `if` nodes with one comparison each (see the module docs).
    fn lower(&mut self, kind: IfKind, c: &Cond, a: ExprId, b: ExprId) -> ExprId {
        match c {
            Cond::Rel(cmp, l, r) => self.arena.if_then_else(kind, *cmp, *l, *r, a, b),
            Cond::Truth(v) => {
                let half = self.arena.constant(0.5);
                self.arena.if_then_else(kind, CmpOp::Gt, *v, half, a, b)
            }
            Cond::Const(true) => a,
            Cond::Const(false) => b,
            Cond::Not(c) => self.lower(kind, c, b, a),
            Cond::And(p, q) => {
                let inner = self.lower(kind, q, a, b);
                self.lower(kind, p, inner, b)
            }
            Cond::Or(p, q) => {
                let inner = self.lower(kind, q, a, b);
                self.lower(kind, p, a, inner)
            }
        }
    }

    /// Consumes the `)` matching the `(` at `open`.
    fn close(&mut self, open: Span) -> Result<(), ParseError> {
        match self.peek().tok {
            Tok::RParen => {
                self.pos += 1;
                Ok(())
            }
            Tok::End => Err(self.err_at(open, ParseErrorKind::UnclosedParen)),
            _ => Err(self.unexpected("`)` or an operator")),
        }
    }

    /// A call `name(...)`; the current token is the `(`.
    fn call(&mut self, name: &'t str, name_span: Span) -> Result<ExprId, ParseError> {
        let open = self.bump().span;
        match name {
            "if" => self.if_call(open, name_span),
            "noevent" => Err(self.err_at(name_span, ParseErrorKind::NoeventOutsideIf)),
            "pre" => {
                let t = self.peek();
                if t.tok != Tok::Name {
                    return Err(self.unexpected("a variable name inside pre()"));
                }
                self.pos += 1;
                self.close(open)?;
                let inner = &self.text[t.span.start..t.span.end];
                let span = self.span_from(name_span);
                let r = self.resolve.pre(inner, span, self.arena);
                r.map_err(|m| self.unresolved(inner, span, m))
            }
            "der" => {
                let args = self.args(open, "der", 1, name_span)?;
                let span = self.span_from(name_span);
                time_derivative(self.arena, args[0])
                    .map_err(|e| self.err_at(span, ParseErrorKind::Derivative(e)))
            }
            _ => match lookup(name) {
                Some(Func::Unary(op)) => {
                    let args = self.args(open, op.name(), 1, name_span)?;
                    Ok(self.arena.unary(op, args[0]))
                }
                Some(Func::Binary(op, fname)) => {
                    let args = self.args(open, fname, 2, name_span)?;
                    Ok(self.arena.binary(op, args[0], args[1]))
                }
                None => Err(self.err_at(
                    name_span,
                    ParseErrorKind::UnknownFunction {
                        name: name.to_owned(),
                    },
                )),
            },
        }
    }

    /// A comma-separated argument list after `(`, through the closing `)`, checked to have
    /// `arity` entries.
    fn args(
        &mut self,
        open: Span,
        fname: &'static str,
        arity: usize,
        name_span: Span,
    ) -> Result<Vec<ExprId>, ParseError> {
        let mut args = Vec::with_capacity(arity);
        if self.peek().tok != Tok::RParen {
            loop {
                args.push(self.expr()?);
                if self.peek().tok != Tok::Comma {
                    break;
                }
                self.pos += 1;
            }
        }
        self.close_args(open)?;
        self.check_arity(fname, arity, args.len(), name_span)?;
        Ok(args)
    }

    fn close_args(&mut self, open: Span) -> Result<(), ParseError> {
        match self.peek().tok {
            Tok::RParen => {
                self.pos += 1;
                Ok(())
            }
            Tok::End => Err(self.err_at(open, ParseErrorKind::UnclosedParen)),
            _ => Err(self.unexpected("`,`, `)` or an operator")),
        }
    }

    /// The span from `first` through the last consumed token.
    fn span_from(&self, first: Span) -> Span {
        let last = self.toks[self.pos.saturating_sub(1)].span;
        Span {
            start: first.start,
            end: last.end.max(first.end),
        }
    }

    /// Checks a call's argument count; the error spans the whole call.
    fn check_arity(
        &self,
        name: &'static str,
        expected: usize,
        found: usize,
        name_span: Span,
    ) -> Result<(), ParseError> {
        if expected == found {
            Ok(())
        } else {
            Err(self.arity_error(name, expected, found, name_span))
        }
    }

    fn arity_error(
        &self,
        name: &'static str,
        expected: usize,
        found: usize,
        name_span: Span,
    ) -> ParseError {
        let kind = ParseErrorKind::WrongArity {
            name,
            expected,
            found,
        };
        self.err_at(self.span_from(name_span), kind)
    }

    /// `if(cond, a, b)` after the `(`.
    fn if_call(&mut self, open: Span, name_span: Span) -> Result<ExprId, ParseError> {
        let t = self.peek();
        let noevent = t.tok == Tok::Name
            && &self.text[t.span.start..t.span.end] == "noevent"
            && self.toks.get(self.pos + 1).map(|n| n.tok) == Some(Tok::LParen);
        let (kind, cond) = if noevent {
            self.pos += 1;
            let inner_open = self.bump().span;
            let c = self.condition()?;
            self.close(inner_open)?;
            (IfKind::NoEvent, c)
        } else if t.tok == Tok::RParen {
            self.pos += 1;
            return Err(self.arity_error("if", 3, 0, name_span));
        } else {
            (IfKind::Event, self.condition()?)
        };
        let mut branches = Vec::with_capacity(2);
        while self.peek().tok == Tok::Comma {
            self.pos += 1;
            branches.push(self.expr()?);
        }
        self.close_args(open)?;
        self.check_arity("if", 3, branches.len() + 1, name_span)?;
        Ok(self.lower(kind, &cond, branches[0], branches[1]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::arena::{Node, Symbol};
    use proptest::prelude::*;

    /// x, y, z are variables 0..2, p and q parameters 0 and 1, `body.frame_a.x` variable 7.
    fn names(name: &str, _span: Span, arena: &mut ExprArena) -> Result<ExprId, String> {
        Ok(match name {
            "x" => arena.var(0),
            "y" => arena.var(1),
            "z" => arena.var(2),
            "p" => arena.param(0),
            "q" => arena.param(1),
            "body.frame_a.x" => arena.var(7),
            _ => return Err("no such variable or parameter".to_owned()),
        })
    }

    fn parse(arena: &mut ExprArena, text: &str) -> Result<ExprId, ParseError> {
        parse_expr(text, arena, &mut names)
    }

    fn value(text: &str) -> f64 {
        let mut a = ExprArena::new();
        let e = parse(&mut a, text).unwrap_or_else(|e| panic!("{text}: {e}"));
        a.eval(e, &mut |s| match s {
            Symbol::Var(0) => 3.0,
            Symbol::Var(1) => -2.0,
            Symbol::Param(0) => 0.5,
            Symbol::Time => 10.0,
            _ => f64::NAN,
        })
    }

    fn err(text: &str) -> ParseError {
        let mut a = ExprArena::new();
        match parse(&mut a, text) {
            Ok(e) => panic!("{text} parsed as {:?}", a.node(e)),
            Err(e) => e,
        }
    }

    fn span(start: usize, end: usize) -> Span {
        Span { start, end }
    }

    #[test]
    fn precedence_and_associativity() {
        let cases = [
            ("2^3^2", 512.0),
            ("-2^2", -4.0),
            ("(-2)^2", 4.0),
            ("1-2-3", -4.0),
            ("1-(2-3)", 2.0),
            ("8/4/2", 1.0),
            ("2+3*4", 14.0),
            ("2*3+4", 10.0),
            ("-2*3", -6.0),
            ("2*-3", -6.0),
            ("2^-1", 0.5),
            ("- -3", 3.0),
            ("+4", 4.0),
            ("-x^2", -9.0),
            ("2*x^2/3", 6.0),
            ("(1+2)*3", 9.0),
            ("x - y*p", 4.0),
        ];
        for (text, want) in cases {
            assert_eq!(value(text), want, "{text}");
        }
    }

    #[test]
    fn number_forms() {
        for (text, want) in [
            ("1", 1.0),
            ("1.5", 1.5),
            (".5", 0.5),
            ("1e-3", 1e-3),
            ("2.5E+4", 2.5e4),
            ("1e-20", 1e-20),
            ("3.", 3.0),
            ("0.1", 0.1),
            ("5e-324", 5e-324),
        ] {
            assert_eq!(value(text), want, "{text}");
        }
    }

    #[test]
    fn builtins_and_functions() {
        use std::f64::consts::PI;
        assert_eq!(value("pi"), PI);
        assert_eq!(value("time * 2"), 20.0);
        assert_eq!(value("sqrt(16)"), 4.0);
        assert_eq!(value("log(exp(2))"), 2.0);
        assert_eq!(value("sin(pi/2) + cos(0)"), 2.0);
        assert_eq!(value("tan(0.3)"), 0.3f64.tan());
        assert_eq!(value("asin(1)"), PI / 2.0);
        assert_eq!(value("acos(1)"), 0.0);
        assert_eq!(value("atan(1)"), PI / 4.0);
        assert_eq!(value("sinh(1)"), 1f64.sinh());
        assert_eq!(value("cosh(1)"), 1f64.cosh());
        assert_eq!(value("tanh(1)"), 1f64.tanh());
        assert_eq!(value("abs(y) + sign(y)"), 1.0);
        assert_eq!(value("atan2(1, -1)"), 3.0 * PI / 4.0);
        assert_eq!(value("min(x, y) + max(x, y)"), 1.0);
        assert_eq!(value("pow(2, 10)"), 1024.0);
        assert_eq!(value("if(x > y, 1, 2)"), 1.0);
        assert_eq!(value("if(noevent(x <= y), 1, 2)"), 2.0);
        assert_eq!(value("if(x >= 3, 1, 2) + if(x < 3, 10, 20)"), 21.0);
    }

    #[test]
    fn structure_is_shared_with_direct_construction() {
        let mut a = ExprArena::new();
        let e = parse(&mut a, "x*y + sin(p)").unwrap();
        let (x, y, p) = (a.var(0), a.var(1), a.param(0));
        let xy = a.mul(x, y);
        let sp = a.unary(UnaryOp::Sin, p);
        assert_eq!(e, a.add(xy, sp));
        let f = parse(&mut a, "body.frame_a.x").unwrap();
        assert_eq!(f, a.var(7));
        let g = parse(&mut a, "if(noevent(x < 1), y, 2)").unwrap();
        assert!(matches!(
            a.node(g),
            Node::If {
                kind: IfKind::NoEvent,
                cmp: CmpOp::Lt,
                ..
            }
        ));
        let h = parse(&mut a, "if(x < 1, y, 2)").unwrap();
        assert!(matches!(
            a.node(h),
            Node::If {
                kind: IfKind::Event,
                ..
            }
        ));
    }

    #[test]
    fn der_of_names_and_expressions() {
        let mut a = ExprArena::new();
        let d = parse(&mut a, "der(x)").unwrap();
        assert_eq!(d, a.der(0));
        let d = parse(&mut a, "der(body.frame_a.x)").unwrap();
        assert_eq!(d, a.der(7));
        for text in ["der(p)", "der(3)", "der(pi*q)"] {
            let d = parse(&mut a, text).unwrap();
            assert!(a.is_const(d, 0.0), "{text}");
        }
        let d = parse(&mut a, "der(time)").unwrap();
        assert!(a.is_const(d, 1.0));
        // der(x*y) = der(x)*y + x*der(y), checked numerically.
        let d = parse(&mut a, "der(x*y)").unwrap();
        let v = a.eval(d, &mut |s| match s {
            Symbol::Var(0) => 2.0,
            Symbol::Var(1) => 5.0,
            Symbol::Der(0) => 0.5,
            Symbol::Der(1) => -3.0,
            _ => f64::NAN,
        });
        assert_eq!(v, 0.5 * 5.0 + 2.0 * -3.0);
        let e = parse(&mut a, "1 + der(x + der(y))").unwrap_err();
        assert_eq!(e.span, span(4, 19));
        assert_eq!(
            e.kind,
            ParseErrorKind::Derivative(DiffError::SecondDerivative { var: 1 })
        );
    }

    #[test]
    fn error_spans() {
        use ParseErrorKind as K;
        let cases: Vec<(&str, Span, K)> = vec![
            (
                "",
                span(0, 0),
                K::UnexpectedEnd {
                    expected: "a number, a name or `(`",
                },
            ),
            (
                "x + ",
                span(4, 4),
                K::UnexpectedEnd {
                    expected: "a number, a name or `(`",
                },
            ),
            ("sin(x", span(3, 4), K::UnclosedParen),
            ("(x + (y)", span(0, 1), K::UnclosedParen),
            ("x)", span(1, 2), K::UnmatchedParen),
            (
                "foo(x)",
                span(0, 3),
                K::UnknownFunction { name: "foo".into() },
            ),
            (
                "a.b(x)",
                span(0, 3),
                K::UnknownFunction { name: "a.b".into() },
            ),
            (
                "2 * sin(x, y)",
                span(4, 13),
                K::WrongArity {
                    name: "sin",
                    expected: 1,
                    found: 2,
                },
            ),
            (
                "atan2(x)",
                span(0, 8),
                K::WrongArity {
                    name: "atan2",
                    expected: 2,
                    found: 1,
                },
            ),
            (
                "min()",
                span(0, 5),
                K::WrongArity {
                    name: "min",
                    expected: 2,
                    found: 0,
                },
            ),
            (
                "der(x, y)",
                span(0, 9),
                K::WrongArity {
                    name: "der",
                    expected: 1,
                    found: 2,
                },
            ),
            (
                "if(x < 1, 2)",
                span(0, 12),
                K::WrongArity {
                    name: "if",
                    expected: 3,
                    found: 2,
                },
            ),
            (
                "if()",
                span(0, 4),
                K::WrongArity {
                    name: "if",
                    expected: 3,
                    found: 0,
                },
            ),
            ("if(x + 1, 2, 3)", span(3, 8), K::MissingComparison),
            ("if(x = 1, 2, 3)", span(5, 6), K::Equals),
            (
                "x < y",
                span(2, 3),
                K::ComparisonOutsideCondition { op: "<" },
            ),
            (
                "sin(x >= 1)",
                span(6, 8),
                K::ComparisonOutsideCondition { op: ">=" },
            ),
            ("x = y", span(2, 3), K::Equals),
            ("x == y", span(2, 3), K::Equals),
            ("noevent(x < 1)", span(0, 7), K::NoeventOutsideIf),
            (
                "x y",
                span(2, 3),
                K::Unexpected {
                    found: "y".into(),
                    expected: "an operator or the end of the text",
                },
            ),
            (
                "sin(x y)",
                span(6, 7),
                K::Unexpected {
                    found: "y".into(),
                    expected: "`,`, `)` or an operator",
                },
            ),
            (
                "x * * y",
                span(4, 5),
                K::Unexpected {
                    found: "*".into(),
                    expected: "a number, a name or `(`",
                },
            ),
            (
                "2x",
                span(0, 2),
                K::BadNumber {
                    text: "2x".into(),
                    reason: "a number must be followed by an operator, `,` or `)`",
                },
            ),
            (
                "1.2.3",
                span(0, 5),
                K::BadNumber {
                    text: "1.2.3".into(),
                    reason: "a number must be followed by an operator, `,` or `)`",
                },
            ),
            (
                "3 + 1e",
                span(4, 6),
                K::BadNumber {
                    text: "1e".into(),
                    reason: "the exponent has no digits",
                },
            ),
            (
                "1e999",
                span(0, 5),
                K::BadNumber {
                    text: "1e999".into(),
                    reason: "too large for a 64-bit float",
                },
            ),
            ("a..b", span(0, 2), K::BadName { text: "a.".into() }),
            ("x + a.", span(4, 6), K::BadName { text: "a.".into() }),
            ("x # y", span(2, 3), K::UnexpectedChar { ch: '#' }),
            ("x + é", span(4, 6), K::UnexpectedChar { ch: 'é' }),
            (
                "2 * body.frame_b.x",
                span(4, 18),
                K::Unresolved {
                    name: "body.frame_b.x".into(),
                    message: "no such variable or parameter".into(),
                },
            ),
        ];
        for (text, sp, kind) in cases {
            let e = err(text);
            assert_eq!((e.span, &e.kind), (sp, &kind), "{text}");
        }
    }

    #[test]
    fn error_messages_name_the_problem() {
        let e = err("sin(x, y)");
        assert_eq!(
            e.to_string(),
            "`sin` takes 1 argument(s), found 2 (at bytes 0..9)"
        );
        let e = err("2 * v");
        assert_eq!(
            e.to_string(),
            "cannot resolve `v`: no such variable or parameter (at bytes 4..5)"
        );
    }

    #[test]
    fn nesting_is_limited() {
        let deep = format!("{}x{}", "(".repeat(5000), ")".repeat(5000));
        assert_eq!(err(&deep).kind, ParseErrorKind::TooDeep);
        let signs = format!("{}x", "-".repeat(5000));
        assert_eq!(err(&signs).kind, ParseErrorKind::TooDeep);
        let powers = vec!["x"; 5000].join("^");
        assert_eq!(err(&powers).kind, ParseErrorKind::TooDeep);
        let calls = format!("{}x{}", "sin(".repeat(5000), ")".repeat(5000));
        assert_eq!(err(&calls).kind, ParseErrorKind::TooDeep);
        // Long flat sums are not nesting.
        let sum = vec!["x"; 5000].join(" + ");
        assert_eq!(value(&sum), 15000.0);
        let ok = format!("{}x{}", "(".repeat(100), ")".repeat(100));
        assert_eq!(value(&ok), 3.0);
    }

    #[test]
    fn equations() {
        let mut a = ExprArena::new();
        let (l, r) = parse_equation("der(x) = -p * x + y", &mut a, &mut names).unwrap();
        assert_eq!(l, a.der(0));
        assert_eq!(a.eval(r, &mut |_| 2.0), -2.0);
        let e = parse_equation("x = y = z", &mut a, &mut names).unwrap_err();
        assert_eq!((e.span, e.kind), (span(6, 7), ParseErrorKind::Equals));
        let e = parse_equation("x + y", &mut a, &mut names).unwrap_err();
        assert_eq!(
            (e.span, e.kind),
            (span(0, 5), ParseErrorKind::MissingEquals)
        );
        let e = parse_equation("x < y", &mut a, &mut names).unwrap_err();
        assert_eq!(e.span, span(2, 3));
        let e = parse_equation("x = ", &mut a, &mut names).unwrap_err();
        assert_eq!(e.span, span(4, 4));
    }

    #[test]
    fn conditions() {
        let mut a = ExprArena::new();
        let (op, l, r) = parse_condition("x + 1 >= 2*y", &mut a, &mut names).unwrap();
        assert_eq!(op, CmpOp::Ge);
        assert_eq!(a.eval(l, &mut |_| 1.0), 2.0);
        assert_eq!(a.eval(r, &mut |_| 1.0), 2.0);
        for (text, op) in [("x<y", CmpOp::Lt), ("x<=y", CmpOp::Le), ("x>y", CmpOp::Gt)] {
            assert_eq!(parse_condition(text, &mut a, &mut names).unwrap().0, op);
        }
        let e = parse_condition("x < y < z", &mut a, &mut names).unwrap_err();
        assert_eq!(
            (e.span, e.kind),
            (span(6, 7), ParseErrorKind::ChainedComparison)
        );
        let e = parse_condition("x + y", &mut a, &mut names).unwrap_err();
        assert_eq!(
            (e.span, e.kind),
            (span(0, 5), ParseErrorKind::MissingComparison)
        );
        let e = parse_condition("x < ", &mut a, &mut names).unwrap_err();
        assert_eq!(e.span, span(4, 4));
    }

    #[test]
    fn conditions_with_and_or_not_lower_to_single_comparisons() {
        // x = 3, y = -2.
        let cases = [
            ("x > 1 and y < 0", 1.0),
            ("x > 4 or y > 0", 0.0),
            ("not (x > 4) and not y > 0", 1.0),
            ("(x > 4 or true) and x > 1", 1.0),
            ("false or x + 1 > 3.5", 1.0),
            ("(x + 1) > 4.5", 0.0),
            ("not not (x < 1 or y <= -2)", 1.0),
        ];
        for (text, want) in cases {
            let mut a = ExprArena::new();
            let e = parse_condition_value(text, &mut a, &mut names)
                .unwrap_or_else(|e| panic!("{text}: {e}"));
            let got = a.eval(e, &mut |s| match s {
                Symbol::Var(0) => 3.0,
                Symbol::Var(1) => -2.0,
                _ => f64::NAN,
            });
            assert_eq!(got, want, "{text}");
            // Only comparisons reach the arena: every `if` holds one.
            let ifs = a
                .reachable(&[e])
                .into_iter()
                .filter(|&i| matches!(a.node(i), Node::If { .. }))
                .count();
            assert!(ifs <= text.matches(['<', '>']).count(), "{text}");
        }
        let mut a = ExprArena::new();
        let e = parse_condition_value("x > 1 and", &mut a, &mut names).unwrap_err();
        assert!(
            matches!(e.kind, ParseErrorKind::UnexpectedEnd { .. }),
            "{e}"
        );
        let e = parse_condition_value("x and y > 1", &mut a, &mut names).unwrap_err();
        assert!(matches!(e.kind, ParseErrorKind::Unresolved { .. }), "{e}");
        let e = parse_expr("1 + true", &mut a, &mut names).unwrap_err();
        assert!(
            matches!(e.kind, ParseErrorKind::LogicOutsideCondition { .. }),
            "{e}"
        );
    }

    #[test]
    fn referenced_names_skip_builtins() {
        let text = "a.b * sin(c) + time + pi + der(d) + if(noevent(e < f), g, a.b)";
        let got = referenced_names(text).unwrap();
        let want: Vec<(String, Span)> = [
            ("a.b", 0),
            ("c", 10),
            ("d", 31),
            ("e", 47),
            ("f", 51),
            ("g", 55),
            ("a.b", 58),
        ]
        .into_iter()
        .map(|(n, s)| (n.to_owned(), span(s, s + n.len())))
        .collect();
        assert_eq!(got, want);
        assert_eq!(referenced_names("m*der(v) = f").unwrap().len(), 3);
        assert_eq!(referenced_names("h < 0").unwrap().len(), 1);
        // der(der(v)) is a meaning error, not a syntax error: names are still reported.
        assert_eq!(referenced_names("der(der(v))").unwrap().len(), 1);
        let e = referenced_names("a + (b").unwrap_err();
        assert_eq!(e.kind, ParseErrorKind::UnclosedParen);
    }

    proptest! {
        #[test]
        fn random_text_never_panics(text in "[a-z0-9 ().,+*/^<>=_é-]{0,40}") {
            let mut a = ExprArena::new();
            let _ = parse_expr(&text, &mut a, &mut names);
            let _ = parse_equation(&text, &mut a, &mut names);
            let _ = parse_condition(&text, &mut a, &mut names);
            let _ = referenced_names(&text);
        }

        #[test]
        fn arbitrary_unicode_never_panics(text in "\\PC{0,30}") {
            let mut a = ExprArena::new();
            let _ = parse_expr(&text, &mut a, &mut names);
            let _ = referenced_names(&text);
        }

        #[test]
        fn error_spans_lie_inside_the_text(text in "[xyp0-9 ().,+*/^<>=-]{0,30}") {
            let mut a = ExprArena::new();
            if let Err(e) = parse_expr(&text, &mut a, &mut names) {
                prop_assert!(e.span.start <= e.span.end && e.span.end <= text.len());
                prop_assert!(text.is_char_boundary(e.span.start));
            }
        }
    }
}
