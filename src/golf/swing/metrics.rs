//! What a simulated swing is summarised by: the events of the swing (top of the backswing, the
//! clubhead's lowest point), tempo, X-factor, clubhead speed, the energy balance and the shaft's
//! deflection.
//!
//! Every metric is taken from the swing itself, never from the end of the run, so a longer
//! `--t-end` (a follow-through, a second swing) changes none of them (docs/golf-model.md,
//! "Swing metrics"):
//! - **top of the backswing**: the first minimum of the upper body's rotation about the
//!   vertical, pelvis angle + torso angle (both positive towards the target), that the rotation
//!   then turns back from by [`TOP_REVERSAL_RAD`];
//! - **lowest point**: the minimum height of the face centre after the top, the first one that
//!   the face centre then rises [`LOW_RISE_M`] above (the paper's impact happens near it, with
//!   the ball teed up: \[McNally2018] §2.3). That rise closes the **swing window**, address to
//!   the first time the face centre is [`LOW_RISE_M`] above its lowest point;
//! - **backswing** = address (t = 0) to the top, **downswing** = top to the lowest point,
//!   **tempo** = backswing / downswing (the paper's "3:1 tempo", \[McNally2018] §2.2);
//! - **X-factor at the top**: the torso angle relative to the pelvis there, magnitude;
//! - **peak clubhead speed**: the largest face-centre speed from the top to the end of the
//!   window;
//! - **energy-balance error**: the largest |W(t) − (E(t) − E(0)) − L(t)| over the window,
//!   relative to the largest |E(t) − E(0)| there, with W the work of every joint torque
//!   (generators and passive), E the kinetic + potential energy of golfer and club (a flexible
//!   club's elastic energy included) and L the energy dissipated in the club (zero for a rigid
//!   one) plus the work the turf took from the sole;
//! - **shaft deflection** (the club's `u_lead`, `u_toe`, `twist`, all zero for a rigid club):
//!   each at the top, at the **start of the downswing** (the first switch-on of a downswing
//!   generator, from the swing's timings: the muscles begin the downswing there, while the body
//!   is still turning back) and at the lowest point, and its largest and smallest value over the
//!   window with their times.
//!
//! A run that ends before the window closes has no metrics ([`MetricsError`] says what is
//! missing). Extremes are refined between samples by the parabola through the extreme sample
//! and its two neighbours, so the 1 ms default output spacing gives times to well under a
//! millisecond.

use serde::Serialize;

/// The recorded series a swing is analysed from; all slices have the length of `t`.
#[derive(Clone, Copy, Debug)]
pub struct SwingSeries<'a> {
    /// Times, s (ascending; repeated times at events are allowed).
    pub t: &'a [f64],
    /// Pelvis angle about the vertical, rad.
    pub q_pelvis: &'a [f64],
    /// Torso angle relative to the pelvis, rad.
    pub q_torso: &'a [f64],
    /// Height of the face centre above the ground, m.
    pub head_z: &'a [f64],
    /// Speed of the face centre, m/s.
    pub head_speed: &'a [f64],
    /// Work of all joint torques since address, J.
    pub work: &'a [f64],
    /// Kinetic + potential energy (elastic included), J.
    pub energy: &'a [f64],
    /// Energy dissipated in the club and taken by the turf since address, J.
    pub loss: &'a [f64],
    /// The club's shaft deflection at the tip: `u_lead` (m), `u_toe` (m), `twist` (rad).
    pub deflection: [&'a [f64]; 3],
    /// Start of the downswing (the first downswing generator's switch-on), s.
    pub downswing_start_s: f64,
}

/// How far the upper body's rotation must turn back past a minimum for that minimum to be the
/// top of the backswing, rad (about 11.5 deg): a tenth of the paper's backswing turn (about
/// 115 deg at the top), far above any wobble of the rotation during the takeaway, and reached
/// within about 40 ms of the top of a real downswing.
pub const TOP_REVERSAL_RAD: f64 = 0.2;

/// How far the face centre must rise above its lowest point after the top for that point to be
/// the lowest and the swing window to close, m: twice the reach of a 4 in tee (101.6 mm,
/// \[McNally2018] §2.3), so impact with a teed ball and the peak clubhead speed just after the
/// bottom of the arc lie inside the window, and well before the follow-through (in the paper's
/// swing the head is 0.2 m up 22 ms after its lowest point).
pub const LOW_RISE_M: f64 = 0.2;

