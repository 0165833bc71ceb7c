//! Explaining a failed run in the model's names.
//!
//! The callbacks keep running at full speed: when an evaluation is not finite the adapter only
//! copies the point into buffers sized once ([`FaultPoint`](super::adapter::FaultPoint)) and
//! the integrator retries with a smaller step, which is what a too-large trial step needs. Only
//! when the integrator gives up does this module look at the point: it evaluates every flat
//! variable there (the recorded outputs) and asks the model's [`SourceTable`] which equation
//! the non-finite value came from ([`SourceTable::diagnose_equations`]), which operation failed
//! and with which values. A failed consistent initialisation is explained the same way, by the
//! residual of each equation at the last point IDA tried.

use fairway_solver::{Solver, SolverError};

use super::adapter::{Adapted, Evaluation, Inputs, Integrator, Resume};
use super::error::SimError;
use super::model::CompiledModel;
use super::options::SimOptions;
use crate::eval::{Compiled, Explicit, Implicit, Point};
use crate::reduce::{FlatPoint, SlotId, SourceTable};

/// The values of every flat variable and every slot's derivative at a point, for one form of
/// the compiled model.
pub(super) trait FlatValues {
    /// `(outputs, rates)` at `(t, y, yp)` with the inputs' parameters and modes `modes`.
    fn flat_values(&self, inputs: &mut Inputs, at: &Point<'_>) -> (Vec<f64>, Vec<f64>);
}

impl FlatValues for Compiled<Implicit> {
    fn flat_values(&self, inputs: &mut Inputs, at: &Point<'_>) -> (Vec<f64>, Vec<f64>) {
        let mut out = vec![0.0; self.n_outputs()];
        self.outputs(&mut inputs.ws, at, &mut out);
        (out, at.yp.to_vec())
    }
}

impl FlatValues for Compiled<Explicit> {
    fn flat_values(&self, inputs: &mut Inputs, at: &Point<'_>) -> (Vec<f64>, Vec<f64>) {
        let mut out = vec![0.0; self.n_outputs()];
        self.outputs(&mut inputs.ws, at, &mut out);
        let mut rates = vec![0.0; self.n_y()];
        self.rhs(&mut inputs.ws, at, &mut rates);
        (out, rates)
    }
}

/// Where a failure is explained: the fault point the callbacks recorded, or the integrator's
/// current point.
enum At {
    Recorded,
    Current,
}

/// The error for `err`, raised by `solver` while integrating `model`: a non-finite evaluation
/// or a failed initialisation explained in the model's names, the step budget named by its
/// option, anything else as the integrator reported it.
pub(super) fn explain<F>(
    model: &CompiledModel,
    solver: &mut Solver<F>,
    opts: &SimOptions,
    err: SolverError,
) -> SimError
where
    F: Resume,
    F::System: Adapted,
    Compiled<<F::System as Adapted>::Form>: FlatValues,
{
    let name = model.name().to_string();
    let recorded = solver.system_mut().split().1.fault.what;
    match err {
        SolverError::TooMuchWork { t, steps, .. } => {
            // A non-finite evaluation right where the integrator stalled is why it stalled
            // (each step towards it fails and the step size creeps down).
            let tf = solver.system_mut().split().1.fault.t;
            let near_fault = recorded.is_some() && close(tf, t, opts);
            let near = near_fault.then(|| {
                let e = SolverError::NonFinite {
                    t: tf,
                    what: "residual",
                    index: 0,
                    steps,
                };
                Box::new(explain(model, solver, opts, e))
            });
            SimError::TooMuchWork {
                model: name,
                t,
                steps,
                max_steps: opts.max_steps,
                near,
            }
        }
        SolverError::NonFinite { what, .. } if what == "y" || what == "yp" => {
            let (t, flat) = flat_at(model, solver, At::Current);
            let at = flat.point(t);
            SimError::NonFinite {
                model: name,
                what: Evaluation::Residual,
                t,
                culprit: model.sources().diagnose_equations(&at).map(Box::new),
                variables: model.sources().non_finite_variables(&at),
                solver: Box::new(err),
            }
        }
        SolverError::NonFinite { .. }
        | SolverError::ResidualFailed { .. }
        | SolverError::JacobianFailed { .. }
        | SolverError::RootFunctionFailed { .. }
            if recorded.is_some() =>
        {
            let what = recorded.unwrap_or(Evaluation::Residual);
            let (t, flat) = flat_at(model, solver, At::Recorded);
            let at = flat.point(t);
            let sources = model.sources();
            let culprit = match what {
                Evaluation::Jacobian => sources
                    .diagnose_jacobian(&at)
                    .or_else(|| sources.diagnose_equations(&at)),
                _ => sources.diagnose_equations(&at),
            };
            SimError::NonFinite {
                model: name,
                what,
                t,
                culprit: culprit.map(Box::new),
                variables: sources.non_finite_variables(&at),
                solver: Box::new(err),
            }
        }
        SolverError::InitialConditionFailed { t, .. } => {
            let which = if recorded.is_some() {
                At::Recorded
            } else {
                At::Current
            };
            let (_, flat) = flat_at(model, solver, which);
            let at = flat.point(t);
            let unknowns = algebraic_unknowns(model, &flat.y);
            SimError::InitialConditions {
                model: name,
                t,
                residuals: model.sources().residuals(&at),
                unknowns,
                solver: Box::new(err),
            }
        }
        source => SimError::Solver {
            model: name,
            source,
        },
    }
}

/// A non-finite recorded variable (the recorder's [`SimError::NonFiniteOutput`]) explained by
/// the equation it came from, at the integrator's current point (where the row was recorded).
pub(super) fn explain_output<F>(
    model: &CompiledModel,
    solver: &mut Solver<F>,
    err: SimError,
) -> SimError
where
    F: Resume,
    F::System: Adapted,
    Compiled<<F::System as Adapted>::Form>: FlatValues,
{
    match err {
        SimError::NonFiniteOutput { name, value, t, .. } => {
            let (tc, flat) = flat_at(model, solver, At::Current);
            let culprit = model
                .sources()
                .diagnose_equations(&flat.point(tc))
                .map(Box::new);
            SimError::NonFiniteOutput {
                name,
                value,
                t,
                culprit,
            }
        }
        other => other,
    }
}

/// Whether a fault at `tf` is close enough to the stall at `t` to be its cause: within a
/// millionth of the simulated span.
fn close(tf: f64, t: f64, opts: &SimOptions) -> bool {
    (tf - t).abs() <= 1e-6 * (opts.t_end - opts.t_start).abs().max(t.abs())
}

/// The values a [`FlatPoint`] borrows.
struct Flat {
    vars: Vec<f64>,
    rates: Vec<f64>,
    p: Vec<f64>,
    y: Vec<f64>,
}

impl Flat {
    fn point(&self, t: f64) -> FlatPoint<'_> {
        FlatPoint {
            t,
            vars: &self.vars,
            rates: &self.rates,
            p: &self.p,
        }
    }
}

