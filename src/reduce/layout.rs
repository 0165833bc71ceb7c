//! Stage 4, layout: the integrator's unknowns get their slots, `y = [states, kept algebraic
//! unknowns]`, and everything the evaluator needs is relabelled from flat variables onto slots.
//!
//! Consumes [`Aliased`] and [`Causal`]; produces the [`ReducedSystem`]: residuals (and the ODE
//! right-hand side when there is one), every flat variable as a slot expression, start values,
//! events, warnings and the report. This is the one place where flat-indexed expressions become
//! [`SlotExpr`]s.

use std::collections::HashMap;

use super::alias::{alias_substitute, Aliased, Aliases};
use super::causalize::Causal;
use super::error::NamedEq;
use super::error::ReduceError;
use super::ids::{
    DiscreteId, EventId, FlatVarId, Names, ParamInfo, ParamTable, SlotId, Table, TypedIndex,
};
use super::report::{StructureReport, Verdict, Warning};
use super::sources::{SourceInput, SourceTable};
use super::system::{
    PreSource, ReducedDiscrete, ReducedEvent, ReducedRelation, ReducedSystem, SlotExpr,
};
use crate::expr::{ExprArena, ExprId, Symbol};
use crate::flatten::{FlatVar, PreOf};

/// Which flat variable each slot holds.
struct Layout {
    /// Slot `i` holds `order[i]`: the states, then the kept algebraic unknowns.
    order: Vec<FlatVarId>,
    slot_of: HashMap<FlatVarId, SlotId>,
    n_states: usize,
}

impl Layout {
    fn new(states: Vec<FlatVarId>, algebraic: &[FlatVarId]) -> Self {
        let n_states = states.len();
        let mut order = states;
        order.extend_from_slice(algebraic);
        let slot_of = order
            .iter()
            .enumerate()
            .map(|(i, &v)| (v, SlotId::from_index(i)))
            .collect();
        Self {
            order,
            slot_of,
            n_states,
        }
    }

    fn slot(&self, v: FlatVarId) -> Option<SlotId> {
        self.slot_of.get(&v).copied()
    }

    fn slots(&self) -> impl Iterator<Item = (SlotId, FlatVarId)> + '_ {
        self.order
            .iter()
            .enumerate()
            .map(|(i, &v)| (SlotId::from_index(i), v))
    }
}

/// Flat-indexed expressions → slot expressions. One table and one memo for every expression
/// relabelled: they share most of their nodes (solutions substituted into each other), so a
/// fresh walk per expression would make this quadratic in model size.
struct Relabel {
    table: HashMap<Symbol, ExprId>,
    memo: HashMap<ExprId, ExprId>,
}

impl Relabel {
    /// `n_params` parameters come first on the layout, then the `n_discrete` discrete values
    /// (discrete variables and `pre()` slots): `Disc(j)` becomes `Param(n_params + j)`.
    fn new(arena: &mut ExprArena, layout: &Layout, n_params: usize, n_discrete: usize) -> Self {
        let mut table = HashMap::with_capacity(2 * layout.order.len() + n_discrete);
        for (slot, v) in layout.slots() {
            table.insert(v.var(), arena.symbol(slot.var()));
            table.insert(v.der(), arena.symbol(slot.der()));
        }
        for j in 0..n_discrete {
            table.insert(Symbol::Disc(j as u32), arena.param((n_params + j) as u32));
        }
        Self {
            table,
            memo: HashMap::new(),
        }
    }

    /// `e` (flat-indexed, every unknown a slot's variable or solved away) on the layout.
    fn apply(&mut self, arena: &mut ExprArena, e: ExprId) -> SlotExpr {
        let table = &self.table;
        SlotExpr::new(arena.substitute_with_memo(
            e,
            &mut |s| table.get(&s).copied(),
            &mut self.memo,
        ))
    }