/// The summary of one swing (SI units; angles in degrees where the name says `_deg`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SwingMetrics {
    /// Top of the backswing, s.
    pub top_of_backswing_s: f64,
    /// Address to top, s.
    pub backswing_s: f64,
    /// Top to the lowest clubhead point, s.
    pub downswing_s: f64,
    /// Backswing / downswing.
    pub tempo: f64,
    /// Torso rotation relative to the pelvis at the top (magnitude), degrees.
    pub x_factor_top_deg: f64,
    /// Largest clubhead (face-centre) speed from the top to the end of the window, m/s.
    pub peak_speed_mps: f64,
    /// Its time, s.
    pub peak_speed_time_s: f64,
    /// Time of the clubhead's lowest point after the top, s.
    pub lowest_time_s: f64,
    /// Face-centre height there, m.
    pub lowest_height_m: f64,
    /// Clubhead speed there, m/s.
    pub lowest_speed_mps: f64,
    /// Relative energy-balance error over the window (module doc).
    pub energy_balance_error: f64,
    /// Largest |E(t) − E(0)| over the window, J (the scale of that error).
    pub energy_change_j: f64,
    /// Energy dissipated in the club and taken by the turf from address to the end of the
    /// window, J.
    pub club_loss_j: f64,
    /// Start of the downswing: the first downswing generator's switch-on, s.
    pub downswing_start_s: f64,
    /// The shaft's deflection at the tip (zero for a rigid club).
    pub shaft: ShaftMetrics,
}

/// The shaft's deflection at the tip, relative to the undeformed shaft held by the grip (the
/// club interface, models/golf/club_rigid.toml): lead/lag, toe up/down and twist.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ShaftMetrics {
    /// Along the face direction, m: + = the head leads the hands.
    pub u_lead_m: Deflection,
    /// Towards the toe, m: + = toe down.
    pub u_toe_m: Deflection,
    /// Rotation about the shaft, degrees: + closes the face.
    pub twist_deg: Deflection,
}

/// One deflection component at the swing's events and its extremes over the swing window.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Deflection {
    /// At the top of the backswing.
    pub top: f64,
    /// At the start of the downswing.
    pub downswing_start: f64,
    /// At the lowest clubhead point.
    pub lowest: f64,
    /// Largest value over the window.
    pub max: f64,
    /// Its time, s.
    pub max_time_s: f64,
    /// Smallest value over the window.
    pub min: f64,
    /// Its time, s.
    pub min_time_s: f64,
}

/// A swing that has no top or no lowest point in the recorded interval, or whose window does not
/// close before the run ends.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("swing analysis: {what}")]
pub struct MetricsError {
    /// What is missing.
    pub what: String,
}

