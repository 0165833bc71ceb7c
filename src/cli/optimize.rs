//! `fairway optimize`: the paper's swing optimization (\[McNally2018] §2.3) — the 13 Table-1
//! variables searched inside the swing file's bounds for the longest legal carry, with
//! independent seeded starts on the cores, every drive appended to a JSON-lines log that
//! `--resume` continues, and the best swing written as a swing file `fairway drive --swing`
//! reads. The procedure is `fairway::golf::optimize`; docs/optimization.md shows what it finds.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use anyhow::{anyhow, Context};
use clap::Args;
use fairway::golf::drive::{Drive, DriveError};
use fairway::golf::optimize::log::{self as runlog, Header, Log};
use fairway::golf::optimize::multistart::{self, verify_replay};
use fairway::golf::optimize::objective::YARD_M;
use fairway::golf::optimize::{
    Control, DriveEvaluator, Evaluate, Event, RunResult, RunSettings, StartPoints, SwingProblem,
};
use fairway::golf::swing::{self, SwingError, SwingFile};
use fairway::optimize::{GlobalAlgorithm, LocalAlgorithm, StopReason};
use serde_json::{json, Value};

use super::drive_setup::{DriveProblem, DriveProblemArgs};
use super::output::Output;
use super::progress::Progress;
use super::{drive as drive_cli, emit, interrupt, outln, stop_reason, Failure};

/// Default drives of a run: 2 starts of 400, the size at which every measured default run (and
/// five of their six starts) beat the Table-1 swing's carry from random starts
/// (docs/optimization.md §6; 320 left two seeds of three short). About 40 minutes on 2 cores
/// (docs/performance.md, "The swing optimizer").
pub const DEFAULT_EVALS: u32 = 800;
/// Default drives of the local passes, out of [`DEFAULT_EVALS`]: a quarter, the split of the
/// algorithm study (300 global + 100 local per start, docs/optimization.md §5).
pub const DEFAULT_LOCAL_EVALS: u32 = 200;
/// Default independent starts: one per core of the 2-core machines the project targets.
pub const DEFAULT_STARTS: u32 = 2;

/// Arguments of `fairway optimize`.
#[derive(Debug, Args)]
pub struct OptimizeArgs {
    /// Swing file whose 13 variables' bounds are searched (default: the built-in
    /// models/golf/swings/table1.toml, the paper's bounds); with `--start file` its values are
    /// also the first start.
    #[arg(long)]
    swing: Option<PathBuf>,
    #[command(flatten)]
    problem: DriveProblemArgs,
    /// Narrow one variable's bounds: `--bound W_off_down=0.9:1.0` (repeatable; inside the swing
    /// file's bounds).
    #[arg(long = "bound", value_name = "NAME=LO:HI")]
    bound: Vec<String>,
    /// Global algorithm: esch, crs2, isres or direct-l (docs/optimization.md compares them).
    #[arg(long, default_value = "esch")]
    global: String,
    /// Local algorithm: nelder-mead, sbplx or bobyqa (docs/optimization.md compares them).
    #[arg(long, default_value = "nelder-mead")]
    local: String,
    /// Drives of the whole run: every start's start point, global and local pass.
    #[arg(long, default_value_t = DEFAULT_EVALS)]
    evals: u32,
    /// Drives of the local passes, out of --evals (0 skips them).
    #[arg(long, default_value_t = DEFAULT_LOCAL_EVALS)]
    local_evals: u32,
    /// Independent starts the drives are shared among (they decide the answer; --threads
    /// does not).
    #[arg(long, default_value_t = DEFAULT_STARTS)]
    starts: u32,
    /// Population of the stochastic global algorithms (0: NLopt's default).
    #[arg(long, default_value_t = 0)]
    population: u32,
    /// Where the starts begin: `random` (drawn inside the bounds) or `file` (start 0 at the
    /// swing file's values, the others drawn).
    #[arg(long, default_value = "random")]
    start: String,
    /// Stop after this many seconds (a number, or with a unit: 90s, 10min, 2h), keeping the best
    /// swing so far.
    #[arg(long)]
    time_limit: Option<String>,
    /// Seed of the start points and of NLopt's random numbers.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Threads running starts (default: the cores of this machine).
    #[arg(long)]
    threads: Option<usize>,
    /// The log every drive is appended to as it finishes (JSON lines). An existing log is never
    /// overwritten: continue it with --resume.
    #[arg(long, default_value = "optimize.jsonl")]
    log: PathBuf,
    /// Continue the killed run of this log (same problem and settings), reusing every logged
    /// drive, and append to it.
    #[arg(long)]
    resume: Option<PathBuf>,
    /// Write the best swing here, as a swing file (`fairway drive --swing` reads it).
    #[arg(long)]
    output: Option<PathBuf>,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
}

