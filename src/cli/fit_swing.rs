//! `fairway fit-swing`: calibrate the golfer's unpublished [P] parameters so that the paper's
//! Table-1 swing reproduces the paper's outcome (impact 0.968 s, 164 km/h, 3:1 tempo, the
//! lowest point within a 4 in tee's reach) under the drive's ground and sidespin rules, with
//! the flexible club by default, and print the residuals before and after.
//!
//! The procedure is `fairway::golf::swing_calibrate`; docs/golf-model.md ("Calibration against
//! the paper's swing") shows this command's output and the values committed to
//! models/golf/golfer.toml.

use clap::Args;
use fairway::golf::swing::{self, SwingModel};
use fairway::golf::swing_calibrate::{
    self as cal, Fit, FitSettings, Residuals, SwingCalibration, SwingOutcome, N_PARAMS, PARAMETERS,
};
use serde_json::{json, Value};

use super::fit_aero::interrupted;
use super::progress::Progress;
use super::{emit, interrupt, outln, stop_reason, Failure};

/// Arguments of `fairway fit-swing`.
#[derive(Debug, Args)]
pub struct FitSwingArgs {
    /// Print JSON instead of tables.
    #[arg(long)]
    json: bool,
    /// Swings the BOBYQA polish may simulate (each about 8 s with the flexible club, 0.5 s with
    /// the rigid one, in a release build); 0 skips the polish (not both budgets 0: use
    /// --no-fit).
    #[arg(long, default_value_t = FitSettings::default().local_evals)]
    evals: u32,
    /// Swings of an optional global CRS2-LM pass before the polish (default 0: none).
    #[arg(long, default_value_t = FitSettings::default().global_evals)]
    global_evals: u32,
    /// Do not fit: only score the values committed in models/golf/golfer.toml.
    #[arg(long)]
    no_fit: bool,
    /// Start from the committed values (a polish) instead of the pre-calibration proposals
    /// (the default start, which reproduces the committed values).
    #[arg(long)]
    start_committed: bool,
    /// Club model file the golfer swings (as `fairway swing --club`). Default: the built-in
    /// flexible club, models/golf/club_flexible.toml, the paper's club, with which the
    /// committed values were fitted.
    #[arg(long)]
    club: Option<std::path::PathBuf>,
}

/// Runs `fairway fit-swing`.
pub fn run(a: &FitSwingArgs) -> Result<(), Failure> {
    let _stop_on_ctrl_c = interrupt::Cooperative::begin();
    super::validate::budgets(
        &[("--evals", a.evals), ("--global-evals", a.global_evals)],
        a.no_fit,
    )?;
    let settings = FitSettings {
        local_evals: a.evals,
        global_evals: a.global_evals,
        ..FitSettings::default()
    };
    let model = match &a.club {
        Some(club) => SwingModel::new(None, Some(club))?,
        None => SwingModel::builtin_flexible()?,
    };
    let calibration = SwingCalibration::new(model, swing::table1()?)?;
    let committed = calibration.committed();
    let before = calibration.evaluate(&committed)?;
    let fit = if a.no_fit {
        None
    } else {
        let start = if a.start_committed {
            committed
        } else {
            cal::PRE_CALIBRATION_START
        };
        let budget = 1 + u64::from(a.evals) + u64::from(a.global_evals);
        let mut progress = Progress::new("fit-swing", budget, interrupt::requested);
        let f = calibration.fit_controlled(&cal::clamp(&start), &settings, |e| progress.observe(e));
        progress.finish();
        let f = f?;
        let after = calibration.evaluate(&f.values)?;
        Some((f, after))
    };
    let text = if a.json {
        let v = json_report(&committed, &before, fit.as_ref(), &settings);
        format!("{}\n", serde_json::to_string_pretty(&v)?)
    } else {
        text_report(&committed, &before, fit.as_ref(), &settings)
    };
    emit(&text)?;
    match &fit {
        Some((f, _)) if f.search.interrupted() => Err(interrupted(f.search.evaluations)),
        _ => Ok(()),
    }
}

