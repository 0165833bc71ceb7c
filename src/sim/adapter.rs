//! The compiled evaluators seen as SUNDIALS systems, and a common face for both integrators so
//! that one event loop drives either.
//!
//! [`Adapter<K>`](Adapter) wraps a [`Compiled<K>`](Compiled) of either form; it is a `DaeSystem`
//! for the implicit form and an `OdeSystem` for the explicit one. [`Integrator`] is implemented
//! once for every `fairway_solver::Solver<F>` that drives an adapter; the two things IDA and
//! CVODE do differently for the event loop (where `y'` comes from, how to restart) are the
//! [`Resume`] trait of each family.

use fairway_solver::{
    CallbackError, CvodeFamily, DaeSystem, DenseMatMut, Family, IdaFamily, Mode, OdeSystem, Solver,
    SolverError, Stats, StepOutcome,
};

use crate::eval::{Compiled, Explicit, Implicit, Point, Workspace};
use crate::expr::{CmpOp, ExprId};

/// Parameters, held event modes and scratch: what a callback needs beside the state.
pub struct Inputs {
    /// Parameter vector, shape `[n_p]`.
    pub p: Vec<f64>,
    /// Held branch of each event-guarded `if`, shape `[n_crossings]`.
    pub modes: Vec<bool>,
    /// Evaluator scratch.
    pub ws: Workspace,
    /// The last evaluation that was not finite (or, while tracing, the last residual
    /// evaluation), kept so that a failure can be explained in the model's names.
    pub fault: FaultPoint,
}

/// Which evaluation a [`FaultPoint`] comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Evaluation {
    /// The residual (IDA).
    Residual,
    /// The right-hand side (CVODE).
    Rhs,
    /// The Jacobian.
    Jacobian,
    /// The root functions (event conditions).
    Roots,
}

/// Where an evaluation was not finite: time, state, derivative and modes, copied into buffers
/// sized once (recording never allocates, so the callbacks stay allocation-free).
///
/// A non-finite value from a too-large trial step is normal (the integrator retries with a
/// smaller one), so recording is not failing: the simulator reads the point only when the
/// integrator gives up.
#[derive(Clone, Debug)]
pub struct FaultPoint {
    /// Which evaluation, `None` while nothing was recorded.
    pub what: Option<Evaluation>,
    /// Time, s.
    pub t: f64,
    /// State, shape `[n_y]`.
    pub y: Vec<f64>,
    /// Derivative, shape `[n_y]` (the implicit form only; zeros for the explicit one).
    pub yp: Vec<f64>,
    /// Held modes, shape `[n_crossings]`.
    pub modes: Vec<bool>,
    /// While true, every residual evaluation is recorded (finite or not): consistent
    /// initialisation uses it to report the last values it tried.
    pub trace: bool,
}

impl FaultPoint {
    /// Nothing recorded yet, buffers for `n_y` unknowns and `n_modes` held modes.
    pub fn new(n_y: usize, n_modes: usize) -> Self {
        Self {
            what: None,
            t: 0.0,
            y: vec![0.0; n_y],
            yp: vec![0.0; n_y],
            modes: vec![false; n_modes],
            trace: false,
        }
    }

    /// Records the point (no allocation: the buffers have their final sizes).
    fn record(&mut self, what: Evaluation, t: f64, y: &[f64], yp: &[f64], modes: &[bool]) {
        self.what = Some(what);
        self.t = t;
        self.y.copy_from_slice(y);
        if yp.len() == self.yp.len() {
            self.yp.copy_from_slice(yp);
        }
        self.modes.copy_from_slice(modes);
    }
}

