//! Integrator work counters, for reports and for snapshot tests that catch regressions in effort.

/// Counters and current values of an integrator, read with `Ida::stats` / `Cvode::stats`.
///
/// Counters restart from zero at each `reinit`. For CVODE, `residual_evals` counts right-hand-side
/// evaluations.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stats {
    /// Internal steps taken.
    pub steps: u64,
    /// Residual (IDA) or right-hand-side (CVODE) evaluations by the integrator itself.
    pub residual_evals: u64,
    /// Residual/right-hand-side evaluations spent on difference-quotient Jacobians (0 when the
    /// system provides its Jacobian).
    pub jacobian_residual_evals: u64,
    /// Jacobian evaluations (user or difference quotient).
    pub jacobian_evals: u64,
    /// Linear solver setups (matrix factorisations).
    pub linear_setups: u64,
    /// Newton iterations.
    pub nonlinear_iterations: u64,
    /// Local error test failures.
    pub error_test_failures: u64,
    /// Newton convergence failures.
    pub nonlinear_failures: u64,
    /// Root function evaluations.
    pub root_evals: u64,
    /// Method order used on the last step.
    pub last_order: i32,
    /// Step size used on the last step (units of `t`).
    pub last_step: f64,
    /// Current internal time of the integrator (may be past the last returned output time).
    pub current_time: f64,
}

/// Converts a SUNDIALS `long` counter (never negative) to `u64`.
pub(crate) fn count(v: std::os::raw::c_long) -> u64 {
    u64::try_from(v).unwrap_or(0)
}
