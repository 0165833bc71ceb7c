//! [`Unit`] and the parser for unit expressions (`km/h`, `kg*m^2`, `m s^-2`, `kg/(m*s)`).
//!
//! Grammar (whitespace between tokens is ignored except that it separates symbols):
//! ```text
//! product  := factor (('*' | '.' | '·' | '⋅' | '/' | <juxtaposition>) factor)*
//! factor   := primary [('^' | '**') exponent]
//! primary  := symbol [trailing] | number | '(' product ')'
//! exponent := ['-' | '+'] integer | '(' ['-' | '+'] integer '/' integer ')'
//! trailing := ['-'] digits | superscripts       (directly after the symbol: `m2`, `s-2`, `m²`)
//! ```
//! `*`, `/` and juxtaposition (`N m`) have equal precedence and associate to the left, so
//! `m/s/s` is m/s² and `J/kg K` is (J/kg)·K; write `J/(kg*K)` for the other reading.
//!
//! Offset units (`degC`, `degF`) keep their offset only when they stand alone. Inside a compound
//! (`J/(kg*degC)`, `degC/s`) they mean a temperature *difference* and contribute only their scale,
//! which is the physically meaningful reading of a per-degree or degree-per-time quantity.

use super::{table, Dimension, UnitError};

/// A unit: SI value = (number + offset) · scale, with dimension `dim`.
///
/// `offset` is non-zero only for the temperature scales `degC` and `degF`.
#[derive(Clone, Debug, PartialEq)]
pub struct Unit {
    /// SI value of one unit (after the offset is added).
    pub scale: f64,
    /// Added to a number before scaling (273.15 for `degC`, 459.67 for `degF`).
    pub offset: f64,
    /// The unit's dimension.
    pub dim: Dimension,
}

impl Unit {
    /// The unit of dimension `dim` with scale 1: the coherent SI unit.
    pub fn si(dim: Dimension) -> Self {
        Self {
            scale: 1.0,
            offset: 0.0,
            dim,
        }
    }

    /// Converts a number in this unit to SI.
    pub fn to_si(&self, value: f64) -> f64 {
        (value + self.offset) * self.scale
    }

    /// Converts an SI value to a number in this unit (for printing results in `mph` or `yd`).
    pub fn from_si(&self, si_value: f64) -> f64 {
        si_value / self.scale - self.offset
    }

    /// Product of two units; offsets are dropped (temperature differences).
    fn times(&self, o: &Unit) -> Unit {
        Unit {
            scale: self.scale * o.scale,
            offset: 0.0,
            dim: self.dim * o.dim,
        }
    }

    /// Quotient of two units; offsets are dropped.
    fn over(&self, o: &Unit) -> Unit {
        Unit {
            scale: self.scale / o.scale,
            offset: 0.0,
            dim: self.dim / o.dim,
        }
    }
}

/// Parses a unit expression such as `"km/h"`, `"N*m"`, `"kg*m^2"` or `"1/s"`.
///
/// ```
/// use fairway::units::{parse_unit, Dimension};
/// let u = parse_unit("km/h").unwrap();
/// assert_eq!(u.dim, Dimension::VELOCITY);
/// assert!((u.scale - 1000.0 / 3600.0).abs() < 1e-15);
/// ```
pub fn parse_unit(text: &str) -> Result<Unit, UnitError> {
    parse_unit_in(text, 0)
}

