//! Independent seeded starts run on the cores: each start is one [`crate::optimize::fit`]
//! (global pass, then local pass) from a point drawn inside the bounds, and the run's answer is
//! the best start's.
//!
//! # Reproducible whatever the thread count
//! A start depends only on its own number and the seed: its start point is drawn from a
//! generator seeded with the start's own seed, NLopt's generator is seeded with the same seed
//! right before its passes (NLopt keeps its generator per thread), and its budget is fixed by the
//! settings. The threads only decide which start runs when, so 1 thread and 8 give the same
//! best swing, bit for bit; ties between starts go to the lower start number.
//!
//! # Resuming
//! A start's evaluations are numbered. Resuming a log replays, for each start, every logged
//! evaluation in its order: the algorithm asks for the same point (checked bit for bit) and is
//! given the logged score without a drive, so it takes the same path and the run continues where
//! the kill stopped it, to the same answer an uninterrupted run reaches.

use std::cell::RefCell;
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use rand_core::{Rng, SeedableRng};
use rand_xorshift::XorShiftRng;
use serde::Serialize;
use serde_json::{json, Value};
use thiserror::Error;

use crate::optimize::{
    self, Budget, Evaluation, Fit, GlobalAlgorithm, LocalAlgorithm, OptimizeError, Pass,
};

use super::evaluate::Evaluate;
use super::log::{Log, LogError, Record, Replay};
use super::objective::Outcome;
use super::problem::SwingProblem;

/// Score given to the algorithms for a failed drive: above every discarded swing's (a few
/// hundred at most, see [`super::objective`]), small enough that a quadratic model stays sane.
pub const FAILURE_SCORE: f64 = 1e4;

/// Where each start begins.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StartPoints {
    /// Every start at a point drawn uniformly inside the bounds.
    Random,
    /// Start 0 at the swing file's own values, the others drawn.
    File,
}

/// How a run searches (everything that decides its answer; the thread count does not).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RunSettings {
    /// The global algorithm.
    pub global: GlobalAlgorithm,
    /// The local algorithm.
    pub local: LocalAlgorithm,
    /// Drives of the whole run (every start, both passes and the start points).
    pub evals: u32,
    /// Drives of the local passes together (0: no local pass).
    pub local_evals: u32,
    /// Independent starts.
    pub starts: u32,
    /// The run's seed.
    pub seed: u64,
    /// Population of the stochastic global algorithms (0: NLopt's default).
    pub population: u32,
    /// The local pass's initial step, as a fraction of each variable's range.
    pub local_step: f64,
    /// The local pass's relative tolerance on the variables.
    pub local_xtol: f64,
    /// Where the starts begin.
    pub start_points: StartPoints,
}