/// Analyses a recorded swing.
pub fn analyse(s: &SwingSeries<'_>) -> Result<SwingMetrics, MetricsError> {
    let n = s.t.len();
    let err = |what: &str| MetricsError { what: what.into() };
    if n < 3 {
        return Err(err("fewer than three recorded times"));
    }
    let rotation: Vec<f64> = s
        .q_pelvis
        .iter()
        .zip(s.q_torso)
        .map(|(p, t)| p + t)
        .collect();
    let end_of = |what: &str| {
        err(&format!(
            "the run ends at t = {} s before {what}; simulate longer",
            s.t[n - 1]
        ))
    };
    let (top, _) = first_minimum(&rotation, 0, TOP_REVERSAL_RAD)
        .ok_or_else(|| end_of("the upper body turns back from the top of the backswing"))?;
    if top == 0 {
        return Err(err("the upper body never turns away from the target"));
    }
    let (low, end) = first_minimum(s.head_z, top, LOW_RISE_M).ok_or_else(|| {
        end_of(&format!(
            "the clubhead rises {LOW_RISE_M} m above its lowest point after the top"
        ))
    })?;
    let speed_peak =
        arg_extreme(s.head_speed, top..end + 1, true).ok_or_else(|| err("no samples"))?;
    let (t_top, _) = refine(s.t, &rotation, top);
    let (t_peak, v_peak) = refine(s.t, s.head_speed, speed_peak);
    let (t_low, z_low) = refine(s.t, s.head_z, low);
    let mut balance = 0.0f64;
    let mut change = 0.0f64;
    for k in 0..=end {
        let de = s.energy[k] - s.energy[0];
        balance = balance.max((s.work[k] - de - s.loss[k]).abs());
        change = change.max(de.abs());
    }
    let deflection = |v: &[f64], scale: f64| {
        let at = |x: f64| scale * interpolate(s.t, v, x);
        // An extreme at an end of the window is that end's sample (a monotonic series has no
        // vertex to refine towards); inside it, the parabola's vertex.
        let extreme = |max: bool| {
            let k = arg_extreme(v, 0..end + 1, max).unwrap_or(0);
            let (t, x) = if k == end {
                (s.t[k], v[k])
            } else {
                refine(s.t, v, k)
            };
            (scale * x, t)
        };
        let ((max, max_time_s), (min, min_time_s)) = (extreme(true), extreme(false));
        Deflection {
            top: at(t_top),
            downswing_start: at(s.downswing_start_s),
            lowest: at(t_low),
            max,
            max_time_s,
            min,
            min_time_s,
        }
    };
    let [lead, toe, twist] = s.deflection;
    Ok(SwingMetrics {
        top_of_backswing_s: t_top,
        backswing_s: t_top - s.t[0],
        downswing_s: t_low - t_top,
        tempo: (t_top - s.t[0]) / (t_low - t_top),
        x_factor_top_deg: interpolate(s.t, s.q_torso, t_top).abs().to_degrees(),
        peak_speed_mps: v_peak,
        peak_speed_time_s: t_peak,
        lowest_time_s: t_low,
        lowest_height_m: z_low,
        lowest_speed_mps: interpolate(s.t, s.head_speed, t_low),
        energy_balance_error: if change > 0.0 { balance / change } else { 0.0 },
        energy_change_j: change,
        club_loss_j: s.loss[end],
        downswing_start_s: s.downswing_start_s,
        shaft: ShaftMetrics {
            u_lead_m: deflection(lead, 1.0),
            u_toe_m: deflection(toe, 1.0),
            twist_deg: deflection(twist, 1f64.to_degrees()),
        },
    })
}

/// The first minimum of `v` from index `from` on that `v` later rises `margin` above: the index
/// of that minimum (the first one on ties) and of the first sample `margin` above it. `None`
/// when `v` never rises that far before it ends.
fn first_minimum(v: &[f64], from: usize, margin: f64) -> Option<(usize, usize)> {
    let mut low = from;
    for k in from..v.len() {
        if v[k] < v[low] {
            low = k;
        } else if v[k] > v[low] + margin {
            return Some((low, k));
        }
    }
    None
}

/// Index of the largest (`max`) or smallest value of `v` in `range` (first one on ties).
fn arg_extreme(v: &[f64], range: std::ops::Range<usize>, max: bool) -> Option<usize> {
    let mut best: Option<usize> = None;
    for k in range {
        let better = match best {
            None => true,
            Some(b) => {
                if max {
                    v[k] > v[b]
                } else {
                    v[k] < v[b]
                }
            }
        };
        if better {
            best = Some(k);
        }
    }
    best
}

/// The extreme of the parabola through samples `k − 1, k, k + 1` (time and value), or the sample
/// itself at the ends, at repeated times or when the parabola is degenerate.
fn refine(t: &[f64], v: &[f64], k: usize) -> (f64, f64) {
    if k == 0 || k + 1 >= t.len() {
        return (t[k], v[k]);
    }
    let (t0, t1, t2) = (t[k - 1], t[k], t[k + 1]);
    let (v0, v1, v2) = (v[k - 1], v[k], v[k + 1]);
    if !(t0 < t1 && t1 < t2) {
        return (t1, v1);
    }
    // Divided differences: v(t) = v1 + d1 (t - t1) + c (t - t0)(t - t1) ... written about t1.
    let s01 = (v1 - v0) / (t1 - t0);
    let s12 = (v2 - v1) / (t2 - t1);
    let c = (s12 - s01) / (t2 - t0);
    if c == 0.0 {
        return (t1, v1);
    }
    // v(t) = v1 + b (t - t1) + c (t - t1)^2 with b = s01 + c (t1 - t0).
    let b = s01 + c * (t1 - t0);
    let dt = (-b / (2.0 * c)).clamp(t0 - t1, t2 - t1);
    (t1 + dt, v1 + b * dt + c * dt * dt)
}

