//! Tests of quantity parsing. Expected SI values are worked out by hand from the exact
//! definitions (NIST SP 811 Appendix B; SI Brochure Table 8); the comment on each gives the sum.

use super::*;
use crate::units::parse_unit;
use std::f64::consts::PI;

fn q(s: &str) -> Quantity {
    match parse_quantity(s) {
        Ok(q) => q,
        Err(e) => panic!("`{s}` should parse: {e}"),
    }
}

/// Relative agreement to 1e-14: each conversion is at most three roundings of exact constants.
fn assert_si(s: &str, expected: f64, dim: Dimension) {
    let got = q(s);
    let rel = (got.si_value - expected).abs() / expected.abs().max(1e-300);
    assert!(rel < 1e-14, "`{s}`: {} vs {expected}", got.si_value);
    assert_eq!(got.dim, dim, "`{s}`");
    assert!(got.had_unit, "`{s}`");
}

#[test]
fn golf_units_convert_to_si() {
    // 1620 rev/min · 2π rad/rev / 60 s/min = 54π rad/s = 169.646003…
    assert_si("1620 rpm", 54.0 * PI, Dimension::FREQUENCY);
    assert!((q("1620 rpm").si_value - 169.646).abs() < 5e-4);
    assert_si("1620rpm", 54.0 * PI, Dimension::FREQUENCY);
    // 45.5 in · 0.0254 m/in = 1.1557 m
    assert_si("45.5 in", 1.1557, Dimension::LENGTH);
    // 164 km/h = 164 000 m / 3600 s = 45.5556 m/s
    assert_si("164 km/h", 164_000.0 / 3600.0, Dimension::VELOCITY);
    // 150 mph · 1609.344 m/mi / 3600 s/h = 67.056 m/s
    assert_si("150 mph", 67.056, Dimension::VELOCITY);
    assert_si("150 mi/h", 67.056, Dimension::VELOCITY);
    // 10.5° · π/180 = 0.183259…
    assert_si("10.5 deg", 10.5 * PI / 180.0, Dimension::NONE);
    assert!((q("10.5 deg").si_value - 0.18326).abs() < 1e-5);
    assert_si("10.5°", 10.5 * PI / 180.0, Dimension::NONE);
    assert_si("90 deg", PI / 2.0, Dimension::NONE);
    // 15 °C + 273.15 = 288.15 K
    assert_si("15 degC", 288.15, Dimension::TEMPERATURE);
    assert_si("15 °C", 288.15, Dimension::TEMPERATURE);
    // (59 °F + 459.67) · 5/9 = 288.15 K
    assert_si("59 degF", 288.15, Dimension::TEMPERATURE);
    // lbf = 0.45359237 kg · 9.80665 m/s² = 4.4482216152605 N exactly
    assert_si("1 lbf", 4.4482216152605, Dimension::FORCE);
    // 250 yd · 0.9144 = 228.6 m
    assert_si("250 yd", 228.6, Dimension::LENGTH);
    // 1.62 oz · 0.45359237/16 kg = 0.045926727… kg (ball mass limit)
    assert_si("1.62 oz", 1.62 * 0.45359237 / 16.0, Dimension::MASS);
    assert_si("10 ft", 3.048, Dimension::LENGTH);
    assert_si("2 lb", 0.90718474, Dimension::MASS);
    assert_si("1 kn", 1852.0 / 3600.0, Dimension::VELOCITY);
    assert_si("1 rev", 2.0 * PI, Dimension::NONE);
}

#[test]
fn si_and_compound_units_convert() {
    assert_si("3 N*m", 3.0, Dimension::ENERGY);
    assert_si("2 kg*m^2", 2.0, Dimension::new([2, 1, 0, 0, 0, 0, 0]));
    assert_si("1.2e3 N*m", 1200.0, Dimension::ENERGY);
    for s in ["9.81 m/s^2", "9.81 m/s2", "9.81 m s^-2", "9.81m/s/s"] {
        assert_si(s, 9.81, Dimension::ACCELERATION);
    }
    assert_eq!(q("9.81 m/s^2"), q("9.81 m/s2"));
    assert_eq!(q("9.81 m/s^2"), q("9.81 m s^-2"));
    assert_si("1 atm", 101_325.0, Dimension::PRESSURE);
    assert_si("1013.25 hPa", 101_325.0, Dimension::PRESSURE);
    assert_si("1013.25 mbar", 101_325.0, Dimension::PRESSURE);
    assert_si("2 bar", 2e5, Dimension::PRESSURE);
    assert_si("5 mm", 5e-3, Dimension::LENGTH);
    assert_si("5 ms", 5e-3, Dimension::TIME);
    assert_si("3 min", 180.0, Dimension::TIME);
    assert_si("2 h", 7200.0, Dimension::TIME);
    assert_si("250 mrad", 0.25, Dimension::NONE);
    assert_si("3 µm", 3e-6, Dimension::LENGTH);
    assert_si("45.93 g", 0.04593, Dimension::MASS);
    assert_si("12 %", 0.12, Dimension::NONE);
    assert_si("3/s", 3.0, Dimension::FREQUENCY);
    assert_si("-2.5e-1 kN", -250.0, Dimension::FORCE);
    assert_si("+.5 m", 0.5, Dimension::LENGTH);
    assert_si("  7 m  ", 7.0, Dimension::LENGTH);
    assert_si("2 kgf", 2.0 * 9.80665, Dimension::FORCE);
    assert_si("1 L", 1e-3, Dimension::new([3, 0, 0, 0, 0, 0, 0]));
}

