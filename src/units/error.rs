//! Errors from parsing unit and quantity strings.

use super::Dimension;

/// What went wrong reading a unit (`"km/h"`) or a quantity (`"164 km/h"`).
///
/// Every variant carries the full text the user wrote, so a caller can print it without keeping
/// its own copy.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum UnitError {
    /// A unit symbol that is neither in the table nor a prefixed table unit.
    #[error("unknown unit `{unit}` in `{text}`{}", suggestion_note(.suggestion))]
    UnknownUnit {
        /// The whole text being parsed.
        text: String,
        /// The offending symbol.
        unit: String,
        /// The closest known unit name by edit distance, if one is close (`rmp` → `rpm`).
        suggestion: Option<String>,
    },
    /// The text does not start with a number (a quantity needs one: `"3 m"`, not `"m"`).
    #[error("`{text}` does not start with a number")]
    BadNumber {
        /// The whole text being parsed.
        text: String,
    },
    /// The quantity's unit has a different dimension than the one expected.
    #[error("`{text}` has dimension {found}, expected {expected}")]
    Mismatch {
        /// The whole text being parsed.
        text: String,
        /// The dimension required by the declaration.
        expected: Dimension,
        /// The dimension of the unit written.
        found: Dimension,
    },
    /// The unit expression is malformed.
    #[error("bad unit syntax in `{text}` at character {position}: {message}")]
    Syntax {
        /// The whole text being parsed.
        text: String,
        /// 0-based character (not byte) index into `text` where the problem was noticed.
        position: usize,
        /// What was expected or found.
        message: String,
    },
    /// The number or its conversion to SI overflowed to infinity (or is NaN).
    #[error("`{text}` is not a finite number in SI units")]
    NotFinite {
        /// The whole text being parsed.
        text: String,
    },
}

fn suggestion_note(s: &Option<String>) -> String {
    match s {
        Some(s) => format!(" (did you mean `{s}`?)"),
        None => String::new(),
    }
}
