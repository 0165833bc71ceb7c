//! Event handling of the simulation loop, Modelica-style.
//!
//! Every comparison of the model (in an `if` or an event's `when`) is a *condition* with a held
//! value (its mode); the continuous ones have a crossing root function `lhs - rhs`, those over
//! parameters and discrete values only have none. Discrete variables live in the evaluators'
//! parameter vector after the model's parameters, followed by the `pre()` values.
//!
//! At a root (or at the start), in this order:
//! 1. the conditions take their values: a reported crossing sets its condition (the left limit
//!    is the other value); a condition the root finder watches both ways keeps its held value;
//!    any other is evaluated directly (it may be stale);
//! 2. the `pre()` values take the left-limit values;
//! 3. event iteration: every `when` condition is evaluated; those that went from false to true
//!    (against the previous iteration's values, the left limit at first) fire, their actions'
//!    right-hand sides are all evaluated with the same (pre-action) values, then applied: new
//!    states (`reinit`), new discrete values (`assign`, then the discrete conditions are
//!    re-evaluated); the integrator restarts from the new values (so algebraic unknowns follow)
//!    and conditions whose value the jump changed are re-evaluated; repeat until nothing fires,
//!    at most [`MAX_EVENT_ITERATIONS`] times;
//! 4. the watch plan: a condition the model's equations or outputs read is watched both ways; one
//!    that only `when` conditions read is watched only in the direction(s) whose crossing can
//!    make some `when` condition true (with the other such conditions free), and masked (its
//!    root function reads as a constant) when none can, so a relation such as `tau < 0` in
//!    `locked and tau < 0` does not stop the integrator while `locked` is false;
//!    the integrator restarts where the switch of a condition the equations read makes the
//!    residual jump, and integrates through a continuous switch (a kink) without a restart
//!    ([`super::continuity`]; [`RestartPolicy::EverySwitch`] restarts at every one);
//! 5. after a restart, a watched condition whose root function sits exactly on zero, or whose
//!    held value disagrees with its sign, is settled by a probe step (SUNDIALS does not report a
//!    function that leaves zero); a change it finds is a switch at this time (step 1 again).
//!
//! Every firing and every switch of a continuous condition the equations read goes to the
//! [`ZenoWatch`] and the [`ChatterWatch`]; the event log is bounded by [`MAX_LOGGED_EVENTS`].

use fairway_solver::{SolverError, Stats};

use super::adapter::{Adapted, ConditionTable, Integrator, Resume};
use super::continuity::SwitchCheck;
use super::error::{Chatter, SimError};
use super::fault;
use super::model::CompiledModel;
use super::options::{RestartPolicy, SimOptions};
use super::record::Recorder;
use super::result::{EventRecord, RestartCounts};
use super::watch::{ChatterWatch, ZenoWatch};
use crate::eval::Compiled;
use crate::expr::CmpOp;
use crate::model::{DiscreteKind, Location};
use crate::reduce::PreSource;

/// Iterations of the event iteration at one instant before the run stops with an error.
pub(super) const MAX_EVENT_ITERATIONS: usize = 50;
/// Events logged in one run before it stops with an error (the log lives in memory).
pub(super) const MAX_LOGGED_EVENTS: usize = 1_000_000;
/// `when` conditions reading more continuous conditions than this are not masked (the watch
/// plan enumerates the combinations of the others).
const MAX_PLANNED_RELATIONS: usize = 6;
/// Firings in a row of an event whose actions change nothing (the values it sets are set
/// already) that make it chattering: such an event is re-armed by round-off, not by the motion.
const IDLE_FIRINGS: usize = 10;
/// Switches settled by probe steps at one instant before the handler gives the decision to the
/// chattering watch (a bound on the loop, not a tolerance).
const MAX_SETTLE_ROUNDS: usize = 4 * super::watch::CHATTER_SWITCHES;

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
    /// Recording failed (a sink error, the row limit, a non-finite value).
    Record(SimError),
    /// A simulation error with its message complete but for the model name.
    Sim(Box<dyn FnOnce(String) -> SimError>),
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
    pub(super) fn into_sim_error<F>(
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
            LoopError::Sim(make) => make(model.name().to_string()),
        }
    }
}

/// How the root finder watches one continuous condition.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Watch {
    /// SUNDIALS direction: `0` both, `-1` falling, `+1` rising.
    direction: i32,
    /// The root function reads as a constant (no crossing matters now).
    masked: bool,
}

