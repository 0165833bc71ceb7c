//! Reading text in its scope: parameter values, start values, equations and events become
//! expressions of the flat model's symbols, checked for dimensional consistency.

use std::cell::RefCell;
use std::collections::HashMap;

use super::connect::connection_equations;
use super::error::{suggest, FlattenError};
use super::instantiate::{Declarations, Entity, PendingValue, Scope};
use super::{EquationOrigin, FlatEquation, FlatEvent, FlatModel, FlatParam, FlatVar};
use crate::expr::diff::DiffError;
use crate::expr::parse::{
    parse_condition, parse_equation, parse_expr, ParseError, ParseErrorKind, Resolver, Span,
};
use crate::expr::{display, ExprArena, ExprId, Symbol};
use crate::model::{Location, Text, Value};
use crate::units::{self, parse_quantity, Dim, Dimension, UnitError};

/// What a piece of text may refer to.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Allowed {
    /// Parameters only (values and start values).
    Parameters,
    /// Variables and parameters (equations, events).
    Everything,
}

/// Name lookup for the parser, with the error that explains a failed lookup.
struct Names<'a> {
    decls: &'a Declarations,
    leaves: HashMap<&'a str, (Entity, ExprId)>,
}

impl<'a> Names<'a> {
    fn new(decls: &'a Declarations, arena: &mut ExprArena) -> Self {
        let mut leaves = HashMap::new();
        for (name, &entity) in &decls.names {
            let leaf = match entity {
                Entity::Var(i) => arena.var(i),
                Entity::Param(k) => arena.param(k),
                Entity::Connector | Entity::Instance => continue,
            };
            leaves.insert(name.as_str(), (entity, leaf));
        }
        Self { decls, leaves }
    }

    /// Resolves `name` written in `scope`; on failure returns the error to report.
    fn lookup(
        &self,
        scope: &Scope,
        name: &str,
        allowed: Allowed,
        loc: Location,
        context: &str,
    ) -> Result<ExprId, FlattenError> {
        let full = format!("{}{}", scope.prefix, name);
        match self.leaves.get(full.as_str()) {
            Some(&(Entity::Var(_), _)) if allowed == Allowed::Parameters => {
                Err(FlattenError::NotAParameter {
                    loc,
                    name: name.to_string(),
                    context: context.to_string(),
                })
            }
            Some(&(_, leaf)) => Ok(leaf),
            None => {
                let what = self.decls.names.get(full.as_str());
                let context = match what {
                    Some(Entity::Connector) => format!(
                        "{context}: `{name}` is a connector; name one of its variables ({})",
                        self.connector_vars(&full)
                    ),
                    Some(Entity::Instance) => {
                        format!("{context}: `{name}` is a component, not a variable")
                    }
                    _ => context.to_string(),
                };
                let visible = self
                    .leaves
                    .keys()
                    .filter_map(|k| k.strip_prefix(scope.prefix.as_str()));
                Err(FlattenError::UnknownName {
                    loc,
                    name: name.to_string(),
                    context,
                    suggestion: suggest(name, visible),
                })
            }
        }
    }