fn usage(msg: String) -> Failure {
    Failure::Usage(anyhow!(msg))
}

/// `esch`, `crs2`, `isres`, `direct-l`.
fn global_algorithm(name: &str) -> Option<GlobalAlgorithm> {
    match name {
        "esch" => Some(GlobalAlgorithm::Esch),
        "crs2" | "crs2-lm" => Some(GlobalAlgorithm::Crs2Lm),
        "isres" => Some(GlobalAlgorithm::Isres),
        "direct-l" | "directl" => Some(GlobalAlgorithm::DirectL),
        _ => None,
    }
}

/// `sbplx`, `nelder-mead`, `bobyqa`.
fn local_algorithm(name: &str) -> Option<LocalAlgorithm> {
    match name {
        "sbplx" | "subplex" => Some(LocalAlgorithm::Sbplx),
        "nelder-mead" | "neldermead" => Some(LocalAlgorithm::NelderMead),
        "bobyqa" => Some(LocalAlgorithm::Bobyqa),
        _ => None,
    }
}

/// Seconds from `90`, `90s`, `10min`, `2h`.
fn seconds(text: &str) -> Option<f64> {
    let t = text.trim();
    let (number, scale) = if let Some(n) = t.strip_suffix("min") {
        (n, 60.0)
    } else if let Some(n) = t.strip_suffix('h') {
        (n, 3600.0)
    } else if let Some(n) = t.strip_suffix('s') {
        (n, 1.0)
    } else {
        (t, 1.0)
    };
    let v: f64 = number.trim().parse().ok()?;
    (v.is_finite() && v > 0.0).then_some(v * scale)
}

/// The problem: the swing file's variables, narrowed by `--bound`.
fn problem(a: &OptimizeArgs, file: SwingFile) -> Result<SwingProblem, Failure> {
    let mut p = SwingProblem::new(file);
    for b in &a.bound {
        let parsed = b.split_once('=').and_then(|(name, range)| {
            let (lo, hi) = range.split_once(':')?;
            Some((
                name.trim(),
                lo.trim().parse::<f64>().ok()?,
                hi.trim().parse::<f64>().ok()?,
            ))
        });
        let Some((name, lo, hi)) = parsed else {
            return Err(usage(format!("--bound `{b}`: expected NAME=LO:HI")));
        };
        if !swing::VARIABLE_NAMES.contains(&name) {
            return Err(usage(format!(
                "--bound `{b}`: `{name}` is not a Table-1 variable ({})",
                swing::VARIABLE_NAMES.join(", ")
            )));
        }
        p = p
            .narrowed(name, lo, hi)
            .map_err(|e| usage(format!("--bound: {e}")))?;
    }
    Ok(p)
}