/// Why a run could not be done.
#[derive(Debug, Error)]
pub enum RunError {
    /// Budgets that cannot be shared among the starts.
    #[error("{0}")]
    Budget(String),
    /// The optimization layer refused or failed.
    #[error(transparent)]
    Optimize(#[from] OptimizeError),
    /// The log could not be written.
    #[error(transparent)]
    Log(#[from] LogError),
    /// The resumed log does not replay: the run asks for another point than the log holds.
    #[error("the log does not replay: start {start} evaluation {index} is at another point than the log's ({detail}); it is from other settings or another version of the model")]
    Replay {
        /// The start.
        start: usize,
        /// The evaluation.
        index: usize,
        /// Which coordinate differs.
        detail: String,
    },
}

impl RunSettings {
    /// Each start's (global, local) budget: the run's drives shared as evenly as possible, the
    /// first starts taking the remainder; every start spends one drive on its start point.
    pub fn budgets(&self) -> Result<Vec<(u32, u32)>, RunError> {
        let n = self.starts;
        if n == 0 {
            return Err(RunError::Budget("at least one start is needed".into()));
        }
        if self.evals < n + self.local_evals {
            return Err(RunError::Budget(format!(
                "{} drives cannot give {n} starts their start point and {} local drives (at least {} needed)",
                self.evals,
                self.local_evals,
                n + self.local_evals
            )));
        }
        let share = |total: u32, k: u32| total / n + u32::from(k < total % n);
        Ok((0..n)
            .map(|k| {
                let all = share(self.evals, k);
                let local = share(self.local_evals, k);
                (all - 1 - local, local)
            })
            .collect())
    }

    /// The settings as the log's header keeps them.
    pub fn to_json(&self) -> Value {
        json!(self)
    }

    /// The seed of start `k` (SplitMix64's finaliser of seed and start number, so neighbouring
    /// seeds and starts give unrelated streams).
    pub fn start_seed(&self, k: usize) -> u64 {
        let mut z = self
            .seed
            .wrapping_add(0x9E37_79B9_7F4A_7C15_u64.wrapping_mul(k as u64 + 1));
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// The start point of start `k`.
    pub fn start_point(&self, problem: &SwingProblem, k: usize) -> Vec<f64> {
        if k == 0 && self.start_points == StartPoints::File {
            return problem.file_point();
        }
        let mut rng = XorShiftRng::seed_from_u64(self.start_seed(k));
        // 53 random bits: a uniform double in [0, 1).
        problem.draw(|| (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64))
    }
}

/// One finished drive, as the run's observer sees it.
#[derive(Clone, Copy, Debug)]
pub struct Event<'a> {
    /// The start.
    pub start: usize,
    /// Its evaluation number.
    pub index: usize,
    /// The pass.
    pub pass: Pass,
    /// The outcome.
    pub outcome: &'a Outcome,
    /// Whether it came from the resumed log.
    pub reused: bool,
}

/// What drives the run besides its settings.
pub struct Control<'a> {
    /// Threads running starts.
    pub threads: usize,
    /// The log to append every new drive to.
    pub log: Option<&'a Log>,
    /// The resumed log.
    pub replay: Option<&'a Replay>,
    /// Polled after every drive; true ends the run (Ctrl-C, a time limit).
    pub stop: &'a (dyn Fn() -> bool + Sync),
    /// Called after every drive (progress).
    pub observe: &'a (dyn Fn(&Event) + Sync),
}

/// One start's result.
#[derive(Clone, Debug, Serialize)]
pub struct StartResult {
    /// The start's number.
    pub start: usize,
    /// Where it began.
    pub x0: Vec<f64>,
    /// Its fit.
    pub fit: Fit,
    /// Best score so far after each of its evaluations (for convergence curves).
    pub best_after: Vec<f64>,
}

/// The result of a run.
#[derive(Clone, Debug, Serialize)]
pub struct RunResult {
    /// Every start, in start order.
    pub starts: Vec<StartResult>,
    /// The start with the best score (the lowest start number among equals).
    pub best: usize,
    /// Drives in all (reused included).
    pub evaluations: usize,
    /// Drives taken from the resumed log.
    pub reused: usize,
    /// Drives discarded by a rule.
    pub discarded: usize,
    /// Drives that failed.
    pub failed: usize,
    /// Whether the run was stopped before its budget was spent.
    pub stopped: bool,
    /// Wall time, s.
    pub seconds: f64,
}

impl RunResult {
    /// The best start.
    pub fn best_start(&self) -> &StartResult {
        &self.starts[self.best]
    }
}

/// Counts shared by the starts.
#[derive(Default)]
struct Tally {
    evaluations: AtomicUsize,
    reused: AtomicUsize,
    discarded: AtomicUsize,
    failed: AtomicUsize,
}

/// Runs the starts of `settings` on `problem` with `evaluator` (see the module docs).
pub fn run(
    problem: &SwingProblem,
    evaluator: &dyn Evaluate,
    settings: &RunSettings,
    control: &Control<'_>,
) -> Result<RunResult, RunError> {
    let budgets = settings.budgets()?;
    let began = Instant::now();
    let next = AtomicUsize::new(0);
    let stopped = AtomicBool::new(false);
    let tally = Tally::default();
    let results: Mutex<Vec<Option<Result<StartResult, RunError>>>> =
        Mutex::new((0..budgets.len()).map(|_| None).collect());
    let workers = control.threads.clamp(1, budgets.len());
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                if k >= budgets.len() {
                    break;
                }
                let r = one_start(
                    problem,
                    evaluator,
                    settings,
                    control,
                    (k, budgets[k]),
                    &tally,
                    &stopped,
                );
                if r.is_err() {
                    stopped.store(true, Ordering::SeqCst);
                }
                results.lock().unwrap_or_else(|p| p.into_inner())[k] = Some(r);
            });
        }
    });
    let mut starts = Vec::with_capacity(budgets.len());
    for r in results.into_inner().unwrap_or_else(|p| p.into_inner()) {
        match r {
            Some(r) => starts.push(r?),
            None => unreachable!("every start is taken by a worker"),
        }
    }
    let best = (0..starts.len())
        .min_by(|&a, &b| {
            starts[a]
                .fit
                .value
                .total_cmp(&starts[b].fit.value)
                .then(a.cmp(&b))
        })
        .unwrap_or(0);
    Ok(RunResult {
        best,
        evaluations: tally.evaluations.into_inner(),
        reused: tally.reused.into_inner(),
        discarded: tally.discarded.into_inner(),
        failed: tally.failed.into_inner(),
        stopped: stopped.load(Ordering::SeqCst),
        seconds: began.elapsed().as_secs_f64(),
        starts,
    })
}

