//! Errors found while reading model files. Each names the file and line.

use std::path::PathBuf;

use thiserror::Error;

use crate::model::Location;

/// A model file could not be read or does not follow the format.
#[derive(Debug, Error)]
pub enum FormatError {
    /// The file could not be read.
    #[error("cannot read model file {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A file named in `uses` could not be read.
    #[error("{loc}: cannot read used file {}: {message}", path.display())]
    Use {
        /// Where the `uses` entry is.
        loc: Location,
        /// The file it names.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// TOML syntax error or a key the format does not have.
    #[error("{loc}: {message}")]
    Toml {
        /// Where.
        loc: Location,
        /// The parser's message.
        message: String,
    },
    /// Two definitions of one type name.
    #[error("{loc}: {kind} `{name}` is defined twice (first at {previous})")]
    Duplicate {
        /// `connector` or `component`.
        kind: &'static str,
        /// The name.
        name: String,
        /// The second definition.
        loc: Location,
        /// The first definition.
        previous: Location,
    },
    /// Files that use each other.
    #[error("{loc}: `uses` cycle: {} is already being loaded", path.display())]
    UseCycle {
        /// The `uses` entry that closes the cycle.
        loc: Location,
        /// The file.
        path: PathBuf,
    },
    /// A value of the wrong kind.
    #[error("{loc}: {message}")]
    Invalid {
        /// Where.
        loc: Location,
        /// What is wrong.
        message: String,
    },
}
