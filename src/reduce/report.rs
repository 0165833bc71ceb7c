//! What the reduction did, as data: counts, blocks, the verdict and warnings. `fairway check`
//! and `fairway simulate` format it (the `Display` impls here give their text).

use std::fmt;

use crate::model::Location;

/// One BLT block as reported by `fairway check`.
#[derive(Clone, Debug)]
pub struct BlockReport {
    /// The equations.
    pub equations: Vec<String>,
    /// The unknowns they are solved for (`der(x)` or a variable name).
    pub unknowns: Vec<String>,
    /// Whether the block was solved symbolically (otherwise its equations are residuals).
    pub solved: bool,
    /// For an algebraic loop: the tearing variables left to the integrator (empty when solved,
    /// all unknowns when tearing is off).
    pub tearing: Vec<String>,
}

/// What kind of system reaches the integrator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Every state derivative solved explicitly and no algebraic unknown left: `y' = f(t, y, p)`,
    /// which CVODE can integrate.
    Ode,
    /// A residual system of structural index at most 1, for IDA.
    IndexOneDae,
    /// No states and every unknown solved explicitly: the variables are functions of time and
    /// the parameters, evaluated at each output time (the integrator only steps time).
    Explicit,
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Ode => "ODE",
            Self::IndexOneDae => "index-1 DAE",
            Self::Explicit => "explicit (no states, every unknown solved)",
        })
    }
}

/// Something the user should know about a model that still simulates.
#[derive(Clone, Debug)]
pub enum Warning {
    /// A `fixed = true` start value on a variable that is not a state: its initial value follows
    /// from the equations, so the start value is only a guess.
    FixedStartIgnored {
        /// The variable.
        var: String,
        /// Where it is declared.
        loc: Location,
    },
    /// A state with `fixed = false`: it would need an initial equation, which is not supported
    /// yet, so its start value is used as the initial value.
    FreeStateStart {
        /// The state.
        var: String,
        /// Where it is declared.
        loc: Location,
    },
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::FixedStartIgnored { var, loc } => write!(
                f,
                "{loc}: the fixed start value of `{var}` is ignored: it is not a state, so its initial value follows from the equations"
            ),
            Self::FreeStateStart { var, loc } => write!(
                f,
                "{loc}: `{var}` is a state with `fixed = false`, but no initial equation can determine it (not supported yet): its start value is used as the initial value"
            ),
        }
    }
}

/// Counts and decisions of the simplification, for `fairway check`.
#[derive(Clone, Debug)]
pub struct StructureReport {
    /// Variables after flattening.
    pub flat_variables: usize,
    /// Equations after flattening.
    pub flat_equations: usize,
    /// Parameters.
    pub parameters: usize,
    /// Variables removed as aliases.
    pub aliases: usize,
    /// Equations and unknowns after alias elimination.
    pub equations_after_alias: usize,
    /// States (variables whose der() appears).
    pub states: usize,
    /// BLT blocks in solve order.
    pub blocks: Vec<BlockReport>,
    /// Unknowns solved symbolically.
    pub solved: usize,
    /// Tearing variables of algebraic loops (unknowns of loops that stay iterative).
    pub torn: usize,
    /// Algebraic unknowns left to the integrator.
    pub algebraic: usize,
    /// Residual equations reaching the integrator.
    pub residuals: usize,
    /// Largest algebraic loop (block size).
    pub largest_block: usize,
    /// ODE or index-1 DAE.
    pub verdict: Verdict,
    /// Things the user should know (ignored start values, ...).
    pub warnings: Vec<Warning>,
}