impl Inputs {
    /// Inputs for `model` with parameters `p`, each held mode set from its condition at the start
    /// point `(t0, y0, yp0)` (`yp0` may be empty for the explicit form, which never reads it).
    pub fn at_start<K>(model: &Compiled<K>, p: &[f64], t0: f64, y0: &[f64], yp0: &[f64]) -> Self {
        let mut ws = model.workspace();
        let mut modes = vec![false; model.n_crossings()];
        let at = Point {
            t: t0,
            y: y0,
            yp: yp0,
            p,
            modes: &[],
        };
        model.conditions(&mut ws, &at, &mut modes);
        Inputs {
            p: p.to_vec(),
            fault: FaultPoint::new(model.n_y(), modes.len()),
            modes,
            ws,
        }
    }

    /// Runs `f` with the scratch and the evaluation point `(t, y, yp)` built from these
    /// parameters and modes (one place that splits the borrows, for every callback).
    fn at<R>(
        &mut self,
        t: f64,
        y: &[f64],
        yp: &[f64],
        f: impl FnOnce(&mut Workspace, &Point<'_>) -> R,
    ) -> R {
        let at = Point {
            t,
            y,
            yp,
            p: &self.p,
            modes: &self.modes,
        };
        f(&mut self.ws, &at)
    }
}

impl Inputs {
    /// Remembers the point when `out` is not finite (or always, while tracing residuals). The
    /// callback still returns `Ok`: the solver crate's trampoline sees the non-finite entry,
    /// asks the integrator to retry with a smaller step and, if the integrator gives up, names
    /// the entry in its error ([`SolverError::NonFinite`]); the simulator then explains it with
    /// this point.
    fn check(&mut self, what: Evaluation, t: f64, y: &[f64], yp: &[f64], out: &[f64]) {
        let traced = self.fault.trace && what == Evaluation::Residual;
        if traced || !out.iter().all(|v| v.is_finite()) {
            self.fault.record(what, t, y, yp, &self.modes);
        }
    }
}

/// A compiled evaluator of form `K` with its inputs, as the integrator calls it.
pub struct Adapter<'m, K> {
    /// The compiled system.
    pub model: &'m Compiled<K>,
    /// Inputs.
    pub inputs: Inputs,
}

/// The residual system for IDA.
pub type DaeAdapter<'m> = Adapter<'m, Implicit>;

/// The explicit ODE for CVODE.
pub type OdeAdapter<'m> = Adapter<'m, Explicit>;

impl<'m, K> Adapter<'m, K> {
    /// The adapter for `model` with parameters `p`, its held modes set at the start point.
    pub fn at_start(model: &'m Compiled<K>, p: &[f64], t0: f64, y0: &[f64], yp0: &[f64]) -> Self {
        let inputs = Inputs::at_start(model, p, t0, y0, yp0);
        Adapter { model, inputs }
    }
}

impl DaeSystem for DaeAdapter<'_> {
    fn len(&self) -> usize {
        self.model.n_y()
    }

    fn residual(
        &mut self,
        t: f64,
        y: &[f64],
        yp: &[f64],
        out: &mut [f64],
    ) -> Result<(), CallbackError> {
        let m = self.model;
        self.inputs.at(t, y, yp, |ws, at| m.residual(ws, at, out));
        self.inputs.check(Evaluation::Residual, t, y, yp, out);
        Ok(())
    }

    fn has_jacobian(&self) -> bool {
        true
    }

    fn jacobian(
        &mut self,
        t: f64,
        cj: f64,
        y: &[f64],
        yp: &[f64],
        jac: &mut DenseMatMut<'_>,
    ) -> Result<(), CallbackError> {
        let m = self.model;
        self.inputs.at(t, y, yp, |ws, at| {
            m.jacobian_dense(ws, at, cj, jac.as_col_major_mut())
        });
        self.inputs
            .check(Evaluation::Jacobian, t, y, yp, jac.as_col_major());
        Ok(())
    }

    fn jacobian_pattern(&self) -> Option<&[(u32, u32)]> {
        Some(self.model.jacobian_pattern())
    }

    fn jacobian_values(
        &mut self,
        t: f64,
        cj: f64,
        y: &[f64],
        yp: &[f64],
        values: &mut [f64],
    ) -> Result<(), CallbackError> {
        let m = self.model;
        self.inputs
            .at(t, y, yp, |ws, at| m.jacobian(ws, at, cj, values));
        self.inputs.check(Evaluation::Jacobian, t, y, yp, values);
        Ok(())
    }

    fn num_roots(&self) -> usize {
        self.model.n_roots()
    }

    fn roots(
        &mut self,
        t: f64,
        y: &[f64],
        yp: &[f64],
        out: &mut [f64],
    ) -> Result<(), CallbackError> {
        let m = self.model;
        self.inputs.at(t, y, yp, |ws, at| m.roots(ws, at, out));
        self.inputs.check(Evaluation::Roots, t, y, yp, out);
        Ok(())
    }
}

