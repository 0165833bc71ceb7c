//! The one door through which the optimizer drives a swing ([`Evaluate`]), and its in-process
//! implementation ([`DriveEvaluator`]).
//!
//! The optimizer's concurrency comes from its independent starts ([`super::multistart`]): each
//! start's thread asks for one drive at a time and waits for it. An evaluator that sends the
//! drive to another process (a rank of an MPI job) and waits for the answer implements the same
//! trait, and the optimizer does not change: `--threads` starts in flight are `--threads` drives
//! in flight, wherever they run.

use std::time::Instant;

use crate::golf::drive::{DriveError, DriveOptions, Driver};
use crate::golf::swing::SwingError;
use crate::sim::ParamSet;

use super::objective::Outcome;
use super::problem::SwingProblem;

/// Drives the swing at a point of the problem's space. Called from several threads at once.
pub trait Evaluate: Sync {
    /// The outcome of the drive of point `x` (13 values in Table 1's order). A drive that
    /// cannot be computed is an [`Outcome::failed`], never a panic.
    fn evaluate(&self, x: &[f64]) -> Outcome;
}

/// Drives in this process, with a compiled [`Driver`] shared by every thread.
pub struct DriveEvaluator<'a> {
    driver: &'a Driver,
    problem: &'a SwingProblem,
    extra: ParamSet<'a>,
    options: DriveOptions,
}

impl<'a> DriveEvaluator<'a> {
    /// Drives with `driver` (golfer overrides `extra`, options `options`) the swings of
    /// `problem`.
    pub fn new(
        driver: &'a Driver,
        problem: &'a SwingProblem,
        extra: ParamSet<'a>,
        options: DriveOptions,
    ) -> Self {
        Self {
            driver,
            problem,
            extra,
            options,
        }
    }
}

impl Evaluate for DriveEvaluator<'_> {
    fn evaluate(&self, x: &[f64]) -> Outcome {
        let clock = Instant::now();
        let file = match self.problem.swing_at(x, "optimizer candidate") {
            Ok(f) => f,
            Err(e) => return Outcome::failed(e.to_string(), 0.0),
        };
        let reversed = file.order_violations(self.driver.swing_model().tau_deact());
        if !reversed.is_empty() {
            return Outcome::not_executable(&reversed);
        }
        let result = self.driver.drive(&file, &self.extra, &self.options);
        let wall_s = clock.elapsed().as_secs_f64();
        match result {
            Ok(d) => Outcome::of(&d, wall_s),
            Err(DriveError::Swing(SwingError::Metrics(m))) => Outcome::late(&m.what, wall_s),
            Err(e) => Outcome::failed(e.to_string(), wall_s),
        }
    }
}
