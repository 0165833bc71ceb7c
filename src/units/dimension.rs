//! Physical dimensions as exponent vectors over the seven SI base dimensions.
//!
//! Exponents are rational so that `sqrt` and fractional powers stay exact: each exponent is stored
//! as an integer count of *twelfths* ([`Dimension::DENOMINATOR`]). Twelve is the smallest
//! denominator that holds halves, thirds, quarters and sixths, which covers every power that shows
//! up in engineering formulas (`sqrt`, cube roots, `x^0.25`, `x^1.5`). Storing a fixed denominator
//! instead of a reduced fraction keeps `Dimension` `Copy`, hashable and comparable with `==`
//! without normalisation.
//!
//! Angles are dimensionless (the SI treats the radian as `1`), so a torque in `N*m` and a torsional
//! stiffness in `N*m/rad` have the same dimension; see the [module docs](super).

use std::fmt;

/// Symbols of the base units, in the order of the exponent vector (m, kg, s, A, K, mol, cd).
pub const BASE_SYMBOLS: [&str; 7] = ["m", "kg", "s", "A", "K", "mol", "cd"];

/// Order in which base units are printed: mass first, as in `kg*m^2/s^2`, then the rest in
/// exponent-vector order. Printing follows the usual engineering habit rather than storage order.
const DISPLAY_ORDER: [usize; 7] = [1, 0, 2, 3, 4, 5, 6];

/// Exponents of the 7 SI base dimensions (m, kg, s, A, K, mol, cd).
///
/// Each exponent is rational with the fixed denominator [`Dimension::DENOMINATOR`] (twelfths), so
/// `LENGTH.sqrt()` is exactly `m^(1/2)`. Arithmetic saturates instead of overflowing: exponents of
/// real models are tiny, and the unit parser rejects exponents beyond ±1000, so saturation is
/// unreachable from user input but keeps every operation panic-free.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Dimension {
    /// Exponents in twelfths, in [`BASE_SYMBOLS`] order.
    twelfths: [i32; 7],
}

impl Dimension {
    /// The fixed denominator of every exponent.
    pub const DENOMINATOR: i32 = 12;

    /// A pure number.
    pub const NONE: Self = Self::new([0, 0, 0, 0, 0, 0, 0]);
    /// Length (metre).
    pub const LENGTH: Self = Self::new([1, 0, 0, 0, 0, 0, 0]);
    /// Mass (kilogram).
    pub const MASS: Self = Self::new([0, 1, 0, 0, 0, 0, 0]);
    /// Time (second).
    pub const TIME: Self = Self::new([0, 0, 1, 0, 0, 0, 0]);
    /// Electric current (ampere).
    pub const CURRENT: Self = Self::new([0, 0, 0, 1, 0, 0, 0]);
    /// Thermodynamic temperature (kelvin).
    pub const TEMPERATURE: Self = Self::new([0, 0, 0, 0, 1, 0, 0]);
    /// Amount of substance (mole).
    pub const AMOUNT: Self = Self::new([0, 0, 0, 0, 0, 1, 0]);
    /// Luminous intensity (candela).
    pub const LUMINOSITY: Self = Self::new([0, 0, 0, 0, 0, 0, 1]);

    /// Velocity, m/s.
    pub const VELOCITY: Self = Self::new([1, 0, -1, 0, 0, 0, 0]);
    /// Acceleration, m/s².
    pub const ACCELERATION: Self = Self::new([1, 0, -2, 0, 0, 0, 0]);
    /// Frequency or angular velocity, 1/s (angles are dimensionless).
    pub const FREQUENCY: Self = Self::new([0, 0, -1, 0, 0, 0, 0]);
    /// Force, N = kg·m/s².
    pub const FORCE: Self = Self::new([1, 1, -2, 0, 0, 0, 0]);
    /// Energy or torque, J = N·m = kg·m²/s².
    pub const ENERGY: Self = Self::new([2, 1, -2, 0, 0, 0, 0]);
    /// Power, W = J/s.
    pub const POWER: Self = Self::new([2, 1, -3, 0, 0, 0, 0]);
    /// Pressure or stress, Pa = N/m².
    pub const PRESSURE: Self = Self::new([-1, 1, -2, 0, 0, 0, 0]);

    /// A dimension with integer exponents, in [`BASE_SYMBOLS`] order (m, kg, s, A, K, mol, cd).
    pub const fn new(exponents: [i32; 7]) -> Self {
        let mut twelfths = [0; 7];
        let mut i = 0;
        while i < 7 {
            twelfths[i] = exponents[i] * Self::DENOMINATOR;
            i += 1;
        }
        Self { twelfths }
    }

