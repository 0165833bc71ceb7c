//! What a fit is asked to do: the algorithm, budget and tolerances of each pass, the seed, and
//! the value that stands for a failed evaluation.
//!
//! The algorithm sets are the derivative-free ones the project's fits use or will use (issue
//! 11's swing optimizer compares ESCH, CRS2, ISRES and DIRECT-L globally and SBPLX, Nelder-Mead
//! and BOBYQA locally); a gradient-based family would be a third enum, not new variants here,
//! because its objective has a different signature.

use serde::Serialize;

/// The global (exploring) pass: searches the whole box, ignoring where the start is (except
/// CRS2, whose first population includes it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum GlobalAlgorithm {
    /// NLopt's controlled random search with local mutation; stochastic.
    Crs2Lm,
    /// NLopt's evolutionary strategy with Cauchy mutation; stochastic.
    Esch,
    /// NLopt's improved stochastic ranking evolution strategy; stochastic.
    Isres,
    /// NLopt's DIRECT-L, locally biased dividing rectangles; deterministic.
    DirectL,
}

impl GlobalAlgorithm {
    /// Every global algorithm, for tables and comparisons.
    pub const ALL: [Self; 4] = [Self::Crs2Lm, Self::Esch, Self::Isres, Self::DirectL];

    /// Whether the algorithm draws random numbers (and so depends on [`Settings::seed`]).
    pub fn is_stochastic(self) -> bool {
        !matches!(self, Self::DirectL)
    }
}

/// The local (polishing) pass, from the point the global pass kept.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum LocalAlgorithm {
    /// Powell's BOBYQA: a quadratic model in a trust region, bound-constrained.
    Bobyqa,
    /// Rowan's subplex: Nelder-Mead on a sequence of subspaces.
    Sbplx,
    /// Nelder-Mead simplex, with NLopt's bound handling.
    NelderMead,
}

impl LocalAlgorithm {
    /// Every local algorithm, for tables and comparisons.
    pub const ALL: [Self; 3] = [Self::Bobyqa, Self::Sbplx, Self::NelderMead];
}

/// When a pass stops. A zero (or, for tolerances, non-positive) entry is not used; the pass
/// stops at the first criterion met.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Budget {
    /// Objective evaluations of the pass (0: the pass is skipped).
    pub max_evals: u32,
    /// Relative change of every coordinate below which the pass stops.
    pub xtol_rel: f64,
    /// Relative change of the objective below which the pass stops.
    pub ftol_rel: f64,
}

impl Budget {
    /// `max_evals` evaluations and no tolerance.
    pub fn evals(max_evals: u32) -> Self {
        Self {
            max_evals,
            xtol_rel: 0.0,
            ftol_rel: 0.0,
        }
    }
}

/// The global pass.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GlobalPass {
    /// Which algorithm.
    pub algorithm: GlobalAlgorithm,
    /// When it stops (`max_evals` 0: skipped).
    pub budget: Budget,
    /// Population of the stochastic algorithms (0: NLopt's default, 10 (n + 1) for CRS2).
    pub population: u32,
}

/// The local pass.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LocalPass {
    /// Which algorithm.
    pub algorithm: LocalAlgorithm,
    /// When it stops (`max_evals` 0: skipped).
    pub budget: Budget,
    /// Initial step of each coordinate as a fraction of its range: small enough to stay near
    /// the point the global pass found, large enough to see the objective change. A fixed
    /// coordinate (equal bounds) gets any positive step, which NLopt ignores.
    pub step_fraction: f64,
}

/// Everything [`fit`](super::fit) needs besides the objective, the start and the bounds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Settings {
    /// The global pass.
    pub global: GlobalPass,
    /// The local pass.
    pub local: LocalPass,
    /// Seed of NLopt's random numbers, set right before the first pass so that the same seed
    /// gives the same fit (in any thread: NLopt keeps its generator per thread).
    pub seed: u64,
    /// The value NLopt is given for an evaluation that failed (a non-finite objective): large
    /// enough that no real point scores it, finite so that the algorithms' arithmetic stays
    /// defined.
    pub failure_value: f64,
}

/// Objective value that marks a failed evaluation by default (see [`Settings::failure_value`]):
/// the fits of this project score a few hundred at worst, so 1e9 is unmistakable and still far
/// from overflowing a quadratic model.
pub const FAILURE_VALUE: f64 = 1e9;

impl Settings {
    /// The pair both calibrations use (see [`Default`](Settings::default)): CRS2-LM for
    /// `global_evals` evaluations without a tolerance (it runs its budget), then BOBYQA for up
    /// to `local_evals` with `xtol_rel` and initial steps of `step_fraction` of each range.
    pub fn crs2_then_bobyqa(
        global_evals: u32,
        local_evals: u32,
        xtol_rel: f64,
        step_fraction: f64,
        seed: u64,
    ) -> Self {
        let mut s = Self {
            seed,
            ..Self::default()
        };
        s.global.budget = Budget::evals(global_evals);
        s.local.budget = Budget {
            max_evals: local_evals,
            xtol_rel,
            ftol_rel: 0.0,
        };
        s.local.step_fraction = step_fraction;
        s
    }
}

impl Default for Settings {
    /// CRS2-LM then BOBYQA, the pair both calibrations use: CRS2 is the robust stochastic
    /// search of NLopt that honours the start, BOBYQA the most economical bounded local method
    /// for smooth objectives. The budgets are placeholders; every caller sets its own.
    fn default() -> Self {
        Self {
            global: GlobalPass {
                algorithm: GlobalAlgorithm::Crs2Lm,
                budget: Budget::evals(0),
                population: 0,
            },
            local: LocalPass {
                algorithm: LocalAlgorithm::Bobyqa,
                budget: Budget::evals(0),
                step_fraction: 0.05,
            },
            seed: 0,
            failure_value: FAILURE_VALUE,
        }
    }
}
