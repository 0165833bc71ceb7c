//! Reading text in its scope: parameter values, start values, equations and events become
//! expressions of the flat model's symbols, checked for dimensional consistency.

use std::cell::RefCell;
use std::collections::HashMap;

use super::connect::connection_equations;
use super::error::{suggest, FlattenError};
use super::instantiate::{Declarations, Entity, PendingValue, Scope};
use super::{
    EquationOrigin, FlatDiscrete, FlatEquation, FlatModel, FlatParam, FlatRelation, FlatVar, PreOf,
};
use crate::expr::diff::DiffError;
use crate::expr::parse::{parse_equation, parse_expr, ParseError, ParseErrorKind, Resolver, Span};
use crate::expr::Resolve;
use crate::expr::{display, ExprArena, ExprId, Symbol};
use crate::model::{DiscreteKind, Location, Text, Value};
use crate::units::{self, parse_quantity, Dim, Dimension, UnitError};

/// What a piece of text may refer to.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Allowed {
    /// Parameters only (values and start values).
    Parameters,
    /// Variables, discrete variables and parameters, `pre()` of discrete variables (equations).
    Everything,
    /// Everything, and `pre()` of continuous variables too (event conditions and actions).
    Events,
}

/// Name lookup for the parser, with the error that explains a failed lookup.
pub(super) struct Names<'a> {
    pub(super) decls: &'a Declarations,
    leaves: HashMap<&'a str, (Entity, ExprId)>,
    /// The `pre()` slots made so far: `Symbol::Disc(n_discrete + k)` is `pre[k]`.
    pre: RefCell<Vec<PreOf>>,
}

impl<'a> Names<'a> {
    pub(super) fn new(decls: &'a Declarations, arena: &mut ExprArena) -> Self {
        let mut leaves = HashMap::new();
        for (name, &entity) in &decls.names {
            let leaf = match entity {
                Entity::Var(i) => arena.var(i),
                Entity::Param(k) => arena.param(k),
                Entity::Disc(j) => arena.disc(j),
                Entity::Connector | Entity::Instance => continue,
            };
            leaves.insert(name.as_str(), (entity, leaf));
        }
        Self {
            decls,
            leaves,
            pre: RefCell::new(Vec::new()),
        }
    }

    /// The `pre()` slots, in `Symbol::Disc` order after the discrete variables.
    pub(super) fn pre_slots(&self) -> Vec<PreOf> {
        self.pre.borrow().clone()
    }

    /// The leaf of `pre(of)`, making its slot on first use.
    fn pre_leaf(&self, of: PreOf, arena: &mut ExprArena) -> ExprId {
        let mut pre = self.pre.borrow_mut();
        let k = pre.iter().position(|&p| p == of).unwrap_or_else(|| {
            pre.push(of);
            pre.len() - 1
        });
        arena.disc((self.decls.discrete.len() + k) as u32)
    }

    /// The flat name of a symbol, for messages.
    pub(super) fn symbol_name(&self, s: Symbol) -> String {
        let d = self.decls;
        match s {
            Symbol::Time => "time".into(),
            Symbol::Var(i) | Symbol::Der(i) => d.vars[i as usize].name.clone(),
            Symbol::Param(k) => d.params[k as usize].name.clone(),
            Symbol::Disc(j) => match d.discrete.get(j as usize) {
                Some(v) => v.decl.name.clone(),
                None => match self.pre.borrow().get(j as usize - d.discrete.len()) {
                    Some(PreOf::Discrete(k)) => {
                        format!("pre({})", d.discrete[*k as usize].decl.name)
                    }
                    Some(PreOf::Var(i)) => format!("pre({})", d.vars[*i as usize].name),
                    None => format!("pre#{j}"),
                },
            },
        }
    }

