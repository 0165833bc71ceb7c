//! [`Ida`]: SUNDIALS IDA (variable-order BDF for `F(t, y, y') = 0`) as a [`Solver`] family.
//!
//! Lifecycle: [`Ida::new`] (IDACreate, IDAInit, tolerances, dense linear solver, options, roots) →
//! optionally [`Ida::set_differential`] and [`Ida::calc_ic`] → repeated [`Solver::solve`] (with
//! [`Ida::reinit`] after discontinuities) → `Drop` frees everything. What IDA shares with CVODE
//! lives in [`Solver`]; this file holds IDA's entry points and what only IDA has: `y'`, the
//! differential/algebraic marks and the consistent initialisation.

mod callbacks;

use std::marker::PhantomData;
use std::os::raw::c_int;

use sundials_sys as sys;

use crate::context::NVec;
use crate::error::{Callback, SolverError};
use crate::family::{named, sealed, Family, Ffi, Mem};
use crate::flags::{ida_flag_name, ida_kind, Kind};
use crate::integrator::{validate_inputs, Shape, Solver};
use crate::options::{CommonOptions, IdaOptions, Method};
use crate::system::DaeSystem;
use crate::validate::{check_len, validate_time};

/// Highest BDF order IDA supports.
const IDA_MAX_ORDER: i32 = 5;

/// The IDA family for system `S` (a type-level marker; see [`Ida`]).
pub struct IdaFamily<S>(PhantomData<fn() -> S>);

/// A SUNDIALS IDA integrator (variable-order BDF for `F(t, y, y') = 0`) driving system `S`.
pub type Ida<S> = Solver<IdaFamily<S>>;

/// What only IDA keeps: the derivative it returns with the solution, and the marks' state.
#[derive(Debug)]
pub struct IdaExtra {
    /// `y'(t)`, received with `y` from every solve.
    yp: NVec,
    /// Whether IDASetId has been called (required by calc_ic and suppress_alg).
    has_id: bool,
}

impl<S: DaeSystem> Family for IdaFamily<S> {
    type System = S;
}

impl<S: DaeSystem> sealed::Api for IdaFamily<S> {
    const NAME: &'static str = "Ida";
    const FFI: Ffi = Ffi {
        free: sys::IDAFree,
        set_err_handler: named!(IDASetErrHandlerFn),
        set_user_data: named!(IDASetUserData),
        ss_tolerances: named!(IDASStolerances),
        sv_tolerances: named!(IDASVtolerances),
        set_linear_solver: named!(IDASetLinearSolver),
        set_nonlinear_solver: named!(IDASetNonlinearSolver),
        set_max_step: named!(IDASetMaxStep),
        set_max_num_steps: named!(IDASetMaxNumSteps),
        set_max_ord: named!(IDASetMaxOrd),
        set_init_step: named!(IDASetInitStep),
        set_stop_time: named!(IDASetStopTime),
        set_root_direction: named!(IDASetRootDirection),
        set_no_inactive_root_warn: named!(IDASetNoInactiveRootWarn),
        get_root_info: named!(IDAGetRootInfo),
        get_dky: named!(IDAGetDky),
        get_err_weights: named!(IDAGetErrWeights),
        counters: [
            sys::IDAGetNumSteps,
            sys::IDAGetNumResEvals,
            sys::IDAGetNumLinResEvals,
            sys::IDAGetNumJacEvals,
            sys::IDAGetNumLinSolvSetups,
            sys::IDAGetNumNonlinSolvIters,
            sys::IDAGetNumErrTestFails,
            sys::IDAGetNumNonlinSolvConvFails,
            sys::IDAGetNumGEvals,
        ],
        get_last_order: sys::IDAGetLastOrder,
        get_last_step: sys::IDAGetLastStep,
        get_current_step: sys::IDAGetCurrentStep,
        get_current_time: sys::IDAGetCurrentTime,
    };
    const MAIN_CALLBACK: Callback = Callback::Residual;
    const CREATE: &'static str = "IDACreate";
    const INIT: &'static str = "IDAInit";
    const SET_JAC_FN: &'static str = "IDASetJacFn";
    const ROOT_INIT: &'static str = "IDARootInit";
    const SOLVE: &'static str = "IDASolve";
    const REINIT: &'static str = "IDAReInit";
    const MEM_FAIL: c_int = sys::IDA_MEM_FAIL;
    const TSTOP_RETURN: c_int = sys::IDA_TSTOP_RETURN;
    const ROOT_RETURN: c_int = sys::IDA_ROOT_RETURN;
    const BAD_T: c_int = sys::IDA_BAD_T;
    const BAD_K: c_int = sys::IDA_BAD_K;