/// Parses the unit expression `text[start..]` (`start` a byte index on a char boundary); error
/// positions count characters from the start of the whole `text`.
pub(crate) fn parse_unit_in(text: &str, start: usize) -> Result<Unit, UnitError> {
    let tail = text.get(start..).unwrap_or("");
    let base = text.get(..start).map_or(0, |head| head.chars().count());
    let chars: Vec<(usize, char)> = tail
        .chars()
        .enumerate()
        .map(|(i, c)| (base + i, c))
        .collect();
    let tokens = tokenize(text, &chars)?;
    let mut p = Parser {
        text,
        tokens,
        at: 0,
        depth: 0,
        end: base + chars.len(),
    };
    if p.tokens.is_empty() {
        return Err(p.error(base, "empty unit"));
    }
    // A leading `/` means "per": `"/s"` is `1/s`, so a quantity `"3/s"` reads naturally.
    let unit = if matches!(p.peek(), Some(Kind::Div)) {
        p.rest_of_product(Unit::si(Dimension::NONE))?
    } else {
        p.product()?
    };
    match p.tokens.get(p.at) {
        // `Ym^1000` overflows and `ym^1000` underflows: neither is a usable unit.
        None if !unit.scale.is_finite() || unit.scale == 0.0 => Err(UnitError::NotFinite {
            text: text.to_string(),
        }),
        None => Ok(unit),
        Some(t) => Err(p.error(t.pos, &format!("unexpected {}", t.kind.describe()))),
    }
}

/// A rational exponent `num/den`, `den > 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Exponent {
    num: i32,
    den: i32,
}

/// Largest exponent magnitude accepted; beyond it a unit is certainly a typo.
const MAX_EXPONENT: i32 = 1000;
/// Deepest parenthesis nesting accepted (bounds the parser's recursion).
const MAX_DEPTH: usize = 32;

#[derive(Clone, Debug, PartialEq)]
enum Kind {
    Symbol(String, Option<Exponent>),
    Number(f64),
    Mul,
    Div,
    Pow,
    Sign(i32),
    Open,
    Close,
}

impl Kind {
    fn describe(&self) -> String {
        match self {
            Kind::Symbol(s, _) => format!("unit `{s}`"),
            Kind::Number(v) => format!("number {v}"),
            Kind::Mul => "`*`".into(),
            Kind::Div => "`/`".into(),
            Kind::Pow => "`^`".into(),
            Kind::Sign(_) => "sign".into(),
            Kind::Open => "`(`".into(),
            Kind::Close => "`)`".into(),
        }
    }
}

#[derive(Clone, Debug)]
struct Token {
    kind: Kind,
    /// Character index in the whole text.
    pos: usize,
}

fn is_symbol_char(c: char) -> bool {
    c.is_alphabetic() || c == '°' || c == '%'
}

fn superscript_digit(c: char) -> Option<i32> {
    Some(match c {
        '⁰' => 0,
        '¹' => 1,
        '²' => 2,
        '³' => 3,
        '⁴' => 4,
        '⁵' => 5,
        '⁶' => 6,
        '⁷' => 7,
        '⁸' => 8,
        '⁹' => 9,
        _ => return None,
    })
}

fn syntax(text: &str, position: usize, message: &str) -> UnitError {
    UnitError::Syntax {
        text: text.to_string(),
        position,
        message: message.to_string(),
    }
}

/// Reads ASCII digits from `chars[*i..]` into an integer bounded by [`MAX_EXPONENT`].
fn read_int(text: &str, chars: &[(usize, char)], i: &mut usize) -> Result<i32, UnitError> {
    let pos = chars.get(*i).map_or(0, |c| c.0);
    let mut v: i32 = 0;
    while let Some(&(_, c)) = chars.get(*i) {
        let Some(digit) = c.to_digit(10) else { break };
        v = v.saturating_mul(10).saturating_add(digit as i32);
        *i += 1;
    }
    if v > MAX_EXPONENT {
        return Err(syntax(text, pos, "exponent too large"));
    }
    Ok(v)
}

