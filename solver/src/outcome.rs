//! What a successful `solve` call returns, and how far it should go.

/// How far one `solve` call integrates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mode {
    /// Integrate past `tout` internally and interpolate the solution at `tout` (`IDA_NORMAL`).
    #[default]
    Normal,
    /// Take one internal step towards `tout` and return there (`IDA_ONE_STEP`).
    OneStep,
}

/// A successful return of `solve`: where the integrator stopped and why.
///
/// Failures are [`crate::SolverError`]s; these are ordinary outcomes.
#[derive(Debug, Clone, PartialEq)]
pub enum StepOutcome {
    /// Reached `tout` (normal mode) or completed one internal step (one-step mode) at `t`.
    Reached {
        /// Time of the returned solution.
        t: f64,
    },
    /// One or more root functions crossed zero at `t`.
    Root {
        /// Time of the root (located to within SUNDIALS' root tolerance, about `100 * eps * t`).
        t: f64,
        /// One entry per root function: `+1` it crossed rising, `-1` falling, `0` it did not cross.
        which: Vec<i32>,
    },
    /// Reached the stop time set by `set_stop_time` or the options. The stop time is then
    /// cleared, so the next `solve` continues past it unless a new one is set.
    StopTime {
        /// Time of the returned solution (the stop time).
        t: f64,
    },
}

impl StepOutcome {
    /// The time of the returned solution, whatever the outcome.
    pub fn t(&self) -> f64 {
        match *self {
            StepOutcome::Reached { t }
            | StepOutcome::Root { t, .. }
            | StepOutcome::StopTime { t } => t,
        }
    }
}
