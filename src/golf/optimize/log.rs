//! The run's log: one JSON object per line, appended and flushed as each drive finishes, so a
//! killed run loses only the drives in flight, and `--resume` can replay it.
//!
//! The first line is the [`Header`]: the problem (variables and bounds, golfer, club, impact,
//! candidates) and the settings (algorithms, budgets, starts, seed). Every later line is a
//! [`Record`]: which start asked for the drive and as which of its evaluations, the pass, the
//! 13 values, the score and the outcome. Numbers are written in their shortest round-trip form
//! and read back exactly (serde_json's `float_roundtrip`), so a replayed score is the very
//! number the algorithm saw the first time.
//!
//! Reading ([`read`]) accepts a last line cut short by a kill (no final newline) and drops it;
//! [`Log::append_to`] truncates the file to its last whole line before writing more. Any other
//! bad line is an error naming the file and line.

use std::collections::HashMap;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};
use serde_json::Value;
use thiserror::Error;

use super::objective::Outcome;

/// Format tag of the header line.
pub const FORMAT: &str = "fairway-optimize-log-1";

/// Why a log could not be used.
#[derive(Debug, Error)]
pub enum LogError {
    /// Reading or writing the file failed.
    #[error("log {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A line that is not a record of this format.
    #[error("{}:{line}: not a record of a `fairway optimize` log: {message}", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The log's header describes another problem or other settings.
    #[error("{}:1: the log is from a different {what}: it has {logged}, this run has {current}", path.display())]
    Different {
        /// The file.
        path: PathBuf,
        /// `problem` or `settings` and the key that differs.
        what: String,
        /// The log's value.
        logged: String,
        /// This run's value.
        current: String,
    },
}

/// The first line: what was optimized, and how.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// [`FORMAT`].
    pub format: String,
    /// The problem (an object; compared key by key on resume).
    pub problem: Value,
    /// The settings (an object; compared key by key on resume).
    pub settings: Value,
}

/// One finished drive.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The start that asked for it.
    pub start: usize,
    /// Its number among that start's evaluations, from 0 (the start point).
    pub index: usize,
    /// `start`, `global` or `local`.
    pub pass: String,
    /// The 13 values.
    pub x: Vec<f64>,
    /// What the drive came to (its fields are the record's own in the JSON line).
    #[serde(flatten)]
    pub outcome: Outcome,
}

/// A log read back: its header and its records by (start, index).
#[derive(Debug)]
pub struct Replay {
    /// The header.
    pub header: Header,
    /// Every record.
    pub records: HashMap<(usize, usize), Record>,
    /// Records in file order (for the convergence figures).
    pub order: Vec<(usize, usize)>,
    /// Byte length of the whole lines (a cut last line excluded).
    pub complete_len: u64,
}

/// Reads the log at `path`.
pub fn read(path: &Path) -> Result<Replay, LogError> {
    let io = |source| LogError::Io {
        path: path.to_path_buf(),
        source,
    };
    let text = std::fs::read_to_string(path).map_err(io)?;
    let malformed = |line: usize, message: String| LogError::Malformed {
        path: path.to_path_buf(),
        line,
        message,
    };
    // Only whole lines count: the text after the last newline is a record cut by a kill.
    let complete = text.rfind('\n').map_or(0, |k| k + 1);
    let mut lines = text[..complete].lines().enumerate();
    let header: Header = match lines.next() {
        Some((_, l)) => serde_json::from_str(l).map_err(|e| malformed(1, e.to_string()))?,
        None => return Err(malformed(1, "the file has no header line".into())),
    };
    if header.format != FORMAT {
        return Err(malformed(
            1,
            format!("format `{}`, expected `{FORMAT}`", header.format),
        ));
    }
    let mut records = HashMap::new();
    let mut order = Vec::new();
    for (k, l) in lines {
        let r: Record = serde_json::from_str(l).map_err(|e| malformed(k + 1, e.to_string()))?;
        let key = (r.start, r.index);
        if records.insert(key, r).is_some() {
            return Err(malformed(
                k + 1,
                format!("a second record of start {} evaluation {}", key.0, key.1),
            ));
        }
        order.push(key);
    }
    Ok(Replay {
        header,
        records,
        order,
        complete_len: complete as u64,
    })
}

impl Header {
    /// Checks that a log with this header can be resumed by a run with `current`: the same
    /// problem and settings, key by key.
    pub fn check_same(&self, current: &Header, path: &Path) -> Result<(), LogError> {
        for (what, logged, now) in [
            ("problem", &self.problem, &current.problem),
            ("settings", &self.settings, &current.settings),
        ] {
            if logged == now {
                continue;
            }
            let (Value::Object(a), Value::Object(b)) = (logged, now) else {
                return Err(different(path, what.into(), logged, now));
            };
            let keys = a.keys().chain(b.keys());
            for key in keys {
                let (x, y) = (
                    a.get(key).unwrap_or(&Value::Null),
                    b.get(key).unwrap_or(&Value::Null),
                );
                if x != y {
                    return Err(different(path, format!("{what} (`{key}`)"), x, y));
                }
            }
        }
        Ok(())
    }
}

