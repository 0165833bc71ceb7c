//! `fairway simulate`.

use std::path::PathBuf;

use anyhow::{anyhow, Context};
use clap::Args;
use fairway::format::SimulationDefaults;
use fairway::pipeline::{compile_file_with, CompileOptions};
use fairway::sim::{
    simulate_into, CompiledModel, Discard, OutputTimes, ParamSet, RunSummary, SimOptions,
    SolverChoice, VarSelection,
};
use fairway::units::Dimension;

use super::output::{is_broken_pipe, summary, CsvSink, Output};
use super::recording::RecordArgs;
use super::validate::{self, file_value, quantity, Origin, ATOL, RTOL, SPAN};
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
    /// Linear solver of the integrator's Newton iteration: auto (from the Jacobian's size and
    /// structure), dense, band, sparse (KLU).
    #[arg(long)]
    linear_solver: Option<String>,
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
    /// Write the trajectory to this CSV file (header `time,<variables>`), streamed as the run
    /// goes; `-` writes it to standard output (the summary then goes to standard error).
    #[arg(long)]
    output: Option<PathBuf>,
    #[command(flatten)]
    record: RecordArgs,
    /// Print a JSON summary (final values, events, statistics) to stdout.
    #[arg(long)]
    json: bool,
}

fn usage(e: anyhow::Error) -> Failure {
    Failure::Usage(e)
}

