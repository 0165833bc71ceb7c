//! Swing files: the 13 optimisation variables of McNally & McPhee (2018), Table 1, each with
//! its bounds, and the generator timings the paper derives from them (section 2.3).
//!
//! A swing file (`models/golf/swings/table1.toml`) is TOML:
//!
//! ```toml
//! description = "..."
//! source = "..."
//! [variables]
//! r          = { lower = 0.3, upper = 1.2, value = 0.856 }
//! P_off_back = { lower = 0.5, upper = 0.8, value = 0.688 }
//! # ... all 13 variables of Table 1
//! ```
//!
//! Every key is checked (`deny_unknown_fields`): a typo is an error at its line, and a value
//! outside its bounds is an error naming the variable, the value, the bounds and the line.
//!
//! The timings the table omits follow from the paper's three assumptions (section 2.3):
//! 1. torso and shoulder share their timings (`TS`);
//! 2. the pelvis, torso/shoulder and arm backswing generators switch on at t = 0;
//! 3. the pelvis and torso/shoulder downswing generators switch on `tau_deact` after their
//!    backswing generators switch off (`tau_deact` = 40 ms in \[McNally2018], after its refs.
//!    2 and 5).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::Deserialize;
use thiserror::Error;
use toml::Spanned;

use crate::model::{Location, SourceFile};

/// Why a swing file could not be used.
#[derive(Debug, Error)]
pub enum SwingFileError {
    /// The file could not be read.
    #[error("cannot read swing file {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// TOML syntax, an unknown or a missing key.
    #[error("{loc}: {message}")]
    Toml {
        /// Where.
        loc: Location,
        /// The parser's message.
        message: String,
    },
    /// A variable whose lower bound is above its upper bound.
    #[error("{loc}: `{name}`: lower bound {lower} is above the upper bound {upper}")]
    Bounds {
        /// Where the variable is written.
        loc: Location,
        /// Variable name (as in the file).
        name: &'static str,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// A value outside its bounds (or not finite).
    #[error("{loc}: `{name}` = {value} is outside its bounds [{lower}, {upper}]")]
    OutOfBounds {
        /// Where the value is written.
        loc: Location,
        /// Variable name.
        name: &'static str,
        /// The value.
        value: f64,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// A generator that would switch off before it switches on.
    #[error("{loc}: `{off}` = {off_value} s is before `{on}` = {on_value} s: a generator must switch on before it switches off")]
    Order {
        /// Where the off time is written.
        loc: Location,
        /// The switch-on time's name (derived names such as `P_on_down` included).
        on: &'static str,
        /// Its value, s.
        on_value: f64,
        /// The switch-off time's name.
        off: &'static str,
        /// Its value, s.
        off_value: f64,
    },
}

/// One variable as written: bounds and value, each with its span.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct VariableSchema {
    lower: Spanned<f64>,
    upper: Spanned<f64>,
    value: Spanned<f64>,
}

/// The 13 variables of Table 1 (all required).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
struct VariablesSchema {
    r: Spanned<VariableSchema>,
    h_p: Spanned<VariableSchema>,
    P_off_back: Spanned<VariableSchema>,
    TS_off_back: Spanned<VariableSchema>,
    A_off_back: Spanned<VariableSchema>,
    W_on_back: Spanned<VariableSchema>,
    W_off_back: Spanned<VariableSchema>,
    P_off_down: Spanned<VariableSchema>,
    TS_off_down: Spanned<VariableSchema>,
    A_on_down: Spanned<VariableSchema>,
    A_off_down: Spanned<VariableSchema>,
    W_on_down: Spanned<VariableSchema>,
    W_off_down: Spanned<VariableSchema>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SwingSchema {
    #[serde(default)]
    description: String,
    #[serde(default)]
    source: String,
    variables: VariablesSchema,
}

/// One optimisation variable with its bounds.
#[derive(Clone, Debug)]
pub struct Bounded {
    /// The value (s for times, dimensionless for `r` and `h_p`).
    pub value: f64,
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
    /// Where the value is written.
    pub loc: Location,
}

/// The names of Table 1's variables, in the table's order.
pub const VARIABLE_NAMES: [&str; 13] = [
    "r",
    "h_p",
    "P_off_back",
    "TS_off_back",
    "A_off_back",
    "W_on_back",
    "W_off_back",
    "P_off_down",
    "TS_off_down",
    "A_on_down",
    "A_off_down",
    "W_on_down",
    "W_off_down",
];

/// A swing file: Table 1's variables, validated against their bounds.
#[derive(Clone, Debug)]
pub struct SwingFile {
    /// What the swing is.
    pub description: String,
    /// Where the numbers come from.
    pub source: String,
    /// The variables in the order of [`VARIABLE_NAMES`].
    pub variables: Vec<Bounded>,
}

/// On and off time of one torque generator, s (\[McNally2018] eq. 1: `t` counts from `on`, `t'`
/// from `off`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Switching {
    /// Activation time, s.
    pub on: f64,
    /// Deactivation time, s.
    pub off: f64,
}

/// The backswing and downswing generators of one degree of freedom.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointTiming {
    /// The backswing generator (negative T_m).
    pub back: Switching,
    /// The downswing generator.
    pub down: Switching,
}

