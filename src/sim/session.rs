//! [`Session`]: many runs of one compiled model on one integrator.
//!
//! Creating a SUNDIALS integrator (its context, vectors, matrix and linear solver, root-finding
//! arrays and options) costs some microseconds: nothing next to a swing, but a few per cent of a
//! ball flight, and an application such as the drive makes many short runs of the same model
//! (16 impacts and 16 flights per drive). A session keeps the integrator of its last run and
//! starts the next run on it with `reinit_with` (SUNDIALS' re-initialisation plus every option
//! applied again), so a run on a session is the run `sim::simulate` would make, to the bit: the
//! same validation, start values, consistent initialisation, event handling, recording, errors
//! and statistics (`sim::run` is the one body of both). A run that needs another integrator
//! (the other family, another CVODE method or linear solver) replaces the one kept.
//!
//! A session borrows its model and is `Send` but not shared: one per thread (or per task), which
//! keeps the hot path free of locks; the compiled model itself stays shared by every thread.

use fairway_solver::{Cvode, CvodeOptions, Ida, IdaOptions, SolverError};

use super::adapter::{Adapter, DaeAdapter, Inputs, OdeAdapter};
use super::error::SimError;
use super::model::CompiledModel;
use super::options::SimOptions;
use super::record::{MemorySink, RunSummary, Sink};
use super::result::SimResult;
use super::run::{memory_result, run};
use crate::eval::{CompiledDae, CompiledOde};

/// Runs of one compiled model that share an integrator (see the module documentation). The
/// methods are those of the free functions [`simulate`](super::simulate),
/// [`simulate_into`](super::simulate_into), [`simulate_from`](super::simulate_from) and
/// [`simulate_from_into`](super::simulate_from_into), which run on a session of their own.
pub struct Session<'m> {
    model: &'m CompiledModel,
    integrators: Integrators<'m>,
}

impl std::fmt::Debug for Session<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session")
            .field("model", &self.model.name())
            .field("ida", &self.integrators.ida.is_some())
            .field("cvode", &self.integrators.cvode.is_some())
            .finish()
    }
}

impl<'m> Session<'m> {
    /// A session for `model`; its integrator is created by the first run.
    pub fn new(model: &'m CompiledModel) -> Self {
        Session {
            model,
            integrators: Integrators::default(),
        }
    }

    /// The model the session runs.
    pub fn model(&self) -> &'m CompiledModel {
        self.model
    }

    /// [`simulate`](super::simulate) on this session's integrator.
    pub fn simulate(&mut self, p: &[f64], opts: &SimOptions) -> Result<SimResult, SimError> {
        self.simulate_from(p, &[], opts)
    }

    /// [`simulate_into`](super::simulate_into) on this session's integrator.
    pub fn simulate_into(
        &mut self,
        p: &[f64],
        opts: &SimOptions,
        sink: &mut dyn Sink,
    ) -> Result<RunSummary, SimError> {
        self.simulate_from_into(p, &[], opts, sink)
    }

    /// [`simulate_from`](super::simulate_from) on this session's integrator.
    pub fn simulate_from(
        &mut self,
        p: &[f64],
        start: &[(String, f64)],
        opts: &SimOptions,
    ) -> Result<SimResult, SimError> {
        let mut sink = MemorySink::default();
        let run = self.simulate_from_into(p, start, opts, &mut sink)?;
        Ok(memory_result(sink, run))
    }

    /// [`simulate_from_into`](super::simulate_from_into) on this session's integrator.
    pub fn simulate_from_into(
        &mut self,
        p: &[f64],
        start: &[(String, f64)],
        opts: &SimOptions,
        sink: &mut dyn Sink,
    ) -> Result<RunSummary, SimError> {
        run(self.model, &mut self.integrators, p, start, opts, sink)
    }
}

/// The integrator a session keeps: at most one of the two families at a time.
#[derive(Default)]
pub(super) struct Integrators<'m> {
    ida: Option<Ida<DaeAdapter<'m>>>,
    cvode: Option<Cvode<OdeAdapter<'m>>>,
}

impl<'m> Integrators<'m> {
    /// An IDA integrator for `dae` with parameters `p` (the evaluators'), at `t0` from `y0`,
    /// `yp0`, with options `o`: the kept one re-initialised when it accepts `o`, else a new one.
    pub(super) fn ida(
        &mut self,
        dae: &'m CompiledDae,
        p: &[f64],
        t0: f64,
        y0: &[f64],
        yp0: &[f64],
        o: &IdaOptions,
    ) -> Result<&mut Ida<DaeAdapter<'m>>, SolverError> {
        self.cvode = None;
        // Fresh inputs, as a new adapter has: held modes from the start point, unmasked
        // crossings, no fault recorded.
        let inputs = Inputs::at_start(dae, p, t0, y0, yp0);
        let ida = match self.ida.take() {
            Some(mut ida) if ida.accepts(o) => {
                ida.system_mut().inputs = inputs;
                ida.reinit_with(t0, y0, yp0, o)?;
                ida
            }
            _ => Ida::new(Adapter { model: dae, inputs }, t0, y0, yp0, o)?,
        };
        Ok(self.ida.insert(ida))
    }

    /// A CVODE integrator for `ode`, as [`ida`](Self::ida).
    pub(super) fn cvode(
        &mut self,
        ode: &'m CompiledOde,
        p: &[f64],
        t0: f64,
        y0: &[f64],
        o: &CvodeOptions,
    ) -> Result<&mut Cvode<OdeAdapter<'m>>, SolverError> {
        self.ida = None;
        let inputs = Inputs::at_start(ode, p, t0, y0, &[]);
        let cv = match self.cvode.take() {
            Some(mut cv) if cv.accepts(o) => {
                cv.system_mut().inputs = inputs;
                cv.reinit_with(t0, y0, o)?;
                cv
            }
            _ => Cvode::new(Adapter { model: ode, inputs }, t0, y0, o)?,
        };
        Ok(self.cvode.insert(cv))
    }
}
