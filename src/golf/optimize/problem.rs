//! The search space of the swing optimizer: Table 1's 13 variables, their bounds taken from a
//! swing file (`models/golf/swings/table1.toml` holds the paper's), and the way back from a
//! point to a swing file that the drive (and `fairway drive --swing`) reads.

use serde::Serialize;
use thiserror::Error;

use crate::golf::swing::{Bounded, SwingFile, VARIABLE_NAMES};
use crate::optimize::Bound;

/// Why a problem could not be set up.
#[derive(Debug, Error)]
pub enum ProblemError {
    /// A requested bound outside the swing file's.
    #[error("`{name}`: bounds [{lower}, {upper}] are outside the swing file's [{file_lower}, {file_upper}]")]
    OutsideFile {
        /// The variable.
        name: String,
        /// The requested lower bound.
        lower: f64,
        /// The requested upper bound.
        upper: f64,
        /// The file's lower bound.
        file_lower: f64,
        /// The file's upper bound.
        file_upper: f64,
    },
    /// A point with the wrong number of coordinates.
    #[error("a swing has {expected} variables, the point has {got}")]
    Dimension {
        /// Always 13.
        expected: usize,
        /// What was given.
        got: usize,
    },
}

/// One variable of the search: its name and bounds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Variable {
    /// Name as in Table 1 and the swing file.
    pub name: &'static str,
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
}

/// The 13 variables with their bounds, and the swing file the points are written into.
#[derive(Clone, Debug)]
pub struct SwingProblem {
    template: SwingFile,
    variables: Vec<Variable>,
}

impl SwingProblem {
    /// The problem of swing file `file`: its bounds, in Table 1's order.
    pub fn new(file: SwingFile) -> Self {
        let variables = VARIABLE_NAMES
            .iter()
            .zip(&file.variables)
            .map(|(&name, b)| Variable {
                name,
                lower: b.lower,
                upper: b.upper,
            })
            .collect();
        Self {
            template: file,
            variables,
        }
    }

    /// The same problem with the bounds of `name` narrowed to `[lower, upper]`, which must lie
    /// inside the file's (a search never leaves the bounds the swing file states).
    pub fn narrowed(mut self, name: &str, lower: f64, upper: f64) -> Result<Self, ProblemError> {
        let v = self
            .variables
            .iter_mut()
            .find(|v| v.name == name)
            .ok_or_else(|| ProblemError::OutsideFile {
                name: name.into(),
                lower,
                upper,
                file_lower: f64::NAN,
                file_upper: f64::NAN,
            })?;
        if !(lower >= v.lower && upper <= v.upper && lower <= upper) {
            return Err(ProblemError::OutsideFile {
                name: name.into(),
                lower,
                upper,
                file_lower: v.lower,
                file_upper: v.upper,
            });
        }
        v.lower = lower;
        v.upper = upper;
        Ok(self)
    }

    /// The variables in Table 1's order.
    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }

    /// The bounds, as the optimization layer takes them.
    pub fn bounds(&self) -> Vec<Bound> {
        self.variables
            .iter()
            .map(|v| Bound::new(v.lower, v.upper))
            .collect()
    }

    /// The swing file's own values (for Table 1, the paper's optimum).
    pub fn file_point(&self) -> Vec<f64> {
        self.template.variables.iter().map(|b| b.value).collect()
    }

    /// The swing file whose variables are `x` (bounds as in the problem's file), described by
    /// `description`.
    pub fn swing_at(&self, x: &[f64], description: &str) -> Result<SwingFile, ProblemError> {
        if x.len() != self.variables.len() {
            return Err(ProblemError::Dimension {
                expected: self.variables.len(),
                got: x.len(),
            });
        }
        let mut file = self.template.clone();
        file.description = description.into();
        for (b, &value) in file.variables.iter_mut().zip(x) {
            *b = Bounded { value, ..b.clone() };
        }
        Ok(file)
    }

    /// A point drawn uniformly inside the bounds from `uniform`, which returns numbers in
    /// [0, 1).
    pub fn draw(&self, mut uniform: impl FnMut() -> f64) -> Vec<f64> {
        self.variables
            .iter()
            .map(|v| (v.lower + uniform() * (v.upper - v.lower)).clamp(v.lower, v.upper))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::golf::swing;
    use std::path::Path;

    #[test]
    fn a_point_written_as_a_swing_file_reads_back_to_the_same_bits() {
        let problem = SwingProblem::new(swing::table1().unwrap());
        let x: Vec<f64> = problem
            .variables()
            .iter()
            .map(|v| v.lower + (v.upper - v.lower) / 3.0)
            .collect();
        let file = problem.swing_at(&x, "a \"quoted\" swing").unwrap();
        let text = file.to_toml("header line\n\nafter a blank");
        assert!(
            text.starts_with("# header line\n#\n# after a blank\n"),
            "{text}"
        );
        let back = SwingFile::parse(Path::new("best.toml"), text).unwrap();
        assert_eq!(back.description, "a \"quoted\" swing");
        for ((b, a), v) in back.variables.iter().zip(&x).zip(problem.variables()) {
            assert_eq!(b.value.to_bits(), a.to_bits());
            assert_eq!((b.lower, b.upper), (v.lower, v.upper));
        }
    }

    #[test]
    fn bounds_can_only_narrow() {
        let problem = SwingProblem::new(swing::table1().unwrap());
        let p = problem.clone().narrowed("W_off_down", 0.9, 1.0).unwrap();
        assert_eq!(p.bounds()[12], Bound::new(0.9, 1.0));
        assert!(problem.clone().narrowed("W_off_down", 0.7, 1.0).is_err());
        assert!(problem.narrowed("W_off_down", 0.95, 0.9).is_err());
    }
}