const BOTH: Watch = Watch {
    direction: 0,
    masked: false,
};

/// The event state of one run.
pub(super) struct EventHandler<'m> {
    model: &'m CompiledModel,
    conds: ConditionTable,
    /// Per event: the continuous conditions its `when` condition reads.
    event_relations: Vec<Vec<usize>>,
    /// Simulated span `t_end - t_start`, s.
    span: f64,
    events: Vec<EventRecord>,
    stopped_by: Option<String>,
    zeno: ZenoWatch,
    chatter_events: ChatterWatch,
    chatter_conditions: ChatterWatch,
    /// Per event: firings in a row whose actions changed nothing.
    idle_firings: Vec<usize>,
    /// Per event: whether it fired in the current instant (the watches count one firing per
    /// instant; the event iteration has its own bound).
    fired_now: Vec<bool>,
    watch: Vec<Watch>,
    /// Statistics of the integrator segments before the last restart.
    total: Stats,
    policy: RestartPolicy,
    check: SwitchCheck,
    counts: RestartCounts,
    // Scratch, sized once.
    yp: Vec<f64>,
    values: Vec<f64>,
    outputs: Vec<f64>,
    direct: Vec<bool>,
    roots: Vec<f64>,
}

impl<'m> EventHandler<'m> {
    pub(super) fn new(
        model: &'m CompiledModel,
        opts: &SimOptions,
        integ: &mut dyn Integrator,
    ) -> Self {
        let span = opts.t_end - opts.t_start;
        let conds = integ.condition_table();
        let n_events = model.events().len();
        let event_relations = model
            .events()
            .items()
            .iter()
            .map(|ev| {
                conds.event_value_modes[ev.condition]
                    .iter()
                    .copied()
                    .filter(|&c| c < conds.n_continuous)
                    .collect()
            })
            .collect();
        let n_modes = conds.ops.len();
        let n_roots = conds.n_user_roots + conds.n_continuous;
        Self {
            model,
            event_relations,
            span,
            events: Vec::new(),
            stopped_by: None,
            zeno: ZenoWatch::new(n_events, span),
            chatter_events: ChatterWatch::new(n_events, span),
            chatter_conditions: ChatterWatch::new(conds.n_continuous, span),
            idle_firings: vec![0; n_events],
            fired_now: vec![false; n_events],
            watch: vec![BOTH; conds.n_continuous],
            total: Stats::default(),
            policy: opts.restarts,
            check: SwitchCheck::new(
                model.slots().len(),
                model.n_states(),
                super::run::error_test_counts_algebraic(model, opts),
            ),
            counts: RestartCounts::default(),
            yp: vec![0.0; model.slots().len()],
            values: vec![0.0; model.dae().n_event_values()],
            outputs: vec![0.0; model.dae().n_outputs()],
            direct: vec![false; n_modes],
            roots: vec![0.0; n_roots],
            conds,
        }
    }

    /// Before the first step: settles the conditions that sit exactly on their switch at the
    /// start (see [`settle`](Self::settle); no event fires at the start, a `when` condition
    /// true there fires once it has been false) and sets the watch plan.
    pub(super) fn start(
        &mut self,
        integ: &mut dyn Integrator,
        first_out: f64,
    ) -> Result<(), LoopError> {
        self.settle(integ, first_out, true)?;
        self.plan(integ)?;
        Ok(())
    }

    /// Handles a root at `t` (`which`: SUNDIALS' root information); `next` is the next output
    /// time after `t` (`None`: `t` ends the run). Tells `rec` about the events and records the
    /// state after a restart (the loop recorded the one before).
    pub(super) fn on_root(
        &mut self,
        integ: &mut dyn Integrator,
        t: f64,
        which: &[i32],
        next: Option<f64>,
        rec: &mut Recorder<'_>,
    ) -> Result<Flow, LoopError> {
        // The integrator must restart towards a later time (IDA's calc_ic and CVODE's stop time
        // both refuse the current one).
        let last = next.is_none();
        let t_next = next.unwrap_or(t + self.span * 1e-9);
        let logged = self.events.len();
        let n_cont = self.conds.n_continuous;
        let mut crossed: Vec<i32> = (0..n_cont)
            .map(|c| which.get(self.conds.n_user_roots + c).copied().unwrap_or(0))
            .collect();
        let mut restarted = false;
        let mut switched = false;
        let mut stop = false;
        for _ in 0..MAX_SETTLE_ROUNDS {
            let step = self.instant(integ, t, &crossed, t_next)?;
            restarted |= step.restarted;
            switched |= step.switched;
            stop |= step.stop;
            if stop || !step.restarted {
                break;
            }
            match self.settle(integ, t_next, false)? {
                Some(flipped) => crossed = flipped,
                None => break,
            }
        }
        for e in &self.events[logged..] {
            rec.event(e)?;
        }
        // The state after the instant (new values, or the new branch of a switch integrated
        // through: the outputs may have a kink there, never a jump).
        if restarted || switched {
            rec.record(integ)?;
        }
        Ok(if stop || last {
            Flow::Stop
        } else {
            Flow::Continue
        })
    }

