//! The table of known unit symbols and SI prefixes, and look-up with typo suggestions.
//!
//! Sources for every factor (all are exact by definition unless noted):
//! - [SI] BIPM, *The International System of Units*, 9th ed. (2019): base and named derived units
//!   (Tables 2 and 4), prefixes (Table 7), non-SI units accepted for use with the SI (Table 8:
//!   minute, hour, day, degree = π/180 rad, litre = 10⁻³ m³, bar = 10⁵ Pa).
//! - [NIST] NIST Special Publication 811 (2008), Appendix B.8/B.9, which restates the
//!   international yard and pound agreement of 1959: in = 0.0254 m, ft = 0.3048 m,
//!   yd = 0.9144 m, mi = 1609.344 m, lb = 0.45359237 kg, oz = lb/16; and standard atmosphere =
//!   101 325 Pa, nautical mile = 1852 m, °F: T/K = (t/°F + 459.67)/1.8.
//! - [gn] Standard acceleration of gravity gₙ = 9.80665 m/s² (3rd CGPM, 1901; NIST SP 811 B.8),
//!   which defines lbf = lb·gₙ and kgf = kg·gₙ.

use super::{Dimension, Unit};
use std::f64::consts::PI;

/// One row of the unit table.
struct Def {
    name: &'static str,
    scale: f64,
    offset: f64,
    dim: Dimension,
    /// Whether SI prefixes may be attached (`km`, `mrad`); never for offset units or non-SI units.
    prefixable: bool,
}

const fn si(name: &'static str, dim: Dimension) -> Def {
    Def {
        name,
        scale: 1.0,
        offset: 0.0,
        dim,
        prefixable: true,
    }
}

const fn other(name: &'static str, scale: f64, dim: Dimension) -> Def {
    Def {
        name,
        scale,
        offset: 0.0,
        dim,
        prefixable: false,
    }
}

const fn d(e: [i32; 7]) -> Dimension {
    Dimension::new(e)
}

// Exact defined factors (see module docs for sources).
const INCH: f64 = 0.0254; // [NIST]
const FOOT: f64 = 0.3048; // [NIST]
const YARD: f64 = 0.9144; // [NIST]
const MILE: f64 = 1609.344; // [NIST]
const POUND: f64 = 0.45359237; // [NIST] avoirdupois pound
const GN: f64 = 9.80665; // [gn]
const LBF: f64 = POUND * GN; // 4.4482216152605 N
const NONE: Dimension = Dimension::NONE;
const L: Dimension = Dimension::LENGTH;
const T: Dimension = Dimension::TIME;
const TEMP: Dimension = Dimension::TEMPERATURE;

