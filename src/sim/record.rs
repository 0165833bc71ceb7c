//! Recording results as the integration goes: the simulation loop hands each recorded row to a
//! [`Sink`] and keeps nothing itself, so memory does not grow with the number of output times.
//! [`MemorySink`] keeps the rows (the [`SimResult`](super::SimResult) of
//! [`simulate`](super::simulate)); the command line streams them to a CSV file.
//!
//! Between the loop and the sink sits the `Recorder`: it evaluates the model's outputs at the
//! current point, picks the selected columns ([`VarSelection`](super::VarSelection)), refuses a
//! non-finite value unless allowed, and counts rows against [`SimOptions::max_rows`]. Its
//! buffers are sized once, so recording a row allocates nothing.

use thiserror::Error;

use fairway_solver::Stats;

use super::adapter::Integrator;
use super::error::SimError;
use super::model::CompiledModel;
use super::options::SimOptions;
use super::result::{EventRecord, RestartCounts};

/// A sink could not take a row (a full disk, a closed pipe).
#[derive(Debug, Error)]
pub enum RecordError {
    /// Writing failed.
    #[error("cannot write the results: {0}")]
    Io(#[from] std::io::Error),
}

/// Where recorded rows go, in time order.
pub trait Sink {
    /// Called once, before the first row, with the recorded columns' names (without `time`).
    fn begin(&mut self, names: &[String]) -> Result<(), RecordError>;
    /// One row: the time (s) and the value of each column, in the order of `begin`'s names.
    fn row(&mut self, t: f64, values: &[f64]) -> Result<(), RecordError>;
    /// An event fired (called after the row recorded just before its actions).
    fn event(&mut self, _event: &EventRecord) -> Result<(), RecordError> {
        Ok(())
    }
    /// Called once after the last row of a run that reached its end (not after a failure).
    fn end(&mut self) -> Result<(), RecordError> {
        Ok(())
    }
}

/// Keeps every row in memory (what [`simulate`](super::simulate) returns).
#[derive(Clone, Debug, Default)]
pub struct MemorySink {
    /// Column names.
    pub names: Vec<String>,
    /// Recorded times, s.
    pub times: Vec<f64>,
    /// `rows[k][j]`: column `j` at `times[k]`.
    pub rows: Vec<Vec<f64>>,
}

impl Sink for MemorySink {
    fn begin(&mut self, names: &[String]) -> Result<(), RecordError> {
        self.names = names.to_vec();
        Ok(())
    }

    fn row(&mut self, t: f64, values: &[f64]) -> Result<(), RecordError> {
        self.times.push(t);
        self.rows.push(values.to_vec());
        Ok(())
    }
}

/// Discards every row (a run whose summary is all that is wanted).
#[derive(Clone, Copy, Debug, Default)]
pub struct Discard;

impl Sink for Discard {
    fn begin(&mut self, _names: &[String]) -> Result<(), RecordError> {
        Ok(())
    }

    fn row(&mut self, _t: f64, _values: &[f64]) -> Result<(), RecordError> {
        Ok(())
    }
}

/// What a run did, apart from its rows.
#[derive(Clone, Debug)]
pub struct RunSummary {
    /// Names of every flat variable (the columns of `final_values`).
    pub all_names: Vec<String>,
    /// Every flat variable at the last recorded time (whatever the selection: one row is cheap,
    /// and summaries print final values by name).
    pub final_values: Vec<f64>,
    /// The last recorded time, s.
    pub t_final: f64,
    /// Rows recorded.
    pub rows: u64,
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

impl RunSummary {
    /// The final value of a variable by name.
    pub fn final_value(&self, name: &str) -> Option<f64> {
        let j = self.all_names.iter().position(|n| n == name)?;
        self.final_values.get(j).copied()
    }
}

/// Evaluates, selects, checks and counts rows for a [`Sink`] (see the module doc).
pub(super) struct Recorder<'s> {
    sink: &'s mut dyn Sink,
    /// Recorded columns: indices into the outputs, with their names.
    columns: Vec<usize>,
    names: Vec<String>,
    /// Every output at the last recorded time (variables first, then re-initialisation values).
    pub(super) outputs: Vec<f64>,
    yp: Vec<f64>,
    row: Vec<f64>,
    n_vars: usize,
    rows: u64,
    max_rows: u64,
    allow_nonfinite: bool,
    t_last: f64,
}

impl<'s> Recorder<'s> {
    /// A recorder for `model` under `opts` (the selection resolved against the model).
    pub(super) fn new(
        model: &CompiledModel,
        opts: &SimOptions,
        sink: &'s mut dyn Sink,
    ) -> Result<Self, SimError> {
        let ids = model.select_vars(&opts.vars)?;
        let columns: Vec<usize> = ids.iter().map(|v| v.index()).collect();
        let names = ids
            .iter()
            .map(|&v| model.vars().name(v).to_string())
            .collect();
        Ok(Self {
            sink,
            row: vec![0.0; columns.len()],
            columns,
            names,
            outputs: vec![0.0; model.dae().n_outputs()],
            yp: vec![0.0; model.slots().len()],
            n_vars: model.n_vars(),
            rows: 0,
            max_rows: opts.max_rows,
            allow_nonfinite: opts.allow_nonfinite,
            t_last: opts.t_start,
        })
    }

    /// Passes the column names to the sink.
    pub(super) fn begin(&mut self) -> Result<(), SimError> {
        self.sink.begin(&self.names)?;
        Ok(())
    }

    /// Records the integrator's current point.
    pub(super) fn record(&mut self, integ: &mut dyn Integrator) -> Result<(), SimError> {
        let t = integ.time();
        if self.rows >= self.max_rows {
            return Err(SimError::RowLimit {
                limit: self.max_rows,
                t,
            });
        }
        integ.derivative(&mut self.yp);
        integ.outputs(&self.yp, &mut self.outputs);
        for (slot, &j) in self.row.iter_mut().zip(&self.columns) {
            *slot = self.outputs[j];
        }
        if !self.allow_nonfinite {
            if let Some(k) = self.row.iter().position(|v| !v.is_finite()) {
                return Err(SimError::NonFiniteOutput {
                    name: self.names[k].clone(),
                    value: self.row[k],
                    t,
                    culprit: None,
                });
            }
        }
        self.sink.row(t, &self.row)?;
        self.rows += 1;
        self.t_last = t;
        Ok(())
    }

    /// Tells the sink about an event.
    pub(super) fn event(&mut self, e: &EventRecord) -> Result<(), SimError> {
        self.sink.event(e)?;
        Ok(())
    }

    /// Ends the run: the sink's `end`, and what the summary needs from the recorder.
    pub(super) fn finish(self) -> Result<(Vec<f64>, f64, u64), SimError> {
        self.sink.end()?;
        let mut finals = self.outputs;
        finals.truncate(self.n_vars);
        Ok((finals, self.t_last, self.rows))
    }
}