impl OdeSystem for OdeAdapter<'_> {
    fn len(&self) -> usize {
        self.model.n_y()
    }

    fn rhs(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), CallbackError> {
        let m = self.model;
        self.inputs.at(t, y, &[], |ws, at| m.rhs(ws, at, ydot));
        self.inputs.check(Evaluation::Rhs, t, y, &[], ydot);
        Ok(())
    }

    fn has_jacobian(&self) -> bool {
        true
    }

    fn jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        _fy: &[f64],
        jac: &mut DenseMatMut<'_>,
    ) -> Result<(), CallbackError> {
        let m = self.model;
        self.inputs.at(t, y, &[], |ws, at| {
            m.jacobian_dense(ws, at, jac.as_col_major_mut())
        });
        self.inputs
            .check(Evaluation::Jacobian, t, y, &[], jac.as_col_major());
        Ok(())
    }

    fn jacobian_pattern(&self) -> Option<&[(u32, u32)]> {
        Some(self.model.jacobian_pattern())
    }

    fn jacobian_values(
        &mut self,
        t: f64,
        y: &[f64],
        _fy: &[f64],
        values: &mut [f64],
    ) -> Result<(), CallbackError> {
        let m = self.model;
        self.inputs
            .at(t, y, &[], |ws, at| m.jacobian(ws, at, values));
        self.inputs.check(Evaluation::Jacobian, t, y, &[], values);
        Ok(())
    }

    fn num_roots(&self) -> usize {
        self.model.n_roots()
    }

    fn roots(&mut self, t: f64, y: &[f64], out: &mut [f64]) -> Result<(), CallbackError> {
        let m = self.model;
        self.inputs.at(t, y, &[], |ws, at| m.roots(ws, at, out));
        self.inputs.check(Evaluation::Roots, t, y, &[], out);
        Ok(())
    }
}

