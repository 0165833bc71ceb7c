//! [`CompiledOde`]: an explicit system `y' = f(t, y, p)` ready for CVODE.

use crate::expr::{ExprArena, ExprId, Symbol};

use super::compiled::{Compiled, Explicit};
use super::native::{default_backend, Backend};
use super::spec::{EvalError, Location, OdeSpec, Point};
use super::system::{Sources, System, Workspace};
use super::validate::{check, Layout};

/// A compiled explicit ODE `y' = f(t, y, p)` with its Jacobian `df/dy`, root functions and
/// outputs (the contract and the shared methods are on [`Compiled`]). `Point::yp` is never read
/// and may be empty.
pub type CompiledOde = Compiled<Explicit>;

impl CompiledOde {
    /// Validates `spec` and compiles it. A `Der(i)` in a root or output is replaced by `rhs[i]`
    /// (that is what it equals on the solution), so recorded rates need no extra input.
    ///
    /// # Errors
    /// `Der(_)` in a right-hand side, a symbol outside the layout, an id from another arena, a
    /// non-square system, or a tape too large for `u32` register indices.
    pub fn compile(arena: &mut ExprArena, spec: &OdeSpec) -> Result<Self, EvalError> {
        Self::compile_with_events(arena, spec, &[])
    }

    /// [`compile`](Self::compile), plus the event values `events` (as for
    /// [`CompiledDae::compile_with_events`](super::CompiledDae::compile_with_events); a
    /// `Der(i)` in them is replaced by `rhs[i]`).
    ///
    /// # Errors
    /// As [`compile`](Self::compile); an event value is checked like an output.
    pub fn compile_with_events(
        arena: &mut ExprArena,
        spec: &OdeSpec,
        events: &[ExprId],
    ) -> Result<Self, EvalError> {
        Self::compile_with_backend(arena, spec, events, default_backend())
    }

    /// [`compile_with_events`](Self::compile_with_events), evaluated by `backend` rather than
    /// the process default.
    ///
    /// # Errors
    /// As [`compile`](Self::compile).
    pub fn compile_with_backend(
        arena: &mut ExprArena,
        spec: &OdeSpec,
        events: &[ExprId],
        backend: Backend,
    ) -> Result<Self, EvalError> {
        if spec.rhs.len() != spec.n_y {
            return Err(EvalError::NotSquare {
                equations: spec.rhs.len(),
                unknowns: spec.n_y,
            });
        }
        let layout = Layout {
            n_y: spec.n_y,
            n_p: spec.n_p,
            allow_der: false,
        };
        check(arena, &spec.rhs, layout, Location::Rhs)?;
        let rates = Layout {
            allow_der: true,
            ..layout
        };
        check(arena, &spec.roots, rates, Location::Root)?;
        check(arena, &spec.outputs, rates, Location::Output)?;
        check(arena, events, rates, Location::EventValue)?;
        let rhs = spec.rhs.clone();
        let mut by_rhs = |s: Symbol| match s {
            Symbol::Der(i) => Some(rhs[i as usize]),
            _ => None,
        };
        let roots = arena.substitute_all(&spec.roots, &mut by_rhs);
        let outputs = arena.substitute_all(&spec.outputs, &mut by_rhs);
        let events = arena.substitute_all(events, &mut by_rhs);
        let src = Sources {
            main: &spec.rhs,
            user_roots: &roots,
            outputs: &outputs,
            events: &events,
        };
        let sys = System::build(arena, spec.n_y, spec.n_p, src, false, backend)?;
        Ok(Self::new(sys))
    }

    /// `out[i] = f_i(t, y, p)` with event branches held by `at.modes`. `out`: shape `[n_y]`.
    pub fn rhs(&self, ws: &mut Workspace, at: &Point, out: &mut [f64]) {
        self.sys.main(ws, at, out);
    }

    /// Values of `df/dy` aligned with [`jacobian_pattern`](Compiled::jacobian_pattern).
    pub fn jacobian(&self, ws: &mut Workspace, at: &Point, values: &mut [f64]) {
        self.sys.jacobian(ws, at, 0.0, values);
    }

    /// Dense column-major `n_y × n_y` fill of `df/dy`. `out_col_major`: shape `[n_y * n_y]`.
    pub fn jacobian_dense(&self, ws: &mut Workspace, at: &Point, out_col_major: &mut [f64]) {
        self.sys.jacobian_dense(ws, at, 0.0, out_col_major);
    }
}