/// Every unit symbol. Exact names are matched before prefix + name, so `min`, `mi`, `Pa`, `cd`,
/// `ft` and `kn` mean minute, mile, pascal, candela, foot and knot, never milli-inch or
/// peta-annum.
const TABLE: &[Def] = &[
    // SI base units [SI Table 2]. The kilogram is listed so that `kg` is exactly 1, not 1e3·1e-3.
    si("m", L),
    other("kg", 1.0, Dimension::MASS),
    Def {
        scale: 1e-3,
        ..si("g", Dimension::MASS)
    },
    si("s", T),
    si("A", Dimension::CURRENT),
    si("K", TEMP),
    si("mol", Dimension::AMOUNT),
    si("cd", Dimension::LUMINOSITY),
    // Angles: dimensionless, rad = 1 [SI Table 4].
    si("rad", NONE),
    si("sr", NONE),
    other("deg", PI / 180.0, NONE), // [SI Table 8]
    other("°", PI / 180.0, NONE),
    other("rev", 2.0 * PI, NONE),
    other("rpm", 2.0 * PI / 60.0, Dimension::FREQUENCY),
    // Named derived units [SI Table 4].
    si("Hz", Dimension::FREQUENCY),
    si("N", Dimension::FORCE),
    si("J", Dimension::ENERGY),
    si("W", Dimension::POWER),
    si("Pa", Dimension::PRESSURE),
    si("C", d([0, 0, 1, 1, 0, 0, 0])),
    si("V", d([2, 1, -3, -1, 0, 0, 0])),
    si("ohm", d([2, 1, -3, -2, 0, 0, 0])),
    si("Ω", d([2, 1, -3, -2, 0, 0, 0])), // U+03A9 GREEK CAPITAL LETTER OMEGA
    si("Ω", d([2, 1, -3, -2, 0, 0, 0])), // U+2126 OHM SIGN
    si("F", d([-2, -1, 4, 2, 0, 0, 0])),
    si("H", d([2, 1, -2, -2, 0, 0, 0])),
    si("S", d([-2, -1, 3, 2, 0, 0, 0])),
    si("Wb", d([2, 1, -2, -1, 0, 0, 0])),
    si("T", d([0, 1, -2, -1, 0, 0, 0])),
    // `Nm` is how torques are commonly written; there is no `N` prefix, so it is unambiguous.
    other("Nm", 1.0, Dimension::ENERGY),
    // Temperature scales with an offset: SI = (value + offset) · scale [NIST].
    Def {
        offset: 273.15,
        prefixable: false,
        ..si("degC", TEMP)
    },
    Def {
        offset: 273.15,
        prefixable: false,
        ..si("°C", TEMP)
    },
    Def {
        scale: 5.0 / 9.0,
        offset: 459.67,
        prefixable: false,
        ..si("degF", TEMP)
    },
    Def {
        scale: 5.0 / 9.0,
        offset: 459.67,
        prefixable: false,
        ..si("°F", TEMP)
    },
    // Time [SI Table 8].
    other("min", 60.0, T),
    other("h", 3600.0, T),
    other("d", 86400.0, T),
    // Volume: litre = 1e-3 m³ [SI Table 8]; prefixable (mL is everyday usage).
    Def {
        scale: 1e-3,
        ..si("L", d([3, 0, 0, 0, 0, 0, 0]))
    },
    Def {
        scale: 1e-3,
        ..si("l", d([3, 0, 0, 0, 0, 0, 0]))
    },
    // Pressure [SI Table 8], [NIST].
    other("bar", 1e5, Dimension::PRESSURE),
    other("mbar", 1e2, Dimension::PRESSURE),
    other("atm", 101_325.0, Dimension::PRESSURE),
    other("psi", LBF / (INCH * INCH), Dimension::PRESSURE), // ≈ 6894.757 Pa
    // Imperial / US customary length, speed, mass, force [NIST].
    other("in", INCH, L),
    other("ft", FOOT, L),
    other("yd", YARD, L),
    other("mi", MILE, L),
    other("mph", MILE / 3600.0, Dimension::VELOCITY), // 0.44704 m/s
    other("kph", 1000.0 / 3600.0, Dimension::VELOCITY),
    other("kn", 1852.0 / 3600.0, Dimension::VELOCITY), // knot = nautical mile per hour
    other("knot", 1852.0 / 3600.0, Dimension::VELOCITY),
    other("knots", 1852.0 / 3600.0, Dimension::VELOCITY),
    other("lb", POUND, Dimension::MASS),
    other("lbm", POUND, Dimension::MASS),
    other("oz", POUND / 16.0, Dimension::MASS),
    other("lbf", LBF, Dimension::FORCE),
    other("kgf", GN, Dimension::FORCE),
    // Dimensionless.
    other("%", 0.01, NONE),
];

/// SI prefixes [SI Table 7], longest symbol first so `da` is tried before `d`.
const PREFIXES: &[(&str, f64)] = &[
    ("da", 1e1),
    ("Y", 1e24),
    ("Z", 1e21),
    ("E", 1e18),
    ("P", 1e15),
    ("T", 1e12),
    ("G", 1e9),
    ("M", 1e6),
    ("k", 1e3),
    ("h", 1e2),
    ("d", 1e-1),
    ("c", 1e-2),
    ("m", 1e-3),
    ("u", 1e-6),
    ("µ", 1e-6), // U+00B5 MICRO SIGN
    ("μ", 1e-6), // U+03BC GREEK SMALL LETTER MU
    ("n", 1e-9),
    ("p", 1e-12),
    ("f", 1e-15),
    ("a", 1e-18),
    ("z", 1e-21),
    ("y", 1e-24),
];

/// The unit named by one symbol: an exact table entry, else an SI prefix on a prefixable entry.
pub(crate) fn lookup(symbol: &str) -> Option<Unit> {
    let unit = |def: &Def, factor: f64| Unit {
        scale: def.scale * factor,
        offset: def.offset,
        dim: def.dim,
    };
    if let Some(def) = TABLE.iter().find(|def| def.name == symbol) {
        return Some(unit(def, 1.0));
    }
    PREFIXES.iter().find_map(|&(p, factor)| {
        let rest = symbol.strip_prefix(p)?;
        let def = TABLE
            .iter()
            .find(|def| def.name == rest && def.prefixable)?;
        Some(unit(def, factor))
    })
}