/// What the event loop needs from an integrator.
pub trait Integrator {
    /// Advances to `tout` (or a root).
    fn advance(&mut self, tout: f64) -> Result<StepOutcome, SolverError>;
    /// Takes one internal step towards `tout`.
    fn step(&mut self, tout: f64) -> Result<StepOutcome, SolverError>;
    /// Current time.
    fn time(&self) -> f64;
    /// Current state, shape `[n_y]`.
    fn state(&self) -> &[f64];
    /// Current derivative, written into `out` (shape `[n_y]`).
    fn derivative(&mut self, out: &mut [f64]);
    /// Restarts at `t` from `y` after an event (makes algebraic unknowns consistent first for IDA).
    fn restart(&mut self, t: f64, y: &[f64], t_next: f64) -> Result<(), SolverError>;
    /// Parameters, modes and scratch.
    fn inputs(&mut self) -> &mut Inputs;
    /// Statistics since the last restart.
    fn stats(&self) -> Stats;
    /// Evaluates the recorded outputs at the current point into `out`.
    fn outputs(&mut self, yp: &[f64], out: &mut [f64]);
    /// Evaluates every event-guarded condition directly at the current point.
    fn conditions(&mut self, yp: &[f64], out: &mut [bool]);
    /// Evaluates every root function (user events, then crossings) at the current point.
    fn roots(&mut self, yp: &[f64], out: &mut [f64]);
    /// Evaluates the root functions a time `dt` ahead of the current point, along the current
    /// rate of change (`y + dt*y'`): whether a function that is exactly zero here leaves zero
    /// (SUNDIALS' own check before it steps on from a root, `cvRcheck2`/`IDARcheck2`).
    fn roots_ahead(&mut self, yp: &[f64], dt: f64, out: &mut [f64]);
    /// Evaluates the event values (`when` conditions, actions) at the current point.
    fn event_values(&mut self, yp: &[f64], out: &mut [f64]);
    /// Watches each root function in a direction (`-1`, `+1`, or `0` for both).
    fn set_root_directions(&mut self, dirs: &[i32]) -> Result<(), SolverError>;
    /// Masks the crossing root of continuous condition `c` (see `Compiled::mask_crossing`).
    fn mask_crossing(&mut self, c: usize, masked: bool);
    /// What the integrated evaluator's event conditions are.
    fn condition_table(&mut self) -> ConditionTable;
    /// The residual `F(t, y, y')` of the implicit form (for the explicit one `y' - f(t, y)`) at
    /// the given point with the current modes, into `out` (shape `[n_y]`).
    fn residual_at(&mut self, t: f64, y: &[f64], yp: &[f64], out: &mut [f64]);
    /// The Newton iteration matrix `dF/dy + c dF/dy'` of [`residual_at`](Self::residual_at)'s
    /// `F` at the given point with the current modes, dense column-major into `out` (shape
    /// `[n_y * n_y]`).
    fn iteration_matrix(&mut self, t: f64, y: &[f64], yp: &[f64], c: f64, out: &mut [f64]);
    /// The `k`-th derivative of the interpolating polynomial of the last step at `t` (within
    /// that step), into `out` (shape `[n_y]`).
    fn interpolate(&self, t: f64, k: i32, out: &mut [f64]) -> Result<(), SolverError>;
    /// The error weights of the last step, into `out` (shape `[n_y]`).
    fn error_weights(&self, out: &mut [f64]) -> Result<(), SolverError>;
}

/// The event conditions of the evaluator an integrator drives (its numbering: continuous ones
/// first, each with the crossing root `n_user_roots + c`).
#[derive(Clone, Debug)]
pub struct ConditionTable {
    /// The comparison of each condition.
    pub ops: Vec<CmpOp>,
    /// How many are continuous.
    pub n_continuous: usize,
    /// Number of user root functions before the crossings.
    pub n_user_roots: usize,
    /// Whether the model (residual, Jacobian, outputs) reads each condition's mode.
    pub read_by_model: Vec<bool>,
    /// Each condition as `(cmp, lhs, rhs)` in the compiled model's arena.
    pub conditions: Vec<(CmpOp, ExprId, ExprId)>,
    /// The conditions each event value reads.
    pub event_value_modes: Vec<Vec<usize>>,
}

impl ConditionTable {
    fn of<K>(m: &Compiled<K>) -> Self {
        Self {
            ops: m.condition_ops().to_vec(),
            n_continuous: m.n_crossing_roots(),
            n_user_roots: m.n_user_roots(),
            read_by_model: (0..m.n_crossings()).map(|k| m.read_by_model(k)).collect(),
            conditions: (0..m.n_crossings()).map(|k| m.condition(k)).collect(),
            event_value_modes: (0..m.n_event_values())
                .map(|i| {
                    let ks = m.modes_of_event_value(i);
                    ks.iter().map(|&k| k as usize).collect()
                })
                .collect(),
        }
    }
}

