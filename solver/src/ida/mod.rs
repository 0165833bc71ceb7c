//! [`Ida`]: the safe owner of one SUNDIALS IDA integrator for a [`DaeSystem`].
//!
//! Lifecycle: [`Ida::new`] (IDACreate, IDAInit, tolerances, dense linear solver, options, roots) →
//! optionally [`Ida::set_differential`] and [`Ida::calc_ic`] → repeated [`Ida::solve`] (with
//! [`Ida::reinit`] after discontinuities) → `Drop` frees everything.

mod callbacks;

use std::os::raw::{c_int, c_long, c_void};
use std::ptr::NonNull;

use sundials_sys as sys;

use crate::callback::UserData;
use crate::context::{alloc_error, Context, DenseSolver, NVec, NVecView, UserBox};
use crate::error::{Callback, SolverError};
use crate::flags::{ida_kind, to_error, FailContext, Kind};
use crate::options::{Atol, CommonOptions, IdaOptions, LinearSolver};
use crate::outcome::{Mode, StepOutcome};
use crate::stats::{count, Stats};
use crate::system::DaeSystem;
use crate::validate::{check_finite, check_len, solution_check, validate_max_step, validate_time};

/// Highest BDF order IDA supports.
const IDA_MAX_ORDER: i32 = 5;

/// IDA integrator memory, freed with `IDAFree`.
#[derive(Debug)]
struct IdaMem(NonNull<c_void>);

impl Drop for IdaMem {
    fn drop(&mut self) {
        let mut p = self.0.as_ptr();
        // SAFETY: created by IDACreate, freed exactly once; the linear solver, vectors, user data
        // and context it references are dropped after it (field order of `Ida`).
        unsafe { sys::IDAFree(&mut p) }
    }
}

/// A SUNDIALS IDA integrator (variable-order BDF for `F(t, y, y') = 0`) driving system `S`.
///
/// Holds the system in a stable heap slot that IDA's callbacks reach through `user_data`.
#[derive(Debug)]
pub struct Ida<S: DaeSystem> {
    // Drop order matters: integrator memory first, context last.
    mem: IdaMem,
    ud: UserBox<UserData<S>>,
    linsys: DenseSolver,
    view: NVecView,
    y: NVec,
    yp: NVec,
    _ctx: Context,
    /// Reused buffer for IDAGetRootInfo (length `num_roots`).
    root_info: Vec<c_int>,
    /// Time of the current solution in `y`/`yp`.
    t: f64,
    /// Whether IDASetId has been called (required by calc_ic and suppress_alg).
    has_id: bool,
}

