//! [`CompiledDae`]: an implicit system `F(t, y, yp, p) = 0` ready for IDA.

use crate::expr::{ExprArena, ExprId};

use super::compiled::{Compiled, Implicit};
use super::native::{default_backend, Backend};
use super::spec::{DaeSpec, EvalError, Location, Point};
use super::system::{Sources, System, Workspace};
use super::validate::{check, Layout};

/// A compiled residual DAE `F(t, y, yp, p) = 0` with its Jacobian, root functions and outputs
/// (the contract and the shared methods are on [`Compiled`]).
pub type CompiledDae = Compiled<Implicit>;

impl CompiledDae {
    /// Validates `spec` against its layout and compiles it. Needs the arena mutably to build the
    /// Jacobian's partial derivatives and the crossing functions.
    ///
    /// # Errors
    /// A symbol outside the layout, an id from another arena, a non-square system, or a tape too
    /// large for `u32` register indices.
    pub fn compile(arena: &mut ExprArena, spec: &DaeSpec) -> Result<Self, EvalError> {
        Self::compile_with_events(arena, spec, &[])
    }

    /// [`compile`](Self::compile), plus the event values `events` (the simulator's `when`
    /// conditions' truth values and actions' right-hand sides, over the same layout), evaluated
    /// with held modes by [`event_values`](Compiled::event_values).
    ///
    /// # Errors
    /// As [`compile`](Self::compile); an event value is checked like an output.
    pub fn compile_with_events(
        arena: &mut ExprArena,
        spec: &DaeSpec,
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
        spec: &DaeSpec,
        events: &[ExprId],
        backend: Backend,
    ) -> Result<Self, EvalError> {
        if spec.residuals.len() != spec.n_y {
            return Err(EvalError::NotSquare {
                equations: spec.residuals.len(),
                unknowns: spec.n_y,
            });
        }
        let layout = Layout {
            n_y: spec.n_y,
            n_p: spec.n_p,
            allow_der: true,
        };
        check(arena, &spec.residuals, layout, Location::Residual)?;
        check(arena, &spec.roots, layout, Location::Root)?;
        check(arena, &spec.outputs, layout, Location::Output)?;
        check(arena, events, layout, Location::EventValue)?;
        let src = Sources {
            main: &spec.residuals,
            user_roots: &spec.roots,
            outputs: &spec.outputs,
            events,
        };
        let sys = System::build(arena, spec.n_y, spec.n_p, src, true, backend)?;
        Ok(Self::new(sys))
    }

    /// `out[i] = F_i(t, y, yp, p)` with event branches held by `at.modes`. `out`: shape `[n_y]`.
    pub fn residual(&self, ws: &mut Workspace, at: &Point, out: &mut [f64]) {
        self.sys.main(ws, at, out);
    }

    /// Values of `J = dF/dy + cj·dF/dyp` aligned with [`jacobian_pattern`](Compiled::jacobian_pattern).
    pub fn jacobian(&self, ws: &mut Workspace, at: &Point, cj: f64, values: &mut [f64]) {
        self.sys.jacobian(ws, at, cj, values);
    }

    /// Dense column-major `n_y × n_y` fill of `J` (non-pattern entries zeroed), what the IDA
    /// dense linear solver wants. `out_col_major`: shape `[n_y * n_y]`.
    pub fn jacobian_dense(
        &self,
        ws: &mut Workspace,
        at: &Point,
        cj: f64,
        out_col_major: &mut [f64],
    ) {
        self.sys.jacobian_dense(ws, at, cj, out_col_major);
    }
}
