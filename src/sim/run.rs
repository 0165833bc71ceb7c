//! The simulation loop: start values → consistent initialisation → integrate from output time to
//! output time, handling events (record, re-initialise, restart, or stop) on the way.

use fairway_solver::{
    Atol, Cvode, CvodeOptions, Ida, IdaOptions, Method, SolverError, Stats, StepOutcome, Tolerances,
};

use super::adapter::{Adapted, Adapter, DaeAdapter, Integrator, Resume};
use super::error::SimError;
use super::fault;
use super::model::CompiledModel;
use super::options::{OptionsError, OutputSchedule, OutputTimes, SimOptions, SolverChoice};
use super::record::{MemorySink, Recorder, RunSummary, Sink};
use super::result::{EventRecord, SimResult};
use crate::eval::Compiled;

/// Simulates `model` with parameter vector `p` (see [`CompiledModel::default_parameters`] and
/// [`ParamSet`](super::ParamSet)), keeping the recorded rows in memory.
pub fn simulate(
    model: &CompiledModel,
    p: &[f64],
    opts: &SimOptions,
) -> Result<SimResult, SimError> {
    let mut sink = MemorySink::default();
    let run = simulate_into(model, p, opts, &mut sink)?;
    Ok(SimResult {
        names: sink.names,
        times: sink.times,
        rows: sink.rows,
        events: run.events,
        stats: run.stats,
        solver: run.solver,
        stopped_by: run.stopped_by,
    })
}

/// Simulates `model` with parameter vector `p`, handing each recorded row to `sink` as the
/// integration goes (nothing grows with the number of rows but what the sink keeps).
pub fn simulate_into(
    model: &CompiledModel,
    p: &[f64],
    opts: &SimOptions,
    sink: &mut dyn Sink,
) -> Result<RunSummary, SimError> {
    if let Some(e) = fault::parameter_error(model.sources(), p) {
        return Err(e);
    }
    validate(model, p, opts)?;
    let mut rec = Recorder::new(model, opts, sink)?;
    let y0 = model.start_values(p);
    if let Some((k, &v)) = model.slots().ids().zip(&y0).find(|(_, v)| !v.is_finite()) {
        return Err(fault::start_error(model, p, k, v));
    }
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
            let sys = Adapter::at_start(model.dae(), p, t0, &y0, &yp0);
            let o = integrator_options(model, model.dae(), opts, tol);
            let mut ida = Ida::new(sys, t0, &y0, &yp0, &o).map_err(solver_err)?;
            initialise_ida(model, &mut ida, opts, first_out)
                .map_err(LoopError::Solver)
                .and_then(|()| run_loop(model, &mut ida, opts, times, &mut rec, "ida"))
                .map_err(|e| e.into_sim_error(model, &mut ida, opts))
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
            let sys = Adapter::at_start(ode, p, t0, &y0, &[]);
            let o = CvodeOptions::from_ida(method, integrator_options(model, ode, opts, tol));
            let mut cv = Cvode::new(sys, t0, &y0, &o).map_err(solver_err)?;
            run_loop(model, &mut cv, opts, times, &mut rec, name)
                .map_err(|e| e.into_sim_error(model, &mut cv, opts))
        }
    };
    let mut run = run?;
    (run.final_values, run.t_final, run.rows) = rec.finish()?;
    Ok(run)
}

