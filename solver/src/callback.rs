//! The panic-safe plumbing shared by every `extern "C"` trampoline.
//!
//! A trampoline converts SUNDIALS' arguments to slices, runs the user's method under
//! [`guarded`], and turns the result into SUNDIALS' return convention: `0` success, `1`
//! recoverable (retry with a smaller step), `-1` fatal. What went wrong is recorded in
//! [`Diagnostics`] so that the Rust side can report a precise error after the C call returns:
//! unwinding across the FFI boundary would be undefined behaviour, so a panic is caught, stored and
//! reported as [`SolverError::CallbackPanicked`](crate::SolverError::CallbackPanicked).

use std::ffi::CStr;
use std::os::raw::{c_char, c_int, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};

use sundials_sys as sys;

use crate::error::{Callback, CallbackError};
use crate::linsys::Fill;

/// SUNDIALS' return value for success.
const OK: c_int = 0;
/// Return value asking SUNDIALS to retry with a smaller step.
const RECOVERABLE: c_int = 1;
/// Return value asking SUNDIALS to stop.
const FATAL: c_int = -1;

/// Why a callback did not succeed.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum FailureKind {
    /// The callback returned an error.
    Returned(CallbackError),
    /// The callback panicked (payload message).
    Panicked(String),
    /// The callback succeeded but wrote a NaN or infinity at `index` (treated as recoverable).
    NonFinite { index: usize },
}

/// The most recent callback failure during one FFI call.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CallbackFailure {
    pub callback: Callback,
    pub t: f64,
    pub kind: FailureKind,
}

/// What the callbacks and the error handler observed during one FFI call.
#[derive(Debug, Default)]
pub(crate) struct Diagnostics {
    /// The latest failure; a panic is never overwritten by a later, milder failure.
    pub failure: Option<CallbackFailure>,
    /// SUNDIALS' last error or warning message (`"function: message"`); reused between calls.
    pub message: String,
}

impl Diagnostics {
    /// Forgets what the previous FFI call observed (keeps the message buffer's capacity).
    pub(crate) fn reset(&mut self) {
        self.failure = None;
        self.message.clear();
    }

    /// The panic recorded during the last call, if any.
    pub(crate) fn panic(&self) -> Option<(&CallbackFailure, &str)> {
        match &self.failure {
            Some(
                f @ CallbackFailure {
                    kind: FailureKind::Panicked(m),
                    ..
                },
            ) => Some((f, m)),
            _ => None,
        }
    }

    fn record(&mut self, callback: Callback, t: f64, kind: FailureKind) {
        if self.panic().is_none() {
            self.failure = Some(CallbackFailure { callback, t, kind });
        }
    }
}

/// Runs a user callback with panics caught, checks that its output is finite, records any failure
/// and returns SUNDIALS' code.
///
/// `out` is the callback's output (residual, derivative, root values, Jacobian storage), handed to
/// `f`. A non-finite entry is reported as recoverable: SUNDIALS retries with a smaller step, which
/// cures overflow from an over-long step, and if it cannot recover the error names the component.
pub(crate) fn guarded(
    diag: &mut Diagnostics,
    callback: Callback,
    t: f64,
    out: &mut [f64],
    f: impl FnOnce(&mut [f64]) -> Result<(), CallbackError>,
) -> c_int {
    match catch_unwind(AssertUnwindSafe(|| f(&mut *out))) {
        Ok(Ok(())) => match first_non_finite(out) {
            None => OK,
            Some(index) => {
                diag.record(callback, t, FailureKind::NonFinite { index });
                RECOVERABLE
            }
        },
        Ok(Err(e)) => {
            diag.record(callback, t, FailureKind::Returned(e));
            match e {
                CallbackError::Recoverable => RECOVERABLE,
                CallbackError::Fatal => FATAL,
            }
        }
        Err(payload) => {
            let msg = panic_message(payload.as_ref());
            diag.record(callback, t, FailureKind::Panicked(msg));
            FATAL
        }
    }
}

/// Index of the first non-finite entry of `v`.
pub(crate) fn first_non_finite(v: &[f64]) -> Option<usize> {
    v.iter().position(|x| !x.is_finite())
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(non-string panic payload)".to_owned()
    }
}

/// Records SUNDIALS' error/warning message instead of printing it (body of the error handlers).
///
/// # Safety
/// `function` and `msg` must be null or valid NUL-terminated C strings, as SUNDIALS guarantees.
pub(crate) unsafe fn record_message(
    diag: &mut Diagnostics,
    code: c_int,
    function: *const c_char,
    msg: *const c_char,
) {
    // Formatting cannot panic except on out-of-memory, but stay panic-free across FFI regardless.
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: forwarded from the caller's contract.
        let function = unsafe { c_str(function) };
        // SAFETY: as above.
        let msg = unsafe { c_str(msg) };
        diag.message.clear();
        if code == sys::IDA_WARNING || code == sys::CV_WARNING {
            diag.message.push_str("warning: ");
        }
        diag.message.push_str(&function);
        diag.message.push_str(": ");
        diag.message.push_str(msg.trim());
    }));
}