/// A generator that switches off before it switches on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrderViolation {
    /// The switch-on time's name (derived names such as `P_on_down` included).
    pub on: &'static str,
    /// Its value, s.
    pub on_value: f64,
    /// The switch-off time's name.
    pub off: &'static str,
    /// Its value, s.
    pub off_value: f64,
    /// Index of the off time in [`VARIABLE_NAMES`].
    pub off_index: usize,
}

/// Every generator timing of a swing plus `r` and `h_p`: what the golfer model needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwingTimings {
    /// Shoulder torque ratio (\[McNally2018] eqs. 2-3), dimensionless.
    pub r: f64,
    /// Pelvis height / standing height, dimensionless.
    pub h_p: f64,
    /// Pelvis (P).
    pub pelvis: JointTiming,
    /// Torso and both shoulder DOFs (TS, shared timings).
    pub torso_shoulder: JointTiming,
    /// Arm about its long axis (A).
    pub arm: JointTiming,
    /// Wrist cock (W).
    pub wrist: JointTiming,
}

impl SwingTimings {
    /// The start of the downswing, s: the first switch-on of a downswing generator (for Table 1
    /// the torso and shoulders', 0.659 s, before the body stops turning back at the top).
    pub fn downswing_start(&self) -> f64 {
        [self.pelvis, self.torso_shoulder, self.arm, self.wrist]
            .iter()
            .map(|j| j.down.on)
            .fold(f64::INFINITY, f64::min)
    }

    /// The timings as `(golfer parameter name, value)` pairs: `r`, `h_p` and
    /// `{P,TS,A,W}_{on,off}_{back,down}` (the top-level parameters of the `Golfer` model),
    /// except `P_on_down` and `TS_on_down`: the golfer derives those from the backswing
    /// switch-offs and its own `tau_deact` (assumption 3 of the module doc), so they are `final`
    /// there and cannot be set.
    pub fn assignments(&self) -> Vec<(&'static str, f64)> {
        let mut out = vec![("r", self.r), ("h_p", self.h_p)];
        for (names, j) in [
            (["P_on_back", "P_off_back", "", "P_off_down"], &self.pelvis),
            (
                ["TS_on_back", "TS_off_back", "", "TS_off_down"],
                &self.torso_shoulder,
            ),
            (
                ["A_on_back", "A_off_back", "A_on_down", "A_off_down"],
                &self.arm,
            ),
            (
                ["W_on_back", "W_off_back", "W_on_down", "W_off_down"],
                &self.wrist,
            ),
        ] {
            let values = [j.back.on, j.back.off, j.down.on, j.down.off];
            out.extend(
                names
                    .into_iter()
                    .zip(values)
                    .filter(|(name, _)| !name.is_empty()),
            );
        }
        out
    }
}

