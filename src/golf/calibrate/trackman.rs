//! Reading launch-monitor averages (`data/trackman_pga_tour.csv`) into SI launch conditions and
//! measured flight outcomes.
//!
//! # File format
//! Plain CSV, one shot (club average) a line. Lines starting with `#` and blank lines are
//! comments. The first other line is the header; columns are found by name, so their order is
//! free and extra columns (club speed, smash factor, …) are ignored. The unit of each column is the
//! suffix of its name (`ball_speed_mph`), and it is converted with the engine's unit table
//! ([`crate::units::parse_unit`]) so the conversion factors are cited in one place only. The columns
//! read are [`REQUIRED_COLUMNS`].
//!
//! Every error names the file and the 1-based line, and for a bad cell also the column and the
//! text found: the file is hand-transcribed and a typo must be easy to find.

use std::path::{Path, PathBuf};

use crate::units::{parse_unit, Unit};

/// The columns a data file must have: the club name, then launch (ball speed, launch angle,
/// spin) and the three measured outcomes (max height, landing angle, carry).
pub const REQUIRED_COLUMNS: [&str; 7] = [
    "club",
    "ball_speed_mph",
    "launch_angle_deg",
    "spin_rpm",
    "max_height_yd",
    "land_angle_deg",
    "carry_yd",
];

/// One club's averages, converted to SI.
#[derive(Clone, Debug, PartialEq)]
pub struct ClubShot {
    /// Club name as written in the file (`Driver`, `7-iron`).
    pub club: String,
    /// 1-based line of the file the row came from.
    pub line: usize,
    /// Ball speed just after impact, m/s.
    pub ball_speed: f64,
    /// Vertical launch angle above the horizontal, rad.
    pub launch_angle: f64,
    /// Total spin rate, rad/s (TrackMan reports total spin; the fit treats it as pure backspin).
    pub spin_rate: f64,
    /// Measured apex height above the launch point, m.
    pub max_height: f64,
    /// Measured descent angle at landing, below the horizontal, rad.
    pub land_angle: f64,
    /// Measured carry, m.
    pub carry: f64,
}

/// A data file that could not be read or does not follow the format.
#[derive(Debug, thiserror::Error)]
pub enum DataError {
    /// The file could not be read.
    #[error("cannot read data file {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file has no header line (only comments or nothing).
    #[error("{}: no header line (only comments or blank lines)", path.display())]
    NoHeader {
        /// The file.
        path: PathBuf,
    },
    /// The header lacks a required column.
    #[error("{}:{line}: header has no column `{column}` (needed: {})", path.display(), REQUIRED_COLUMNS.join(", "))]
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// Line of the header.
        line: usize,
        /// The missing column name.
        column: &'static str,
    },
    /// A row has a different number of fields than the header.
    #[error("{}:{line}: {found} fields, the header has {expected}", path.display())]
    FieldCount {
        /// The file.
        path: PathBuf,
        /// Line of the row.
        line: usize,
        /// Number of header columns.
        expected: usize,
        /// Number of fields in the row.
        found: usize,
    },
    /// A cell that should be a number is not one, or is not finite.
    #[error("{}:{line}: column `{column}`: `{text}` is not a finite number", path.display())]
    BadNumber {
        /// The file.
        path: PathBuf,
        /// Line of the row.
        line: usize,
        /// Column name.
        column: &'static str,
        /// The text found.
        text: String,
    },
    /// A number outside the physically meaningful range (a negative speed, an angle ≥ 90°).
    #[error("{}:{line}: column `{column}`: {value} is outside {range}", path.display())]
    OutOfRange {
        /// The file.
        path: PathBuf,
        /// Line of the row.
        line: usize,
        /// Column name.
        column: &'static str,
        /// The value, in the column's unit.
        value: f64,
        /// The admissible range, as text.
        range: &'static str,
    },
    /// The header is there but no row follows.
    #[error("{}: no data rows after the header", path.display())]
    NoRows {
        /// The file.
        path: PathBuf,
    },
}

