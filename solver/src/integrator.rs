//! [`Solver`]: the safe owner of one SUNDIALS integrator of either [`Family`], and everything IDA
//! and CVODE do alike (option application, the solve call, dense output, statistics, error mapping).
//!
//! Lifecycle: the family's `new` (`Ida::new`, `Cvode::new`) validates its inputs and calls
//! [`Solver::create`] (context, vectors, linear solver, user data, integrator memory, then
//! `configure`: error handler, init, tolerances, linear solver, Jacobian, options, roots) →
//! repeated [`Solver::solve`] (with the family's `reinit` after discontinuities) → `Drop` frees
//! everything, in the order of the fields. One integrator can serve many problems of the same
//! system: the family's `reinit_with` restarts it from new initial values with a new set of
//! options (see [`Solver::accepts`]), reusing every SUNDIALS object, which is what an
//! application that makes many short runs of one model wants (counted per thread by
//! [`integrator_counts`]).

use std::cell::Cell;
use std::fmt;
use std::marker::PhantomData;
use std::os::raw::{c_int, c_long};
use std::ptr::NonNull;

use crate::callback::UserData;
use crate::context::{alloc_error, Context, NVec, NVecView, UserBox};
use crate::error::SolverError;
use crate::family::{Family, Mem, Setter};
use crate::flags::{to_error, FailContext, Kind};
use crate::linsys::{Fill, FixedPoint, LinearSystem};
use crate::options::{Atol, CommonOptions, LinearSolver, Method};
use crate::outcome::{Mode, StepOutcome};
use crate::stats::{count, Stats};
use crate::validate::{check_finite, check_len, solution_check, validate_max_step, validate_time};

/// `IDA_SUCCESS` and `CV_SUCCESS`.
const SUCCESS: c_int = 0;
const _: () = assert!(sundials_sys::IDA_SUCCESS == SUCCESS && sundials_sys::CV_SUCCESS == SUCCESS);

/// Integrator memory of family `F`, freed with `IDAFree` / `CVodeFree`.
struct IntegratorMem<F: Family>(NonNull<std::os::raw::c_void>, PhantomData<F>);

impl<F: Family> Drop for IntegratorMem<F> {
    fn drop(&mut self) {
        let mut p = self.0.as_ptr();
        // SAFETY: created by the family's create, freed exactly once; the linear solver, vectors,
        // user data and context it references are dropped after it (field order of `Solver`).
        unsafe { (F::FFI.free)(&mut p) }
    }
}

/// Sizes the family's `new` reads from the user's system before handing it over.
pub(crate) struct Shape {
    /// Number of unknowns.
    pub n: usize,
    /// Number of root functions.
    pub nroots: usize,
    /// Whether the system provides its Jacobian.
    pub has_jacobian: bool,
    /// The system's Jacobian pattern (for the band and sparse linear solvers).
    pub pattern: Option<Vec<(u32, u32)>>,
}

/// A SUNDIALS integrator of family `F` driving system `F::System`: [`Ida`](crate::Ida) or
/// [`Cvode`](crate::Cvode).
///
/// Holds the system in a stable heap slot that SUNDIALS' callbacks reach through `user_data`.
pub struct Solver<F: Family> {
    // Drop order matters: the integrator memory first (it references everything below), then the
    // user data its callbacks reach, the nonlinear solver (fixed point) or the linear solver and
    // matrix (Newton), the vectors (`extra` holds IDA's y'), and the context last (every other
    // object was created from it).
    mem: IntegratorMem<F>,
    ud: UserBox<UserData<F::System>>,
    fixed_point: Option<FixedPoint>,
    linsys: Option<LinearSystem>,
    view: NVecView,
    y: NVec,
    extra: F::Extra,
    ctx: Context,
    /// Reused buffer for the root information (length `num_roots`).
    root_info: Vec<c_int>,
    /// Time of the current solution in `y` (and `extra`).
    t: f64,
    /// What the integrator was built with that options cannot change afterwards.
    setup: Setup,
}