    /// A flat event expression: aliases replaced, solutions substituted, relabelled.
    fn event_side(
        &mut self,
        arena: &mut ExprArena,
        aliases: &Aliases,
        solution: &HashMap<Symbol, ExprId>,
        e: ExprId,
    ) -> SlotExpr {
        let e = alias_substitute(arena, aliases, e);
        let e = arena.substitute(e, &mut |s| solution.get(&s).copied());
        self.apply(arena, e)
    }
}

/// Lays out the causalized system and assembles the [`ReducedSystem`].
pub(super) fn lay_out(mut a: Aliased, c: Causal) -> Result<ReducedSystem, ReduceError> {
    let layout = Layout::new(a.states().collect(), &c.kept_algebraic);
    let (n_params, n_discrete) = (a.flat.params.len(), a.flat.discrete.len());
    let arena = &mut a.flat.arena;
    let mut relabel = Relabel::new(arena, &layout, n_params, n_discrete + a.flat.pre.len());

    // Residuals: der(x) = f for each solved derivative, then the kept equations.
    let mut residuals = Vec::with_capacity(layout.order.len());
    let mut rhs = Vec::with_capacity(layout.n_states);
    for (slot, x) in layout.slots().take(layout.n_states) {
        if let Some(&f) = c.solution.get(&x.der()) {
            let f = relabel.apply(arena, f);
            let d = arena.symbol(slot.der());
            residuals.push(SlotExpr::new(arena.sub(d, f.id())));
            rhs.push(f);
        }
    }
    for &r in &c.kept_eqs {
        residuals.push(relabel.apply(arena, r));
    }
    if residuals.len() != layout.order.len() {
        return Err(ReduceError::NotSquare {
            residuals: residuals.len(),
            unknowns: layout.order.len(),
        });
    }

    // Every flat variable: its slot, or its solution, through its alias set.
    let mut var_values = Vec::with_capacity(a.flat.vars.len());
    for v in (0..a.flat.vars.len()).map(FlatVarId::from_index) {
        let (r, sign) = a.aliases.find(v);
        let base = if let Some(i) = layout.slot(r) {
            arena.symbol(i.var())
        } else if let Some(&e) = c.solution.get(&r.var()) {
            relabel.apply(arena, e).id()
        } else {
            return Err(ReduceError::Unsolved {
                var: a.flat.vars[v.index()].name.clone(),
            });
        };
        var_values.push(SlotExpr::new(if sign < 0.0 {
            arena.neg(base)
        } else {
            base
        }));
    }
    // Discrete variables are recorded after the flat variables.
    for j in 0..n_discrete {
        var_values.push(SlotExpr::new(arena.param((n_params + j) as u32)));
    }

    let starts: Vec<SlotExpr> = layout
        .order
        .iter()
        .map(|&v| SlotExpr::new(start_of_set(arena, &a.flat.vars, &a.aliases, v)))
        .collect();
    let events = events(&mut a, &c, &layout, &mut relabel)?;
    let relations = relations(&mut a, &c, &mut relabel);
    let warnings = warnings(&a);
    let sources = source_table(&a, &c, &layout, &starts);

    // Every derivative solved and nothing algebraic kept: an explicit ODE.
    let ode = c.kept_algebraic.is_empty() && rhs.len() == layout.n_states;
    let flat = a.flat;
    let report = StructureReport {
        flat_variables: flat.vars.len(),
        flat_equations: flat.equations.len(),
        parameters: flat.params.len(),
        aliases: a.aliases.eliminated(),
        equations_after_alias: a.residuals.len(),
        states: layout.n_states,
        blocks: c.blocks,
        solved: c.solution.len(),
        torn: c.torn,
        algebraic: c.kept_algebraic.len(),
        residuals: residuals.len(),
        largest_block: c.largest_block,
        verdict: if layout.order.is_empty() {
            Verdict::Explicit
        } else if ode {
            Verdict::Ode
        } else {
            Verdict::IndexOneDae
        },
        warnings,
    };
    let slot_names = layout
        .order
        .iter()
        .map(|v| flat.vars[v.index()].name.clone())
        .collect();
    // A `final` parameter (derived from others, `FlatParam::is_final`) is not settable:
    // `sim::ParamSet::set` refuses it, so `--set` and a swing file cannot contradict the
    // relation it stands for.
    let params: ParamTable = Table::new(
        flat.params
            .iter()
            .map(|p| {
                let info = ParamInfo {
                    unit: p.unit.clone(),
                    dim: p.dim,
                    settable: !p.is_final,
                };
                (p.name.clone(), info)
            })
            .collect(),
    );
    Ok(ReducedSystem {
        name: flat.name,
        slots: Names::new(slot_names),
        n_states: layout.n_states,
        residuals,
        ode_rhs: ode.then_some(rhs),
        starts,
        vars: Names::new(
            flat.vars
                .iter()
                .map(|v| v.name.clone())
                .chain(flat.discrete.iter().map(|d| d.name.clone()))
                .collect(),
        ),
        outputs: (0..flat.vars.len())
            .filter(|&i| flat.vars[i].output)
            .map(FlatVarId::from_index)
            .collect(),
        var_values,
        params,
        param_values: flat.params.iter().map(|p| SlotExpr::new(p.value)).collect(),
        events,
        discrete: flat
            .discrete
            .iter()
            .map(|d| ReducedDiscrete {
                name: d.name.clone(),
                kind: d.kind,
                start: SlotExpr::new(d.start),
                loc: d.loc.clone(),
            })
            .collect(),
        pre: flat
            .pre
            .iter()
            .map(|p| match *p {
                PreOf::Discrete(j) => PreSource::Discrete(DiscreteId::from_index(j as usize)),
                PreOf::Var(i) => PreSource::Var(FlatVarId::from_raw(i)),
            })
            .collect(),
        relations,
        report,
        sources,
        arena: flat.arena,
    })
}