/// Runs `fairway optimize`.
pub fn run(a: &OptimizeArgs) -> Result<(), Failure> {
    let _stop_on_ctrl_c = interrupt::Cooperative::begin();
    let global = global_algorithm(&a.global).ok_or_else(|| {
        usage(format!(
            "--global: unknown algorithm `{}` (esch, crs2, isres, direct-l)",
            a.global
        ))
    })?;
    let local = local_algorithm(&a.local).ok_or_else(|| {
        usage(format!(
            "--local: unknown algorithm `{}` (sbplx, nelder-mead, bobyqa)",
            a.local
        ))
    })?;
    let checked = a.problem.check()?;
    let start_points = match a.start.as_str() {
        "random" => StartPoints::Random,
        "file" => StartPoints::File,
        other => return Err(usage(format!("--start: `{other}` (random, file)"))),
    };
    let time_limit = match &a.time_limit {
        Some(t) => Some(seconds(t).ok_or_else(|| {
            usage(format!(
                "--time-limit `{t}`: a positive number of seconds (or 90s, 10min, 2h)"
            ))
        })?),
        None => None,
    };
    let threads = match a.threads {
        Some(0) => return Err(usage("--threads: at least 1".into())),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, usize::from),
    };
    let settings = RunSettings {
        global,
        local,
        evals: a.evals,
        local_evals: a.local_evals,
        starts: a.starts,
        seed: a.seed,
        population: a.population,
        local_step: 0.05,
        local_xtol: 1e-4,
        start_points,
    };
    settings
        .budgets()
        .map_err(|e| usage(format!("--evals/--local-evals/--starts: {e}")))?;

    let file = match &a.swing {
        Some(p) => SwingFile::read(p)?,
        None => swing::table1()?,
    };
    let table1 = swing::table1()?;
    let problem = problem(a, file)?;
    let header = Header {
        format: runlog::FORMAT.into(),
        problem: {
            let mut p = a.problem.to_json();
            p["variables"] = json!(problem.variables());
            p["swing"] = json!(a
                .swing
                .as_deref()
                .map_or(swing::TABLE1_PATH.into(), |p| p.display().to_string()));
            p
        },
        settings: settings.to_json(),
    };
    // Read and check the log to resume before the models compile, so a wrong log fails at once.
    let replay = match &a.resume {
        Some(path) => {
            let r = runlog::read(path).map_err(|e| usage(format!("--resume: {e}")))?;
            r.header
                .check_same(&header, path)
                .map_err(|e| usage(format!("--resume: {e}")))?;
            Some(r)
        }
        None => {
            if a.log.exists() {
                return Err(usage(format!(
                    "--log {}: the file exists (a previous run's log); continue that run with \
                     --resume {0}, or choose another --log",
                    a.log.display()
                )));
            }
            None
        }
    };

    let DriveProblem {
        driver,
        options,
        club,
    } = a.problem.build(checked)?;
    let extra = a.problem.overrides(&driver)?;
    let evaluator = DriveEvaluator::new(&driver, &problem, extra.clone(), options.clone());

    let log = match (&a.resume, &replay) {
        (Some(path), Some(r)) => {
            verify_replay(&evaluator, r)
                .map_err(|e| usage(format!("--resume {}: {e}", path.display())))?;
            Log::append_to(path, r)?
        }
        _ => Log::create(&a.log, &header)?,
    };

    let began = Instant::now();
    let deadline = time_limit.map(|s| began + Duration::from_secs_f64(s));
    let progress = Mutex::new(
        Progress::new("optimize", u64::from(a.evals), interrupt::requested)
            .showing_best(shown_score),
    );
    let stop = move || interrupt::requested() || deadline.is_some_and(|d| Instant::now() >= d);
    let observe = |e: &Event| {
        let mut p = progress.lock().unwrap_or_else(|p| p.into_inner());
        p.record(e.outcome.score.is_finite(), e.outcome.score);
    };
    let control = Control {
        threads,
        log: Some(&log),
        replay: replay.as_ref(),
        stop: &stop,
        observe: &observe,
    };
    let result = multistart::run(&problem, &evaluator, &settings, &control);
    progress.lock().unwrap_or_else(|p| p.into_inner()).finish();
    let result = result?;
    let interrupted = interrupt::requested();

    // The best swing, driven once more for the full report (not counted in --evals); it must
    // score what the search saw.
    let best = result.best_start();
    let best_file = problem
        .swing_at(&best.fit.x, "optimized swing (fairway optimize)")
        .map_err(|e| anyhow!(e))?;
    // A search too short to find an executable swing has none to drive or write.
    let executable = best_file
        .order_violations(driver.swing_model().tau_deact())
        .is_empty();
    let drive = if executable {
        match driver.drive(&best_file, &extra, &options) {
            Ok(d) => Some(d),
            Err(DriveError::Swing(SwingError::Metrics(_))) => None,
            Err(e) => return Err(e.into()),
        }
    } else {
        None
    };
    let again = evaluator.evaluate(&best.fit.x);
    if best.fit.value < multistart::FAILURE_SCORE
        && again.score.to_bits() != best.fit.value.to_bits()
    {
        eprintln!(
            "warning: the best swing scored {} in the search and {} driven again",
            best.fit.value, again.score
        );
    }
    if let Some(path) = &a.output {
        if interrupted {
            eprintln!(
                "not writing {}: the run was interrupted (continue it with --resume {})",
                path.display(),
                log_path(a).display()
            );
        } else if drive.is_none() {
            eprintln!(
                "not writing {}: no drive of the run made a swing the golfer can execute and \
                 finish (best: {}); give the run more drives",
                path.display(),
                again.discarded.as_deref().unwrap_or("-")
            );
        } else {
            write_swing(path, &best_file, a, &result)?;
        }
    }
    let text = if a.json {
        let v = json_report(
            &problem,
            &table1,
            &result,
            drive.as_ref(),
            &settings,
            threads,
        );
        format!("{}\n", serde_json::to_string_pretty(&v)?)
    } else {
        text_report(
            &problem,
            &table1,
            &result,
            &best_file,
            drive.as_ref(),
            &club,
        )
    };
    emit(&text)?;
    if interrupted {
        return Err(Failure::Run(anyhow!(
            "interrupted (Ctrl-C) after {} drives: the report above is the best swing so far; \
             continue the run with --resume {}",
            result.evaluations,
            log_path(a).display()
        )));
    }
    Ok(())
}