/// The parts of a family's options fixed when the integrator is created: the method, the
/// nonlinear solver and the linear solver (matrix and solver objects of their own kind).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Setup {
    method: Method,
    /// The Anderson depth of the fixed-point iteration, `None` for Newton.
    fixed_point: Option<i32>,
    /// The Newton iteration's linear solver (`None` with the fixed-point iteration, which has
    /// none).
    linear_solver: Option<LinearSolver>,
}

impl Setup {
    fn of<F: Family>(opts: &F::Options) -> Result<Self, SolverError> {
        let fixed_point = F::fixed_point(opts)?;
        Ok(Setup {
            method: F::method(opts),
            fixed_point,
            linear_solver: fixed_point
                .is_none()
                .then_some(F::common(opts).linear_solver),
        })
    }
}

/// How many integrators this thread has created and how many times it has reused one for a new
/// problem (`reinit_with`), since the thread started: what an application that makes many
/// short runs can check its reuse with (a restart after an event, the family's `reinit`, is
/// neither). Per thread, so that concurrent work elsewhere does not disturb a count.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct IntegratorCounts {
    /// Integrators created ([`Ida::new`](crate::Ida::new), [`Cvode::new`](crate::Cvode::new)).
    pub created: u64,
    /// Integrators restarted on a new problem ([`Ida::reinit_with`](crate::Ida::reinit_with),
    /// [`Cvode::reinit_with`](crate::Cvode::reinit_with)).
    pub reused: u64,
}

thread_local! {
    static COUNTS: Cell<IntegratorCounts> = const { Cell::new(IntegratorCounts { created: 0, reused: 0 }) };
}

/// The integrators created and reused on the calling thread so far ([`IntegratorCounts`]).
pub fn integrator_counts() -> IntegratorCounts {
    COUNTS.with(Cell::get)
}

fn count_integrator(f: impl FnOnce(&mut IntegratorCounts)) {
    COUNTS.with(|c| {
        let mut v = c.get();
        f(&mut v);
        c.set(v);
    });
}

// SAFETY: all SUNDIALS objects are owned exclusively by this value and SUNDIALS keeps no
// thread-local state for them, so moving the whole integrator to another thread is sound when the
// system itself may move. `Solver` is not `Sync` (raw pointers), which `dky(&self)` relies on.
unsafe impl<F: Family> Send for Solver<F> where F::System: Send {}

impl<F: Family> fmt::Debug for Solver<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct(F::NAME)
            .field("n", &self.n())
            .field("t", &self.t)
            .field("extra", &self.extra)
            .finish_non_exhaustive()
    }
}

/// Setter arguments passed by value (a pointer argument needs its own safety argument).
trait ByValue {}
impl ByValue for f64 {}
impl ByValue for c_int {}
impl ByValue for c_long {}

