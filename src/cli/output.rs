//! Writing results: CSV trajectories streamed to `--output` as the run goes, and JSON summaries.
//!
//! Where `--output PATH` goes:
//! - `-`: standard output (the command's summary then goes to standard error).
//! - a new or regular file: written to a temporary file in the same directory, then renamed
//!   over it, so a failed or interrupted run never leaves half a result over a good one. An
//!   existing file keeps its permission bits (copied to the temporary file before the rename).
//!   Ctrl-C removes the temporary file ([`interrupt`](super::interrupt)).
//! - a symbolic link: followed (to any depth, up to 40 links); the file it points to is
//!   replaced as above and the link is kept.
//! - a FIFO or character device (`/dev/null`, a terminal, a named pipe): written in place, as
//!   `>` in a shell would (nothing to rename; a reader sees the rows as they come).
//! - a directory, block device or socket: refused with a message.

use std::fs::{File, OpenOptions, Permissions};
use std::io::{BufWriter, StdoutLock, Write};
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context};
use fairway::sim::{CompiledModel, RecordError, RunSummary, Sink};
use serde_json::{json, Value};

use super::interrupt::TempGuard;

/// Links followed before giving up (Linux's own limit, `MAXSYMLINKS`).
const MAX_LINKS: usize = 40;

/// An open `--output` destination; [`Output::commit`] finishes it. Dropped without a commit,
/// a temporary file is removed and the target is left as it was.
pub struct Output {
    dest: Dest,
    /// The path the user gave, for messages.
    shown: PathBuf,
}

enum Dest {
    Stdout(BufWriter<StdoutLock<'static>>),
    /// A temporary file, renamed over `target` on commit.
    Atomic {
        file: BufWriter<File>,
        guard: TempGuard,
        target: PathBuf,
    },
    /// A FIFO or character device, written directly.
    InPlace(BufWriter<File>),
}

impl Output {
    /// Opens `path` for writing (see the module doc for what each kind of path does).
    pub fn create(path: &Path) -> anyhow::Result<Self> {
        let shown = path.to_path_buf();
        if path.as_os_str() == "-" {
            let dest = Dest::Stdout(BufWriter::new(std::io::stdout().lock()));
            return Ok(Self { dest, shown });
        }
        let target = follow_links(path)?;
        let context = || format!("cannot write {}", path.display());
        let dest = match std::fs::metadata(&target) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => atomic(&target, None)?,
            Err(e) => return Err(e).with_context(context),
            Ok(m) if m.is_file() => atomic(&target, Some(m.permissions()))?,
            Ok(m) if m.is_dir() => bail!("--output {}: is a directory", path.display()),
            Ok(m) if is_stream(&m) => Dest::InPlace(BufWriter::new(
                OpenOptions::new()
                    .write(true)
                    .open(&target)
                    .with_context(context)?,
            )),
            Ok(_) => bail!(
                "--output {}: not a regular file, FIFO or character device (a block device or \
                 socket is refused)",
                path.display()
            ),
        };
        Ok(Self { dest, shown })
    }

    /// Whether the rows go to standard output (so the summary must not).
    pub fn is_stdout(&self) -> bool {
        matches!(self.dest, Dest::Stdout(_))
    }

