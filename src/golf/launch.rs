//! Flight inputs: the launch state of the ball and the air it flies through, with the checks that
//! reject physically meaningless values before a simulation starts.
//!
//! Coordinates (docs/components/aero-conventions.md, "Ball flight"): x along the target line, y to
//! the left, z up. See [`Launch::from_monitor`] for the launch-monitor angles.

use super::flight::FlightError;

/// The ball's state just after impact, SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Launch {
    /// Ball-centre position, m, `[x, y, z]` (z is the height above the ground: the log wind
    /// profile is measured from z = 0).
    pub position: [f64; 3],
    /// Velocity in the ground frame, m/s, `[vx, vy, vz]`.
    pub velocity: [f64; 3],
    /// Spin (angular velocity) vector, rad/s, `[wx, wy, wz]`; pure backspin of a straight shot
    /// points along -y.
    pub spin: [f64; 3],
}

impl Launch {
    /// Builds the launch from what a launch monitor reports, from the origin:
    /// ball speed (m/s), launch angle (rad, elevation of the velocity above the x-y plane),
    /// azimuth (rad, rotation of the velocity about +z, positive to the LEFT of the target
    /// line), spin rate (rad/s) and spin-axis tilt (rad, positive tilts the axis so the ball
    /// curves to the RIGHT: a fade or slice for a right-hander, TrackMan's "spin axis" sign).
    ///
    /// With `v` the launch direction, `l` the horizontal unit vector to its left and
    /// `n = v x l` (the "up" normal to `v`), the spin is
    /// `spin_rate * (-cos(tilt) l - sin(tilt) n)`: at zero tilt pure backspin (lift along `n`),
    /// and a positive tilt turns the lift `omega x v` towards `-l`, to the right. The spin is
    /// perpendicular to the launch velocity (no rifle spin).
    pub fn from_monitor(
        speed: f64,
        launch_angle: f64,
        azimuth: f64,
        spin_rate: f64,
        spin_axis_tilt: f64,
    ) -> Self {
        let (sa, ca) = launch_angle.sin_cos();
        let (sz, cz) = azimuth.sin_cos();
        let v = [ca * cz, ca * sz, sa];
        let l = [-sz, cz, 0.0];
        // n = v x l
        let n = [
            v[1] * l[2] - v[2] * l[1],
            v[2] * l[0] - v[0] * l[2],
            v[0] * l[1] - v[1] * l[0],
        ];
        let (st, ct) = spin_axis_tilt.sin_cos();
        let spin = std::array::from_fn(|i| spin_rate * (-ct * l[i] - st * n[i]));
        Self {
            position: [0.0; 3],
            velocity: v.map(|c| speed * c),
            spin,
        }
    }

    /// Rejects non-finite components and a launch that does not climb (with the default landing
    /// height equal to the launch height, a ball that starts level or downward lands at once).
    pub(crate) fn check(&self) -> Result<(), FlightError> {
        let all = self.position.iter().chain(&self.velocity).chain(&self.spin);
        if let Some(v) = all.clone().find(|v| !v.is_finite()) {
            return Err(bad(format!(
                "launch state has a non-finite component ({v})"
            )));
        }
        if self.velocity[2] <= 0.0 {
            return Err(bad(format!(
                "launch velocity must point upward (vz = {} m/s)",
                self.velocity[2]
            )));
        }
        Ok(())
    }
}

/// The air: state and wind. [`Air::default`] is the ISA sea-level atmosphere, dry and calm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Air {
    /// Temperature, K.
    pub temperature: f64,
    /// Pressure, Pa.
    pub pressure: f64,
    /// Relative humidity, 0..1.
    pub humidity: f64,
    /// Wind velocity, m/s, `[x, y, z]` (+x is a tail wind, +y blows to the left); at
    /// [`LogProfile::reference_height`] when a profile is given, else at every height.
    pub wind: [f64; 3],
    /// Logarithmic height profile of the wind; `None`: constant wind.
    pub log_profile: Option<LogProfile>,
}

