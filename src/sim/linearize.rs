//! Linear analysis: the state matrix of the reduced DAE at a consistent point, and its modes
//! (natural frequencies, damping ratios, dominant states), for `fairway modes`.
//!
//! # What is computed
//!
//! The integrator sees `F(t, y, y', p) = 0` with `y = (y_d, y_a)`: the first `n_d =
//! n_states` slots are states (their derivatives appear), the others algebraic unknowns (their
//! derivatives do not: `∂F/∂y'_a = 0`, checked). A small perturbation `(δy_d, δy_a, δy'_d)` of a
//! solution satisfies, to first order,
//!
//! ```text
//!     F_d δy_d + F_a δy_a + E δy'_d = 0,     F_d = ∂F/∂y_d, F_a = ∂F/∂y_a, E = ∂F/∂y'_d,
//! ```
//!
//! `n` equations (`n = n_d + n_a`). The system is index 1 at the point exactly when the
//! `n × n` matrix `M = [E  F_a]` is non-singular; then
//!
//! ```text
//!     [δy'_d; δy_a] = -M⁻¹ F_d δy_d,     δy'_d = A δy_d,     A = -(M⁻¹ F_d)[0..n_d, :].
//! ```
//!
//! When the equations split into `n_d` differential rows (`E_d` invertible, `F_a` rows `F_da`)
//! and `n_a` algebraic rows with `E = [E_d; 0]`, block elimination of `M` gives the familiar
//! Schur-complement form `A = -E_d⁻¹ (F_dd - F_da F_aa⁻¹ F_ad)`; `M` needs no such split (the
//! reduced system orders its residuals by BLT block, not by kind), so the code solves with `M`.
//!
//! Every matrix comes from the engine's exact Jacobian `J(cj) = ∂F/∂y + cj ∂F/∂y'`
//! ([`CompiledDae::jacobian_dense`](crate::eval::CompiledDae::jacobian_dense)): `∂F/∂y = J(0)`,
//! `∂F/∂y' = J(1) - J(0)` (exact, since `J` is affine in `cj`).
//!
//! **The point.** The states are given (the start values, or the states after a simulation to
//! `T`); `y'_d` and `y_a` are solved from `F = 0` by Newton's method with the same matrix `M`,
//! which is what IDA's consistent initialisation (`IDACalcIC`, `IDA_YA_YDP_INIT`) does from the
//! start values. Held event modes are set from their conditions at the point.
//!
//! **The modes.** The eigenvalues `λ` of `A` ([`faer`]'s dense real eigendecomposition): a
//! complex pair is one mode, natural frequency `|λ|/2π` Hz and damping ratio `-Re λ/|λ|`; a real
//! eigenvalue is a mode of frequency `|λ|/2π` and damping ratio ±1; an eigenvalue that is zero
//! to round-off (`|λ| ≤ ZERO_EIGENVALUE · ‖A‖`) is a rigid-body (neutral) mode with no damping
//! ratio. Sorted: zero modes first, then by natural frequency.

use faer::Mat;
use thiserror::Error;

use super::dense_lu::Dense;
use super::error::SimError;
use super::fault;
use super::model::CompiledModel;
use super::options::{OutputTimes, SimOptions, VarSelection};
use super::record::Discard;
use super::run::simulate_into;
use crate::eval::Point;

/// An eigenvalue with `|λ| ≤ ZERO_EIGENVALUE · max(‖A‖_∞, 1 s⁻¹)` is a zero (rigid-body) mode:
/// the QR algorithm's eigenvalues carry an absolute error of a few `ε ‖A‖`, so a true zero comes
/// out near `1e-16 ‖A‖`; 1e-9 leaves seven decades of margin above that and below any mode a
/// model resolves (a 1e-9 ‖A‖ mode has a period 1e9 times the fastest one).
pub const ZERO_EIGENVALUE: f64 = 1e-9;

/// A state belongs to a mode's dominant states when its eigenvector component is at least this
/// fraction of the largest one (a tenth: the states that visibly move in the mode).
pub const DOMINANT_FRACTION: f64 = 0.1;

/// At most this many dominant states are listed per mode.
pub const MAX_DOMINANT: usize = 6;

/// Newton iterations allowed for the consistent point (a model linear in `y'_d`, `y_a` needs
/// one; IDA's `IDACalcIC` allows 10 per Jacobian and 4 Jacobians).
const MAX_NEWTON: usize = 50;

