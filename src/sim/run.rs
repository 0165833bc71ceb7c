//! The simulation loop: start values → consistent initialisation → integrate from output time to
//! output time, handling events (record, re-initialise, restart, or stop) on the way.

use fairway_solver::{
    Atol, CvodeOptions, Ida, IdaOptions, Method, NonlinearSolver, SolverError, StepOutcome,
    Tolerances,
};

use super::adapter::{DaeAdapter, Integrator};
use super::error::SimError;
use super::events::{EventHandler, Flow, LoopError};
use super::fault;
use super::model::CompiledModel;
use super::options::{OptionsError, OutputSchedule, OutputTimes, SimOptions, SolverChoice};
use super::record::{MemorySink, Recorder, RunSummary, Sink};
use super::result::SimResult;
use super::session::{Integrators, Session};
use crate::eval::Compiled;

/// Simulates `model` with parameter vector `p` (see [`CompiledModel::default_parameters`] and
/// [`ParamSet`](super::ParamSet)), keeping the recorded rows in memory.
pub fn simulate(
    model: &CompiledModel,
    p: &[f64],
    opts: &SimOptions,
) -> Result<SimResult, SimError> {
    Session::new(model).simulate(p, opts)
}

/// Simulates `model` with parameter vector `p`, handing each recorded row to `sink` as the
/// integration goes (nothing grows with the number of rows but what the sink keeps).
pub fn simulate_into(
    model: &CompiledModel,
    p: &[f64],
    opts: &SimOptions,
    sink: &mut dyn Sink,
) -> Result<RunSummary, SimError> {
    Session::new(model).simulate_into(p, opts, sink)
}

/// Like [`simulate`], but starting from given values of some integrator unknowns: each
/// `(slot name, value)` of `start` replaces the model's start value of that unknown before the
/// consistent initialisation (which then adjusts only the algebraic unknowns and the
/// derivatives). This continues a run from a recorded state, e.g. a swing at the instant a ball
/// is placed on the face (golf::drive). An unknown name is [`OptionsError::UnknownStart`].
pub fn simulate_from(
    model: &CompiledModel,
    p: &[f64],
    start: &[(String, f64)],
    opts: &SimOptions,
) -> Result<SimResult, SimError> {
    Session::new(model).simulate_from(p, start, opts)
}

/// [`simulate_from`] streaming into `sink` (as [`simulate_into`]).
pub fn simulate_from_into(
    model: &CompiledModel,
    p: &[f64],
    start: &[(String, f64)],
    opts: &SimOptions,
    sink: &mut dyn Sink,
) -> Result<RunSummary, SimError> {
    Session::new(model).simulate_from_into(p, start, opts, sink)
}

/// The rows a [`MemorySink`] kept and the summary of their run, as one result.
pub(super) fn memory_result(sink: MemorySink, run: RunSummary) -> SimResult {
    SimResult {
        names: sink.names,
        times: sink.times,
        rows: sink.rows,
        events: run.events,
        stats: run.stats,
        restarts: run.restarts,
        solver: run.solver,
        stopped_by: run.stopped_by,
    }
}

/// One run of `model` (the body of every `simulate*`), on an integrator of `integrators`: the
/// one they hold if it can serve the run, else a new one they keep for the next.
pub(super) fn run<'m>(
    model: &'m CompiledModel,
    integrators: &mut Integrators<'m>,
    p: &[f64],
    start: &[(String, f64)],
    opts: &SimOptions,
    sink: &mut dyn Sink,
) -> Result<RunSummary, SimError> {
    if let Some(e) = fault::parameter_error(model.sources(), p) {
        return Err(e);
    }
    validate(model, p, opts)?;
    let mut y0 = model.start_values(p);
    override_start(model, start, &mut y0)?;
    let mut rec = Recorder::new(model, opts, sink)?;
    if let Some((k, &v)) = model.slots().ids().zip(&y0).find(|(_, v)| !v.is_finite()) {
        return Err(fault::start_error(model, p, k, v));
    }
    // The evaluators' parameters: the model's, then the discrete values (`sim::events`).
    let p = &model.evaluator_parameters(p);
    let times = OutputSchedule::new(opts);
    let first_out = times.current().unwrap_or(opts.t_end);
    let solver_err = |source: SolverError| SimError::Solver {
        model: model.name().to_string(),
        source,
    };
    let t0 = opts.t_start;
    let choice = match opts.solver {
        SolverChoice::Auto if model.ode().is_some() => SolverChoice::CvodeBdf,
        SolverChoice::Auto => SolverChoice::Ida,
        other => other,
    };
    let tol = Tolerances {
        rtol: opts.rtol,
        atol: absolute_tolerances(model, opts)?,
    };
    let run = match choice {
        SolverChoice::Ida | SolverChoice::Auto => {
            let yp0 = vec![0.0; y0.len()];
            let o = integrator_options(model.dae(), opts, tol);
            let ida = integrators
                .ida(model.dae(), p, t0, &y0, &yp0, &o)
                .map_err(solver_err)?;
            initialise_ida(model, ida, opts, first_out)
                .map_err(LoopError::Solver)
                .and_then(|()| run_loop(model, ida, opts, times, &mut rec, "ida"))
                .map_err(|e| e.into_sim_error(model, ida, opts))
        }
        SolverChoice::CvodeBdf | SolverChoice::CvodeAdams => {
            let Some(ode) = model.ode() else {
                return Err(SimError::NotAnOde(model.name().to_string()));
            };
            let (method, name) = if choice == SolverChoice::CvodeAdams {
                (Method::Adams, "cvode-adams")
            } else {
                (Method::Bdf, "cvode-bdf")
            };
            let mut o = CvodeOptions::from_ida(method, integrator_options(ode, opts, tol));
            if method == Method::Adams {
                // Adams is chosen for non-stiff problems, where the corrector converges by plain
                // iteration: no Jacobian, no factorisation (the ball flight: see
                // docs/performance.md, "Ball flight").
                o.nonlinear_solver = NonlinearSolver::FixedPoint {
                    acceleration: ADAMS_ANDERSON_DEPTH,
                };
            }
            let cv = integrators.cvode(ode, p, t0, &y0, &o).map_err(solver_err)?;
            run_loop(model, cv, opts, times, &mut rec, name)
                .map_err(|e| e.into_sim_error(model, cv, opts))
        }
    };
    let mut run = run?;
    (run.final_values, run.t_final, run.rows) = rec.finish()?;
    Ok(run)
}