/// Combines the model file's `[simulation]` defaults with the command line. Every value is
/// checked where it was given ([`validate`]): a bad option exits 2 naming it, a bad file value
/// exits 1 naming its file:line.
fn options(a: &SimulateArgs, d: &SimulationDefaults) -> Result<SimOptions, Failure> {
    let mut o = SimOptions::default();
    let time = Dimension::TIME;
    let opt = |text: &str, name: &'static str| quantity(text, &time, Origin::Option(name));
    let (mut start, mut end) = (None, None);
    if let Some(v) = &d.t_start {
        let (x, origin) = file_value(v, &time, "t_start")?;
        (o.t_start, start) = (x, Some(origin));
    }
    if let Some(v) = &d.t_end {
        let (x, origin) = file_value(v, &time, "t_end")?;
        (o.t_end, end) = (x, Some(origin));
    }
    validate::time_span((o.t_start, start), (o.t_end, end))?;
    let file_span = (o.t_start, o.t_end);
    if let Some(t) = &a.t_start {
        (o.t_start, start) = (opt(t, "--t-start")?, Some(Origin::Option("--t-start")));
    }
    if let Some(t) = &a.t_end {
        (o.t_end, end) = (opt(t, "--t-end")?, Some(Origin::Option("--t-end")));
    }
    validate::time_span((o.t_start, start), (o.t_end, end))?;
    if let Some(r) = &d.rtol {
        o.rtol = RTOL.check(r.value, Origin::File("rtol", &r.loc))?;
    }
    if let Some(r) = a.rtol {
        o.rtol = RTOL.check(r, Origin::Option("--rtol"))?;
    }
    if let Some(r) = &d.atol {
        o.atol = ATOL.check(r.value, Origin::File("atol", &r.loc))?;
    }
    if let Some(r) = a.atol {
        o.atol = ATOL.check(r, Origin::Option("--atol"))?;
    }
    for (name, tol) in &d.atol_of {
        ATOL.check(*tol, Origin::File("atol_of", &name.loc))?;
    }
    o.atol_of = d
        .atol_of
        .iter()
        .map(|(name, tol)| (name.value.clone(), *tol))
        .collect();
    o.output = OutputTimes::Interval((o.t_end - o.t_start) / 500.0);
    if let Some(v) = &d.output_interval {
        let (x, origin) = file_value(v, &time, "output_interval")?;
        o.output = OutputTimes::Interval(SPAN.check(x, origin)?);
    }
    if let Some(ts) = &d.output_times {
        let ts = ts
            .iter()
            .map(|v| file_value(v, &time, "output_times"))
            .collect::<Result<Vec<_>, _>>()?;
        // Checked against the file's own span: a shorter --t-end drops the later times.
        validate::output_times(&ts, file_span.0, file_span.1)?;
        o.output = OutputTimes::Times(ts.iter().map(|&(t, _)| t).collect());
    }
    if let Some(i) = &a.interval {
        let dt = opt(i, "--interval")?;
        o.output = OutputTimes::Interval(SPAN.check(dt, Origin::Option("--interval"))?);
    }
    if let Some(ts) = &a.times {
        let ts = ts
            .iter()
            .map(|t| Ok((opt(t, "--times")?, Origin::Option("--times"))))
            .collect::<Result<Vec<_>, Failure>>()?;
        validate::output_times(&ts, o.t_start, o.t_end)?;
        o.output = OutputTimes::Times(ts.iter().map(|&(t, _)| t).collect());
    }
    if let Some(on) = d.algebraic_error_test {
        o.algebraic_error_test = on;
    }
    if let Some(v) = &d.max_step {
        let (x, origin) = file_value(v, &time, "max_step")?;
        o.max_step = Some(SPAN.check(x, origin)?);
    }
    if let Some(m) = &a.max_step {
        let x = opt(m, "--max-step")?;
        o.max_step = Some(SPAN.check(x, Origin::Option("--max-step"))?);
    }
    step_settings(a, d, &mut o)?;
    if let Some(s) = &d.solver {
        o.solver = SolverChoice::parse(&s.value).ok_or_else(|| {
            Origin::File("solver", &s.loc).fail(format!(
                "unknown solver `{}` (auto, ida, cvode-bdf, cvode-adams)",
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
    if let Some(choice) = validate::linear_solver(a.linear_solver.as_deref())? {
        o.linear_solver = choice;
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
            return Err(Origin::File("max_num_steps", &m.loc)
                .fail(format!("must be at least 1 ({})", m.value)));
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
        let (x, origin) = file_value(v, &time, "initial_step")?;
        o.initial_step = Some(SPAN.check(x, origin)?);
    }
    if let Some(h) = &a.initial_step {
        let origin = Origin::Option("--initial-step");
        let x = quantity(h, &time, origin)?;
        o.initial_step = Some(SPAN.check(x, origin)?);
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
        let what = format!("--set {name} (unit {})", info.unit);
        let v = quantity(value, &info.dim, Origin::Option(&what))?;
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
    let (file, model) =
        compile_file_with(&loader(), &path, &opts).map_err(validate::model_failure)?;
    for w in &model.report().warnings {
        eprintln!("warning: {w}");
    }
    let mut opts = options(a, &file.simulation)?;
    let p = overrides(&model, &a.set)?.values();
    opts.vars = VarSelection::Ids(a.record.select(&model, VarSelection::StatesAndOutputs)?);
    opts.max_rows = a.record.max_output_rows;
    opts.allow_nonfinite = a.record.allow_nonfinite;
    a.record
        .check_rows(opts.output_rows(), "--interval, --times and --t-end")?;
    let (result, to_stdout) = match &a.output {
        Some(path) => {
            let mut out = Output::create(path)?;
            let run = simulate_into(&model, &p, &opts, &mut CsvSink::new(&mut out, None));
            let to_stdout = out.is_stdout();
            match run {
                Err(e) if to_stdout && is_broken_pipe(&e) => return Ok(()),
                Err(e) => return Err(e.into()),
                Ok(run) => {
                    out.commit()?;
                    (run, to_stdout)
                }
            }
        }
        None => (simulate_into(&model, &p, &opts, &mut Discard)?, false),
    };
    let text = report(a, &model, &result)?;
    if to_stdout {
        eprint!("{text}");
        Ok(())
    } else {
        emit(&text)
    }
}

/// The summary: JSON, or a line of counts and the final values.
fn report(a: &SimulateArgs, model: &CompiledModel, result: &RunSummary) -> Result<String, Failure> {
    let mut out = String::new();
    if a.json {
        let s = serde_json::to_string_pretty(&summary(model, result))
            .context("cannot print the summary")?;
        outln!(out, "{s}");
    } else {
        outln!(
            out,
            "simulated `{}` with {} to t = {} s: {} steps, {} residual evaluations, {} events, \
             {} restarts ({} switches integrated through)",
            model.name(),
            result.solver,
            result.t_final,
            result.stats.steps,
            result.stats.residual_evals,
            result.events.len(),
            result.restarts.restarts,
            result.restarts.continued
        );
        for (n, v) in result.all_names.iter().zip(&result.final_values) {
            outln!(out, "  {n} = {v}");
        }
    }
    Ok(out)
}
