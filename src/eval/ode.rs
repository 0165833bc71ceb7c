//! [`CompiledOde`]: an explicit system `y' = f(t, y, p)` ready for CVODE.

use crate::expr::{ExprArena, Symbol};

use super::spec::{EvalError, Location, OdeSpec, Point, TapeStats};
use super::system::{System, Workspace};
use super::validate::{check, Layout};

/// A compiled explicit ODE with its Jacobian `df/dy`, root functions and outputs.
///
/// Same contract as [`CompiledDae`](super::CompiledDae): immutable, `Send + Sync`, evaluation
/// into caller buffers through a [`Workspace`], panics only on mismatched buffer lengths or a
/// foreign workspace. `Point::yp` is never read and may be empty.
#[derive(Clone, Debug)]
pub struct CompiledOde {
    sys: System,
}

impl CompiledOde {
    /// Validates `spec` and compiles it. A `Der(i)` in a root or output is replaced by `rhs[i]`
    /// (that is what it equals on the solution), so recorded rates need no extra input.
    ///
    /// # Errors
    /// `Der(_)` in a right-hand side, a symbol outside the layout, an id from another arena, a
    /// non-square system, or a tape too large for `u32` register indices.
    pub fn compile(arena: &mut ExprArena, spec: &OdeSpec) -> Result<Self, EvalError> {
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
        let rhs = spec.rhs.clone();
        let mut by_rhs = |s: Symbol| match s {
            Symbol::Der(i) => Some(rhs[i as usize]),
            _ => None,
        };
        let roots = arena.substitute_all(&spec.roots, &mut by_rhs);
        let outputs = arena.substitute_all(&spec.outputs, &mut by_rhs);
        let sys = System::build(
            arena, spec.n_y, spec.n_p, &spec.rhs, &roots, &outputs, false,
        )?;
        Ok(Self { sys })
    }

    /// Number of states.
    pub fn n_y(&self) -> usize {
        self.sys.n_y
    }

    /// Number of parameters.
    pub fn n_params(&self) -> usize {
        self.sys.n_p
    }

    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.sys.n_outputs()
    }

    /// Number of root functions: user roots first, then one crossing function per distinct
    /// event-guarded condition.
    pub fn n_roots(&self) -> usize {
        self.sys.n_roots()
    }

    /// Number of user root functions.
    pub fn n_user_roots(&self) -> usize {
        self.sys.n_user_roots
    }

    /// Number of distinct event conditions (length of `Point::modes`).
    pub fn n_crossings(&self) -> usize {
        self.sys.n_crossings()
    }

    /// All scratch needed by the evaluation methods, sized once.
    pub fn workspace(&self) -> Workspace {
        self.sys.workspace()
    }

    /// `out[i] = f_i(t, y, p)` with event branches held by `at.modes`. `out`: shape `[n_y]`.
    pub fn rhs(&self, ws: &mut Workspace, at: &Point, out: &mut [f64]) {
        self.sys.main(ws, at, out);
    }

    /// Sparsity pattern of `df/dy`: `(row, col)` pairs, column-major order, no duplicates.
    pub fn jacobian_pattern(&self) -> &[(u32, u32)] {
        self.sys.pattern()
    }

    /// Values of `df/dy` aligned with [`jacobian_pattern`](Self::jacobian_pattern).
    pub fn jacobian(&self, ws: &mut Workspace, at: &Point, values: &mut [f64]) {
        self.sys.jacobian(ws, at, 0.0, values);
    }

    /// Dense column-major `n_y × n_y` fill of `df/dy`. `out_col_major`: shape `[n_y * n_y]`.
    pub fn jacobian_dense(&self, ws: &mut Workspace, at: &Point, out_col_major: &mut [f64]) {
        self.sys.jacobian_dense(ws, at, 0.0, out_col_major);
    }

    /// User roots, then crossing functions, all computed directly. `out`: shape `[n_roots]`.
    pub fn roots(&self, ws: &mut Workspace, at: &Point, out: &mut [f64]) {
        self.sys.roots(ws, at, out);
    }

    /// Outputs, with event branches held by `at.modes`. `out`: shape `[n_outputs]`.
    pub fn outputs(&self, ws: &mut Workspace, at: &Point, out: &mut [f64]) {
        self.sys.outputs(ws, at, out);
    }

    /// Evaluates each event-guarded condition directly. `out`: shape `[n_crossings]`.
    pub fn conditions(&self, ws: &mut Workspace, at: &Point, out: &mut [bool]) {
        self.sys.conditions(ws, at, out);
    }

    /// Cost figures (the `residual` tape is the right-hand side).
    pub fn stats(&self) -> TapeStats {
        self.sys.stats()
    }
}