/// What one integrator family does its own way for the event loop.
pub trait Resume: Family + Sized {
    /// The derivative at the current point, written into `out` (shape `[n_y]`).
    fn derivative(solver: &mut Solver<Self>, out: &mut [f64]);
    /// Restarts at `t` from `y` after an event; `t_next` is the next output time.
    fn restart(
        solver: &mut Solver<Self>,
        t: f64,
        y: &[f64],
        t_next: f64,
    ) -> Result<(), SolverError>;
    /// See [`Integrator::residual_at`].
    fn residual_at(solver: &mut Solver<Self>, t: f64, y: &[f64], yp: &[f64], out: &mut [f64]);
    /// See [`Integrator::iteration_matrix`].
    fn iteration_matrix(
        solver: &mut Solver<Self>,
        t: f64,
        y: &[f64],
        yp: &[f64],
        c: f64,
        out: &mut [f64],
    );
}

impl Resume for IdaFamily<DaeAdapter<'_>> {
    /// IDA returns `y'` with `y`.
    fn derivative(ida: &mut Solver<Self>, out: &mut [f64]) {
        out.copy_from_slice(ida.yp());
    }

    /// Keeps the pre-event `y'` as the guess and makes the algebraic unknowns and the
    /// derivatives consistent with the new `y`.
    fn restart(ida: &mut Solver<Self>, t: f64, y: &[f64], t_next: f64) -> Result<(), SolverError> {
        let yp = ida.yp().to_vec();
        ida.reinit(t, y, &yp)?;
        super::run::traced_calc_ic(ida, t_next)
    }

    fn residual_at(ida: &mut Solver<Self>, t: f64, y: &[f64], yp: &[f64], out: &mut [f64]) {
        let (m, inputs) = ida.system_mut().split();
        inputs.at(t, y, yp, |ws, at| m.residual(ws, at, out));
    }

    fn iteration_matrix(
        ida: &mut Solver<Self>,
        t: f64,
        y: &[f64],
        yp: &[f64],
        c: f64,
        out: &mut [f64],
    ) {
        let (m, inputs) = ida.system_mut().split();
        inputs.at(t, y, yp, |ws, at| m.jacobian_dense(ws, at, c, out));
    }
}

impl Resume for CvodeFamily<OdeAdapter<'_>> {
    /// CVODE returns no derivative: the right-hand side gives it.
    fn derivative(cv: &mut Solver<Self>, out: &mut [f64]) {
        at_current_point(cv, &[], |m, ws, at| m.rhs(ws, at, out));
    }

    fn restart(cv: &mut Solver<Self>, t: f64, y: &[f64], _t_next: f64) -> Result<(), SolverError> {
        cv.reinit(t, y)
    }

    /// `y' - f(t, y)`.
    fn residual_at(cv: &mut Solver<Self>, t: f64, y: &[f64], yp: &[f64], out: &mut [f64]) {
        let (m, inputs) = cv.system_mut().split();
        inputs.at(t, y, &[], |ws, at| m.rhs(ws, at, out));
        for (r, d) in out.iter_mut().zip(yp) {
            *r = d - *r;
        }
    }

    /// `c I - df/dy`.
    fn iteration_matrix(
        cv: &mut Solver<Self>,
        t: f64,
        y: &[f64],
        _yp: &[f64],
        c: f64,
        out: &mut [f64],
    ) {
        let (m, inputs) = cv.system_mut().split();
        inputs.at(t, y, &[], |ws, at| m.jacobian_dense(ws, at, out));
        let n = y.len();
        for (k, v) in out.iter_mut().enumerate() {
            *v = if k % (n + 1) == 0 { c - *v } else { -*v };
        }
    }
}

/// What the integrator face needs from the system an integrator drives: its compiled model and
/// inputs (the lifetime of the model stays inside the adapter, out of the generic impls).
pub trait Adapted {
    /// The form of the compiled model ([`Implicit`] or [`Explicit`]).
    type Form;
    /// The compiled model and the inputs, borrowed apart.
    fn split(&mut self) -> (&Compiled<Self::Form>, &mut Inputs);
}

impl<K> Adapted for Adapter<'_, K> {
    type Form = K;
    fn split(&mut self) -> (&Compiled<K>, &mut Inputs) {
        (self.model, &mut self.inputs)
    }
}

type FormOf<F> = <<F as Family>::System as Adapted>::Form;

