//! Errors of the solver layer.
//!
//! Every integrator failure carries the time the integrator had reached (`t`), the number of internal
//! steps taken so far (`steps`) and SUNDIALS' own last error message (`message`, possibly empty), which
//! we capture through the error-handler hook instead of letting SUNDIALS print it to stderr.
//! Outcomes that are not failures (reaching a root or the stop time) are [`crate::StepOutcome`]s.

use thiserror::Error;

/// Outcome of a user callback that did not succeed.
///
/// SUNDIALS distinguishes the two by the sign of the callback's return value: a recoverable failure
/// (`> 0`) makes the integrator retry with a smaller step (e.g. the state left the domain of a `sqrt`),
/// a fatal one (`< 0`) stops the integration at once.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CallbackError {
    /// SUNDIALS should retry with a smaller step.
    Recoverable,
    /// SUNDIALS should stop.
    Fatal,
}

/// Which user callback a failure came from (used in error messages).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Callback {
    /// `DaeSystem::residual`.
    Residual,
    /// `OdeSystem::rhs`.
    Rhs,
    /// `DaeSystem::jacobian` or `OdeSystem::jacobian`.
    Jacobian,
    /// `DaeSystem::roots` or `OdeSystem::roots`.
    Roots,
}

impl std::fmt::Display for Callback {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Callback::Residual => "residual",
            Callback::Rhs => "right-hand side",
            Callback::Jacobian => "Jacobian",
            Callback::Roots => "root function",
        })
    }
}

/// Everything that can go wrong while setting up or running IDA or CVODE.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SolverError {
    /// The integrator took `max_num_steps` internal steps without reaching the output time.
    #[error(
        "too much work: {steps} internal steps taken without reaching the output time (stopped at \
         t = {t}); raise max_num_steps, or look for stiffness, chattering events or a singularity \
         near t. {message}"
    )]
    TooMuchWork {
        /// Time reached.
        t: f64,
        /// Internal steps taken since the last (re)initialisation.
        steps: i64,
        /// SUNDIALS' message.
        message: String,
    },
    /// The requested accuracy is below what floating point can deliver at this state.
    #[error(
        "too much accuracy requested at t = {t} (after {steps} steps): loosen rtol/atol or check \
         the scaling of the variables. {message}"
    )]
    TooMuchAccuracy {
        /// Time reached.
        t: f64,
        /// Internal steps taken.
        steps: i64,
        /// SUNDIALS' message.
        message: String,
    },
    /// The local error test failed repeatedly (or with the minimum step size).
    #[error(
        "repeated error-test failures at t = {t} with step size {step_size} (after {steps} \
         steps): the solution is probably discontinuous or singular here. {message}"
    )]
    ErrorTestFailures {
        /// Time reached.
        t: f64,
        /// The step size last attempted.
        step_size: f64,
        /// Internal steps taken.
        steps: i64,
        /// SUNDIALS' message.
        message: String,
    },
    /// The Newton iteration failed to converge repeatedly.
    #[error(
        "repeated nonlinear convergence failures at t = {t} (after {steps} steps): check the \
         Jacobian, the consistency of the initial values, or the index of the DAE. {message}"
    )]
    ConvergenceFailures {
        /// Time reached.
        t: f64,
        /// Internal steps taken.
        steps: i64,
        /// SUNDIALS' message.
        message: String,
    },
    /// Setting up (factorising) the iteration matrix failed, e.g. it is singular.
    #[error(
        "linear solver setup failed at t = {t} (after {steps} steps): the iteration matrix is \
         probably singular (structurally wrong DAE, or index > 1). {message}"
    )]
    LinearSolverSetupFailed {
        /// Time reached.
        t: f64,
        /// Internal steps taken.
        steps: i64,
        /// SUNDIALS' message.
        message: String,
    },
    /// Solving with the factorised iteration matrix failed.
    #[error("linear solve failed at t = {t} (after {steps} steps). {message}")]
    LinearSolveFailed {
        /// Time reached.
        t: f64,
        /// Internal steps taken.
        steps: i64,
        /// SUNDIALS' message.
        message: String,
    },
    /// The user's Jacobian callback reported failure.
    #[error("the Jacobian callback failed at t = {t} (after {steps} steps). {message}")]
    JacobianFailed {
        /// Time of the failing call.
        t: f64,
        /// Internal steps taken.
        steps: i64,
        /// SUNDIALS' message.
        message: String,
    },
    /// The residual (IDA) or right-hand side (CVODE) callback failed.
    #[error(
        "the {callback} callback failed at t = {t} (after {steps} steps; recoverable: \
         {recoverable}). {message}"
    )]
    ResidualFailed {
        /// Time of the failing call.
        t: f64,
        /// Whether the callback said the failure was recoverable (SUNDIALS then gave up retrying).
        recoverable: bool,
        /// Which callback: residual or right-hand side.
        callback: Callback,
        /// Internal steps taken.
        steps: i64,
        /// SUNDIALS' message.
        message: String,
    },
    /// The root-function callback failed.
    #[error("the root function failed at t = {t} (after {steps} steps). {message}")]
    RootFunctionFailed {
        /// Time of the failing call.
        t: f64,
        /// Internal steps taken.
        steps: i64,
        /// SUNDIALS' message.
        message: String,
    },
    /// `IDACalcIC` could not find consistent initial values.
    #[error(
        "could not compute consistent initial conditions at t = {t} (IDACalcIC code {code}): check \
         which variables are marked differential and the initial guesses. {message}"
    )]
    InitialConditionFailed {
        /// The IDA return code.
        code: i32,
        /// The initial time.
        t: f64,
        /// SUNDIALS' message.
        message: String,
    },
    /// A user callback panicked; the panic was caught and the integration stopped.
    #[error("the {callback} callback panicked at t = {t}: {message}")]
    CallbackPanicked {
        /// Time of the panicking call.
        t: f64,
        /// Which callback panicked.
        callback: Callback,
        /// The panic payload, if it was a string.
        message: String,
    },
    /// A value became NaN or infinite.
    #[error(
        "non-finite value in {what}[{index}] at t = {t} (after {steps} steps): the model produced \
         NaN/inf (division by zero, overflow, log of a negative number?)"
    )]
    NonFinite {
        /// Time at which the value was seen.
        t: f64,
        /// Which array: `"y"`, `"yp"`, `"residual"`, `"rhs"`.
        what: &'static str,
        /// The offending component.
        index: usize,
        /// Internal steps taken.
        steps: i64,
    },
    /// An argument was rejected before it reached SUNDIALS.
    #[error("bad input: {what}")]
    BadInput {
        /// What was wrong, with the offending values.
        what: String,
    },
    /// Any other SUNDIALS failure.
    #[error("{function} failed with code {code} at t = {t}. {message}")]
    Sundials {
        /// The SUNDIALS function that failed.
        function: &'static str,
        /// Its return code.
        code: i32,
        /// Time reached.
        t: f64,
        /// SUNDIALS' message.
        message: String,
    },
}

impl SolverError {
    /// Shorthand for [`SolverError::BadInput`].
    pub(crate) fn bad_input(what: impl Into<String>) -> Self {
        SolverError::BadInput { what: what.into() }
    }
}
