//! Integrator options, their defaults (with the reasons), and their validation.
//!
//! Options are validated in Rust before anything reaches C, so a bad value gives a
//! [`SolverError::BadInput`] naming the field rather than a bare SUNDIALS `ILL_INPUT` code.

use crate::error::SolverError;
use crate::validate::{validate_max_step, validate_time};

/// Absolute tolerance: one value for every component, or one per component (length `n`).
#[derive(Debug, Clone, PartialEq)]
pub enum Atol {
    /// The same absolute tolerance for all components.
    Scalar(f64),
    /// One absolute tolerance per component; length must equal the system size.
    Vector(Vec<f64>),
}

/// Local error tolerances: the weighted RMS of the local error is kept below one with weights
/// `1 / (rtol |y_i| + atol_i)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance (dimensionless), `>= 0`.
    pub rtol: f64,
    /// Absolute tolerance, in the units of each component, `> 0`.
    pub atol: Atol,
}

impl Default for Tolerances {
    /// `rtol = 1e-6`, `atol = 1e-8`: about six significant digits, which is what engineering
    /// results need, and an absolute floor two decades below that for quantities of order one
    /// (the engine works in SI units, where most states are within a few decades of one). Values
    /// that live far from one should get a per-component [`Atol::Vector`].
    fn default() -> Self {
        Tolerances {
            rtol: 1e-6,
            atol: Atol::Scalar(1e-8),
        }
    }
}

impl Tolerances {
    /// Checks signs, finiteness and (for a vector) the length `n`.
    pub(crate) fn validate(&self, n: usize) -> Result<(), SolverError> {
        if !(self.rtol.is_finite() && self.rtol >= 0.0) {
            return Err(SolverError::bad_input(format!(
                "rtol must be finite and >= 0, got {}",
                self.rtol
            )));
        }
        match &self.atol {
            Atol::Scalar(a) => check_atol(*a, None),
            Atol::Vector(v) => {
                if v.len() != n {
                    return Err(SolverError::bad_input(format!(
                        "atol vector has length {} but the system has {n} unknowns",
                        v.len()
                    )));
                }
                v.iter()
                    .enumerate()
                    .try_for_each(|(i, a)| check_atol(*a, Some(i)))
            }
        }
    }
}

fn check_atol(a: f64, index: Option<usize>) -> Result<(), SolverError> {
    if a.is_finite() && a > 0.0 {
        return Ok(());
    }
    let at = index.map(|i| format!("[{i}]")).unwrap_or_default();
    Err(SolverError::bad_input(format!(
        "atol{at} must be finite and > 0, got {a}"
    )))
}

/// The direct linear solver inside the Newton iteration.
///
/// Band and sparse need the system's Jacobian pattern
/// ([`DaeSystem::jacobian_pattern`](crate::DaeSystem::jacobian_pattern)) and fill their matrices
/// from its values ([`DaeSystem::jacobian_values`](crate::DaeSystem::jacobian_values)); a pattern
/// that is out of range, out of order or repeats an entry is refused when the integrator is
/// created.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum LinearSolver {
    /// Dense LU (`SUNLinSol_Dense`): cheapest for small systems (a few dozen unknowns), where
    /// the O(n³) factorisation is a few microseconds and sparse bookkeeping would dominate.
    #[default]
    Dense,
    /// Band LU (`SUNLinSol_Band` on a `SUNBandMatrix`) with the upper and lower bandwidths of the
    /// pattern: O(n·b²) per factorisation for a bandwidth b, for chains and ladders.
    Band,
    /// Sparse LU with SuiteSparse's KLU (`SUNLinSol_KLU` on a compressed-sparse-column
    /// `SUNSparseMatrix` with the pattern's structure): for large systems whose non-zeros are
    /// not in a narrow band. The symbolic analysis is done once per (re)initialisation.
    Sparse,
}

/// The nonlinear solver of each CVODE step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NonlinearSolver {
    /// Newton's method with the direct linear solver (CVODE's default): needed for stiff
    /// problems, and robust when an Adams run meets a moderately stiff phase.
    #[default]
    Newton,
    /// Fixed-point (functional) iteration (`SUNNonlinSol_FixedPoint`) with Anderson acceleration
    /// over the last `acceleration` iterates (0: plain fixed point): no Jacobian and no linear
    /// solve, the right choice for non-stiff Adams runs such as a ball flight. It converges only
    /// while the step times the Jacobian's norm stays below one, so on a stiff problem it takes
    /// tiny steps. The linear solver option is ignored.
    FixedPoint {
        /// Anderson acceleration depth, `<= 64`.
        acceleration: u32,
    },
}

