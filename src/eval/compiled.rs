//! [`Compiled`]: a compiled system of either form, [`Implicit`]
//! ([`CompiledDae`](super::CompiledDae), for IDA) or [`Explicit`]
//! ([`CompiledOde`](super::CompiledOde), for CVODE), and everything the two forms share: sizes,
//! the workspace, roots, outputs, event conditions, the Jacobian pattern and the cost figures.
//!
//! The form is a type parameter rather than two structs because both hold the same [`System`]
//! and differ only in how they are compiled (`dae.rs`, `ode.rs`) and in the signature of the main
//! function and its Jacobian; code that only records outputs or watches events (the simulator's
//! integrator face) is written once over `Compiled<K>`.

use std::marker::PhantomData;

use super::native::Backend;
use super::spec::{Point, TapeStats};
use super::system::{System, Workspace};
use crate::expr::{CmpOp, ExprId};

/// The implicit form `F(t, y, y', p) = 0` (residuals; the Jacobian is `dF/dy + cj·dF/dy'`).
#[derive(Clone, Copy, Debug)]
pub enum Implicit {}

/// The explicit form `y' = f(t, y, p)` (right-hand sides; the Jacobian is `df/dy`).
#[derive(Clone, Copy, Debug)]
pub enum Explicit {}

/// A compiled system of form `K` with its Jacobian, root functions and outputs.
///
/// Immutable, `Send + Sync` and cheap to share: every evaluation writes into a caller-provided
/// [`Workspace`] and output buffer and never allocates.
///
/// All evaluation methods panic if a slice of the [`Point`] is shorter than the layout, if an
/// output buffer has the wrong length, or if the workspace was made by another system; these are
/// programming errors, not data errors.
#[derive(Clone, Debug)]
pub struct Compiled<K> {
    pub(super) sys: System,
    form: PhantomData<K>,
}

impl<K> Compiled<K> {
    pub(super) fn new(sys: System) -> Self {
        Self {
            sys,
            form: PhantomData,
        }
    }

    /// The same system evaluated by `backend` (the tapes are shared; the native one is compiled
    /// to machine code anew). Workspaces of `self` serve the copy too.
    pub fn with_backend(&self, backend: Backend) -> Self {
        Self::new(self.sys.clone().with_backend(backend))
    }

    /// The backend asked for. The native one compiles in the background: until its machine
    /// code is ready, and if it cannot be made, the interpreter runs (with the same results);
    /// [`wait_for_native`](Self::wait_for_native) says which one runs.
    pub fn backend(&self) -> Backend {
        self.sys.backend()
    }

    /// Waits until the native backend's machine code is ready and returns the backend that
    /// evaluates from now on: `Native`, or `Interpreter` if it was not asked for or could not be
    /// made (then [`native_fallback`](Self::native_fallback) says why). Benchmarks call it so
    /// that they time the machine code only.
    pub fn wait_for_native(&self) -> Backend {
        self.sys.wait_for_native()
    }

    /// Why the native backend was asked for but the interpreter runs instead (an unsupported
    /// host, say), once its compilation has finished; `None` otherwise.
    pub fn native_fallback(&self) -> Option<&str> {
        self.sys.fallback()
    }

    /// Number of unknowns (length of `y`, and of `yp` for the implicit form).
    pub fn n_y(&self) -> usize {
        self.sys.n_y
    }

    /// Number of parameters (length of `p`).
    pub fn n_params(&self) -> usize {
        self.sys.n_p
    }

    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.sys.n_outputs()
    }

    /// Number of root functions: user roots first, then one crossing function (`lhs - rhs`) per
    /// distinct event-guarded `if` condition.
    pub fn n_roots(&self) -> usize {
        self.sys.n_roots()
    }

    /// Number of user root functions (the first `n_user_roots` of [`roots`](Self::roots)).
    pub fn n_user_roots(&self) -> usize {
        self.sys.n_user_roots
    }

    /// Number of distinct event conditions (length of `Point::modes`): the continuous ones
    /// first, then those over parameters only.
    pub fn n_crossings(&self) -> usize {
        self.sys.n_crossings()
    }

    /// Number of continuous event conditions (the first ones): each has a crossing root function,
    /// root `n_user_roots() + c` for condition `c`. The others depend on parameters only (which
    /// include the discrete values on the simulator's layout) and change only at events.
    pub fn n_crossing_roots(&self) -> usize {
        self.sys.n_continuous()
    }

    /// The comparison of each event condition, shape `[n_crossings]`.
    pub fn condition_ops(&self) -> &[CmpOp] {
        self.sys.cond_ops()
    }

    /// Condition `k` as `(cmp, lhs, rhs)`, expressions in the arena the system was compiled from
    /// (for naming it in messages).
    pub fn condition(&self, k: usize) -> (CmpOp, ExprId, ExprId) {
        let c = self.sys.condition(k);
        (c.cmp, c.lhs, c.rhs)
    }

    /// Whether the main function, its Jacobian or the outputs read the mode of condition `k`
    /// (a condition only event values read needs no integrator restart when it changes).
    pub fn read_by_model(&self, k: usize) -> bool {
        self.sys.read_by_model(k)
    }

    /// The event conditions event value `i` reads (held modes), in increasing order.
    pub fn modes_of_event_value(&self, i: usize) -> &[u32] {
        self.sys.event_modes(i)
    }

    /// Number of event values (see `compile_with_events`).
    pub fn n_event_values(&self) -> usize {
        self.sys.n_event_values()
    }

    /// Event values with event branches held by `at.modes`. `out`: shape `[n_event_values]`.
    pub fn event_values(&self, ws: &mut Workspace, at: &Point, out: &mut [f64]) {
        self.sys.event_values(ws, at, out);
    }

    /// Makes [`roots`](Self::roots) report the crossing function of continuous condition `c` as
    /// the constant 1 (`masked`), or as computed again: the simulator masks a condition that can
    /// change nothing at present, so the integrator does not stop for it.
    pub fn mask_crossing(&self, ws: &mut Workspace, c: usize, masked: bool) {
        self.sys.mask(ws, c, masked);
    }

    /// All scratch needed by the evaluation methods, sized once.
    pub fn workspace(&self) -> Workspace {
        self.sys.workspace()
    }

    /// Sparsity pattern of the Jacobian (`dF/dy + cj·dF/dyp` implicit, `df/dy` explicit):
    /// `(row, col)` pairs, column-major order, no duplicates.
    pub fn jacobian_pattern(&self) -> &[(u32, u32)] {
        self.sys.pattern()
    }

    /// User roots, then crossing functions, all computed directly. `out`: shape `[n_roots]`.
    pub fn roots(&self, ws: &mut Workspace, at: &Point, out: &mut [f64]) {
        self.sys.roots(ws, at, out);
    }

    /// Outputs, with event branches held by `at.modes`. `out`: shape `[n_outputs]`.
    pub fn outputs(&self, ws: &mut Workspace, at: &Point, out: &mut [f64]) {
        self.sys.outputs(ws, at, out);
    }

    /// Evaluates each event-guarded condition directly (for initialising `modes` and after
    /// events). `out`: shape `[n_crossings]`.
    pub fn conditions(&self, ws: &mut Workspace, at: &Point, out: &mut [bool]) {
        self.sys.conditions(ws, at, out);
    }

    /// Cost figures: instruction counts of each tape (the `residual` tape is the right-hand side
    /// of the explicit form), number of Jacobian non-zeros.
    pub fn stats(&self) -> TapeStats {
        self.sys.stats()
    }
}