/// The equations, parameter values and start values as written, for naming the cause of a
/// run-time fault (see [`SourceTable`]).
fn source_table(a: &Aliased, c: &Causal, layout: &Layout, starts: &[SlotExpr]) -> SourceTable {
    let flat = &a.flat;
    let n = flat.vars.len();
    let rep: Vec<(u32, f64)> = (0..n)
        .map(|v| {
            let (r, sign) = a.aliases.find(FlatVarId::from_index(v));
            (r.index() as u32, sign)
        })
        .collect();
    let state_slot = (0..n)
        .map(|v| {
            let v = FlatVarId::from_index(v);
            layout.slot(v).filter(|_| a.is_state[v.index()])
        })
        .collect();
    let blocks = c
        .order
        .iter()
        .map(|(eqs, unknowns)| {
            let eqs = eqs
                .iter()
                .map(|&r| {
                    let k = a.residuals[r].equation;
                    let eq = &flat.equations[k];
                    let named = NamedEq {
                        describe: eq.describe(),
                        loc: eq.loc.clone(),
                    };
                    (eq.lhs, eq.rhs, named)
                })
                .collect();
            (eqs, unknowns.clone())
        })
        .collect();
    SourceTable::new(SourceInput {
        arena: &flat.arena,
        var_names: flat.vars.iter().map(|v| v.name.clone()).collect(),
        param_names: flat.params.iter().map(|p| p.name.clone()).collect(),
        disc_names: flat
            .discrete
            .iter()
            .map(|d| d.name.clone())
            .chain(flat.pre.iter().map(|p| match *p {
                PreOf::Discrete(d) => format!("pre({})", flat.discrete[d as usize].name),
                PreOf::Var(v) => format!("pre({})", flat.vars[v as usize].name),
            }))
            .collect(),
        rep,
        state_slot,
        blocks,
        params: flat
            .params
            .iter()
            .map(|p| (p.name.clone(), p.value, p.loc.clone()))
            .collect(),
        starts: layout
            .order
            .iter()
            .zip(starts)
            .map(|(&v, s)| {
                let var = &flat.vars[v.index()];
                (var.name.clone(), s.id(), var.loc.clone())
            })
            .collect(),
    })
}