    fn connector_vars(&self, path: &str) -> String {
        let Some(c) = self.decls.connectors.get(path) else {
            return String::new();
        };
        c.potentials
            .iter()
            .chain(&c.flows)
            .map(|&i| {
                let n = &self.decls.vars[i as usize].name;
                n.rsplit_once('.')
                    .map_or(n.as_str(), |(_, v)| v)
                    .to_string()
            })
            .map(|v| format!("{}.{v}", path.rsplit_once('.').map_or(path, |(_, c)| c)))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Parses text with `parse`, turning resolver failures into the lookup's own error and parser
/// failures into a located syntax error.
fn parse_in_scope<T>(
    names: &Names<'_>,
    arena: &mut ExprArena,
    scope: &Scope,
    text: &Text,
    allowed: Allowed,
    context: &str,
    parse: impl FnOnce(&str, &mut ExprArena, &mut Resolver) -> Result<T, ParseError>,
) -> Result<T, FlattenError> {
    let failure: RefCell<Option<FlattenError>> = RefCell::new(None);
    let mut resolve = |name: &str, span: Span, _: &mut ExprArena| -> Result<ExprId, String> {
        names
            .lookup(scope, name, allowed, text.loc.shifted(span.start), context)
            .map_err(|e| {
                let msg = e.to_string();
                failure.borrow_mut().get_or_insert(e);
                msg
            })
    };
    let result = parse(&text.text, arena, &mut resolve);
    result.map_err(|e| {
        failure
            .borrow_mut()
            .take()
            .unwrap_or_else(|| FlattenError::Syntax {
                loc: text.loc.shifted(e.span.start),
                message: syntax_message(names, &e.kind),
                context: context.to_string(),
            })
    })
}

/// The parser's message without its byte offsets (the location already says where), and with
/// variable names instead of internal indices.
fn syntax_message(names: &Names<'_>, kind: &ParseErrorKind) -> String {
    match kind {
        ParseErrorKind::Derivative(DiffError::SecondDerivative { var }) => {
            let name = names
                .decls
                .vars
                .get(*var as usize)
                .map_or("?", |v| v.name.as_str());
            format!(
                "der() of an expression that already contains der({name}): second derivatives are not supported; introduce a variable for der({name})"
            )
        }
        other => other.to_string(),
    }
}

/// Reads every pending text of `decls` into the flat model.
pub fn resolve(decls: Declarations) -> Result<FlatModel, FlattenError> {
    let mut arena = ExprArena::new();
    let names = Names::new(&decls, &mut arena);
    let dims = SymbolDims {
        vars: decls.vars.iter().map(|v| v.dim).collect(),
        params: decls.params.iter().map(|p| p.dim).collect(),
    };

    let mut params = Vec::with_capacity(decls.params.len());
    for p in &decls.params {
        let context = format!("the value of parameter `{}`", p.name);
        let Some(pending) = &p.value else {
            return Err(FlattenError::MissingValue {
                loc: p.loc.clone(),
                name: p.name.clone(),
            });
        };
        let value = read_value(&names, &mut arena, &dims, pending, p.dim, &context)?;
        params.push(FlatParam {
            name: p.name.clone(),
            unit: p.unit.clone(),
            dim: p.dim,
            value,
            is_final: p.is_final,
            description: p.description.clone(),
            loc: p.loc.clone(),
        });
    }
    check_parameter_cycles(&arena, &params)?;

    let mut vars = Vec::with_capacity(decls.vars.len());
    for v in &decls.vars {
        let context = format!("the start value of `{}`", v.name);
        let start = v
            .value
            .as_ref()
            .map(|pending| read_value(&names, &mut arena, &dims, pending, v.dim, &context))
            .transpose()?;
        vars.push(FlatVar {
            name: v.name.clone(),
            unit: v.unit.clone(),
            dim: v.dim,
            start,
            fixed: v.fixed,
            description: v.description.clone(),
            role: v.role,
            loc: v.loc.clone(),
            output: v.output,
        });
    }

    let mut equations = Vec::new();
    for (scope, text) in &decls.equations {
        let context = format!("equation `{}` of {}", text.text, scope.describe);
        let (lhs, rhs) = parse_in_scope(
            &names,
            &mut arena,
            scope,
            text,
            Allowed::Everything,
            &context,
            |t, a, r| parse_equation(t, a, r),
        )?;
        dims.check(&arena, lhs, rhs, &text.loc, &context, &decls)?;
        equations.push(FlatEquation {
            lhs,
            rhs,
            origin: EquationOrigin::Declared {
                text: text.text.clone(),
                instance: scope.prefix.trim_end_matches('.').to_string(),
            },
            loc: text.loc.clone(),
        });
    }
    equations.extend(connection_equations(&decls, &mut arena)?);

    let mut events = Vec::new();
    for (scope, e) in &decls.events {
        let context = format!(
            "event condition `{}` of {}",
            e.condition.text, scope.describe
        );
        let (cmp, lhs, rhs) = parse_in_scope(
            &names,
            &mut arena,
            scope,
            &e.condition,
            Allowed::Everything,
            &context,
            |t, a, r| parse_condition(t, a, r),
        )?;
        dims.check(&arena, lhs, rhs, &e.condition.loc, &context, &decls)?;
        let mut reinit = Vec::new();
        for (target, value) in &e.reinit {
            let full = format!("{}{}", scope.prefix, target.value);
            let Some(&Entity::Var(i)) = decls.names.get(&full) else {
                return Err(FlattenError::BadReinit {
                    loc: target.loc.clone(),
                    name: target.value.clone(),
                    instance: scope.describe.clone(),
                });
            };
            let context = format!("reinit of `{}` in {}", target.value, scope.describe);
            let expr = parse_in_scope(
                &names,
                &mut arena,
                scope,
                value,
                Allowed::Everything,
                &context,
                |t, a, r| parse_expr(t, a, r),
            )?;
            let target_leaf = arena.var(i);
            dims.check(&arena, target_leaf, expr, &value.loc, &context, &decls)?;
            reinit.push((i, expr));
        }
        let name = e.name.clone().unwrap_or_else(|| {
            let inst = scope.prefix.trim_end_matches('.');
            if inst.is_empty() {
                e.condition.text.clone()
            } else {
                format!("{inst}: {}", e.condition.text)
            }
        });
        events.push(FlatEvent {
            name,
            cmp,
            lhs,
            rhs,
            reinit,
            stop: e.stop,
            loc: e.loc.clone(),
        });
    }

    Ok(FlatModel {
        name: decls.root.clone(),
        arena,
        vars,
        params,
        equations,
        events,
    })
}

/// Dimensions of the flat symbols, for checking.
struct SymbolDims {
    vars: Vec<Dimension>,
    params: Vec<Dimension>,
}

impl SymbolDims {
    fn of(&self, s: Symbol) -> Dimension {
        match s {
            Symbol::Time => Dimension::TIME,
            Symbol::Var(i) => self.vars[i as usize],
            // Not asked by the checker (it derives der(v) from v), but defined for completeness.
            Symbol::Der(i) => self.vars[i as usize].div(Dimension::TIME),
            Symbol::Param(k) => self.params[k as usize],
        }
    }

    fn check(
        &self,
        arena: &ExprArena,
        lhs: ExprId,
        rhs: ExprId,
        loc: &Location,
        context: &str,
        decls: &Declarations,
    ) -> Result<(), FlattenError> {
        units::check_equation(arena, lhs, rhs, &|s| self.of(s)).map_err(|e| {
            FlattenError::Dimension {
                detail: e.to_string(),
                loc: loc.clone(),
                context: context.to_string(),
                term: display::to_text(arena, e.node, &|s| symbol_name(decls, s)),
            }
        })
    }
}

/// The flat name of a symbol, for messages.
pub(crate) fn symbol_name(decls: &Declarations, s: Symbol) -> String {
    match s {
        Symbol::Time => "time".into(),
        Symbol::Var(i) | Symbol::Der(i) => decls.vars[i as usize].name.clone(),
        Symbol::Param(k) => decls.params[k as usize].name.clone(),
    }
}

/// A value: a number (SI), a quantity with a unit (converted, its dimension checked), or an
/// expression of parameters (its dimension checked).
fn read_value(
    names: &Names<'_>,
    arena: &mut ExprArena,
    dims: &SymbolDims,
    pending: &PendingValue,
    dim: Dimension,
    context: &str,
) -> Result<ExprId, FlattenError> {
    let text = match &pending.value {
        Value::Number(x) => return Ok(arena.constant(*x)),
        Value::Text(t) => t,
    };
    match parse_quantity(&text.text) {
        Ok(q) => {
            if q.had_unit && q.dim != dim {
                return Err(FlattenError::Unit {
                    loc: text.loc.clone(),
                    message: format!(
                        "{context}: `{}` has dimension {}, but the declared unit has {}",
                        text.text, q.dim, dim
                    ),
                });
            }
            return Ok(arena.constant(q.si_value));
        }
        // "3 kgg": a number followed by an unknown unit is a unit typo, not an expression.
        Err(e @ UnitError::UnknownUnit { .. }) if !looks_like_expression(&text.text) => {
            return Err(FlattenError::Unit {
                loc: text.loc.clone(),
                message: format!("{context}: {e}"),
            });
        }
        Err(_) => {}
    }
    let expr = parse_in_scope(
        names,
        arena,
        &pending.scope,
        text,
        Allowed::Parameters,
        context,
        |t, a, r| parse_expr(t, a, r),
    )?;
    match units::infer(arena, expr, &|s| dims.of(s)) {
        Ok(Dim::Known(found)) if found != dim => Err(FlattenError::Unit {
            loc: text.loc.clone(),
            message: format!(
                "{context}: `{}` has dimension {found}, but the declared unit has {dim}",
                text.text
            ),
        }),
        Ok(_) => Ok(expr),
        Err(e) => Err(FlattenError::Dimension {
            detail: e.to_string(),
            loc: text.loc.clone(),
            context: context.to_string(),
            term: text.text.clone(),
        }),
    }
}

/// Whether text contains operators or calls beyond a `number unit` quantity.
fn looks_like_expression(text: &str) -> bool {
    text.contains(['(', '+', ')']) || text.split_whitespace().count() > 2
}

/// Parameter values may refer to other parameters, but not in a circle.
fn check_parameter_cycles(arena: &ExprArena, params: &[FlatParam]) -> Result<(), FlattenError> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        Active,
        Done,
    }
    let deps: Vec<Vec<u32>> = params
        .iter()
        .map(|p| {
            arena
                .symbols(p.value)
                .into_iter()
                .filter_map(|s| match s {
                    Symbol::Param(k) => Some(k),
                    _ => None,
                })
                .collect()
        })
        .collect();
    let mut mark = vec![Mark::New; params.len()];
    for start in 0..params.len() {
        if mark[start] != Mark::New {
            continue;
        }
        // Iterative DFS keeping the path, so a cycle can be named.
        let mut path: Vec<(usize, usize)> = vec![(start, 0)];
        mark[start] = Mark::Active;
        while let Some(&mut (node, ref mut next)) = path.last_mut() {
            if let Some(&dep) = deps[node].get(*next) {
                *next += 1;
                let dep = dep as usize;
                match mark[dep] {
                    Mark::New => {
                        mark[dep] = Mark::Active;
                        path.push((dep, 0));
                    }
                    Mark::Active => {
                        let from = path.iter().position(|&(n, _)| n == dep).unwrap_or(0);
                        let mut names: Vec<String> = path[from..]
                            .iter()
                            .map(|&(n, _)| params[n].name.clone())
                            .collect();
                        names.push(params[dep].name.clone());
                        return Err(FlattenError::ParameterCycle {
                            loc: params[dep].loc.clone(),
                            names,
                        });
                    }
                    Mark::Done => {}
                }
            } else {
                mark[node] = Mark::Done;
                path.pop();
            }
        }
    }
    Ok(())
}
