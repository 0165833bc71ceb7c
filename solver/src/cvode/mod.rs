//! [`Cvode`]: the safe owner of one SUNDIALS CVODE integrator for an [`OdeSystem`].
//!
//! Lifecycle: [`Cvode::new`] (CVodeCreate with BDF or Adams, CVodeInit, tolerances, dense linear
//! solver for the Newton iteration, options, roots) → repeated [`Cvode::solve`] (with
//! [`Cvode::reinit`] after discontinuities) → `Drop` frees everything. It mirrors [`crate::Ida`].

mod callbacks;

use std::os::raw::{c_int, c_long, c_void};
use std::ptr::NonNull;

use sundials_sys as sys;

use crate::callback::UserData;
use crate::context::{alloc_error, Context, DenseSolver, NVec, NVecView, UserBox};
use crate::error::{Callback, SolverError};
use crate::flags::{cvode_kind, to_error, FailContext, Kind};
use crate::options::{Atol, CommonOptions, CvodeOptions, LinearSolver, Method};
use crate::outcome::{Mode, StepOutcome};
use crate::stats::{count, Stats};
use crate::system::OdeSystem;
use crate::validate::{check_finite, check_len, solution_check, validate_max_step, validate_time};

/// Highest order CVODE supports for each method.
fn max_order_limit(method: Method) -> i32 {
    match method {
        Method::Bdf => 5,
        Method::Adams => 12,
    }
}

/// CVODE integrator memory, freed with `CVodeFree`.
#[derive(Debug)]
struct CvodeMem(NonNull<c_void>);

impl Drop for CvodeMem {
    fn drop(&mut self) {
        let mut p = self.0.as_ptr();
        // SAFETY: created by CVodeCreate, freed exactly once; the linear solver, vectors, user data
        // and context it references are dropped after it (field order of `Cvode`).
        unsafe { sys::CVodeFree(&mut p) }
    }
}

/// A SUNDIALS CVODE integrator (variable-order BDF or Adams for `y' = f(t, y)`) driving system `S`.
///
/// Holds the system in a stable heap slot that CVODE's callbacks reach through `user_data`.
#[derive(Debug)]
pub struct Cvode<S: OdeSystem> {
    // Drop order matters: integrator memory first, context last.
    mem: CvodeMem,
    ud: UserBox<UserData<S>>,
    linsys: DenseSolver,
    view: NVecView,
    y: NVec,
    _ctx: Context,
    /// Reused buffer for CVodeGetRootInfo (length `num_roots`).
    root_info: Vec<c_int>,
    /// Time of the current solution in `y`.
    t: f64,
}

// SAFETY: all SUNDIALS objects are owned exclusively by this value and SUNDIALS keeps no
// thread-local state for them, so moving the whole integrator to another thread is sound when the
// system itself may move. `Cvode` is not `Sync` (raw pointers), which `dky(&self)` relies on.
unsafe impl<S: OdeSystem + Send> Send for Cvode<S> {}

