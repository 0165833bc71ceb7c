//! Declaring the instance tree: every parameter, variable and connector of every instance gets
//! its flat (dotted) name; what must be parsed in a scope (values, equations, connections,
//! events) is queued with the scope it belongs to, for [`resolve`](super::resolve).

use std::collections::HashMap;
use std::sync::Arc;

use super::error::{suggest, FlattenError};
use super::expand::Expander;
use super::VarRole;
use crate::model::{
    ComponentDef, Connection, ConnectorDef, DiscreteKind, EventDef, Library, Location,
    Modification, Text, Value,
};
use crate::units::{parse_unit, Dimension};

/// How many levels of sub-components an instance tree may have (the top level is depth 0).
/// Instantiation recurses once per level; 64 is far beyond real models (the golfer's deepest
/// instance, a muscle's activation inside a joint drive inside the golfer, is at depth 3) and
/// keeps the stack small.
pub const MAX_INSTANCE_DEPTH: usize = 64;

/// A scope: the prefix of an instance's flat names (`"R1."`, `""` at the top) and a readable
/// description (`R1 (Resistor)`).
#[derive(Clone, Debug)]
pub struct Scope {
    /// Flat-name prefix, ending in `.` unless empty.
    pub prefix: String,
    /// For messages.
    pub describe: String,
}

/// A value to be read in a scope.
#[derive(Clone, Debug)]
pub struct PendingValue {
    /// The value.
    pub value: Value,
    /// Where names in it are looked up.
    pub scope: Scope,
}

/// A declared parameter or variable before its value is read.
#[derive(Clone, Debug)]
pub struct Declared {
    /// Flat name.
    pub name: String,
    /// Unit as written.
    pub unit: String,
    /// Dimension of the unit.
    pub dim: Dimension,
    /// Value (parameter) or start value (variable).
    pub value: Option<PendingValue>,
    /// Fixed flag (variables only).
    pub fixed: Option<bool>,
    /// Whether the value is final (parameters only): declared `final`, so no modification
    /// reached it and run-time overrides must refuse it.
    pub is_final: bool,
    /// Description.
    pub description: String,
    /// Connector role (variables only).
    pub role: VarRole,
    /// Where declared.
    pub loc: Location,
    /// Declared `output = true` (variables only).
    pub output: bool,
}

/// A declared discrete variable: its declaration (the start value as `value`) and its kind.
#[derive(Clone, Debug)]
pub struct DeclaredDiscrete {
    /// Flat name, unit, dimension, start value, description, location.
    pub decl: Declared,
    /// Boolean, Integer or Real.
    pub kind: DiscreteKind,
}

/// A connector instance.
#[derive(Clone, Debug)]
pub struct ConnectorInstance {
    /// Its type.
    pub def: Arc<ConnectorDef>,
    /// Flat indices of its potential variables, in declaration order.
    pub potentials: Vec<u32>,
    /// Flat indices of its flow variables.
    pub flows: Vec<u32>,
    /// Where declared.
    pub loc: Location,
}

/// A name known in the flat model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Entity {
    /// Variable index.
    Var(u32),
    /// Parameter index.
    Param(u32),
    /// Discrete variable index.
    Disc(u32),
    /// A connector (not usable in expressions).
    Connector,
    /// A sub-component instance (not usable in expressions).
    Instance,
}

/// Everything declared, with the text still to read.
#[derive(Debug, Default)]
pub struct Declarations {
    /// Top-level type name.
    pub root: String,
    /// Parameters.
    pub params: Vec<Declared>,
    /// Variables.
    pub vars: Vec<Declared>,
    /// Discrete variables.
    pub discrete: Vec<DeclaredDiscrete>,
    /// Flat name → entity.
    pub names: HashMap<String, Entity>,
    /// Connector instances by flat path.
    pub connectors: HashMap<String, ConnectorInstance>,
    /// Equations with their scope.
    pub equations: Vec<(Scope, Text)>,
    /// Connections with their scope and the names of that scope's own connectors.
    pub connections: Vec<(Scope, Connection)>,
    /// Events with their scope.
    pub events: Vec<(Scope, EventDef)>,
}

