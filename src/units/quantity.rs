//! Quantities: a number followed by an optional unit (`"10.5 deg"`, `"1620rpm"`, `"-3"`),
//! converted to SI at load.

use super::{unit::parse_unit_in, Dimension, Unit, UnitError};

/// A parsed quantity, already in SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quantity {
    /// The value in coherent SI units (`"164 km/h"` → 45.56 m/s).
    pub si_value: f64,
    /// The dimension of the unit written ([`Dimension::NONE`] for a bare number).
    pub dim: Dimension,
    /// Whether a unit was written. A bare number (`"-3"`) has `had_unit == false`; what it means
    /// is the caller's decision ([`quantity_in`] takes it as SI, [`quantity_in_unit`] as a
    /// declared unit).
    pub had_unit: bool,
}

/// Parses `"<number> [unit]"`: `"10.5 deg"`, `"1620rpm"`, `"45.5 in"`, `"-3"`, `"164 km/h"`,
/// `"1.2e3 N*m"`, `"3/s"`. Space between number and unit is optional.
///
/// The number is a decimal with optional sign and exponent (`-1.5e-3`); `inf` and `nan` are not
/// numbers here. A value that is not finite in SI is [`UnitError::NotFinite`].
///
/// ```
/// use fairway::units::{parse_quantity, Dimension};
/// let q = parse_quantity("150 mph").unwrap();
/// assert!((q.si_value - 67.056).abs() < 1e-12);
/// assert_eq!(q.dim, Dimension::VELOCITY);
/// ```
pub fn parse_quantity(text: &str) -> Result<Quantity, UnitError> {
    let trimmed_start = text.len() - text.trim_start().len();
    let number_end = scan_number(text, trimmed_start).ok_or_else(|| UnitError::BadNumber {
        text: text.to_string(),
    })?;
    let value: f64 = text[trimmed_start..number_end]
        .parse()
        .map_err(|_| UnitError::BadNumber {
            text: text.to_string(),
        })?;
    let not_finite = || UnitError::NotFinite {
        text: text.to_string(),
    };
    if !value.is_finite() {
        return Err(not_finite());
    }
    let rest = &text[number_end..];
    if rest.trim().is_empty() {
        return Ok(Quantity {
            si_value: value,
            dim: Dimension::NONE,
            had_unit: false,
        });
    }
    let unit_start = number_end + (rest.len() - rest.trim_start().len());
    let unit = parse_unit_in(text, unit_start)?;
    let si_value = unit.to_si(value);
    if !si_value.is_finite() {
        return Err(not_finite());
    }
    Ok(Quantity {
        si_value,
        dim: unit.dim,
        had_unit: true,
    })
}

/// Converts a quantity string to SI, checking its dimension against `expected` (the declared
/// unit's dimension).
///
/// **A bare number is taken to be in SI** and is not checked: `"0.5"` for a length is 0.5 m, and
/// `"1.2"` for an angle is 1.2 rad. A number with a unit of another dimension is
/// [`UnitError::Mismatch`], naming both dimensions.
pub fn quantity_in(text: &str, expected: &Dimension) -> Result<f64, UnitError> {
    let q = parse_quantity(text)?;
    if q.had_unit && q.dim != *expected {
        return Err(UnitError::Mismatch {
            text: text.to_string(),
            expected: *expected,
            found: q.dim,
        });
    }
    Ok(q.si_value)
}

/// Like [`quantity_in`], but a bare number is in `unit` rather than in SI: with `unit` = `deg`,
/// `"10.5"` is 0.1833 rad. Useful where a file declares the unit its plain numbers are written in.
pub fn quantity_in_unit(text: &str, unit: &Unit) -> Result<f64, UnitError> {
    let q = parse_quantity(text)?;
    if !q.had_unit {
        let si = unit.to_si(q.si_value);
        return if si.is_finite() {
            Ok(si)
        } else {
            Err(UnitError::NotFinite {
                text: text.to_string(),
            })
        };
    }
    quantity_in(text, &unit.dim)
}

/// The byte index just past a decimal number starting at `start` (`[+-] digits [. digits]
/// [(e|E) [+-] digits]`, at least one mantissa digit), or `None` if there is none.
fn scan_number(text: &str, start: usize) -> Option<usize> {
    let b = text.as_bytes();
    let digits = |mut i: usize| {
        while b.get(i).is_some_and(u8::is_ascii_digit) {
            i += 1;
        }
        i
    };
    let mut i = start;
    if matches!(b.get(i), Some(b'+' | b'-')) {
        i += 1;
    }
    let int_end = digits(i);
    let mut end = int_end;
    let mut mantissa_digits = int_end - i;
    if b.get(end) == Some(&b'.') {
        let frac_end = digits(end + 1);
        mantissa_digits += frac_end - (end + 1);
        end = frac_end;
    }
    if mantissa_digits == 0 {
        return None;
    }
    // An exponent only if digits follow: `2em` is 2 followed by the unit `em`.
    if matches!(b.get(end), Some(b'e' | b'E')) {
        let mut j = end + 1;
        if matches!(b.get(j), Some(b'+' | b'-')) {
            j += 1;
        }
        let exp_end = digits(j);
        if exp_end > j {
            end = exp_end;
        }
    }
    Some(end)
}

#[cfg(test)]
#[path = "quantity_tests.rs"]
mod tests;
