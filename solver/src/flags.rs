//! Turning SUNDIALS return codes into [`SolverError`]s.
//!
//! IDA and CVODE number their failures differently, so each has a classifier into the shared
//! [`Kind`]; [`to_error`] then combines the kind with what the callbacks recorded. A recorded panic
//! always wins (it is the real cause, whatever code SUNDIALS derived from our `-1`), then a
//! recorded non-finite value when the failure came from that callback.

use std::os::raw::c_int;

use sundials_sys as sys;

use crate::callback::{CallbackFailure, FailureKind};
use crate::error::{Callback, CallbackError, SolverError};

/// Failure categories common to IDA and CVODE.
/// (`pub` only because the sealed `family::sealed::Api` names it; the module is private.)
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    TooMuchWork,
    TooMuchAccuracy,
    ErrorTest,
    Convergence,
    LinearSetup,
    LinearSolve,
    /// Residual / right-hand-side failure; `recoverable` when SUNDIALS gave up retrying.
    Residual {
        recoverable: bool,
    },
    Roots,
    IllInput,
    Other,
}

/// Classifies an IDA return code (`IDASolve`, `IDACalcIC`, `IDAInit`, ...).
pub(crate) fn ida_kind(code: c_int) -> Kind {
    match code {
        sys::IDA_TOO_MUCH_WORK => Kind::TooMuchWork,
        sys::IDA_TOO_MUCH_ACC => Kind::TooMuchAccuracy,
        sys::IDA_ERR_FAIL => Kind::ErrorTest,
        sys::IDA_CONV_FAIL | sys::IDA_NLS_FAIL => Kind::Convergence,
        sys::IDA_LSETUP_FAIL => Kind::LinearSetup,
        sys::IDA_LSOLVE_FAIL => Kind::LinearSolve,
        sys::IDA_RES_FAIL => Kind::Residual { recoverable: false },
        sys::IDA_REP_RES_ERR | sys::IDA_FIRST_RES_FAIL => Kind::Residual { recoverable: true },
        sys::IDA_RTFUNC_FAIL => Kind::Roots,
        sys::IDA_ILL_INPUT | sys::IDA_BAD_T | sys::IDA_BAD_K => Kind::IllInput,
        _ => Kind::Other,
    }
}

/// Classifies a CVODE return code.
pub(crate) fn cvode_kind(code: c_int) -> Kind {
    match code {
        sys::CV_TOO_MUCH_WORK => Kind::TooMuchWork,
        sys::CV_TOO_MUCH_ACC => Kind::TooMuchAccuracy,
        sys::CV_ERR_FAILURE => Kind::ErrorTest,
        sys::CV_CONV_FAILURE | sys::CV_NLS_FAIL => Kind::Convergence,
        sys::CV_LSETUP_FAIL => Kind::LinearSetup,
        sys::CV_LSOLVE_FAIL => Kind::LinearSolve,
        sys::CV_RHSFUNC_FAIL => Kind::Residual { recoverable: false },
        sys::CV_FIRST_RHSFUNC_ERR | sys::CV_REPTD_RHSFUNC_ERR | sys::CV_UNREC_RHSFUNC_ERR => {
            Kind::Residual { recoverable: true }
        }
        sys::CV_RTFUNC_FAIL => Kind::Roots,
        sys::CV_ILL_INPUT | sys::CV_BAD_T | sys::CV_BAD_K | sys::CV_TOO_CLOSE => Kind::IllInput,
        _ => Kind::Other,
    }
}

/// Where the integrator stood when a call failed.
#[derive(Debug, Clone)]
pub(crate) struct FailContext<'a> {
    /// The SUNDIALS function that failed.
    pub function: &'static str,
    pub code: c_int,
    /// Time reached.
    pub t: f64,
    pub steps: i64,
    /// Step size last attempted.
    pub step_size: f64,
    /// SUNDIALS' message.
    pub message: &'a str,
    /// What the callbacks recorded.
    pub failure: Option<&'a CallbackFailure>,
    /// `Residual` for IDA, `Rhs` for CVODE.
    pub main_callback: Callback,
}