fn log_path(a: &OptimizeArgs) -> &Path {
    a.resume.as_deref().unwrap_or(&a.log)
}

/// A score as the progress shows it: the carry of a legal swing, else that none is legal yet.
fn shown_score(score: f64) -> String {
    if score < 0.0 {
        format!("{:.1} yd", -score)
    } else if score.is_finite() {
        format!("none legal (penalty {score:.2})")
    } else {
        "-".into()
    }
}

/// Writes the best swing atomically: a swing file with the problem's bounds.
fn write_swing(
    path: &Path,
    file: &SwingFile,
    a: &OptimizeArgs,
    result: &RunResult,
) -> Result<(), Failure> {
    let best = result.best_start();
    let header = format!(
        "The best swing of `fairway optimize` (global {}, local {}, {} drives, {} starts, seed {}):\n\
         start {} of the run, score {} ({}).\n\
         Bounds as in the swing file searched; `fairway drive --swing {}` drives it.",
        a.global,
        a.local,
        a.evals,
        a.starts,
        a.seed,
        best.start,
        best.fit.value,
        shown_score(best.fit.value),
        path.display()
    );
    let mut out = Output::create(path)?;
    std::io::Write::write_all(&mut out, file.to_toml(&header).as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))?;
    out.commit()?;
    Ok(())
}

/// How close to a bound a value counts as at it: 0.5 % of the range (the paper's "late
/// deactivation of the wrist" is W_off_down at its upper bound, 1.000 of [0.8, 1.0]).
const AT_BOUND_FRACTION: f64 = 0.005;

fn at_bound(v: f64, lower: f64, upper: f64) -> Option<&'static str> {
    let tol = AT_BOUND_FRACTION * (upper - lower);
    if v - lower <= tol {
        Some("lower")
    } else if upper - v <= tol {
        Some("upper")
    } else {
        None
    }
}

