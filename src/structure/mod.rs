//! Structural analysis of a flattened DAE: pure graph algorithms, no expressions.
//!
//! The flattener describes the system `0 = F(t, x, der(x), z, p)` as an [`Incidence`] graph
//! (equations × variable columns) plus a map saying which column is the derivative of which.
//! This module decides *how* the system can be solved and returns the decisions as data; the
//! caller (flatten/reduce) applies them to the expressions. Keeping expressions out makes every
//! algorithm testable on hand-written graphs.
//!
//! Stages, each in its own file and each usable alone:
//! 1. [`incidence`]: the bipartite graph; [`chain`]: which column is `der` of which.
//! 2. [`matching`]: maximum matching of equations to unknown columns (Hopcroft–Karp).
//! 3. [`mod@blt`]: block lower triangular order of a perfectly matched system (Tarjan's SCC).
//! 4. [`mod@diagnose`]: Dulmage–Mendelsohn style report of over-/under-determined parts.
//! 5. [`mod@pantelides`]: which equations must be differentiated when the system is higher index.
//! 6. [`mod@classify`]: the one call the engine makes, combining the above into an [`IndexVerdict`].
//!
//! Conventions: a column whose derivative also appears as a column is a *state*; for the
//! index-1 test the *unknowns* are the highest derivative of every chain (`der(x)` for a state
//! `x`, `z` itself for an algebraic `z`) and the states are treated as known. Every algorithm is
//! iterative (no recursion), so 10⁵-equation models cannot overflow the stack. Costs: BLT and
//! diagnosis O(edges), matching O(edges·√rows); Pantelides runs one path search per equation
//! (worst case O(rows·edges), near linear on physical models, whose augmenting paths are short).

pub mod blt;
pub mod chain;
pub mod classify;
pub mod diagnose;
pub mod incidence;
pub mod matching;
pub mod pantelides;
pub mod tearing;

pub use blt::{blt, Block};
pub use chain::DerivativeChain;
pub use classify::{classify, try_classify, IndexVerdict};
pub use diagnose::{diagnose, Diagnosis};
pub use incidence::Incidence;
pub use matching::{maximum_matching, Matching};
pub use pantelides::{pantelides, PantelidesResult};
pub use tearing::{tear, tear_preferring, Tearing};

#[cfg(test)]
mod index_tests;

/// Typed id of an equation (a row of an [`Incidence`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct EqIdx(pub u32);

/// Typed id of a variable column of an [`Incidence`] (a variable or one of its derivatives).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VarIdx(pub u32);

impl EqIdx {
    /// The id as an index into per-equation arrays.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl VarIdx {
    /// The id as an index into per-variable arrays.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Failures of structural analysis. Ids are graph indices; the caller maps them to names.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum StructureError {
    /// The derivative map does not have one entry per column.
    #[error("the derivative map has {found} entries but the graph has {expected} variables")]
    DerivativeMapLength {
        /// Number of columns of the graph.
        expected: usize,
        /// Length of the map that was passed.
        found: usize,
    },
    /// A derivative map entry names a column that does not exist.
    #[error("variable {var:?} is declared the derivative of {of:?}, which is not a column (only {n_vars})")]
    DerivativeOutOfRange {
        /// The column whose entry is wrong.
        var: VarIdx,
        /// The non-existent column it claims to differentiate.
        of: VarIdx,
        /// Number of columns.
        n_vars: usize,
    },
    /// Two columns both claim to be the derivative of the same column.
    #[error("variables {first:?} and {second:?} are both declared der({of:?})")]
    DuplicateDerivative {
        /// The differentiated column.
        of: VarIdx,
        /// The first column claiming to be its derivative.
        first: VarIdx,
        /// The second column claiming to be its derivative.
        second: VarIdx,
    },
    /// Following "is derivative of" from `var` comes back to `var`.
    #[error("variable {var:?} is (through a chain of derivatives) its own derivative")]
    DerivativeCycle {
        /// A column on the cycle.
        var: VarIdx,
    },
    /// The system is not balanced or no pairing of equations with unknowns exists even when
    /// derivatives are ignored, so no number of differentiations can make it solvable.
    #[error(
        "structurally singular: {n_eqs} equations for {n_unknowns} unknowns; \
         {} over-determined equation(s), {} under-determined variable(s)",
        diagnosis.overdetermined_eqs.len(),
        diagnosis.underdetermined_vars.len()
    )]
    Singular {
        /// Number of equations.
        n_eqs: usize,
        /// Number of unknowns (chains of derivative columns).
        n_unknowns: usize,
        /// Which equations and variables are at fault (columns reported as the highest
        /// derivative of their chain).
        diagnosis: Box<Diagnosis>,
    },
    /// Pantelides' algorithm would have had to differentiate an equation more than allowed.
    #[error("equation {eq:?} would need more than {max_passes} differentiations")]
    PassLimit {
        /// The original equation being processed when the limit was hit.
        eq: EqIdx,
        /// The limit that was passed in.
        max_passes: usize,
    },
}