/// Builds the error for a failed call classified as `kind`.
pub(crate) fn to_error(kind: Kind, cx: &FailContext<'_>) -> SolverError {
    let (t, steps, message) = (cx.t, cx.steps, cx.message.to_owned());
    if let Some(f) = cx.failure {
        if let FailureKind::Panicked(m) = &f.kind {
            return SolverError::CallbackPanicked {
                t: f.t,
                callback: f.callback,
                message: m.clone(),
            };
        }
    }
    let kind = blame_stalling_callback(kind, cx);
    let failed_callback = match kind {
        Kind::Residual { .. } | Kind::Convergence => Some(cx.main_callback),
        Kind::LinearSetup => Some(Callback::Jacobian),
        Kind::Roots => Some(Callback::Roots),
        _ => None,
    };
    // The callback behind this failure, if it is the one that recorded something.
    let recorded = cx.failure.filter(|f| Some(f.callback) == failed_callback);
    if let Some(CallbackFailure {
        kind: FailureKind::NonFinite { index },
        t: tf,
        callback,
    }) = recorded
    {
        let what = match callback {
            Callback::Residual => "residual",
            Callback::Rhs => "rhs",
            Callback::Jacobian => "jacobian",
            Callback::Roots => "roots",
        };
        return SolverError::NonFinite {
            t: *tf,
            what,
            index: *index,
            steps,
        };
    }
    match kind {
        Kind::TooMuchWork => SolverError::TooMuchWork { t, steps, message },
        Kind::TooMuchAccuracy => SolverError::TooMuchAccuracy { t, steps, message },
        Kind::ErrorTest => SolverError::ErrorTestFailures {
            t,
            step_size: cx.step_size,
            steps,
            message,
        },
        Kind::Convergence => SolverError::ConvergenceFailures { t, steps, message },
        Kind::LinearSetup if recorded.is_some() => {
            SolverError::JacobianFailed { t, steps, message }
        }
        Kind::LinearSetup => SolverError::LinearSolverSetupFailed { t, steps, message },
        Kind::LinearSolve => SolverError::LinearSolveFailed { t, steps, message },
        Kind::Residual { recoverable } => {
            let recoverable = match recorded {
                Some(CallbackFailure {
                    kind: FailureKind::Returned(e),
                    ..
                }) => *e == CallbackError::Recoverable,
                _ => recoverable,
            };
            let t = recorded.map_or(t, |f| f.t);
            SolverError::ResidualFailed {
                t,
                recoverable,
                callback: cx.main_callback,
                steps,
                message,
            }
        }
        Kind::Roots => SolverError::RootFunctionFailed { t, steps, message },
        Kind::IllInput => SolverError::BadInput {
            what: format!("{} rejected its input at t = {t}: {message}", cx.function),
        },
        Kind::Other => SolverError::Sundials {
            function: cx.function,
            code: cx.code,
            t,
            message,
        },
    }
}

/// When the integrator stalls (too much work, repeated error-test or convergence failures) right
/// where the residual/right-hand side keeps failing recoverably or producing NaN, the callback is
/// the cause: the step size shrank towards the failing point until SUNDIALS gave up. "Right
/// where" means within ten of the last attempted steps (plus round-off); a failure long before
/// the stall was recovered from and is not blamed.
fn blame_stalling_callback(kind: Kind, cx: &FailContext<'_>) -> Kind {
    let stalled = matches!(
        kind,
        Kind::TooMuchWork | Kind::TooMuchAccuracy | Kind::ErrorTest | Kind::Convergence
    );
    let Some(f) = cx
        .failure
        .filter(|f| stalled && f.callback == cx.main_callback)
    else {
        return kind;
    };
    let near = (f.t - cx.t).abs() <= 10.0 * cx.step_size.abs() + 100.0 * f64::EPSILON * cx.t.abs();
    let recoverable = matches!(
        f.kind,
        FailureKind::NonFinite { .. } | FailureKind::Returned(CallbackError::Recoverable)
    );
    if near && recoverable {
        Kind::Residual { recoverable: true }
    } else {
        kind
    }
}

/// The name of an IDA return code, for messages when SUNDIALS printed nothing.
pub(crate) fn ida_flag_name(code: c_int) -> &'static str {
    match code {
        sys::IDA_MEM_NULL => "IDA_MEM_NULL",
        sys::IDA_MEM_FAIL => "IDA_MEM_FAIL",
        sys::IDA_NO_MALLOC => "IDA_NO_MALLOC",
        sys::IDA_BAD_EWT => "IDA_BAD_EWT: an error weight became non-positive",
        sys::IDA_LINIT_FAIL => "IDA_LINIT_FAIL: linear solver initialisation failed",
        sys::IDA_CONSTR_FAIL => "IDA_CONSTR_FAIL",
        sys::IDA_LINESEARCH_FAIL => "IDA_LINESEARCH_FAIL: the line search failed",
        sys::IDA_NO_RECOVERY => {
            "IDA_NO_RECOVERY: a recoverable callback error could not be recovered"
        }
        sys::IDA_NLS_INIT_FAIL => "IDA_NLS_INIT_FAIL",
        sys::IDA_NLS_SETUP_FAIL => "IDA_NLS_SETUP_FAIL",
        sys::IDA_VECTOROP_ERR => "IDA_VECTOROP_ERR",
        sys::IDA_CONTEXT_ERR => "IDA_CONTEXT_ERR",
        _ => "unrecognised IDA return code",
    }
}

