//! [`Cvode`]: SUNDIALS CVODE (variable-order BDF or Adams for `y' = f(t, y)`) as a [`Solver`]
//! family.
//!
//! Lifecycle: [`Cvode::new`] (CVodeCreate with BDF or Adams, CVodeInit, tolerances, dense linear
//! solver for the Newton iteration, options, roots) → repeated [`Solver::solve`] (with
//! [`Cvode::reinit`] after discontinuities) → `Drop` frees everything. What CVODE shares with IDA
//! lives in [`Solver`]; this file holds CVODE's entry points.

mod callbacks;

use std::marker::PhantomData;
use std::os::raw::c_int;

use sundials_sys as sys;

use crate::context::NVec;
use crate::error::{Callback, SolverError};
use crate::family::{named, sealed, Family, Ffi, Mem};
use crate::flags::{cvode_flag_name, cvode_kind, Kind};
use crate::integrator::{validate_inputs, Shape, Solver};
use crate::options::{CommonOptions, CvodeOptions, Method};
use crate::system::OdeSystem;

/// Highest order CVODE supports for each method.
fn max_order_limit(method: Method) -> i32 {
    match method {
        Method::Bdf => 5,
        Method::Adams => 12,
    }
}

/// The CVODE family for system `S` (a type-level marker; see [`Cvode`]).
pub struct CvodeFamily<S>(PhantomData<fn() -> S>);

/// A SUNDIALS CVODE integrator (variable-order BDF or Adams for `y' = f(t, y)`) driving system `S`.
pub type Cvode<S> = Solver<CvodeFamily<S>>;

impl<S: OdeSystem> Family for CvodeFamily<S> {
    type System = S;
}

impl<S: OdeSystem> sealed::Api for CvodeFamily<S> {
    const NAME: &'static str = "Cvode";
    const FFI: Ffi = Ffi {
        free: sys::CVodeFree,
        set_err_handler: named!(CVodeSetErrHandlerFn),
        set_user_data: named!(CVodeSetUserData),
        ss_tolerances: named!(CVodeSStolerances),
        sv_tolerances: named!(CVodeSVtolerances),
        set_linear_solver: named!(CVodeSetLinearSolver),
        set_nonlinear_solver: named!(CVodeSetNonlinearSolver),
        set_max_step: named!(CVodeSetMaxStep),
        set_max_num_steps: named!(CVodeSetMaxNumSteps),
        set_max_ord: named!(CVodeSetMaxOrd),
        set_init_step: named!(CVodeSetInitStep),
        set_stop_time: named!(CVodeSetStopTime),
        set_root_direction: named!(CVodeSetRootDirection),
        set_no_inactive_root_warn: named!(CVodeSetNoInactiveRootWarn),
        get_root_info: named!(CVodeGetRootInfo),
        get_dky: named!(CVodeGetDky),
        get_err_weights: named!(CVodeGetErrWeights),
        counters: [
            sys::CVodeGetNumSteps,
            sys::CVodeGetNumRhsEvals,
            sys::CVodeGetNumLinRhsEvals,
            sys::CVodeGetNumJacEvals,
            sys::CVodeGetNumLinSolvSetups,
            sys::CVodeGetNumNonlinSolvIters,
            sys::CVodeGetNumErrTestFails,
            sys::CVodeGetNumNonlinSolvConvFails,
            sys::CVodeGetNumGEvals,
        ],
        get_last_order: sys::CVodeGetLastOrder,
        get_last_step: sys::CVodeGetLastStep,
        get_current_step: sys::CVodeGetCurrentStep,
        get_current_time: sys::CVodeGetCurrentTime,
    };
    const MAIN_CALLBACK: Callback = Callback::Rhs;
    const CREATE: &'static str = "CVodeCreate";
    const INIT: &'static str = "CVodeInit";
    const SET_JAC_FN: &'static str = "CVodeSetJacFn";
    const ROOT_INIT: &'static str = "CVodeRootInit";
    const SOLVE: &'static str = "CVode";
    const REINIT: &'static str = "CVodeReInit";
    const MEM_FAIL: c_int = sys::CV_MEM_FAIL;
    const TSTOP_RETURN: c_int = sys::CV_TSTOP_RETURN;
    const ROOT_RETURN: c_int = sys::CV_ROOT_RETURN;
    const BAD_T: c_int = sys::CV_BAD_T;
    const BAD_K: c_int = sys::CV_BAD_K;

    type Options = CvodeOptions;
    type Extra = ();

    const ADD_DIAGONAL: bool = true;

    fn fixed_point(o: &CvodeOptions) -> Result<Option<i32>, SolverError> {
        o.fixed_point()
    }

    fn method(o: &CvodeOptions) -> Method {
        o.method
    }

