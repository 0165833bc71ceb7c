//! Events (`when` clauses): the condition becomes its truth value (comparisons, Booleans,
//! `and`/`or`/`not`, lowered into event-guarded `if`s by the parser), `reinit` targets must be
//! variables (the reducer checks they are states), `assign` targets discrete variables, and
//! every right-hand side is read in the event's scope, where `pre()` of any variable is allowed.

use super::error::FlattenError;
use super::instantiate::{Entity, Scope};
use super::resolve::{parse_in_scope, Allowed, Names, SymbolDims};
use super::FlatEvent;
use crate::expr::parse::{parse_condition_value, parse_expr, Resolver};
use crate::expr::{ExprArena, ExprId};
use crate::model::{DiscreteKind, EventDef, Located, Text};

/// Reads every queued event of the declarations behind `names`.
pub(super) fn resolve_events(
    names: &Names<'_>,
    arena: &mut ExprArena,
    dims: &SymbolDims<'_, '_>,
) -> Result<Vec<FlatEvent>, FlattenError> {
    let mut events = Vec::with_capacity(names.decls.events.len());
    for (scope, e) in &names.decls.events {
        events.push(resolve_event(names, arena, dims, scope, e)?);
    }
    Ok(events)
}

fn resolve_event(
    names: &Names<'_>,
    arena: &mut ExprArena,
    dims: &SymbolDims<'_, '_>,
    scope: &Scope,
    e: &EventDef,
) -> Result<FlatEvent, FlattenError> {
    let context = format!(
        "event condition `{}` of {}",
        e.condition.text, scope.describe
    );
    let condition = read(
        names,
        arena,
        scope,
        &e.condition,
        &context,
        Reading::Condition,
    )?;
    // The truth value is a pure number; checking it against one checks every comparison in it.
    let one = arena.constant(1.0);
    dims.check(arena, condition, one, &e.condition.loc, &context)?;
    let mut reinit = Vec::with_capacity(e.reinit.len());
    for (target, value) in &e.reinit {
        let Some(Entity::Var(i)) = target_entity(names, scope, target) else {
            return Err(FlattenError::BadReinit {
                loc: target.loc.clone(),
                name: target.value.clone(),
                instance: scope.describe.clone(),
            });
        };
        let context = format!("reinit of `{}` in {}", target.value, scope.describe);
        let expr = read(names, arena, scope, value, &context, Reading::Value)?;
        let target_leaf = arena.var(i);
        dims.check(arena, target_leaf, expr, &value.loc, &context)?;
        reinit.push((i, expr));
    }
    let mut assign = Vec::with_capacity(e.assign.len());
    for (target, value) in &e.assign {
        let context = format!("assignment to `{}` in {}", target.value, scope.describe);
        let Some(Entity::Disc(j)) = target_entity(names, scope, target) else {
            return Err(FlattenError::Discrete {
                loc: target.loc.clone(),
                name: target.value.clone(),
                context,
                problem: format!(
                    "`{}` is not a discrete variable of {}; `assign` sets variables declared in \
                     `discrete` (a state is changed by `reinit`)",
                    target.value, scope.describe
                ),
            });
        };
        let expr = if names.decls.discrete[j as usize].kind == DiscreteKind::Boolean {
            read(names, arena, scope, value, &context, Reading::Condition)?
        } else {
            read(names, arena, scope, value, &context, Reading::Value)?
        };
        let target_leaf = arena.disc(j);
        dims.check(arena, target_leaf, expr, &value.loc, &context)?;
        assign.push((j, expr));
    }
    let name = e.name.clone().unwrap_or_else(|| {
        let inst = scope.prefix.trim_end_matches('.');
        if inst.is_empty() {
            e.condition.text.clone()
        } else {
            format!("{inst}: {}", e.condition.text)
        }
    });
    Ok(FlatEvent {
        name,
        condition,
        text: e.condition.text.clone(),
        reinit,
        assign,
        stop: e.stop,
        loc: e.loc.clone(),
    })
}

/// What a text of an event is.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Reading {
    /// A condition, read as its truth value (1 where it holds, 0 elsewhere).
    Condition,
    /// An action's right-hand side.
    Value,
}

/// Reads a text of an event in the event's scope.
fn read(
    names: &Names<'_>,
    arena: &mut ExprArena,
    scope: &Scope,
    text: &Text,
    context: &str,
    reading: Reading,
) -> Result<ExprId, FlattenError> {
    let parse = |t: &str, a: &mut ExprArena, r: &mut Resolver| match reading {
        Reading::Condition => parse_condition_value(t, a, r),
        Reading::Value => parse_expr(t, a, r),
    };
    parse_in_scope(names, arena, scope, text, Allowed::Events, context, parse)
}

/// What an action's target names in the event's scope.
fn target_entity(names: &Names<'_>, scope: &Scope, target: &Located<String>) -> Option<Entity> {
    let full = format!("{}{}", scope.prefix, target.value);
    names.decls.names.get(&full).copied()
}