    /// The exponent of base dimension `base` (index into [`BASE_SYMBOLS`]) as a reduced fraction
    /// `(numerator, denominator)` with a positive denominator; `(0, 1)` for an index past 6.
    pub fn exponent(self, base: usize) -> (i32, i32) {
        let t = self.twelfths.get(base).copied().unwrap_or(0);
        let g = gcd(t, Self::DENOMINATOR);
        (t / g, Self::DENOMINATOR / g)
    }

    fn zip(self, o: Self, f: impl Fn(i32, i32) -> i32) -> Self {
        let mut twelfths = [0; 7];
        for (i, t) in twelfths.iter_mut().enumerate() {
            *t = f(self.twelfths[i], o.twelfths[i]);
        }
        Self { twelfths }
    }

    /// The dimension of a product.
    #[allow(clippy::should_implement_trait)] // named methods are the documented API; ops below too
    pub fn mul(self, o: Self) -> Self {
        self.zip(o, i32::saturating_add)
    }

    /// The dimension of a quotient.
    #[allow(clippy::should_implement_trait)]
    pub fn div(self, o: Self) -> Self {
        self.zip(o, i32::saturating_sub)
    }

    /// The dimension raised to an integer power.
    pub fn powi(self, n: i32) -> Self {
        self.zip(self, |t, _| t.saturating_mul(n))
    }

    /// The dimension raised to `num/den`, or `None` if `den` is zero or an exponent would not be a
    /// whole number of twelfths (e.g. `m^(1/12)` to the `1/2`).
    pub fn pow_ratio(self, num: i32, den: i32) -> Option<Self> {
        if den == 0 {
            return None;
        }
        let mut twelfths = [0; 7];
        for (out, &t) in twelfths.iter_mut().zip(&self.twelfths) {
            let p = i64::from(t) * i64::from(num);
            if p % i64::from(den) != 0 {
                return None;
            }
            *out = i32::try_from(p / i64::from(den)).ok()?;
        }
        Some(Self { twelfths })
    }

    /// The square root, or `None` if an exponent is an odd number of twelfths.
    pub fn sqrt(self) -> Option<Self> {
        self.pow_ratio(1, 2)
    }

    /// Whether every exponent is zero.
    pub fn is_dimensionless(self) -> bool {
        self.twelfths == [0; 7]
    }

    /// The name of the SI derived unit with exactly this dimension, if there is a common one.
    ///
    /// Used to annotate error messages (`kg*m^2/s^2 (N*m, J)`). `1/s` is deliberately not named
    /// `Hz`: in multibody models it is far more often an angular velocity.
    pub fn derived_name(self) -> Option<&'static str> {
        const D: fn([i32; 7]) -> Dimension = Dimension::new;
        let named: [(Dimension, &str); 12] = [
            (Dimension::FORCE, "N"),
            (Dimension::ENERGY, "N*m, J"),
            (Dimension::POWER, "W"),
            (Dimension::PRESSURE, "Pa"),
            (D([0, 0, 1, 1, 0, 0, 0]), "C"),
            (D([2, 1, -3, -1, 0, 0, 0]), "V"),
            (D([2, 1, -3, -2, 0, 0, 0]), "ohm"),
            (D([-2, -1, 4, 2, 0, 0, 0]), "F"),
            (D([2, 1, -2, -2, 0, 0, 0]), "H"),
            (D([-2, -1, 3, 2, 0, 0, 0]), "S"),
            (D([2, 1, -2, -1, 0, 0, 0]), "Wb"),
            (D([0, 1, -2, -1, 0, 0, 0]), "T"),
        ];
        named.iter().find(|(d, _)| *d == self).map(|(_, n)| *n)
    }

    /// Writes the dimension in base units only (no derived-unit annotation).
    ///
    /// The text re-parses with [`parse_unit`](super::parse_unit) to the same dimension: a
    /// denominator with several factors is parenthesised, because `/` associates to the left.
    pub fn write_base(self, f: &mut impl fmt::Write) -> fmt::Result {
        let factor = |i: usize, t: i32| -> String {
            let sym = BASE_SYMBOLS[i];
            let g = gcd(t, Self::DENOMINATOR);
            let (n, d) = (t / g, Self::DENOMINATOR / g);
            match (n, d) {
                (1, 1) => sym.to_string(),
                (_, 1) => format!("{sym}^{n}"),
                _ => format!("{sym}^({n}/{d})"),
            }
        };
        let num: Vec<String> = DISPLAY_ORDER
            .iter()
            .filter(|&&i| self.twelfths[i] > 0)
            .map(|&i| factor(i, self.twelfths[i]))
            .collect();
        let den: Vec<String> = DISPLAY_ORDER
            .iter()
            .filter(|&&i| self.twelfths[i] < 0)
            .map(|&i| factor(i, -self.twelfths[i]))
            .collect();
        if num.is_empty() {
            f.write_str("1")?;
        } else {
            f.write_str(&num.join("*"))?;
        }
        match den.len() {
            0 => Ok(()),
            1 => write!(f, "/{}", den[0]),
            _ => write!(f, "/({})", den.join("*")),
        }
    }
}