    /// Flushes, and for a regular file moves the finished temporary file into place.
    pub fn commit(self) -> anyhow::Result<()> {
        let shown = self.shown;
        let context = || format!("cannot write {}", shown.display());
        match self.dest {
            Dest::Stdout(mut w) => match w.flush() {
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
                other => other.with_context(context),
            },
            Dest::InPlace(mut w) => w.flush().with_context(context),
            Dest::Atomic {
                file,
                guard,
                target,
            } => {
                let file = file
                    .into_inner()
                    .map_err(|e| e.into_error())
                    .with_context(context)?;
                file.sync_all().with_context(context)?;
                drop(file);
                guard
                    .commit(|tmp| std::fs::rename(tmp, &target))
                    .with_context(context)
            }
        }
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match &mut self.dest {
            Dest::Stdout(w) => w.write(buf),
            Dest::Atomic { file, .. } | Dest::InPlace(file) => file.write(buf),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match &mut self.dest {
            Dest::Stdout(w) => w.flush(),
            Dest::Atomic { file, .. } | Dest::InPlace(file) => file.flush(),
        }
    }
}

/// The file `path` names after following symbolic links (a dangling link gives the path it
/// points to, which is then created).
fn follow_links(path: &Path) -> anyhow::Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let to = std::fs::read_link(&p)
                    .with_context(|| format!("cannot read the link {}", p.display()))?;
                p = match p.parent() {
                    Some(dir) if to.is_relative() => dir.join(to),
                    _ => to,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(anyhow!(
        "--output {}: more than {MAX_LINKS} symbolic links (a loop?)",
        path.display()
    ))
}

/// A temporary file next to `target`, with `perms` (an existing target's) when given.
fn atomic(target: &Path, perms: Option<Permissions>) -> anyhow::Result<Dest> {
    let dir = target
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = target
        .file_name()
        .with_context(|| format!("--output {}: no file name", target.display()))?;
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let guard = TempGuard::register(&tmp);
    let context = || format!("cannot write {}", target.display());
    let file = File::create(&tmp).with_context(context)?;
    if let Some(perms) = perms {
        file.set_permissions(perms).with_context(context)?;
    }
    Ok(Dest::Atomic {
        file: BufWriter::new(file),
        guard,
        target: target.to_path_buf(),
    })
}

/// A FIFO or character device.
#[cfg(unix)]
fn is_stream(m: &std::fs::Metadata) -> bool {
    use std::os::unix::fs::FileTypeExt;
    m.file_type().is_fifo() || m.file_type().is_char_device()
}

/// A FIFO or character device (none off Unix).
#[cfg(not(unix))]
fn is_stream(_: &std::fs::Metadata) -> bool {
    false
}

/// Streams rows as CSV: header `time,<names>` (or the given headers), one line per row, each
/// number in Rust's shortest round-trip form.
pub struct CsvSink<'w> {
    out: &'w mut dyn Write,
    headers: Option<Vec<String>>,
}

impl<'w> CsvSink<'w> {
    /// Writes to `out` with the recorded variables' names as headers, or `headers`.
    pub fn new(out: &'w mut dyn Write, headers: Option<Vec<String>>) -> Self {
        Self { out, headers }
    }
}

impl Sink for CsvSink<'_> {
    fn begin(&mut self, names: &[String]) -> Result<(), RecordError> {
        let names = self.headers.as_deref().unwrap_or(names);
        self.out.write_all(b"time")?;
        for n in names {
            write!(self.out, ",{n}")?;
        }
        self.out.write_all(b"\n")?;
        Ok(())
    }

    fn row(&mut self, t: f64, values: &[f64]) -> Result<(), RecordError> {
        write!(self.out, "{t}")?;
        for v in values {
            write!(self.out, ",{v}")?;
        }
        self.out.write_all(b"\n")?;
        Ok(())
    }
}

/// Whether a failure is a closed standard output (`fairway ... --output - | head`): the reader
/// has what it wanted, so it is not an error.
pub fn is_broken_pipe(e: &fairway::sim::SimError) -> bool {
    matches!(
        e,
        fairway::sim::SimError::Record(RecordError::Io(io))
            if io.kind() == std::io::ErrorKind::BrokenPipe
    )
}

/// A machine-readable summary: final values, events, integrator statistics.
pub fn summary(model: &CompiledModel, run: &RunSummary) -> Value {
    let finals: serde_json::Map<String, Value> = run
        .all_names
        .iter()
        .zip(&run.final_values)
        .map(|(n, &v)| (n.clone(), json!(v)))
        .collect();
    let s = &run.stats;
    json!({
        "model": model.name(),
        "solver": run.solver,
        "t_final": run.t_final,
        "stopped_by": run.stopped_by,
        "rows": run.rows,
        "final": finals,
        "events": run.events.iter().map(|e| json!({"t": e.t, "name": e.name})).collect::<Vec<_>>(),
        "stats": {
            "steps": s.steps,
            "residual_evals": s.residual_evals,
            "jacobian_evals": s.jacobian_evals,
            "nonlinear_iterations": s.nonlinear_iterations,
            "error_test_failures": s.error_test_failures,
            "nonlinear_failures": s.nonlinear_failures,
            "root_evals": s.root_evals,
            "restarts": run.restarts.restarts,
            "switches_continued": run.restarts.continued,
            "last_order": s.last_order,
            "last_step": s.last_step,
        },
        "structure": {
            "states": model.n_states(),
            "unknowns": model.report().residuals,
            "verdict": model.report().verdict.to_string(),
        },
    })
}
