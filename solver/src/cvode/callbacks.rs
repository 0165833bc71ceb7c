//! The `extern "C"` functions CVODE calls, each forwarding to an [`OdeSystem`] method.

use std::os::raw::{c_int, c_void};

use sundials_sys as sys;

use crate::callback::{guarded, nv, nv_mut, UserData};
use crate::dense::DenseMatMut;
use crate::error::Callback;
use crate::linsys::Storage;
use crate::system::OdeSystem;

/// `CVRhsFn`: `ydot = f(t, y)`.
///
/// # Safety
/// Called by CVODE only: `data` is the `UserData<S>` registered with `CVodeSetUserData`, and the
/// vectors are distinct live serial vectors of length `n`.
pub(crate) unsafe extern "C" fn rhs<S: OdeSystem>(
    t: f64,
    y: sys::N_Vector,
    ydot: sys::N_Vector,
    data: *mut c_void,
) -> c_int {
    // SAFETY: see the contract; no other reference to the UserData is live during a CVODE call
    // (the owning `Cvode` is borrowed mutably for its duration).
    let ud = unsafe { &mut *data.cast::<UserData<S>>() };
    let n = ud.n;
    // SAFETY: distinct live vectors of length n; `ydot` is only written here.
    let (y, out) = unsafe { (nv(y, n), nv_mut(ydot, n)) };
    let UserData { system, diag, .. } = ud;
    guarded(diag, Callback::Rhs, t, out, |out| system.rhs(t, y, out))
}

/// `CVLsJacFn`: `J = df/dy`.
///
/// # Safety
/// As for [`rhs`]; `jac` is the `n x n` matrix CVODE was given (dense, band or sparse, as the
/// user data's fill says).
#[allow(clippy::too_many_arguments)] // fixed by CVODE's callback signature
pub(crate) unsafe extern "C" fn jacobian<S: OdeSystem>(
    t: f64,
    y: sys::N_Vector,
    fy: sys::N_Vector,
    jac: sys::SUNMatrix,
    data: *mut c_void,
    _tmp1: sys::N_Vector,
    _tmp2: sys::N_Vector,
    _tmp3: sys::N_Vector,
) -> c_int {
    // SAFETY: as in `rhs`.
    let ud = unsafe { &mut *data.cast::<UserData<S>>() };
    let n = ud.n;
    // SAFETY: live vectors of length n.
    let (y, fy) = unsafe { (nv(y, n), nv(fy, n)) };
    let UserData {
        system, diag, fill, ..
    } = ud;
    // SAFETY: `jac` is the matrix CVODE was given with this fill, owned by CVODE for this call.
    unsafe {
        fill.run(jac, n, |storage| match storage {
            Storage::Dense(s) => guarded(diag, Callback::Jacobian, t, s, |s| {
                system.jacobian(t, y, fy, &mut DenseMatMut::new(s, n, n))
            }),
            Storage::Values(v) => guarded(diag, Callback::Jacobian, t, v, |v| {
                system.jacobian_values(t, y, fy, v)
            }),
        })
    }
}

/// `CVRootFn`: `gout = g(t, y)`.
///
/// # Safety
/// As for [`rhs`]; `gout` points to `nroots` writable f64s.
pub(crate) unsafe extern "C" fn roots<S: OdeSystem>(
    t: f64,
    y: sys::N_Vector,
    gout: *mut f64,
    data: *mut c_void,
) -> c_int {
    // SAFETY: as in `rhs`.
    let ud = unsafe { &mut *data.cast::<UserData<S>>() };
    let (n, m) = (ud.n, ud.nroots);
    // SAFETY: live vector of length n; `gout` has the `nroots` entries given to CVodeRootInit.
    let (y, out) = unsafe { (nv(y, n), std::slice::from_raw_parts_mut(gout, m)) };
    let UserData { system, diag, .. } = ud;
    guarded(diag, Callback::Roots, t, out, |out| system.roots(t, y, out))
}