    fn common(o: &CvodeOptions) -> CommonOptions<'_> {
        CommonOptions {
            tol: &o.tol,
            max_step: o.max_step,
            max_num_steps: o.max_num_steps,
            max_order: o.max_order,
            max_order_limit: max_order_limit(o.method),
            init_step: o.init_step,
            stop_time: o.stop_time,
            root_directions: o.root_directions.as_deref(),
            linear_solver: o.linear_solver,
        }
    }

    fn kind(code: c_int) -> Kind {
        cvode_kind(code)
    }

    fn flag_name(code: c_int) -> &'static str {
        cvode_flag_name(code)
    }

    fn yp(_: &()) -> &[f64] {
        &[]
    }

    unsafe fn create(ctx: sys::SUNContext, opts: &CvodeOptions) -> Mem {
        let lmm = match opts.method {
            Method::Bdf => sys::CV_BDF,
            Method::Adams => sys::CV_ADAMS,
        };
        // SAFETY: `ctx` is live (the caller's contract).
        unsafe { sys::CVodeCreate(lmm, ctx) }
    }

    unsafe fn init(mem: Mem, t0: f64, y: &NVec, _: &()) -> c_int {
        // SAFETY: live memory and vector (the caller's contract).
        unsafe { sys::CVodeInit(mem, Some(callbacks::rhs::<S>), t0, y.raw()) }
    }

    unsafe fn set_jac_fn(mem: Mem) -> c_int {
        // SAFETY: live memory whose user data is our UserData<S> (the caller's contract).
        unsafe { sys::CVodeSetJacFn(mem, Some(callbacks::jacobian::<S>)) }
    }

    unsafe fn root_init(mem: Mem, nroots: c_int) -> c_int {
        // SAFETY: as in `set_jac_fn`; `nroots` is S's number of root functions.
        unsafe { sys::CVodeRootInit(mem, nroots, Some(callbacks::roots::<S>)) }
    }

    unsafe fn solve(
        mem: Mem,
        tout: f64,
        tret: &mut f64,
        y: &NVec,
        _: &(),
        one_step: bool,
    ) -> c_int {
        let itask = if one_step {
            sys::CV_ONE_STEP
        } else {
            sys::CV_NORMAL
        };
        // SAFETY: live memory; `y` receives the solution (the caller's contract).
        unsafe { sys::CVode(mem, tout, y.raw(), tret, itask) }
    }

    unsafe fn reinit(mem: Mem, t0: f64, y: &NVec, _: &()) -> c_int {
        // SAFETY: live memory; CVodeReInit copies our vector.
        unsafe { sys::CVodeReInit(mem, t0, y.raw()) }
    }
}

impl<S: OdeSystem> Cvode<S> {
    /// Creates an integrator for `system` starting at `t0` from `y0` (length `n`).
    ///
    /// Both methods use a Newton iteration with the dense linear solver (CVODE's default
    /// nonlinear solver), which also copes with moderately stiff phases of an Adams run.
    pub fn new(system: S, t0: f64, y0: &[f64], opts: &CvodeOptions) -> Result<Self, SolverError> {
        let shape = Shape {
            n: system.len(),
            nroots: system.num_roots(),
            has_jacobian: system.has_jacobian(),
            pattern: system.jacobian_pattern().map(<[_]>::to_vec),
        };
        validate_inputs(shape.n, t0, &[("y0", y0)])?;
        Solver::create(system, shape, t0, y0, opts, |_| Ok(()))
    }

    /// Starts a new problem of the same system at `t0` from `y0` with options `opts`, reusing
    /// every SUNDIALS object: afterwards the integrator behaves as `Cvode::new(system, t0, y0,
    /// opts)` would (options left `None` are SUNDIALS' defaults again, the root directions
    /// `opts`' or both ways). The method, the nonlinear solver and the linear solver must be
    /// those it was created with ([`accepts`](Solver::accepts)), else
    /// [`SolverError::BadInput`]. The system's own state is the caller's to reset, through
    /// [`system_mut`](Solver::system_mut). Counters restart from zero.
    pub fn reinit_with(
        &mut self,
        t0: f64,
        y0: &[f64],
        opts: &CvodeOptions,
    ) -> Result<(), SolverError> {
        validate_inputs(self.n(), t0, &[("y0", y0)])?;
        self.reinit_with_options(t0, y0, opts)
    }

    /// Restarts the integration at `t0` from `y0` (e.g. after an event changed the state),
    /// keeping options, root functions and the stop time. Counters in [`Stats`](crate::Stats)
    /// restart from zero.
    pub fn reinit(&mut self, t0: f64, y0: &[f64]) -> Result<(), SolverError> {
        validate_inputs(self.n(), t0, &[("y0", y0)])?;
        self.reinit_at(t0, y0)
    }
}
