//! The optimization layer every fit of the project uses (the aerodynamic calibration, the
//! golfer calibration, the coming swing optimizer): [`fit`] minimises a closure inside a box with
//! a global pass and then a local pass from the point the global pass kept.
//!
//! # What a fit does
//! 1. The start is checked against the bounds and evaluated.
//! 2. The **global pass** ([`GlobalAlgorithm`]) searches the box. NLopt's random generator is
//!    seeded with [`Settings::seed`] right before it, inside this call: the same seed gives the
//!    same fit, bit for bit, whatever ran before. NLopt (2.9, built with thread-local storage)
//!    keeps its generator per thread, so fits in parallel threads neither disturb each other
//!    nor depend on which thread runs them — the multistart of the swing optimizer runs one fit
//!    per thread. The pass's point is kept only if it is better than the start (DIRECT-L never
//!    looks at the start, a short stochastic search may end worse than it).
//! 3. The **local pass** ([`LocalAlgorithm`]) polishes from the kept point, which it replaces
//!    unless it ended worse.
//!
//! A pass with an evaluation budget of 0 is skipped ([`StopReason::Skipped`]).
//!
//! # Failed evaluations
//! The objective is `FnMut(&[f64]) -> f64`; it says that an evaluation failed (a simulation that
//! did not finish, a metric that does not exist) by returning a non-finite value, e.g.
//! `f64::INFINITY`. The algorithms are given [`Settings::failure_value`] instead, and
//! [`Fit::failures`] counts them. A caller that prefers its own penalty may return it directly,
//! as the calibrations do. A panic in the objective stops the fit with
//! [`OptimizeError::Panicked`]; it never unwinds through NLopt's C code.
//!
//! # Observing and stopping early
//! [`fit_observed`] calls an observer after every evaluation ([`Evaluation`]: the pass, the
//! point, the value), for logs and convergence plots; [`fit`] is it without one.
//! [`fit_controlled`]'s observer also decides whether to go on: [`ControlFlow::Break`] (a
//! Ctrl-C, a time limit of the caller's) ends the fit after that evaluation with the best point
//! so far, the pass it happened in and every later one reporting [`StopReason::Interrupted`]
//! ([`Fit::interrupted`]).
//!
//! Only `nlopt_pass` touches the `nlopt` crate.

mod nlopt_pass;
pub mod settings;
#[cfg(test)]
mod tests;

use std::fmt;
use std::ops::ControlFlow;
use std::time::Instant;

use serde::Serialize;
use thiserror::Error;

use self::nlopt_pass::{AnyAlgorithm, Evaluator, PassSpec};
pub use self::settings::{
    Budget, GlobalAlgorithm, GlobalPass, LocalAlgorithm, LocalPass, Settings, FAILURE_VALUE,
};

/// The closed interval a coordinate may take. Equal bounds hold the coordinate fixed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Bound {
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
}

impl Bound {
    /// `[lower, upper]`.
    pub fn new(lower: f64, upper: f64) -> Self {
        Self { lower, upper }
    }

    /// `x` moved into the interval.
    pub fn clamp(&self, x: f64) -> f64 {
        x.clamp(self.lower, self.upper)
    }

    /// Whether `x` is a finite number inside the interval.
    pub fn contains(&self, x: f64) -> bool {
        x.is_finite() && x >= self.lower && x <= self.upper
    }
}

/// The stages of a fit, for reports and errors.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Pass {
    /// The evaluation of the start.
    Start,
    /// The global pass.
    Global,
    /// The local pass.
    Local,
}

impl fmt::Display for Pass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Start => "start",
            Self::Global => "global",
            Self::Local => "local",
        })
    }
}

/// Why a pass stopped. Every reason leaves a usable best point; a pass that could not run at
/// all is an [`OptimizeError`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum StopReason {
    /// Not run: its evaluation budget was 0.
    Skipped,
    /// NLopt's generic success.
    Success,
    /// The objective reached a requested stop value.
    StopValueReached,
    /// The objective changed by less than the relative tolerance.
    FtolReached,
    /// Every coordinate changed by less than the relative tolerance.
    XtolReached,
    /// The evaluation budget is spent.
    MaxEvalsReached,
    /// The time budget is spent.
    MaxTimeReached,
    /// Round-off kept the algorithm from progressing; its best point stands.
    RoundoffLimited,
    /// The pass was stopped from outside.
    ForcedStop,
    /// NLopt's generic failure; its best point stands.
    Failure,
    /// The observer of [`fit_controlled`] asked to stop during this pass or before it (a pass
    /// that never started has 0 evaluations); the best point so far stands.
    Interrupted,
}

/// What one pass did.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PassReport {
    /// Why it stopped.
    pub stop: StopReason,
    /// Objective evaluations it made.
    pub evaluations: usize,
    /// The objective at the point kept after it (for a skipped or worse pass, the point before).
    pub value: f64,
}

