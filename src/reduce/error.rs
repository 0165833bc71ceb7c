//! Structural errors, in the user's names with the place each equation and variable was
//! declared.

use std::fmt;

use thiserror::Error;

use crate::model::Location;
use crate::structure::StructureError;

/// A variable named in a structural error.
#[derive(Clone, Debug)]
pub struct NamedVar {
    /// Flat name.
    pub name: String,
    /// Where it is declared.
    pub loc: Location,
}

/// An equation named in a structural error.
#[derive(Clone, Debug)]
pub struct NamedEq {
    /// Its text, or what generated it.
    pub describe: String,
    /// Where it is written.
    pub loc: Location,
}

/// Lists items one per line, each with its location.
struct Listing<'a, T>(&'a [T]);

impl fmt::Display for Listing<'_, NamedVar> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for v in self.0 {
            write!(f, "\n    {} (declared at {})", v.name, v.loc)?;
        }
        Ok(())
    }
}

impl fmt::Display for Listing<'_, NamedEq> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for e in self.0 {
            write!(f, "\n    {} (at {})", e.describe, e.loc)?;
        }
        Ok(())
    }
}

/// The model's structure does not allow simulation.
#[derive(Debug, Error)]
pub enum ReduceError {
    /// Too few or too many equations, or a part of the model that is structurally singular.
    #[error(
        "model `{model}` is structurally singular: {n_equations} equations for {n_unknowns} unknowns\
         {}{}",
        if .underdetermined.is_empty() { String::new() } else {
            format!("\n  under-determined: {} unknown(s) lack an equation; the missing equation(s) must determine one of{}",
                .n_unknowns.saturating_sub(*.n_equations).max(1), Listing(.underdetermined)) },
        if .overdetermined.is_empty() { String::new() } else {
            format!("\n  over-determined: these equations leave no unknown for one of them (remove one, or check for a redundant connection){}", Listing(.overdetermined)) }
    )]
    Singular {
        /// Model name.
        model: String,
        /// Equations after alias elimination.
        n_equations: usize,
        /// Unknowns after alias elimination.
        n_unknowns: usize,
        /// Variables that no equation determines.
        underdetermined: Vec<NamedVar>,
        /// Equations that determine nothing new.
        overdetermined: Vec<NamedEq>,
    },
    /// Balanced, but of differentiation index above 1.
    #[error(
        "model `{model}` has differentiation index above 1: these equations would have to be \
         differentiated (times in brackets), which needs index reduction (not yet supported){}\n  \
         variables involved:{}",
        .equations.iter().map(|(e, k)| format!("\n    [{k}] {} (at {})", e.describe, e.loc)).collect::<String>(),
        Listing(.variables)
    )]
    HigherIndex {
        /// Model name.
        model: String,
        /// Equations and how often each must be differentiated.
        equations: Vec<(NamedEq, u32)>,
        /// Variables of the high-index part.
        variables: Vec<NamedVar>,
    },
    /// A `reinit` of a variable that is not a state.
    #[error("{loc}: event `{event}` re-initialises `{var}`, which is not a state (der({var}) appears in no equation)")]
    ReinitNotState {
        /// The event.
        event: String,
        /// The variable.
        var: String,
        /// Where the event is declared.
        loc: Location,
    },
    /// The incidence graph handed to `structure` was malformed (a bug in `reduce`, reported
    /// instead of panicking).
    #[error("internal error in structural analysis: {source}")]
    InvalidGraph {
        /// What `structure` rejected.
        #[source]
        source: StructureError,
    },
    /// The layout has a different number of residuals than unknowns although the blocks were
    /// square (a bug in `reduce`, reported instead of panicking).
    #[error("internal error in structural analysis: {residuals} residuals for {unknowns} unknowns after causalization")]
    NotSquare {
        /// Residuals reaching the integrator.
        residuals: usize,
        /// Slots of the layout.
        unknowns: usize,
    },
    /// A flat variable is neither a slot nor solved (a bug in `reduce`, reported instead of
    /// panicking).
    #[error("internal error in structural analysis: variable {var} has no value")]
    Unsolved {
        /// Its flat name.
        var: String,
    },
}
