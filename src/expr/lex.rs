//! Tokens of the model-file expression text (see [`parse`](super::parse) for the grammar).

use super::arena::CmpOp;
use super::parse::{ParseError, ParseErrorKind};

/// A byte range `start..end` in an expression text.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Span {
    /// First byte.
    pub start: usize,
    /// One past the last byte.
    pub end: usize,
}

/// A token kind. Names carry no text: the parser slices it from the source by span.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Tok {
    Num(f64),
    Name,
    LParen,
    RParen,
    Comma,
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    Cmp(CmpOp),
    Eq,
    /// After the last token; its span is the empty range at the end of the text.
    End,
}

/// A token and where it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Token {
    pub tok: Tok,
    pub span: Span,
}

fn is_ident_start(b: u8) -> bool {
    b.is_ascii_alphabetic() || b == b'_'
}

fn is_ident_char(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// Splits `text` into tokens, ending with [`Tok::End`].
pub(super) fn lex(text: &str) -> Result<Vec<Token>, ParseError> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        let start = i;
        let single = |tok| Some((tok, 1));
        let simple = match b {
            b'(' => single(Tok::LParen),
            b')' => single(Tok::RParen),
            b',' => single(Tok::Comma),
            b'+' => single(Tok::Plus),
            b'-' => single(Tok::Minus),
            b'*' => single(Tok::Star),
            b'/' => single(Tok::Slash),
            b'^' => single(Tok::Caret),
            b'=' => single(Tok::Eq),
            b'<' | b'>' => {
                let eq = bytes.get(i + 1) == Some(&b'=');
                let op = match (b, eq) {
                    (b'<', false) => CmpOp::Lt,
                    (b'<', true) => CmpOp::Le,
                    (_, false) => CmpOp::Gt,
                    (_, true) => CmpOp::Ge,
                };
                Some((Tok::Cmp(op), 1 + usize::from(eq)))
            }
            _ => None,
        };
        if let Some((tok, len)) = simple {
            i += len;
            out.push(Token {
                tok,
                span: Span { start, end: i },
            });
            continue;
        }
        if b.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        if b.is_ascii_digit() || (b == b'.' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit)) {
            let (v, end) = number(text, start)?;
            i = end;
            out.push(Token {
                tok: Tok::Num(v),
                span: Span { start, end },
            });
            continue;
        }
        if is_ident_start(b) {
            i = name_end(text, start)?;
            out.push(Token {
                tok: Tok::Name,
                span: Span { start, end: i },
            });
            continue;
        }
        // Anything else, including non-ASCII: report the whole character.
        let ch = text[start..].chars().next().unwrap_or('\u{fffd}');
        let ws = ch.is_whitespace();
        if ws {
            i += ch.len_utf8();
            continue;
        }
        return Err(ParseError {
            span: Span {
                start,
                end: start + ch.len_utf8(),
            },
            kind: ParseErrorKind::UnexpectedChar { ch },
        });
    }
    out.push(Token {
        tok: Tok::End,
        span: Span {
            start: text.len(),
            end: text.len(),
        },
    });
    Ok(out)
}

/// A number literal starting at `start`: its value and end.
fn number(text: &str, start: usize) -> Result<(f64, usize), ParseError> {
    let bytes = text.as_bytes();
    let digits = |mut i: usize| {
        while bytes.get(i).is_some_and(u8::is_ascii_digit) {
            i += 1;
        }
        i
    };
    let mut i = digits(start);
    if bytes.get(i) == Some(&b'.') {
        i = digits(i + 1);
    }
    let mut bad: Option<&'static str> = None;
    if matches!(bytes.get(i), Some(b'e' | b'E')) {
        let mut j = i + 1;
        if matches!(bytes.get(j), Some(b'+' | b'-')) {
            j += 1;
        }
        if bytes.get(j).is_some_and(u8::is_ascii_digit) {
            i = digits(j);
        } else {
            i = j;
            bad = Some("the exponent has no digits");
        }
    }
    // A literal running straight into a name or another dot (`2x`, `1.2.3`) is a typo, not an
    // implicit product.
    if bytes.get(i).is_some_and(|&b| is_ident_char(b) || b == b'.') {
        while bytes.get(i).is_some_and(|&b| is_ident_char(b) || b == b'.') {
            i += 1;
        }
        bad = bad.or(Some("a number must be followed by an operator, `,` or `)`"));
    }
    let lit = &text[start..i];
    let err = |reason| ParseError {
        span: Span { start, end: i },
        kind: ParseErrorKind::BadNumber {
            text: lit.to_owned(),
            reason,
        },
    };
    if let Some(reason) = bad {
        return Err(err(reason));
    }
    match lit.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok((v, i)),
        Ok(_) => Err(err("too large for a 64-bit float")),
        Err(_) => Err(err("not a number")),
    }
}

/// The end of a dotted name starting at `start` (an identifier start character).
fn name_end(text: &str, start: usize) -> Result<usize, ParseError> {
    let bytes = text.as_bytes();
    let mut i = start;
    loop {
        while bytes.get(i).copied().is_some_and(is_ident_char) {
            i += 1;
        }
        if bytes.get(i) != Some(&b'.') {
            return Ok(i);
        }
        if !bytes.get(i + 1).copied().is_some_and(is_ident_start) {
            return Err(ParseError {
                span: Span { start, end: i + 1 },
                kind: ParseErrorKind::BadName {
                    text: text[start..i + 1].to_owned(),
                },
            });
        }
        i += 1;
    }
}