    /// Steps 1–4 of the module docs at one instant; `crossed[c]` is the reported crossing of
    /// continuous condition `c` (SUNDIALS' sign: `+1` rising, `-1` falling, `0` none).
    fn instant(
        &mut self,
        integ: &mut dyn Integrator,
        t: f64,
        crossed: &[i32],
        t_next: f64,
    ) -> Result<Instant, LoopError> {
        let n_cont = self.conds.n_continuous;
        integ.derivative(&mut self.yp);
        integ.conditions(&self.yp, &mut self.direct);
        integ.roots(&self.yp, &mut self.roots);
        // A reported crossing whose function is exactly zero here: SUNDIALS refuses to go on
        // from a root at which a root function stays zero, so restart (a zero at the start
        // point is one it watches until it leaves zero). Not needed for a relation that only an
        // action-less event reads (a ball's vertical speed at its apex, `stop = false`, no
        // `reinit`/`assign`) when the function leaves zero just ahead: restarting would only cost
        // work and change the step sequence.
        let off = self.conds.n_user_roots;
        let zero: Vec<usize> = (0..n_cont)
            .filter(|&c| crossed[c] != 0 && self.roots[off + c] == 0.0)
            .collect();
        let on_zero = zero.iter().any(|&c| self.needs_restart_on_zero(c))
            || (!zero.is_empty() && {
                // SUNDIALS' probe distance: 100 units of round-off relative to the time scale.
                let dt = 100.0 * f64::EPSILON * (t.abs() + integ.stats().last_step.abs());
                let mut ahead = vec![0.0; self.roots.len()];
                integ.roots_ahead(&self.yp, dt, &mut ahead);
                zero.iter().any(|&c| ahead[off + c] == 0.0)
            });
        let held = integ.inputs().modes.clone();
        let mut pre = held.clone();
        let mut now = held.clone();
        for c in 0..n_cont {
            if crossed[c] != 0 {
                now[c] = crossed[c] == true_direction(self.conds.ops[c]);
                pre[c] = !now[c];
            } else if self.watch[c] != BOTH {
                pre[c] = self.direct[c];
                now[c] = self.direct[c];
            }
        }
        self.set_pre_values(integ);
        self.fired_now.fill(false);
        integ.inputs().modes.copy_from_slice(&pre);
        let mut before = self.when_values(integ);
        integ.inputs().modes.copy_from_slice(&now);
        let mut restarted = false;
        let mut stop = false;
        let mut iteration = 0;
        loop {
            let fired = {
                let after = self.when_values(integ);
                let fired: Vec<usize> = (0..after.len())
                    .filter(|&i| after[i] && !before[i])
                    .collect();
                before = after;
                fired
            };
            if fired.is_empty() {
                break;
            }
            iteration += 1;
            if iteration > MAX_EVENT_ITERATIONS {
                let names = fired
                    .iter()
                    .map(|&i| self.model.events().items()[i].text.clone())
                    .collect();
                return Err(sim_error(move |model| SimError::EventIteration {
                    model,
                    t,
                    iterations: MAX_EVENT_ITERATIONS,
                    events: names,
                }));
            }
            let (stops, jumped) = self.fire(integ, t, &fired, t_next)?;
            stop |= stops;
            restarted |= jumped;
        }
        // After the events' own watch (a chattering event is named as such), the conditions'.
        for c in (0..n_cont).filter(|&c| crossed[c] != 0) {
            self.switched(c, t)?;
        }
        // A model-read condition that switched changes the equations: restart on the new branch
        // unless the change is continuous at the run's resolution (module docs, step 3).
        let switched = (0..n_cont).any(|c| now[c] != held[c] && self.conds.read_by_model[c]);
        let jumps = !restarted
            && !on_zero
            && switched
            && (self.on_new_switch(integ, crossed) || !self.continuous(integ, t, &held, &now)?);
        if !restarted && (jumps || on_zero) {
            self.restart(integ, t, t_next)?;
            restarted = true;
        }
        if self.plan(integ)? && !restarted {
            self.restart(integ, t, t_next)?;
            restarted = true;
        }
        Ok(Instant {
            restarted,
            switched,
            stop,
        })
    }

