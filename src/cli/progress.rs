//! Progress of the long commands (`fit-aero`, `fit-swing`): a bar on a terminal (evaluations of
//! the budget, the best objective so far, evaluations per second, time left), a plain line to
//! stderr at every tenth of the budget otherwise (logs, CI), and the decision to stop when the
//! command's stop predicate says so (Ctrl-C, [`super::interrupt`]).

use std::io::IsTerminal;
use std::ops::ControlFlow;
use std::time::Instant;

use fairway::optimize::Evaluation;
use indicatif::{ProgressBar, ProgressStyle};

/// Tracks one fit's evaluations; [`Progress::observe`] is its observer.
pub struct Progress {
    what: &'static str,
    total: u64,
    done: u64,
    best: f64,
    began: Instant,
    bar: Option<ProgressBar>,
    stop: fn() -> bool,
    /// How the best objective is shown (`fairway optimize` shows a carry).
    shown: fn(f64) -> String,
}

impl Progress {
    /// A fit of command `what` with at most `total` evaluations (the budgets plus the start),
    /// stopping when `stop` returns true.
    pub fn new(what: &'static str, total: u64, stop: fn() -> bool) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let style = ProgressStyle::with_template(
                "{prefix} {bar:30} {pos}/{len} evaluations, best {msg}, {per_sec}, {eta} left",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar());
            let bar = ProgressBar::new(total).with_style(style);
            bar.set_prefix(what);
            bar
        });
        Self {
            what,
            total,
            done: 0,
            best: f64::INFINITY,
            began: Instant::now(),
            bar,
            stop,
            shown: |v| format!("{v:.6}"),
        }
    }

    /// Shows the best objective with `shown` instead of as a bare number.
    pub fn showing_best(mut self, shown: fn(f64) -> String) -> Self {
        self.shown = shown;
        self
    }

    /// Records one evaluation; breaks when the stop predicate says so.
    pub fn observe(&mut self, e: &Evaluation) -> ControlFlow<()> {
        self.record(!e.failed, e.value);
        if (self.stop)() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }

    /// Records one evaluation of objective `value` (`ok`: it did not fail), without deciding
    /// whether to go on.
    pub fn record(&mut self, ok: bool, value: f64) {
        self.done += 1;
        if ok && value < self.best {
            self.best = value;
        }
        match &self.bar {
            Some(bar) => {
                bar.set_message((self.shown)(self.best));
                bar.set_position(self.done);
            }
            None => {
                let tenth = (self.total / 10).max(1);
                if self.done % tenth == 0 {
                    eprintln!("{}", self.line());
                }
            }
        }
    }

    /// Removes the bar (the report follows on stdout).
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }

    /// `fit-aero: 200/2001 evaluations, best 1.234567, 150.2/s, about 12 s left`.
    fn line(&self) -> String {
        let secs = self.began.elapsed().as_secs_f64().max(1e-9);
        let rate = self.done as f64 / secs;
        let left = self.total.saturating_sub(self.done) as f64 / rate.max(1e-9);
        format!(
            "{}: {}/{} evaluations, best {}, {:.1}/s, about {:.0} s left",
            self.what,
            self.done,
            self.total,
            (self.shown)(self.best),
            rate,
            left
        )
    }
}
