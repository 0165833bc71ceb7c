//! The traits the engine implements so that IDA and CVODE can call it.
//!
//! The solver crate owns these definitions (the engine depends on the solver, not the reverse), so
//! the compiled model never sees a SUNDIALS type: it receives plain slices and a [`DenseMatMut`]
//! (dense linear solver) or the values of its Jacobian pattern (band and sparse solvers).
//! Every method writes into a caller-provided buffer; none should allocate.

use crate::dense::DenseMatMut;
use crate::error::CallbackError;

/// A fully implicit DAE `F(t, y, y') = 0` with `n = len()` unknowns, solved by [`crate::Ida`].
pub trait DaeSystem {
    /// Number of unknowns `n` (length of `y`, `y'` and of the residual).
    fn len(&self) -> usize;

    /// Whether the system has no unknowns (never true for a solvable system; provided for clippy's
    /// `len_without_is_empty`).
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The residual `out = F(t, y, yp)`; all slices have length `n`.
    fn residual(
        &mut self,
        t: f64,
        y: &[f64],
        yp: &[f64],
        out: &mut [f64],
    ) -> Result<(), CallbackError>;

    /// Whether [`DaeSystem::jacobian`] is implemented (otherwise IDA uses its difference-quotient
    /// Jacobian, costing `n` extra residual evaluations per Jacobian).
    fn has_jacobian(&self) -> bool {
        false
    }

    /// The iteration matrix `J = dF/dy + cj dF/dyp` (`n x n`), written into `jac`, which arrives
    /// zeroed so that only structural non-zeros need to be set.
    fn jacobian(
        &mut self,
        _t: f64,
        _cj: f64,
        _y: &[f64],
        _yp: &[f64],
        _jac: &mut DenseMatMut<'_>,
    ) -> Result<(), CallbackError> {
        Err(CallbackError::Fatal)
    }

    /// The Jacobian's structural non-zeros as `(row, col)` pairs in column-major order (rows
    /// increasing within a column, no repeats), which the band and sparse linear solvers
    /// ([`LinearSolver`](crate::LinearSolver)) are built from; `None` (the default) when the
    /// system has no pattern, which leaves only the dense solver.
    fn jacobian_pattern(&self) -> Option<&[(u32, u32)]> {
        None
    }

    /// The values of `J = dF/dy + cj dF/dyp` at the entries of
    /// [`jacobian_pattern`](DaeSystem::jacobian_pattern), in its order, written into `values`
    /// (length: the pattern's). Called instead of [`DaeSystem::jacobian`] by the band and sparse
    /// linear solvers; the values go into their matrices without a dense intermediate.
    fn jacobian_values(
        &mut self,
        _t: f64,
        _cj: f64,
        _y: &[f64],
        _yp: &[f64],
        _values: &mut [f64],
    ) -> Result<(), CallbackError> {
        Err(CallbackError::Fatal)
    }

    /// Number of root functions `g_i(t, y, yp)` whose zero crossings IDA should locate.
    fn num_roots(&self) -> usize {
        0
    }

    /// The root functions `out = g(t, y, yp)`; `out` has length `num_roots()`.
    fn roots(
        &mut self,
        _t: f64,
        _y: &[f64],
        _yp: &[f64],
        _out: &mut [f64],
    ) -> Result<(), CallbackError> {
        Ok(())
    }
}

/// An explicit ODE `y' = f(t, y)` with `n = len()` unknowns, solved by [`crate::Cvode`].
pub trait OdeSystem {
    /// Number of unknowns `n`.
    fn len(&self) -> usize;

    /// Whether the system has no unknowns (see [`DaeSystem::is_empty`]).
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The right-hand side `ydot = f(t, y)`; both slices have length `n`.
    fn rhs(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), CallbackError>;

    /// Whether [`OdeSystem::jacobian`] is implemented (otherwise CVODE uses difference quotients).
    fn has_jacobian(&self) -> bool {
        false
    }

    /// The Jacobian `df/dy` (`n x n`) at `(t, y)`, where `fy = f(t, y)` is already computed; `jac`
    /// arrives zeroed.
    fn jacobian(
        &mut self,
        _t: f64,
        _y: &[f64],
        _fy: &[f64],
        _jac: &mut DenseMatMut<'_>,
    ) -> Result<(), CallbackError> {
        Err(CallbackError::Fatal)
    }

    /// The structural non-zeros of `df/dy`, as [`DaeSystem::jacobian_pattern`].
    fn jacobian_pattern(&self) -> Option<&[(u32, u32)]> {
        None
    }

    /// The values of `df/dy` at the entries of [`jacobian_pattern`](OdeSystem::jacobian_pattern),
    /// in its order, as [`DaeSystem::jacobian_values`].
    fn jacobian_values(
        &mut self,
        _t: f64,
        _y: &[f64],
        _fy: &[f64],
        _values: &mut [f64],
    ) -> Result<(), CallbackError> {
        Err(CallbackError::Fatal)
    }

    /// Number of root functions `g_i(t, y)`.
    fn num_roots(&self) -> usize {
        0
    }

    /// The root functions `out = g(t, y)`; `out` has length `num_roots()`.
    fn roots(&mut self, _t: f64, _y: &[f64], _out: &mut [f64]) -> Result<(), CallbackError> {
        Ok(())
    }
}