    /// Whether the switch from modes `held` to `now` at the root `t` is continuous, so the
    /// integrator goes on without a restart (counted); `false` under
    /// [`RestartPolicy::EverySwitch`] or when the switch cannot be judged.
    fn continuous(
        &mut self,
        integ: &mut dyn Integrator,
        t: f64,
        held: &[bool],
        now: &[bool],
    ) -> Result<bool, LoopError> {
        if self.policy == RestartPolicy::EverySwitch {
            return Ok(false);
        }
        let jump = self.check.measure(integ, t, &self.yp, held, now)?;
        let smooth = jump.is_some_and(|j| j.negligible());
        if smooth {
            self.counts.continued += 1;
        }
        Ok(smooth)
    }

    /// Whether a crossed condition's root function is exactly zero on the new branch (an `if`
    /// whose branch holds its own condition on the switch, such as a torque that the new branch
    /// makes zero): SUNDIALS would refuse to go on from there, so the switch restarts and the
    /// probe step after it decides (step 5 of the module docs).
    fn on_new_switch(&mut self, integ: &mut dyn Integrator, crossed: &[i32]) -> bool {
        integ.roots(&self.yp, &mut self.roots);
        let off = self.conds.n_user_roots;
        (0..crossed.len()).any(|c| crossed[c] != 0 && self.roots[off + c] == 0.0)
    }

    /// Whether a crossing of continuous condition `c` exactly on zero must restart the
    /// integrator: when the model's equations or outputs read it (a root function exactly on
    /// zero at a switch of the equations is where round-off can keep re-arming it: the restart
    /// and its probe step decide, step 5 of the module docs), or an event with an action
    /// (`reinit`, `assign`, `stop`) reads it.
    fn needs_restart_on_zero(&self, c: usize) -> bool {
        self.conds.read_by_model[c]
            || self
                .event_relations
                .iter()
                .zip(self.model.events().items())
                .any(|(rel, ev)| {
                    rel.contains(&c) && (ev.stop || !ev.reinit.is_empty() || !ev.assign.is_empty())
                })
    }

    /// Fires events `fired` at `t`: logs and watches them, evaluates every action with the
    /// current values, applies them, restarts the integrator and re-evaluates the conditions the
    /// jump changed. Returns whether one of them stops the run and whether any had an action
    /// (and the integrator restarted).
    fn fire(
        &mut self,
        integ: &mut dyn Integrator,
        t: f64,
        fired: &[usize],
        t_next: f64,
    ) -> Result<(bool, bool), LoopError> {
        let model = self.model;
        let n_params = model.params().len();
        let mut y = integ.state().to_vec();
        let mut stop = false;
        let mut assigned = Vec::new();
        let mut jumped = false;
        for &i in fired {
            let (_, name, ev) = model.events().iter().nth(i).expect("event index in range");
            let first = !self.fired_now[i];
            self.log(i, name, &ev.text, &ev.loc, t)?;
            let mut effect = false;
            for &(slot, v) in &ev.reinit {
                effect |= y[slot.index()] != self.values[v];
                y[slot.index()] = self.values[v];
            }
            for &(d, v) in &ev.assign {
                let value = match model.discrete()[d.index()].kind {
                    DiscreteKind::Boolean => f64::from(u8::from(self.values[v] > 0.5)),
                    DiscreteKind::Integer => self.values[v].round(),
                    DiscreteKind::Real => self.values[v],
                };
                let k = n_params + d.index();
                effect |= integ.inputs().p[k] != value;
                assigned.push((k, value));
            }
            if ev.stop {
                stop = true;
                self.stopped_by.get_or_insert_with(|| name.to_string());
            }
            jumped |= effect;
            if first {
                self.idle(i, effect, t)?;
            }
        }
        if !jumped {
            return Ok((stop, false));
        }
        let before = self.direct.clone();
        for (k, v) in assigned {
            integ.inputs().p[k] = v;
        }
        self.restart_at(integ, t, &y, t_next)?;
        integ.derivative(&mut self.yp);
        integ.conditions(&self.yp, &mut self.direct);
        let n_cont = self.conds.n_continuous;
        let modes = &mut integ.inputs().modes;
        for k in 0..modes.len() {
            // Discrete conditions always follow their values; continuous ones when the jump
            // moved them across their switch.
            if k >= n_cont || self.direct[k] != before[k] {
                modes[k] = self.direct[k];
            }
        }
        Ok((stop, true))
    }