fn different(path: &Path, what: String, logged: &Value, current: &Value) -> LogError {
    LogError::Different {
        path: path.to_path_buf(),
        what,
        logged: logged.to_string(),
        current: current.to_string(),
    }
}

/// The log being written, shared by the starts' threads.
#[derive(Debug)]
pub struct Log {
    path: PathBuf,
    file: Mutex<BufWriter<File>>,
}

impl Log {
    /// Creates (or replaces) the log at `path` and writes `header`.
    pub fn create(path: &Path, header: &Header) -> Result<Self, LogError> {
        let file = File::create(path).map_err(|source| LogError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let log = Self {
            path: path.to_path_buf(),
            file: Mutex::new(BufWriter::new(file)),
        };
        log.line(header)?;
        Ok(log)
    }

    /// Opens the log `replay` was read from for appending, first cutting a partial last line.
    pub fn append_to(path: &Path, replay: &Replay) -> Result<Self, LogError> {
        let io = |source| LogError::Io {
            path: path.to_path_buf(),
            source,
        };
        let file = OpenOptions::new().append(true).open(path).map_err(io)?;
        file.set_len(replay.complete_len).map_err(io)?;
        Ok(Self {
            path: path.to_path_buf(),
            file: Mutex::new(BufWriter::new(file)),
        })
    }

    /// Appends `record` and flushes it to the operating system.
    pub fn append(&self, record: &Record) -> Result<(), LogError> {
        self.line(record)
    }

    fn line(&self, value: &impl Serialize) -> Result<(), LogError> {
        let io = |source| LogError::Io {
            path: self.path.clone(),
            source,
        };
        let mut text =
            serde_json::to_string(value).map_err(|e| io(std::io::Error::other(e.to_string())))?;
        text.push('\n');
        // A poisoned lock only means another thread panicked mid-write; the file is still ours.
        let mut file = self.file.lock().unwrap_or_else(|p| p.into_inner());
        file.write_all(text.as_bytes()).map_err(io)?;
        file.flush().map_err(io)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(start: usize, index: usize, x: f64) -> Record {
        Record {
            start,
            index,
            pass: "global".into(),
            x: vec![x, 0.1 + 0.2],
            outcome: Outcome {
                score: -220.06954804796345,
                carry_yd: Some(220.06954804796345),
                launch_deg: None,
                clubhead_kmh: None,
                discarded: None,
                error: None,
                wall_s: 1.0,
            },
        }
    }

    #[test]
    fn a_cut_last_line_is_dropped_and_numbers_come_back_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.jsonl");
        let header = Header {
            format: FORMAT.into(),
            problem: serde_json::json!({"a": 1}),
            settings: serde_json::json!({"seed": 3}),
        };
        let log = Log::create(&path, &header).unwrap();
        log.append(&record(0, 0, 1.0 / 3.0)).unwrap();
        log.append(&record(1, 0, std::f64::consts::PI)).unwrap();
        drop(log);
        let mut text = std::fs::read_to_string(&path).unwrap();
        text.push_str("{\"start\":0,\"ind");
        std::fs::write(&path, &text).unwrap();

        let replay = read(&path).unwrap();
        assert_eq!(replay.header, header);
        assert_eq!(replay.order, vec![(0, 0), (1, 0)]);
        assert_eq!(replay.records[&(0, 0)], record(0, 0, 1.0 / 3.0));
        let log = Log::append_to(&path, &replay).unwrap();
        log.append(&record(0, 1, 2.0)).unwrap();
        drop(log);
        let again = read(&path).unwrap();
        assert_eq!(again.order, vec![(0, 0), (1, 0), (0, 1)]);
    }

    #[test]
    fn a_failed_drive_is_logged_with_a_null_score_and_read_back_as_nan() {
        let mut r = record(0, 3, 0.5);
        r.outcome = Outcome::failed("the swing did not finish".into(), 2.5);
        let line = serde_json::to_string(&r).unwrap();
        assert!(line.contains("\"score\":null"), "{line}");
        let back: Record = serde_json::from_str(&line).unwrap();
        assert!(back.outcome.score.is_nan());
        assert_eq!(
            back.outcome.error.as_deref(),
            Some("the swing did not finish")
        );
    }

    #[test]
    fn a_different_problem_is_named() {
        let a = Header {
            format: FORMAT.into(),
            problem: serde_json::json!({"club": "a.toml", "candidates": 16}),
            settings: serde_json::json!({}),
        };
        let mut b = a.clone();
        b.problem = serde_json::json!({"club": "b.toml", "candidates": 16});
        let e = a.check_same(&b, Path::new("x.jsonl")).unwrap_err();
        let text = e.to_string();
        assert!(text.contains("problem (`club`)"), "{text}");
        assert!(text.contains("a.toml") && text.contains("b.toml"), "{text}");
    }

    #[test]
    fn a_bad_middle_line_names_its_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.jsonl");
        std::fs::write(
            &path,
            format!("{{\"format\":\"{FORMAT}\",\"problem\":{{}},\"settings\":{{}}}}\nnot json\n"),
        )
        .unwrap();
        let e = read(&path).unwrap_err().to_string();
        assert!(e.contains("run.jsonl:2:"), "{e}");
    }
}