impl<F: Family> Solver<F> {
    /// Validates the options, builds every SUNDIALS object and configures the integrator. The
    /// family's `new` has validated `y0` (and its other initial data) with [`validate_inputs`].
    pub(crate) fn create(
        system: F::System,
        shape: Shape,
        t0: f64,
        y0: &[f64],
        opts: &F::Options,
        extra: impl FnOnce(&Context) -> Result<F::Extra, SolverError>,
    ) -> Result<Self, SolverError> {
        let Shape {
            n,
            nroots,
            has_jacobian,
            pattern,
        } = shape;
        let common = F::common(opts);
        common.validate(n, nroots)?;
        let setup = Setup::of::<F>(opts)?;
        // Locals are created in the reverse of their drop order so that an early return frees
        // them correctly too.
        let ctx = Context::new()?;
        let y = NVec::from_slice(&ctx, y0)?;
        let extra = extra(&ctx)?;
        let view = NVecView::new(&ctx, n)?;
        // The one place the nonlinear and linear solvers are chosen, for both families.
        let (fixed_point, linsys, fill) = match F::fixed_point(opts)? {
            Some(m) => (Some(FixedPoint::new(&ctx, &y, m)?), None, Fill::Dense),
            None => {
                let (ls, fill) = LinearSystem::new(
                    &ctx,
                    &y,
                    common.linear_solver,
                    pattern.as_deref(),
                    has_jacobian,
                    F::ADD_DIAGONAL,
                )?;
                (None, Some(ls), fill)
            }
        };
        let ud = UserBox::new(UserData::new(system, n, nroots, fill));
        // SAFETY: `ctx` is live; creation returns null on allocation failure.
        let mem = NonNull::new(unsafe { F::create(ctx.raw(), opts) })
            .map(|p| IntegratorMem(p, PhantomData))
            .ok_or_else(|| alloc_error(F::CREATE, F::MEM_FAIL))?;
        let mut solver = Solver {
            mem,
            ud,
            fixed_point,
            linsys,
            view,
            y,
            extra,
            ctx,
            root_info: vec![0; nroots],
            t: t0,
            setup,
        };
        solver.configure(t0, opts, has_jacobian, nroots)?;
        count_integrator(|c| c.created += 1);
        Ok(solver)
    }

    fn configure(
        &mut self,
        t0: f64,
        opts: &F::Options,
        has_jacobian: bool,
        nroots: usize,
    ) -> Result<(), SolverError> {
        let opts = F::common(opts);
        let (mem, ud, ffi) = (self.mem(), self.ud.as_c_ptr(), F::FFI);
        // Invariants for every FFI call in `configure`: `mem` is a live integrator memory of
        // family `F`; `ud` points to the UserData<F::System> our callbacks expect and lives as
        // long as `mem`; vectors and the linear solver are live.
        let handler: sundials_sys::IDAErrHandlerFn =
            Some(crate::callback::err_handler::<F::System>);
        // SAFETY: live memory and user data, see the invariants at the top of `configure`.
        let code = unsafe { (ffi.set_err_handler.f)(mem, handler, ud) };
        self.check(ffi.set_err_handler.name, code)?;
        // SAFETY: live memory and user data, see the invariants at the top of `configure`.
        let code = unsafe { F::init(mem, t0, &self.y, &self.extra) };
        self.check(F::INIT, code)?;
        // SAFETY: live memory and user data, see the invariants at the top of `configure`.
        let code = unsafe { (ffi.set_user_data.f)(mem, ud) };
        self.check(ffi.set_user_data.name, code)?;
        self.set_tolerances(&opts)?;
        if let Some(nls) = &self.fixed_point {
            // SAFETY: live memory and solver, see the invariants at the top of `configure`.
            let code = unsafe { (ffi.set_nonlinear_solver.f)(mem, nls.raw()) };
            self.check(ffi.set_nonlinear_solver.name, code)?;
        }
        if let Some(linsys) = &self.linsys {
            let (ls, mat) = (linsys.linear_solver(), linsys.matrix());
            // SAFETY: live memory and user data, see the invariants at the top of `configure`.
            let code = unsafe { (ffi.set_linear_solver.f)(mem, ls, mat) };
            self.check(ffi.set_linear_solver.name, code)?;
        }
        if has_jacobian && self.linsys.is_some() {
            // SAFETY: live memory and user data, see the invariants at the top of `configure`.
            let code = unsafe { F::set_jac_fn(mem) };
            self.check(F::SET_JAC_FN, code)?;
        }
        self.set_limits(&opts, false)?;
        if nroots > 0 {
            let m = c_int::try_from(nroots)
                .map_err(|_| SolverError::bad_input(format!("{nroots} root functions")))?;
            // SAFETY: live memory and user data, see the invariants at the top of `configure`.
            let code = unsafe { F::root_init(mem, m) };
            self.check(F::ROOT_INIT, code)?;
            if let Some(dirs) = opts.root_directions {
                self.set_root_directions(dirs)?;
            }
            // Roots that are zero at t0 are handled by SUNDIALS; its warning about them is noise.
            let quiet = ffi.set_no_inactive_root_warn;
            // SAFETY: live memory and user data, see the invariants at the top of `configure`.
            let code = unsafe { (quiet.f)(mem) };
            self.check(quiet.name, code)?;
        }
        Ok(())
    }

