//! Source files and positions, so every error can name the file, line and column it comes from.

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// One loaded model file: its path and text, with the byte offsets of line starts for fast
/// offset → line/column conversion.
#[derive(Debug)]
pub struct SourceFile {
    path: PathBuf,
    text: String,
    line_starts: Vec<usize>,
}

impl SourceFile {
    /// Wraps a file's text.
    pub fn new(path: impl Into<PathBuf>, text: impl Into<String>) -> Arc<Self> {
        let text = text.into();
        let mut line_starts = vec![0];
        line_starts.extend(
            text.bytes()
                .enumerate()
                .filter(|&(_, b)| b == b'\n')
                .map(|(i, _)| i + 1),
        );
        Arc::new(Self {
            path: path.into(),
            text,
            line_starts,
        })
    }

    /// The path the file was loaded from (as given, not canonicalised).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The file's text.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// 1-based line and column of a byte offset.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let line = match self.line_starts.binary_search(&offset) {
            Ok(i) => i,
            Err(i) => i - 1,
        };
        let start = self.line_starts[line];
        let col = self
            .text
            .get(start..offset.min(self.text.len()))
            .map_or(1, |s| s.chars().count() + 1);
        (line + 1, col)
    }
}

/// A position in a model file (or in Rust code, for components defined there).
#[derive(Clone, Debug)]
pub enum Location {
    /// A byte offset in a loaded file.
    File {
        /// The file.
        file: Arc<SourceFile>,
        /// Byte offset into its text.
        offset: usize,
    },
    /// Defined programmatically; the string says where (e.g. a component type name).
    Builtin(Arc<str>),
}

impl Location {
    /// A position in a file.
    pub fn in_file(file: &Arc<SourceFile>, offset: usize) -> Self {
        Location::File {
            file: Arc::clone(file),
            offset,
        }
    }

    /// A position for something defined in Rust.
    pub fn builtin(what: &str) -> Self {
        Location::Builtin(Arc::from(what))
    }

    /// The same file, `delta` bytes further on (used to point inside an equation string).
    pub fn shifted(&self, delta: usize) -> Self {
        match self {
            Location::File { file, offset } => Location::File {
                file: Arc::clone(file),
                offset: offset + delta,
            },
            b @ Location::Builtin(_) => b.clone(),
        }
    }

    /// The 1-based line, if this is a file position.
    pub fn line(&self) -> Option<usize> {
        match self {
            Location::File { file, offset } => Some(file.line_col(*offset).0),
            Location::Builtin(_) => None,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::File { file, offset } => {
                let (line, col) = file.line_col(*offset);
                write!(f, "{}:{}:{}", file.path().display(), line, col)
            }
            Location::Builtin(what) => write!(f, "<built-in {what}>"),
        }
    }
}

/// A value with the place it was written.
#[derive(Clone, Debug)]
pub struct Located<T> {
    /// The value.
    pub value: T,
    /// Where it was written.
    pub loc: Location,
}

impl<T> Located<T> {
    /// Pairs a value with its location.
    pub fn new(value: T, loc: Location) -> Self {
        Self { value, loc }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_map_to_lines_and_columns() {
        let f = SourceFile::new("m.toml", "ab\ncde\n\nf");
        assert_eq!(f.line_col(0), (1, 1));
        assert_eq!(f.line_col(1), (1, 2));
        assert_eq!(f.line_col(3), (2, 1));
        assert_eq!(f.line_col(5), (2, 3));
        assert_eq!(f.line_col(8), (4, 1));
        assert_eq!(Location::in_file(&f, 4).to_string(), "m.toml:2:2");
    }
}