/// Reads and parses a data file (see the module docs for the format).
pub fn load_shots(path: &Path) -> Result<Vec<ClubShot>, DataError> {
    let text = std::fs::read_to_string(path).map_err(|source| DataError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_shots(&text, path)
}

/// Parses the text of a data file; `path` is only used in error messages.
pub fn parse_shots(text: &str, path: &Path) -> Result<Vec<ClubShot>, DataError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let (header_line, header) = lines.next().ok_or_else(|| DataError::NoHeader {
        path: path.to_path_buf(),
    })?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let mut index = [0usize; REQUIRED_COLUMNS.len()];
    for (slot, column) in index.iter_mut().zip(REQUIRED_COLUMNS) {
        *slot =
            names
                .iter()
                .position(|n| *n == column)
                .ok_or_else(|| DataError::MissingColumn {
                    path: path.to_path_buf(),
                    line: header_line,
                    column,
                })?;
    }
    let shots = lines
        .map(|(line, row)| {
            let fields: Vec<&str> = row.split(',').map(str::trim).collect();
            if fields.len() != names.len() {
                return Err(DataError::FieldCount {
                    path: path.to_path_buf(),
                    line,
                    expected: names.len(),
                    found: fields.len(),
                });
            }
            let cell = Cell { path, line };
            let get = |k: usize| cell.number(REQUIRED_COLUMNS[k], fields[index[k]]);
            let ball_speed = cell.check(REQUIRED_COLUMNS[1], get(1)?, 0.0, 1e3, "(0, 1000)")?;
            let launch = cell.check(REQUIRED_COLUMNS[2], get(2)?, -90.0, 90.0, "(-90, 90)")?;
            let spin = cell.check(REQUIRED_COLUMNS[3], get(3)?, -1e5, 1e5, "(-1e5, 1e5)")?;
            let height = cell.check(REQUIRED_COLUMNS[4], get(4)?, 0.0, 1e3, "(0, 1000)")?;
            let land = cell.check(REQUIRED_COLUMNS[5], get(5)?, 0.0, 90.0, "(0, 90)")?;
            let carry = cell.check(REQUIRED_COLUMNS[6], get(6)?, 0.0, 1e3, "(0, 1000)")?;
            Ok(ClubShot {
                club: fields[index[0]].to_string(),
                line,
                ball_speed: to_si("mph", ball_speed),
                launch_angle: to_si("deg", launch),
                spin_rate: to_si("rpm", spin),
                max_height: to_si("yd", height),
                land_angle: to_si("deg", land),
                carry: to_si("yd", carry),
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    if shots.is_empty() {
        return Err(DataError::NoRows {
            path: path.to_path_buf(),
        });
    }
    Ok(shots)
}

/// Converts a number in a unit of the engine's table to SI.
fn to_si(unit: &str, value: f64) -> f64 {
    unit_of(unit).to_si(value)
}

/// Converts an SI value to a unit of the engine's table (for printing in yd, deg).
pub fn from_si(unit: &str, si_value: f64) -> f64 {
    unit_of(unit).from_si(si_value)
}

/// The table unit `symbol`; the symbols used here are fixed strings that are in the table (a
/// unit test checks each), so the fallback to SI is never taken.
fn unit_of(symbol: &str) -> Unit {
    parse_unit(symbol).unwrap_or_else(|_| Unit::si(crate::units::Dimension::NONE))
}

/// Where a cell is, for error messages.
struct Cell<'a> {
    path: &'a Path,
    line: usize,
}

impl Cell<'_> {
    /// Parses a finite number.
    fn number(&self, column: &'static str, text: &str) -> Result<f64, DataError> {
        text.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| DataError::BadNumber {
                path: self.path.to_path_buf(),
                line: self.line,
                column,
                text: text.to_string(),
            })
    }

    /// Checks `lo < value < hi` (open interval).
    fn check(
        &self,
        column: &'static str,
        value: f64,
        lo: f64,
        hi: f64,
        range: &'static str,
    ) -> Result<f64, DataError> {
        if value > lo && value < hi {
            Ok(value)
        } else {
            Err(DataError::OutOfRange {
                path: self.path.to_path_buf(),
                line: self.line,
                column,
                value,
                range,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_units_exist() {
        for u in ["mph", "deg", "rpm", "yd"] {
            assert!(parse_unit(u).is_ok(), "{u}");
        }
        // 1 yd = 0.9144 m exactly (international yard, 1959).
        assert!((to_si("yd", 1.0) - 0.9144).abs() < 1e-15);
    }

    #[test]
    fn columns_in_any_order_extra_ignored() {
        let text = "# c\ncarry_yd,club,extra,land_angle_deg,max_height_yd,spin_rpm,launch_angle_deg,ball_speed_mph\n\
                    100,X,zz,45,20,60,10,100\n";
        let s = parse_shots(text, Path::new("t.csv")).unwrap();
        assert_eq!(s.len(), 1);
        assert_eq!(s[0].line, 3);
        // 100 mph = 44.704 m/s; 60 rpm = 2π rad/s.
        assert!((s[0].ball_speed - 44.704).abs() < 1e-12);
        assert!((s[0].spin_rate - std::f64::consts::TAU).abs() < 1e-12);
    }

    #[test]
    fn out_of_range_named() {
        let text =
            "club,ball_speed_mph,launch_angle_deg,spin_rpm,max_height_yd,land_angle_deg,carry_yd\n\
                    X,-5,10,60,20,45,100\n";
        let e = parse_shots(text, Path::new("t.csv"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.csv:2") && e.contains("ball_speed_mph"), "{e}");
    }
}