/// Anderson acceleration depth of the fixed-point iteration of CVODE Adams runs.
const ADAMS_ANDERSON_DEPTH: u32 = 0;

/// The settings both integrators get from the simulation options (CVODE adds its method): the
/// one place for a setting that applies to either, such as a linear-solver choice.
///
/// One root function per continuous condition of the evaluator that integrates (the DAE's or the
/// ODE's tapes number them).
fn integrator_options<K>(
    evaluator: &Compiled<K>,
    opts: &SimOptions,
    tol: Tolerances,
) -> IdaOptions {
    // Both ways at first; the event handler sets each condition's direction (`sim::events`).
    let directions = vec![0; evaluator.n_roots()];
    let linear_solver = opts
        .linear_solver
        .resolve(evaluator.n_y(), evaluator.jacobian_pattern());
    IdaOptions {
        tol,
        linear_solver,
        max_step: opts.max_step,
        max_num_steps: Some(opts.max_steps),
        init_step: opts.initial_step,
        stop_time: Some(opts.t_end),
        root_directions: Some(directions),
        ..IdaOptions::default()
    }
}

/// Whether the integrator's local error test counts the algebraic unknowns: unless the run
/// leaves them out (`algebraic_error_test = false`) and the model has any (IDASetSuppressAlg);
/// the switch measure of `continuity` counts the same unknowns.
pub(super) fn error_test_counts_algebraic(model: &CompiledModel, opts: &SimOptions) -> bool {
    opts.algebraic_error_test || model.n_states() == model.slots().len()
}

/// Marks states and algebraic unknowns, and makes the start consistent (`IDACalcIC`).
fn initialise_ida(
    model: &CompiledModel,
    ida: &mut Ida<DaeAdapter<'_>>,
    opts: &SimOptions,
    first_out: f64,
) -> Result<(), SolverError> {
    let n_y = ida.y().len();
    let diff: Vec<bool> = (0..n_y).map(|i| i < model.n_states()).collect();
    ida.set_differential(&diff)?;
    // Set either way: an integrator reused from an earlier run keeps the earlier setting.
    ida.set_suppress_alg(!error_test_counts_algebraic(model, opts))?;
    traced_calc_ic(ida, first_out)
}

/// `IDACalcIC` with every residual evaluation recorded, so that a failure can list the values
/// it tried last ([`FaultPoint::trace`](super::adapter::FaultPoint::trace)).
pub(super) fn traced_calc_ic(
    ida: &mut Ida<DaeAdapter<'_>>,
    t_next: f64,
) -> Result<(), SolverError> {
    ida.system_mut().inputs.fault.trace = true;
    let r = ida.calc_ic(t_next);
    let fault = &mut ida.system_mut().inputs.fault;
    fault.trace = false;
    if r.is_ok() {
        fault.what = None;
    }
    r
}

