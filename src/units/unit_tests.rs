//! Tests of the unit-expression parser. Expected scales are computed by hand from the exact
//! definitions cited in `table.rs`.

use super::*;

fn unit(s: &str) -> Unit {
    match parse_unit(s) {
        Ok(u) => u,
        Err(e) => panic!("`{s}` should parse: {e}"),
    }
}

/// Relative comparison at 4 ulps-ish: every factor here is a product of at most a few exact
/// decimal constants, so results agree to ~1e-15 relative.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs())
}

#[test]
fn all_product_spellings_agree() {
    let torque = ["N*m", "N.m", "N·m", "N m", "N⋅m", "Nm", "m*N"];
    for s in torque {
        let u = unit(s);
        assert_eq!(u.dim, Dimension::ENERGY, "{s}");
        assert_eq!(u.scale, 1.0, "{s}");
    }
    let inertia = [
        "kg*m^2",
        "kg*m2",
        "kg m²",
        "kg*m**2",
        "kg*(m)^2",
        "kg*m^(2/1)",
    ];
    for s in inertia {
        assert_eq!(unit(s).dim, Dimension::new([2, 1, 0, 0, 0, 0, 0]), "{s}");
    }
    let accel = [
        "m/s^2",
        "m/s/s",
        "m s^-2",
        "m*s-2",
        "m/s2",
        "m s⁻²",
        "m/(s*s)",
        "m / s ^ 2",
    ];
    for s in accel {
        let u = unit(s);
        assert_eq!(u.dim, Dimension::ACCELERATION, "{s}");
        assert_eq!(u.scale, 1.0, "{s}");
    }
}

#[test]
fn quotients_associate_left_and_parentheses_group() {
    let viscosity = unit("kg/(m*s)");
    assert_eq!(viscosity.dim, Dimension::new([-1, 1, -1, 0, 0, 0, 0]));
    // Left association: J/kg K is (J/kg)*K.
    assert_eq!(unit("J/kg K").dim, Dimension::new([2, 0, -2, 0, 1, 0, 0]));
    assert_eq!(
        unit("J/(kg*K)").dim,
        Dimension::new([2, 0, -2, 0, -1, 0, 0])
    );
    assert_eq!(unit("1/s").dim, Dimension::FREQUENCY);
    assert_eq!(unit("/s").dim, Dimension::FREQUENCY);
    assert_eq!(unit("(m/s)^2").dim, Dimension::VELOCITY.powi(2));
}

#[test]
fn compound_scales_multiply() {
    assert!(close(unit("km/h").scale, 1000.0 / 3600.0));
    assert!(close(unit("ft/s").scale, 0.3048));
    assert!(close(unit("g/cm^3").scale, 1000.0)); // 1e-3 kg / 1e-6 m³
    assert!(close(unit("mm^2").scale, 1e-6));
    assert!(close(unit("lbf*in").scale, 4.4482216152605 * 0.0254));
    assert!(close(
        unit("oz*in^2").scale,
        0.45359237 / 16.0 * 0.0254 * 0.0254
    ));
    assert!(close(unit("deg/s").scale, std::f64::consts::PI / 180.0));
    // psi is lbf/in²: 4.4482216152605 N / 0.00064516 m² = 6894.757293168361 Pa.
    assert!(close(unit("psi").scale, 6894.757293168361));
    assert!(close(unit("lbf/in^2").scale, unit("psi").scale));
    assert!(close(unit("m^(1/2)").scale, 1.0));
    assert!(close(unit("km^(1/2)").scale, 1000f64.sqrt()));
    assert_eq!(
        unit("km^(1/2)").dim,
        Dimension::LENGTH.sqrt().unwrap_or(Dimension::NONE)
    );
    assert_eq!(unit("1").dim, Dimension::NONE);
    assert!(close(unit("%").scale, 0.01));
    assert!(close(unit("100 %").scale, 1.0));
}

#[test]
fn derived_units_have_their_si_dimensions() {
    let v = unit("V");
    assert_eq!(v.dim, unit("W/A").dim);
    assert_eq!(unit("ohm").dim, unit("V/A").dim);
    assert_eq!(unit("Ω").dim, unit("ohm").dim);
    assert_eq!(unit("F").dim, unit("C/V").dim);
    assert_eq!(unit("H").dim, unit("Wb/A").dim);
    assert_eq!(unit("S").dim, unit("1/ohm").dim);
    assert_eq!(unit("T").dim, unit("Wb/m^2").dim);
    assert_eq!(unit("C").dim, unit("A*s").dim);
    assert_eq!(unit("J").dim, unit("N*m").dim);
    assert_eq!(unit("W").dim, unit("J/s").dim);
    assert_eq!(unit("Pa").dim, unit("N/m^2").dim);
    assert_eq!(unit("L").dim, unit("dm^3").dim);
    assert!(close(unit("L").scale, unit("dm^3").scale));
}