impl SwingFile {
    /// Reads and validates a swing file from the disk.
    pub fn read(path: &Path) -> Result<Self, SwingFileError> {
        let text = std::fs::read_to_string(path).map_err(|source| SwingFileError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(path, text)
    }

    /// Parses and validates swing-file text; `path` names it in errors.
    pub fn parse(path: &Path, text: impl Into<String>) -> Result<Self, SwingFileError> {
        let source = SourceFile::new(path, text);
        let schema: SwingSchema =
            toml::from_str(source.text()).map_err(|e| SwingFileError::Toml {
                loc: Location::in_file(&source, e.span().map_or(0, |s| s.start)),
                message: e.message().trim().to_string(),
            })?;
        let v = &schema.variables;
        let written = [
            &v.r,
            &v.h_p,
            &v.P_off_back,
            &v.TS_off_back,
            &v.A_off_back,
            &v.W_on_back,
            &v.W_off_back,
            &v.P_off_down,
            &v.TS_off_down,
            &v.A_on_down,
            &v.A_off_down,
            &v.W_on_down,
            &v.W_off_down,
        ];
        let mut variables = Vec::with_capacity(written.len());
        for (name, var) in VARIABLE_NAMES.into_iter().zip(written) {
            variables.push(bounded(&source, name, var.get_ref())?);
        }
        Ok(Self {
            description: schema.description,
            source: schema.source,
            variables,
        })
    }

    /// The variable called `name` (one of [`VARIABLE_NAMES`]).
    pub fn get(&self, name: &str) -> Option<&Bounded> {
        VARIABLE_NAMES
            .iter()
            .position(|n| *n == name)
            .map(|k| &self.variables[k])
    }

    fn value(&self, k: usize) -> f64 {
        self.variables[k].value
    }

    /// Every generator that would switch off before it switches on (the paper's box allows it:
    /// `W_on_back` may reach 0.6 s and `W_off_back` start at 0.4 s), in the order of the
    /// generators; `tau_deact` as for [`timings`](Self::timings), which refuses the first of
    /// them.
    pub fn order_violations(&self, tau_deact: f64) -> Vec<OrderViolation> {
        let v = |k: usize| self.value(k);
        // (on name, on value, off name, index of the off variable in the file)
        let checks = [
            ("P_on_back", 0.0, "P_off_back", 2),
            ("TS_on_back", 0.0, "TS_off_back", 3),
            ("A_on_back", 0.0, "A_off_back", 4),
            ("W_on_back", v(5), "W_off_back", 6),
            ("P_on_down", v(2) + tau_deact, "P_off_down", 7),
            ("TS_on_down", v(3) + tau_deact, "TS_off_down", 8),
            ("A_on_down", v(9), "A_off_down", 10),
            ("W_on_down", v(11), "W_off_down", 12),
        ];
        checks
            .into_iter()
            .filter(|&(_, on_value, _, k)| v(k) < on_value)
            .map(|(on, on_value, off, off_index)| OrderViolation {
                on,
                on_value,
                off,
                off_value: v(off_index),
                off_index,
            })
            .collect()
    }

    /// The full set of generator timings, derived with the paper's assumptions (module doc);
    /// `tau_deact` is the deactivation time constant, s (40 ms in the paper). Every generator
    /// must switch on no later than it switches off.
    pub fn timings(&self, tau_deact: f64) -> Result<SwingTimings, SwingFileError> {
        let [r, h_p, p_off_b, ts_off_b, a_off_b, w_on_b, w_off_b, p_off_d, ts_off_d, a_on_d, a_off_d, w_on_d, w_off_d] =
            std::array::from_fn(|k| self.value(k));
        let t = SwingTimings {
            r,
            h_p,
            pelvis: JointTiming {
                back: Switching {
                    on: 0.0,
                    off: p_off_b,
                },
                down: Switching {
                    on: p_off_b + tau_deact,
                    off: p_off_d,
                },
            },
            torso_shoulder: JointTiming {
                back: Switching {
                    on: 0.0,
                    off: ts_off_b,
                },
                down: Switching {
                    on: ts_off_b + tau_deact,
                    off: ts_off_d,
                },
            },
            arm: JointTiming {
                back: Switching {
                    on: 0.0,
                    off: a_off_b,
                },
                down: Switching {
                    on: a_on_d,
                    off: a_off_d,
                },
            },
            wrist: JointTiming {
                back: Switching {
                    on: w_on_b,
                    off: w_off_b,
                },
                down: Switching {
                    on: w_on_d,
                    off: w_off_d,
                },
            },
        };
        if let Some(v) = self.order_violations(tau_deact).into_iter().next() {
            return Err(SwingFileError::Order {
                loc: self.variables[v.off_index].loc.clone(),
                on: v.on,
                on_value: v.on_value,
                off: v.off,
                off_value: v.off_value,
            });
        }
        Ok(t)
    }
}

fn bounded(
    source: &Arc<SourceFile>,
    name: &'static str,
    v: &VariableSchema,
) -> Result<Bounded, SwingFileError> {
    let (lower, upper, value) = (*v.lower.get_ref(), *v.upper.get_ref(), *v.value.get_ref());
    if lower.partial_cmp(&upper).is_none_or(|o| o.is_gt()) {
        return Err(SwingFileError::Bounds {
            loc: Location::in_file(source, v.lower.span().start),
            name,
            lower,
            upper,
        });
    }
    let loc = Location::in_file(source, v.value.span().start);
    if !(lower..=upper).contains(&value) {
        return Err(SwingFileError::OutOfBounds {
            loc,
            name,
            value,
            lower,
            upper,
        });
    }
    Ok(Bounded {
        value,
        lower,
        upper,
        loc,
    })
}

impl SwingFile {
    /// The file as TOML in the format of `models/golf/swings/table1.toml` (every variable with
    /// its bounds and value), which [`SwingFile::parse`] reads back to the same numbers: each
    /// value is written in Rust's shortest round-trip form. `header` is written first as `#`
    /// comment lines.
    pub fn to_toml(&self, header: &str) -> String {
        let mut out = String::new();
        for line in header.lines() {
            out.push_str(if line.is_empty() { "#" } else { "# " });
            out.push_str(line);
            out.push('\n');
        }
        if !header.is_empty() {
            out.push('\n');
        }
        let quoted = |s: &str| toml::Value::String(s.to_string()).to_string();
        out.push_str(&format!("description = {}\n", quoted(&self.description)));
        out.push_str(&format!(
            "source = {}\n\n[variables]\n",
            quoted(&self.source)
        ));
        for (name, b) in VARIABLE_NAMES.iter().zip(&self.variables) {
            out.push_str(&format!(
                "{name:<11} = {{ lower = {:?}, upper = {:?}, value = {:?} }}\n",
                b.lower, b.upper, b.value
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TABLE1: &str = include_str!("../../../models/golf/swings/table1.toml");

    fn table1() -> SwingFile {
        SwingFile::parse(Path::new("table1.toml"), TABLE1).unwrap()
    }

    #[test]
    fn table1_reads_with_the_papers_solution() {
        let s = table1();
        assert_eq!(s.variables.len(), 13);
        assert_eq!(s.get("r").unwrap().value, 0.856);
        assert_eq!(s.get("W_off_back").unwrap().value, 0.771);
        assert_eq!(s.get("A_off_down").unwrap().upper, 1.0);
    }

    #[test]
    fn derived_timings_follow_the_papers_assumptions() {
        let t = table1().timings(0.040).unwrap();
        // golf-data §8.1: TS_on,down = 0.619 + 0.040 = 0.659 s, P_on,down = 0.728 s.
        assert!((t.torso_shoulder.down.on - 0.659).abs() < 1e-12);
        assert!((t.pelvis.down.on - 0.728).abs() < 1e-12);
        assert_eq!(t.pelvis.back.on, 0.0);
        assert_eq!(t.torso_shoulder.back.on, 0.0);
        assert_eq!(t.arm.back.on, 0.0);
        assert_eq!(t.wrist.back.on, 0.252);
        assert_eq!(t.arm.down.on, 0.888);
        let a = t.assignments();
        // 18 timings and ratios, less the two downswing onsets the golfer derives itself.
        assert_eq!(a.len(), 16);
        assert!(a.contains(&("W_on_down", 0.899)));
        // TS_on_down = 0.619 + 0.040 is the first downswing switch-on (P 0.728, A 0.888, W 0.899).
        assert!((t.downswing_start() - 0.659).abs() < 1e-12);
        assert!(!a
            .iter()
            .any(|(n, _)| *n == "P_on_down" || *n == "TS_on_down"));
    }

    #[test]
    fn out_of_bounds_value_names_the_variable_and_line() {
        let text = TABLE1.replace(
            "P_off_back  = { lower = 0.5,  upper = 0.8,  value = 0.688 }",
            "P_off_back  = { lower = 0.5,  upper = 0.8,  value = 0.9 }",
        );
        let line = text
            .lines()
            .position(|l| l.starts_with("P_off_back"))
            .unwrap()
            + 1;
        let e = SwingFile::parse(Path::new("s.toml"), text)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with(&format!("s.toml:{line}:")), "{e}");
        assert!(
            e.contains("`P_off_back` = 0.9 is outside its bounds [0.5, 0.8]"),
            "{e}"
        );
    }

    #[test]
    fn unknown_key_is_an_error_at_its_line() {
        let text = TABLE1.replace("W_on_down   =", "W_on_dwn    =");
        let line = text
            .lines()
            .position(|l| l.starts_with("W_on_dwn"))
            .unwrap()
            + 1;
        let e = SwingFile::parse(Path::new("s.toml"), text)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with(&format!("s.toml:{line}:")), "{e}");
        assert!(e.contains("W_on_dwn"), "{e}");
    }

    #[test]
    fn a_generator_off_before_on_is_rejected() {
        let text = TABLE1.replace(
            "A_on_down   = { lower = 0.7,  upper = 1.0,  value = 0.888 }",
            "A_on_down   = { lower = 0.7,  upper = 1.0,  value = 0.995 }",
        );
        let e = table_err(&text, 0.04);
        assert!(
            e.contains("`A_off_down` = 0.987 s is before `A_on_down` = 0.995 s"),
            "{e}"
        );
    }

    fn table_err(text: &str, tau: f64) -> String {
        SwingFile::parse(Path::new("s.toml"), text)
            .unwrap()
            .timings(tau)
            .unwrap_err()
            .to_string()
    }
}
