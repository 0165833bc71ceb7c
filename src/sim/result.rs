//! What a simulation returns.

use fairway_solver::Stats;

/// An event that happened.
#[derive(Clone, Debug, PartialEq)]
pub struct EventRecord {
    /// When, s.
    pub t: f64,
    /// Which (the event's name).
    pub name: String,
}

/// How often the event loop restarted the integrator, and how often it went on over a switch.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RestartCounts {
    /// Re-initialisations of the integrator after the start: at events whose actions changed
    /// something, at switches that make the residual jump, after a probe step that settles a
    /// condition, and where a root function's masking changed.
    pub restarts: u64,
    /// Switches of conditions the equations read that were continuous at the run's resolution
    /// and integrated through without a restart ([`RestartPolicy`](super::RestartPolicy)).
    pub continued: u64,
}

/// Recorded trajectories and what the integrator did.
#[derive(Clone, Debug)]
pub struct SimResult {
    /// Names of the recorded variables (columns of `rows`).
    pub names: Vec<String>,
    /// Recorded times, s (an event, or a switch of a held `if`, appears twice: before and
    /// after it).
    pub times: Vec<f64>,
    /// `rows[k][j]` is variable `names[j]` at `times[k]`.
    pub rows: Vec<Vec<f64>>,
    /// Events in the order they happened.
    pub events: Vec<EventRecord>,
    /// Integrator statistics summed over the whole run (restarts included).
    pub stats: Stats,
    /// Restarts and switches integrated through.
    pub restarts: RestartCounts,
    /// The integrator used.
    pub solver: &'static str,
    /// The event that stopped the run early, if any.
    pub stopped_by: Option<String>,
}

impl SimResult {
    /// Column index of a variable.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The last recorded value of a variable.
    pub fn final_value(&self, name: &str) -> Option<f64> {
        let j = self.column(name)?;
        self.rows.last().map(|r| r[j])
    }

    /// The trajectory of a variable.
    pub fn series(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.column(name)?;
        Some(self.rows.iter().map(|r| r[j]).collect())
    }
}