/// The linear multistep family used by CVODE.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Backward differentiation formulas, orders 1-5: for stiff problems (the default, since
    /// models from physical components are usually stiff).
    #[default]
    Bdf,
    /// Adams-Moulton, orders 1-12: for non-stiff problems with smooth solutions.
    Adams,
}

/// Options of [`crate::Ida`]. `None` means "SUNDIALS' default".
///
/// `IdaOptions::default()` is `rtol = 1e-6`, `atol = 1e-8` (see [`Tolerances::default`] for why),
/// the dense linear solver (direct LU beats anything iterative at Fairway's sizes; band and
/// sparse are opt-in, see [`LinearSolver`]), and SUNDIALS' own defaults for everything else, which are tuned on a wide
/// range of problems and are what its published examples use.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct IdaOptions {
    /// Error tolerances (default: see [`Tolerances::default`]).
    pub tol: Tolerances,
    /// Largest step size allowed (in units of `t`), `> 0`; SUNDIALS' default is unbounded.
    pub max_step: Option<f64>,
    /// Most internal steps per `solve` call, `> 0`; SUNDIALS' default is 500.
    pub max_num_steps: Option<i64>,
    /// Maximum BDF order, 1-5; SUNDIALS' default is 5.
    pub max_order: Option<i32>,
    /// First step size to try, non-zero; by default SUNDIALS estimates it.
    pub init_step: Option<f64>,
    /// Time the integrator must not step past (see [`crate::Ida::set_stop_time`]).
    pub stop_time: Option<f64>,
    /// One entry per root function: `+1` report rising crossings only, `-1` falling only, `0` both
    /// (the default when `None`).
    pub root_directions: Option<Vec<i32>>,
    /// The linear solver (default dense).
    pub linear_solver: LinearSolver,
}

/// Options of [`crate::Cvode`]; the fields mean the same as in [`IdaOptions`].
///
/// `CvodeOptions::default()` is BDF with the same tolerances and reasons as
/// [`IdaOptions::default`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CvodeOptions {
    /// BDF (stiff, default) or Adams (non-stiff).
    pub method: Method,
    /// Error tolerances.
    pub tol: Tolerances,
    /// Largest step size allowed, `> 0`.
    pub max_step: Option<f64>,
    /// Most internal steps per `solve` call, `> 0` (SUNDIALS' default 500).
    pub max_num_steps: Option<i64>,
    /// Maximum order: 1-5 for BDF, 1-12 for Adams.
    pub max_order: Option<i32>,
    /// First step size to try, non-zero.
    pub init_step: Option<f64>,
    /// Time the integrator must not step past.
    pub stop_time: Option<f64>,
    /// Root directions, as in [`IdaOptions::root_directions`].
    pub root_directions: Option<Vec<i32>>,
    /// The linear solver of the Newton iteration (default dense).
    pub linear_solver: LinearSolver,
    /// Newton (default) or fixed-point iteration.
    pub nonlinear_solver: NonlinearSolver,
}

impl CvodeOptions {
    /// CVODE options with `method` and every setting of `ida` (all its fields are shared), so
    /// that a caller driving either integrator builds its settings once, in one place.
    pub fn from_ida(method: Method, ida: IdaOptions) -> Self {
        // Destructured in full so that a field added to both is not forgotten here.
        let IdaOptions {
            tol,
            max_step,
            max_num_steps,
            max_order,
            init_step,
            stop_time,
            root_directions,
            linear_solver,
        } = ida;
        CvodeOptions {
            method,
            tol,
            max_step,
            max_num_steps,
            max_order,
            init_step,
            stop_time,
            root_directions,
            linear_solver,
            nonlinear_solver: NonlinearSolver::Newton,
        }
    }

    /// Anderson depth of the fixed-point iteration, if it is selected (checked: at most 64,
    /// far more than the few iterates acceleration uses in practice).
    pub(crate) fn fixed_point(&self) -> Result<Option<i32>, SolverError> {
        match self.nonlinear_solver {
            NonlinearSolver::Newton => Ok(None),
            NonlinearSolver::FixedPoint { acceleration } if acceleration <= 64 => {
                Ok(Some(acceleration as i32))
            }
            NonlinearSolver::FixedPoint { acceleration } => Err(SolverError::bad_input(format!(
                "fixed-point acceleration depth must be at most 64, got {acceleration}"
            ))),
        }
    }
}

