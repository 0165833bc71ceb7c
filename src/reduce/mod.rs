//! Structural simplification: the flat model becomes the smallest residual system that the
//! integrator needs.
//!
//! Four stages, each a function of its own module with a typed output:
//!
//! 1. `alias`: `FlatModel` → `Aliased` (alias sets removed, the remaining
//!    equations as residuals, the states);
//! 2. `classify`: `Aliased` → `Blocks` (incidence graph, `structure`'s verdict, BLT blocks in
//!    solve order; singular and higher-index models are errors in the user's names);
//! 3. `causalize`: `Blocks` → `Causal` (block by block: equations linear in their one unknown
//!    with a parameter-only coefficient solved and substituted, algebraic loops torn by
//!    `loops`);
//! 4. `layout`: `Causal` → [`ReducedSystem`] (slots `y = [states, kept algebraic unknowns]`,
//!    relabelling, start values, events, warnings, [`StructureReport`]).
//!
//! # Index spaces
//!
//! The expression arena is untyped: a `Symbol::Var(i)` is whatever its builder says. The
//! invariant of this module: **up to the layout stage every `Var(i)`/`Der(i)` in the arena is a
//! flat variable** ([`FlatVarId`], the flattener's numbering), and the stages pass plain
//! `ExprId`s of flat-indexed expressions between them. The layout stage is the only code that
//! creates slot symbols, and it wraps every expression it relabels onto the layout in a
//! [`SlotExpr`] (whose `Var(i)` is [`SlotId`] `i`); [`ReducedSystem`] exposes only `SlotExpr`s,
//! so the evaluator and the simulator never see a flat-indexed expression. Parameters
//! ([`ParamId`]) keep their index throughout. Tables indexed by the three spaces are
//! [`Names`]/[`Table`]s of their own id type, so a slot cannot look up a flat variable's name.

mod alias;
mod causalize;
mod classify;
pub mod error;
mod ids;
mod layout;
mod loops;
mod report;
mod sources;
mod system;

use crate::flatten::FlatModel;

pub use error::{NamedEq, NamedVar, ReduceError};
pub use ids::{
    DiscreteId, EventId, FlatVarId, Names, ParamId, ParamInfo, ParamTable, SlotId, Table,
};
pub use report::{BlockReport, StructureReport, Verdict, Warning};
pub use sources::{Culprit, FailedOperation, FlatPoint, NamedValue, Problem, SourceTable};
pub use system::{
    PreSource, ReducedDiscrete, ReducedEvent, ReducedRelation, ReducedSystem, SlotExpr,
    SystemTables,
};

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

/// Simplifies `flat` for simulation (the four stages of the module docs).
pub fn reduce(flat: FlatModel, opts: ReduceOptions) -> Result<ReducedSystem, ReduceError> {
    let mut aliased = alias::eliminate(flat);
    let blocks = classify::classify(&aliased)?;
    let causal = causalize::causalize(&mut aliased, &blocks, opts);
    layout::lay_out(aliased, causal)
}