/// Declares the whole instance tree of `root`.
pub fn declare(
    library: &Library,
    root: &str,
    loc: &Location,
    redeclare: &[Redeclare],
) -> Result<Declarations, FlattenError> {
    let mut b = Builder {
        expander: Expander::new(library),
        out: Declarations {
            root: root.to_string(),
            ..Declarations::default()
        },
        redeclare: redeclare
            .iter()
            .map(|r| (r.path.clone(), (r.clone(), false)))
            .collect(),
        path: vec![(String::new(), root.to_string())],
    };
    let scope = Scope {
        prefix: String::new(),
        describe: root.to_string(),
    };
    b.instance(&scope, root, loc, Vec::new(), Vec::new())?;
    if let Some((r, _)) = b.redeclare.values().find(|(_, used)| !used) {
        return Err(FlattenError::BadRedeclare {
            loc: r.loc.clone(),
            path: r.path.clone(),
            root: root.to_string(),
        });
    }
    Ok(b.out)
}

/// Replaces the type of one sub-component instance (Modelica's `redeclare`): the instance at
/// dotted `path` below the top level gets component type `type_name` instead of the declared
/// one, keeping its parameter and start modifications. Used to swap models that share an
/// interface, such as aerodynamic coefficient sets.
#[derive(Clone, Debug)]
pub struct Redeclare {
    /// Dotted instance path (`ball`, `golfer.club`).
    pub path: String,
    /// The component type to use.
    pub type_name: String,
    /// Where the redeclaration was asked for.
    pub loc: Location,
}

/// A modification with the scope its value is written in.
#[derive(Clone)]
struct ScopedMod {
    name: String,
    loc: Location,
    value: PendingValue,
}

struct Builder<'a> {
    expander: Expander<'a>,
    out: Declarations,
    /// Redeclared instance paths, and whether each was found.
    redeclare: HashMap<String, (Redeclare, bool)>,
    /// The instances from the top down to the one being declared: (instance name, type); the
    /// top level has an empty name.
    path: Vec<(String, String)>,
}