/// The fields [`IdaOptions`] and [`CvodeOptions`] share, borrowed for validation and for their
/// application, which `Solver` does once for both families.
/// (`pub` only because the sealed `family::sealed::Api` names it; the module is private.)
pub struct CommonOptions<'a> {
    pub tol: &'a Tolerances,
    pub max_step: Option<f64>,
    pub max_num_steps: Option<i64>,
    pub max_order: Option<i32>,
    pub max_order_limit: i32,
    pub init_step: Option<f64>,
    pub stop_time: Option<f64>,
    pub root_directions: Option<&'a [i32]>,
    pub linear_solver: LinearSolver,
}

impl CommonOptions<'_> {
    /// Validates all fields for a system with `n` unknowns and `nroots` root functions.
    pub(crate) fn validate(&self, n: usize, nroots: usize) -> Result<(), SolverError> {
        self.tol.validate(n)?;
        if let Some(h) = self.max_step {
            validate_max_step(h)?;
        }
        if let Some(m) = self.max_num_steps {
            if m <= 0 {
                return Err(SolverError::bad_input(format!(
                    "max_num_steps must be > 0, got {m}"
                )));
            }
        }
        if let Some(q) = self.max_order {
            if !(1..=self.max_order_limit).contains(&q) {
                return Err(SolverError::bad_input(format!(
                    "max_order must be in 1..={}, got {q}",
                    self.max_order_limit
                )));
            }
        }
        if let Some(h) = self.init_step {
            if !(h.is_finite() && h != 0.0) {
                return Err(SolverError::bad_input(format!(
                    "init_step must be finite and non-zero, got {h}"
                )));
            }
        }
        if let Some(ts) = self.stop_time {
            validate_time("stop_time", ts)?;
        }
        if let Some(dirs) = self.root_directions {
            validate_root_directions(dirs, nroots)?;
        }
        Ok(())
    }
}

fn validate_root_directions(dirs: &[i32], nroots: usize) -> Result<(), SolverError> {
    if dirs.len() != nroots {
        return Err(SolverError::bad_input(format!(
            "root_directions has {} entries but the system has {nroots} root functions",
            dirs.len()
        )));
    }
    match dirs.iter().position(|d| !(-1..=1).contains(d)) {
        Some(i) => Err(SolverError::bad_input(format!(
            "root_directions[{i}] = {} must be -1, 0 or +1",
            dirs[i]
        ))),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn common(tol: &Tolerances) -> CommonOptions<'_> {
        CommonOptions {
            tol,
            max_step: None,
            max_num_steps: None,
            max_order: None,
            max_order_limit: 5,
            init_step: None,
            stop_time: None,
            root_directions: None,
            linear_solver: LinearSolver::Dense,
        }
    }

    #[test]
    fn defaults_are_valid() {
        let o = IdaOptions::default();
        assert_eq!(o.tol.rtol, 1e-6);
        assert_eq!(o.tol.atol, Atol::Scalar(1e-8));
        assert!(common(&o.tol).validate(3, 0).is_ok());
    }

    #[test]
    fn rejects_bad_tolerances_and_lengths() {
        let t = Tolerances {
            rtol: -1.0,
            atol: Atol::Scalar(1e-8),
        };
        assert!(matches!(
            common(&t).validate(1, 0),
            Err(SolverError::BadInput { .. })
        ));
        let t = Tolerances {
            rtol: 1e-6,
            atol: Atol::Vector(vec![1e-8, 0.0]),
        };
        let err = common(&t).validate(2, 0).unwrap_err();
        assert!(err.to_string().contains("atol[1]"), "{err}");
        let t = Tolerances {
            rtol: 1e-6,
            atol: Atol::Vector(vec![1e-8]),
        };
        assert!(common(&t).validate(2, 0).is_err());
    }

    #[test]
    fn rejects_bad_order_and_directions() {
        let tol = Tolerances::default();
        let mut c = common(&tol);
        c.max_order = Some(6);
        assert!(c.validate(1, 0).is_err());
        c.max_order = Some(5);
        c.root_directions = Some(&[1, 2]);
        let err = c.validate(1, 2).unwrap_err();
        assert!(err.to_string().contains("root_directions[1]"), "{err}");
        c.root_directions = Some(&[1]);
        assert!(c.validate(1, 2).is_err());
    }
}