/// The settings both integrators get from the simulation options (CVODE adds its method): the
/// one place for a setting that applies to either, such as a linear-solver choice.
///
/// User events watch one direction; held-branch crossings both (one per condition of the
/// evaluator that integrates: the DAE's or the ODE's tapes number them).
fn integrator_options<K>(
    model: &CompiledModel,
    evaluator: &Compiled<K>,
    opts: &SimOptions,
    tol: Tolerances,
) -> IdaOptions {
    let directions = model
        .events()
        .items()
        .iter()
        .map(|e| e.direction)
        .chain(std::iter::repeat_n(0, evaluator.n_crossings()))
        .collect();
    IdaOptions {
        tol,
        max_step: opts.max_step,
        max_num_steps: Some(opts.max_steps),
        init_step: opts.initial_step,
        stop_time: Some(opts.t_end),
        root_directions: Some(directions),
        ..IdaOptions::default()
    }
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
    if !opts.algebraic_error_test && model.n_states() < n_y {
        ida.set_suppress_alg(true)?;
    }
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

fn add_stats(total: &mut Stats, s: &Stats) {
    total.steps += s.steps;
    total.residual_evals += s.residual_evals;
    total.jacobian_residual_evals += s.jacobian_residual_evals;
    total.jacobian_evals += s.jacobian_evals;
    total.linear_setups += s.linear_setups;
    total.nonlinear_iterations += s.nonlinear_iterations;
    total.error_test_failures += s.error_test_failures;
    total.nonlinear_failures += s.nonlinear_failures;
    total.root_evals += s.root_evals;
    // A segment that took no step (a restart right before the end) has no order or step size.
    if s.steps > 0 {
        total.last_order = s.last_order;
        total.last_step = s.last_step;
        total.current_time = s.current_time;
    }
}

/// Fixes the held branch of conditions that sit exactly on their switch at the start.
///
/// SUNDIALS does not report a root function that is exactly zero at the initial time and then
/// leaves zero, so a condition such as `w < 0` for a joint starting at rest would keep whatever
/// branch its value at t0 gave, even when the motion goes the other way. The remedy: take one
/// internal step, read on which side each such function left zero, set those modes, and start
/// again from the initial point.
fn settle_initial_modes(
    model: &CompiledModel,
    integ: &mut dyn Integrator,
    first_out: f64,
    total: &mut Stats,
) -> Result<(), SolverError> {
    let n_user = model.events().len();
    let n_cross = integ.inputs().modes.len();
    if n_cross == 0 {
        return Ok(());
    }
    let mut yp = vec![0.0; model.slots().len()];
    let mut g = vec![0.0; n_user + n_cross];
    integ.derivative(&mut yp);
    integ.roots(&yp, &mut g);
    let on_switch: Vec<usize> = (0..n_cross).filter(|&c| g[n_user + c] == 0.0).collect();
    if on_switch.is_empty() {
        return Ok(());
    }
    let (t0, y0) = (integ.time(), integ.state().to_vec());
    integ.step(first_out)?;
    integ.derivative(&mut yp);
    integ.roots(&yp, &mut g);
    let mut now = vec![false; n_cross];
    integ.conditions(&yp, &mut now);
    for c in on_switch {
        if g[n_user + c] != 0.0 {
            integ.inputs().modes[c] = now[c];
        }
    }
    add_stats(total, &integ.stats());
    integ.restart(t0, &y0, first_out)
}

/// Why the event loop ended early.
enum LoopError {
    /// The integrator failed.
    Solver(SolverError),
    /// Recording failed (a sink error, the row limit, a non-finite value).
    Record(SimError),
    /// An event accumulates (see [`ZenoWatch`]).
    Zeno {
        event: String,
        t: f64,
        count: usize,
        interval: f64,
    },
}

impl From<SolverError> for LoopError {
    fn from(e: SolverError) -> Self {
        LoopError::Solver(e)
    }
}

impl From<SimError> for LoopError {
    fn from(e: SimError) -> Self {
        LoopError::Record(e)
    }
}

impl LoopError {
    fn into_sim_error<F>(
        self,
        model: &CompiledModel,
        solver: &mut fairway_solver::Solver<F>,
        opts: &SimOptions,
    ) -> SimError
    where
        F: Resume,
        F::System: Adapted,
        Compiled<<F::System as Adapted>::Form>: fault::FlatValues,
    {
        match self {
            LoopError::Record(e) => fault::explain_output(model, solver, e),
            LoopError::Solver(source) => fault::explain(model, solver, opts, source),
            LoopError::Zeno {
                event,
                t,
                count,
                interval,
            } => SimError::Zeno {
                model: model.name().to_string(),
                event,
                t,
                count,
                interval,
            },
        }
    }
}

/// Detects Zeno behaviour: an event whose firings come ever faster towards an accumulation
/// point (a ball bouncing with restitution below 1 bounces infinitely often before a finite
/// time). Past that point the integrator cannot resolve the events and the model leaves its
/// domain silently (the ball falls through the floor), so the run stops with an error instead.
/// The rule: [`ZENO_FIRINGS`] consecutive firings of one event, each less than
/// [`ZENO_RATIO`] times the previous interval, the last interval below
/// [`ZENO_SPAN`] of the simulated span. A periodic event (constant intervals) never trips it.
struct ZenoWatch {
    /// Per user event: time of the last firing, last interval, consecutive shrinking firings.
    last: Vec<(Option<f64>, Option<f64>, usize)>,
    span: f64,
}

/// Consecutive geometrically shrinking firings that make an accumulation.
const ZENO_FIRINGS: usize = 8;
/// Interval ratio below which a firing counts as shrinking.
const ZENO_RATIO: f64 = 0.9;
/// Interval, as a fraction of the simulated span, below which shrinking firings are Zeno.
const ZENO_SPAN: f64 = 1e-6;

impl ZenoWatch {
    fn new(n_events: usize, span: f64) -> Self {
        Self {
            last: vec![(None, None, 0); n_events],
            span,
        }
    }

    /// Records a firing of event `k` at `t`; returns the interval and count when it is Zeno.
    fn fired(&mut self, k: usize, t: f64) -> Option<(f64, usize)> {
        let (last_t, last_dt, count) = &mut self.last[k];
        if let Some(lt) = *last_t {
            let dt = t - lt;
            let shrinking = last_dt.is_some_and(|p| dt < ZENO_RATIO * p);
            *count = if shrinking { *count + 1 } else { 0 };
            *last_dt = Some(dt);
            if *count >= ZENO_FIRINGS && dt < ZENO_SPAN * self.span {
                *last_t = Some(t);
                return Some((dt, *count));
            }
        }
        *last_t = Some(t);
        None
    }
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
    let n_user = model.events().len();
    let mut events = Vec::new();
    let mut total = Stats::default();
    let mut stopped_by = None;
    let mut zeno = ZenoWatch::new(n_user, opts.t_end - opts.t_start);
    let first_out = times.current().unwrap_or(opts.t_end);
    settle_initial_modes(model, integ, first_out, &mut total)?;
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
                let mut y = integ.state().to_vec();
                let mut changed = false;
                let mut stop = false;
                // Re-initialisations use the values just before the event (all computed from
                // the same pre-event outputs, so their order does not matter).
                for (k, (_, name, ev)) in model.events().iter().enumerate() {
                    if which.get(k).copied().unwrap_or(0) == 0 {
                        continue;
                    }
                    let record = EventRecord {
                        t,
                        name: name.to_string(),
                    };
                    rec.event(&record)?;
                    events.push(record);
                    if let Some((interval, count)) = zeno.fired(k, t) {
                        return Err(LoopError::Zeno {
                            event: name.to_string(),
                            t,
                            count,
                            interval,
                        });
                    }
                    for &(slot, out) in &ev.reinit {
                        y[slot.index()] = rec.outputs[out];
                        changed = true;
                    }
                    if ev.stop {
                        stop = true;
                        stopped_by.get_or_insert_with(|| name.to_string());
                    }
                }
                // A crossing root means its condition switched: flip the held branch.
                for (c, &w) in which.iter().enumerate().skip(n_user) {
                    if w != 0 {
                        let m = &mut integ.inputs().modes[c - n_user];
                        *m = !*m;
                        changed = true;
                    }
                }
                // Output times the event landed on are covered by its own rows, and the
                // integrator must restart towards a later time (IDA's calc_ic and CVODE's stop
                // time both refuse the current one).
                times.skip_through(t);
                let next = times.current();
                if stop || next.is_none() {
                    if changed {
                        // The segment that ended here counts: a restart zeroes the counters.
                        add_stats(&mut total, &integ.stats());
                        integ.restart(t, &y, t + (opts.t_end - opts.t_start) * 1e-9)?;
                        rec.record(integ)?;
                    }
                    break;
                }
                if let (true, Some(next)) = (changed, next) {
                    add_stats(&mut total, &integ.stats());
                    integ.restart(t, &y, next)?;
                    rec.record(integ)?;
                }
            }
        }
    }
    add_stats(&mut total, &integ.stats());
    Ok(RunSummary {
        all_names: model.vars().as_slice().to_vec(),
        final_values: Vec::new(),
        t_final: opts.t_start,
        rows: 0,
        events,
        stats: total,
        solver,
        stopped_by,
    })
}
