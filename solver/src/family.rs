//! [`Family`]: what differs between IDA and CVODE, so that one [`Solver`](crate::Solver) serves both.
//!
//! IDA and CVODE expose the same C API under two prefixes (`IDASetMaxStep`, `CVodeSetMaxStep`):
//! those functions have identical signatures, so each family lists them once in an [`Ffi`] table of
//! function pointers and the shared code calls through the table. The few entry points whose
//! signatures differ (creation, initialisation, solve, re-initialisation, and the registration of
//! callbacks generic over the user's system) are methods of the sealed [`Api`] trait, implemented in
//! `ida` and `cvode`.

use std::fmt::Debug;
use std::os::raw::{c_int, c_long, c_void};

use sundials_sys as sys;

use crate::context::NVec;
use crate::error::Callback;
use crate::flags::Kind;
use crate::options::CommonOptions;

/// One integrator family of SUNDIALS (implemented by [`IdaFamily`](crate::IdaFamily) and
/// [`CvodeFamily`](crate::CvodeFamily) only; the trait is sealed).
///
/// [`Ida<S>`](crate::Ida) is [`Solver<IdaFamily<S>>`](crate::Solver) and [`Cvode<S>`](crate::Cvode)
/// is `Solver<CvodeFamily<S>>`, so code that only solves, reads the state or the statistics can be
/// written once over `Solver<F>` for any `F: Family`.
pub trait Family: sealed::Api {
    /// The user's system: a [`DaeSystem`](crate::DaeSystem) for IDA, an
    /// [`OdeSystem`](crate::OdeSystem) for CVODE.
    type System;
}

/// Integrator memory, as every SUNDIALS function takes it.
pub type Mem = *mut c_void;

/// A C function and its name (for [`SolverError`](crate::SolverError)s that say what failed).
#[derive(Clone, Copy)]
pub struct Named<F> {
    pub name: &'static str,
    pub f: F,
}

/// `Named { name: "IDASetMaxStep", f: sys::IDASetMaxStep }` from `named!(IDASetMaxStep)`: the one
/// place where only a macro can help, keeping a function's name and pointer from drifting apart.
macro_rules! named {
    ($f:ident) => {
        $crate::family::Named {
            name: stringify!($f),
            f: sundials_sys::$f,
        }
    };
}
pub(crate) use named;

pub type Setter<A> = Named<unsafe extern "C" fn(Mem, A) -> c_int>;
pub type Getter<A> = unsafe extern "C" fn(Mem, *mut A) -> c_int;

/// The SUNDIALS functions IDA and CVODE both have with the same signature, under their own names.
/// (`pub` only because the sealed `family::sealed::Api` names it; the module is private.)
pub struct Ffi {
    /// `IDAFree` / `CVodeFree`.
    pub free: unsafe extern "C" fn(*mut Mem),
    pub set_err_handler:
        Named<unsafe extern "C" fn(Mem, sys::IDAErrHandlerFn, *mut c_void) -> c_int>,
    pub set_user_data: Setter<*mut c_void>,
    pub ss_tolerances: Named<unsafe extern "C" fn(Mem, f64, f64) -> c_int>,
    pub sv_tolerances: Named<unsafe extern "C" fn(Mem, f64, sys::N_Vector) -> c_int>,
    pub set_linear_solver:
        Named<unsafe extern "C" fn(Mem, sys::SUNLinearSolver, sys::SUNMatrix) -> c_int>,
    pub set_nonlinear_solver: Named<unsafe extern "C" fn(Mem, sys::SUNNonlinearSolver) -> c_int>,
    pub set_max_step: Setter<f64>,
    pub set_max_num_steps: Setter<c_long>,
    pub set_max_ord: Setter<c_int>,
    pub set_init_step: Setter<f64>,
    pub set_stop_time: Setter<f64>,
    pub set_root_direction: Setter<*mut c_int>,
    pub set_no_inactive_root_warn: Named<unsafe extern "C" fn(Mem) -> c_int>,
    pub get_root_info: Setter<*mut c_int>,
    pub get_dky: Named<unsafe extern "C" fn(Mem, f64, c_int, sys::N_Vector) -> c_int>,
    /// `IDAGetErrWeights` / `CVodeGetErrWeights`.
    pub get_err_weights: Named<unsafe extern "C" fn(Mem, sys::N_Vector) -> c_int>,
    /// The nine counters of [`Stats`](crate::Stats), in its field order (steps, residual or
    /// right-hand-side evaluations, ... root evaluations).
    pub counters: [Getter<c_long>; 9],
    pub get_last_order: Getter<c_int>,
    pub get_last_step: Getter<f64>,
    pub get_current_step: Getter<f64>,
    pub get_current_time: Getter<f64>,
}