/// Why a linearization failed.
#[derive(Debug, Error)]
pub enum LinearizeError {
    /// The simulation to the linearization time failed (`--at T`).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// `[∂F/∂y'_d  ∂F/∂y_a]` is singular: the system is not index 1 at the point.
    #[error("model `{model}` at t = {t} s: the Jacobian [dF/dy'(states) dF/dy(algebraic)] is singular (column {column}, `{name}`): the DAE is not index 1 at this point")]
    Singular {
        /// Model name.
        model: String,
        /// Time, s.
        t: f64,
        /// The column with no usable pivot (states' derivatives first, then algebraic unknowns).
        column: usize,
        /// Its slot name.
        name: String,
    },
    /// An algebraic unknown's derivative appears in a residual.
    #[error("model `{model}`: the derivative of algebraic unknown `{name}` appears in the residuals (dF/dy' = {value})")]
    AlgebraicDerivative {
        /// Model name.
        model: String,
        /// The algebraic unknown.
        name: String,
        /// The offending entry of `dF/dy'`.
        value: f64,
    },
    /// Newton's method did not find `y'_d`, `y_a` with `F = 0`.
    #[error("model `{model}` at t = {t} s: no consistent point after {iterations} Newton iterations (largest residual {residual:e})")]
    NotConsistent {
        /// Model name.
        model: String,
        /// Time, s.
        t: f64,
        /// Iterations done.
        iterations: usize,
        /// Largest residual left.
        residual: f64,
    },
    /// A residual or Jacobian entry is NaN or infinite at the point.
    #[error("model `{model}` at t = {t} s: the {what} is not finite at the linearization point")]
    NonFinite {
        /// Model name.
        model: String,
        /// Time, s.
        t: f64,
        /// `residual` or `Jacobian`.
        what: &'static str,
    },
    /// `--at T` on a model with discrete variables: their values at `T` are not reconstructed.
    #[error("model `{model}` has discrete variables; linearizing after a simulation is only supported for models without them")]
    DiscreteAfterRun {
        /// Model name.
        model: String,
    },
    /// The eigenvalue iteration did not converge.
    #[error("the eigenvalues of the {n}x{n} state matrix did not converge")]
    Eigen {
        /// Number of states.
        n: usize,
    },
}

/// The linearized system `δy'_d = A δy_d` at one consistent point.
#[derive(Clone, Debug)]
pub struct Linearization {
    /// Time of the point, s.
    pub t: f64,
    /// State matrix `A`, row-major, shape `[n_states][n_states]`, units (state i)/(state j)/s.
    pub a: Vec<Vec<f64>>,
    /// Names of the states (the rows and columns of `a`), shape `[n_states]`.
    pub state_names: Vec<String>,
    /// The consistent point: every slot, shape `[n_y]`.
    pub y: Vec<f64>,
    /// Its derivatives, shape `[n_y]` (zero for algebraic unknowns).
    pub yp: Vec<f64>,
}

/// One mode of a [`Linearization`]: a complex-conjugate pair (shown by its `Im λ > 0` member) or
/// a real eigenvalue.
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    /// Real part of the eigenvalue, 1/s.
    pub re: f64,
    /// Imaginary part, rad/s (≥ 0).
    pub im: f64,
    /// Natural frequency `|λ|/2π`, Hz (0 for a zero mode).
    pub frequency_hz: f64,
    /// Damping ratio `-Re λ/|λ|`, dimensionless; `None` for a zero (rigid-body) mode.
    pub damping_ratio: Option<f64>,
    /// Whether `λ` is zero to round-off ([`ZERO_EIGENVALUE`]).
    pub rigid: bool,
    /// The states that move most in the mode, with their eigenvector magnitude relative to the
    /// largest (1 for the first), largest first.
    pub dominant_states: Vec<(String, f64)>,
}

/// Linearizes `model` with parameters `p` (model parameters, as from
/// [`ParamSet::values`](super::ParamSet::values)) at time `t0` about its start values.
///
/// # Errors
/// See [`LinearizeError`].
pub fn linearize_at_start(
    model: &CompiledModel,
    p: &[f64],
    t0: f64,
) -> Result<Linearization, LinearizeError> {
    if let Some(e) = fault::parameter_error(model.sources(), p) {
        return Err(e.into());
    }
    let y = model.start_values(p);
    linearize(model, &model.evaluator_parameters(p), t0, y)
}