impl Default for Air {
    /// ISA sea level (ICAO Doc 7488/ISO 2533): 288.15 K, 101325 Pa, dry air; no wind.
    fn default() -> Self {
        Self {
            temperature: 288.15,
            pressure: 101_325.0,
            humidity: 0.0,
            wind: [0.0; 3],
            log_profile: None,
        }
    }
}

impl Air {
    /// Rejects values no atmosphere has.
    pub(crate) fn check(&self) -> Result<(), FlightError> {
        if !(self.temperature.is_finite() && self.temperature > 0.0) {
            return Err(bad(format!(
                "temperature must be above absolute zero ({} K)",
                self.temperature
            )));
        }
        if !(self.pressure.is_finite() && self.pressure > 0.0) {
            return Err(bad(format!(
                "pressure must be positive ({} Pa)",
                self.pressure
            )));
        }
        if !(0.0..=1.0).contains(&self.humidity) {
            return Err(bad(format!(
                "relative humidity must be in [0, 1] ({})",
                self.humidity
            )));
        }
        if let Some(w) = self.wind.iter().find(|w| !w.is_finite()) {
            return Err(bad(format!("wind has a non-finite component ({w})")));
        }
        if let Some(p) = &self.log_profile {
            let ok = p.roughness.is_finite()
                && p.roughness > 0.0
                && p.reference_height.is_finite()
                && p.reference_height > p.roughness;
            if !ok {
                return Err(bad(format!(
                    "wind profile needs 0 < roughness < reference height (roughness {} m, \
                     reference height {} m)",
                    p.roughness, p.reference_height
                )));
            }
        }
        Ok(())
    }
}

/// A neutral logarithmic wind profile `w(z) = w_ref ln(z/z0) / ln(h_ref/z0)`, zero at and below
/// the roughness length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogProfile {
    /// Height where the wind equals [`Air::wind`], m (10 m is the WMO anemometer height).
    pub reference_height: f64,
    /// Roughness length z0, m (about 0.03 m for open short grass).
    pub roughness: f64,
}

fn bad(what: String) -> FlightError {
    FlightError::BadInput { what }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    }

    #[test]
    fn monitor_angles_give_the_documented_vectors() {
        // Straight backspin shot: velocity in the x-z plane, spin along -y.
        let l = Launch::from_monitor(60.0, 0.3, 0.0, 200.0, 0.0);
        assert!((l.velocity[0] - 60.0 * 0.3f64.cos()).abs() < 1e-12);
        assert_eq!(l.velocity[1], 0.0);
        assert!((l.velocity[2] - 60.0 * 0.3f64.sin()).abs() < 1e-12);
        assert_eq!(l.spin, [0.0, -200.0, 0.0]);
        // Azimuth +0.1 rad goes left (+y).
        assert!(Launch::from_monitor(60.0, 0.3, 0.1, 0.0, 0.0).velocity[1] > 0.0);
        // A positive tilt turns the lift omega x v to the right (-y), and the spin stays
        // perpendicular to the velocity with its full magnitude.
        let t = Launch::from_monitor(60.0, 0.3, 0.0, 200.0, 0.2);
        let lift = cross(t.spin, t.velocity);
        assert!(lift[1] < 0.0 && lift[2] > 0.0);
        let dot: f64 = (0..3).map(|i| t.spin[i] * t.velocity[i]).sum();
        assert!(dot.abs() < 1e-9);
        let w: f64 = t.spin.iter().map(|c| c * c).sum::<f64>().sqrt();
        assert!((w - 200.0).abs() < 1e-12);
    }

    #[test]
    fn meaningless_inputs_are_rejected() {
        let mut l = Launch::from_monitor(60.0, 0.3, 0.0, 200.0, 0.0);
        assert!(l.check().is_ok());
        l.spin[1] = f64::NAN;
        assert!(l.check().is_err());
        assert!(Launch::from_monitor(60.0, -0.1, 0.0, 0.0, 0.0)
            .check()
            .is_err());
        let air = Air {
            humidity: 1.5,
            ..Air::default()
        };
        assert!(air.check().is_err());
        let air = Air {
            log_profile: Some(LogProfile {
                reference_height: 0.01,
                roughness: 0.03,
            }),
            ..Air::default()
        };
        assert!(air.check().is_err());
        assert!(Air::default().check().is_ok());
    }
}
