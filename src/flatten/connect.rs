//! Connection equations. Within one component, connections that share a connector are merged
//! into connection sets; each set gives "potentials equal" and "flows sum to zero", where a flow
//! counts positive into a sub-component's connector (inside) and negative for the component's
//! own connector (outside), as in Modelica (specification 3.6, section 9.2). A connector that is
//! never connected as an inside connector gets `flow = 0` for each flow variable.

use std::collections::{BTreeMap, HashSet};

use super::error::{suggest, FlattenError};
use super::instantiate::{Declarations, Scope};
use super::{EquationOrigin, FlatEquation};
use crate::expr::ExprArena;
use crate::model::{Connection, Location};

/// One element of a connection set.
#[derive(Clone, Debug)]
struct End {
    path: String,
    outside: bool,
    loc: Location,
}

/// Builds every connection and unconnected-flow equation of the model.
pub fn connection_equations(
    decls: &Declarations,
    arena: &mut ExprArena,
) -> Result<Vec<FlatEquation>, FlattenError> {
    let mut by_scope: BTreeMap<&str, Vec<(&Scope, &Connection)>> = BTreeMap::new();
    for (scope, c) in &decls.connections {
        by_scope
            .entry(scope.prefix.as_str())
            .or_default()
            .push((scope, c));
    }
    let mut equations = Vec::new();
    let mut inside: HashSet<String> = HashSet::new();
    for conns in by_scope.values() {
        for set in connection_sets(decls, conns)? {
            for e in &set.ends {
                if !e.outside {
                    inside.insert(e.path.clone());
                }
            }
            set_equations(decls, arena, &set, &mut equations)?;
        }
    }
    let mut unconnected: Vec<&String> = decls
        .connectors
        .keys()
        .filter(|p| !inside.contains(*p))
        .collect();
    unconnected.sort();
    for path in unconnected {
        let c = &decls.connectors[path];
        for &f in &c.flows {
            let lhs = arena.var(f);
            let rhs = arena.constant(0.0);
            equations.push(FlatEquation {
                lhs,
                rhs,
                origin: EquationOrigin::Unconnected {
                    var: decls.vars[f as usize].name.clone(),
                },
                loc: c.loc.clone(),
            });
        }
    }
    Ok(equations)
}

struct ConnectionSet {
    ends: Vec<End>,
    loc: Location,
}

/// Merges the connections of one scope into disjoint sets (union by shared connector).
fn connection_sets(
    decls: &Declarations,
    conns: &[(&Scope, &Connection)],
) -> Result<Vec<ConnectionSet>, FlattenError> {
    let mut sets: Vec<ConnectionSet> = Vec::new();
    for (scope, c) in conns {
        let mut ends = Vec::new();
        for end in &c.ends {
            let path = format!("{}{}", scope.prefix, end.value);
            if !decls.connectors.contains_key(&path) {
                let visible: Vec<&str> = decls
                    .connectors
                    .keys()
                    .filter_map(|k| k.strip_prefix(scope.prefix.as_str()))
                    .collect();
                return Err(FlattenError::Connection {
                    loc: end.loc.clone(),
                    message: format!(
                        "`{}` is not a connector of {}{}",
                        end.value,
                        scope.describe,
                        suggest(&end.value, visible)
                            .map(|s| format!(" (did you mean `{s}`?)"))
                            .unwrap_or_default()
                    ),
                });
            }
            ends.push(End {
                path,
                outside: !end.value.contains('.'),
                loc: end.loc.clone(),
            });
        }
        // Merge every existing set that shares a connector with this connection.
        let mut merged = ConnectionSet {
            ends: Vec::new(),
            loc: c.loc.clone(),
        };
        let mut i = 0;
        while i < sets.len() {
            if sets[i]
                .ends
                .iter()
                .any(|e| ends.iter().any(|n| n.path == e.path))
            {
                let s = sets.swap_remove(i);
                merged.loc = s.loc.clone();
                merged.ends.extend(s.ends);
            } else {
                i += 1;
            }
        }
        for e in ends {
            if !merged.ends.iter().any(|m| m.path == e.path) {
                merged.ends.push(e);
            }
        }
        sets.push(merged);
    }
    Ok(sets)
}

fn set_equations(
    decls: &Declarations,
    arena: &mut ExprArena,
    set: &ConnectionSet,
    out: &mut Vec<FlatEquation>,
) -> Result<(), FlattenError> {
    let first = &decls.connectors[&set.ends[0].path];
    for e in &set.ends[1..] {
        let c = &decls.connectors[&e.path];
        if c.def.name != first.def.name {
            return Err(FlattenError::Connection {
                loc: e.loc.clone(),
                message: format!(
                    "cannot connect `{}` ({}) to `{}` ({}): connector types differ",
                    set.ends[0].path, first.def.name, e.path, c.def.name
                ),
            });
        }
    }
    let names: Vec<String> = set.ends.iter().map(|e| e.path.clone()).collect();
    for j in 0..first.potentials.len() {
        let v0 = arena.var(first.potentials[j]);
        for e in &set.ends[1..] {
            let vk = arena.var(decls.connectors[&e.path].potentials[j]);
            out.push(FlatEquation {
                lhs: v0,
                rhs: vk,
                origin: EquationOrigin::Connection {
                    set: names.clone(),
                    what: "potential",
                },
                loc: set.loc.clone(),
            });
        }
    }
    for j in 0..first.flows.len() {
        let mut terms = Vec::with_capacity(set.ends.len());
        for e in &set.ends {
            let f = arena.var(decls.connectors[&e.path].flows[j]);
            terms.push(if e.outside { arena.neg(f) } else { f });
        }
        let lhs = arena.sum(terms);
        let rhs = arena.constant(0.0);
        out.push(FlatEquation {
            lhs,
            rhs,
            origin: EquationOrigin::Connection {
                set: names.clone(),
                what: "flow",
            },
            loc: set.loc.clone(),
        });
    }
    Ok(())
}