impl<S: OdeSystem> Cvode<S> {
    /// Creates an integrator for `system` starting at `t0` from `y0` (length `n`).
    ///
    /// Both methods use a Newton iteration with the dense linear solver (CVODE's default
    /// nonlinear solver), which also copes with moderately stiff phases of an Adams run.
    pub fn new(system: S, t0: f64, y0: &[f64], opts: &CvodeOptions) -> Result<Self, SolverError> {
        let n = system.len();
        let nroots = system.num_roots();
        validate_inputs(n, t0, y0)?;
        CommonOptions {
            tol: &opts.tol,
            max_step: opts.max_step,
            max_num_steps: opts.max_num_steps,
            max_order: opts.max_order,
            max_order_limit: max_order_limit(opts.method),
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
        let view = NVecView::new(&ctx, n)?;
        let linsys = match opts.linear_solver {
            LinearSolver::Dense => DenseSolver::new(&ctx, &y)?,
        };
        let ud = UserBox::new(UserData::new(system, n, nroots));
        let lmm = match opts.method {
            Method::Bdf => sys::CV_BDF,
            Method::Adams => sys::CV_ADAMS,
        };
        // SAFETY: `ctx` is live; CVodeCreate returns null on allocation failure.
        let mem = NonNull::new(unsafe { sys::CVodeCreate(lmm, ctx.raw()) })
            .map(CvodeMem)
            .ok_or_else(|| alloc_error("CVodeCreate", sys::CV_MEM_FAIL))?;

        let mut cvode = Cvode {
            mem,
            ud,
            linsys,
            view,
            y,
            _ctx: ctx,
            root_info: vec![0; nroots],
            t: t0,
        };
        cvode.configure(t0, opts, has_jacobian, nroots)?;
        Ok(cvode)
    }

    fn configure(
        &mut self,
        t0: f64,
        opts: &CvodeOptions,
        has_jacobian: bool,
        nroots: usize,
    ) -> Result<(), SolverError> {
        let mem = self.mem();
        let ud = self.ud.as_c_ptr();
        // Invariants for every FFI call in `configure`: `mem` is a live CVODE memory; `ud` points to the UserData<S> our
        // callbacks expect and lives as long as `mem`; vectors and the linear solver are live.
        // SAFETY: live memory and user data, see the invariants at the top of `configure`.
        let code =
            unsafe { sys::CVodeSetErrHandlerFn(mem, Some(crate::callback::err_handler::<S>), ud) };
        self.check("CVodeSetErrHandlerFn", code)?;
        // SAFETY: live memory and user data, see the invariants at the top of `configure`.
        let code = unsafe { sys::CVodeInit(mem, Some(callbacks::rhs::<S>), t0, self.y.raw()) };
        self.check("CVodeInit", code)?;
        // SAFETY: live memory and user data, see the invariants at the top of `configure`.
        let code = unsafe { sys::CVodeSetUserData(mem, ud) };
        self.check("CVodeSetUserData", code)?;
        let code = match &opts.tol.atol {
            // SAFETY: live memory and user data, see the invariants at the top of `configure`.
            Atol::Scalar(a) => unsafe { sys::CVodeSStolerances(mem, opts.tol.rtol, *a) },
            Atol::Vector(v) => {
                // CVodeSVtolerances copies the vector, so a temporary is enough.
                let atol = NVec::from_slice(&self._ctx, v)?;
                // SAFETY: live memory and user data, see the invariants at the top of `configure`.
                unsafe { sys::CVodeSVtolerances(mem, opts.tol.rtol, atol.raw()) }
            }
        };
        self.check("CVodeSStolerances", code)?;
        // SAFETY: live memory and user data, see the invariants at the top of `configure`.
        let code = unsafe {
            sys::CVodeSetLinearSolver(mem, self.linsys.linear_solver(), self.linsys.matrix())
        };
        self.check("CVodeSetLinearSolver", code)?;
        if has_jacobian {
            // SAFETY: live memory and user data, see the invariants at the top of `configure`.
            let code = unsafe { sys::CVodeSetJacFn(mem, Some(callbacks::jacobian::<S>)) };
            self.check("CVodeSetJacFn", code)?;
        }
        if let Some(h) = opts.max_step {
            self.set_max_step(h)?;
        }
        if let Some(m) = opts.max_num_steps {
            // SAFETY: live memory and user data, see the invariants at the top of `configure`.
            let code = unsafe { sys::CVodeSetMaxNumSteps(mem, m as c_long) };
            self.check("CVodeSetMaxNumSteps", code)?;
        }
        if let Some(q) = opts.max_order {
            // SAFETY: live memory and user data, see the invariants at the top of `configure`.
            let code = unsafe { sys::CVodeSetMaxOrd(mem, q) };
            self.check("CVodeSetMaxOrd", code)?;
        }
        if let Some(h) = opts.init_step {
            // SAFETY: live memory and user data, see the invariants at the top of `configure`.
            let code = unsafe { sys::CVodeSetInitStep(mem, h) };
            self.check("CVodeSetInitStep", code)?;
        }
        if let Some(ts) = opts.stop_time {
            self.set_stop_time(ts)?;
        }
        if nroots > 0 {
            let m = c_int::try_from(nroots)
                .map_err(|_| SolverError::bad_input(format!("{nroots} root functions")))?;
            // SAFETY: live memory and user data, see the invariants at the top of `configure`.
            let code = unsafe { sys::CVodeRootInit(mem, m, Some(callbacks::roots::<S>)) };
            self.check("CVodeRootInit", code)?;
            if let Some(dirs) = &opts.root_directions {
                // CVodeSetRootDirection copies the array; the mutable pointer is an API artefact.
                let mut dirs: Vec<c_int> = dirs.clone();
                // SAFETY: live memory and user data, see the invariants at the top of `configure`.
                let code = unsafe { sys::CVodeSetRootDirection(mem, dirs.as_mut_ptr()) };
                self.check("CVodeSetRootDirection", code)?;
            }
            // Roots that are zero at t0 are handled by CVODE; its warning about them is noise.
            // SAFETY: live memory and user data, see the invariants at the top of `configure`.
            let code = unsafe { sys::CVodeSetNoInactiveRootWarn(mem) };
            self.check("CVodeSetNoInactiveRootWarn", code)?;
        }
        Ok(())
    }

    /// Integrates towards `tout`: in [`Mode::Normal`] until `tout` (interpolated), in
    /// [`Mode::OneStep`] for one internal step. Stops early at a root or the stop time.
    pub fn solve(&mut self, tout: f64, mode: Mode) -> Result<StepOutcome, SolverError> {
        validate_time("tout", tout)?;
        let itask = match mode {
            Mode::Normal => sys::CV_NORMAL,
            Mode::OneStep => sys::CV_ONE_STEP,
        };
        self.ud.get_mut().diag.reset();
        let mut tret = self.t;
        // SAFETY: live memory; `y` is our own length-n vector that receives the solution;
        // callbacks reach the UserData, to which no Rust reference is live during the call.
        let code = unsafe { sys::CVode(self.mem(), tout, self.y.raw(), &mut tret, itask) };
        self.t = tret;
        if code < 0 {
            return Err(self.error("CVode", code, tret));
        }
        solution_check(tret, self.steps(), self.y.as_slice(), &[])?;
        match code {
            sys::CV_SUCCESS => Ok(StepOutcome::Reached { t: tret }),
            sys::CV_TSTOP_RETURN => {
                self.clear_stop_time()?;
                Ok(StepOutcome::StopTime { t: tret })
            }
            sys::CV_ROOT_RETURN => {
                // SAFETY: `root_info` has num_roots entries, as CVodeGetRootInfo writes.
                let code =
                    unsafe { sys::CVodeGetRootInfo(self.mem(), self.root_info.as_mut_ptr()) };
                self.check("CVodeGetRootInfo", code)?;
                Ok(StepOutcome::Root {
                    t: tret,
                    which: self.root_info.clone(),
                })
            }
            other => Err(self.error("CVode", other, tret)),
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
        // SAFETY: live memory; the view points at `out` (length n) only during the call.
        let code = self
            .view
            .with_buffer(out, |v| unsafe { sys::CVodeGetDky(self.mem(), t, k, v) });
        match code {
            sys::CV_SUCCESS => Ok(()),
            sys::CV_BAD_T | sys::CV_BAD_K => Err(SolverError::bad_input(format!(
                "dky(t = {t}, k = {k}) outside the last step (current time {}, order {}): {}",
                self.stats().current_time,
                self.stats().last_order,
                self.ud.get().diag.message
            ))),
            _ => Err(self.error("CVodeGetDky", code, t)),
        }
    }

    /// Restarts the integration at `t0` from `y0` (e.g. after an event changed the state),
    /// keeping options, root functions and the stop time. Counters in [`Stats`] restart from zero.
    pub fn reinit(&mut self, t0: f64, y0: &[f64]) -> Result<(), SolverError> {
        validate_inputs(self.n(), t0, y0)?;
        self.y.as_mut_slice().copy_from_slice(y0);
        self.ud.get_mut().diag.reset();
        // SAFETY: live memory; CVodeReInit copies our vector.
        let code = unsafe { sys::CVodeReInit(self.mem(), t0, self.y.raw()) };
        self.check("CVodeReInit", code)?;
        self.t = t0;
        Ok(())
    }

    /// Sets a time the integrator will not step past; `solve` then returns
    /// [`StepOutcome::StopTime`] there, after which the stop time is cleared.
    pub fn set_stop_time(&mut self, t: f64) -> Result<(), SolverError> {
        validate_time("stop time", t)?;
        // SAFETY: live memory.
        let code = unsafe { sys::CVodeSetStopTime(self.mem(), t) };
        self.check("CVodeSetStopTime", code)
    }

    /// Sets the largest step size (`> 0`, units of `t`).
    pub fn set_max_step(&mut self, h: f64) -> Result<(), SolverError> {
        validate_max_step(h)?;
        // SAFETY: live memory.
        let code = unsafe { sys::CVodeSetMaxStep(self.mem(), h) };
        self.check("CVodeSetMaxStep", code)
    }

    /// Time of the current solution.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// The current solution `y(t)` (length `n`).
    pub fn y(&self) -> &[f64] {
        self.y.as_slice()
    }

    /// Work counters since the last (re)initialisation.
    pub fn stats(&self) -> Stats {
        let mem = self.mem();
        let mut c = [0 as c_long; 9];
        let (mut order, mut hlast, mut tcur) = (0, 0.0, 0.0);
        // SAFETY: live memory; every getter writes one value into the given location. Getters only
        // fail on a null memory, which cannot happen here, so their codes are ignored.
        unsafe {
            sys::CVodeGetNumSteps(mem, &mut c[0]);
            sys::CVodeGetNumRhsEvals(mem, &mut c[1]);
            sys::CVodeGetNumLinRhsEvals(mem, &mut c[2]);
            sys::CVodeGetNumJacEvals(mem, &mut c[3]);
            sys::CVodeGetNumLinSolvSetups(mem, &mut c[4]);
            sys::CVodeGetNumNonlinSolvIters(mem, &mut c[5]);
            sys::CVodeGetNumErrTestFails(mem, &mut c[6]);
            sys::CVodeGetNumNonlinSolvConvFails(mem, &mut c[7]);
            sys::CVodeGetNumGEvals(mem, &mut c[8]);
            sys::CVodeGetLastOrder(mem, &mut order);
            sys::CVodeGetLastStep(mem, &mut hlast);
            sys::CVodeGetCurrentTime(mem, &mut tcur);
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
    /// [`Cvode::reinit`] afterwards if the change is discontinuous).
    pub fn system_mut(&mut self) -> &mut S {
        &mut self.ud.get_mut().system
    }

    /// Frees the integrator and returns the system.
    pub fn into_system(self) -> S {
        let Cvode { mem, ud, .. } = self;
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
        unsafe { sys::CVodeGetNumSteps(self.mem(), &mut nst) };
        nst
    }

    /// Disables the stop time after it was reached (SUNDIALS 6.4 keeps it, later versions clear
    /// it; we give the later behaviour everywhere) by moving it to the far end of the time axis.
    fn clear_stop_time(&mut self) -> Result<(), SolverError> {
        let mut h = 0.0;
        // SAFETY: live memory.
        unsafe { sys::CVodeGetLastStep(self.mem(), &mut h) };
        let far = if h < 0.0 { -f64::MAX } else { f64::MAX };
        // SAFETY: live memory.
        let code = unsafe { sys::CVodeSetStopTime(self.mem(), far) };
        self.check("CVodeSetStopTime", code)
    }

    /// Maps a non-zero setup code to an error.
    fn check(&self, function: &'static str, code: c_int) -> Result<(), SolverError> {
        if code == sys::CV_SUCCESS {
            Ok(())
        } else {
            Err(self.error(function, code, self.t))
        }
    }

    fn error(&self, function: &'static str, code: c_int, t: f64) -> SolverError {
        let mut h = 0.0;
        // SAFETY: live memory.
        unsafe { sys::CVodeGetCurrentStep(self.mem(), &mut h) };
        let diag = &self.ud.get().diag;
        let kind = cvode_kind(code);
        let cx = FailContext {
            function,
            code,
            t,
            steps: self.steps(),
            step_size: h,
            message: &diag.message,
            failure: diag.failure.as_ref(),
            main_callback: Callback::Rhs,
        };
        match kind {
            Kind::Other if diag.message.is_empty() => to_error(
                kind,
                &FailContext {
                    message: crate::flags::cvode_flag_name(code),
                    ..cx
                },
            ),
            _ => to_error(kind, &cx),
        }
    }
}

/// Checks sizes and finiteness of initial data (shared by `new` and `reinit`).
fn validate_inputs(n: usize, t0: f64, y0: &[f64]) -> Result<(), SolverError> {
    if n == 0 {
        return Err(SolverError::bad_input("the system has no unknowns"));
    }
    validate_time("t0", t0)?;
    check_len("y0", y0.len(), n)?;
    check_finite("y0", y0)
}
