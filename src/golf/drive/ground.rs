//! The ground rule of \[McNally2018] §2.3 ("if the clubhead touches the ground ... the swing is
//! discarded"), read from a recorded swing.
//!
//! The golfer stands on turf: models/golf/golfer.toml has a volumetric contact `turf` between
//! the ground plane and the club's sole sphere (docs/golf-model.md, "The ground under the
//! sole"). At address the sole rests on it (or hovers `sole_clearance` above it); in the
//! takeaway it may press and slide on it, as a soled club does, until the hands lift it. What
//! the paper discards is the head coming back down onto the ground before the ball: once the
//! sole has risen [`LIFT_OFF_M`] clear of the turf, any later penetration deeper than
//! [`GROUND_TOLERANCE_M`] before the impact is a fat shot.
//!
//! A golfer model without the turf contact has nothing under the sole: there the rule falls back
//! to the face centre's height, and any sinking below its address height, the takeaway
//! included, is the head going through the ground.

use crate::sim::SimResult;

/// Flat name of the turf contact's penetration in the golfer model (m, negative: the sole's gap).
pub const TURF_PENETRATION_VAR: &str = "turf.delta";

/// How far the sole must rise clear of the turf before the head counts as having left the ground,
/// m \[P]: 5 mm, ten times the sole's resting depth on the turf under the club's weight (about
/// 0.5-1 mm with the golfer's k_turf) and well under a driver's lift in the takeaway (several
/// centimetres by 0.1 s), so the sole's small bounces while it slides at the start of the
/// takeaway do not count as leaving and landing again.
pub const LIFT_OFF_M: f64 = 5e-3;

/// How deep the sole may press into the turf (or the face centre sink below its address height,
/// without a turf) before the head counts as touching the ground, m \[P]: 1 mm, far above the
/// integration error of a height (1e-8 relative) and below a real scuff of a 10-15 mm fairway
/// cut.
pub const GROUND_TOLERANCE_M: f64 = 1e-3;

/// What the rule measures, per recorded sample: the sole's gap above the turf, or (no turf in the
/// model) the face centre's height above its address height. Negative: into the ground.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Clearance {
    /// The turf contact's gap (`-turf.delta`): the head rested on the ground at address.
    Turf,
    /// The face centre's height above address: no ground in the model.
    AddressHeight,
}

/// What the rule measures in a recorded swing `result`: the sole's gap above the turf
/// (`-turf.delta`) if the golfer model has the turf contact, else the face centre's heights `h`
/// (one per recorded row) above the first, its address height.
pub fn clearance(result: &SimResult, h: &[f64]) -> (Clearance, Vec<f64>) {
    match result.column(TURF_PENETRATION_VAR) {
        Some(j) => (Clearance::Turf, result.rows.iter().map(|r| -r[j]).collect()),
        None => (
            Clearance::AddressHeight,
            h.iter().map(|z| z - h[0]).collect(),
        ),
    }
}

/// The deepest touch of the ground before `tc` that the rule counts: `(depth, time)` (m, s) of
/// the deepest sample below `-GROUND_TOLERANCE_M` in `gap` (at times `t`), counted after the first
/// lift-off for [`Clearance::Turf`] and from address for [`Clearance::AddressHeight`]; None when
/// the head never touches.
pub fn deepest_touch(t: &[f64], gap: &[f64], kind: Clearance, tc: f64) -> Option<(f64, f64)> {
    deepest(t, gap, kind, tc).filter(|&(depth, _)| depth > GROUND_TOLERANCE_M)
}

/// The deepest sample the rule looks at before `tc`, `(depth, time)` (m, s; a negative depth is
/// the closest the head came to the ground), whatever the tolerance: the swing calibration's
/// ground residual. None when nothing is looked at (the sole never lifts off, or no sample
/// before `tc`).
pub fn deepest(t: &[f64], gap: &[f64], kind: Clearance, tc: f64) -> Option<(f64, f64)> {
    let from = match kind {
        Clearance::Turf => gap.iter().position(|&g| g > LIFT_OFF_M)?,
        Clearance::AddressHeight => 0,
    };
    (from..t.len())
        .take_while(|&k| t[k] < tc)
        .map(|k| (-gap[k], t[k]))
        .max_by(|a, b| a.0.total_cmp(&b.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_soled_slide_before_lift_off_is_not_a_touch() {
        // Pressed 3 mm in while sliding, lifted, then clear until impact at 0.5 s.
        let t = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5];
        let gap = [0.0, -0.003, 0.002, 0.05, 0.2, 0.1];
        assert_eq!(deepest_touch(&t, &gap, Clearance::Turf, 0.5), None);
        // Without a turf the same 3 mm is the head going through the ground.
        let (d, at) = deepest_touch(&t, &gap, Clearance::AddressHeight, 0.5).expect("touch");
        assert!((d - 0.003).abs() < 1e-15 && at == 0.1);
    }

    #[test]
    fn landing_after_lift_off_is_a_touch_and_the_deepest_sample_is_reported() {
        let t = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6];
        let gap = [0.0, 0.01, 0.2, -0.002, -0.004, 0.03, -0.02];
        let (d, at) = deepest_touch(&t, &gap, Clearance::Turf, 0.55).expect("touch");
        assert!((d - 0.004).abs() < 1e-15 && at == 0.4, "{d} {at}");
        // A touch within the tolerance, or after the impact, does not count.
        let gap = [0.0, 0.01, 0.2, -0.0005, 0.1, 0.1, -0.02];
        assert_eq!(deepest_touch(&t, &gap, Clearance::Turf, 0.55), None);
    }

    #[test]
    fn a_head_that_never_leaves_the_turf_never_lands_on_it() {
        let t = [0.0, 0.1, 0.2];
        let gap = [0.0, -0.01, 0.004];
        assert_eq!(deepest_touch(&t, &gap, Clearance::Turf, 0.2), None);
    }
}
