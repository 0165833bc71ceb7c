//! `fairway simulate`.

use std::path::PathBuf;

use anyhow::{anyhow, Context};
use clap::Args;
use fairway::format::SimulationDefaults;
use fairway::model::Value;
use fairway::pipeline::{compile_file_with, CompileOptions};
use fairway::sim::{simulate, CompiledModel, OutputTimes, ParamSet, SimOptions, SolverChoice};
use fairway::units::{quantity_in, Dimension};

use super::output::{csv, summary, write_atomic};
use super::{emit, loader, model_path, outln, redeclarations, Failure};

/// Arguments of `fairway simulate`. Quantities accept units (`2s`, `10 ms`); a bare number
/// means SI.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Model file (TOML). Default: the built-in RLC circuit.
    model: Option<PathBuf>,
    /// Component type to simulate (default: the file's `model` key).
    #[arg(long = "model")]
    root: Option<String>,
    /// Start time (default: the file's, else 0).
    #[arg(long, allow_negative_numbers = true)]
    t_start: Option<String>,
    /// Stop time (default: the file's, else 1 s).
    #[arg(long, allow_negative_numbers = true)]
    t_end: Option<String>,
    /// Relative tolerance (default: the file's, else 1e-6).
    #[arg(long, allow_negative_numbers = true)]
    rtol: Option<f64>,
    /// Absolute tolerance (default: the file's, else 1e-8).
    #[arg(long, allow_negative_numbers = true)]
    atol: Option<f64>,
    /// Output times, comma separated (default: the file's, else 500 intervals).
    #[arg(long, value_delimiter = ',')]
    times: Option<Vec<String>>,
    /// Output interval.
    #[arg(long, conflicts_with = "times")]
    interval: Option<String>,
    /// Integrator: auto, ida, cvode-bdf, cvode-adams.
    #[arg(long)]
    solver: Option<String>,
    /// Largest integrator step (default: the file's, else unbounded).
    #[arg(long)]
    max_step: Option<String>,
    /// Internal step budget of the integrator between two output times (default: the file's
    /// `max_num_steps`, else 100000).
    #[arg(long, allow_negative_numbers = true)]
    max_steps: Option<i64>,
    /// First integrator step (default: the file's, else the integrator's estimate).
    #[arg(long, allow_negative_numbers = true)]
    initial_step: Option<String>,
    /// Give a sub-component instance another component type: `--redeclare ball=GolfBallLyu2018`
    /// (repeatable).
    #[arg(long = "redeclare", value_name = "INSTANCE=TYPE")]
    redeclare: Vec<String>,
    /// Set a parameter: `--set R.R=100ohm` (repeatable; dependent parameters follow).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Write the trajectory to this CSV file (header `time,<variables>`).
    #[arg(long)]
    output: Option<PathBuf>,
    /// Print a JSON summary (final values, events, statistics) to stdout.
    #[arg(long)]
    json: bool,
}

fn usage(e: anyhow::Error) -> Failure {
    Failure::Usage(e)
}

/// A quantity from the command line (`what` names the option) or the model file.
fn quantity(text: &str, dim: &Dimension, what: &str) -> Result<f64, Failure> {
    let v = quantity_in(text, dim).map_err(|e| usage(anyhow!("{what}: {e}")))?;
    if !v.is_finite() {
        return Err(usage(anyhow!("{what}: `{text}` is not finite")));
    }
    Ok(v)
}

fn file_value(v: &Value, dim: &Dimension, what: &str) -> Result<f64, Failure> {
    match v {
        Value::Number(x) => Ok(*x),
        Value::Text(t) => {
            quantity_in(&t.text, dim).map_err(|e| Failure::Run(anyhow!("{}: {what}: {e}", t.loc)))
        }
    }
}

