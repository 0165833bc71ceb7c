//! Component libraries defined in Rust, laid out by domain with the same file set in each
//! (`connectors`, `components`…). Every model file can use them without `uses`; a type defined
//! in a model file with the same name takes precedence.
//!
//! Depends only on `model` (and `expr`/`units` through it), never on the layers below.

pub mod contact;
pub mod multibody;
pub mod rotational;

use std::collections::BTreeSet;
use std::sync::OnceLock;

use crate::model::Library;

/// Adds every built-in connector and component type to `lib`, except names `lib` already defines.
pub fn add_builtins(lib: &mut Library) {
    let builtins = builtins();
    for (name, def) in &builtins.connectors {
        lib.connectors
            .entry(name.clone())
            .or_insert_with(|| def.clone());
    }
    for (name, def) in &builtins.components {
        lib.components
            .entry(name.clone())
            .or_insert_with(|| def.clone());
    }
}

/// The built-in library, built once per process (its definitions are shared, `Arc`s): building
/// it writes the equations of every multibody and contact component as text, a third of the
/// work of compiling a small model file.
pub fn builtins() -> &'static Library {
    static BUILTINS: OnceLock<Library> = OnceLock::new();
    BUILTINS.get_or_init(|| {
        let mut lib = Library::default();
        rotational::register(&mut lib);
        multibody::register(&mut lib);
        contact::register(&mut lib);
        lib
    })
}

/// Whether `lib` defines every component and connector type that component `root` reaches
/// (through its sub-components, connectors and `extends`, and the types in `extra`, such as
/// redeclarations), so that flattening it needs no built-in type. A model file that uses no
/// built-in component then compiles without them; any unknown name makes this `false`, and the
/// built-ins are added (flattening then reports what is still unknown).
pub fn is_self_contained<'a>(
    lib: &'a Library,
    root: &'a str,
    extra: impl IntoIterator<Item = &'a str>,
) -> bool {
    let mut todo: Vec<&str> = vec![root];
    todo.extend(extra);
    let mut seen = BTreeSet::new();
    while let Some(name) = todo.pop() {
        if !seen.insert(name) {
            continue;
        }
        let Some(def) = lib.components.get(name) else {
            return false;
        };
        if def
            .connectors
            .iter()
            .any(|c| !lib.connectors.contains_key(c.type_name.value.as_str()))
        {
            return false;
        }
        todo.extend(def.components.iter().map(|s| s.type_name.value.as_str()));
        todo.extend(def.extends.iter().map(|e| e.value.as_str()));
    }
    true
}
