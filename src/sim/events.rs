//! Event handling of the simulation loop: what happens when the integrator stops at a root
//! (record, re-initialise, flip held branches, restart or stop), the settling of conditions that
//! sit on their switch at the start, and the watch that ends a run whose events accumulate.
//!
//! The loop in [`run`](super::run) integrates from output time to output time and hands every
//! root to [`EventHandler::on_root`]; the handler owns everything that outlives one event (the
//! event log, the Zeno watch, the summed statistics of finished integrator segments).

use fairway_solver::{SolverError, Stats};

use super::adapter::Integrator;
use super::error::SimError;
use super::model::CompiledModel;
use super::options::SimOptions;
use super::result::EventRecord;

/// What the loop does after an event.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Flow {
    /// Integrate on.
    Continue,
    /// The run ends here (an event with `stop`, or the event fell on the last output time).
    Stop,
}

/// Why the event loop ended early.
pub(super) enum LoopError {
    /// The integrator failed.
    Solver(SolverError),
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

impl LoopError {
    pub(super) fn into_sim_error(self, model: &CompiledModel) -> SimError {
        match self {
            LoopError::Solver(source) => SimError::Solver {
                model: model.name().to_string(),
                source,
            },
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

/// The event state of one run.
pub(super) struct EventHandler<'m> {
    model: &'m CompiledModel,
    /// Simulated span `t_end - t_start`, s.
    span: f64,
    events: Vec<EventRecord>,
    stopped_by: Option<String>,
    zeno: ZenoWatch,
    /// Statistics of the integrator segments before the last restart.
    total: Stats,
    /// Scratch: the outputs and the derivative at the event.
    outputs: Vec<f64>,
    yp: Vec<f64>,
}

impl<'m> EventHandler<'m> {
    pub(super) fn new(model: &'m CompiledModel, opts: &SimOptions) -> Self {
        let span = opts.t_end - opts.t_start;
        Self {
            model,
            span,
            events: Vec::new(),
            stopped_by: None,
            zeno: ZenoWatch::new(model.events().len(), span),
            total: Stats::default(),
            outputs: vec![0.0; model.dae().n_outputs()],
            yp: vec![0.0; model.slots().len()],
        }
    }

    /// Fixes the held branch of conditions that sit exactly on their switch at the start.
    ///
    /// SUNDIALS does not report a root function that is exactly zero at the initial time and
    /// then leaves zero, so a condition such as `w < 0` for a joint starting at rest would keep
    /// whatever branch its value at t0 gave, even when the motion goes the other way. The remedy:
    /// take one internal step, read on which side each such function left zero, set those
    /// modes, and start again from the initial point.
    pub(super) fn settle_initial_modes(
        &mut self,
        integ: &mut dyn Integrator,
        first_out: f64,
    ) -> Result<(), SolverError> {
        let n_user = self.model.events().len();
        let n_cross = integ.inputs().modes.len();
        if n_cross == 0 {
            return Ok(());
        }
        let mut yp = vec![0.0; self.model.slots().len()];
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
        add_stats(&mut self.total, &integ.stats());
        integ.restart(t0, &y0, first_out)
    }

    /// Handles a root at `t` (`which`: SUNDIALS' root information, user events first, then the
    /// crossings of held conditions): logs the firing events, applies their `reinit`s with the
    /// pre-event values, flips the held branches whose condition switched, and restarts the
    /// integrator when anything changed. `next` indexes `times`, the remaining output times; it
    /// is moved past the event. `record` records the state after a restart.
    pub(super) fn on_root(
        &mut self,
        integ: &mut dyn Integrator,
        t: f64,
        which: &[i32],
        times: &[f64],
        next: &mut usize,
        record: &mut dyn FnMut(&mut dyn Integrator),
    ) -> Result<Flow, LoopError> {
        let model = self.model;
        let n_user = model.events().len();
        integ.derivative(&mut self.yp);
        integ.outputs(&self.yp, &mut self.outputs);
        let mut y = integ.state().to_vec();
        let mut changed = false;
        let mut stop = false;
        // Re-initialisations use the values just before the event (all computed from the same
        // pre-event outputs, so their order does not matter).
        for (k, (_, name, ev)) in model.events().iter().enumerate() {
            if which.get(k).copied().unwrap_or(0) == 0 {
                continue;
            }
            self.events.push(EventRecord {
                t,
                name: name.to_string(),
            });
            if let Some((interval, count)) = self.zeno.fired(k, t) {
                return Err(LoopError::Zeno {
                    event: name.to_string(),
                    t,
                    count,
                    interval,
                });
            }
            for &(slot, out) in &ev.reinit {
                y[slot.index()] = self.outputs[out];
                changed = true;
            }
            if ev.stop {
                stop = true;
                self.stopped_by.get_or_insert_with(|| name.to_string());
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
        // Output times the event landed on are covered by its own rows, and the integrator must
        // restart towards a later time (IDA's calc_ic and CVODE's stop time both refuse the
        // current one).
        while *next < times.len() && times[*next] <= t {
            *next += 1;
        }
        if stop || *next == times.len() {
            if changed {
                integ.restart(t, &y, t + self.span * 1e-9)?;
                record(integ);
            }
            return Ok(Flow::Stop);
        }
        if changed {
            add_stats(&mut self.total, &integ.stats());
            integ.restart(t, &y, times[*next])?;
            record(integ);
        }
        Ok(Flow::Continue)
    }

    /// The event log, the event that stopped the run (if any) and the statistics summed over
    /// every integrator segment, the current one included.
    pub(super) fn finish(
        mut self,
        integ: &mut dyn Integrator,
    ) -> (Vec<EventRecord>, Option<String>, Stats) {
        add_stats(&mut self.total, &integ.stats());
        (self.events, self.stopped_by, self.total)
    }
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
    total.last_order = s.last_order;
    total.last_step = s.last_step;
    total.current_time = s.current_time;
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
