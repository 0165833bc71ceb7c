//! Structural simplification: the flat model becomes the smallest residual system that the
//! integrator needs.
//!
//! Stages, in order: alias elimination ([`alias`]) → incidence graph and classification by
//! `structure` (matching, BLT, index check; errors in the user's names) → block by block in BLT
//! order ([`causalize`]): equations linear in their one unknown with a coefficient that depends
//! on parameters only are solved and substituted, and algebraic loops are torn (`loops`) →
//! renumbering onto the integrator's layout (`y = [states, kept algebraic unknowns]`).

pub mod alias;
pub mod causalize;
pub mod error;
mod loops;

use crate::expr::{CmpOp, ExprArena, ExprId};
use crate::flatten::FlatModel;
use crate::units::Dimension;

pub use error::{NamedEq, NamedVar, ReduceError};

/// Options of the simplification.
#[derive(Clone, Copy, Debug)]
pub struct ReduceOptions {
    /// Solve equations explicit in one unknown and substitute them (default). Off keeps every
    /// equation after alias elimination as a residual, as written (useful to compare with a
    /// hand-written DAE).
    pub solve_explicit: bool,
}

impl Default for ReduceOptions {
    fn default() -> Self {
        Self {
            solve_explicit: true,
        }
    }
}

/// An event on the integrator's layout.
#[derive(Clone, Debug)]
pub struct ReducedEvent {
    /// Name for reports.
    pub name: String,
    /// The comparison that fires the event when it becomes true.
    pub cmp: CmpOp,
    /// Left side (layout symbols).
    pub lhs: ExprId,
    /// Right side.
    pub rhs: ExprId,
    /// `(y slot, new value)`; values use the pre-event state.
    pub reinit: Vec<(usize, ExprId)>,
    /// Whether the simulation stops here.
    pub stop: bool,
}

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

/// Counts and decisions of the simplification, for `fairway check`.
#[derive(Clone, Debug, Default)]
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
    /// "ODE" or "index-1 DAE".
    pub verdict: String,
    /// Things the user should know (ignored start values, ...).
    pub warnings: Vec<String>,
}

/// The system handed to the evaluator: expressions over the layout `Var(i)` = `y[i]`,
/// `Der(i)` = `y'[i]`, `Param(k)` = `p[k]`, `Time` = `t`.
#[derive(Clone, Debug)]
pub struct ReducedSystem {
    /// Model name.
    pub name: String,
    /// Every expression (flat ones included).
    pub arena: ExprArena,
    /// Names of the y slots (states first).
    pub y_names: Vec<String>,
    /// Number of states (the first slots of y); the rest are algebraic.
    pub n_states: usize,
    /// Residuals F(t, y, y', p), one per slot.
    pub residuals: Vec<ExprId>,
    /// When every state derivative was solved explicitly and no algebraic unknown remains:
    /// y' = f(t, y, p), one per slot (an ODE for CVODE).
    pub ode_rhs: Option<Vec<ExprId>>,
    /// Start values of the y slots, as expressions of parameters.
    pub y_start: Vec<ExprId>,
    /// Names of every flat variable, in declaration order.
    pub var_names: Vec<String>,
    /// Every flat variable as an expression on the layout (what gets recorded).
    pub var_values: Vec<ExprId>,
    /// Parameter names.
    pub param_names: Vec<String>,
    /// Parameter values as expressions of other parameters (defaults).
    pub param_values: Vec<ExprId>,
    /// Declared unit text and dimension of each parameter.
    pub param_units: Vec<(String, Dimension)>,
    /// Events.
    pub events: Vec<ReducedEvent>,
    /// What was done.
    pub report: StructureReport,
}

/// Simplifies `flat` for simulation.
pub fn reduce(flat: FlatModel, opts: ReduceOptions) -> Result<ReducedSystem, ReduceError> {
    causalize::run(flat, opts)
}