// SAFETY: all SUNDIALS objects are owned exclusively by this value and SUNDIALS keeps no
// thread-local state for them, so moving the whole integrator to another thread is sound when the
// system itself may move. `Ida` is not `Sync` (raw pointers), which `dky(&self)` relies on.
unsafe impl<S: DaeSystem + Send> Send for Ida<S> {}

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
        let n = system.len();
        let nroots = system.num_roots();
        validate_inputs(n, t0, y0, yp0)?;
        CommonOptions {
            tol: &opts.tol,
            max_step: opts.max_step,
            max_num_steps: opts.max_num_steps,
            max_order: opts.max_order,
            max_order_limit: IDA_MAX_ORDER,
            init_step: opts.init_step,
            stop_time: opts.stop_time,
            root_directions: opts.root_directions.as_deref(),
        }
        .validate(n, nroots)?;
        let has_jacobian = system.has_jacobian();

        // Locals are created in the reverse of their drop order so that an early return frees
        // them correctly too.
        let ctx = Context::new()?;
        let y = NVec::from_slice(&ctx, y0)?;
        let yp = NVec::from_slice(&ctx, yp0)?;
        let view = NVecView::new(&ctx, n)?;
        let linsys = match opts.linear_solver {
            LinearSolver::Dense => DenseSolver::new(&ctx, &y)?,
        };
        let ud = UserBox::new(UserData::new(system, n, nroots));
        // SAFETY: `ctx` is live; IDACreate returns null on allocation failure.
        let mem = NonNull::new(unsafe { sys::IDACreate(ctx.raw()) })
            .map(IdaMem)
            .ok_or_else(|| alloc_error("IDACreate", sys::IDA_MEM_FAIL))?;

        let mut ida = Ida {
            mem,
            ud,
            linsys,
            view,
            y,
            yp,
            _ctx: ctx,
            root_info: vec![0; nroots],
            t: t0,
            has_id: false,
        };
        ida.configure(t0, opts, has_jacobian, nroots)?;
        Ok(ida)
    }

    fn configure(
        &mut self,
        t0: f64,
        opts: &IdaOptions,
        has_jacobian: bool,
        nroots: usize,
    ) -> Result<(), SolverError> {
        let mem = self.mem();
        let ud = self.ud.as_c_ptr();
        // Invariants for every FFI call in `configure`: `mem` is a live IDA memory; `ud` points to the UserData<S> our
        // callbacks expect and lives as long as `mem`; vectors and the linear solver are live.
        // SAFETY: live memory and user data, see the invariants at the top of `configure`.
        let code =
            unsafe { sys::IDASetErrHandlerFn(mem, Some(crate::callback::err_handler::<S>), ud) };
        self.check("IDASetErrHandlerFn", code)?;
        // SAFETY: live memory and user data, see the invariants at the top of `configure`.
        let code = unsafe {
            sys::IDAInit(
                mem,
                Some(callbacks::residual::<S>),
                t0,
                self.y.raw(),
                self.yp.raw(),
            )
        };
        self.check("IDAInit", code)?;
        // SAFETY: live memory and user data, see the invariants at the top of `configure`.
        let code = unsafe { sys::IDASetUserData(mem, ud) };
        self.check("IDASetUserData", code)?;
        let code = match &opts.tol.atol {
            // SAFETY: live memory and user data, see the invariants at the top of `configure`.
            Atol::Scalar(a) => unsafe { sys::IDASStolerances(mem, opts.tol.rtol, *a) },
            Atol::Vector(v) => {
                // IDASVtolerances copies the vector, so a temporary is enough.
                let atol = NVec::from_slice(&self._ctx, v)?;
                // SAFETY: live memory and user data, see the invariants at the top of `configure`.
                unsafe { sys::IDASVtolerances(mem, opts.tol.rtol, atol.raw()) }
            }
        };
        self.check("IDASStolerances", code)?;
        // SAFETY: live memory and user data, see the invariants at the top of `configure`.
        let code = unsafe {
            sys::IDASetLinearSolver(mem, self.linsys.linear_solver(), self.linsys.matrix())
        };
        self.check("IDASetLinearSolver", code)?;
        if has_jacobian {
            // SAFETY: live memory and user data, see the invariants at the top of `configure`.
            let code = unsafe { sys::IDASetJacFn(mem, Some(callbacks::jacobian::<S>)) };
            self.check("IDASetJacFn", code)?;
        }
        if let Some(h) = opts.max_step {
            self.set_max_step(h)?;
        }
        if let Some(m) = opts.max_num_steps {
            // SAFETY: live memory and user data, see the invariants at the top of `configure`.
            let code = unsafe { sys::IDASetMaxNumSteps(mem, m as c_long) };
            self.check("IDASetMaxNumSteps", code)?;
        }
        if let Some(q) = opts.max_order {
            // SAFETY: live memory and user data, see the invariants at the top of `configure`.
            let code = unsafe { sys::IDASetMaxOrd(mem, q) };
            self.check("IDASetMaxOrd", code)?;
        }
        if let Some(h) = opts.init_step {
            // SAFETY: live memory and user data, see the invariants at the top of `configure`.
            let code = unsafe { sys::IDASetInitStep(mem, h) };
            self.check("IDASetInitStep", code)?;
        }
        if let Some(ts) = opts.stop_time {
            self.set_stop_time(ts)?;
        }
        if nroots > 0 {
            let m = c_int::try_from(nroots)
                .map_err(|_| SolverError::bad_input(format!("{nroots} root functions")))?;
            // SAFETY: live memory and user data, see the invariants at the top of `configure`.
            let code = unsafe { sys::IDARootInit(mem, m, Some(callbacks::roots::<S>)) };
            self.check("IDARootInit", code)?;
            if let Some(dirs) = &opts.root_directions {
                // IDASetRootDirection copies the array; the mutable pointer is an API artefact.
                let mut dirs: Vec<c_int> = dirs.clone();
                // SAFETY: live memory and user data, see the invariants at the top of `configure`.
                let code = unsafe { sys::IDASetRootDirection(mem, dirs.as_mut_ptr()) };
                self.check("IDASetRootDirection", code)?;
            }
            // Roots that are zero at t0 are handled by IDA; its warning about them is noise.
            // SAFETY: live memory and user data, see the invariants at the top of `configure`.
            let code = unsafe { sys::IDASetNoInactiveRootWarn(mem) };
            self.check("IDASetNoInactiveRootWarn", code)?;
        }
        Ok(())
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
        let id = NVec::from_slice(&self._ctx, &ids)?;
        // SAFETY: live memory and vector of length n.
        let code = unsafe { sys::IDASetId(self.mem(), id.raw()) };
        self.check("IDASetId", code)?;
        self.has_id = true;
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
        if t_first_out == self.t {
            return Err(SolverError::bad_input(format!(
                "calc_ic: t_first_out must differ from the current time {}",
                self.t
            )));
        }
        self.ud.get_mut().diag.reset();
        // SAFETY: live memory with id set; callbacks see our UserData.
        let code = unsafe { sys::IDACalcIC(self.mem(), sys::IDA_YA_YDP_INIT, t_first_out) };
        if code < 0 {
            let err = self.error("IDACalcIC", code, self.t);
            return Err(match err {
                SolverError::CallbackPanicked { .. }
                | SolverError::NonFinite { .. }
                | SolverError::ResidualFailed { .. }
                | SolverError::JacobianFailed { .. }
                | SolverError::BadInput { .. } => err,
                _ => SolverError::InitialConditionFailed {
                    code,
                    t: self.t,
                    message: self.ud.get().diag.message.clone(),
                },
            });
        }
        // SAFETY: live memory and our own vectors of length n.
        let code = unsafe { sys::IDAGetConsistentIC(self.mem(), self.y.raw(), self.yp.raw()) };
        self.check("IDAGetConsistentIC", code)
    }

    /// Integrates towards `tout`: in [`Mode::Normal`] until `tout` (interpolated), in
    /// [`Mode::OneStep`] for one internal step. Stops early at a root or the stop time.
    pub fn solve(&mut self, tout: f64, mode: Mode) -> Result<StepOutcome, SolverError> {
        validate_time("tout", tout)?;
        let itask = match mode {
            Mode::Normal => sys::IDA_NORMAL,
            Mode::OneStep => sys::IDA_ONE_STEP,
        };
        self.ud.get_mut().diag.reset();
        let mut tret = self.t;
        // SAFETY: live memory; `y`/`yp` are our own length-n vectors that receive the solution;
        // callbacks reach the UserData, to which no Rust reference is live during the call.
        let code = unsafe {
            sys::IDASolve(
                self.mem(),
                tout,
                &mut tret,
                self.y.raw(),
                self.yp.raw(),
                itask,
            )
        };
        self.t = tret;
        if code < 0 {
            return Err(self.error("IDASolve", code, tret));
        }
        solution_check(tret, self.steps(), self.y.as_slice(), self.yp.as_slice())?;
        match code {
            sys::IDA_SUCCESS => Ok(StepOutcome::Reached { t: tret }),
            sys::IDA_TSTOP_RETURN => {
                self.clear_stop_time()?;
                Ok(StepOutcome::StopTime { t: tret })
            }
            sys::IDA_ROOT_RETURN => {
                // SAFETY: `root_info` has num_roots entries, as IDAGetRootInfo writes.
                let code = unsafe { sys::IDAGetRootInfo(self.mem(), self.root_info.as_mut_ptr()) };
                self.check("IDAGetRootInfo", code)?;
                Ok(StepOutcome::Root {
                    t: tret,
                    which: self.root_info.clone(),
                })
            }
            other => Err(self.error("IDASolve", other, tret)),
        }
    }

    /// Writes the `k`-th derivative of the interpolating polynomial at `t` into `out` (length
    /// `n`). `t` must lie within the last internal step and `0 <= k <=` the current order.
    pub fn dky(&self, t: f64, k: i32, out: &mut [f64]) -> Result<(), SolverError> {
        validate_time("dky t", t)?;
        check_len("dky output", out.len(), self.n())?;
        if k < 0 {
            return Err(SolverError::bad_input(format!(
                "dky derivative order k = {k} < 0"
            )));
        }
        // IDAGetDky checks only the lower end and would silently extrapolate past tn; CVODE
        // rejects both ends, and so do we, with the same round-off allowance SUNDIALS uses.
        let s = self.stats();
        let fuzz = 100.0 * f64::EPSILON * (s.current_time.abs() + s.last_step.abs());
        if (t - s.current_time) * s.last_step.signum() > fuzz {
            return Err(SolverError::bad_input(format!(
                "dky(t = {t}) is past the integrator's current time {}; only interpolation \
                 within the last step is allowed",
                s.current_time
            )));
        }
        // SAFETY: live memory; the view points at `out` (length n) only during the call.
        let code = self
            .view
            .with_buffer(out, |v| unsafe { sys::IDAGetDky(self.mem(), t, k, v) });
        match code {
            sys::IDA_SUCCESS => Ok(()),
            sys::IDA_BAD_T | sys::IDA_BAD_K => Err(SolverError::bad_input(format!(
                "dky(t = {t}, k = {k}) outside the last step (current time {}, order {}): {}",
                self.stats().current_time,
                self.stats().last_order,
                self.ud.get().diag.message
            ))),
            _ => Err(self.error("IDAGetDky", code, t)),
        }
    }

    /// Restarts the integration at `t0` from `y0`, `yp0` (e.g. after an event changed the state),
    /// keeping options, root functions, the stop time and the differential/algebraic marks.
    /// Counters in [`Stats`] restart from zero.
    pub fn reinit(&mut self, t0: f64, y0: &[f64], yp0: &[f64]) -> Result<(), SolverError> {
        validate_inputs(self.n(), t0, y0, yp0)?;
        self.y.as_mut_slice().copy_from_slice(y0);
        self.yp.as_mut_slice().copy_from_slice(yp0);
        self.ud.get_mut().diag.reset();
        // SAFETY: live memory; IDAReInit copies our vectors.
        let code = unsafe { sys::IDAReInit(self.mem(), t0, self.y.raw(), self.yp.raw()) };
        self.check("IDAReInit", code)?;
        self.t = t0;
        Ok(())
    }

    /// Sets a time the integrator will not step past; `solve` then returns
    /// [`StepOutcome::StopTime`] there, after which the stop time is cleared.
    pub fn set_stop_time(&mut self, t: f64) -> Result<(), SolverError> {
        validate_time("stop time", t)?;
        // SAFETY: live memory.
        let code = unsafe { sys::IDASetStopTime(self.mem(), t) };
        self.check("IDASetStopTime", code)
    }

    /// Sets the largest step size (`> 0`, units of `t`).
    pub fn set_max_step(&mut self, h: f64) -> Result<(), SolverError> {
        validate_max_step(h)?;
        // SAFETY: live memory.
        let code = unsafe { sys::IDASetMaxStep(self.mem(), h) };
        self.check("IDASetMaxStep", code)
    }

    /// Time of the current solution.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// The current solution `y(t)` (length `n`).
    pub fn y(&self) -> &[f64] {
        self.y.as_slice()
    }

    /// The current derivative `y'(t)` (length `n`).
    pub fn yp(&self) -> &[f64] {
        self.yp.as_slice()
    }

    /// Work counters since the last (re)initialisation.
    pub fn stats(&self) -> Stats {
        let mem = self.mem();
        let mut c = [0 as c_long; 9];
        let (mut order, mut hlast, mut tcur) = (0, 0.0, 0.0);
        // SAFETY: live memory; every getter writes one value into the given location. Getters only
        // fail on a null memory, which cannot happen here, so their codes are ignored.
        unsafe {
            sys::IDAGetNumSteps(mem, &mut c[0]);
            sys::IDAGetNumResEvals(mem, &mut c[1]);
            sys::IDAGetNumLinResEvals(mem, &mut c[2]);
            sys::IDAGetNumJacEvals(mem, &mut c[3]);
            sys::IDAGetNumLinSolvSetups(mem, &mut c[4]);
            sys::IDAGetNumNonlinSolvIters(mem, &mut c[5]);
            sys::IDAGetNumErrTestFails(mem, &mut c[6]);
            sys::IDAGetNumNonlinSolvConvFails(mem, &mut c[7]);
            sys::IDAGetNumGEvals(mem, &mut c[8]);
            sys::IDAGetLastOrder(mem, &mut order);
            sys::IDAGetLastStep(mem, &mut hlast);
            sys::IDAGetCurrentTime(mem, &mut tcur);
        }
        Stats {
            steps: count(c[0]),
            residual_evals: count(c[1]),
            jacobian_residual_evals: count(c[2]),
            jacobian_evals: count(c[3]),
            linear_setups: count(c[4]),
            nonlinear_iterations: count(c[5]),
            error_test_failures: count(c[6]),
            nonlinear_failures: count(c[7]),
            root_evals: count(c[8]),
            last_order: order,
            last_step: hlast,
            current_time: tcur,
        }
    }

    /// The system.
    pub fn system(&self) -> &S {
        &self.ud.get().system
    }

    /// The system, mutably (e.g. to change a parameter between `solve` calls; call
    /// [`Ida::reinit`] afterwards if the change is discontinuous).
    pub fn system_mut(&mut self) -> &mut S {
        &mut self.ud.get_mut().system
    }

    /// Frees the integrator and returns the system.
    pub fn into_system(self) -> S {
        let Ida { mem, ud, .. } = self;
        drop(mem);
        ud.into_inner().system
    }

    fn n(&self) -> usize {
        self.ud.get().n
    }

    fn mem(&self) -> *mut c_void {
        self.mem.0.as_ptr()
    }

    fn steps(&self) -> i64 {
        let mut nst: c_long = 0;
        // SAFETY: live memory.
        unsafe { sys::IDAGetNumSteps(self.mem(), &mut nst) };
        nst
    }

    fn require_id(&self, what: &str) -> Result<(), SolverError> {
        if self.has_id {
            Ok(())
        } else {
            Err(SolverError::bad_input(format!(
                "{what} needs set_differential to be called first"
            )))
        }
    }

    /// Disables the stop time after it was reached (SUNDIALS 6.4 keeps it, later versions clear
    /// it; we give the later behaviour everywhere) by moving it to the far end of the time axis.
    fn clear_stop_time(&mut self) -> Result<(), SolverError> {
        let mut h = 0.0;
        // SAFETY: live memory.
        unsafe { sys::IDAGetLastStep(self.mem(), &mut h) };
        let far = if h < 0.0 { -f64::MAX } else { f64::MAX };
        // SAFETY: live memory.
        let code = unsafe { sys::IDASetStopTime(self.mem(), far) };
        self.check("IDASetStopTime", code)
    }

    /// Maps a non-zero setup code to an error.
    fn check(&self, function: &'static str, code: c_int) -> Result<(), SolverError> {
        if code == sys::IDA_SUCCESS {
            Ok(())
        } else {
            Err(self.error(function, code, self.t))
        }
    }

    fn error(&self, function: &'static str, code: c_int, t: f64) -> SolverError {
        let mut h = 0.0;
        // SAFETY: live memory.
        unsafe { sys::IDAGetCurrentStep(self.mem(), &mut h) };
        let diag = &self.ud.get().diag;
        let kind = ida_kind(code);
        let cx = FailContext {
            function,
            code,
            t,
            steps: self.steps(),
            step_size: h,
            message: &diag.message,
            failure: diag.failure.as_ref(),
            main_callback: Callback::Residual,
        };
        match kind {
            Kind::Other if diag.message.is_empty() => to_error(
                kind,
                &FailContext {
                    message: crate::flags::ida_flag_name(code),
                    ..cx
                },
            ),
            _ => to_error(kind, &cx),
        }
    }
}

/// Checks sizes and finiteness of initial data (shared by `new` and `reinit`).
fn validate_inputs(n: usize, t0: f64, y0: &[f64], yp0: &[f64]) -> Result<(), SolverError> {
    if n == 0 {
        return Err(SolverError::bad_input("the system has no unknowns"));
    }
    validate_time("t0", t0)?;
    check_len("y0", y0.len(), n)?;
    check_len("yp0", yp0.len(), n)?;
    check_finite("y0", y0)?;
    check_finite("yp0", yp0)
}