/// Simulates `model` with `opts` (to `opts.t_end`) and linearizes about the states reached.
///
/// # Errors
/// See [`LinearizeError`]; a model with discrete variables is refused
/// ([`LinearizeError::DiscreteAfterRun`]).
pub fn linearize_after(
    model: &CompiledModel,
    p: &[f64],
    opts: &SimOptions,
) -> Result<Linearization, LinearizeError> {
    if !model.discrete().is_empty() {
        return Err(LinearizeError::DiscreteAfterRun {
            model: model.name().to_string(),
        });
    }
    let opts = SimOptions {
        output: OutputTimes::Times(vec![opts.t_end]),
        vars: VarSelection::Ids(Vec::new()),
        ..opts.clone()
    };
    let run = simulate_into(model, p, &opts, &mut Discard)?;
    let mut y = model.start_values(p);
    for (k, name) in model.slots().iter() {
        if let Some(v) = run.final_value(name) {
            y[k.index()] = v;
        }
    }
    linearize(model, &model.evaluator_parameters(p), run.t_final, y)
}

/// The dense matrix `J(cj)`, column-major `[n][n]`.
fn jacobian(model: &CompiledModel, at: &Point, cj: f64) -> Vec<f64> {
    let n = at.y.len();
    let mut ws = model.dae().workspace();
    let mut out = vec![0.0; n * n];
    model.dae().jacobian_dense(&mut ws, at, cj, &mut out);
    out
}

/// Linearizes about states `y[..n_states]` at `t` (`pe`: the evaluators' parameter vector);
/// the other entries of `y` are starting guesses for the algebraic unknowns.
fn linearize(
    model: &CompiledModel,
    pe: &[f64],
    t: f64,
    mut y: Vec<f64>,
) -> Result<Linearization, LinearizeError> {
    let (n, nd) = (y.len(), model.n_states());
    let name = || model.name().to_string();
    let mut yp = vec![0.0; n];
    let mut modes = vec![false; model.dae().n_crossings()];
    let mut ws = model.dae().workspace();
    let mut r = vec![0.0; n];
    let mut iterations = 0;
    let mut previous_step = f64::INFINITY;
    // Newton on z = (y'_d, y_a) with M = [dF/dy'_d  dF/dy_a]; the last M is kept for A.
    let lu = loop {
        let at = Point {
            t,
            y: &y,
            yp: &yp,
            p: pe,
            modes: &[],
        };
        model.dae().conditions(&mut ws, &at, &mut modes);
        let at = Point {
            modes: &modes,
            ..at
        };
        model.dae().residual(&mut ws, &at, &mut r);
        let (j0, j1) = (jacobian(model, &at, 0.0), jacobian(model, &at, 1.0));
        if r.iter().any(|v| !v.is_finite()) {
            return Err(LinearizeError::NonFinite {
                model: name(),
                t,
                what: "residual",
            });
        }
        if j0.iter().chain(&j1).any(|v| !v.is_finite()) {
            return Err(LinearizeError::NonFinite {
                model: name(),
                t,
                what: "Jacobian",
            });
        }
        let m = Dense::from_fn(n, |i, j| {
            let k = j * n + i;
            if j < nd {
                j1[k] - j0[k]
            } else {
                j0[k]
            }
        });
        for j in nd..n {
            let scale = (0..n).map(|i| j0[j * n + i].abs()).fold(1.0, f64::max);
            if let Some(i) = (0..n).find(|&i| (j1[j * n + i] - j0[j * n + i]).abs() > 1e-12 * scale)
            {
                return Err(LinearizeError::AlgebraicDerivative {
                    model: name(),
                    name: model.slots().as_slice()[j].clone(),
                    value: j1[j * n + i] - j0[j * n + i],
                });
            }
        }
        let lu = m.lu().map_err(|column| LinearizeError::Singular {
            model: name(),
            t,
            column,
            name: model.slots().as_slice()[column].clone(),
        })?;
        let mut dz: Vec<f64> = r.iter().map(|v| -v).collect();
        lu.solve(&mut dz);
        let zmax = yp[..nd]
            .iter()
            .chain(&y[nd..])
            .fold(0.0f64, |a, v| a.max(v.abs()));
        let step = dz.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        // Converged: the step is at round-off. Or stalled at round-off: Newton converges
        // quadratically, so a small step that no longer halves is the noise floor of the
        // residual (light bodies turn a residual of 1e-14 into accelerations of 1e-7, a step
        // that never reaches the first test), not an inconsistent point.
        let stalled = step <= 1e-8 * (1.0 + zmax) && step > 0.5 * previous_step;
        if step <= 1e-13 * (1.0 + zmax) || stalled {
            break lu;
        }
        previous_step = step;
        if iterations == MAX_NEWTON {
            let residual = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            return Err(LinearizeError::NotConsistent {
                model: name(),
                t,
                iterations,
                residual,
            });
        }
        iterations += 1;
        for (k, d) in dz.iter().enumerate() {
            if k < nd {
                yp[k] += d
            } else {
                y[k] += d
            }
        }
    };
    // A = -(M⁻¹ F_d)[0..nd, :], F_d the state columns of dF/dy = J(0).
    let at = Point {
        t,
        y: &y,
        yp: &yp,
        p: pe,
        modes: &modes,
    };
    let j0 = jacobian(model, &at, 0.0);
    let mut a = vec![vec![0.0; nd]; nd];
    for c in 0..nd {
        let mut col: Vec<f64> = j0[c * n..(c + 1) * n].iter().map(|v| -v).collect();
        lu.solve(&mut col);
        for (row, v) in a.iter_mut().zip(&col) {
            row[c] = *v;
        }
    }
    Ok(Linearization {
        t,
        a,
        state_names: model.slots().as_slice()[..nd].to_vec(),
        y,
        yp,
    })
}

