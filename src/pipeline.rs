//! The whole pipeline in one call: model file → flat model → reduced system → compiled model,
//! and the model files built into the binary.
//!
//! [`reduce_file_with`] is the one way from a file to a [`ReducedSystem`]: load the file (and
//! what it `uses`), add the definitions of any extra files, then the built-in Rust component
//! libraries, flatten the root with its redeclarations, reduce. [`compile_file_with`] adds the
//! compilation; [`compile_file`] and [`reduce_file`] are the same with only a root override.
//! The CLI, `golf::flight` and `golf::swing` all build their models through it, so an error
//! reads the same (file:line) whichever path found it.

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::eval::{default_backend, Backend, EvalError};
use crate::flatten::{flatten_with, FlattenError, Redeclare};
use crate::format::{FormatError, Loader, ModelFile};
use crate::model::Location;
use crate::reduce::{reduce, ReduceError, ReduceOptions, ReducedSystem};
use crate::sim::CompiledModel;

/// Any failure between a model file and a compiled model.
#[derive(Debug, Error)]
pub enum Error {
    /// Reading the file.
    #[error(transparent)]
    Format(#[from] FormatError),
    /// Flattening.
    #[error(transparent)]
    Flatten(#[from] FlattenError),
    /// Structural analysis.
    #[error(transparent)]
    Reduce(#[from] ReduceError),
    /// Compiling the evaluator.
    #[error(transparent)]
    Eval(#[from] EvalError),
}

/// What to build from a model file.
#[derive(Clone, Debug, Default)]
pub struct CompileOptions {
    /// The component type to instantiate (default: the file's `model` key).
    pub root: Option<String>,
    /// Sub-component instances given another type.
    pub redeclare: Vec<Redeclare>,
    /// Further model files whose definitions join the library after the main file's, winning
    /// over same-named ones (a club file replacing the golfer's club type, say).
    pub extra_files: Vec<PathBuf>,
    /// Structural reduction options (default: the file's `[simulation] solve_explicit`, on
    /// when the file does not say).
    pub reduce: Option<ReduceOptions>,
    /// Which code evaluates the compiled model (default: the process default,
    /// [`eval::default_backend`](crate::eval::default_backend), when the model is compiled):
    /// one process can hold models compiled to machine code and models run by the interpreter.
    pub backend: Option<Backend>,
}

impl CompileOptions {
    /// Only a root override.
    pub fn with_root(root: Option<&str>) -> Self {
        Self {
            root: root.map(str::to_string),
            ..Self::default()
        }
    }
}

/// Reads `path` and reduces its model as `opts` says (see the module docs).
pub fn reduce_file_with(
    loader: &Loader,
    path: &Path,
    opts: &CompileOptions,
) -> Result<(ModelFile, ReducedSystem), Error> {
    let file = loader.load(path)?;
    let (name, loc) = match (opts.root.as_deref(), &file.root) {
        (Some(r), _) => (r.to_string(), Location::builtin("--model")),
        (None, Some(r)) => (r.value.clone(), r.loc.clone()),
        (None, None) => {
            return Err(FlattenError::NoRoot {
                available: file.library.components.keys().cloned().collect(),
            }
            .into())
        }
    };
    let mut library = file.library.clone();
    for extra in &opts.extra_files {
        let extra = loader.load(extra)?;
        library.connectors.extend(extra.library.connectors);
        library.components.extend(extra.library.components);
    }
    let redeclared = opts.redeclare.iter().map(|r| r.type_name.as_str());
    if !crate::library::is_self_contained(&library, &name, redeclared) {
        crate::library::add_builtins(&mut library);
    }
    let flat = flatten_with(&library, &name, &loc, &opts.redeclare)?;
    let reduce_opts = opts.reduce.unwrap_or(ReduceOptions {
        solve_explicit: file.simulation.solve_explicit.unwrap_or(true),
    });
    let reduced = reduce(flat, reduce_opts)?;
    Ok((file, reduced))
}

/// Reads, reduces and compiles `path` as `opts` says.
pub fn compile_file_with(
    loader: &Loader,
    path: &Path,
    opts: &CompileOptions,
) -> Result<(ModelFile, CompiledModel), Error> {
    let (file, reduced) = reduce_file_with(loader, path, opts)?;
    let backend = opts.backend.unwrap_or_else(default_backend);
    Ok((file, CompiledModel::compile_with_backend(reduced, backend)?))
}

/// Reads `path` and reduces its model (`root` overrides the file's `model` key).
pub fn reduce_file(
    loader: &Loader,
    path: &Path,
    root: Option<&str>,
) -> Result<(ModelFile, ReducedSystem), Error> {
    reduce_file_with(loader, path, &CompileOptions::with_root(root))
}

/// Reads, reduces and compiles `path` (`root` overrides the file's `model` key).
pub fn compile_file(
    loader: &Loader,
    path: &Path,
    root: Option<&str>,
) -> Result<(ModelFile, CompiledModel), Error> {
    compile_file_with(loader, path, &CompileOptions::with_root(root))
}

/// A model file built into the binary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BuiltinModel {
    /// The path it is read under: `<built-in>/` and its path in the repository, so that a
    /// `uses` entry relative to it finds its neighbours and errors say where it comes from.
    pub path: &'static str,
    /// Its text.
    pub text: &'static str,
}

/// One table entry from a repository path: the `<built-in>/` name and the embedded text can
/// not disagree.
macro_rules! builtin {
    ($path:literal) => {
        BuiltinModel {
            path: concat!("<built-in>/", $path),
            text: include_str!(concat!("../", $path)),
        }
    };
}

/// The RLC circuit, the default of `fairway simulate` and `fairway check`.
pub const RLC: BuiltinModel = builtin!("models/reference/rlc.toml");
/// The electrical library the RLC circuit uses.
pub const ELECTRICAL: BuiltinModel = builtin!("models/library/electrical.toml");
/// The ball-flight model of `golf::flight`.
pub const FLIGHT: BuiltinModel = builtin!("models/golf/flight.toml");
/// The aerodynamic ball models the flight model uses.
pub const AERO: BuiltinModel = builtin!("models/library/aero.toml");
/// The atmosphere the flight model uses.
pub const ATMOSPHERE: BuiltinModel = builtin!("models/library/atmosphere.toml");
/// The 6-DOF golfer of `golf::swing`.
pub const GOLFER: BuiltinModel = builtin!("models/golf/golfer.toml");
/// The golfer's default club.
pub const CLUB_RIGID: BuiltinModel = builtin!("models/golf/club_rigid.toml");
/// The flexible club (`fairway swing --club models/golf/club_flexible.toml`).
pub const CLUB_FLEXIBLE: BuiltinModel = builtin!("models/golf/club_flexible.toml");
/// The golfer with a ball in volumetric contact with the face: the drive's impact model.
pub const DRIVE_IMPACT: BuiltinModel = builtin!("models/golf/drive_impact.toml");
/// The actuators (torque generators) the golfer uses.
pub const ACTUATORS: BuiltinModel = builtin!("models/library/actuators.toml");

/// Every model file built into the binary, each once.
pub const BUILTIN_MODELS: [BuiltinModel; 10] = [
    RLC,
    ELECTRICAL,
    FLIGHT,
    AERO,
    ATMOSPHERE,
    GOLFER,
    CLUB_RIGID,
    CLUB_FLEXIBLE,
    DRIVE_IMPACT,
    ACTUATORS,
];

/// A loader that reads the disk and knows every file of [`BUILTIN_MODELS`].
pub fn builtin_loader() -> Loader {
    BUILTIN_MODELS
        .iter()
        .fold(Loader::new(), |l, m| l.embed(m.path, m.text))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every `uses` of a built-in file resolves to another built-in file, and every built-in
    /// file loads.
    #[test]
    fn every_builtin_model_loads_from_the_table_alone() {
        let loader = builtin_loader();
        for m in BUILTIN_MODELS {
            assert!(m.path.starts_with("<built-in>/models/"), "{}", m.path);
            if let Err(e) = loader.load(Path::new(m.path)) {
                panic!("{}: {e}", m.path);
            }
        }
        let mut paths: Vec<_> = BUILTIN_MODELS.iter().map(|m| m.path).collect();
        paths.sort_unstable();
        paths.dedup();
        assert_eq!(paths.len(), BUILTIN_MODELS.len());
    }
}
