//! The result of the reduction: the system on the integrator's layout, as the evaluator and the
//! simulator consume it.

use crate::expr::{CmpOp, ExprArena, ExprId};
use crate::model::{DiscreteKind, Location};

use super::ids::{DiscreteId, EventId, FlatVarId, Names, ParamTable, SlotId, Table};
use super::report::StructureReport;
use super::sources::SourceTable;

/// An expression on the integrator's layout: its `Var(i)` is `y[i]` of [`SlotId`] `i`,
/// `Der(i)` is `y'[i]`, `Param(k)` is `p[k]`, `Time` is `t`; discrete values follow the
/// parameters (`Param(n_params + j)`, see [`ReducedSystem::discrete`]), so no `Disc` remains. Parameter values and start values,
/// which use parameters only, are slot expressions too.
///
/// Only the layout stage of the reduction makes them (by relabelling the flat-indexed
/// expressions), so an expression handed to the evaluator through a `SlotExpr` can never be
/// flat-indexed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SlotExpr(ExprId);

impl SlotExpr {
    /// Marks `id` as slot-indexed (the layout stage's promise).
    pub(super) fn new(id: ExprId) -> Self {
        Self(id)
    }

    /// The node in [`ReducedSystem::arena`].
    pub fn id(self) -> ExprId {
        self.0
    }
}

/// An event (a `when` clause) on the integrator's layout.
#[derive(Clone, Debug)]
pub struct ReducedEvent {
    /// The condition's truth value, 1 where it holds and 0 elsewhere (its comparisons are
    /// event-guarded `if`s): the event fires when it switches from 0 to 1.
    pub condition: SlotExpr,
    /// The condition as written.
    pub text: String,
    /// `(slot, new value)`; values use the pre-event state.
    pub reinit: Vec<(SlotId, SlotExpr)>,
    /// `(discrete variable, new value)`; values use the pre-event state.
    pub assign: Vec<(DiscreteId, SlotExpr)>,
    /// Whether the simulation stops here.
    pub stop: bool,
    /// Where it is declared.
    pub loc: Location,
}

/// An event-guarded comparison on the layout and the text it is written in (for messages).
#[derive(Clone, Debug)]
pub struct ReducedRelation {
    /// The comparison.
    pub cmp: CmpOp,
    /// Left side.
    pub lhs: SlotExpr,
    /// Right side.
    pub rhs: SlotExpr,
    /// The equation or event, as written.
    pub text: String,
    /// Where that is written.
    pub loc: Location,
}

/// A discrete variable: on the layout, its value is parameter `n_params + index`.
#[derive(Clone, Debug)]
pub struct ReducedDiscrete {
    /// Flat name.
    pub name: String,
    /// Boolean, Integer or Real.
    pub kind: DiscreteKind,
    /// Start value, an expression of parameters.
    pub start: SlotExpr,
    /// Where it is declared.
    pub loc: Location,
}

/// What a `pre()` value holds; on the layout it is parameter `n_params + n_discrete + k` for
/// the `k`-th.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PreSource {
    /// `pre(d)` of a discrete variable.
    Discrete(DiscreteId),
    /// `pre(x)` of a recorded variable (its value before the event; events only).
    Var(FlatVarId),
}

/// The system handed to the evaluator: residuals `F(t, y, y', p)` over the layout
/// `y = [states, kept algebraic unknowns]`, every flat variable as an expression of the layout,
/// start values, parameters, events and the report of what was done.
#[derive(Clone, Debug)]
pub struct ReducedSystem {
    pub(super) name: String,
    pub(super) arena: ExprArena,
    pub(super) slots: Names<SlotId>,
    pub(super) n_states: usize,
    pub(super) residuals: Vec<SlotExpr>,
    pub(super) ode_rhs: Option<Vec<SlotExpr>>,
    pub(super) starts: Vec<SlotExpr>,
    pub(super) vars: Names<FlatVarId>,
    pub(super) outputs: Vec<FlatVarId>,
    pub(super) var_values: Vec<SlotExpr>,
    pub(super) params: ParamTable,
    pub(super) param_values: Vec<SlotExpr>,
    pub(super) events: Table<EventId, ReducedEvent>,
    pub(super) discrete: Vec<ReducedDiscrete>,
    pub(super) pre: Vec<PreSource>,
    pub(super) relations: Vec<ReducedRelation>,
    pub(super) report: StructureReport,
    pub(super) sources: SourceTable,
}

