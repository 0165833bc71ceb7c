//! The whole pipeline in one call: model file → flat model → reduced system → compiled model.

use std::path::Path;

use thiserror::Error;

use crate::eval::EvalError;
use crate::flatten::{flatten, FlattenError};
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

/// Reads `path` and reduces its model (`root` overrides the file's `model` key).
pub fn reduce_file(
    loader: &Loader,
    path: &Path,
    root: Option<&str>,
) -> Result<(ModelFile, ReducedSystem), Error> {
    let file = loader.load(path)?;
    let (name, loc) = match (root, &file.root) {
        (Some(r), _) => (r.to_string(), Location::builtin("--model")),
        (None, Some(r)) => (r.value.clone(), r.loc.clone()),
        (None, None) => {
            return Err(FlattenError::NoRoot {
                available: file.library.components.keys().cloned().collect(),
            }
            .into())
        }
    };
    let flat = flatten(&file.library, &name, &loc)?;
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
