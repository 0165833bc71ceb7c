//! `fairway drive`: the paper's whole forward simulation (swing → impact → launch → flight →
//! carry, \[McNally2018] §2.3) printed side by side with the paper's numbers, as text or JSON,
//! the trajectories optionally written as CSV files into a directory.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context};
use clap::Args;
use fairway::golf::drive::{Candidate, Drive, DriveOptions, Driver, Shot};
use fairway::golf::swing::{self, csv_columns, SwingFile};
use fairway::sim::{SimResult, Sink};
use serde_json::{json, Value};

use super::drive_setup::{DriveProblem, DriveProblemArgs};
use super::output::{CsvSink, Output};
use super::{emit, outln, Failure};

/// Spacing of the flight CSV, s (as `fairway flight --output`).
const FLIGHT_INTERVAL: f64 = 0.01;

/// The paper's Table-1 drive (\[McNally2018] §3, docs/golf-data.md §8.2): impact time (s),
/// clubhead and ball speed (km/h), launch angle (deg), spin (rpm), attack angle and dynamic
/// loft (deg), carry (yd). What the paper does not give is `None`.
struct Paper;

impl Paper {
    const IMPACT_S: f64 = 0.968;
    const HEAD_KMH: f64 = 164.0;
    const BALL_KMH: f64 = 241.0;
    const LAUNCH_DEG: f64 = 20.5;
    const SPIN_RPM: f64 = 1620.0;
    const ATTACK_DEG: f64 = 11.9;
    const LOFT_DEG: f64 = 21.9;
    const CARRY_YD: f64 = 257.0;
}

/// Arguments of `fairway drive`.
#[derive(Debug, Args)]
pub struct DriveArgs {
    /// Swing file with the 13 Table-1 variables (default: the built-in
    /// models/golf/swings/table1.toml, the paper's optimum).
    #[arg(long)]
    swing: Option<PathBuf>,
    #[command(flatten)]
    problem: DriveProblemArgs,
    /// Print the result as JSON (keys carry their units).
    #[arg(long)]
    json: bool,
    /// Write swing.csv (every 1 ms), impact.csv (ball and head before and after the winning
    /// impact) and flight.csv (the winner's flight every 10 ms) into this directory.
    #[arg(long)]
    output: Option<PathBuf>,
}

/// Runs `fairway drive`.
pub fn run(a: &DriveArgs) -> Result<(), Failure> {
    let checked = a.problem.check()?;
    let file = match &a.swing {
        Some(p) => SwingFile::read(p)?,
        None => swing::table1()?,
    };
    let DriveProblem {
        driver,
        options: opts,
        club,
    } = a.problem.build(checked)?;
    let set = a.problem.overrides(&driver)?;
    let d = driver.drive(&file, &set, &opts)?;
    if let Some(dir) = &a.output {
        write_outputs(dir, &driver, &d, &opts)?;
    }
    let text = if a.json {
        let v = json_report(a, &club, &d);
        serde_json::to_string_pretty(&v).context("cannot print the result")? + "\n"
    } else {
        text_report(&file, &club, &d)
    };
    emit(&text)
}

/// The JSON keys of a shot, with their units.
fn shot_json(s: &Shot) -> Value {
    json!({
        "clubhead_speed_kmh": s.clubhead_speed_mps * 3.6,
        "ball_speed_kmh": s.ball_speed_mps * 3.6,
        "smash_factor": s.smash_factor,
        "launch_angle_deg": s.launch_angle_deg,
        "launch_direction_deg": s.launch_direction_deg,
        "spin_rpm": s.spin_rpm,
        "spin_axis_deg": s.spin_axis_deg,
        "attack_angle_deg": s.attack_angle_deg,
        "club_path_deg": s.club_path_deg,
        "dynamic_loft_deg": s.dynamic_loft_deg,
        "face_angle_deg": s.face_angle_deg,
        "carry_yd": s.carry_m / 0.9144,
        "carry_m": s.carry_m,
        "lateral_m": s.lateral_m,
        "contact_time_ms": s.contact_time_s.map(|t| t * 1e3),
        "peak_force_n": s.peak_force_n,
    })
}