/// Combines the model file's `[simulation]` defaults with the command line.
fn options(a: &SimulateArgs, d: &SimulationDefaults) -> Result<SimOptions, Failure> {
    let mut o = SimOptions::default();
    let time = Dimension::TIME;
    if let Some(v) = &d.t_start {
        o.t_start = file_value(v, &time, "t_start")?;
    }
    if let Some(v) = &d.t_end {
        o.t_end = file_value(v, &time, "t_end")?;
    }
    if let Some(t) = &a.t_start {
        o.t_start = quantity(t, &time, "--t-start")?;
    }
    if let Some(t) = &a.t_end {
        o.t_end = quantity(t, &time, "--t-end")?;
    }
    o.rtol = a
        .rtol
        .or(d.rtol.as_ref().map(|r| r.value))
        .unwrap_or(o.rtol);
    o.atol = a
        .atol
        .or(d.atol.as_ref().map(|r| r.value))
        .unwrap_or(o.atol);
    o.atol_of = d
        .atol_of
        .iter()
        .map(|(name, tol)| (name.value.clone(), *tol))
        .collect();
    o.output = OutputTimes::Interval((o.t_end - o.t_start) / 500.0);
    if let Some(v) = &d.output_interval {
        o.output = OutputTimes::Interval(file_value(v, &time, "output_interval")?);
    }
    if let Some(ts) = &d.output_times {
        let ts: Result<Vec<f64>, Failure> = ts
            .iter()
            .map(|v| file_value(v, &time, "output_times"))
            .collect();
        o.output = OutputTimes::Times(ts?);
    }
    if let Some(i) = &a.interval {
        o.output = OutputTimes::Interval(quantity(i, &time, "--interval")?);
    }
    if let Some(ts) = &a.times {
        let ts: Result<Vec<f64>, Failure> =
            ts.iter().map(|t| quantity(t, &time, "--times")).collect();
        o.output = OutputTimes::Times(ts?);
    }
    if let Some(on) = d.algebraic_error_test {
        o.algebraic_error_test = on;
    }
    if let Some(v) = &d.max_step {
        o.max_step = Some(file_value(v, &time, "max_step")?);
    }
    if let Some(m) = &a.max_step {
        o.max_step = Some(quantity(m, &time, "--max-step")?);
    }
    step_settings(a, d, &mut o)?;
    if let Some(s) = &d.solver {
        o.solver = SolverChoice::parse(&s.value).ok_or_else(|| {
            Failure::Run(anyhow!(
                "{}: unknown solver `{}` (auto, ida, cvode-bdf, cvode-adams)",
                s.loc,
                s.value
            ))
        })?;
    }
    if let Some(s) = &a.solver {
        o.solver = SolverChoice::parse(s).ok_or_else(|| {
            usage(anyhow!(
                "--solver: unknown solver `{s}` (auto, ida, cvode-bdf, cvode-adams)"
            ))
        })?;
    }
    // Command-line values the simulator would reject are usage errors (exit 2), not run errors.
    // (Quantities from the command line are finite, so `<=` covers every bad pair.)
    if (a.t_start.is_some() || a.t_end.is_some()) && o.t_end <= o.t_start {
        let what = if a.t_end.is_some() {
            "--t-end"
        } else {
            "--t-start"
        };
        return Err(usage(anyhow!(
            "{what}: the stop time ({} s) must be after the start time ({} s)",
            o.t_end,
            o.t_start
        )));
    }
    for (what, v) in [("--rtol", a.rtol), ("--atol", a.atol)] {
        if let Some(v) = v.filter(|v| *v <= 0.0 || !v.is_finite()) {
            return Err(usage(anyhow!("{what}: must be positive and finite ({v})")));
        }
    }
    Ok(o)
}

/// The step budget and the first step, from the file's `[simulation]` and the command line,
/// each checked where it was written (a bad command-line value is a usage error).
fn step_settings(
    a: &SimulateArgs,
    d: &SimulationDefaults,
    o: &mut SimOptions,
) -> Result<(), Failure> {
    let time = Dimension::TIME;
    if let Some(m) = &d.max_num_steps {
        if m.value < 1 {
            return Err(Failure::Run(anyhow!(
                "{}: max_num_steps must be at least 1 ({})",
                m.loc,
                m.value
            )));
        }
        o.max_steps = m.value;
    }
    if let Some(m) = a.max_steps {
        if m < 1 {
            return Err(usage(anyhow!("--max-steps: must be at least 1 ({m})")));
        }
        o.max_steps = m;
    }
    if let Some(v) = &d.initial_step {
        o.initial_step = Some(file_value(v, &time, "initial_step")?);
    }
    if let Some(h) = &a.initial_step {
        o.initial_step = Some(quantity(h, &time, "--initial-step")?);
    }
    for (what, h, given) in [
        ("--max-step", o.max_step, a.max_step.is_some()),
        ("--initial-step", o.initial_step, a.initial_step.is_some()),
    ] {
        if let Some(h) = h.filter(|h| given && *h <= 0.0) {
            return Err(usage(anyhow!("{what}: must be positive ({h} s)")));
        }
    }
    Ok(())
}

/// Parses `--set NAME=VALUE` against the model's parameters.
pub(super) fn overrides<'m>(
    model: &'m CompiledModel,
    sets: &[String],
) -> Result<ParamSet<'m>, Failure> {
    let mut out = model.param_set();
    for s in sets {
        let (name, value) = s
            .split_once('=')
            .ok_or_else(|| usage(anyhow!("--set `{s}`: expected NAME=VALUE")))?;
        let name = name.trim();
        let k = out.id(name).map_err(|e| usage(anyhow!("--set: {e}")))?;
        let info = &model.params()[k];
        let v = quantity(
            value.trim(),
            &info.dim,
            &format!("--set {name} (unit {})", info.unit),
        )?;
        out.set(k, v).map_err(|e| usage(anyhow!("--set: {e}")))?;
    }
    Ok(out)
}

/// Runs `fairway simulate`.
pub fn run(a: &SimulateArgs) -> Result<(), Failure> {
    let path = model_path(&a.model);
    let opts = CompileOptions {
        root: a.root.clone(),
        redeclare: redeclarations(&a.redeclare)?,
        ..CompileOptions::default()
    };
    let (file, model) = compile_file_with(&loader(), &path, &opts)?;
    for w in &model.report().warnings {
        eprintln!("warning: {w}");
    }
    let opts = options(a, &file.simulation)?;
    let p = overrides(&model, &a.set)?.values();
    let result = simulate(&model, &p, &opts)?;
    if let Some(out) = &a.output {
        write_atomic(out, csv(&result).as_bytes())?;
    }
    let mut out = String::new();
    if a.json {
        let s = serde_json::to_string_pretty(&summary(&model, &result))
            .context("cannot print the summary")?;
        outln!(out, "{s}");
    } else {
        outln!(
            out,
            "simulated `{}` with {} to t = {} s: {} steps, {} residual evaluations, {} events",
            model.name(),
            result.solver,
            result.times.last().copied().unwrap_or(opts.t_start),
            result.stats.steps,
            result.stats.residual_evals,
            result.events.len()
        );
        if let Some(row) = result.rows.last() {
            for (n, v) in result.names.iter().zip(row) {
                outln!(out, "  {n} = {v}");
            }
        }
    }
    emit(&out)
}
