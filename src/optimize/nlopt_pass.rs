//! One NLopt pass. This is the only file of the project that imports `nlopt`: everything NLopt
//! calls, returns or needs configured is translated here, into [`Evaluator`] calls on the way in
//! and [`StopReason`]s and [`OptimizeError`]s on the way out.
//!
//! NLopt calls the objective from C. A panic there must not unwind through C frames (Rust aborts
//! the process when it tries), so [`Evaluator::evaluate`] catches it, records its message,
//! answers every later call with the failure value without evaluating, and the pass reports
//! [`OptimizeError::Panicked`] once NLopt has returned. An observer that asks to stop
//! ([`ControlFlow::Break`]) is handled the same way without the error: the `nlopt` crate gives
//! the objective no handle to call NLopt's force-stop with, so every later call is answered
//! with the failure value at once, NLopt runs out its (now instantaneous) budget or converges on
//! the flat answers, and its best point is one evaluated before the stop.

use std::ops::ControlFlow;
use std::panic::{catch_unwind, AssertUnwindSafe};

use nlopt::{Algorithm, FailState, Nlopt, SuccessState, Target};

use super::settings::{Budget, GlobalAlgorithm, LocalAlgorithm};
use super::{Evaluation, OptimizeError, Pass, StopReason};

/// Counts, screens and observes every evaluation of a fit, across its passes.
pub(super) struct Evaluator<'a> {
    objective: &'a mut dyn FnMut(&[f64]) -> f64,
    observer: &'a mut dyn FnMut(&Evaluation) -> ControlFlow<()>,
    failure_value: f64,
    /// The pass being run (reported to the observer).
    pub pass: Pass,
    /// Objective calls so far.
    pub evaluations: usize,
    /// Calls that returned a non-finite value.
    pub failures: usize,
    /// The message of a panic of the objective or the observer, once one happened.
    pub panic: Option<String>,
    /// Whether the observer asked to stop.
    pub stopped: bool,
}

impl<'a> Evaluator<'a> {
    pub fn new(
        objective: &'a mut dyn FnMut(&[f64]) -> f64,
        observer: &'a mut dyn FnMut(&Evaluation) -> ControlFlow<()>,
        failure_value: f64,
    ) -> Self {
        Self {
            objective,
            observer,
            failure_value,
            pass: Pass::Start,
            evaluations: 0,
            failures: 0,
            panic: None,
            stopped: false,
        }
    }

    /// The objective at `x`, a non-finite value replaced by the failure value.
    pub fn evaluate(&mut self, x: &[f64]) -> f64 {
        if self.panic.is_some() || self.stopped {
            return self.failure_value;
        }
        let index = self.evaluations;
        let result = catch_unwind(AssertUnwindSafe(|| {
            let raw = (self.objective)(x);
            let failed = !raw.is_finite();
            let value = if failed { self.failure_value } else { raw };
            let flow = (self.observer)(&Evaluation {
                pass: self.pass,
                index,
                x,
                value,
                failed,
            });
            (value, failed, flow.is_break())
        }));
        self.evaluations += 1;
        match result {
            Ok((value, failed, stop)) => {
                self.failures += usize::from(failed);
                self.stopped |= stop;
                value
            }
            Err(payload) => {
                self.panic = Some(panic_message(payload.as_ref()));
                self.failure_value
            }
        }
    }
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(a panic without a message)".to_string()
    }
}

/// One pass as NLopt runs it.
pub(super) struct PassSpec<'s> {
    /// The algorithm.
    pub algorithm: AnyAlgorithm,
    /// When it stops.
    pub budget: Budget,
    /// Population (0: NLopt's default).
    pub population: u32,
    /// Initial step per coordinate (`None`: NLopt's default).
    pub initial_step: Option<&'s [f64]>,
    /// Seed NLopt's (thread-local) generator with this right before the pass.
    pub seed: Option<u64>,
}

/// A global or a local algorithm.
#[derive(Clone, Copy, Debug)]
pub(super) enum AnyAlgorithm {
    Global(GlobalAlgorithm),
    Local(LocalAlgorithm),
}

