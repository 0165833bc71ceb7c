//! What the compiler is given (the specs), where an evaluation reads its inputs ([`Point`]),
//! what can go wrong ([`EvalError`]) and what a compiled system costs ([`TapeStats`]).

use std::fmt;

use crate::expr::ExprId;

/// Where an evaluation reads its inputs from.
///
/// The layout is fixed by the spec the system was compiled from: `Var(i)` reads `y[i]`,
/// `Der(i)` reads `yp[i]`, `Param(k)` reads `p[k]`, `Time` reads `t`, and event-guarded `if`
/// number `k` takes its `then` branch when `modes[k]` is true.
#[derive(Clone, Copy, Debug)]
pub struct Point<'a> {
    /// Time (model time unit, normally s).
    pub t: f64,
    /// States, shape `[n_y]`.
    pub y: &'a [f64],
    /// State derivatives, shape `[n_y]` (may be empty for an ODE).
    pub yp: &'a [f64],
    /// Parameters, shape `[n_p]`.
    pub p: &'a [f64],
    /// Held branch of each event-guarded condition, shape `[n_crossings]`.
    pub modes: &'a [bool],
}

/// A residual DAE `F(t, y, yp, p) = 0` over a fixed layout.
#[derive(Clone, Debug)]
pub struct DaeSpec {
    /// Number of unknowns (`Var(0..n_y)` and `Der(0..n_y)`).
    pub n_y: usize,
    /// Number of parameters (`Param(0..n_p)`).
    pub n_p: usize,
    /// One residual per unknown, shape `[n_y]`.
    pub residuals: Vec<ExprId>,
    /// User root functions, watched by the integrator for sign changes.
    pub roots: Vec<ExprId>,
    /// Quantities to record, evaluated with held modes like the residual.
    pub outputs: Vec<ExprId>,
}

/// An explicit ODE `y' = f(t, y, p)` over a fixed layout.
#[derive(Clone, Debug)]
pub struct OdeSpec {
    /// Number of states.
    pub n_y: usize,
    /// Number of parameters.
    pub n_p: usize,
    /// Right-hand side, shape `[n_y]`; must not contain `Der(_)`.
    pub rhs: Vec<ExprId>,
    /// User root functions. A `Der(i)` here is replaced by `rhs[i]`.
    pub roots: Vec<ExprId>,
    /// Quantities to record. A `Der(i)` here is replaced by `rhs[i]`.
    pub outputs: Vec<ExprId>,
}

/// Which expression of a spec an error is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Location {
    /// `residuals[i]` of a DAE.
    Residual(usize),
    /// `rhs[i]` of an ODE.
    Rhs(usize),
    /// `roots[i]`.
    Root(usize),
    /// `outputs[i]`.
    Output(usize),
    /// Event value `i` (a `when` condition or an action's right-hand side).
    EventValue(usize),
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Residual(i) => write!(f, "residual {i}"),
            Location::Rhs(i) => write!(f, "right-hand side {i}"),
            Location::Root(i) => write!(f, "root function {i}"),
            Location::Output(i) => write!(f, "output {i}"),
            Location::EventValue(i) => write!(f, "event value {i}"),
        }
    }
}

/// Why a spec could not be compiled.
#[derive(Debug, thiserror::Error, Clone, PartialEq, Eq)]
pub enum EvalError {
    /// `Var(index)` with `index >= n_y`.
    #[error("{location} uses Var({index}) but the layout has only {n_y} unknowns")]
    VariableOutOfRange {
        /// Where the symbol was found.
        location: Location,
        /// The offending index.
        index: u32,
        /// The layout's number of unknowns.
        n_y: usize,
    },
    /// `Der(index)` with `index >= n_y`.
    #[error("{location} uses Der({index}) but the layout has only {n_y} unknowns")]
    DerivativeOutOfRange {
        /// Where the symbol was found.
        location: Location,
        /// The offending index.
        index: u32,
        /// The layout's number of unknowns.
        n_y: usize,
    },
    /// `Param(index)` with `index >= n_p`.
    #[error("{location} uses Param({index}) but the layout has only {n_p} parameters")]
    ParameterOutOfRange {
        /// Where the symbol was found.
        location: Location,
        /// The offending index.
        index: u32,
        /// The layout's number of parameters.
        n_p: usize,
    },
    /// A discrete value (`Symbol::Disc`): the layout places discrete values after the
    /// parameters (`Param(n_params + j)`), so none may reach the evaluator.
    #[error("{location} uses the discrete value Disc({index}), which the layout should have placed among the parameters")]
    DiscreteSymbol {
        /// Where the symbol was found.
        location: Location,
        /// The offending index.
        index: u32,
    },
    /// An ODE right-hand side mentions a derivative.
    #[error("{location} uses Der({index}); an ODE right-hand side must not contain derivatives")]
    DerivativeInOde {
        /// Where the symbol was found.
        location: Location,
        /// The variable whose derivative appears.
        index: u32,
    },
    /// An expression id that does not belong to the arena passed in.
    #[error("{location} refers to expression #{id}, but the arena holds only {len} nodes")]
    UnknownExpression {
        /// Where the id was found.
        location: Location,
        /// The raw id.
        id: usize,
        /// Size of the arena.
        len: usize,
    },
    /// The number of residuals (or right-hand sides) differs from the number of unknowns.
    #[error("{equations} equations for {unknowns} unknowns: the system must be square")]
    NotSquare {
        /// Residuals or right-hand sides given.
        equations: usize,
        /// `n_y`.
        unknowns: usize,
    },
    /// The tape would need more registers than a `u32` slot index can address.
    #[error("the compiled tape would need {slots} registers, more than a u32 index can address")]
    TooLarge {
        /// Registers needed.
        slots: usize,
    },
}

/// Size of one compiled tape.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TapeSize {
    /// Instructions executed per evaluation (after fusion).
    pub instructions: usize,
    /// Registers in its register file (constants + inputs + temporaries).
    pub slots: usize,
    /// Inputs copied in by the prologue.
    pub loads: usize,
}

/// Cost figures of a compiled system, for docs and `fairway check`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TapeStats {
    /// The residual tape (for an ODE: the right-hand side).
    pub residual: TapeSize,
    /// The Jacobian tape (all partial derivatives, sharing subexpressions).
    pub jacobian: TapeSize,
    /// User roots followed by crossing functions.
    pub roots: TapeSize,
    /// Outputs.
    pub outputs: TapeSize,
    /// Direct evaluation of the event conditions' two sides.
    pub conditions: TapeSize,
    /// Event values: the `when` conditions' truth values and the actions' right-hand sides.
    pub events: TapeSize,
    /// Structural non-zeros of the Jacobian.
    pub jacobian_nonzeros: usize,
}
