//! [`CompiledDae`]: an implicit system `F(t, y, yp, p) = 0` ready for IDA.

use crate::expr::ExprArena;

use super::spec::{DaeSpec, EvalError, Location, Point, TapeStats};
use super::system::{System, Workspace};
use super::validate::{check, Layout};

/// A compiled residual DAE with its Jacobian, root functions and outputs.
///
/// Immutable, `Send + Sync` and cheap to share: every evaluation writes into a caller-provided
/// [`Workspace`] and output buffer and never allocates.
///
/// All evaluation methods panic if a slice of the [`Point`] is shorter than the layout, if an
/// output buffer has the wrong length, or if the workspace was made by another system; these are
/// programming errors, not data errors.
#[derive(Clone, Debug)]
pub struct CompiledDae {
    sys: System,
}

impl CompiledDae {
    /// Validates `spec` against its layout and compiles it. Needs the arena mutably to build the
    /// Jacobian's partial derivatives and the crossing functions.
    ///
    /// # Errors
    /// A symbol outside the layout, an id from another arena, a non-square system, or a tape too
    /// large for `u32` register indices.
    pub fn compile(arena: &mut ExprArena, spec: &DaeSpec) -> Result<Self, EvalError> {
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
        let sys = System::build(
            arena,
            spec.n_y,
            spec.n_p,
            &spec.residuals,
            &spec.roots,
            &spec.outputs,
            true,
        )?;
        Ok(Self { sys })
    }

    /// Number of unknowns (length of `y` and `yp`).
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

    /// Number of distinct event conditions (length of `Point::modes`).
    pub fn n_crossings(&self) -> usize {
        self.sys.n_crossings()
    }

    /// All scratch needed by the evaluation methods, sized once.
    pub fn workspace(&self) -> Workspace {
        self.sys.workspace()
    }

    /// `out[i] = F_i(t, y, yp, p)` with event branches held by `at.modes`. `out`: shape `[n_y]`.
    pub fn residual(&self, ws: &mut Workspace, at: &Point, out: &mut [f64]) {
        self.sys.main(ws, at, out);
    }

    /// Sparsity pattern of `J = dF/dy + cj·dF/dyp`: `(row, col)` pairs, column-major order, no
    /// duplicates.
    pub fn jacobian_pattern(&self) -> &[(u32, u32)] {
        self.sys.pattern()
    }

    /// Values of `J = dF/dy + cj·dF/dyp` aligned with [`jacobian_pattern`](Self::jacobian_pattern).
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

    /// Cost figures: instruction counts of each tape, number of Jacobian non-zeros.
    pub fn stats(&self) -> TapeStats {
        self.sys.stats()
    }
}