/// Time and flat values at the recorded fault point or the integrator's current point.
fn flat_at<F>(model: &CompiledModel, solver: &mut Solver<F>, which: At) -> (f64, Flat)
where
    F: Resume,
    F::System: Adapted,
    Compiled<<F::System as Adapted>::Form>: FlatValues,
{
    let (t_now, y_now) = (solver.t(), solver.y().to_vec());
    let mut yp_now = vec![0.0; y_now.len()];
    Integrator::derivative(solver, &mut yp_now);
    let (m, inputs) = solver.system_mut().split();
    let (t, y, yp, modes) = match which {
        At::Recorded => (
            inputs.fault.t,
            inputs.fault.y.clone(),
            inputs.fault.yp.clone(),
            inputs.fault.modes.clone(),
        ),
        At::Current => (t_now, y_now, yp_now, inputs.modes.clone()),
    };
    let p = inputs.p.clone();
    let at = Point {
        t,
        y: &y,
        yp: &yp,
        p: &p,
        modes: &modes,
    };
    let (mut vars, rates) = m.flat_values(inputs, &at);
    vars.truncate(model.n_vars());
    (t, Flat { vars, rates, p, y })
}

/// The algebraic slots (after the states) with their values in `y`.
fn algebraic_unknowns(model: &CompiledModel, y: &[f64]) -> Vec<crate::reduce::NamedValue> {
    model
        .slots()
        .iter()
        .skip(model.n_states())
        .map(|(k, name)| crate::reduce::NamedValue {
            name: name.to_string(),
            value: y.get(k.index()).copied().unwrap_or(f64::NAN),
        })
        .collect()
}

/// The error for a parameter vector with a non-finite entry, explained by the parameter
/// expression where it arose (`None`: a value given as non-finite, not computed).
pub(super) fn parameter_error(sources: &SourceTable, p: &[f64]) -> Option<SimError> {
    sources
        .diagnose_parameters(p)
        .map(|culprit| SimError::Parameter {
            culprit: Box::new(culprit),
        })
}

/// The error for a non-finite start value of `slot`.
pub(super) fn start_error(model: &CompiledModel, p: &[f64], slot: SlotId, value: f64) -> SimError {
    SimError::BadStart {
        name: model.slots().name(slot).to_string(),
        value,
        culprit: model.sources().diagnose_start(slot, p, value).map(Box::new),
    }
}
