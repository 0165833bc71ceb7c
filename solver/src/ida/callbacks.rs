//! The `extern "C"` functions IDA calls, each forwarding to a [`DaeSystem`] method.

use std::os::raw::{c_int, c_void};

use sundials_sys as sys;

use crate::callback::{guarded, nv, nv_mut, UserData};
use crate::dense::DenseMatMut;
use crate::error::Callback;
use crate::linsys::Storage;
use crate::system::DaeSystem;

/// `IDAResFn`: `rr = F(t, y, yp)`.
///
/// # Safety
/// Called by IDA only: `data` is the `UserData<S>` registered with `IDASetUserData`, and the vectors
/// are distinct live serial vectors of length `n`.
pub(crate) unsafe extern "C" fn residual<S: DaeSystem>(
    t: f64,
    y: sys::N_Vector,
    yp: sys::N_Vector,
    rr: sys::N_Vector,
    data: *mut c_void,
) -> c_int {
    // SAFETY: see the function's contract; no other reference to the UserData is live during an
    // IDA call (the owning `Ida` is borrowed mutably for its duration).
    let ud = unsafe { &mut *data.cast::<UserData<S>>() };
    let n = ud.n;
    // SAFETY: IDA passes distinct live vectors of length n; `rr` is only written here.
    let (y, yp, out) = unsafe { (nv(y, n), nv(yp, n), nv_mut(rr, n)) };
    let UserData { system, diag, .. } = ud;
    guarded(diag, Callback::Residual, t, out, |out| {
        system.residual(t, y, yp, out)
    })
}

/// `IDALsJacFn`: `J = dF/dy + cj dF/dyp`.
///
/// # Safety
/// As for [`residual`]; `jac` is the `n x n` matrix IDA was given (dense, band or sparse, as the
/// user data's fill says).
#[allow(clippy::too_many_arguments)] // fixed by IDA's callback signature
pub(crate) unsafe extern "C" fn jacobian<S: DaeSystem>(
    t: f64,
    cj: f64,
    y: sys::N_Vector,
    yp: sys::N_Vector,
    _r: sys::N_Vector,
    jac: sys::SUNMatrix,
    data: *mut c_void,
    _tmp1: sys::N_Vector,
    _tmp2: sys::N_Vector,
    _tmp3: sys::N_Vector,
) -> c_int {
    // SAFETY: as in `residual`.
    let ud = unsafe { &mut *data.cast::<UserData<S>>() };
    let n = ud.n;
    // SAFETY: live vectors of length n.
    let (y, yp) = unsafe { (nv(y, n), nv(yp, n)) };
    let UserData {
        system, diag, fill, ..
    } = ud;
    // SAFETY: `jac` is the matrix IDA was given with this fill, owned by IDA for this call.
    unsafe {
        fill.run(jac, n, |storage| match storage {
            Storage::Dense(s) => guarded(diag, Callback::Jacobian, t, s, |s| {
                system.jacobian(t, cj, y, yp, &mut DenseMatMut::new(s, n, n))
            }),
            Storage::Values(v) => guarded(diag, Callback::Jacobian, t, v, |v| {
                system.jacobian_values(t, cj, y, yp, v)
            }),
        })
    }
}

/// `IDARootFn`: `gout = g(t, y, yp)`.
///
/// # Safety
/// As for [`residual`]; `gout` points to `nroots` writable f64s.
pub(crate) unsafe extern "C" fn roots<S: DaeSystem>(
    t: f64,
    y: sys::N_Vector,
    yp: sys::N_Vector,
    gout: *mut f64,
    data: *mut c_void,
) -> c_int {
    // SAFETY: as in `residual`.
    let ud = unsafe { &mut *data.cast::<UserData<S>>() };
    let (n, m) = (ud.n, ud.nroots);
    // SAFETY: live vectors of length n; `gout` has `nroots` entries (the count given to IDARootInit).
    let (y, yp, out) = unsafe { (nv(y, n), nv(yp, n), std::slice::from_raw_parts_mut(gout, m)) };
    let UserData { system, diag, .. } = ud;
    guarded(diag, Callback::Roots, t, out, |out| {
        system.roots(t, y, yp, out)
    })
}