fn candidate_json(c: &Candidate) -> Value {
    let mut v = json!({
        "impact_time_s": c.impact_time_s,
        "tee_height_mm": c.tee_height_m * 1e3,
        "discarded": c.discarded.as_ref().map(ToString::to_string),
        "broken_rules": c.broken.iter().map(ToString::to_string).collect::<Vec<_>>(),
    });
    if let (Some(s), Some(o)) = (&c.shot, v.as_object_mut()) {
        if let Value::Object(m) = shot_json(s) {
            o.extend(m);
        }
    }
    v
}

/// The winner's numbers and why the drive is discarded, if it is (`fairway optimize` reports
/// its best swing's drive with it).
pub(super) fn outcome_json(d: &Drive) -> Value {
    let mut v = match d.winner() {
        Some(c) => candidate_json(c),
        None => json!({}),
    };
    if let Some(o) = v.as_object_mut() {
        o.insert(
            "discarded".into(),
            json!(d.discarded.as_ref().map(ToString::to_string)),
        );
    }
    v
}

fn json_report(a: &DriveArgs, club: &Path, d: &Drive) -> Value {
    let mut v = outcome_json(d);
    if let Some(o) = v.as_object_mut() {
        o.insert(
            "swing".into(),
            json!(a
                .swing
                .as_deref()
                .map_or(swing::TABLE1_PATH.into(), |p| p.display().to_string())),
        );
        o.insert("club".into(), json!(club.display().to_string()));
        o.insert("impact".into(), json!(a.problem.impact));
        o.insert("aero".into(), json!(a.problem.aero));
        o.insert(
            "candidates".into(),
            Value::Array(d.candidates.iter().map(candidate_json).collect()),
        );
    }
    v
}

/// The drive beside the paper's numbers, with its candidates.
pub(super) fn text_report(file: &SwingFile, club: &Path, d: &Drive) -> String {
    let mut out = String::new();
    outln!(
        out,
        "drive: swing `{}`, club {}",
        file.description,
        club.display()
    );
    let Some(c) = d.winner() else {
        outln!(
            out,
            "  discarded: {}",
            d.discarded.as_ref().map_or("-".into(), ToString::to_string)
        );
        return out;
    };
    match &d.discarded {
        Some(r) => outln!(
            out,
            "  discarded: {r}\n  (the numbers below are the best candidate's)"
        ),
        None => outln!(out, "  discarded: no"),
    }
    let Some(s) = &c.shot else {
        return out;
    };
    outln!(out, "  {:<22} {:>10} {:>10}", "", "model", "paper");
    let row = |out: &mut String, name: &str, v: f64, p: Option<f64>, prec: usize| {
        let p = p.map_or("-".into(), |p| format!("{p:.prec$}"));
        outln!(out, "  {name:<22} {v:>10.prec$} {p:>10}");
    };
    row(
        &mut out,
        "impact time [s]",
        c.impact_time_s,
        Some(Paper::IMPACT_S),
        3,
    );
    row(
        &mut out,
        "clubhead speed [km/h]",
        s.clubhead_speed_mps * 3.6,
        Some(Paper::HEAD_KMH),
        1,
    );
    row(
        &mut out,
        "ball speed [km/h]",
        s.ball_speed_mps * 3.6,
        Some(Paper::BALL_KMH),
        1,
    );
    row(
        &mut out,
        "smash factor",
        s.smash_factor,
        Some(Paper::BALL_KMH / Paper::HEAD_KMH),
        3,
    );
    row(
        &mut out,
        "launch angle [deg]",
        s.launch_angle_deg,
        Some(Paper::LAUNCH_DEG),
        1,
    );
    row(
        &mut out,
        "launch direction [deg]",
        s.launch_direction_deg,
        None,
        1,
    );
    row(&mut out, "spin [rpm]", s.spin_rpm, Some(Paper::SPIN_RPM), 0);
    row(&mut out, "spin axis [deg]", s.spin_axis_deg, None, 1);
    row(
        &mut out,
        "attack angle [deg]",
        s.attack_angle_deg,
        Some(Paper::ATTACK_DEG),
        1,
    );
    row(&mut out, "club path [deg]", s.club_path_deg, None, 1);
    row(
        &mut out,
        "dynamic loft [deg]",
        s.dynamic_loft_deg,
        Some(Paper::LOFT_DEG),
        1,
    );
    row(&mut out, "face angle [deg]", s.face_angle_deg, None, 1);
    row(
        &mut out,
        "carry [yd]",
        s.carry_m / 0.9144,
        Some(Paper::CARRY_YD),
        1,
    );
    row(&mut out, "lateral [m]", s.lateral_m, None, 1);
    // The volumetric impact's contact (the momentum model's impulse has no duration).
    if let (Some(t), Some(f)) = (s.contact_time_s, s.peak_force_n) {
        row(&mut out, "contact time [ms]", t * 1e3, None, 3);
        row(&mut out, "peak force [kN]", f * 1e-3, None, 2);
    }
    row(
        &mut out,
        "tee height [mm]",
        c.tee_height_m * 1e3,
        Some(101.6),
        1,
    );
    outln!(out, "  candidates ({}):", d.candidates.len());
    for (k, c) in d.candidates.iter().enumerate() {
        let mark = if Some(k) == d.best { '*' } else { ' ' };
        let carry = c
            .shot
            .as_ref()
            .map_or("-".into(), |s| format!("{:.1} yd", s.carry_m / 0.9144));
        // Every rule the candidate breaks, by name (the text before the colon).
        let names: Vec<String> = c
            .broken
            .iter()
            .map(|r| {
                r.to_string()
                    .split(':')
                    .next()
                    .unwrap_or_default()
                    .to_string()
            })
            .collect();
        let why = if names.is_empty() {
            "ok".to_string()
        } else {
            names.join(", ")
        };
        outln!(
            out,
            "   {mark} {:.4} s  tee {:5.1} mm  carry {carry:>9}  {why}",
            c.impact_time_s,
            c.tee_height_m * 1e3
        );
    }
    out
}