fn tokenize(text: &str, chars: &[(usize, char)]) -> Result<Vec<Token>, UnitError> {
    let mut out = Vec::new();
    let mut i = 0;
    while let Some(&(pos, c)) = chars.get(i) {
        let kind = match c {
            c if c.is_whitespace() => {
                i += 1;
                continue;
            }
            '*' if matches!(chars.get(i + 1), Some((_, '*'))) => {
                i += 2;
                Kind::Pow
            }
            '*' | '.' | '·' | '⋅' | '×' => {
                i += 1;
                Kind::Mul
            }
            '/' => {
                i += 1;
                Kind::Div
            }
            '^' => {
                i += 1;
                Kind::Pow
            }
            '(' => {
                i += 1;
                Kind::Open
            }
            ')' => {
                i += 1;
                Kind::Close
            }
            '-' | '+' => {
                i += 1;
                Kind::Sign(if c == '-' { -1 } else { 1 })
            }
            c if c.is_ascii_digit() => {
                let begin = i;
                while chars
                    .get(i)
                    .is_some_and(|&(_, c)| c.is_ascii_digit() || c == '.')
                {
                    i += 1;
                }
                let s: String = chars[begin..i].iter().map(|c| c.1).collect();
                match s.parse::<f64>() {
                    Ok(v) if v.is_finite() => Kind::Number(v),
                    _ => return Err(syntax(text, pos, "malformed number")),
                }
            }
            c if is_symbol_char(c) => {
                let begin = i;
                while chars.get(i).is_some_and(|&(_, c)| is_symbol_char(c)) {
                    i += 1;
                }
                let name: String = chars[begin..i].iter().map(|c| c.1).collect();
                let exp = trailing_exponent(text, chars, &mut i)?;
                Kind::Symbol(name, exp)
            }
            other => {
                return Err(syntax(
                    text,
                    pos,
                    &format!("unexpected character `{other}`"),
                ))
            }
        };
        out.push(Token { kind, pos });
    }
    Ok(out)
}

/// An integer exponent written directly after a symbol: `m2`, `s-2`, `m²`, `s⁻¹`.
fn trailing_exponent(
    text: &str,
    chars: &[(usize, char)],
    i: &mut usize,
) -> Result<Option<Exponent>, UnitError> {
    let at = |k: usize| chars.get(k).map(|c| c.1);
    let digit_at = |k: usize| at(k).is_some_and(|c| c.is_ascii_digit());
    let sign = match at(*i) {
        Some('-') if digit_at(*i + 1) => -1,
        Some('⁻') if at(*i + 1).and_then(superscript_digit).is_some() => -1,
        _ => 1,
    };
    if sign < 0 {
        *i += 1;
    }
    if digit_at(*i) {
        let n = read_int(text, chars, i)?;
        return Ok(Some(Exponent {
            num: sign * n,
            den: 1,
        }));
    }
    let mut n: i32 = 0;
    let mut any = false;
    while let Some(digit) = at(*i).and_then(superscript_digit) {
        n = n.saturating_mul(10).saturating_add(digit);
        any = true;
        *i += 1;
    }
    if n > MAX_EXPONENT {
        return Err(syntax(text, chars[*i - 1].0, "exponent too large"));
    }
    Ok(any.then_some(Exponent {
        num: sign * n,
        den: 1,
    }))
}

struct Parser<'a> {
    text: &'a str,
    tokens: Vec<Token>,
    at: usize,
    depth: usize,
    /// Character index just past the text, for errors at the end.
    end: usize,
}