fn one_start(
    problem: &SwingProblem,
    evaluator: &dyn Evaluate,
    settings: &RunSettings,
    control: &Control<'_>,
    (k, (global_evals, local_evals)): (usize, (u32, u32)),
    tally: &Tally,
    stopped: &AtomicBool,
) -> Result<StartResult, RunError> {
    let x0 = settings.start_point(problem, k);
    let mut fit_settings = optimize::Settings {
        seed: settings.start_seed(k),
        failure_value: FAILURE_SCORE,
        ..optimize::Settings::default()
    };
    fit_settings.global.algorithm = settings.global;
    fit_settings.global.budget = Budget::evals(global_evals);
    fit_settings.global.population = settings.population;
    fit_settings.local.algorithm = settings.local;
    fit_settings.local.budget = Budget {
        max_evals: local_evals,
        xtol_rel: settings.local_xtol,
        ftol_rel: 0.0,
    };
    fit_settings.local.step_fraction = settings.local_step;

    // The objective leaves its outcome here for the observer, which knows the pass.
    let last: RefCell<Option<(Outcome, bool)>> = RefCell::new(None);
    let failure: RefCell<Option<RunError>> = RefCell::new(None);
    let count = RefCell::new(0usize);
    let best_after = RefCell::new(Vec::new());
    let objective = |x: &[f64]| {
        let index = {
            let mut c = count.borrow_mut();
            *c += 1;
            *c - 1
        };
        let logged = control.replay.and_then(|r| r.records.get(&(k, index)));
        let (outcome, reused) = match logged {
            Some(r) => {
                if let Some(j) =
                    (0..x.len()).find(|&j| r.x.get(j).map(|v| v.to_bits()) != Some(x[j].to_bits()))
                {
                    *failure.borrow_mut() = Some(RunError::Replay {
                        start: k,
                        index,
                        detail: format!(
                            "`{}` = {} here, {:?} in the log",
                            problem.variables()[j].name,
                            x[j],
                            r.x.get(j)
                        ),
                    });
                    return f64::NAN;
                }
                (r.outcome.clone(), true)
            }
            None => (evaluator.evaluate(x), false),
        };
        let score = outcome.score;
        *last.borrow_mut() = Some((outcome, reused));
        score
    };
    let observer = |e: &Evaluation| {
        if failure.borrow().is_some() {
            return ControlFlow::Break(());
        }
        let Some((outcome, reused)) = last.borrow_mut().take() else {
            return ControlFlow::Break(());
        };
        {
            let mut b = best_after.borrow_mut();
            let prev = b.last().copied().unwrap_or(f64::INFINITY);
            b.push(if outcome.score < prev {
                outcome.score
            } else {
                prev
            });
        }
        tally.evaluations.fetch_add(1, Ordering::SeqCst);
        if reused {
            tally.reused.fetch_add(1, Ordering::SeqCst);
        }
        if outcome.error.is_some() {
            tally.failed.fetch_add(1, Ordering::SeqCst);
        } else if outcome.discarded.is_some() {
            tally.discarded.fetch_add(1, Ordering::SeqCst);
        }
        if !reused {
            if let Some(log) = control.log {
                let record = Record {
                    start: k,
                    index: e.index,
                    pass: e.pass.to_string(),
                    x: e.x.to_vec(),
                    outcome: outcome.clone(),
                };
                if let Err(err) = log.append(&record) {
                    *failure.borrow_mut() = Some(err.into());
                    return ControlFlow::Break(());
                }
            }
        }
        (control.observe)(&Event {
            start: k,
            index: e.index,
            pass: e.pass,
            outcome: &outcome,
            reused,
        });
        if stopped.load(Ordering::SeqCst) || (control.stop)() {
            stopped.store(true, Ordering::SeqCst);
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    };
    let fit = optimize::fit_controlled(objective, &x0, &problem.bounds(), &fit_settings, observer);
    if let Some(e) = failure.into_inner() {
        return Err(e);
    }
    Ok(StartResult {
        start: k,
        x0,
        fit: fit?,
        best_after: best_after.into_inner(),
    })
}

/// Checks that the resumed log belongs to this model: the first logged drive is driven again
/// and must score the logged number, bit for bit (a changed golfer, club or flight model changes
/// it). Returns the error that says which differs.
pub fn verify_replay(evaluator: &dyn Evaluate, replay: &Replay) -> Result<(), String> {
    let Some(first) = replay.order.first().and_then(|k| replay.records.get(k)) else {
        return Ok(());
    };
    let now = evaluator.evaluate(&first.x);
    let logged = first.outcome.score;
    if now.score.to_bits() == logged.to_bits() || (now.score.is_nan() && logged.is_nan()) {
        Ok(())
    } else {
        Err(format!(
            "its first drive (start {} evaluation {}) scores {} with this model, the log says {logged}: the log is from a different golfer, club or flight model",
            first.start, first.index, now.score
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::golf::swing;

    fn settings(evals: u32, local_evals: u32, starts: u32) -> RunSettings {
        RunSettings {
            global: GlobalAlgorithm::Crs2Lm,
            local: LocalAlgorithm::Sbplx,
            evals,
            local_evals,
            starts,
            seed: 5,
            population: 0,
            local_step: 0.05,
            local_xtol: 1e-4,
            start_points: StartPoints::Random,
        }
    }

    #[test]
    fn the_budget_is_shared_exactly_among_the_starts() {
        let b = settings(323, 81, 4).budgets().unwrap();
        assert_eq!(b, vec![(59, 21), (60, 20), (60, 20), (59, 20)]);
        let total: u32 = b.iter().map(|(g, l)| 1 + g + l).sum();
        assert_eq!(total, 323);
        assert!(settings(5, 4, 2).budgets().is_err());
        assert!(settings(5, 0, 0).budgets().is_err());
        assert_eq!(settings(6, 4, 2).budgets().unwrap(), vec![(0, 2), (0, 2)]);
    }

    #[test]
    fn start_points_are_inside_the_bounds_and_depend_only_on_seed_and_start() {
        let problem = SwingProblem::new(swing::table1().unwrap());
        let s = settings(100, 0, 3);
        let points: Vec<Vec<f64>> = (0..3).map(|k| s.start_point(&problem, k)).collect();
        for p in &points {
            for (x, v) in p.iter().zip(problem.variables()) {
                assert!(*x >= v.lower && *x <= v.upper, "{} = {x}", v.name);
            }
        }
        assert_ne!(points[0], points[1]);
        assert_eq!(s.start_point(&problem, 1), points[1]);
        let file_first = RunSettings {
            start_points: StartPoints::File,
            ..s
        };
        assert_eq!(file_first.start_point(&problem, 0), problem.file_point());
        assert_eq!(file_first.start_point(&problem, 1), points[1]);
    }
}
