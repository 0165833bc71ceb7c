//! `fairway swing`: the 6-DOF golfer swinging a club from address, driven by a swing file; a
//! text or JSON summary, the trajectory optionally as CSV.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context};
use clap::Args;
use fairway::golf::swing::{self, csv_columns, SwingFile, SwingModel};
use fairway::sim::{Discard, VarSelection};
use fairway::units::Dimension;
use serde_json::json;

use super::output::{is_broken_pipe, CsvSink, Output};
use super::recording::RecordArgs;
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
    /// Linear solver of the integrator's Newton iteration: auto (from the Jacobian's size and
    /// structure), dense, band, sparse (KLU).
    #[arg(long)]
    linear_solver: Option<String>,
    /// Set a golfer parameter: `--set H=1.9m`, `--set Tm_wrist=45N*m` (repeatable; applied
    /// after the swing file's timings; dependent parameters follow).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Write the trajectory to this CSV file, streamed as the run goes (`-`: standard output,
    /// the summary then goes to standard error). Columns: `--vars`, by default joint angles and
    /// rates, torques, grip, clubhead, face normal (named as in the CSV header); every 1 ms.
    #[arg(long)]
    output: Option<PathBuf>,
    #[command(flatten)]
    record: RecordArgs,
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
    // The metrics keep six series in memory whether or not a file is written.
    let rows = SwingModel::output_rows(t_end, INTERVAL)?;
    a.record.check_rows(rows, "--t-end (one row per ms)")?;
    let linear_solver = validate::linear_solver(a.linear_solver.as_deref())?;
    let mut model = SwingModel::new(a.golfer.as_deref(), a.club.as_deref())?;
    if let Some(choice) = linear_solver {
        model.set_linear_solver(choice);
    }
    let extra = overrides(model.compiled(), &a.set)?;
    let limits = (a.record.max_output_rows, a.record.allow_nonfinite);
    let (s, to_stdout) = match &a.output {
        Some(path) => {
            let (columns, headers) = columns(a, &model)?;
            let mut out = Output::create(path)?;
            let mut sink = CsvSink::new(&mut out, headers);
            let run = model.simulate_into(
                &file,
                (t_end, INTERVAL),
                &extra,
                &columns,
                limits,
                &mut sink,
            );
            let to_stdout = out.is_stdout();
            match run {
                Err(swing::SwingError::Simulate(e)) if to_stdout && is_broken_pipe(&e) => {
                    return Ok(())
                }
                Err(e) => return Err(e.into()),
                Ok(s) => {
                    out.commit()?;
                    (s, to_stdout)
                }
            }
        }
        None => {
            let s =
                model.simulate_into(&file, (t_end, INTERVAL), &extra, &[], limits, &mut Discard)?;
            (s, false)
        }
    };
    let mut out = String::new();
    let m = &s.metrics;
    if a.json {
        let text = serde_json::to_string_pretty(&json!({
            "swing": a.swing.as_deref().map_or(swing::TABLE1_PATH.into(), |p: &Path| p.display().to_string()),
            "t_end_s": t_end,
            "metrics": m,
            "peak_speed_kmh": m.peak_speed_mps * 3.6,
            "solver": s.run.solver,
            "steps": s.run.stats.steps,
            "jacobians": s.run.stats.jacobian_evals,
            "restarts": s.run.restarts.restarts,
            "switches_continued": s.run.restarts.continued,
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
            "  energy balance error {:.2e} (of {:.1} J; {:.3} J dissipated in the club and the turf)",
            m.energy_balance_error,
            m.energy_change_j,
            m.club_loss_j
        );
        shaft_lines(&mut out, m);
    }
    if to_stdout {
        eprint!("{out}");
        Ok(())
    } else {
        emit(&out)
    }
}

/// The shaft-deflection lines of the text summary: lead (+ = head leads) and toe (+ = toe
/// down) in mm, twist (+ closes the face) in degrees, at the swing's events and extremes.
fn shaft_lines(out: &mut String, m: &swing::SwingMetrics) {
    let sh = &m.shaft;
    let parts = [
        ("lead", 1e3, "mm", &sh.u_lead_m),
        ("toe-down", 1e3, "mm", &sh.u_toe_m),
        ("twist", 1.0, "deg", &sh.twist_deg),
    ];
    outln!(
        out,
        "  shaft deflection at the tip: top ({:.3} s), downswing start ({:.3} s), lowest point \
         ({:.3} s); extremes",
        m.top_of_backswing_s,
        m.downswing_start_s,
        m.lowest_time_s
    );
    for (name, scale, unit, d) in parts {
        outln!(
            out,
            "    {name:<8} [{unit:>3}] {:8.2} {:8.2} {:8.2}   max {:.2} at {:.3} s, min {:.2} at {:.3} s",
            scale * d.top,
            scale * d.downswing_start,
            scale * d.lowest,
            scale * d.max,
            d.max_time_s,
            scale * d.min,
            d.min_time_s
        );
    }
}

/// The CSV columns: `--vars` (headers: the flat names), or [`csv_columns`] (its headers).
fn columns(
    a: &SwingArgs,
    model: &SwingModel,
) -> Result<(Vec<fairway::sim::FlatVarId>, Option<Vec<String>>), Failure> {
    if a.record.vars.is_some() {
        return Ok((a.record.select(model.compiled(), VarSelection::All)?, None));
    }
    let cols = csv_columns();
    let ids = cols
        .iter()
        .map(|(_, var)| {
            model
                .compiled()
                .var_id(var)
                .ok_or_else(|| Failure::Run(anyhow!("no variable `{var}` in the golfer model")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((ids, Some(cols.into_iter().map(|(h, _)| h).collect())))
}