/// A value in the unit the docs use (degrees for angles, ms for τ_act, mm for heights).
fn shown(name: &str, v: f64) -> (f64, &'static str) {
    match name {
        "spine_tilt" => (v.to_degrees(), "deg"),
        "tau_act" => (v * 1e3, "ms"),
        "sole_clearance" => (v * 1e3, "mm"),
        "pas_arm_lim" | "pas_trunk_lim" => (v.to_degrees(), "deg"),
        "Gamma" => (v, ""),
        n if n.starts_with("wmax") => (v, "rad/s"),
        _ => (v, "N*m"),
    }
}

fn text_report(
    committed: &[f64; N_PARAMS],
    before: &SwingOutcome,
    fit: Option<&(Fit, SwingOutcome)>,
    settings: &FitSettings,
) -> String {
    let s = &settings.sigmas;
    let mut out = String::new();
    outln!(
        out,
        "objective: ((v_imp - 164 km/h)/{} m/s)^2 + ((t_imp - 0.968 s)/{} s)^2 + ((tempo - 3)/{})^2 \
         + (lowest point above 101.6 mm / {} m)^2 + (ground strike deeper than 1 mm / {} m)^2 \
         + ((face angle - club path) / {} deg)^2 + (joint-range excess / {} deg)^2",
        s.speed_mps,
        s.time_s,
        s.tempo,
        s.height_m,
        s.ground_m,
        s.face_deg,
        s.range_deg
    );
    outln!(
        out,
        "impact: the face centre rising through 101.6 mm after its lowest point\n"
    );
    outln!(
        out,
        "  {:<15} {:>10} {:>10}   bounds",
        "parameter",
        "committed",
        "this fit"
    );
    for (i, p) in PARAMETERS.iter().enumerate() {
        let (c, unit) = shown(p.name, committed[i]);
        let f = fit.map_or_else(
            || "-".to_string(),
            |(f, _)| format!("{:.4}", shown(p.name, f.values[i]).0),
        );
        // Bounds to 4 decimals without trailing zeros (the arm's 1.1 rad shows as 63.0254 deg).
        let round = |x: f64| (x * 1e4).round() / 1e4;
        let lo = round(shown(p.name, p.lower).0);
        let hi = round(shown(p.name, p.upper).0);
        outln!(
            out,
            "  {:<15} {:>10.4} {:>10}   [{lo}, {hi}] {unit}",
            p.name,
            c,
            f
        );
    }
    if let Some((f, _)) = fit {
        outln!(
            out,
            "  objective {:.4} -> {:.4}, {} swings, {:.1} s; stop: {} / {}",
            f.search.start_value,
            f.objective,
            f.search.evaluations,
            f.search.seconds,
            stop_reason(f.search.global.stop),
            stop_reason(f.search.local.stop)
        );
        outln!(out, "  full precision (SI, for models/golf/golfer.toml):");
        for (p, v) in PARAMETERS.iter().zip(&f.values) {
            outln!(out, "    {} = {v:e}", p.name);
        }
    }
    let mut cols: Vec<(&str, &SwingOutcome)> = vec![("committed", before)];
    if let Some((_, after)) = fit {
        cols.push(("this fit", after));
    }
    outln!(
        out,
        "\n  {:<34} {:>11} {:>11} {:>11}",
        "quantity",
        cols[0].0,
        cols.get(1).map_or("", |c| c.0),
        "paper"
    );
    let row = |out: &mut String, name: &str, f: &dyn Fn(&SwingOutcome) -> String, paper: &str| {
        let second = cols.get(1).map_or(String::new(), |c| f(c.1));
        outln!(
            out,
            "  {:<34} {:>11} {:>11} {:>11}",
            name,
            f(cols[0].1),
            second,
            paper
        );
    };
    row(
        &mut out,
        "impact time, s",
        &|o| format!("{:.4}", o.impact_time_s),
        "0.968",
    );
    row(
        &mut out,
        "clubhead speed at impact, km/h",
        &|o| format!("{:.1}", o.impact_speed_mps * 3.6),
        "164",
    );
    row(
        &mut out,
        "tempo (top : top to impact)",
        &|o| format!("{:.3}", o.tempo),
        "3",
    );
    row(
        &mut out,
        "top of backswing, s",
        &|o| format!("{:.4}", o.top_s),
        "-",
    );
    row(
        &mut out,
        "lowest point, s",
        &|o| format!("{:.4}", o.lowest_time_s),
        "-",
    );
    row(
        &mut out,
        "lowest point height, mm",
        &|o| format!("{:.1}", o.lowest_height_m * 1e3),
        "<= 101.6",
    );
    row(
        &mut out,
        "deepest ground strike, mm (- clear)",
        &|o| format!("{:+.1}", o.ground_depth_m * 1e3),
        "(<= 1)",
    );
    row(
        &mut out,
        "face angle at impact, deg",
        &|o| format!("{:+.1}", o.face_angle_deg),
        "-",
    );
    row(
        &mut out,
        "club path at impact, deg",
        &|o| format!("{:+.1}", o.club_path_deg),
        "-",
    );
    row(
        &mut out,
        "attack angle at impact, deg",
        &|o| format!("{:+.1}", o.attack_angle_deg),
        "+11.9",
    );
    row(
        &mut out,
        "peak clubhead speed, km/h",
        &|o| format!("{:.1}", o.peak_speed_mps * 3.6),
        "-",
    );
    row(
        &mut out,
        "lowest point in the takeaway, mm",
        &|o| format!("{:.1}", o.takeaway_min_height_m * 1e3),
        "-",
    );
    row(
        &mut out,
        "joint-range excess to impact, deg",
        &|o| format!("{:.2}", o.range_excess_deg),
        "0",
    );
    row(
        &mut out,
        "head reaches the tee height",
        &|o| o.on_tee.to_string(),
        "yes",
    );
    outln!(
        out,
        "\n  residuals / sigma: {:<15} {:>11} {:>11}",
        "",
        "committed",
        "this fit"
    );
    let res: Vec<Residuals> = cols.iter().map(|c| Residuals::of(c.1, s)).collect();
    let rrow = |out: &mut String, name: &str, f: &dyn Fn(&Residuals) -> f64| {
        let second = res
            .get(1)
            .map_or(String::new(), |r| format!("{:+.3}", f(r)));
        outln!(out, "  {:<34} {:>+11.3} {:>11}", name, f(&res[0]), second);
    };
    rrow(&mut out, "speed", &|r| r.speed);
    rrow(&mut out, "time", &|r| r.time);
    rrow(&mut out, "tempo", &|r| r.tempo);
    rrow(&mut out, "lowest-point height", &|r| r.height);
    rrow(&mut out, "ground", &|r| r.ground);
    rrow(&mut out, "face to path", &|r| r.face);
    rrow(&mut out, "joint ranges", &|r| r.range);
    rrow(&mut out, "objective", &|r| r.objective());
    out
}