pub(crate) mod sealed {
    use super::*;

    /// The family-specific parts of a [`Solver`](crate::Solver) (not nameable outside the crate).
    pub trait Api {
        /// `"IDA"` or `"CVODE"`.
        const NAME: &'static str;
        /// The functions both families have, under this family's names.
        const FFI: Ffi;
        /// The user callback SUNDIALS calls most: `Residual` (IDA) or `Rhs` (CVODE).
        const MAIN_CALLBACK: Callback;
        /// Names of the entry points below, for errors.
        const CREATE: &'static str;
        const INIT: &'static str;
        const SET_JAC_FN: &'static str;
        const ROOT_INIT: &'static str;
        const SOLVE: &'static str;
        const REINIT: &'static str;
        /// Return codes the shared code tells apart.
        const MEM_FAIL: c_int;
        const TSTOP_RETURN: c_int;
        const ROOT_RETURN: c_int;
        const BAD_T: c_int;
        const BAD_K: c_int;

        /// The family's options ([`IdaOptions`](crate::IdaOptions), [`CvodeOptions`](crate::CvodeOptions)).
        type Options;
        /// State only this family keeps, freed before the SUNDIALS context (IDA: `y'` and whether
        /// the differential marks were set; CVODE: nothing).
        type Extra: Debug;

        /// Whether the sparse structure must hold the diagonal: CVODE forms `I - γJ` in the
        /// Jacobian's own matrix (`SUNMatScaleAddI`), IDA has `cj` inside its Jacobian.
        const ADD_DIAGONAL: bool;

        /// The fields both families' options share, for validation and application.
        fn common(opts: &Self::Options) -> CommonOptions<'_>;
        /// The Anderson depth when the options ask for the fixed-point nonlinear solver (then
        /// no linear solver is made), `None` for Newton.
        fn fixed_point(opts: &Self::Options) -> Result<Option<i32>, crate::SolverError>;
        /// The linear multistep method (IDA: always BDF).
        fn method(opts: &Self::Options) -> crate::Method;

        /// Classifies a failure code.
        fn kind(code: c_int) -> Kind;
        /// The name of a return code, for messages when SUNDIALS printed nothing.
        fn flag_name(code: c_int) -> &'static str;
        /// The derivative returned with the solution (IDA's `y'`; empty for CVODE, which returns
        /// none), checked for finiteness after every step.
        fn yp(extra: &Self::Extra) -> &[f64];

        /// `IDACreate` / `CVodeCreate`: new integrator memory (null on allocation failure).
        ///
        /// # Safety
        /// `ctx` must be a live context.
        unsafe fn create(ctx: sys::SUNContext, opts: &Self::Options) -> Mem;
        /// `IDAInit` / `CVodeInit` with this family's main callback for the system type.
        ///
        /// # Safety
        /// `mem` is live memory of this family; `y` (and the vectors of `extra`) are live vectors of
        /// the system's length.
        unsafe fn init(mem: Mem, t0: f64, y: &NVec, extra: &Self::Extra) -> c_int;
        /// `IDASetJacFn` / `CVodeSetJacFn` with the Jacobian trampoline for the system type.
        ///
        /// # Safety
        /// `mem` is live memory whose user data is the system's `UserData`.
        unsafe fn set_jac_fn(mem: Mem) -> c_int;
        /// `IDARootInit` / `CVodeRootInit` for `nroots` root functions of the system type.
        ///
        /// # Safety
        /// As for [`Api::set_jac_fn`], and `nroots` is the system's number of root functions.
        unsafe fn root_init(mem: Mem, nroots: c_int) -> c_int;
        /// `IDASolve` / `CVode` towards `tout`, one internal step if `one_step`; writes the reached
        /// time into `tret` and the solution into `y` (and `extra`).
        ///
        /// # Safety
        /// As for [`Api::init`]; no Rust reference to the user data may be live during the call.
        unsafe fn solve(
            mem: Mem,
            tout: f64,
            tret: &mut f64,
            y: &NVec,
            extra: &Self::Extra,
            one_step: bool,
        ) -> c_int;
        /// `IDAReInit` / `CVodeReInit` at `t0` from `y` (and `extra`), which SUNDIALS copies.
        ///
        /// # Safety
        /// As for [`Api::init`].
        unsafe fn reinit(mem: Mem, t0: f64, y: &NVec, extra: &Self::Extra) -> c_int;
    }
}