impl Parser<'_> {
    fn error(&self, position: usize, message: &str) -> UnitError {
        syntax(self.text, position, message)
    }

    fn peek(&self) -> Option<&Kind> {
        self.tokens.get(self.at).map(|t| &t.kind)
    }

    fn pos(&self) -> usize {
        self.tokens.get(self.at).map_or(self.end, |t| t.pos)
    }

    fn product(&mut self) -> Result<Unit, UnitError> {
        let first = self.factor()?;
        self.rest_of_product(first)
    }

    /// Continues a product whose first factor(s) evaluated to `acc`.
    fn rest_of_product(&mut self, mut acc: Unit) -> Result<Unit, UnitError> {
        loop {
            match self.peek() {
                Some(Kind::Mul) => {
                    self.at += 1;
                    acc = acc.times(&self.factor()?);
                }
                Some(Kind::Div) => {
                    self.at += 1;
                    acc = acc.over(&self.factor()?);
                }
                Some(Kind::Symbol(..) | Kind::Number(_) | Kind::Open) => {
                    acc = acc.times(&self.factor()?);
                }
                _ => return Ok(acc),
            }
        }
    }

    fn factor(&mut self) -> Result<Unit, UnitError> {
        let pos = self.pos();
        let (unit, attached) = self.primary()?;
        let exp = if matches!(self.peek(), Some(Kind::Pow)) {
            if attached.is_some() {
                return Err(self.error(self.pos(), "unit already has an exponent"));
            }
            self.at += 1;
            Some(self.exponent()?)
        } else {
            attached
        };
        let Some(Exponent { num, den }) = exp else {
            return Ok(unit);
        };
        let dim = unit
            .dim
            .pow_ratio(num, den)
            .ok_or_else(|| self.error(pos, &format!("power {num}/{den} is not representable")))?;
        let scale = if den == 1 {
            unit.scale.powi(num)
        } else {
            unit.scale.powf(f64::from(num) / f64::from(den))
        };
        Ok(Unit {
            scale,
            offset: 0.0,
            dim,
        })
    }

    /// A symbol, number or parenthesised product, and the exponent written directly after it.
    fn primary(&mut self) -> Result<(Unit, Option<Exponent>), UnitError> {
        let pos = self.pos();
        let Some(kind) = self.peek().cloned() else {
            return Err(self.error(pos, "expected a unit"));
        };
        self.at += 1;
        match kind {
            Kind::Symbol(name, exp) => match table::lookup(&name) {
                Some(u) => Ok((u, exp)),
                None => Err(UnitError::UnknownUnit {
                    text: self.text.to_string(),
                    suggestion: table::suggest(&name),
                    unit: name,
                }),
            },
            Kind::Number(v) if v <= 0.0 => Err(self.error(pos, "a unit factor must be positive")),
            Kind::Number(v) => Ok((
                Unit {
                    scale: v,
                    offset: 0.0,
                    dim: Dimension::NONE,
                },
                None,
            )),
            Kind::Open => {
                if self.depth >= MAX_DEPTH {
                    return Err(self.error(pos, "parentheses nested too deeply"));
                }
                self.depth += 1;
                let inner = self.product()?;
                self.depth -= 1;
                if !matches!(self.peek(), Some(Kind::Close)) {
                    return Err(self.error(self.pos(), "expected `)`"));
                }
                self.at += 1;
                Ok((inner, None))
            }
            other => Err(self.error(pos, &format!("expected a unit, found {}", other.describe()))),
        }
    }

    /// After `^`: `2`, `-2`, `+3` or `(1/2)`, `(-3/2)`.
    fn exponent(&mut self) -> Result<Exponent, UnitError> {
        let paren = matches!(self.peek(), Some(Kind::Open));
        if paren {
            self.at += 1;
        }
        let num = self.signed_int()?;
        let mut den = 1;
        if paren {
            if matches!(self.peek(), Some(Kind::Div)) {
                self.at += 1;
                den = self.signed_int()?;
                if den <= 0 {
                    return Err(self.error(self.pos(), "exponent denominator must be positive"));
                }
            }
            if !matches!(self.peek(), Some(Kind::Close)) {
                return Err(self.error(self.pos(), "expected `)` after exponent"));
            }
            self.at += 1;
        }
        Ok(Exponent { num, den })
    }

    fn signed_int(&mut self) -> Result<i32, UnitError> {
        let mut sign = 1;
        if let Some(Kind::Sign(s)) = self.peek() {
            sign = *s;
            self.at += 1;
        }
        let pos = self.pos();
        match self.peek() {
            Some(Kind::Number(v)) if v.fract() == 0.0 && *v <= f64::from(MAX_EXPONENT) => {
                let v = *v as i32;
                self.at += 1;
                Ok(sign * v)
            }
            _ => Err(self.error(pos, "expected an integer exponent")),
        }
    }
}

#[cfg(test)]
#[path = "unit_tests.rs"]
mod tests;