impl Linearization {
    /// Number of states.
    pub fn n_states(&self) -> usize {
        self.state_names.len()
    }

    /// The modes of `A`, zero modes first, then by natural frequency (see the module doc).
    ///
    /// # Errors
    /// [`LinearizeError::Eigen`] if the eigenvalue iteration does not converge.
    pub fn modes(&self) -> Result<Vec<Mode>, LinearizeError> {
        let n = self.n_states();
        if n == 0 {
            return Ok(Vec::new());
        }
        let a = Mat::<f64>::from_fn(n, n, |i, j| self.a[i][j]);
        let eig = a.eigen().map_err(|_| LinearizeError::Eigen { n })?;
        let norm = self
            .a
            .iter()
            .map(|r| r.iter().map(|v| v.abs()).sum::<f64>())
            .fold(1.0, f64::max);
        let zero = ZERO_EIGENVALUE * norm;
        let (s, u) = (eig.S(), eig.U());
        let mut modes = Vec::new();
        for k in 0..n {
            let l = s[k];
            let (re, im) = (l.re, l.im);
            if im < -zero {
                continue; // the conjugate of a pair shown by its Im > 0 member
            }
            let im = if im.abs() <= zero { 0.0 } else { im };
            let mag = re.hypot(im);
            let rigid = mag <= zero;
            let weights: Vec<f64> = (0..n).map(|i| u[(i, k)].re.hypot(u[(i, k)].im)).collect();
            let top = weights.iter().fold(0.0f64, |a, &w| a.max(w));
            let mut dominant: Vec<(String, f64)> = weights
                .iter()
                .zip(&self.state_names)
                .filter(|(&w, _)| w >= DOMINANT_FRACTION * top)
                .map(|(&w, name)| (name.clone(), w / top))
                .collect();
            dominant.sort_by(|x, y| y.1.total_cmp(&x.1));
            dominant.truncate(MAX_DOMINANT);
            modes.push(Mode {
                re,
                im,
                frequency_hz: if rigid {
                    0.0
                } else {
                    mag / (2.0 * std::f64::consts::PI)
                },
                // `+ 0.0` turns the -0 of an undamped mode into 0.
                damping_ratio: (!rigid).then(|| -re / mag + 0.0),
                rigid,
                dominant_states: dominant,
            });
        }
        modes.sort_by(|x, y| {
            y.rigid
                .cmp(&x.rigid)
                .then(x.frequency_hz.total_cmp(&y.frequency_hz))
                .then(x.re.total_cmp(&y.re))
        });
        Ok(modes)
    }
}
