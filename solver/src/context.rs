//! RAII owners of the SUNDIALS objects every integrator needs: the context, serial vectors and
//! the boxed user data handed to C (the matrix and linear solver are in `linsys`).
//!
//! Each owner frees its object in `Drop`. `Solver` (in `integrator`) declares them in the order
//! they must be freed (integrator memory, user data, linear solver, matrix, vectors, context last),
//! since Rust drops fields in declaration order.

use std::os::raw::c_void;
use std::ptr::{self, NonNull};

use sundials_sys as sys;

use crate::error::SolverError;

/// An owned `SUNContext`: every other SUNDIALS object is created from, and must die before, it.
#[derive(Debug)]
pub(crate) struct Context {
    raw: sys::SUNContext,
}

impl Context {
    pub(crate) fn new() -> Result<Self, SolverError> {
        let mut raw: sys::SUNContext = ptr::null_mut();
        // SAFETY: SUNContext_Create writes a new context into `raw`; a null communicator is the
        // documented value for builds without MPI (SUNDIALS 6: `void*` comm).
        let code = unsafe { sys::SUNContext_Create(ptr::null_mut(), &mut raw) };
        if code != 0 || raw.is_null() {
            return Err(alloc_error("SUNContext_Create", code));
        }
        Ok(Context { raw })
    }

    pub(crate) fn raw(&self) -> sys::SUNContext {
        self.raw
    }
}

impl Drop for Context {
    fn drop(&mut self) {
        // SAFETY: `raw` came from SUNContext_Create and is freed once; the structs that own a
        // Context declare it last, so every object created from it is already destroyed.
        unsafe {
            sys::SUNContext_Free(&mut self.raw);
        }
    }
}

/// An owned serial `N_Vector` of length `len >= 1` with its own data.
/// (`pub` only because the sealed `family::sealed::Api` names it; the module is private.)
#[derive(Debug)]
pub struct NVec {
    raw: sys::N_Vector,
    len: usize,
}

impl NVec {
    /// A vector holding a copy of `data` (`data.len() >= 1`).
    pub(crate) fn from_slice(ctx: &Context, data: &[f64]) -> Result<Self, SolverError> {
        debug_assert!(!data.is_empty());
        let n = index_len(data.len())?;
        // SAFETY: `ctx` is a live context; N_VNew_Serial returns null on allocation failure.
        let raw = unsafe { sys::N_VNew_Serial(n, ctx.raw()) };
        if raw.is_null() {
            return Err(alloc_error("N_VNew_Serial", -1));
        }
        let mut v = NVec {
            raw,
            len: data.len(),
        };
        v.as_mut_slice().copy_from_slice(data);
        Ok(v)
    }

    pub(crate) fn raw(&self) -> sys::N_Vector {
        self.raw
    }

    pub(crate) fn as_slice(&self) -> &[f64] {
        // SAFETY: a serial vector created by N_VNew_Serial owns `len` contiguous f64s that live as
        // long as the vector; `&self` prevents concurrent mutation from Rust, and SUNDIALS only
        // writes to it during FFI calls made through `&mut self` of the owning integrator.
        unsafe { std::slice::from_raw_parts(sys::N_VGetArrayPointer(self.raw), self.len) }
    }

    pub(crate) fn as_mut_slice(&mut self) -> &mut [f64] {
        // SAFETY: as in `as_slice`, and `&mut self` makes this the only live view.
        unsafe { std::slice::from_raw_parts_mut(sys::N_VGetArrayPointer(self.raw), self.len) }
    }
}

impl Drop for NVec {
    fn drop(&mut self) {
        // SAFETY: `raw` came from N_VNew_Serial and is destroyed exactly once.
        unsafe { sys::N_VDestroy(self.raw) }
    }
}

/// A serial `N_Vector` without data of its own, pointed at a caller's buffer for one FFI call
/// (used by `dky` so that interpolation writes straight into the caller's slice, allocation-free).
#[derive(Debug)]
pub(crate) struct NVecView {
    raw: sys::N_Vector,
    len: usize,
}