/// The result of [`fit`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Fit {
    /// The best point (the kept point after the local pass).
    pub x: Vec<f64>,
    /// The objective there.
    pub value: f64,
    /// The objective at the start.
    pub start_value: f64,
    /// The global pass.
    pub global: PassReport,
    /// The local pass.
    pub local: PassReport,
    /// Objective evaluations in total, the start's included.
    pub evaluations: usize,
    /// Evaluations that failed (returned a non-finite value).
    pub failures: usize,
    /// Wall time, s.
    pub seconds: f64,
}

impl Fit {
    /// Whether the fit was stopped early by its observer ([`fit_controlled`]).
    pub fn interrupted(&self) -> bool {
        self.global.stop == StopReason::Interrupted || self.local.stop == StopReason::Interrupted
    }
}

/// One evaluation, as [`fit_observed`]'s observer sees it.
#[derive(Clone, Copy, Debug)]
pub struct Evaluation<'x> {
    /// The pass that asked for it.
    pub pass: Pass,
    /// Its number in the fit, from 0 (the start).
    pub index: usize,
    /// The point.
    pub x: &'x [f64],
    /// The value the algorithm is given (the failure value if it failed).
    pub value: f64,
    /// Whether the objective returned a non-finite value.
    pub failed: bool,
}

/// Why a fit could not run.
#[derive(Debug, Error)]
pub enum OptimizeError {
    /// The start and the bounds have different lengths, or there is nothing to fit.
    #[error("the start has {start} coordinates and there are {bounds} bounds (at least one of each needed)")]
    Dimension {
        /// Coordinates of the start.
        start: usize,
        /// Number of bounds.
        bounds: usize,
    },
    /// A bound that is not a finite interval.
    #[error("bound {index}: [{lower}, {upper}] is not a finite interval")]
    BadBound {
        /// Which coordinate.
        index: usize,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// A start coordinate outside its bounds (or not finite).
    #[error("coordinate {index} of the start, {value}, is outside [{lower}, {upper}]")]
    StartOutsideBounds {
        /// Which coordinate.
        index: usize,
        /// Its value.
        value: f64,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// A setting that no pass can use (a NaN tolerance, a non-positive step).
    #[error("optimizer setting `{name}` = {value} is not usable")]
    BadSetting {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// NLopt rejected a setting or the pass itself.
    #[error("NLopt refused the {pass} pass's {what}")]
    Refused {
        /// The pass.
        pass: Pass,
        /// What it refused.
        what: &'static str,
    },
    /// The objective (or the observer) panicked; the fit stopped.
    #[error("the objective panicked during the {pass} pass: {message}")]
    Panicked {
        /// The pass.
        pass: Pass,
        /// The panic's message.
        message: String,
    },
}

/// Minimises `objective` inside `bounds` from `start`: a global pass, then a local pass (see
/// the module docs).
///
/// # Errors
/// Bad input ([`OptimizeError::Dimension`], [`OptimizeError::BadBound`],
/// [`OptimizeError::StartOutsideBounds`], [`OptimizeError::BadSetting`]), NLopt refusing a pass,
/// or a panic of the objective.
pub fn fit(
    objective: impl FnMut(&[f64]) -> f64,
    start: &[f64],
    bounds: &[Bound],
    settings: &Settings,
) -> Result<Fit, OptimizeError> {
    fit_observed(objective, start, bounds, settings, |_| {})
}

/// [`fit`], calling `observer` after every evaluation.
///
/// # Errors
/// As [`fit`].
pub fn fit_observed(
    objective: impl FnMut(&[f64]) -> f64,
    start: &[f64],
    bounds: &[Bound],
    settings: &Settings,
    mut observer: impl FnMut(&Evaluation),
) -> Result<Fit, OptimizeError> {
    fit_controlled(objective, start, bounds, settings, |e| {
        observer(e);
        ControlFlow::Continue(())
    })
}

/// [`fit`], calling `observer` after every evaluation and stopping early when it returns
/// [`ControlFlow::Break`] (see the module docs).
///
/// # Errors
/// As [`fit`].
pub fn fit_controlled(
    mut objective: impl FnMut(&[f64]) -> f64,
    start: &[f64],
    bounds: &[Bound],
    settings: &Settings,
    mut observer: impl FnMut(&Evaluation) -> ControlFlow<()>,
) -> Result<Fit, OptimizeError> {
    check(start, bounds, settings)?;
    let began = Instant::now();
    let bx = BoxBounds {
        lower: bounds.iter().map(|b| b.lower).collect(),
        upper: bounds.iter().map(|b| b.upper).collect(),
    };
    let mut ev = Evaluator::new(&mut objective, &mut observer, settings.failure_value);

    let start_value = ev.evaluate(start);
    if let Some(message) = ev.panic.take() {
        return Err(OptimizeError::Panicked {
            pass: Pass::Start,
            message,
        });
    }
    let mut kept = Kept {
        x: start.to_vec(),
        value: start_value,
    };

    let g = &settings.global;
    let spec = PassSpec {
        algorithm: AnyAlgorithm::Global(g.algorithm),
        budget: g.budget,
        population: g.population,
        initial_step: None,
        seed: Some(settings.seed),
    };
    let (global, seeded) = if ev.stopped {
        (interrupted(kept.value), false)
    } else if g.budget.max_evals == 0 {
        (skipped(kept.value), false)
    } else {
        let (stop, evaluations) = run_pass(&mut ev, Pass::Global, &spec, &bx, &mut kept, false)?;
        let value = kept.value;
        (
            PassReport {
                stop,
                evaluations,
                value,
            },
            true,
        )
    };

    let l = &settings.local;
    // A fixed coordinate gets any positive step: NLopt rejects zero and ignores the coordinate.
    let step: Vec<f64> = bounds
        .iter()
        .map(|b| {
            let range = b.upper - b.lower;
            if range > 0.0 {
                l.step_fraction * range
            } else {
                1.0
            }
        })
        .collect();
    let spec = PassSpec {
        algorithm: AnyAlgorithm::Local(l.algorithm),
        budget: l.budget,
        population: 0,
        initial_step: Some(&step),
        // Seeded here only if the global pass did not run, so that a stochastic local
        // algorithm would repeat too.
        seed: (!seeded).then_some(settings.seed),
    };
    let local = if ev.stopped {
        interrupted(kept.value)
    } else if l.budget.max_evals == 0 {
        skipped(kept.value)
    } else {
        let (stop, evaluations) = run_pass(&mut ev, Pass::Local, &spec, &bx, &mut kept, true)?;
        let value = kept.value;
        PassReport {
            stop,
            evaluations,
            value,
        }
    };

    Ok(Fit {
        x: kept.x,
        value: kept.value,
        start_value,
        global,
        local,
        evaluations: ev.evaluations,
        failures: ev.failures,
        seconds: began.elapsed().as_secs_f64(),
    })
}

fn skipped(value: f64) -> PassReport {
    PassReport {
        stop: StopReason::Skipped,
        evaluations: 0,
        value,
    }
}

/// A pass that did not start because the observer had asked to stop.
fn interrupted(value: f64) -> PassReport {
    PassReport {
        stop: StopReason::Interrupted,
        evaluations: 0,
        value,
    }
}

/// The box as NLopt takes it.
struct BoxBounds {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

/// The point a fit keeps between passes and its objective value.
struct Kept {
    x: Vec<f64>,
    value: f64,
}

/// Runs one pass from the kept point and keeps its result if it is better (or, with
/// `ties_win`, as good); returns the stop reason and the pass's evaluations.
fn run_pass(
    ev: &mut Evaluator<'_>,
    pass: Pass,
    spec: &PassSpec<'_>,
    bx: &BoxBounds,
    kept: &mut Kept,
    ties_win: bool,
) -> Result<(StopReason, usize), OptimizeError> {
    ev.pass = pass;
    let before = ev.evaluations;
    let mut trial = kept.x.clone();
    let (stop, value) = nlopt_pass::run(ev, spec, &bx.lower, &bx.upper, &mut trial)?;
    let stop = if ev.stopped {
        StopReason::Interrupted
    } else {
        stop
    };
    if value < kept.value || (ties_win && value == kept.value) {
        kept.x = trial;
        kept.value = value;
    }
    Ok((stop, ev.evaluations - before))
}

/// Rejects what NLopt would reject with a bare "invalid arguments", naming the culprit.
fn check(start: &[f64], bounds: &[Bound], settings: &Settings) -> Result<(), OptimizeError> {
    if start.len() != bounds.len() || start.is_empty() {
        return Err(OptimizeError::Dimension {
            start: start.len(),
            bounds: bounds.len(),
        });
    }
    for (index, b) in bounds.iter().enumerate() {
        if !(b.lower.is_finite() && b.upper.is_finite() && b.lower <= b.upper) {
            return Err(OptimizeError::BadBound {
                index,
                lower: b.lower,
                upper: b.upper,
            });
        }
    }
    for (index, (&value, b)) in start.iter().zip(bounds).enumerate() {
        if !b.contains(value) {
            return Err(OptimizeError::StartOutsideBounds {
                index,
                value,
                lower: b.lower,
                upper: b.upper,
            });
        }
    }
    let usable = [
        ("global.xtol_rel", settings.global.budget.xtol_rel, false),
        ("global.ftol_rel", settings.global.budget.ftol_rel, false),
        ("local.xtol_rel", settings.local.budget.xtol_rel, false),
        ("local.ftol_rel", settings.local.budget.ftol_rel, false),
        ("local.step_fraction", settings.local.step_fraction, true),
        ("failure_value", settings.failure_value, false),
    ];
    for (name, value, positive) in usable {
        if !value.is_finite() || (positive && value <= 0.0) {
            return Err(OptimizeError::BadSetting { name, value });
        }
    }
    Ok(())
}