impl Builder<'_> {
    fn instance(
        &mut self,
        scope: &Scope,
        type_name: &str,
        type_loc: &Location,
        param_mods: Vec<ScopedMod>,
        start_mods: Vec<ScopedMod>,
    ) -> Result<(), FlattenError> {
        let def = self.expander.expand(type_name, type_loc)?;
        check_modifications(
            scope,
            &def,
            &param_mods,
            "parameter",
            self.expander.library(),
        )?;
        check_modifications(
            scope,
            &def,
            &start_mods,
            "variable",
            self.expander.library(),
        )?;
        let find = |mods: &[ScopedMod], name: &str| {
            mods.iter()
                .find(|m| m.name == name)
                .map(|m| m.value.clone())
        };
        let own = |v: &Option<Value>| {
            v.clone().map(|value| PendingValue {
                value,
                scope: scope.clone(),
            })
        };
        for p in &def.parameters {
            let modified = param_mods.iter().find(|m| m.name == p.name);
            if let (true, Some(m)) = (p.is_final, modified) {
                return Err(FlattenError::FinalModified {
                    loc: m.loc.clone(),
                    name: format!("{}{}", scope.prefix, p.name),
                    declared: p.loc.clone(),
                });
            }
            if p.is_final && p.value.is_none() {
                return Err(FlattenError::FinalWithoutValue {
                    loc: p.loc.clone(),
                    name: format!("{}{}", scope.prefix, p.name),
                });
            }
            let value = modified.map(|m| m.value.clone()).or_else(|| own(&p.value));
            let mut d = declared(
                scope,
                &p.name,
                &p.unit,
                value,
                None,
                &p.description,
                VarRole::Internal,
                &p.loc,
            )?;
            d.is_final = p.is_final;
            let k = self.out.params.len() as u32;
            self.out.names.insert(d.name.clone(), Entity::Param(k));
            self.out.params.push(d);
        }
        for v in &def.variables {
            let start = find(&start_mods, &v.name).or_else(|| own(&v.start));
            let d = declared(
                scope,
                &v.name,
                &v.unit,
                start,
                v.fixed,
                &v.description,
                VarRole::Internal,
                &v.loc,
            )?;
            let d = Declared {
                output: v.output,
                ..d
            };
            self.push_var(d);
        }
        for v in &def.discrete {
            let start = find(&start_mods, &v.name).or_else(|| own(&v.start));
            let decl = declared(
                scope,
                &v.name,
                &v.unit,
                start,
                None,
                &v.description,
                VarRole::Internal,
                &v.loc,
            )?;
            let j = self.out.discrete.len() as u32;
            self.out.names.insert(decl.name.clone(), Entity::Disc(j));
            self.out
                .discrete
                .push(DeclaredDiscrete { decl, kind: v.kind });
        }
        for c in &def.connectors {
            let Some(cdef) = self.expander.library().connectors.get(&c.type_name.value) else {
                return Err(FlattenError::UnknownType {
                    loc: c.type_name.loc.clone(),
                    kind: "connector",
                    name: c.type_name.value.clone(),
                    suggestion: suggest(
                        &c.type_name.value,
                        self.expander
                            .library()
                            .connectors
                            .keys()
                            .map(String::as_str),
                    ),
                });
            };
            let path = format!("{}{}", scope.prefix, c.name);
            let inner = Scope {
                prefix: format!("{path}."),
                describe: scope.describe.clone(),
            };
            let mut inst = ConnectorInstance {
                def: Arc::clone(cdef),
                potentials: Vec::new(),
                flows: Vec::new(),
                loc: c.loc.clone(),
            };
            for (vars, role) in [
                (&cdef.potentials, VarRole::Potential),
                (&cdef.flows, VarRole::Flow),
            ] {
                for v in vars {
                    let key = format!("{}.{}", c.name, v.name);
                    let start = find(&start_mods, &key).or_else(|| {
                        v.start.clone().map(|value| PendingValue {
                            value,
                            scope: inner.clone(),
                        })
                    });
                    let d = declared(
                        &inner,
                        &v.name,
                        &v.unit,
                        start,
                        v.fixed,
                        &v.description,
                        role,
                        &v.loc,
                    )?;
                    let d = Declared {
                        output: v.output,
                        ..d
                    };
                    let i = self.push_var(d);
                    match role {
                        VarRole::Flow => inst.flows.push(i),
                        _ => inst.potentials.push(i),
                    }
                }
            }
            self.out.names.insert(path.clone(), Entity::Connector);
            self.out.connectors.insert(path, inst);
        }
        for sub in &def.components {
            let path = format!("{}{}", scope.prefix, sub.name);
            let (type_name, type_loc) = match self.redeclare.get_mut(&path) {
                Some((r, used)) => {
                    *used = true;
                    (r.type_name.clone(), r.loc.clone())
                }
                None => (sub.type_name.value.clone(), sub.type_name.loc.clone()),
            };
            let sub_scope = Scope {
                prefix: format!("{path}."),
                describe: format!("{path} ({type_name})"),
            };
            self.out
                .names
                .insert(format!("{}{}", scope.prefix, sub.name), Entity::Instance);
            let pass = |outer: &[ScopedMod], inner: &[Modification]| -> Vec<ScopedMod> {
                let dotted = format!("{}.", sub.name);
                let mut mods: Vec<ScopedMod> = outer
                    .iter()
                    .filter_map(|m| {
                        m.name.strip_prefix(&dotted).map(|rest| ScopedMod {
                            name: rest.to_string(),
                            ..m.clone()
                        })
                    })
                    .collect();
                for m in inner {
                    if !mods.iter().any(|o| o.name == m.name.value) {
                        mods.push(ScopedMod {
                            name: m.name.value.clone(),
                            loc: m.name.loc.clone(),
                            value: PendingValue {
                                value: m.value.clone(),
                                scope: scope.clone(),
                            },
                        });
                    }
                }
                mods
            };
            let pm = pass(&param_mods, &sub.parameters);
            let sm = pass(&start_mods, &sub.starts);
            self.enter(&sub.name, &type_name, &sub.loc, &path)?;
            self.instance(&sub_scope, &type_name, &type_loc, pm, sm)?;
            self.path.pop();
        }
        for eq in &def.equations {
            self.out.equations.push((scope.clone(), eq.clone()));
        }
        for c in &def.connections {
            self.out.connections.push((scope.clone(), c.clone()));
        }
        for e in &def.events {
            self.out.events.push((scope.clone(), e.clone()));
        }
        Ok(())
    }

    /// Pushes sub-component `name` of type `type_name` (declared at `loc`, flat path `flat`)
    /// onto the instance path, refusing a type that is already on it (an infinite tree) and a
    /// path past [`MAX_INSTANCE_DEPTH`].
    fn enter(
        &mut self,
        name: &str,
        type_name: &str,
        loc: &Location,
        flat: &str,
    ) -> Result<(), FlattenError> {
        if let Some(first) = self.path.iter().position(|(_, t)| t == type_name) {
            let cycle = self.path[first..]
                .iter()
                .chain(std::iter::once(&(name.to_string(), type_name.to_string())))
                .map(|(n, t)| match n.is_empty() {
                    true => t.clone(),
                    false => format!("{n} ({t})"),
                })
                .collect();
            return Err(FlattenError::InstanceCycle {
                loc: loc.clone(),
                name: type_name.to_string(),
                cycle,
            });
        }
        if self.path.len() > MAX_INSTANCE_DEPTH {
            return Err(FlattenError::TooDeep {
                loc: loc.clone(),
                what: "sub-components",
                limit: MAX_INSTANCE_DEPTH,
                name: flat.to_string(),
            });
        }
        self.path.push((name.to_string(), type_name.to_string()));
        Ok(())
    }

    fn push_var(&mut self, d: Declared) -> u32 {
        let i = self.out.vars.len() as u32;
        self.out.names.insert(d.name.clone(), Entity::Var(i));
        self.out.vars.push(d);
        i
    }
}