fn json_report(
    problem: &SwingProblem,
    table1: &SwingFile,
    r: &RunResult,
    drive: Option<&Drive>,
    settings: &RunSettings,
    threads: usize,
) -> Value {
    let best = r.best_start();
    let vars = problem.variables();
    let variables: serde_json::Map<String, Value> = vars
        .iter()
        .zip(&best.fit.x)
        .map(|(v, &x)| (v.name.to_string(), json!(x)))
        .collect();
    let table: serde_json::Map<String, Value> = vars
        .iter()
        .zip(&table1.variables)
        .map(|(v, b)| (v.name.to_string(), json!(b.value)))
        .collect();
    let bounds: serde_json::Map<String, Value> = vars
        .iter()
        .zip(&best.fit.x)
        .filter_map(|(v, &x)| at_bound(x, v.lower, v.upper).map(|s| (v.name.to_string(), json!(s))))
        .collect();
    let fresh = r.evaluations - r.reused;
    let starts: Vec<Value> = r
        .starts
        .iter()
        .map(|s| {
            json!({
                "start": s.start,
                "x0": s.x0,
                "score": s.fit.value,
                "best_carry_yd": (s.fit.value < 0.0).then_some(-s.fit.value),
                "evaluations": s.fit.evaluations,
                "global_stop": stop_reason(s.fit.global.stop),
                "local_stop": stop_reason(s.fit.local.stop),
                "best_after": s.best_after,
            })
        })
        .collect();
    json!({
        "best_carry_yd": (best.fit.value < 0.0).then_some(-best.fit.value),
        "best_score": best.fit.value,
        "best_start": r.best,
        "evaluations": r.evaluations,
        "reused": r.reused,
        "discarded": r.discarded,
        "failed": r.failed,
        "stopped_early": r.stopped,
        "seconds": r.seconds,
        "drives_per_s": fresh as f64 / r.seconds.max(1e-9),
        "threads": threads,
        "settings": settings,
        "variables": variables,
        "table1": table,
        "at_bound": bounds,
        "drive": drive.map(drive_cli::outcome_json),
        "starts": starts,
    })
}

fn text_report(
    problem: &SwingProblem,
    table1: &SwingFile,
    r: &RunResult,
    best_file: &SwingFile,
    drive: Option<&Drive>,
    club: &Path,
) -> String {
    let best = r.best_start();
    let mut out = String::new();
    let fresh = r.evaluations - r.reused;
    outln!(
        out,
        "optimize: {} drives ({} from the log, {} discarded, {} failed) in {:.1} s, {:.2} drives/s{}",
        r.evaluations,
        r.reused,
        r.discarded,
        r.failed,
        r.seconds,
        fresh as f64 / r.seconds.max(1e-9),
        if r.stopped { ", stopped early" } else { "" }
    );
    for s in &r.starts {
        outln!(
            out,
            "  start {}: {} after {} drives (global {}, local {}){}",
            s.start,
            shown_score(s.fit.value),
            s.fit.evaluations,
            stop_reason(s.fit.global.stop),
            stop_reason(s.fit.local.stop),
            if s.start == r.best { "  <- best" } else { "" }
        );
    }
    outln!(out, "best swing (start {}):", best.start);
    outln!(
        out,
        "  {:<12} {:>7} {:>7} {:>9} {:>9}  note",
        "variable",
        "lower",
        "upper",
        "Table 1",
        "optimum"
    );
    for ((v, &x), t) in problem
        .variables()
        .iter()
        .zip(&best.fit.x)
        .zip(&table1.variables)
    {
        let note =
            at_bound(x, v.lower, v.upper).map_or(String::new(), |s| format!("at the {s} bound"));
        outln!(
            out,
            "  {:<12} {:>7.3} {:>7.3} {:>9.3} {:>9.4}  {note}",
            v.name,
            v.lower,
            v.upper,
            t.value,
            x
        );
    }
    match drive {
        Some(d) => {
            out.push_str(&drive_cli::text_report(best_file, club, d));
            if let Some(c) = d.winner().and_then(|c| c.shot.as_ref()) {
                outln!(
                    out,
                    "  (carry {:.2} m = {:.2} yd)",
                    c.carry_m,
                    c.carry_m / YARD_M
                );
            }
        }
        None => outln!(
            out,
            "  no swing of the run can be executed and finished (a generator switching off \
             before it switches on, or no downswing by 1.1 s): give it more drives"
        ),
    }
    if r.starts.iter().any(|s| {
        s.fit.local.stop == StopReason::Interrupted || s.fit.global.stop == StopReason::Interrupted
    }) {
        outln!(out, "  the run stopped before its budget was spent");
    }
    out
}