#[test]
fn offsets_survive_only_standing_alone() {
    let c = unit("degC");
    assert_eq!(
        (c.offset, c.scale, c.dim),
        (273.15, 1.0, Dimension::TEMPERATURE)
    );
    assert_eq!(unit("°C"), c);
    let f = unit("degF");
    assert!(close(f.to_si(32.0), 273.15));
    assert!(close(f.to_si(212.0), 373.15));
    // Per-degree quantities are temperature differences.
    let cp = unit("J/(kg*degC)");
    assert_eq!(cp.offset, 0.0);
    assert_eq!(cp, unit("J/(kg*K)"));
    let rate = unit("degF/s");
    assert_eq!(rate.offset, 0.0);
    assert!(close(rate.scale, 5.0 / 9.0));
}

#[test]
fn from_si_inverts_to_si() {
    for s in ["mph", "degC", "degF", "yd", "rpm", "deg"] {
        let u = unit(s);
        let x = 12.345;
        assert!((u.from_si(u.to_si(x)) - x).abs() < 1e-12, "{s}");
    }
}

#[test]
fn unknown_units_suggest_the_nearest_name() {
    match parse_unit("rmp") {
        Err(UnitError::UnknownUnit {
            text,
            unit,
            suggestion,
        }) => {
            assert_eq!(text, "rmp");
            assert_eq!(unit, "rmp");
            assert_eq!(suggestion.as_deref(), Some("rpm"));
        }
        other => panic!("expected UnknownUnit, got {other:?}"),
    }
    match parse_unit("kg*mtr/s") {
        Err(UnitError::UnknownUnit { unit, .. }) => assert_eq!(unit, "mtr"),
        other => panic!("expected UnknownUnit, got {other:?}"),
    }
    let msg = parse_unit("rmp").err().map(|e| e.to_string());
    assert_eq!(
        msg.as_deref(),
        Some("unknown unit `rmp` in `rmp` (did you mean `rpm`?)")
    );
}

#[test]
fn syntax_errors_report_character_positions() {
    let position = |s: &str| match parse_unit(s) {
        Err(UnitError::Syntax { position, .. }) => Some(position),
        _ => None,
    };
    assert_eq!(position(""), Some(0));
    assert_eq!(position("m/"), Some(2));
    assert_eq!(position("kg*(m"), Some(5));
    assert_eq!(position("m)"), Some(1));
    assert_eq!(position("m^x"), Some(2));
    assert_eq!(position("m^2.5"), Some(2));
    assert_eq!(position("m2^3"), Some(2));
    assert_eq!(position("m # s"), Some(2));
    // Positions count characters, not bytes: `µ` is two bytes.
    assert_eq!(position("µm/"), Some(3));
    assert_eq!(position("m^(1/0)"), Some(6));
    assert_eq!(position("0/s"), Some(0));
    assert!(position("m^100000").is_some());
    assert!(position(&"(".repeat(10_000)).is_some());
    for s in ["Ym^1000", "ym^1000"] {
        assert!(
            matches!(parse_unit(s), Err(UnitError::NotFinite { .. })),
            "{s}"
        );
    }
}

#[test]
fn dimension_display_reparses_to_the_same_dimension() {
    let dims = [
        Dimension::ENERGY,
        Dimension::PRESSURE,
        Dimension::FREQUENCY,
        Dimension::NONE,
        unit("W/(m*K)").dim,
        unit("A*s/(mol*cd)").dim,
        unit("m^(3/2)/kg^(1/3)").dim,
    ];
    for d in dims {
        let mut text = String::new();
        d.write_base(&mut text).ok();
        assert_eq!(unit(&text).dim, d, "{text}");
    }
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    /// A dimension with exponents of `twelfths[i] / 12` on base `i`.
    fn from_twelfths(twelfths: [i32; 7]) -> Dimension {
        let mut d = Dimension::NONE;
        for (i, &t) in twelfths.iter().enumerate() {
            let mut base = [0; 7];
            base[i] = 1;
            let factor = Dimension::new(base).pow_ratio(t, 12);
            d = d * factor.unwrap_or(Dimension::NONE);
        }
        d
    }

    proptest! {
        #[test]
        fn any_dimension_display_reparses(twelfths in prop::array::uniform7(-36i32..=36)) {
            let d = from_twelfths(twelfths);
            let mut text = String::new();
            d.write_base(&mut text).ok();
            let parsed = parse_unit(&text);
            prop_assert_eq!(parsed.map(|u| (u.dim, u.scale)), Ok((d, 1.0)), "{}", text);
            // The annotated Display starts with the same text.
            prop_assert!(d.to_string().starts_with(&text));
        }

        #[test]
        fn formatted_numbers_parse_back(x in prop::num::f64::NORMAL, sci in any::<bool>()) {
            let text = if sci { format!("{x:e} yd") } else { format!("{x}yd") };
            let q = crate::units::parse_quantity(&text);
            prop_assert_eq!(q.map(|q| q.si_value), Ok(x * 0.9144), "{}", text);
            let bare = if sci { format!("{x:e}") } else { format!("{x}") };
            prop_assert_eq!(crate::units::quantity_in(&bare, &Dimension::LENGTH), Ok(x));
        }
    }
}