/// The flat events on the layout: conditions and `reinit` values relabelled, targets checked
/// to be states and mapped to their slots.
fn events(
    a: &mut Aliased,
    c: &Causal,
    layout: &Layout,
    relabel: &mut Relabel,
) -> Result<Table<EventId, ReducedEvent>, ReduceError> {
    let arena = &mut a.flat.arena;
    let mut out = Vec::with_capacity(a.flat.events.len());
    for ev in &a.flat.events {
        let condition = relabel.event_side(arena, &a.aliases, &c.solution, ev.condition);
        let mut reinit = Vec::with_capacity(ev.reinit.len());
        for &(target, value) in &ev.reinit {
            let target = FlatVarId::from_raw(target);
            let (r, sign) = a.aliases.find(target);
            let slot = layout
                .slot(r)
                .filter(|_| a.is_state[r.index()])
                .ok_or_else(|| ReduceError::ReinitNotState {
                    event: ev.name.clone(),
                    var: a.flat.vars[target.index()].name.clone(),
                    loc: ev.loc.clone(),
                })?;
            let mut val = relabel.event_side(arena, &a.aliases, &c.solution, value);
            if sign < 0.0 {
                val = SlotExpr::new(arena.neg(val.id()));
            }
            reinit.push((slot, val));
        }
        let assign = ev
            .assign
            .iter()
            .map(|&(j, value)| {
                let val = relabel.event_side(arena, &a.aliases, &c.solution, value);
                (DiscreteId::from_index(j as usize), val)
            })
            .collect();
        let event = ReducedEvent {
            condition,
            text: ev.text.clone(),
            reinit,
            assign,
            stop: ev.stop,
            loc: ev.loc.clone(),
        };
        out.push((ev.name.clone(), event));
    }
    Ok(Table::new(out))
}

/// The flat comparisons on the layout, relabelled like the events' conditions.
fn relations(a: &mut Aliased, c: &Causal, relabel: &mut Relabel) -> Vec<ReducedRelation> {
    let arena = &mut a.flat.arena;
    let mut side = |e| relabel.event_side(arena, &a.aliases, &c.solution, e);
    a.flat
        .relations
        .iter()
        .map(|r| ReducedRelation {
            cmp: r.cmp,
            lhs: side(r.lhs),
            rhs: side(r.rhs),
            text: r.text.clone(),
            loc: r.loc.clone(),
        })
        .collect()
}

/// Start values that cannot be honoured.
fn warnings(a: &Aliased) -> Vec<Warning> {
    let mut out = Vec::new();
    for (v, var) in a.flat.vars.iter().enumerate() {
        let v = FlatVarId::from_index(v);
        let (r, _) = a.aliases.find(v);
        let state = a.is_state(r);
        if var.fixed == Some(true) && var.start.is_some() && !state {
            out.push(Warning::FixedStartIgnored {
                var: var.name.clone(),
                loc: var.loc.clone(),
            });
        }
        if var.fixed == Some(false) && state && r == v {
            out.push(Warning::FreeStateStart {
                var: var.name.clone(),
                loc: var.loc.clone(),
            });
        }
    }
    out
}

/// The start value of an alias set's representative: its own, else the first member's with a
/// fixed start, else any member's, else zero (signs applied).
fn start_of_set(arena: &mut ExprArena, vars: &[FlatVar], al: &Aliases, rep: FlatVarId) -> ExprId {
    if let Some(s) = vars[rep.index()].start {
        return s;
    }
    let mut best: Option<(bool, FlatVarId, f64)> = None;
    for v in (0..vars.len()).map(FlatVarId::from_index) {
        let (r, sign) = al.find(v);
        if r != rep || vars[v.index()].start.is_none() {
            continue;
        }
        let fixed = vars[v.index()].fixed == Some(true);
        if best.is_none_or(|(bf, _, _)| fixed && !bf) {
            best = Some((fixed, v, sign));
        }
    }
    match best {
        Some((_, v, sign)) => {
            let s = vars[v.index()].start.unwrap_or_else(|| arena.constant(0.0));
            if sign < 0.0 {
                arena.neg(s)
            } else {
                s
            }
        }
        None => arena.constant(0.0),
    }
}
