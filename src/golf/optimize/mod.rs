//! The swing optimizer of \[McNally2018] §2.3, made real: the 13 Table-1 variables are searched
//! inside the swing file's bounds for the longest carry of the drive, under the drive's discard
//! rules, with NLopt's global and local algorithms standing in for the paper's genetic algorithm
//! and pattern search (`fairway optimize`, docs/optimization.md).
//!
//! Files: [`problem`] (the variables, their bounds, a point as a swing file), [`objective`]
//! (the score of a drive, the penalty of a discarded one), [`evaluate`] (the one interface the
//! drives are asked through), [`multistart`] (independent seeded starts on the cores,
//! reproducible whatever the thread count, resumable), [`log`] (the JSON-lines log every drive
//! is appended to).

pub mod evaluate;
pub mod log;
pub mod multistart;
pub mod objective;
pub mod problem;

pub use evaluate::{DriveEvaluator, Evaluate};
pub use multistart::{run, Control, Event, RunError, RunResult, RunSettings, StartPoints};
pub use objective::Outcome;
pub use problem::{ProblemError, SwingProblem};