    type Options = IdaOptions;
    type Extra = IdaExtra;

    const ADD_DIAGONAL: bool = false;

    fn fixed_point(_o: &IdaOptions) -> Result<Option<i32>, SolverError> {
        Ok(None)
    }

    fn method(_o: &IdaOptions) -> Method {
        Method::Bdf
    }

    fn common(o: &IdaOptions) -> CommonOptions<'_> {
        CommonOptions {
            tol: &o.tol,
            max_step: o.max_step,
            max_num_steps: o.max_num_steps,
            max_order: o.max_order,
            max_order_limit: IDA_MAX_ORDER,
            init_step: o.init_step,
            stop_time: o.stop_time,
            root_directions: o.root_directions.as_deref(),
            linear_solver: o.linear_solver,
        }
    }

    fn kind(code: c_int) -> Kind {
        ida_kind(code)
    }

    fn flag_name(code: c_int) -> &'static str {
        ida_flag_name(code)
    }

    fn yp(extra: &IdaExtra) -> &[f64] {
        extra.yp.as_slice()
    }

    unsafe fn create(ctx: sys::SUNContext, _opts: &IdaOptions) -> Mem {
        // SAFETY: `ctx` is live (the caller's contract).
        unsafe { sys::IDACreate(ctx) }
    }

    unsafe fn init(mem: Mem, t0: f64, y: &NVec, extra: &IdaExtra) -> c_int {
        let res: sys::IDAResFn = Some(callbacks::residual::<S>);
        // SAFETY: live memory and vectors (the caller's contract).
        unsafe { sys::IDAInit(mem, res, t0, y.raw(), extra.yp.raw()) }
    }

    unsafe fn set_jac_fn(mem: Mem) -> c_int {
        // SAFETY: live memory whose user data is our UserData<S> (the caller's contract).
        unsafe { sys::IDASetJacFn(mem, Some(callbacks::jacobian::<S>)) }
    }

    unsafe fn root_init(mem: Mem, nroots: c_int) -> c_int {
        // SAFETY: as in `set_jac_fn`; `nroots` is S's number of root functions.
        unsafe { sys::IDARootInit(mem, nroots, Some(callbacks::roots::<S>)) }
    }

    unsafe fn solve(
        mem: Mem,
        tout: f64,
        tret: &mut f64,
        y: &NVec,
        extra: &IdaExtra,
        one_step: bool,
    ) -> c_int {
        let itask = if one_step {
            sys::IDA_ONE_STEP
        } else {
            sys::IDA_NORMAL
        };
        // SAFETY: live memory; `y`/`yp` receive the solution (the caller's contract).
        unsafe { sys::IDASolve(mem, tout, tret, y.raw(), extra.yp.raw(), itask) }
    }

    unsafe fn reinit(mem: Mem, t0: f64, y: &NVec, extra: &IdaExtra) -> c_int {
        // SAFETY: live memory; IDAReInit copies our vectors.
        unsafe { sys::IDAReInit(mem, t0, y.raw(), extra.yp.raw()) }
    }
}

impl<S: DaeSystem> Ida<S> {
    /// Creates an integrator for `system` starting at `t0` from `y0`, `yp0` (length `n`).
    ///
    /// The initial values need not be consistent if [`Ida::calc_ic`] is called before solving.
    pub fn new(
        system: S,
        t0: f64,
        y0: &[f64],
        yp0: &[f64],
        opts: &IdaOptions,
    ) -> Result<Self, SolverError> {
        let shape = Shape {
            n: system.len(),
            nroots: system.num_roots(),
            has_jacobian: system.has_jacobian(),
            pattern: system.jacobian_pattern().map(<[_]>::to_vec),
        };
        validate_inputs(shape.n, t0, &[("y0", y0), ("yp0", yp0)])?;
        Solver::create(system, shape, t0, y0, opts, |ctx| {
            Ok(IdaExtra {
                yp: NVec::from_slice(ctx, yp0)?,
                has_id: false,
            })
        })
    }

    /// Marks each unknown as differential (`true`: its derivative appears in `F`) or algebraic
    /// (`false`), via `IDASetId`. Needed by [`Ida::calc_ic`] and [`Ida::set_suppress_alg`].
    pub fn set_differential(&mut self, is_differential: &[bool]) -> Result<(), SolverError> {
        check_len("is_differential", is_differential.len(), self.n())?;
        let ids: Vec<f64> = is_differential
            .iter()
            .map(|&d| if d { 1.0 } else { 0.0 })
            .collect();
        // IDASetId copies the vector.
        let id = NVec::from_slice(self.context(), &ids)?;
        // SAFETY: live memory and vector of length n.
        let code = unsafe { sys::IDASetId(self.mem(), id.raw()) };
        self.check("IDASetId", code)?;
        self.extra_mut().has_id = true;
        Ok(())
    }