/// swing.csv, impact.csv and flight.csv in `dir`, each written atomically.
fn write_outputs(
    dir: &Path,
    driver: &Driver,
    d: &Drive,
    opts: &DriveOptions,
) -> Result<(), Failure> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create the output directory {}", dir.display()))?;
    let res = &d.swing.result;
    let cols = csv_columns();
    let idx = cols
        .iter()
        .map(|(_, v)| {
            res.column(v)
                .ok_or_else(|| anyhow!("no variable `{v}` in the recorded swing"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let headers = cols.into_iter().map(|(h, _)| h).collect();
    write_csv(&dir.join("swing.csv"), res, &idx, Some(headers))?;
    if let Some(s) = d.winner().and_then(|c| c.shot.as_ref()) {
        let (_, traj) = driver.flight_model().trajectory(
            &s.launch,
            &opts.air,
            &driver.flight_model().params(),
            FLIGHT_INTERVAL,
        )?;
        let all: Vec<usize> = (0..traj.names.len()).collect();
        write_csv(&dir.join("flight.csv"), &traj, &all, None)?;
        let c = d.winner().map_or(0.0, |c| c.impact_time_s);
        let mut out = Output::create(&dir.join("impact.csv"))?;
        let mut sink = CsvSink::new(&mut out, None);
        let names: Vec<String> = [
            "ball_vx", "ball_vy", "ball_vz", "ball_wx", "ball_wy", "ball_wz",
        ]
        .map(String::from)
        .to_vec();
        sink.begin(&names)?;
        sink.row(c, &[0.0; 6])?;
        let l = &s.launch;
        let after = [l.velocity, l.spin].concat();
        sink.row(c, &after)?;
        sink.end()?;
        out.commit()?;
    }
    Ok(())
}

fn write_csv(
    path: &Path,
    res: &SimResult,
    cols: &[usize],
    headers: Option<Vec<String>>,
) -> Result<(), Failure> {
    let mut out = Output::create(path)?;
    let mut sink = CsvSink::new(&mut out, headers);
    let names: Vec<String> = cols.iter().map(|&j| res.names[j].clone()).collect();
    sink.begin(&names)?;
    let mut row = vec![0.0; cols.len()];
    for (&t, values) in res.times.iter().zip(&res.rows) {
        for (r, &j) in row.iter_mut().zip(cols) {
            *r = values[j];
        }
        sink.row(t, &row)?;
    }
    sink.end()?;
    out.commit()?;
    Ok(())
}