/// Linear interpolation of the series `v` at time `x` (clamped to the recorded interval).
fn interpolate(t: &[f64], v: &[f64], x: f64) -> f64 {
    let k = t.partition_point(|&ti| ti <= x);
    if k == 0 {
        return v[0];
    }
    if k >= t.len() {
        return v[t.len() - 1];
    }
    let (ta, tb) = (t[k - 1], t[k]);
    if tb <= ta {
        return v[k];
    }
    v[k - 1] + (v[k] - v[k - 1]) * (x - ta) / (tb - ta)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parabola_refinement_finds_the_exact_vertex() {
        // v = 3 (t - 0.4137)^2 + 1 sampled every 10 ms: a parabola is refined exactly.
        let t: Vec<f64> = (0..100).map(|k| k as f64 * 0.01).collect();
        let v: Vec<f64> = t.iter().map(|x| 3.0 * (x - 0.4137).powi(2) + 1.0).collect();
        let k = arg_extreme(&v, 0..v.len(), false).unwrap();
        let (tm, vm) = refine(&t, &v, k);
        assert!((tm - 0.4137).abs() < 1e-12, "{tm}");
        assert!((vm - 1.0).abs() < 1e-12, "{vm}");
    }

    /// A synthetic swing of `ms` milliseconds: pelvis and torso angles parabolas with their
    /// minimum (-0.4 rad each) at 0.75 s; head height a parabola with its minimum 0.1 m at
    /// 1.0 s; speed peaking at 1.02 s; the club dissipates 0.5 J/s and the work equals the
    /// energy change + that loss + 1e-6. The lead deflection is a parabola with its maximum
    /// 0.05 m at 0.95 s, the toe deflection one with its minimum -0.03 m at 0.7 s, the twist
    /// 0.01 rad/s. Past 1.6 s a "second swing" turns further back, takes the head lower than the
    /// first and bends the shaft by 1 m.
    fn synthetic(ms: usize) -> [Vec<f64>; 11] {
        let t: Vec<f64> = (0..=ms).map(|k| k as f64 * 0.001).collect();
        let later = |x: f64, first: f64, second: f64| if x < 1.6 { first } else { second };
        let qp: Vec<f64> = t
            .iter()
            .map(|&x| later(x, 2.0 * (x - 0.75).powi(2) - 0.4, 0.25 - 3.0 * (x - 1.6)))
            .collect();
        let qt: Vec<f64> = qp.clone();
        let z: Vec<f64> = t
            .iter()
            .map(|&x| later(x, 2.0 * (x - 1.0).powi(2) + 0.1, 0.82 - 2.0 * (x - 1.6)))
            .collect();
        let sp: Vec<f64> = t
            .iter()
            .map(|x| 40.0 - 100.0 * (x - 1.02).powi(2))
            .collect();
        let e: Vec<f64> = t.iter().map(|x| 100.0 * x).collect();
        let loss: Vec<f64> = t.iter().map(|x| 0.5 * x).collect();
        let w: Vec<f64> = e
            .iter()
            .zip(&loss)
            .map(|(v, l)| v - e[0] + l + 1e-6)
            .collect();
        let lead: Vec<f64> = t
            .iter()
            .map(|&x| later(x, 0.05 - 0.3 * (x - 0.95).powi(2), 1.0))
            .collect();
        let toe: Vec<f64> = t
            .iter()
            .map(|&x| later(x, 0.2 * (x - 0.7).powi(2) - 0.03, -1.0))
            .collect();
        let twist: Vec<f64> = t.iter().map(|&x| later(x, 0.01 * x, 1.0)).collect();
        [t, qp, qt, z, sp, w, e, loss, lead, toe, twist]
    }

    fn analysed(ms: usize) -> Result<SwingMetrics, MetricsError> {
        let [t, qp, qt, z, sp, w, e, loss, lead, toe, twist] = synthetic(ms);
        analyse(&SwingSeries {
            t: &t,
            q_pelvis: &qp,
            q_torso: &qt,
            head_z: &z,
            head_speed: &sp,
            work: &w,
            energy: &e,
            loss: &loss,
            deflection: [&lead, &toe, &twist],
            downswing_start_s: 0.7,
        })
    }

    #[test]
    fn a_synthetic_swing_has_the_constructed_events() {
        let m = analysed(1500).unwrap();
        assert!((m.top_of_backswing_s - 0.75).abs() < 1e-9, "{m:?}");
        assert!((m.lowest_time_s - 1.0).abs() < 1e-9);
        assert!((m.lowest_height_m - 0.1).abs() < 1e-9);
        assert!((m.peak_speed_time_s - 1.02).abs() < 1e-9);
        assert!((m.peak_speed_mps - 40.0).abs() < 1e-9);
        assert!((m.tempo - 3.0).abs() < 1e-8);
        // X-factor at the top: q_torso(0.75) = -0.4 rad.
        assert!((m.x_factor_top_deg - 0.4f64.to_degrees()).abs() < 1e-6);
        // The window closes at the first sample 0.2 m above the lowest point: 2 (t - 1)^2 > 0.2
        // at t = 1.317 s, where E - E(0) = 131.7 J.
        assert!((m.energy_change_j - 131.7).abs() < 1e-9, "{m:?}");
        assert!((m.energy_balance_error - 1e-6 / 131.7).abs() < 1e-12);
        assert!((m.club_loss_j - 0.5 * 1.317).abs() < 1e-12, "{m:?}");
    }

    #[test]
    fn the_shaft_deflection_is_read_at_the_events_and_at_its_extremes() {
        let m = analysed(1500).unwrap();
        let (lead, toe, twist) = (m.shaft.u_lead_m, m.shaft.u_toe_m, m.shaft.twist_deg);
        // Values at the events are interpolated linearly between 1 ms samples: a parabola of
        // curvature c is then off by at most c h^2 / 4 = 0.3e-6 / 4 here.
        let near = |a: f64, b: f64| (a - b).abs() < 1e-7;
        assert!(near(lead.top, 0.05 - 0.3 * 0.2f64.powi(2)), "{lead:?}");
        assert!(near(lead.downswing_start, 0.05 - 0.3 * 0.25f64.powi(2)));
        assert!(near(lead.lowest, 0.05 - 0.3 * 0.05f64.powi(2)));
        // Extremes inside the window are refined exactly (parabolas); at its ends they are the
        // end samples: address for the lead minimum and the toe maximum, the window's last
        // sample (1.317 s) for the twist maximum.
        assert!(
            near(lead.max, 0.05) && near(lead.max_time_s, 0.95),
            "{lead:?}"
        );
        assert!(near(lead.min, 0.05 - 0.3 * 0.95f64.powi(2)) && lead.min_time_s == 0.0);
        assert!(near(toe.min, -0.03) && near(toe.min_time_s, 0.7), "{toe:?}");
        assert!(near(toe.max, 0.2 * 0.49 - 0.03) && toe.max_time_s == 0.0);
        assert!(near(twist.max, (0.01 * 1.317f64).to_degrees()), "{twist:?}");
        assert!(near(twist.max_time_s, 1.317) && twist.min == 0.0);
        assert_eq!(m.downswing_start_s, 0.7);
    }

    #[test]
    fn what_follows_the_window_changes_no_metric() {
        let first = analysed(1500).unwrap();
        // To 3 s the second swing turns further back (rotation down to -4 rad) and takes the
        // head 1.9 m below the first swing's lowest point: every metric stays.
        assert_eq!(analysed(3000).unwrap(), first);
        assert_eq!(analysed(1320).unwrap(), first);
    }

    #[test]
    fn a_run_that_ends_inside_the_window_says_so() {
        // At 1.3 s the head is 0.18 m above its lowest point: the window is still open.
        let e = analysed(1300).unwrap_err();
        assert!(
            e.what
                .contains("ends at t = 1.3 s before the clubhead rises 0.2 m"),
            "{e}"
        );
        let e = analysed(900).unwrap_err();
        assert!(e.what.contains("upper body turns back"), "{e}");
    }
}
