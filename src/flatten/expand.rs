//! `extends`: a component type's effective declarations are those of its bases (in order, each
//! expanded first) followed by its own. A name declared twice is an error.

use std::collections::HashMap;
use std::sync::Arc;

use super::error::{suggest, FlattenError};
use crate::model::{ComponentDef, Library, Location};

/// How many levels of `extends` a component type may have (a type extending a type extending
/// ... ). Expansion recurses once per level; 64 is far beyond real models (the library's deepest
/// is 2) and keeps the stack small.
pub const MAX_EXTENDS_DEPTH: usize = 64;

/// Expands component types, caching each result (a type is expanded once per flattening).
pub struct Expander<'a> {
    library: &'a Library,
    cache: HashMap<String, Arc<ComponentDef>>,
}

impl<'a> Expander<'a> {
    /// An expander over `library`.
    pub fn new(library: &'a Library) -> Self {
        Self {
            library,
            cache: HashMap::new(),
        }
    }

    /// The library being expanded.
    pub fn library(&self) -> &'a Library {
        self.library
    }

    /// The effective definition of component type `name`, named at `loc`.
    pub fn expand(
        &mut self,
        name: &str,
        loc: &Location,
    ) -> Result<Arc<ComponentDef>, FlattenError> {
        let mut stack = Vec::new();
        self.expand_inner(name, loc, &mut stack)
    }

    fn expand_inner(
        &mut self,
        name: &str,
        loc: &Location,
        stack: &mut Vec<String>,
    ) -> Result<Arc<ComponentDef>, FlattenError> {
        if let Some(def) = self.cache.get(name) {
            return Ok(Arc::clone(def));
        }
        let Some(def) = self.library.components.get(name) else {
            return Err(FlattenError::UnknownType {
                loc: loc.clone(),
                kind: "component",
                name: name.to_string(),
                suggestion: suggest(name, self.library.components.keys().map(String::as_str)),
            });
        };
        if let Some(first) = stack.iter().position(|s| s == name) {
            let mut cycle = stack[first..].to_vec();
            cycle.push(name.to_string());
            return Err(FlattenError::ExtendsCycle {
                loc: loc.clone(),
                name: name.to_string(),
                cycle,
            });
        }
        if stack.len() >= MAX_EXTENDS_DEPTH {
            return Err(FlattenError::TooDeep {
                loc: loc.clone(),
                what: "`extends`",
                limit: MAX_EXTENDS_DEPTH,
                name: name.to_string(),
            });
        }
        if def.extends.is_empty() {
            check_unique(def)?;
            self.cache.insert(name.to_string(), Arc::clone(def));
            return Ok(Arc::clone(def));
        }
        stack.push(name.to_string());
        let mut merged = ComponentDef {
            extends: Vec::new(),
            ..ComponentDef::new(&def.name, &def.description)
        };
        merged.loc = def.loc.clone();
        for base in &def.extends {
            let b = self.expand_inner(&base.value, &base.loc, stack)?;
            merged.parameters.extend(b.parameters.iter().cloned());
            merged.variables.extend(b.variables.iter().cloned());
            merged.discrete.extend(b.discrete.iter().cloned());
            merged.connectors.extend(b.connectors.iter().cloned());
            merged.components.extend(b.components.iter().cloned());
            merged.equations.extend(b.equations.iter().cloned());
            merged.connections.extend(b.connections.iter().cloned());
            merged.events.extend(b.events.iter().cloned());
        }
        stack.pop();
        merged.parameters.extend(def.parameters.iter().cloned());
        merged.variables.extend(def.variables.iter().cloned());
        merged.discrete.extend(def.discrete.iter().cloned());
        merged.connectors.extend(def.connectors.iter().cloned());
        merged.components.extend(def.components.iter().cloned());
        merged.equations.extend(def.equations.iter().cloned());
        merged.connections.extend(def.connections.iter().cloned());
        merged.events.extend(def.events.iter().cloned());
        check_unique(&merged)?;
        let merged = Arc::new(merged);
        self.cache.insert(name.to_string(), Arc::clone(&merged));
        Ok(merged)
    }
}

/// Parameters, variables, connectors and sub-components share one name space per component.
fn check_unique(def: &ComponentDef) -> Result<(), FlattenError> {
    let mut seen: HashMap<&str, &Location> = HashMap::new();
    let names = def
        .parameters
        .iter()
        .map(|p| (p.name.as_str(), &p.loc))
        .chain(def.variables.iter().map(|v| (v.name.as_str(), &v.loc)))
        .chain(def.discrete.iter().map(|v| (v.name.as_str(), &v.loc)))
        .chain(def.connectors.iter().map(|c| (c.name.as_str(), &c.loc)))
        .chain(def.components.iter().map(|c| (c.name.as_str(), &c.loc)));
    for (name, loc) in names {
        if matches!(
            name,
            "time" | "pi" | "pre" | "and" | "or" | "not" | "true" | "false"
        ) {
            return Err(FlattenError::DuplicateName {
                loc: loc.clone(),
                name: name.to_string(),
                component: def.name.clone(),
                previous: Location::builtin("name (reserved)"),
            });
        }
        if let Some(prev) = seen.insert(name, loc) {
            return Err(FlattenError::DuplicateName {
                loc: loc.clone(),
                name: name.to_string(),
                component: def.name.clone(),
                previous: prev.clone(),
            });
        }
    }
    Ok(())
}