impl AnyAlgorithm {
    fn nlopt(self) -> Algorithm {
        match self {
            Self::Global(GlobalAlgorithm::Crs2Lm) => Algorithm::Crs2Lm,
            Self::Global(GlobalAlgorithm::Esch) => Algorithm::Esch,
            Self::Global(GlobalAlgorithm::Isres) => Algorithm::Isres,
            Self::Global(GlobalAlgorithm::DirectL) => Algorithm::DirectL,
            Self::Local(LocalAlgorithm::Bobyqa) => Algorithm::Bobyqa,
            Self::Local(LocalAlgorithm::Sbplx) => Algorithm::Sbplx,
            Self::Local(LocalAlgorithm::NelderMead) => Algorithm::Neldermead,
        }
    }
}

/// NLopt's view of the objective: the evaluator travels as NLopt's user data.
fn trampoline(x: &[f64], _gradient: Option<&mut [f64]>, ev: &mut &mut Evaluator<'_>) -> f64 {
    ev.evaluate(x)
}

/// Runs one pass from `x` inside `[lower, upper]`; `x` becomes the point NLopt returns, and the
/// result is its stop reason and objective value there. NLopt's failure states that still leave
/// its best point in `x` (round-off limited, forced stop, generic failure) are stop reasons;
/// refusing its input (invalid arguments, out of memory) is an error.
pub(super) fn run(
    ev: &mut Evaluator<'_>,
    spec: &PassSpec<'_>,
    lower: &[f64],
    upper: &[f64],
    x: &mut [f64],
) -> Result<(StopReason, f64), OptimizeError> {
    let pass = ev.pass;
    let refused = |what: &'static str| move |_: FailState| OptimizeError::Refused { pass, what };
    let mut opt = Nlopt::new(
        spec.algorithm.nlopt(),
        x.len(),
        trampoline,
        Target::Minimize,
        &mut *ev,
    );
    opt.set_lower_bounds(lower)
        .map_err(refused("lower bounds"))?;
    opt.set_upper_bounds(upper)
        .map_err(refused("upper bounds"))?;
    opt.set_maxeval(spec.budget.max_evals)
        .map_err(refused("evaluation budget"))?;
    if spec.budget.xtol_rel > 0.0 {
        opt.set_xtol_rel(spec.budget.xtol_rel)
            .map_err(refused("relative x tolerance"))?;
    }
    if spec.budget.ftol_rel > 0.0 {
        opt.set_ftol_rel(spec.budget.ftol_rel)
            .map_err(refused("relative objective tolerance"))?;
    }
    if spec.population > 0 {
        opt.set_population(spec.population as usize)
            .map_err(refused("population"))?;
    }
    if let Some(step) = spec.initial_step {
        opt.set_initial_step(step)
            .map_err(refused("initial step"))?;
    }
    if let Some(seed) = spec.seed {
        Nlopt::<fn(&[f64], Option<&mut [f64]>, &mut ()) -> f64, ()>::srand_seed(Some(seed));
    }
    let outcome = opt.optimize(x);
    drop(opt);
    if let Some(message) = ev.panic.take() {
        return Err(OptimizeError::Panicked { pass, message });
    }
    match outcome {
        Ok((s, value)) => Ok((success(s), value)),
        Err((FailState::RoundoffLimited, value)) => Ok((StopReason::RoundoffLimited, value)),
        Err((FailState::ForcedStop, value)) => Ok((StopReason::ForcedStop, value)),
        Err((FailState::Failure, value)) => Ok((StopReason::Failure, value)),
        Err((FailState::InvalidArgs, _)) => Err(OptimizeError::Refused {
            pass,
            what: "arguments",
        }),
        Err((FailState::OutOfMemory, _)) => Err(OptimizeError::Refused {
            pass,
            what: "memory request (out of memory)",
        }),
    }
}

fn success(s: SuccessState) -> StopReason {
    match s {
        SuccessState::Success => StopReason::Success,
        SuccessState::StopValReached => StopReason::StopValueReached,
        SuccessState::FtolReached => StopReason::FtolReached,
        SuccessState::XtolReached => StopReason::XtolReached,
        SuccessState::MaxEvalReached => StopReason::MaxEvalsReached,
        SuccessState::MaxTimeReached => StopReason::MaxTimeReached,
    }
}