    /// Sets the tolerances of `opts` (validated by the caller).
    fn set_tolerances(&mut self, opts: &CommonOptions<'_>) -> Result<(), SolverError> {
        let (mem, ffi) = (self.mem(), F::FFI);
        match &opts.tol.atol {
            Atol::Scalar(a) => {
                // SAFETY: live memory; the setter only stores the two values.
                let code = unsafe { (ffi.ss_tolerances.f)(mem, opts.tol.rtol, *a) };
                self.check(ffi.ss_tolerances.name, code)
            }
            Atol::Vector(v) => {
                // The SV setter copies the vector, so a temporary is enough.
                let atol = NVec::from_slice(&self.ctx, v)?;
                // SAFETY: live memory and a live vector of length n (validated by the caller).
                let code = unsafe { (ffi.sv_tolerances.f)(mem, opts.tol.rtol, atol.raw()) };
                self.check(ffi.sv_tolerances.name, code)
            }
        }
    }

    /// Applies the step, order and stop-time settings of `opts` (validated by the caller). With
    /// `reset`, a setting that is `None` is set back to SUNDIALS' default (what a new
    /// integrator has), so that a reused integrator runs as a new one would; otherwise it is
    /// left alone.
    fn set_limits(&mut self, opts: &CommonOptions<'_>, reset: bool) -> Result<(), SolverError> {
        let ffi = F::FFI;
        // SUNDIALS' setters take 0 for "the default" (an unbounded step, 500 steps, an estimated
        // first step); the largest order is the one the integrator was created with.
        if let Some(h) = opts.max_step {
            self.set_max_step(h)?;
        } else if reset {
            self.set(ffi.set_max_step, 0.0)?;
        }
        if let Some(m) = opts.max_num_steps.or(reset.then_some(0)) {
            self.set(ffi.set_max_num_steps, m as c_long)?;
        }
        if let Some(q) = opts.max_order.or(reset.then_some(opts.max_order_limit)) {
            self.set(ffi.set_max_ord, q)?;
        }
        if let Some(h) = opts.init_step.or(reset.then_some(0.0)) {
            self.set(ffi.set_init_step, h)?;
        }
        match opts.stop_time {
            Some(ts) => self.set_stop_time(ts)?,
            None if reset => self.clear_stop_time()?,
            None => {}
        }
        Ok(())
    }

    /// Whether [`reinit_with`](crate::Ida::reinit_with) can reuse this integrator for a problem
    /// with options `opts`: the method, the nonlinear solver and the linear solver must be
    /// those it was created with (every other option can change).
    pub fn accepts(&self, opts: &F::Options) -> bool {
        Setup::of::<F>(opts).is_ok_and(|s| s == self.setup)
    }

    /// Starts a new problem at `t0` from `y0` (the family has validated and stored the rest of
    /// its initial data): the family's re-initialisation, then every option of `opts` applied
    /// again, `None` ones back to their defaults, the root directions to `opts`' (or both
    /// ways). The linear solver is set up afresh at the first step (SUNDIALS initialises it
    /// again after a re-initialisation; KLU then analyses the pattern anew), so the run is the
    /// one a new integrator would make.
    pub(crate) fn reinit_with_options(
        &mut self,
        t0: f64,
        y0: &[f64],
        opts: &F::Options,
    ) -> Result<(), SolverError> {
        let common = F::common(opts);
        common.validate(self.n(), self.root_info.len())?;
        if !self.accepts(opts) {
            return Err(SolverError::bad_input(format!(
                "reinit_with: the options ask for {:?} but the integrator was created with {:?} \
                 (create a new one)",
                Setup::of::<F>(opts)?,
                self.setup
            )));
        }
        self.reinit_at(t0, y0)?;
        self.set_tolerances(&common)?;
        self.set_limits(&common, true)?;
        let both = vec![0; self.root_info.len()];
        self.set_root_directions(common.root_directions.unwrap_or(&both))?;
        count_integrator(|c| c.reused += 1);
        Ok(())
    }

