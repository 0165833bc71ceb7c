//! `fairway swing`: the 6-DOF golfer swinging a club from address, driven by a swing file; a
//! text or JSON summary, the trajectory optionally as CSV.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context};
use clap::Args;
use fairway::golf::swing::{self, csv_columns, Swing, SwingFile, SwingModel};
use fairway::units::Dimension;
use serde_json::json;

use super::output::write_atomic;
use super::simulate::overrides;
use super::validate::{self, Origin};
use super::{emit, outln, Failure};

/// Spacing of the recorded trajectory, s (1 ms: the downswing's last 0.1 s gets 100 samples;
/// the metrics refine extremes between samples).
const INTERVAL: f64 = 1e-3;

/// Arguments of `fairway swing`.
#[derive(Debug, Args)]
pub struct SwingArgs {
    /// Swing file with the 13 Table-1 variables (default: the built-in
    /// models/golf/swings/table1.toml, the paper's optimum).
    #[arg(long)]
    swing: Option<PathBuf>,
    /// Golfer model file (default: the built-in models/golf/golfer.toml).
    #[arg(long)]
    golfer: Option<PathBuf>,
    /// Club model file whose `model` (or only component) replaces the golfer's `club`
    /// (default: the rigid club of models/golf/club_rigid.toml).
    #[arg(long)]
    club: Option<PathBuf>,
    /// Stop time (e.g. `1.1s`, `1100ms`; bare number: s). Default 1.1 s: past the paper's
    /// impact at 0.968 s.
    #[arg(long, default_value = "1.1 s")]
    t_end: String,
    /// Set a golfer parameter: `--set H=1.9m`, `--set Tm_wrist=45N*m` (repeatable; applied
    /// after the swing file's timings; dependent parameters follow).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Write the trajectory (joint angles and rates, torques, grip, clubhead, face normal,
    /// every 1 ms) to this CSV file.
    #[arg(long)]
    output: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `fairway swing`.
pub fn run(a: &SwingArgs) -> Result<(), Failure> {
    let option = Origin::Option("--t-end");
    let t_end = validate::quantity(&a.t_end, &Dimension::TIME, option)?;
    validate::SPAN.check(t_end, option)?;
    let file = match &a.swing {
        Some(p) => SwingFile::read(p)?,
        None => swing::table1()?,
    };
    let model = SwingModel::new(a.golfer.as_deref(), a.club.as_deref())?;
    let extra = overrides(model.compiled(), &a.set)?;
    let s = model.simulate(&file, t_end, INTERVAL, &extra)?;
    if let Some(out) = &a.output {
        write_atomic(out, csv(&s)?.as_bytes())?;
    }
    let mut out = String::new();
    let m = &s.metrics;
    if a.json {
        let text = serde_json::to_string_pretty(&json!({
            "swing": a.swing.as_deref().map_or(swing::TABLE1_PATH.into(), |p: &Path| p.display().to_string()),
            "t_end_s": t_end,
            "metrics": m,
            "peak_speed_kmh": m.peak_speed_mps * 3.6,
            "solver": s.result.solver,
            "steps": s.result.stats.steps,
        }))
        .context("cannot print the summary")?;
        outln!(out, "{text}");
    } else {
        outln!(out, "swing `{}` to t = {t_end} s", file.description);
        outln!(
            out,
            "  top of backswing   {:.3} s (X-factor {:.1} deg)",
            m.top_of_backswing_s,
            m.x_factor_top_deg
        );
        outln!(
            out,
            "  backswing {:.3} s, downswing {:.3} s, tempo {:.2}:1",
            m.backswing_s,
            m.downswing_s,
            m.tempo
        );
        outln!(
            out,
            "  peak clubhead speed {:.2} m/s ({:.1} km/h) at {:.3} s",
            m.peak_speed_mps,
            m.peak_speed_mps * 3.6,
            m.peak_speed_time_s
        );
        outln!(
            out,
            "  lowest clubhead point at {:.3} s: {:.3} m high, {:.2} m/s",
            m.lowest_time_s,
            m.lowest_height_m,
            m.lowest_speed_mps
        );
        outln!(
            out,
            "  energy balance error {:.2e} (of {:.1} J)",
            m.energy_balance_error,
            m.energy_change_j
        );
    }
    emit(&out)
}

/// The trajectory as CSV: `time` and the columns of [`csv_columns`].
fn csv(s: &Swing) -> Result<String, Failure> {
    let cols = csv_columns();
    let idx = cols
        .iter()
        .map(|(_, var)| {
            s.result
                .column(var)
                .ok_or_else(|| Failure::Run(anyhow!("no variable `{var}` in the result")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut text = String::with_capacity(s.result.rows.len() * (cols.len() + 1) * 12);
    text.push_str("time");
    for (h, _) in &cols {
        text.push(',');
        text.push_str(h);
    }
    text.push('\n');
    for (t, row) in s.result.times.iter().zip(&s.result.rows) {
        text.push_str(&format!("{t}"));
        for &j in &idx {
            text.push_str(&format!(",{}", row[j]));
        }
        text.push('\n');
    }
    Ok(text)
}
