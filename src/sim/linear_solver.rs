//! Which direct linear solver the integrator's Newton iteration uses: the user's choice
//! ([`LinearSolverChoice`]) and the automatic rule ([`choose`]) from the size and structure of
//! the compiled model's Jacobian.
//!
//! The rule, with the measurements behind its thresholds in docs/performance.md ("Linear
//! solvers"): dense LU below [`DENSE_BELOW`] unknowns, where one factorisation costs a few
//! microseconds and KLU's bookkeeping as much as it saves (the 10-segment RC ladder takes the
//! same time with either); dense too when more than [`SPARSE_DENSITY`] of the Jacobian's entries
//! are structural non-zeros; KLU otherwise. KLU was faster than dense LU on every model measured
//! at 25 unknowns or more, including the golfer (25 unknowns, 37 % non-zeros) and the golfer
//! with the flexible club (98 unknowns, 41 %), and as fast as band LU on the tridiagonal
//! ladder, so `auto` never picks band: it is there to be asked for.

use fairway_solver::LinearSolver;

/// Smallest system that leaves the dense solver under `auto`: between the 10-segment ladder
/// (a tie) and 25 unknowns (KLU faster on the ladder and on the golfer).
pub const DENSE_BELOW: usize = 16;
/// Largest fraction of structural non-zeros that `auto` gives to the sparse solver. Measured
/// gains reach 41 % non-zeros; above one half the matrix is treated as dense (not measured:
/// KLU's fill then approaches the full matrix, and its index arithmetic is pure overhead).
pub const SPARSE_DENSITY: f64 = 0.5;

/// The linear solver a simulation asks for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LinearSolverChoice {
    /// Chosen from the Jacobian's size and structure by [`choose`].
    #[default]
    Auto,
    /// Dense LU.
    Dense,
    /// Band LU with the bandwidths of the Jacobian's pattern.
    Band,
    /// KLU sparse LU on the Jacobian's pattern.
    Sparse,
}

impl LinearSolverChoice {
    /// Parses `auto`, `dense`, `band`, `sparse`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "auto" => Some(Self::Auto),
            "dense" => Some(Self::Dense),
            "band" => Some(Self::Band),
            "sparse" => Some(Self::Sparse),
            _ => None,
        }
    }

    /// The name as written on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Dense => "dense",
            Self::Band => "band",
            Self::Sparse => "sparse",
        }
    }

    /// The solver for a Jacobian of `n` unknowns with structural non-zeros `pattern` (`(row,
    /// col)` pairs): the choice itself, or the rule's for `Auto`.
    pub fn resolve(self, n: usize, pattern: &[(u32, u32)]) -> LinearSolver {
        match self {
            Self::Auto => choose(n, pattern),
            Self::Dense => LinearSolver::Dense,
            Self::Band => LinearSolver::Band,
            Self::Sparse => LinearSolver::Sparse,
        }
    }
}

/// The automatic rule (see the module documentation).
pub fn choose(n: usize, pattern: &[(u32, u32)]) -> LinearSolver {
    let nf = n as f64;
    if n < DENSE_BELOW || pattern.len() as f64 > SPARSE_DENSITY * nf * nf {
        LinearSolver::Dense
    } else {
        LinearSolver::Sparse
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tridiagonal(n: u32) -> Vec<(u32, u32)> {
        (0..n)
            .flat_map(|c| (c.saturating_sub(1)..(c + 2).min(n)).map(move |r| (r, c)))
            .collect()
    }

    #[test]
    fn small_or_full_systems_stay_dense_the_others_go_sparse() {
        assert_eq!(choose(10, &tridiagonal(10)), LinearSolver::Dense);
        assert_eq!(choose(200, &tridiagonal(200)), LinearSolver::Sparse);
        let n = 40u32;
        let full: Vec<_> = (0..n).flat_map(|c| (0..n).map(move |r| (r, c))).collect();
        assert_eq!(choose(n as usize, &full), LinearSolver::Dense);
        // Exactly half full is still sparse.
        assert_eq!(choose(n as usize, &full[..800]), LinearSolver::Sparse);
    }

    #[test]
    fn names_round_trip() {
        for c in [
            LinearSolverChoice::Auto,
            LinearSolverChoice::Dense,
            LinearSolverChoice::Band,
            LinearSolverChoice::Sparse,
        ] {
            assert_eq!(LinearSolverChoice::parse(c.name()), Some(c));
        }
        assert_eq!(LinearSolverChoice::parse("klu"), None);
    }
}
