//! The whole pipeline in one call: model file → flat model → reduced system → compiled model.

use std::path::Path;

use thiserror::Error;

use crate::eval::EvalError;
use crate::flatten::{flatten_with, FlattenError, Redeclare};
use crate::format::{FormatError, Loader, ModelFile};
use crate::model::Location;
use crate::reduce::{reduce, ReduceError, ReduceOptions, ReducedSystem};
use crate::sim::{CompiledModel, SimError};

/// Any failure between a model file and a result.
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
    /// Simulating.
    #[error(transparent)]
    Sim(#[from] SimError),
}

/// What to build from a model file.
#[derive(Clone, Debug, Default)]
pub struct CompileOptions {
    /// The component type to instantiate (default: the file's `model` key).
    pub root: Option<String>,
    /// Sub-component instances given another type.
    pub redeclare: Vec<Redeclare>,
}

/// Reads `path` and reduces its model (`root` overrides the file's `model` key).
pub fn reduce_file(
    loader: &Loader,
    path: &Path,
    root: Option<&str>,
) -> Result<(ModelFile, ReducedSystem), Error> {
    reduce_file_with(
        loader,
        path,
        &CompileOptions {
            root: root.map(str::to_string),
            ..CompileOptions::default()
        },
    )
}

/// Reads `path` and reduces its model as `opts` says.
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
    crate::library::add_builtins(&mut library);
    let flat = flatten_with(&library, &name, &loc, &opts.redeclare)?;
    let opts = ReduceOptions {
        solve_explicit: file.simulation.solve_explicit.unwrap_or(true),
    };
    let reduced = reduce(flat, opts)?;
    Ok((file, reduced))
}

/// Reads, reduces and compiles `path`.
pub fn compile_file(
    loader: &Loader,
    path: &Path,
    root: Option<&str>,
) -> Result<(ModelFile, CompiledModel), Error> {
    let (file, reduced) = reduce_file(loader, path, root)?;
    Ok((file, CompiledModel::compile(reduced)?))
}

/// Reads, reduces and compiles `path` as `opts` says.
pub fn compile_file_with(
    loader: &Loader,
    path: &Path,
    opts: &CompileOptions,
) -> Result<(ModelFile, CompiledModel), Error> {
    let (file, reduced) = reduce_file_with(loader, path, opts)?;
    Ok((file, CompiledModel::compile(reduced)?))
}