/// # Safety
/// `p` must be null or a valid NUL-terminated C string.
unsafe fn c_str<'a>(p: *const c_char) -> std::borrow::Cow<'a, str> {
    if p.is_null() {
        return "".into();
    }
    // SAFETY: non-null and NUL-terminated per the contract.
    unsafe { CStr::from_ptr(p) }.to_string_lossy()
}

/// What SUNDIALS' `user_data` (and `eh_data`) points to: the user's system plus diagnostics.
#[derive(Debug)]
pub(crate) struct UserData<S> {
    /// The user's system.
    pub system: S,
    /// Number of unknowns (length of every state vector).
    pub n: usize,
    /// Number of root functions (length of `gout`).
    pub nroots: usize,
    /// What the callbacks observed during the current FFI call.
    pub diag: Diagnostics,
    /// How the Jacobian callback's values reach the linear solver's matrix.
    pub fill: Fill,
}

impl<S> UserData<S> {
    pub(crate) fn new(system: S, n: usize, nroots: usize, fill: Fill) -> Self {
        UserData {
            system,
            n,
            nroots,
            diag: Diagnostics::default(),
            fill,
        }
    }
}

/// The error handler given to both IDA and CVODE (same signature): records, never prints.
///
/// # Safety
/// `data` must point to a live `UserData<S>`; the strings must be valid or null (SUNDIALS' contract).
pub(crate) unsafe extern "C" fn err_handler<S>(
    code: c_int,
    _module: *const c_char,
    function: *const c_char,
    msg: *mut c_char,
    data: *mut c_void,
) {
    let ud = data.cast::<UserData<S>>();
    // SAFETY: `data` is our UserData (set with IDA/CVodeSetErrHandlerFn). We project to the `diag`
    // field without forming a reference to the whole struct, so a `&S` the caller may hold from
    // `system()` (during `dky(&self)`) is not invalidated.
    let diag = unsafe { &mut *std::ptr::addr_of_mut!((*ud).diag) };
    // SAFETY: strings come from SUNDIALS.
    unsafe { record_message(diag, code, function, msg) }
}

/// Borrows a serial `N_Vector` of length `n` inside a callback.
///
/// # Safety
/// `v` must be a live serial vector of length `n` that nothing else mutates while the slice lives.
pub(crate) unsafe fn nv<'a>(v: sys::N_Vector, n: usize) -> &'a [f64] {
    // SAFETY: per the contract.
    unsafe { std::slice::from_raw_parts(sys::N_VGetArrayPointer(v), n) }
}

/// Mutably borrows a serial `N_Vector` of length `n` inside a callback.
///
/// # Safety
/// As for [`nv`], and no other slice of `v` may be live.
pub(crate) unsafe fn nv_mut<'a>(v: sys::N_Vector, n: usize) -> &'a mut [f64] {
    // SAFETY: per the contract.
    unsafe { std::slice::from_raw_parts_mut(sys::N_VGetArrayPointer(v), n) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guarded_maps_results_to_sundials_codes() {
        let mut d = Diagnostics::default();
        let mut out = [0.0; 4];
        assert_eq!(
            guarded(&mut d, Callback::Rhs, 0.0, &mut out, |o| {
                o[0] = 1.0;
                Ok(())
            }),
            0
        );
        assert_eq!(out[0], 1.0);
        assert!(d.failure.is_none());
        let code = guarded(&mut d, Callback::Rhs, 1.0, &mut out, |_| {
            Err(CallbackError::Recoverable)
        });
        assert_eq!(code, 1);
        let code = guarded(&mut d, Callback::Rhs, 2.0, &mut out, |o| {
            o[3] = f64::NAN;
            Ok(())
        });
        assert_eq!(code, 1);
        assert_eq!(
            d.failure.as_ref().map(|f| f.kind.clone()),
            Some(FailureKind::NonFinite { index: 3 })
        );
        let code = guarded(&mut d, Callback::Rhs, 3.0, &mut out, |_| {
            panic!("boom {}", 7)
        });
        assert_eq!(code, -1);
        // A later failure does not hide the panic.
        guarded(&mut d, Callback::Roots, 4.0, &mut out, |_| {
            Err(CallbackError::Fatal)
        });
        let (f, msg) = d.panic().expect("panic recorded");
        assert_eq!((f.t, msg), (3.0, "boom 7"));
        d.reset();
        assert!(d.failure.is_none());
    }
}