    /// Integrates towards `tout`: in [`Mode::Normal`] until `tout` (interpolated), in
    /// [`Mode::OneStep`] for one internal step. Stops early at a root or the stop time.
    pub fn solve(&mut self, tout: f64, mode: Mode) -> Result<StepOutcome, SolverError> {
        validate_time("tout", tout)?;
        self.ud.get_mut().diag.reset();
        let mut tret = self.t;
        let one_step = mode == Mode::OneStep;
        // SAFETY: live memory; `y` and `extra` are our own length-n vectors that receive the
        // solution; callbacks reach the UserData, to which no Rust reference is live during the
        // call.
        let code = unsafe { F::solve(self.mem(), tout, &mut tret, &self.y, &self.extra, one_step) };
        self.t = tret;
        if code < 0 {
            return Err(self.error(F::SOLVE, code, tret));
        }
        solution_check(tret, self.steps(), self.y.as_slice(), F::yp(&self.extra))?;
        if code == SUCCESS {
            Ok(StepOutcome::Reached { t: tret })
        } else if code == F::TSTOP_RETURN {
            self.clear_stop_time()?;
            Ok(StepOutcome::StopTime { t: tret })
        } else if code == F::ROOT_RETURN {
            let get = F::FFI.get_root_info;
            // SAFETY: `root_info` has num_roots entries, as the root-info getter writes.
            let code = unsafe { (get.f)(self.mem(), self.root_info.as_mut_ptr()) };
            self.check(get.name, code)?;
            Ok(StepOutcome::Root {
                t: tret,
                which: self.root_info.clone(),
            })
        } else {
            Err(self.error(F::SOLVE, code, tret))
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
        // rejects both ends. We reject both for both, before the call, with the same round-off
        // allowance SUNDIALS uses.
        let s = self.stats();
        let fuzz = 100.0 * f64::EPSILON * (s.current_time.abs() + s.last_step.abs());
        if (t - s.current_time) * s.last_step.signum() > fuzz {
            return Err(SolverError::bad_input(format!(
                "dky(t = {t}) is past the integrator's current time {}; only interpolation \
                 within the last step is allowed",
                s.current_time
            )));
        }
        let get = F::FFI.get_dky;
        // SAFETY: live memory; the view points at `out` (length n) only during the call.
        let code = self
            .view
            .with_buffer(out, |v| unsafe { (get.f)(self.mem(), t, k, v) });
        if code == SUCCESS {
            Ok(())
        } else if code == F::BAD_T || code == F::BAD_K {
            Err(SolverError::bad_input(format!(
                "dky(t = {t}, k = {k}) outside the last step (current time {}, order {}): {}",
                s.current_time,
                s.last_order,
                self.ud.get().diag.message
            )))
        } else {
            Err(self.error(get.name, code, t))
        }
    }

    /// Writes the error weights of the last step into `out` (length `n`): `1 / (rtol |y_i| +
    /// atol_i)`, the weights of the weighted RMS norm in which the integrator tests its local
    /// error (a norm of 1 is what one step may err by).
    pub fn error_weights(&self, out: &mut [f64]) -> Result<(), SolverError> {
        check_len("error weights output", out.len(), self.n())?;
        let get = F::FFI.get_err_weights;
        // SAFETY: live memory; the view points at `out` (length n) only during the call.
        let code = self
            .view
            .with_buffer(out, |v| unsafe { (get.f)(self.mem(), v) });
        if code == SUCCESS {
            Ok(())
        } else {
            Err(self.error(get.name, code, self.t()))
        }
    }

    /// Sets a time the integrator will not step past; `solve` then returns
    /// [`StepOutcome::StopTime`] there, after which the stop time is cleared.
    pub fn set_stop_time(&mut self, t: f64) -> Result<(), SolverError> {
        validate_time("stop time", t)?;
        self.set(F::FFI.set_stop_time, t)
    }

    /// Sets the direction each root function is watched in (one entry per root function: `-1`
    /// falling only, `+1` rising only, `0` both), from the next solve on. An event loop changes
    /// them as the crossings that matter change.
    pub fn set_root_directions(&mut self, dirs: &[i32]) -> Result<(), SolverError> {
        check_len("root directions", dirs.len(), self.root_info.len())?;
        if dirs.is_empty() {
            return Ok(());
        }
        if let Some(d) = dirs.iter().find(|d| !(-1..=1).contains(*d)) {
            return Err(SolverError::bad_input(format!(
                "root direction {d}: expected -1, 0 or 1"
            )));
        }
        // The setter copies the array; the mutable pointer is an API artefact.
        let mut dirs: Vec<c_int> = dirs.to_vec();
        let set = F::FFI.set_root_direction;
        // SAFETY: live memory with root finding initialised for `root_info.len()` functions
        // (checked non-empty above); `dirs` holds that many entries.
        let code = unsafe { (set.f)(self.mem(), dirs.as_mut_ptr()) };
        self.check(set.name, code)
    }

    /// Sets the largest step size (`> 0`, units of `t`).
    pub fn set_max_step(&mut self, h: f64) -> Result<(), SolverError> {
        validate_max_step(h)?;
        self.set(F::FFI.set_max_step, h)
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
        let (mem, ffi) = (self.mem(), F::FFI);
        let mut c = [0 as c_long; 9];
        let (mut order, mut hlast, mut tcur) = (0, 0.0, 0.0);
        // SAFETY: live memory; every getter writes one value into the given location. Getters only
        // fail on a null memory, which cannot happen here, so their codes are ignored.
        unsafe {
            for (get, v) in ffi.counters.iter().zip(&mut c) {
                get(mem, v);
            }
            (ffi.get_last_order)(mem, &mut order);
            (ffi.get_last_step)(mem, &mut hlast);
            (ffi.get_current_time)(mem, &mut tcur);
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
    pub fn system(&self) -> &F::System {
        &self.ud.get().system
    }

    /// The system, mutably (e.g. to change a parameter between `solve` calls; call the family's
    /// `reinit` afterwards if the change is discontinuous).
    pub fn system_mut(&mut self) -> &mut F::System {
        &mut self.ud.get_mut().system
    }

    /// The current time and solution together with the system, borrowed at once: a caller that
    /// evaluates the system at the current point needs no copy of `y`.
    pub fn state_and_system_mut(&mut self) -> (f64, &[f64], &mut F::System) {
        (self.t, self.y.as_slice(), &mut self.ud.get_mut().system)
    }

    /// Frees the integrator and returns the system.
    pub fn into_system(self) -> F::System {
        let Solver { mem, ud, .. } = self;
        drop(mem);
        ud.into_inner().system
    }

    /// Restarts at `t0` from `y0`, after the family validated its inputs and copied the rest of
    /// its initial data into `extra`. Counters restart from zero.
    pub(crate) fn reinit_at(&mut self, t0: f64, y0: &[f64]) -> Result<(), SolverError> {
        self.y.as_mut_slice().copy_from_slice(y0);
        self.ud.get_mut().diag.reset();
        // SAFETY: live memory; the re-initialisation copies our vectors.
        let code = unsafe { F::reinit(self.mem(), t0, &self.y, &self.extra) };
        self.check(F::REINIT, code)?;
        self.t = t0;
        Ok(())
    }

    /// Number of unknowns.
    pub(crate) fn n(&self) -> usize {
        self.ud.get().n
    }

    pub(crate) fn mem(&self) -> Mem {
        self.mem.0.as_ptr()
    }

    pub(crate) fn context(&self) -> &Context {
        &self.ctx
    }

    /// The solution vector, as SUNDIALS receives it.
    pub(crate) fn y_vec(&self) -> &NVec {
        &self.y
    }

    pub(crate) fn extra(&self) -> &F::Extra {
        &self.extra
    }

    pub(crate) fn extra_mut(&mut self) -> &mut F::Extra {
        &mut self.extra
    }

    /// Forgets what the callbacks observed during the previous FFI call.
    pub(crate) fn reset_diagnostics(&mut self) {
        self.ud.get_mut().diag.reset();
    }

    /// SUNDIALS' last message.
    pub(crate) fn message(&self) -> &str {
        &self.ud.get().diag.message
    }

    fn steps(&self) -> i64 {
        let mut nst: c_long = 0;
        // SAFETY: live memory; the first counter is the step count.
        unsafe { (F::FFI.counters[0])(self.mem(), &mut nst) };
        nst
    }

    /// Calls one of the family's by-value setters and maps its code.
    fn set<A: ByValue>(&self, setter: Setter<A>, value: A) -> Result<(), SolverError> {
        // SAFETY: live memory; a by-value setter only stores its argument.
        let code = unsafe { (setter.f)(self.mem(), value) };
        self.check(setter.name, code)
    }

    /// Disables the stop time after it was reached (SUNDIALS 6.4 keeps it, later versions clear
    /// it; we give the later behaviour everywhere) by moving it to the far end of the time axis.
    fn clear_stop_time(&mut self) -> Result<(), SolverError> {
        let mut h = 0.0;
        // SAFETY: live memory.
        unsafe { (F::FFI.get_last_step)(self.mem(), &mut h) };
        let far = if h < 0.0 { -f64::MAX } else { f64::MAX };
        self.set(F::FFI.set_stop_time, far)
    }

    /// Maps a non-zero setup code to an error.
    pub(crate) fn check(&self, function: &'static str, code: c_int) -> Result<(), SolverError> {
        if code == SUCCESS {
            Ok(())
        } else {
            Err(self.error(function, code, self.t))
        }
    }

    /// The error for a failed call of `function` that returned `code` at time `t`.
    pub(crate) fn error(&self, function: &'static str, code: c_int, t: f64) -> SolverError {
        let mut h = 0.0;
        // SAFETY: live memory.
        unsafe { (F::FFI.get_current_step)(self.mem(), &mut h) };
        let diag = &self.ud.get().diag;
        let kind = F::kind(code);
        let cx = FailContext {
            function,
            code,
            t,
            steps: self.steps(),
            step_size: h,
            message: &diag.message,
            failure: diag.failure.as_ref(),
            main_callback: F::MAIN_CALLBACK,
        };
        match kind {
            Kind::Other if diag.message.is_empty() => to_error(
                kind,
                &FailContext {
                    message: F::flag_name(code),
                    ..cx
                },
            ),
            _ => to_error(kind, &cx),
        }
    }
}

/// Checks the size of the system and the time, then the lengths, then the finiteness of the
/// initial data `(name, values)` (shared by every `new` and `reinit`).
pub(crate) fn validate_inputs(
    n: usize,
    t0: f64,
    initial: &[(&str, &[f64])],
) -> Result<(), SolverError> {
    if n == 0 {
        return Err(SolverError::bad_input("the system has no unknowns"));
    }
    validate_time("t0", t0)?;
    for (what, v) in initial {
        check_len(what, v.len(), n)?;
    }
    initial
        .iter()
        .try_for_each(|(what, v)| check_finite(what, v))
}
