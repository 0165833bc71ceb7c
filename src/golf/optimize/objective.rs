//! What the optimizer minimises: the carry of a drive, negated, for a swing that breaks none of
//! the paper's discard rules; for one that breaks a rule, a penalty that measures how far it is
//! from legal (docs/optimization.md, "A discarded swing").
//!
//! The paper (\[McNally2018] §2.3) discards such swings from its genetic algorithm. A search of
//! a few hundred drives cannot afford to learn nothing from them: most random swings in Table
//! 1's box are discarded (the head passes too high, strikes the turf, or the ball slices), and a
//! flat penalty gives the algorithms no direction back to the legal region. So a discarded
//! swing scores `1 + v`, where `v` is the sum, over the rules its least-violating candidate
//! breaks, of each rule's excess over its limit in a unit of its own (below). Every legal swing
//! scores below 0 (`-carry` in yards) and every discarded one at least 1, so the ranking of legal
//! swings is the paper's, and among discarded swings the one nearer to legal ranks higher.
//!
//! The units, each the size of a change that matters for its rule:
//! - head too high: 1 cm of ball-centre height above a 4 in tee's reach;
//! - ground contact: 1 mm of turf penetration beyond the 1 mm tolerance;
//! - too close: 1 cm inside the 0.5 m body clearance;
//! - sidespin: 1° of spin-axis tilt beyond 15°;
//! - no impact (the face does not approach the ball, or the ball leaves downward): 10, a
//!   miss, worse than any near-legal swing;
//! - a late swing (the head has not come down and up again by the end of the simulated swing,
//!   1.1 s): 10, a miss.
//!
//! A head too high counts at least 1 (its excess is measured over the whole swing after the
//! top, which can dip below a tee's reach outside the window the drive searches).
//!
//! Table 1's box also holds timings the golfer cannot execute: a generator that switches off
//! before it switches on (`W_on_back` up to 0.6 s, `W_off_back` from 0.4 s; the downswing arm
//! and wrist pairs likewise). Such a point is not driven; it scores `1 + 10 + Σ (on − off) /
//! 10 ms` over its reversed generators, worse than any executable swing and better the nearer it
//! is to executable.
//!
//! A drive that fails (a simulation that does not finish) is a failed evaluation: the
//! optimization layer gives the algorithms its failure value instead.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::golf::drive::{
    window::TEE_MAX_M, Discard, Drive, BALL_RADIUS_M, BODY_CLEARANCE_M, GROUND_TOLERANCE_M,
    MAX_SPIN_AXIS_DEG,
};
use crate::golf::swing::OrderViolation;

/// Metres in a yard (the international yard).
pub const YARD_M: f64 = 0.9144;
/// Score of a discarded swing before its violation is added (see the module docs).
pub const DISCARD_OFFSET: f64 = 1.0;
/// Violation of a candidate that makes no shot (see the module docs).
pub const NO_IMPACT_VIOLATION: f64 = 10.0;
/// Unit of a reversed generator's excess, s (module docs).
pub const ORDER_UNIT_S: f64 = 0.01;

/// What one drive of the optimizer came to: everything the log keeps of it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// The score the optimizer minimises (NaN: the drive failed; `null` in JSON).
    #[serde(serialize_with = "nan_as_null", deserialize_with = "null_as_nan")]
    pub score: f64,
    /// Carry of the winning candidate, yd (None: no candidate made a shot, or the drive failed).
    pub carry_yd: Option<f64>,
    /// Its launch angle, deg.
    pub launch_deg: Option<f64>,
    /// Its clubhead speed, km/h.
    pub clubhead_kmh: Option<f64>,
    /// The rule that discards the drive, as `fairway drive` prints it (None: legal).
    pub discarded: Option<String>,
    /// The error of a drive that failed.
    pub error: Option<String>,
    /// Wall time of the drive, s.
    pub wall_s: f64,
}

impl Outcome {
    /// The outcome of drive `d`, which took `wall_s` seconds.
    pub fn of(d: &Drive, wall_s: f64) -> Self {
        let shot = d.winner().and_then(|c| c.shot.as_ref());
        let carry_yd = shot.map(|s| s.carry_m / YARD_M);
        let score = match (&d.discarded, carry_yd) {
            (None, Some(carry)) => -carry,
            _ => DISCARD_OFFSET + violation(d),
        };
        Self {
            score,
            carry_yd,
            launch_deg: shot.map(|s| s.launch_angle_deg),
            clubhead_kmh: shot.map(|s| s.clubhead_speed_mps * 3.6),
            discarded: d.discarded.as_ref().map(ToString::to_string),
            error: None,
            wall_s,
        }
    }

