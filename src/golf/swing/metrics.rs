//! What a simulated swing is summarised by: the events of the swing (top of the backswing, the
//! clubhead's lowest point), tempo, X-factor, clubhead speed and the energy balance.
//!
//! Definitions (docs/golf-model.md, "Swing metrics"):
//! - **top of the backswing**: the instant the upper body stops turning back, i.e. the minimum
//!   of the torso's rotation about the vertical, pelvis angle + torso angle (both positive
//!   towards the target), searched before the peak clubhead speed;
//! - **lowest point**: the minimum height of the face centre after the top (the paper's impact
//!   happens near it, with the ball teed up: \[McNally2018] §2.3);
//! - **backswing** = address (t = 0) to the top, **downswing** = top to the lowest point,
//!   **tempo** = backswing / downswing (the paper's "3:1 tempo", \[McNally2018] §2.2);
//! - **X-factor at the top**: the torso angle relative to the pelvis there, magnitude;
//! - **energy-balance error**: the largest |W(t) − (E(t) − E(0))| over the run, relative to the
//!   largest |E(t) − E(0)|, with W the work of every joint torque (generators and passive) and
//!   E the kinetic + potential energy of golfer and club.
//!
//! Extremes are refined between samples by the parabola through the extreme sample and its two
//! neighbours, so the 1 ms default output spacing gives times to well under a millisecond.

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
    /// Kinetic + potential energy, J.
    pub energy: &'a [f64],
}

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
    /// Largest clubhead (face-centre) speed, m/s.
    pub peak_speed_mps: f64,
    /// Its time, s.
    pub peak_speed_time_s: f64,
    /// Time of the clubhead's lowest point after the top, s.
    pub lowest_time_s: f64,
    /// Face-centre height there, m.
    pub lowest_height_m: f64,
    /// Clubhead speed there, m/s.
    pub lowest_speed_mps: f64,
    /// Relative energy-balance error (module doc).
    pub energy_balance_error: f64,
    /// Largest |E(t) − E(0)|, J (the scale of that error).
    pub energy_change_j: f64,
}

/// A swing that has no top or no lowest point in the recorded interval.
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
    let speed_peak = arg_extreme(s.head_speed, 0..n, true).ok_or_else(|| err("no samples"))?;
    let rotation: Vec<f64> = s
        .q_pelvis
        .iter()
        .zip(s.q_torso)
        .map(|(p, t)| p + t)
        .collect();
    let top = arg_extreme(&rotation, 0..speed_peak + 1, false)
        .filter(|&k| k > 0 && k < speed_peak)
        .ok_or_else(|| err("the torso never reverses before the peak clubhead speed"))?;
    let low = arg_extreme(s.head_z, top..n, false)
        .filter(|&k| k + 1 < n)
        .ok_or_else(|| err("the clubhead's lowest point after the top is at the end of the run"))?;
    let (t_top, _) = refine(s.t, &rotation, top);
    let (t_peak, v_peak) = refine(s.t, s.head_speed, speed_peak);
    let (t_low, z_low) = refine(s.t, s.head_z, low);
    let mut balance = 0.0f64;
    let mut change = 0.0f64;
    for k in 0..n {
        let de = s.energy[k] - s.energy[0];
        balance = balance.max((s.work[k] - de).abs());
        change = change.max(de.abs());
    }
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
    })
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

    #[test]
    fn a_synthetic_swing_has_the_constructed_events() {
        // Pelvis and torso angles parabolas with their minimum (-0.4 rad each) at 0.75 s; head height a parabola with its
        // minimum 0.1 m at 1.0 s; speed peaking at 1.02 s; work equals the energy change + 1e-6.
        let t: Vec<f64> = (0..=1200).map(|k| k as f64 * 0.001).collect();
        let qp: Vec<f64> = t.iter().map(|x| 0.25 * (x - 0.75).powi(2) - 0.4).collect();
        let qt: Vec<f64> = qp.clone();
        let z: Vec<f64> = t.iter().map(|x| 2.0 * (x - 1.0).powi(2) + 0.1).collect();
        let sp: Vec<f64> = t
            .iter()
            .map(|x| 40.0 - 100.0 * (x - 1.02).powi(2))
            .collect();
        let e: Vec<f64> = t.iter().map(|x| 100.0 * x).collect();
        let w: Vec<f64> = e.iter().map(|v| v - e[0] + 1e-6).collect();
        let m = analyse(&SwingSeries {
            t: &t,
            q_pelvis: &qp,
            q_torso: &qt,
            head_z: &z,
            head_speed: &sp,
            work: &w,
            energy: &e,
        })
        .unwrap();
        assert!((m.top_of_backswing_s - 0.75).abs() < 1e-9, "{m:?}");
        assert!((m.lowest_time_s - 1.0).abs() < 1e-9);
        assert!((m.lowest_height_m - 0.1).abs() < 1e-9);
        assert!((m.peak_speed_time_s - 1.02).abs() < 1e-9);
        assert!((m.peak_speed_mps - 40.0).abs() < 1e-9);
        assert!((m.tempo - 3.0).abs() < 1e-8);
        // X-factor at the top: q_torso(0.75) = -0.4 rad.
        assert!((m.x_factor_top_deg - 0.4f64.to_degrees()).abs() < 1e-6);
        assert!((m.energy_balance_error - 1e-6 / 120.0).abs() < 1e-12);
    }
}