/// The tables of a [`ReducedSystem`] that outlive compilation (see `sim::CompiledModel`).
#[derive(Clone, Debug)]
pub struct SystemTables {
    /// Model name.
    pub name: String,
    /// Names of the slots (states first).
    pub slots: Names<SlotId>,
    /// Number of states (the first slots).
    pub n_states: usize,
    /// Names of the flat variables (what gets recorded).
    pub vars: Names<FlatVarId>,
    /// The variables declared `output = true`.
    pub outputs: Vec<FlatVarId>,
    /// The parameters.
    pub params: ParamTable,
    /// What the reduction did.
    pub report: StructureReport,
    /// The equations as written, to explain run-time faults.
    pub sources: SourceTable,
}

impl ReducedSystem {
    /// Model name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The arena of every expression (the flat ones too; only [`SlotExpr`]s point into it from
    /// outside the reduction).
    pub fn arena(&self) -> &ExprArena {
        &self.arena
    }

    /// The arena, to add expressions of the layout (root functions, Jacobians) to it.
    pub fn arena_mut(&mut self) -> &mut ExprArena {
        &mut self.arena
    }

    /// Names of the slots, states first.
    pub fn slots(&self) -> &Names<SlotId> {
        &self.slots
    }

    /// Number of states (the first slots); the rest are algebraic.
    pub fn n_states(&self) -> usize {
        self.n_states
    }

    /// Residuals, one per slot.
    pub fn residuals(&self) -> &[SlotExpr] {
        &self.residuals
    }

    /// When every state derivative was solved explicitly and no algebraic unknown remains:
    /// `y' = f(t, y, p)`, one per slot (an ODE for CVODE).
    pub fn ode_rhs(&self) -> Option<&[SlotExpr]> {
        self.ode_rhs.as_deref()
    }

    /// Start values of the slots, as expressions of parameters.
    pub fn starts(&self) -> &[SlotExpr] {
        &self.starts
    }

    /// Names of the recorded variables: every flat variable in declaration order, then every
    /// discrete variable.
    pub fn vars(&self) -> &Names<FlatVarId> {
        &self.vars
    }

    /// Every flat variable as an expression of the layout (what gets recorded), in the order of
    /// [`vars`](Self::vars).
    pub fn var_values(&self) -> &[SlotExpr] {
        &self.var_values
    }

    /// The parameters.
    pub fn params(&self) -> &ParamTable {
        &self.params
    }

    /// Parameter values (defaults) as expressions of other parameters, in parameter order.
    pub fn param_values(&self) -> &[SlotExpr] {
        &self.param_values
    }

    /// The events.
    pub fn events(&self) -> &Table<EventId, ReducedEvent> {
        &self.events
    }

    /// What was done.
    pub fn report(&self) -> &StructureReport {
        &self.report
    }

    /// The discrete variables; on the layout, discrete variable `j` is parameter
    /// `params().len() + j`. They are recorded after the flat variables ([`vars`](Self::vars)).
    pub fn discrete(&self) -> &[ReducedDiscrete] {
        &self.discrete
    }

    /// Every event-guarded comparison of the model with the text it is written in, relabelled
    /// like the equations (so a compiled condition can be looked up by its sides).
    pub fn relations(&self) -> &[ReducedRelation] {
        &self.relations
    }

    /// The `pre()` values: the `k`-th is parameter `params().len() + discrete().len() + k`.
    pub fn pre(&self) -> &[PreSource] {
        &self.pre
    }

    /// The tables that outlive compilation.
    pub fn into_tables(self) -> SystemTables {
        SystemTables {
            name: self.name,
            slots: self.slots,
            n_states: self.n_states,
            vars: self.vars,
            outputs: self.outputs,
            params: self.params,
            report: self.report,
            sources: self.sources,
        }
    }
}