    /// Logs a firing of event `i` and hands it to the watches.
    fn log(
        &mut self,
        i: usize,
        name: &str,
        text: &str,
        loc: &Location,
        t: f64,
    ) -> Result<(), LoopError> {
        if self.events.len() >= MAX_LOGGED_EVENTS {
            return Err(sim_error(move |model| SimError::EventBudget {
                model,
                limit: MAX_LOGGED_EVENTS,
                t,
            }));
        }
        self.events.push(EventRecord {
            t,
            name: name.to_string(),
        });
        if std::mem::replace(&mut self.fired_now[i], true) {
            return Ok(());
        }
        if let Some((interval, count)) = self.zeno.fired(i, t) {
            let event = name.to_string();
            return Err(sim_error(move |model| SimError::Zeno {
                model,
                event,
                t,
                count,
                interval,
            }));
        }
        if let Some((count, window)) = self.chatter_events.switched(i, t) {
            let what = format!("event `{name}` (when `{text}`)");
            let how = Chatter::Switches { count, window };
            return Err(chattering(what, Some(loc.clone()), t, how));
        }
        Ok(())
    }

    /// Counts the firings of event `i` in a row whose actions changed nothing (`!effect`); an
    /// event with actions that keeps firing to no effect is re-armed by round-off.
    fn idle(&mut self, i: usize, effect: bool, t: f64) -> Result<(), LoopError> {
        let ev = &self.model.events().items()[i];
        let has_actions = !(ev.reinit.is_empty() && ev.assign.is_empty());
        let count = &mut self.idle_firings[i];
        *count = if effect || !has_actions {
            0
        } else {
            *count + 1
        };
        if *count < IDLE_FIRINGS {
            return Ok(());
        }
        let name = self.model.events().names().as_slice()[i].clone();
        let what = format!("event `{name}` (when `{}`)", ev.text);
        let how = Chatter::Idle { count: *count };
        Err(chattering(what, Some(ev.loc.clone()), t, how))
    }

    /// Hands a switch of continuous condition `c` at `t` to the chattering watch.
    fn switched(&mut self, c: usize, t: f64) -> Result<(), LoopError> {
        let Some((count, window)) = self.chatter_conditions.switched(c, t) else {
            return Ok(());
        };
        let (what, loc) = self.model.describe_condition(&self.conds, c);
        Err(chattering(
            what,
            loc,
            t,
            Chatter::Switches { count, window },
        ))
    }

    /// The error for continuous condition `c`, which stays exactly on its switch at `t`: named
    /// as the first event reading it, if only events read it.
    fn on_switch(&self, c: usize, t: f64) -> LoopError {
        let events = self.model.events();
        let reader = (!self.conds.read_by_model[c])
            .then(|| self.event_relations.iter().position(|r| r.contains(&c)))
            .flatten();
        match reader {
            Some(i) => {
                let (_, name, ev) = events.iter().nth(i).expect("event index in range");
                let what = format!("event `{name}` (when `{}`)", ev.text);
                chattering(what, Some(ev.loc.clone()), t, Chatter::OnSwitch)
            }
            None => {
                let (what, loc) = self.model.describe_condition(&self.conds, c);
                chattering(what, loc, t, Chatter::OnSwitch)
            }
        }
    }