/// Runs `f` on the compiled model at the integrator's current point with derivative `yp` (not a
/// hot path: once per output or event, so copying the state is fine).
fn at_current_point<F, R>(
    solver: &mut Solver<F>,
    yp: &[f64],
    f: impl FnOnce(&Compiled<FormOf<F>>, &mut Workspace, &Point<'_>) -> R,
) -> R
where
    F: Family,
    F::System: Adapted,
{
    // Borrowed together, so recording a row copies nothing.
    let (t, y, system) = solver.state_and_system_mut();
    let (m, inputs) = system.split();
    inputs.at(t, y, yp, |ws, at| f(m, ws, at))
}

impl<F> Integrator for Solver<F>
where
    F: Resume,
    F::System: Adapted,
{
    fn advance(&mut self, tout: f64) -> Result<StepOutcome, SolverError> {
        self.solve(tout, Mode::Normal)
    }
    fn step(&mut self, tout: f64) -> Result<StepOutcome, SolverError> {
        self.solve(tout, Mode::OneStep)
    }
    fn time(&self) -> f64 {
        self.t()
    }
    fn state(&self) -> &[f64] {
        self.y()
    }
    fn derivative(&mut self, out: &mut [f64]) {
        F::derivative(self, out);
    }
    fn restart(&mut self, t: f64, y: &[f64], t_next: f64) -> Result<(), SolverError> {
        F::restart(self, t, y, t_next)
    }
    fn inputs(&mut self) -> &mut Inputs {
        self.system_mut().split().1
    }
    fn stats(&self) -> Stats {
        Solver::stats(self)
    }
    // The explicit form never reads `yp` (its rates are substituted by the right-hand side), so
    // passing it on is the same for both forms.
    fn outputs(&mut self, yp: &[f64], out: &mut [f64]) {
        at_current_point(self, yp, |m, ws, at| m.outputs(ws, at, out));
    }
    fn conditions(&mut self, yp: &[f64], out: &mut [bool]) {
        at_current_point(self, yp, |m, ws, at| m.conditions(ws, at, out));
    }
    fn roots(&mut self, yp: &[f64], out: &mut [f64]) {
        at_current_point(self, yp, |m, ws, at| m.roots(ws, at, out));
    }
    fn roots_ahead(&mut self, yp: &[f64], dt: f64, out: &mut [f64]) {
        let t = self.t() + dt;
        let y: Vec<f64> = self.y().iter().zip(yp).map(|(y, d)| y + dt * d).collect();
        let (m, inputs) = self.system_mut().split();
        inputs.at(t, &y, yp, |ws, at| m.roots(ws, at, out));
    }
    fn event_values(&mut self, yp: &[f64], out: &mut [f64]) {
        at_current_point(self, yp, |m, ws, at| m.event_values(ws, at, out));
    }
    fn set_root_directions(&mut self, dirs: &[i32]) -> Result<(), SolverError> {
        Solver::set_root_directions(self, dirs)
    }
    fn mask_crossing(&mut self, c: usize, masked: bool) {
        let (m, inputs) = self.system_mut().split();
        m.mask_crossing(&mut inputs.ws, c, masked);
    }
    fn condition_table(&mut self) -> ConditionTable {
        ConditionTable::of(self.system_mut().split().0)
    }
    fn residual_at(&mut self, t: f64, y: &[f64], yp: &[f64], out: &mut [f64]) {
        F::residual_at(self, t, y, yp, out);
    }
    fn iteration_matrix(&mut self, t: f64, y: &[f64], yp: &[f64], c: f64, out: &mut [f64]) {
        F::iteration_matrix(self, t, y, yp, c, out);
    }
    fn interpolate(&self, t: f64, k: i32, out: &mut [f64]) -> Result<(), SolverError> {
        self.dky(t, k, out)
    }
    fn error_weights(&self, out: &mut [f64]) -> Result<(), SolverError> {
        Solver::error_weights(self, out)
    }
}