    /// Excludes (`true`) the algebraic unknowns from the local error test, as SUNDIALS recommends
    /// for index-reduced systems. Requires [`Ida::set_differential`] first.
    pub fn set_suppress_alg(&mut self, on: bool) -> Result<(), SolverError> {
        self.require_id("set_suppress_alg")?;
        // SAFETY: live memory; the id vector has been set.
        let code = unsafe { sys::IDASetSuppressAlg(self.mem(), c_int::from(on)) };
        self.check("IDASetSuppressAlg", code)
    }

    /// Computes consistent initial values (`IDA_YA_YDP_INIT`): the algebraic unknowns and the
    /// derivatives of the differential ones, keeping the differential unknowns fixed. `y()` and
    /// `yp()` are updated. `t_first_out` is the first output time (gives IDA the direction and a
    /// scale for the trial step). Requires [`Ida::set_differential`] first.
    pub fn calc_ic(&mut self, t_first_out: f64) -> Result<(), SolverError> {
        self.require_id("calc_ic")?;
        validate_time("t_first_out", t_first_out)?;
        let t = self.t();
        if t_first_out == t {
            return Err(SolverError::bad_input(format!(
                "calc_ic: t_first_out must differ from the current time {t}"
            )));
        }
        self.reset_diagnostics();
        // SAFETY: live memory with id set; callbacks see our UserData.
        let code = unsafe { sys::IDACalcIC(self.mem(), sys::IDA_YA_YDP_INIT, t_first_out) };
        if code < 0 {
            let err = self.error("IDACalcIC", code, t);
            return Err(match err {
                SolverError::CallbackPanicked { .. }
                | SolverError::NonFinite { .. }
                | SolverError::ResidualFailed { .. }
                | SolverError::JacobianFailed { .. }
                | SolverError::BadInput { .. } => err,
                _ => SolverError::InitialConditionFailed {
                    code,
                    t,
                    message: self.message().to_owned(),
                },
            });
        }
        let (y, yp) = (self.y_vec().raw(), self.extra().yp.raw());
        // SAFETY: live memory and our own vectors of length n.
        let code = unsafe { sys::IDAGetConsistentIC(self.mem(), y, yp) };
        self.check("IDAGetConsistentIC", code)
    }

    /// Restarts the integration at `t0` from `y0`, `yp0` (e.g. after an event changed the state),
    /// keeping options, root functions, the stop time and the differential/algebraic marks.
    /// Counters in [`Stats`](crate::Stats) restart from zero.
    pub fn reinit(&mut self, t0: f64, y0: &[f64], yp0: &[f64]) -> Result<(), SolverError> {
        validate_inputs(self.n(), t0, &[("y0", y0), ("yp0", yp0)])?;
        self.extra_mut().yp.as_mut_slice().copy_from_slice(yp0);
        self.reinit_at(t0, y0)
    }

    /// Starts a new problem of the same system at `t0` from `y0`, `yp0`, with options `opts`,
    /// reusing every SUNDIALS object: afterwards the integrator behaves as
    /// `Ida::new(system, t0, y0, yp0, opts)` would (options left `None` are SUNDIALS' defaults
    /// again, the root directions `opts`' or both ways), except that the differential marks stay
    /// (set them again if they change). The linear solver must be the one it was created with
    /// ([`accepts`](Solver::accepts)), else [`SolverError::BadInput`]. The system's own state (a
    /// parameter vector, say) is the caller's to reset, through
    /// [`system_mut`](Solver::system_mut). Counters restart from zero.
    pub fn reinit_with(
        &mut self,
        t0: f64,
        y0: &[f64],
        yp0: &[f64],
        opts: &IdaOptions,
    ) -> Result<(), SolverError> {
        validate_inputs(self.n(), t0, &[("y0", y0), ("yp0", yp0)])?;
        self.extra_mut().yp.as_mut_slice().copy_from_slice(yp0);
        self.reinit_with_options(t0, y0, opts)
    }

    /// The current derivative `y'(t)` (length `n`).
    pub fn yp(&self) -> &[f64] {
        self.extra().yp.as_slice()
    }

    fn require_id(&self, what: &str) -> Result<(), SolverError> {
        if self.extra().has_id {
            Ok(())
        } else {
            Err(SolverError::bad_input(format!(
                "{what} needs set_differential to be called first"
            )))
        }
    }
}