    /// Sets the `pre()` values to the values at the current point (the left limit of the
    /// event): a discrete variable's is already its value between events.
    fn set_pre_values(&mut self, integ: &mut dyn Integrator) {
        let model = self.model;
        let n_params = model.params().len();
        let base = n_params + model.discrete().len();
        if model.pre().iter().any(|s| matches!(s, PreSource::Var(_))) {
            integ.outputs(&self.yp, &mut self.outputs);
        }
        let p = &mut integ.inputs().p;
        for (k, src) in model.pre().iter().enumerate() {
            p[base + k] = match *src {
                PreSource::Discrete(d) => p[n_params + d.index()],
                PreSource::Var(v) => self.outputs[v.index()],
            };
        }
    }

    /// The `pre()` values of discrete variables follow them again after an event.
    fn catch_up_pre_values(&mut self, integ: &mut dyn Integrator) {
        let model = self.model;
        let n_params = model.params().len();
        let base = n_params + model.discrete().len();
        let p = &mut integ.inputs().p;
        for (k, src) in model.pre().iter().enumerate() {
            if let PreSource::Discrete(d) = *src {
                p[base + k] = p[n_params + d.index()];
            }
        }
    }

    /// Every `when` condition's truth value at the current point with the current modes.
    fn when_values(&mut self, integ: &mut dyn Integrator) -> Vec<bool> {
        integ.derivative(&mut self.yp);
        integ.event_values(&self.yp, &mut self.values);
        self.model
            .events()
            .items()
            .iter()
            .map(|ev| self.values[ev.condition] > 0.5)
            .collect()
    }

    /// Restarts at the current point with the current state (new modes or discrete values).
    fn restart(
        &mut self,
        integ: &mut dyn Integrator,
        t: f64,
        t_next: f64,
    ) -> Result<(), LoopError> {
        let y = integ.state().to_vec();
        self.restart_at(integ, t, &y, t_next)
    }

    fn restart_at(
        &mut self,
        integ: &mut dyn Integrator,
        t: f64,
        y: &[f64],
        t_next: f64,
    ) -> Result<(), LoopError> {
        add_stats(&mut self.total, &integ.stats());
        self.counts.restarts += 1;
        integ.restart(t, y, t_next)?;
        Ok(())
    }

    /// Step 4 of the module docs: the watch plan for the current modes and discrete values.
    /// Applies it; returns whether a mask changed (the root functions changed: restart).
    fn plan(&mut self, integ: &mut dyn Integrator) -> Result<bool, LoopError> {
        self.catch_up_pre_values(integ);
        let n_cont = self.conds.n_continuous;
        // (up, down): a crossing to true / to false can make some `when` condition true.
        let mut interest = vec![(false, false); n_cont];
        let mut unplanned = vec![false; n_cont];
        let saved = integ.inputs().modes.clone();
        for (i, rel) in self.event_relations.clone().iter().enumerate() {
            // Conditions the model reads are watched both ways anyway: fix them at their value.
            let free: Vec<usize> = rel
                .iter()
                .copied()
                .filter(|&c| !self.conds.read_by_model[c])
                .collect();
            if free.len() > MAX_PLANNED_RELATIONS {
                free.iter().for_each(|&c| unplanned[c] = true);
                continue;
            }
            for combo in 0..(1usize << free.len()) {
                for (b, &c) in free.iter().enumerate() {
                    integ.inputs().modes[c] = combo & (1 << b) != 0;
                }
                let truth = self.when_values(integ)[i];
                for (b, &c) in free.iter().enumerate() {
                    let value = combo & (1 << b) != 0;
                    // Flip c in this combination: does the condition go false -> true?
                    integ.inputs().modes[c] = !value;
                    let flipped = self.when_values(integ)[i];
                    integ.inputs().modes[c] = value;
                    if truth && !flipped {
                        if value {
                            interest[c].0 = true;
                        } else {
                            interest[c].1 = true;
                        }
                    }
                }
            }
            integ.inputs().modes.copy_from_slice(&saved);
        }
        integ.inputs().modes.copy_from_slice(&saved);
        let mut plan = Vec::with_capacity(n_cont);
        for c in 0..n_cont {
            let to_true = true_direction(self.conds.ops[c]);
            plan.push(if self.conds.read_by_model[c] || unplanned[c] {
                BOTH
            } else {
                match interest[c] {
                    (true, true) => BOTH,
                    (true, false) => Watch {
                        direction: to_true,
                        masked: false,
                    },
                    (false, true) => Watch {
                        direction: -to_true,
                        masked: false,
                    },
                    (false, false) => Watch {
                        direction: 0,
                        masked: true,
                    },
                }
            });
        }
        let masks_changed = plan
            .iter()
            .zip(&self.watch)
            .any(|(a, b)| a.masked != b.masked);
        if plan != self.watch {
            for (c, w) in plan.iter().enumerate() {
                integ.mask_crossing(c, w.masked);
            }
            let mut dirs = vec![0; self.conds.n_user_roots];
            dirs.extend(plan.iter().map(|w| w.direction));
            integ.set_root_directions(&dirs)?;
            self.watch = plan;
        }
        Ok(masks_changed)
    }