#[allow(clippy::too_many_arguments)]
fn declared(
    scope: &Scope,
    name: &str,
    unit: &str,
    value: Option<PendingValue>,
    fixed: Option<bool>,
    description: &str,
    role: VarRole,
    loc: &Location,
) -> Result<Declared, FlattenError> {
    let dim = parse_unit(unit)
        .map_err(|e| FlattenError::Unit {
            loc: loc.clone(),
            message: format!("unit of `{name}`: {e}"),
        })?
        .dim;
    Ok(Declared {
        name: format!("{}{}", scope.prefix, name),
        unit: unit.to_string(),
        dim,
        value,
        fixed,
        is_final: false,
        description: description.to_string(),
        role,
        loc: loc.clone(),
        output: false,
    })
}

/// Every modification must name something the instance has: a parameter (or, for starts, a
/// variable or connector variable) of its own, or something inside one of its sub-components
/// (checked when that one is instantiated).
fn check_modifications(
    scope: &Scope,
    def: &ComponentDef,
    mods: &[ScopedMod],
    what: &'static str,
    library: &Library,
) -> Result<(), FlattenError> {
    for m in mods {
        let head = m.name.split('.').next().unwrap_or("");
        let is_sub = def.components.iter().any(|c| c.name == head) && m.name.contains('.');
        let ok = is_sub
            || match what {
                "parameter" => def.parameters.iter().any(|p| p.name == m.name),
                _ => {
                    def.variables.iter().any(|v| v.name == m.name)
                        || def.discrete.iter().any(|v| v.name == m.name)
                        || def.connectors.iter().any(|c| {
                            library
                                .connectors
                                .get(&c.type_name.value)
                                .is_some_and(|cd| {
                                    cd.potentials
                                        .iter()
                                        .chain(&cd.flows)
                                        .any(|v| m.name == format!("{}.{}", c.name, v.name))
                                })
                        })
                }
            };
        if !ok {
            let candidates: Vec<&str> = match what {
                "parameter" => def.parameters.iter().map(|p| p.name.as_str()).collect(),
                _ => def.variables.iter().map(|v| v.name.as_str()).collect(),
            };
            return Err(FlattenError::BadModification {
                loc: m.loc.clone(),
                name: m.name.clone(),
                what,
                instance: format!("`{}` ({})", scope.prefix.trim_end_matches('.'), def.name),
                suggestion: suggest(&m.name, candidates),
            });
        }
    }
    Ok(())
}