impl fmt::Display for Dimension {
    /// `kg*m^2/s^2 (N*m, J)`: base units, plus the derived unit's name when there is one.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.write_base(f)?;
        if let Some(name) = self.derived_name() {
            write!(f, " ({name})")?;
        }
        Ok(())
    }
}

impl std::ops::Mul for Dimension {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Dimension::mul(self, o)
    }
}

impl std::ops::Div for Dimension {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        Dimension::div(self, o)
    }
}

/// Greatest common divisor, always positive (`gcd(0, d) = d` for `d > 0`).
fn gcd(a: i32, b: i32) -> i32 {
    let (mut a, mut b) = (a.unsigned_abs(), b.unsigned_abs());
    while b != 0 {
        (a, b) = (b, a % b);
    }
    // `a` divides DENOMINATOR here, so it fits in i32.
    i32::try_from(a.max(1)).unwrap_or(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_dimensions_compose_from_base_dimensions() {
        let d = Dimension::MASS * Dimension::LENGTH / Dimension::TIME.powi(2);
        assert_eq!(d, Dimension::FORCE);
        assert_eq!(Dimension::FORCE * Dimension::LENGTH, Dimension::ENERGY);
        assert_eq!(Dimension::ENERGY / Dimension::TIME, Dimension::POWER);
        assert_eq!(
            Dimension::FORCE / Dimension::LENGTH.powi(2),
            Dimension::PRESSURE
        );
        assert!((Dimension::LENGTH / Dimension::LENGTH).is_dimensionless());
        assert!(!Dimension::LENGTH.is_dimensionless());
    }

    #[test]
    fn roots_are_exact_rationals() {
        let area = Dimension::LENGTH.powi(2);
        assert_eq!(area.sqrt(), Some(Dimension::LENGTH));
        let half = Dimension::LENGTH.sqrt().expect("m^(1/2) is representable");
        assert_eq!(half.exponent(0), (1, 2));
        assert_eq!(half.powi(2), Dimension::LENGTH);
        assert_eq!(
            Dimension::LENGTH.pow_ratio(1, 3).map(|d| d.exponent(0)),
            Some((1, 3))
        );
        assert_eq!(
            Dimension::LENGTH.pow_ratio(-3, 2).map(|d| d.exponent(0)),
            Some((-3, 2))
        );
        // 1/12 then halved would need 24ths.
        let twelfth = Dimension::LENGTH
            .pow_ratio(1, 12)
            .expect("1/12 is representable");
        assert_eq!(twelfth.sqrt(), None);
        assert_eq!(Dimension::LENGTH.pow_ratio(1, 5), None);
        assert_eq!(Dimension::LENGTH.pow_ratio(1, 0), None);
        // Dimensionless stays dimensionless under any power.
        assert_eq!(Dimension::NONE.pow_ratio(1, 7), Some(Dimension::NONE));
    }

    #[test]
    fn display_is_readable_and_names_derived_units() {
        assert_eq!(Dimension::ENERGY.to_string(), "kg*m^2/s^2 (N*m, J)");
        assert_eq!(Dimension::VELOCITY.to_string(), "m/s");
        assert_eq!(Dimension::FREQUENCY.to_string(), "1/s");
        assert_eq!(Dimension::NONE.to_string(), "1");
        assert_eq!(Dimension::PRESSURE.to_string(), "kg/(m*s^2) (Pa)");
        assert_eq!(
            Dimension::LENGTH.sqrt().map(|d| d.to_string()),
            Some("m^(1/2)".to_string())
        );
    }

    #[test]
    fn saturating_arithmetic_never_panics() {
        let huge = Dimension::LENGTH.powi(i32::MAX);
        let _ = huge.mul(huge).powi(i32::MIN).div(huge);
        assert_eq!(huge.pow_ratio(i32::MAX, 1), None);
    }
}