    /// The outcome of a point whose generators `reversed` switch off before they switch on:
    /// not driven (module docs).
    pub fn not_executable(reversed: &[OrderViolation]) -> Self {
        let excess: f64 = reversed
            .iter()
            .map(|v| (v.on_value - v.off_value) / ORDER_UNIT_S)
            .sum();
        let names: Vec<String> = reversed
            .iter()
            .map(|v| {
                format!(
                    "{} {:.3} s < {} {:.3} s",
                    v.off, v.off_value, v.on, v.on_value
                )
            })
            .collect();
        Self {
            score: DISCARD_OFFSET + NO_IMPACT_VIOLATION + excess,
            carry_yd: None,
            launch_deg: None,
            clubhead_kmh: None,
            discarded: Some(format!("timing_order: {}", names.join(", "))),
            error: None,
            wall_s: 0.0,
        }
    }

    /// The outcome of a swing too late to analyse: `what` it had not done by the end of the run.
    pub fn late(what: &str, wall_s: f64) -> Self {
        Self {
            score: DISCARD_OFFSET + NO_IMPACT_VIOLATION,
            carry_yd: None,
            launch_deg: None,
            clubhead_kmh: None,
            discarded: Some(format!("late_swing: {what}")),
            error: None,
            wall_s,
        }
    }

    /// The outcome of a drive that failed with `error`.
    pub fn failed(error: String, wall_s: f64) -> Self {
        Self {
            score: f64::NAN,
            carry_yd: None,
            launch_deg: None,
            clubhead_kmh: None,
            discarded: None,
            error: Some(error),
            wall_s,
        }
    }

    /// Whether the drive broke no rule.
    pub fn is_legal(&self) -> bool {
        self.score.is_finite() && self.discarded.is_none() && self.error.is_none()
    }
}

/// JSON has no NaN: a failed drive's score is written as `null`.
fn nan_as_null<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_some(v)
    } else {
        s.serialize_none()
    }
}

fn null_as_nan<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// How far a rule is broken, in the rule's unit (module docs).
fn excess(rule: &Discard) -> f64 {
    let v = match *rule {
        Discard::HeadTooHigh { lowest_m } => {
            ((lowest_m - (BALL_RADIUS_M + TEE_MAX_M)) / 0.01).max(1.0)
        }
        Discard::GroundContact { depth_m, .. } => (depth_m - GROUND_TOLERANCE_M) / 1e-3,
        Discard::TooClose { distance_m } => (BODY_CLEARANCE_M - distance_m) / 0.01,
        Discard::Sidespin { spin_axis_deg } => spin_axis_deg.abs() - MAX_SPIN_AXIS_DEG,
        Discard::NoImpact { .. } => NO_IMPACT_VIOLATION,
    };
    // A rule is broken by being beyond its limit, so its excess is positive; max(0) only guards
    // round-off at the limit, and a NaN counts as a miss.
    if v.is_nan() {
        NO_IMPACT_VIOLATION
    } else {
        v.max(0.0)
    }
}

/// The violation of a discarded drive: that of its least-violating candidate, or of the swing
/// itself when no candidate exists (the head never comes low enough).
fn violation(d: &Drive) -> f64 {
    let of_candidates = d
        .candidates
        .iter()
        .map(|c| c.broken.iter().map(excess).sum::<f64>())
        .fold(f64::INFINITY, f64::min);
    if of_candidates.is_finite() {
        of_candidates
    } else {
        d.discarded.as_ref().map_or(NO_IMPACT_VIOLATION, excess)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn excess_is_measured_in_each_rules_unit() {
        let ground = Discard::GroundContact {
            depth_m: 3e-3,
            time_s: 0.9,
        };
        assert!((excess(&ground) - 2.0).abs() < 1e-9);
        let spin = Discard::Sidespin {
            spin_axis_deg: -17.5,
        };
        assert!((excess(&spin) - 2.5).abs() < 1e-12);
        let close = Discard::TooClose { distance_m: 0.47 };
        assert!((excess(&close) - 3.0).abs() < 1e-9);
        let high = Discard::HeadTooHigh {
            lowest_m: BALL_RADIUS_M + TEE_MAX_M + 0.05,
        };
        assert!((excess(&high) - 5.0).abs() < 1e-9);
        let grazing = Discard::HeadTooHigh {
            lowest_m: BALL_RADIUS_M,
        };
        assert_eq!(excess(&grazing), 1.0);
        let miss = Discard::NoImpact {
            what: "away".into(),
        };
        assert_eq!(excess(&miss), NO_IMPACT_VIOLATION);
    }

    #[test]
    fn a_reversed_generator_scores_by_how_far_it_is_reversed() {
        let v = OrderViolation {
            on: "W_on_back",
            on_value: 0.55,
            off: "W_off_back",
            off_value: 0.5,
            off_index: 6,
        };
        let o = Outcome::not_executable(&[v]);
        assert!((o.score - (DISCARD_OFFSET + NO_IMPACT_VIOLATION + 5.0)).abs() < 1e-9);
        assert!(o.discarded.unwrap().starts_with("timing_order: W_off_back"));
    }
}