#[test]
fn bare_numbers_have_no_unit() {
    for (s, v) in [
        ("-3", -3.0),
        ("2.5", 2.5),
        ("1e3", 1000.0),
        ("0", 0.0),
        (" 4 ", 4.0),
    ] {
        let got = q(s);
        assert_eq!(got.si_value, v, "{s}");
        assert!(!got.had_unit, "{s}");
        assert_eq!(got.dim, Dimension::NONE);
    }
    // A bare number is SI for quantity_in, whatever the expected dimension.
    assert_eq!(quantity_in("0.5", &Dimension::LENGTH), Ok(0.5));
    // ... and is in the given unit for quantity_in_unit.
    let deg = parse_unit("deg").unwrap_or_else(|e| panic!("{e}"));
    let v = quantity_in_unit("10.5", &deg).unwrap_or(f64::NAN);
    assert!((v - 10.5 * PI / 180.0).abs() < 1e-15);
    let v = quantity_in_unit("1 rad", &deg).unwrap_or(f64::NAN);
    assert_eq!(v, 1.0);
}

#[test]
fn quantity_in_checks_the_dimension() {
    let v = quantity_in("164 km/h", &Dimension::VELOCITY).unwrap_or(f64::NAN);
    assert!((v - 45.555_555_555_555_56).abs() < 1e-12);
    match quantity_in("3 m", &Dimension::TIME) {
        Err(UnitError::Mismatch {
            text,
            expected,
            found,
        }) => {
            assert_eq!(text, "3 m");
            assert_eq!(expected, Dimension::TIME);
            assert_eq!(found, Dimension::LENGTH);
        }
        other => panic!("expected Mismatch, got {other:?}"),
    }
    let msg = quantity_in("3 N*m", &Dimension::FORCE)
        .err()
        .map(|e| e.to_string());
    assert_eq!(
        msg.as_deref(),
        Some("`3 N*m` has dimension kg*m^2/s^2 (N*m, J), expected kg*m/s^2 (N)")
    );
    let deg = parse_unit("deg").unwrap_or_else(|e| panic!("{e}"));
    assert!(matches!(
        quantity_in_unit("3 s", &deg),
        Err(UnitError::Mismatch { .. })
    ));
}

#[test]
fn malformed_quantities_are_errors_not_panics() {
    for s in ["", "m", "rpm 1620", "- 3 m", "abc", ".", "e5", "inf", "NaN"] {
        assert!(
            matches!(parse_quantity(s), Err(UnitError::BadNumber { .. })),
            "{s}: {:?}",
            parse_quantity(s)
        );
    }
    assert!(matches!(
        parse_quantity("1e999 m"),
        Err(UnitError::NotFinite { .. })
    ));
    assert!(matches!(
        parse_quantity("1e300 Ym^2"),
        Err(UnitError::NotFinite { .. })
    ));
    match parse_quantity("1620 rmp") {
        Err(UnitError::UnknownUnit {
            text, suggestion, ..
        }) => {
            assert_eq!(text, "1620 rmp");
            assert_eq!(suggestion.as_deref(), Some("rpm"));
        }
        other => panic!("expected UnknownUnit, got {other:?}"),
    }
    // Positions are relative to the whole quantity text.
    match parse_quantity("3 m/") {
        Err(UnitError::Syntax { position, .. }) => assert_eq!(position, 4),
        other => panic!("expected Syntax, got {other:?}"),
    }
    // `2em`: no exponent digits, so 2 followed by the unknown unit `em`.
    assert!(matches!(
        parse_quantity("2em"),
        Err(UnitError::UnknownUnit { .. })
    ));
    assert_si("2e1m", 20.0, Dimension::LENGTH);
}