    /// The dimension of a symbol.
    pub(super) fn dim_of(&self, s: Symbol) -> Dimension {
        let d = self.decls;
        match s {
            Symbol::Time => Dimension::TIME,
            Symbol::Var(i) => d.vars[i as usize].dim,
            // Not asked by the checker (it derives der(v) from v), but defined for completeness.
            Symbol::Der(i) => d.vars[i as usize].dim.div(Dimension::TIME),
            Symbol::Param(k) => d.params[k as usize].dim,
            Symbol::Disc(j) => match d.discrete.get(j as usize) {
                Some(v) => v.decl.dim,
                None => match self.pre.borrow().get(j as usize - d.discrete.len()) {
                    Some(PreOf::Discrete(k)) => d.discrete[*k as usize].decl.dim,
                    Some(PreOf::Var(i)) => d.vars[*i as usize].dim,
                    None => Dimension::NONE,
                },
            },
        }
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
            Some(&(Entity::Var(_) | Entity::Disc(_), _)) if allowed == Allowed::Parameters => {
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

/// The parser's resolver for one text: names looked up in `scope`, the first failure kept as
/// the lookup's own error.
struct InScope<'r, 'n> {
    names: &'r Names<'n>,
    scope: &'r Scope,
    allowed: Allowed,
    text: &'r Text,
    context: &'r str,
    failure: Option<FlattenError>,
}

impl InScope<'_, '_> {
    fn fail(&mut self, e: FlattenError) -> String {
        let msg = e.to_string();
        self.failure.get_or_insert(e);
        msg
    }

    fn entity(&mut self, name: &str, span: Span) -> Result<(Entity, ExprId), String> {
        let loc = self.text.loc.shifted(span.start);
        let leaf = self
            .names
            .lookup(self.scope, name, self.allowed, loc, self.context)
            .map_err(|e| self.fail(e))?;
        let full = format!("{}{}", self.scope.prefix, name);
        let entity = self.names.decls.names.get(&full).copied();
        Ok((entity.unwrap_or(Entity::Instance), leaf))
    }

    fn misuse(&mut self, span: Span, name: &str, problem: String) -> String {
        let e = FlattenError::Discrete {
            loc: self.text.loc.shifted(span.start),
            name: name.to_string(),
            context: self.context.to_string(),
            problem,
        };
        self.fail(e)
    }
}

impl Resolve for InScope<'_, '_> {
    fn value(&mut self, name: &str, span: Span, _: &mut ExprArena) -> Result<ExprId, String> {
        self.entity(name, span).map(|(_, leaf)| leaf)
    }

    fn pre(&mut self, name: &str, span: Span, arena: &mut ExprArena) -> Result<ExprId, String> {
        let (entity, leaf) = self.entity(name, span)?;
        match entity {
            Entity::Disc(j) => Ok(self.names.pre_leaf(PreOf::Discrete(j), arena)),
            Entity::Var(i) if self.allowed == Allowed::Events => {
                Ok(self.names.pre_leaf(PreOf::Var(i), arena))
            }
            Entity::Var(_) => Err(self.misuse(
                span,
                name,
                "pre() of a continuous variable is only allowed in events (between events it \
                 equals the variable itself)"
                    .into(),
            )),
            // A parameter does not change at events.
            _ => Ok(leaf),
        }
    }

    fn truth(
        &mut self,
        name: &str,
        pre: bool,
        span: Span,
        arena: &mut ExprArena,
    ) -> Result<ExprId, String> {
        let (entity, leaf) = self.entity(name, span)?;
        let discrete = &self.names.decls.discrete;
        match entity {
            Entity::Disc(j) if discrete[j as usize].kind == DiscreteKind::Boolean => Ok(if pre {
                self.names.pre_leaf(PreOf::Discrete(j), arena)
            } else {
                leaf
            }),
            _ => Err(self.misuse(
                span,
                name,
                format!(
                    "`{name}` is not a Boolean discrete variable, so it cannot stand alone as a \
                     condition; compare it (`{name} > 0`) or declare it in `discrete` with \
                     type = \"Boolean\""
                ),
            )),
        }
    }
}

/// Parses text with `parse`, turning resolver failures into the lookup's own error and parser
/// failures into a located syntax error.
pub(super) fn parse_in_scope<T>(
    names: &Names<'_>,
    arena: &mut ExprArena,
    scope: &Scope,
    text: &Text,
    allowed: Allowed,
    context: &str,
    parse: impl FnOnce(&str, &mut ExprArena, &mut Resolver) -> Result<T, ParseError>,
) -> Result<T, FlattenError> {
    let mut resolve = InScope {
        names,
        scope,
        allowed,
        text,
        context,
        failure: None,
    };
    let result = parse(&text.text, arena, &mut resolve);
    result.map_err(|e| {
        resolve
            .failure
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
    let dims = SymbolDims { names: &names };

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
    let mut relations = Vec::new();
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
        dims.check(&arena, lhs, rhs, &text.loc, &context)?;
        let written = match scope.prefix.trim_end_matches('.') {
            "" => format!("equation `{}`", text.text),
            inst => format!("equation `{}` of {inst}", text.text),
        };
        FlatRelation::collect(&arena, &[lhs, rhs], &written, &text.loc, &mut relations);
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

    let discrete = decls
        .discrete
        .iter()
        .map(|d| {
            let v = &d.decl;
            let context = format!("the start value of `{}`", v.name);
            let start = match &v.value {
                Some(pending) => read_value(&names, &mut arena, &dims, pending, v.dim, &context)?,
                None => arena.constant(0.0),
            };
            Ok(FlatDiscrete {
                name: v.name.clone(),
                kind: d.kind,
                unit: v.unit.clone(),
                dim: v.dim,
                start,
                description: v.description.clone(),
                loc: v.loc.clone(),
            })
        })
        .collect::<Result<Vec<_>, FlattenError>>()?;
    let events = super::events::resolve_events(&names, &mut arena, &dims)?;
    for e in &events {
        let written = format!("event `{}` (when `{}`)", e.name, e.text);
        FlatRelation::collect(&arena, &[e.condition], &written, &e.loc, &mut relations);
    }
    let pre = names.pre_slots();

    Ok(FlatModel {
        name: decls.root.clone(),
        arena,
        vars,
        params,
        equations,
        events,
        discrete,
        pre,
        relations,
    })
}

/// Dimension checks of the flat symbols' expressions.
pub(super) struct SymbolDims<'n, 'd> {
    pub(super) names: &'n Names<'d>,
}

impl SymbolDims<'_, '_> {
    fn of(&self, s: Symbol) -> Dimension {
        self.names.dim_of(s)
    }

    /// Checks that `lhs` and `rhs` have the same dimension (an equation, a condition's sides, an
    /// action and its target).
    pub(super) fn check(
        &self,
        arena: &ExprArena,
        lhs: ExprId,
        rhs: ExprId,
        loc: &Location,
        context: &str,
    ) -> Result<(), FlattenError> {
        units::check_equation(arena, lhs, rhs, &|s| self.of(s)).map_err(|e| {
            FlattenError::Dimension {
                detail: e.to_string(),
                loc: loc.clone(),
                context: context.to_string(),
                term: display::to_text(arena, e.node, &|s| self.names.symbol_name(s)),
            }
        })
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
