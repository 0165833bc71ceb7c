//! Argument checks done in Rust before calling C, and the finiteness check of returned solutions.

use crate::error::SolverError;

/// A time argument must be finite.
pub(crate) fn validate_time(what: &str, t: f64) -> Result<(), SolverError> {
    if t.is_finite() {
        Ok(())
    } else {
        Err(SolverError::bad_input(format!(
            "{what} must be finite, got {t}"
        )))
    }
}

/// A maximum step must be finite and positive.
pub(crate) fn validate_max_step(h: f64) -> Result<(), SolverError> {
    if h.is_finite() && h > 0.0 {
        Ok(())
    } else {
        Err(SolverError::bad_input(format!(
            "max_step must be finite and > 0, got {h}"
        )))
    }
}

/// Checks that a slice has the length `n` the system declares.
pub(crate) fn check_len(what: &str, got: usize, n: usize) -> Result<(), SolverError> {
    if got == n {
        Ok(())
    } else {
        Err(SolverError::bad_input(format!(
            "{what} has length {got} but the system has {n} unknowns"
        )))
    }
}

/// Rejects non-finite entries of an input array with [`SolverError::BadInput`].
pub(crate) fn check_finite(what: &str, v: &[f64]) -> Result<(), SolverError> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(SolverError::bad_input(format!(
            "{what}[{i}] = {} is not finite",
            v[i]
        ))),
    }
}

/// Reports a NaN/inf in a solution SUNDIALS returned as [`SolverError::NonFinite`].
pub(crate) fn solution_check(t: f64, steps: i64, y: &[f64], yp: &[f64]) -> Result<(), SolverError> {
    let bad = |what: &'static str, v: &[f64]| {
        v.iter()
            .position(|x| !x.is_finite())
            .map(|index| SolverError::NonFinite {
                t,
                what,
                index,
                steps,
            })
    };
    match bad("y", y).or_else(|| bad("yp", yp)) {
        Some(e) => Err(e),
        None => Ok(()),
    }
}