impl NVecView {
    pub(crate) fn new(ctx: &Context, len: usize) -> Result<Self, SolverError> {
        let n = index_len(len)?;
        // SAFETY: `ctx` is live; N_VNewEmpty_Serial allocates only the header (data pointer null).
        let raw = unsafe { sys::N_VNewEmpty_Serial(n, ctx.raw()) };
        if raw.is_null() {
            return Err(alloc_error("N_VNewEmpty_Serial", -1));
        }
        Ok(NVecView { raw, len })
    }

    /// Runs `f` with the view's data pointer set to `buf`, then detaches it again.
    ///
    /// Takes `&self`: the header lives in C memory that Rust never references, and the owning
    /// integrator is `!Sync`, so no other thread can use the view meanwhile.
    pub(crate) fn with_buffer<R>(&self, buf: &mut [f64], f: impl FnOnce(sys::N_Vector) -> R) -> R {
        assert_eq!(buf.len(), self.len, "NVecView: buffer length mismatch");
        // SAFETY: `buf` outlives the call to `f`; the pointer is reset to null before returning,
        // so the header never dangles. N_VDestroy of an empty serial vector does not free data.
        unsafe { sys::N_VSetArrayPointer(buf.as_mut_ptr(), self.raw) };
        let r = f(self.raw);
        // SAFETY: as above.
        unsafe { sys::N_VSetArrayPointer(ptr::null_mut(), self.raw) };
        r
    }
}

impl Drop for NVecView {
    fn drop(&mut self) {
        // SAFETY: created by N_VNewEmpty_Serial (own_data = false), destroyed exactly once.
        unsafe { sys::N_VDestroy(self.raw) }
    }
}

/// A heap value whose address is handed to C as `user_data`.
///
/// Held as a raw pointer rather than a `Box` so that the callbacks' `&mut` (derived from the same
/// pointer SUNDIALS holds) never conflicts with a live Box borrow: Rust code touches the value only
/// through `get`/`get_mut`, which need `&self`/`&mut self` of the integrator, and the integrator
/// never holds such a reference across an FFI call.
#[derive(Debug)]
pub(crate) struct UserBox<T> {
    ptr: NonNull<T>,
}

impl<T> UserBox<T> {
    pub(crate) fn new(value: T) -> Self {
        UserBox {
            ptr: NonNull::from(Box::leak(Box::new(value))),
        }
    }

    /// The pointer to give SUNDIALS.
    pub(crate) fn as_c_ptr(&self) -> *mut c_void {
        self.ptr.as_ptr().cast()
    }

    pub(crate) fn get(&self) -> &T {
        // SAFETY: the pointer is valid until Drop; see the type's docs for the aliasing argument.
        unsafe { self.ptr.as_ref() }
    }

    pub(crate) fn get_mut(&mut self) -> &mut T {
        // SAFETY: as in `get`; `&mut self` guarantees uniqueness on the Rust side.
        unsafe { self.ptr.as_mut() }
    }

    /// Takes the value back (the integrator memory must already be freed).
    pub(crate) fn into_inner(self) -> T {
        let this = std::mem::ManuallyDrop::new(self);
        // SAFETY: the pointer came from Box::leak and is reclaimed exactly once (Drop is skipped).
        *unsafe { Box::from_raw(this.ptr.as_ptr()) }
    }
}

impl<T> Drop for UserBox<T> {
    fn drop(&mut self) {
        // SAFETY: the pointer came from Box::leak and is reclaimed exactly once.
        drop(unsafe { Box::from_raw(self.ptr.as_ptr()) });
    }
}

/// Converts a length to SUNDIALS' index type.
pub(crate) fn index_len(len: usize) -> Result<sys::sunindextype, SolverError> {
    sys::sunindextype::try_from(len)
        .map_err(|_| SolverError::bad_input(format!("system size {len} is too large")))
}

pub(crate) fn alloc_error(function: &'static str, code: i32) -> SolverError {
    SolverError::Sundials {
        function,
        code,
        t: f64::NAN,
        message: "allocation failed".to_owned(),
    }
}