/// The name of a CVODE return code, for messages when SUNDIALS printed nothing.
pub(crate) fn cvode_flag_name(code: c_int) -> &'static str {
    match code {
        sys::CV_MEM_NULL => "CV_MEM_NULL",
        sys::CV_MEM_FAIL => "CV_MEM_FAIL",
        sys::CV_NO_MALLOC => "CV_NO_MALLOC",
        sys::CV_LINIT_FAIL => "CV_LINIT_FAIL: linear solver initialisation failed",
        sys::CV_CONSTR_FAIL => "CV_CONSTR_FAIL",
        sys::CV_NLS_INIT_FAIL => "CV_NLS_INIT_FAIL",
        sys::CV_NLS_SETUP_FAIL => "CV_NLS_SETUP_FAIL",
        sys::CV_VECTOROP_ERR => "CV_VECTOROP_ERR",
        sys::CV_CONTEXT_ERR => "CV_CONTEXT_ERR",
        _ => "unrecognised CVODE return code",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cx<'a>(failure: Option<&'a CallbackFailure>) -> FailContext<'a> {
        FailContext {
            function: "IDASolve",
            code: -8,
            t: 2.0,
            steps: 10,
            step_size: 0.1,
            message: "msg",
            failure,
            main_callback: Callback::Residual,
        }
    }

    #[test]
    fn panic_wins_over_code() {
        let f = CallbackFailure {
            callback: Callback::Roots,
            t: 1.5,
            kind: FailureKind::Panicked("p".into()),
        };
        let e = to_error(ida_kind(sys::IDA_RES_FAIL), &cx(Some(&f)));
        assert!(
            matches!(e, SolverError::CallbackPanicked { t, callback: Callback::Roots, .. } if t == 1.5)
        );
    }

    #[test]
    fn non_finite_only_from_matching_callback() {
        let f = CallbackFailure {
            callback: Callback::Residual,
            t: 0.5, // well before the stall at t = 2 with steps of 0.1: not blamed for it
            kind: FailureKind::NonFinite { index: 4 },
        };
        let e = to_error(ida_kind(sys::IDA_REP_RES_ERR), &cx(Some(&f)));
        assert!(matches!(
            e,
            SolverError::NonFinite {
                what: "residual",
                index: 4,
                ..
            }
        ));
        let e = to_error(ida_kind(sys::IDA_TOO_MUCH_WORK), &cx(Some(&f)));
        assert!(matches!(e, SolverError::TooMuchWork { steps: 10, .. }));
    }

    #[test]
    fn stalls_blame_a_nearby_recoverable_callback_failure_only() {
        let near = CallbackFailure {
            callback: Callback::Residual,
            t: 2.0 + 1e-9,
            kind: FailureKind::Returned(CallbackError::Recoverable),
        };
        let mut c = cx(Some(&near));
        c.step_size = 1e-9;
        let e = to_error(ida_kind(sys::IDA_TOO_MUCH_WORK), &c);
        assert!(
            matches!(
                e,
                SolverError::ResidualFailed {
                    recoverable: true,
                    ..
                }
            ),
            "{e:?}"
        );
        let far = CallbackFailure {
            t: 1.0,
            ..near.clone()
        };
        let c = FailContext {
            failure: Some(&far),
            ..c
        };
        let e = to_error(ida_kind(sys::IDA_TOO_MUCH_WORK), &c);
        assert!(matches!(e, SolverError::TooMuchWork { .. }), "{e:?}");
    }

    #[test]
    fn codes_classify() {
        assert_eq!(cvode_kind(sys::CV_TOO_MUCH_WORK), Kind::TooMuchWork);
        assert_eq!(ida_kind(sys::IDA_LSETUP_FAIL), Kind::LinearSetup);
        assert_eq!(ida_kind(-12345), Kind::Other);
    }
}
