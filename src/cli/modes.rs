//! `fairway modes`: linearize a model at its initial point (or after simulating to `--at T`)
//! and print its modes (natural frequency, damping ratio, eigenvalue, dominant states); see
//! `fairway::sim::linearize` and docs/linear-analysis.md.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use fairway::format::SimulationDefaults;
use fairway::pipeline::{compile_file_with, CompileOptions};
use fairway::sim::linearize::{linearize_after, linearize_at_start};
use fairway::sim::{Linearization, Mode, SimOptions};
use fairway::units::Dimension;
use serde_json::json;

use super::simulate::overrides;
use super::validate::{self, file_value, quantity, Origin, ATOL, RTOL};
use super::{emit, loader, model_path, outln, Failure};

/// Arguments of `fairway modes`.
#[derive(Debug, Args)]
pub struct ModesArgs {
    /// Model file (TOML). Default: the built-in RLC circuit.
    model: Option<PathBuf>,
    /// Component type to analyse (default: the file's `model` key).
    #[arg(long = "model")]
    root: Option<String>,
    /// Simulate to this time first and linearize about the state reached (default: linearize
    /// at the start, after consistent initialisation). Tolerances: the file's `[simulation]`.
    #[arg(long, allow_negative_numbers = true)]
    at: Option<String>,
    /// Linear solver of the integrator's Newton iteration: auto (from the Jacobian's size and
    /// structure), dense, band, sparse (KLU); for the simulation of `--at` (the
    /// linearization itself is dense).
    #[arg(long)]
    linear_solver: Option<String>,
    /// Set a parameter: `--set k=100N/m` (repeatable; dependent parameters follow).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Print the modes as JSON.
    #[arg(long)]
    json: bool,
}

/// The start time and, for `--at`, the simulation settings, from the file's `[simulation]`
/// section and the command line (each value checked where it was written).
fn settings(a: &ModesArgs, d: &SimulationDefaults) -> Result<(f64, Option<SimOptions>), Failure> {
    // Checked before anything else, with or without `--at`.
    let linear_solver = validate::linear_solver(a.linear_solver.as_deref())?;
    let time = Dimension::TIME;
    let mut o = SimOptions::default();
    let mut start = None;
    if let Some(v) = &d.t_start {
        let (x, origin) = file_value(v, &time, "t_start")?;
        (o.t_start, start) = (x, Some(origin));
    }
    let Some(at) = &a.at else {
        return Ok((o.t_start, None));
    };
    o.t_end = quantity(at, &time, Origin::Option("--at"))?;
    if o.t_end <= o.t_start {
        let from = match start {
            Some(Origin::File(_, loc)) => format!("the file's t_start, {loc}"),
            _ => "the default".to_string(),
        };
        return Err(Origin::Option("--at").fail(format!(
            "{} s must be after the start time ({} s, {from})",
            o.t_end, o.t_start
        )));
    }
    if let Some(r) = &d.rtol {
        o.rtol = RTOL.check(r.value, Origin::File("rtol", &r.loc))?;
    }
    if let Some(r) = &d.atol {
        o.atol = ATOL.check(r.value, Origin::File("atol", &r.loc))?;
    }
    if let Some(choice) = linear_solver {
        o.linear_solver = choice;
    }
    Ok((o.t_start, Some(o)))
}

/// Runs `fairway modes`.
pub fn run(a: &ModesArgs) -> Result<(), Failure> {
    let path = model_path(&a.model);
    let opts = CompileOptions {
        root: a.root.clone(),
        ..CompileOptions::default()
    };
    let (file, model) =
        compile_file_with(&loader(), &path, &opts).map_err(validate::model_failure)?;
    for w in &model.report().warnings {
        eprintln!("warning: {w}");
    }
    let (t0, sim) = settings(a, &file.simulation)?;
    let p = overrides(&model, &a.set)?.values();
    let lin = match &sim {
        None => linearize_at_start(&model, &p, t0),
        Some(o) => linearize_after(&model, &p, o),
    }
    .with_context(|| format!("cannot linearize `{}`", model.name()))?;
    let modes = lin.modes()?;
    let text = if a.json {
        let s = serde_json::to_string_pretty(&to_json(model.name(), &lin, &modes))
            .context("cannot print the modes")?;
        format!("{s}\n")
    } else {
        table(model.name(), &lin, &modes)
    };
    emit(&text)
}

/// The JSON document: the point, then one object per mode (units in the keys).
fn to_json(name: &str, lin: &Linearization, modes: &[Mode]) -> serde_json::Value {
    let modes: Vec<_> = modes
        .iter()
        .map(|m| {
            json!({
                "frequency_hz": m.frequency_hz,
                "damping_ratio": m.damping_ratio,
                "eigenvalue_re_per_s": m.re,
                "eigenvalue_im_rad_per_s": m.im,
                "rigid": m.rigid,
                "dominant_states": m.dominant_states.iter()
                    .map(|(s, w)| json!({ "state": s, "relative_magnitude": w }))
                    .collect::<Vec<_>>(),
            })
        })
        .collect();
    json!({
        "model": name,
        "time_s": lin.t,
        "states": lin.state_names,
        "modes": modes,
    })
}

/// The text report: one line per mode.
fn table(name: &str, lin: &Linearization, modes: &[Mode]) -> String {
    let mut out = String::new();
    outln!(
        out,
        "modes of `{name}` linearized at t = {} s ({} states):",
        lin.t,
        lin.n_states()
    );
    outln!(
        out,
        "  {:>3}  {:>14}  {:>10}  {:>28}  dominant states",
        "#",
        "frequency Hz",
        "damping",
        "eigenvalue 1/s"
    );
    if modes.is_empty() {
        outln!(
            out,
            "  (no states: every unknown is algebraic, nothing oscillates)"
        );
    }
    for (k, m) in modes.iter().enumerate() {
        let zeta = match m.damping_ratio {
            Some(z) => format!("{z:.6}"),
            None => "rigid".to_string(),
        };
        // `+ 0.0` prints the -0 of a zero eigenvalue as 0.
        let re = m.re + 0.0;
        let lambda = if m.im == 0.0 {
            format!("{re:.6e}")
        } else {
            format!("{re:.6e} ± {:.6e}i", m.im)
        };
        let states: Vec<String> = m
            .dominant_states
            .iter()
            .map(|(s, w)| format!("{s} ({w:.2})"))
            .collect();
        outln!(
            out,
            "  {:>3}  {:>14.6}  {zeta:>10}  {lambda:>28}  {}",
            k + 1,
            m.frequency_hz,
            states.join(", ")
        );
    }
    out
}