fn json_report(
    committed: &[f64; N_PARAMS],
    before: &SwingOutcome,
    fit: Option<&(Fit, SwingOutcome)>,
    settings: &FitSettings,
) -> Value {
    let params = |v: &[f64; N_PARAMS]| -> Value {
        PARAMETERS
            .iter()
            .zip(v)
            .map(|(p, x)| (p.name.to_string(), json!(x)))
            .collect::<serde_json::Map<_, _>>()
            .into()
    };
    let s = &settings.sigmas;
    json!({
        "settings": settings,
        "targets": {
            "impact_speed_mps": cal::TARGET_IMPACT_SPEED_MPS,
            "impact_time_s": cal::TARGET_IMPACT_TIME_S,
            "tempo": cal::TARGET_TEMPO,
            "tee_reach_m": cal::TEE_REACH_M,
        },
        "bounds": PARAMETERS,
        "committed": {
            "values": params(committed),
            "outcome": before,
            "residuals": Residuals::of(before, s),
            "objective": Residuals::of(before, s).objective(),
        },
        "fit": fit.map(|(f, after)| json!({
            "values": params(&f.values),
            "outcome": after,
            "residuals": Residuals::of(after, s),
            "objective": f.objective,
            "start_objective": f.search.start_value,
            "evaluations": f.search.evaluations,
            "status": [stop_reason(f.search.global.stop), stop_reason(f.search.local.stop)],
            "seconds": f.search.seconds,
        })),
    })
}