/// Prefixed names offered as suggestions besides the table itself (the common ones only, so a
/// typo is not "corrected" to an exotic prefix).
const COMMON_PREFIXED: &[&str] = &[
    "km", "cm", "mm", "um", "mg", "ms", "kN", "kJ", "kW", "kPa", "MPa", "GPa", "hPa", "kHz",
    "mrad", "mA", "mV", "kV", "mL",
];

/// The known unit name closest to `symbol`: a case-insensitive exact match if there is one
/// (`RPM` → `rpm`), else the nearest name by optimal-string-alignment distance (adjacent
/// transpositions count 1, so `rmp` → `rpm`) within 1 edit for short symbols and 2 for longer.
pub(crate) fn suggest(symbol: &str) -> Option<String> {
    let names = || {
        TABLE
            .iter()
            .map(|def| def.name)
            .chain(COMMON_PREFIXED.iter().copied())
    };
    let lower = symbol.to_lowercase();
    if let Some(n) = names().find(|n| n.to_lowercase() == lower) {
        return Some(n.to_string());
    }
    let limit = if symbol.chars().count() <= 3 { 1 } else { 2 };
    names()
        .map(|n| (osa_distance(symbol, n), n))
        .filter(|&(dist, _)| dist <= limit)
        .min_by_key(|&(dist, _)| dist)
        .map(|(_, n)| n.to_string())
}

/// Optimal string alignment distance (Levenshtein plus adjacent transposition), over chars.
fn osa_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    // Full table: unit symbols are a few characters long, so the O(nm) memory is nothing.
    let mut dp = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in dp.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in dp[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut best = (dp[i - 1][j] + 1)
                .min(dp[i][j - 1] + 1)
                .min(dp[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                best = best.min(dp[i - 2][j - 2] + 1);
            }
            dp[i][j] = best;
        }
    }
    dp[a.len()][b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scale(s: &str) -> f64 {
        lookup(s).map(|u| u.scale).unwrap_or(f64::NAN)
    }

    #[test]
    fn exact_names_win_over_prefix_readings() {
        assert_eq!(scale("min"), 60.0); // not milli-inch
        assert_eq!(scale("mi"), 1609.344);
        assert_eq!(lookup("Pa").map(|u| u.dim), Some(Dimension::PRESSURE)); // not peta-annum
        assert_eq!(lookup("cd").map(|u| u.dim), Some(Dimension::LUMINOSITY)); // not centi-day
        assert_eq!(scale("ft"), 0.3048);
        assert_eq!(scale("kn"), 1852.0 / 3600.0);
        assert_eq!(scale("kg"), 1.0);
    }

    #[test]
    fn prefixes_apply_to_si_units_only() {
        assert_eq!(scale("mm"), 1e-3);
        assert_eq!(scale("km"), 1e3);
        assert_eq!(scale("dam"), 10.0);
        assert_eq!(scale("ms"), 1e-3);
        assert_eq!(scale("mrad"), 1e-3);
        assert_eq!(scale("hPa"), 100.0);
        assert_eq!(scale("MPa"), 1e6);
        assert_eq!(scale("kN"), 1e3);
        assert_eq!(scale("µm"), 1e-6);
        assert_eq!(scale("μs"), 1e-6);
        assert_eq!(scale("um"), 1e-6);
        assert_eq!(scale("mL"), 1e-6);
        assert_eq!(scale("kΩ"), 1e3);
        assert!((scale("mg") - 1e-6).abs() < 1e-21);
        // Non-SI and offset units take no prefix.
        assert!(lookup("kin").is_none());
        assert!(lookup("kdegC").is_none());
        assert!(lookup("kmin").is_none());
        assert!(lookup("mlb").is_none());
    }

    #[test]
    fn suggestions_find_near_misses() {
        assert_eq!(suggest("rmp").as_deref(), Some("rpm"));
        assert_eq!(suggest("RPM").as_deref(), Some("rpm"));
        assert_eq!(suggest("mhp").as_deref(), Some("mph"));
        assert_eq!(suggest("lbs").as_deref(), Some("lb"));
        assert_eq!(suggest("dgeC").as_deref(), Some("degC"));
        assert_eq!(suggest("xyzzy"), None);
        assert_eq!(osa_distance("rmp", "rpm"), 1);
        assert_eq!(osa_distance("kitten", "sitting"), 3);
    }
}