    /// Step 5 of the module docs: watched conditions whose root function is exactly zero, or
    /// whose held value disagrees with the sign, are decided by one probe step (SUNDIALS does
    /// not report a root function that leaves zero). At the start (`initial`) only those exactly
    /// on zero are probed and a change is no switch. Returns the changes as crossings (`None`
    /// when nothing changed); the integrator is back at the point it started from.
    fn settle(
        &mut self,
        integ: &mut dyn Integrator,
        t_next: f64,
        initial: bool,
    ) -> Result<Option<Vec<i32>>, LoopError> {
        let n_cont = self.conds.n_continuous;
        let off = self.conds.n_user_roots;
        if n_cont == 0 {
            return Ok(None);
        }
        integ.derivative(&mut self.yp);
        integ.roots(&self.yp, &mut self.roots);
        integ.conditions(&self.yp, &mut self.direct);
        let held = integ.inputs().modes.clone();
        let doubtful: Vec<usize> = (0..n_cont)
            .filter(|&c| !self.watch[c].masked)
            .filter(|&c| {
                self.roots[off + c] == 0.0
                    || (!initial && self.direct[c] != held[c] && self.conds.read_by_model[c])
            })
            .collect();
        if doubtful.is_empty() {
            return Ok(None);
        }
        let (t0, y0) = (integ.time(), integ.state().to_vec());
        if let Err(e) = integ.step(t_next) {
            // SUNDIALS refuses a root function that stays exactly zero just after the start
            // point: the comparison is degenerate there, and round-off alone would decide it.
            let on_zero = doubtful.iter().find(|&&c| self.roots[off + c] == 0.0);
            return Err(match on_zero {
                Some(&c) if !initial => self.on_switch(c, t0),
                _ => e.into(),
            });
        }
        integ.derivative(&mut self.yp);
        integ.roots(&self.yp, &mut self.roots);
        integ.conditions(&self.yp, &mut self.direct);
        let mut crossed = vec![0; n_cont];
        let mut changed = false;
        for c in doubtful {
            if self.roots[off + c] == 0.0 || self.direct[c] == held[c] {
                continue;
            }
            if initial {
                integ.inputs().modes[c] = self.direct[c];
            } else {
                let to_true = true_direction(self.conds.ops[c]);
                crossed[c] = if self.direct[c] { to_true } else { -to_true };
            }
            changed = true;
        }
        self.restart_at(integ, t0, &y0, t_next)?;
        Ok((changed && !initial).then_some(crossed))
    }

    /// The event log, the event that stopped the run (if any), the statistics summed over
    /// every integrator segment, the current one included, and the restart counts.
    pub(super) fn finish(
        mut self,
        integ: &mut dyn Integrator,
    ) -> (Vec<EventRecord>, Option<String>, Stats, RestartCounts) {
        add_stats(&mut self.total, &integ.stats());
        (self.events, self.stopped_by, self.total, self.counts)
    }
}

/// What one instant did.
struct Instant {
    restarted: bool,
    /// A condition the equations read switched (with or without a restart).
    switched: bool,
    stop: bool,
}

/// The SUNDIALS direction of the crossing that makes `lhs cmp rhs` true (`lhs - rhs` falls
/// through zero for `<`, rises for `>`).
fn true_direction(cmp: CmpOp) -> i32 {
    match cmp {
        CmpOp::Lt | CmpOp::Le => -1,
        CmpOp::Gt | CmpOp::Ge => 1,
    }
}

fn sim_error(make: impl FnOnce(String) -> SimError + 'static) -> LoopError {
    LoopError::Sim(Box::new(make))
}

fn chattering(what: String, loc: Option<Location>, t: f64, how: Chatter) -> LoopError {
    sim_error(move |model| SimError::Chattering {
        model,
        what,
        loc,
        t,
        how,
    })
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