fn validate(model: &CompiledModel, p: &[f64], o: &SimOptions) -> Result<(), SimError> {
    let params = model.params();
    if p.len() != params.len() {
        return Err(OptionsError::ParameterCount {
            given: p.len(),
            expected: params.len(),
        }
        .into());
    }
    if let Some((k, _, _)) = params.iter().find(|(k, _, _)| !p[k.index()].is_finite()) {
        return Err(OptionsError::ParameterNotFinite {
            name: params.name(k).to_string(),
            value: p[k.index()],
        }
        .into());
    }
    if !(o.t_start.is_finite() && o.t_end.is_finite() && o.t_end > o.t_start) {
        return Err(OptionsError::TimeSpan {
            t_start: o.t_start,
            t_end: o.t_end,
        }
        .into());
    }
    if !(o.rtol > 0.0 && o.rtol.is_finite() && o.atol > 0.0 && o.atol.is_finite()) {
        return Err(OptionsError::Tolerances {
            rtol: o.rtol,
            atol: o.atol,
        }
        .into());
    }
    for (what, h) in [("max_step", o.max_step), ("initial_step", o.initial_step)] {
        if let Some(value) = h.filter(|h| !(*h > 0.0 && h.is_finite())) {
            return Err(OptionsError::StepSize { what, value }.into());
        }
    }
    if o.max_steps < 1 {
        return Err(OptionsError::StepBudget(o.max_steps).into());
    }
    match &o.output {
        OutputTimes::Interval(dt) if !(*dt > 0.0 && dt.is_finite()) => {
            return Err(OptionsError::OutputInterval { dt: *dt }.into());
        }
        OutputTimes::Times(ts)
            if ts.windows(2).any(|w| w[1] < w[0]) || ts.iter().any(|t| !t.is_finite()) =>
        {
            return Err(OptionsError::OutputTimes.into());
        }
        _ => {}
    }
    let rows = o.output_rows();
    if rows > o.max_rows as f64 {
        return Err(OptionsError::TooManyRows {
            rows,
            limit: o.max_rows,
        }
        .into());
    }
    Ok(())
}

/// Writes `start` over the start values `y0`, by slot name.
fn override_start(
    model: &CompiledModel,
    start: &[(String, f64)],
    y0: &mut [f64],
) -> Result<(), SimError> {
    for (name, value) in start {
        let Some(i) = model.slots().get(name) else {
            let all = model.slots().as_slice();
            return Err(OptionsError::UnknownStart {
                name: name.clone(),
                model: model.name().to_string(),
                n: all.len(),
                examples: all.iter().take(5).cloned().collect(),
            }
            .into());
        };
        if !value.is_finite() {
            return Err(OptionsError::BadStart {
                name: name.clone(),
                value: *value,
            }
            .into());
        }
        y0[i.index()] = *value;
    }
    Ok(())
}

/// A scalar tolerance, or a vector when some unknowns have their own.
fn absolute_tolerances(model: &CompiledModel, o: &SimOptions) -> Result<Atol, SimError> {
    if o.atol_of.is_empty() {
        return Ok(Atol::Scalar(o.atol));
    }
    let mut v = vec![o.atol; model.slots().len()];
    for (name, tol) in &o.atol_of {
        let Some(i) = model.slots().get(name) else {
            return Err(OptionsError::UnknownAtol {
                name: name.clone(),
                model: model.name().to_string(),
                unknowns: model.slots().as_slice().to_vec(),
            }
            .into());
        };
        if !(*tol > 0.0 && tol.is_finite()) {
            return Err(OptionsError::BadAtol {
                name: name.clone(),
                atol: *tol,
            }
            .into());
        }
        v[i.index()] = *tol;
    }
    Ok(Atol::Vector(v))
}

/// Integrates from output time to output time, recording into `rec`; the summary's final
/// values and row count are filled in by the caller ([`Recorder::finish`]).
fn run_loop(
    model: &CompiledModel,
    integ: &mut dyn Integrator,
    opts: &SimOptions,
    mut times: OutputSchedule,
    rec: &mut Recorder<'_>,
    solver: &'static str,
) -> Result<RunSummary, LoopError> {
    let first_out = times.current().unwrap_or(opts.t_end);
    let mut handler = EventHandler::new(model, opts, integ);
    handler.start(integ, first_out)?;
    rec.begin()?;
    rec.record(integ)?;
    while let Some(next) = times.current() {
        match integ.advance(next)? {
            StepOutcome::Reached { .. } | StepOutcome::StopTime { .. } => {
                rec.record(integ)?;
                times.advance();
            }
            StepOutcome::Root { t, which } => {
                rec.record(integ)?;
                // Output times the event landed on are covered by its own rows.
                times.skip_through(t);
                if handler.on_root(integ, t, &which, times.current(), rec)? == Flow::Stop {
                    break;
                }
            }
        }
    }
    let (events, stopped_by, stats, restarts) = handler.finish(integ);
    Ok(RunSummary {
        all_names: model.vars().as_slice().to_vec(),
        final_values: Vec::new(),
        t_final: opts.t_start,
        rows: 0,
        events,
        stats,
        restarts,
        solver,
        stopped_by,
    })
}
