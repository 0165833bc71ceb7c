//! The compiled model: compiled once from a model file, then simulated many times with
//! different parameter vectors. Immutable and `Send + Sync`; each simulation makes its own
//! workspace.

use crate::eval::{CompiledDae, CompiledOde, DaeSpec, EvalError, OdeSpec, ParamPrograms};
use crate::expr::CmpOp;
use crate::reduce::{ReducedSystem, StructureReport};
use crate::units::Dimension;

/// An event as the simulator needs it.
#[derive(Clone, Debug)]
pub struct EventInfo {
    /// Name for reports.
    pub name: String,
    /// SUNDIALS root direction: −1 when the condition `lhs < rhs` becomes true (lhs − rhs
    /// falls through zero), +1 for `lhs > rhs`.
    pub direction: i32,
    /// `(y slot, index into the outputs)` of each re-initialisation.
    pub reinit: Vec<(usize, usize)>,
    /// Whether the simulation stops.
    pub stop: bool,
}

/// A model ready to simulate.
#[derive(Clone, Debug)]
pub struct CompiledModel {
    /// Model name.
    pub name: String,
    /// The residual system (always available; IDA integrates it).
    pub dae: CompiledDae,
    /// The explicit ODE form, when the model reduced to one (CVODE integrates it).
    pub ode: Option<CompiledOde>,
    /// Names of the y slots.
    pub y_names: Vec<String>,
    /// Number of states (the first y slots).
    pub n_states: usize,
    /// Names of the recorded variables (every flat variable).
    pub var_names: Vec<String>,
    /// Parameter names.
    pub param_names: Vec<String>,
    /// Declared unit text and dimension of each parameter (values are SI).
    pub param_units: Vec<(String, Dimension)>,
    /// Events, in the order of the user root functions.
    pub events: Vec<EventInfo>,
    /// What the structural simplification did.
    pub report: StructureReport,
    /// Parameter defaults and start values, compiled (evaluated once per simulation).
    programs: ParamPrograms,
}

impl CompiledModel {
    /// Compiles the reduced system into evaluators.
    pub fn compile(mut sys: ReducedSystem) -> Result<Self, EvalError> {
        let n_p = sys.param_names.len();
        let n_vars = sys.var_values.len();
        let mut outputs = sys.var_values.clone();
        let mut roots = Vec::with_capacity(sys.events.len());
        let mut events = Vec::with_capacity(sys.events.len());
        for ev in &sys.events {
            roots.push(sys.arena.sub(ev.lhs, ev.rhs));
            let mut reinit = Vec::new();
            for &(slot, value) in &ev.reinit {
                reinit.push((slot, outputs.len()));
                outputs.push(value);
            }
            events.push(EventInfo {
                name: ev.name.clone(),
                direction: match ev.cmp {
                    CmpOp::Lt | CmpOp::Le => -1,
                    CmpOp::Gt | CmpOp::Ge => 1,
                },
                reinit,
                stop: ev.stop,
            });
        }
        let n_y = sys.y_names.len();
        let dae = CompiledDae::compile(
            &mut sys.arena,
            &DaeSpec {
                n_y,
                n_p,
                residuals: sys.residuals.clone(),
                roots: roots.clone(),
                outputs: outputs.clone(),
            },
        )?;
        let ode = match &sys.ode_rhs {
            Some(rhs) => Some(CompiledOde::compile(
                &mut sys.arena,
                &OdeSpec {
                    n_y,
                    n_p,
                    rhs: rhs.clone(),
                    roots,
                    outputs,
                },
            )?),
            None => None,
        };
        debug_assert!(n_vars <= dae.n_outputs());
        let programs = ParamPrograms::compile(&sys.arena, &sys.param_values, &sys.y_start)?;
        Ok(Self {
            name: sys.name,
            dae,
            ode,
            y_names: sys.y_names,
            n_states: sys.n_states,
            var_names: sys.var_names,
            param_names: sys.param_names,
            param_units: sys.param_units,
            events,
            report: sys.report,
            programs,
        })
    }

    /// Index of a parameter by its dotted name.
    pub fn param_index(&self, name: &str) -> Option<usize> {
        self.param_names.iter().position(|n| n == name)
    }

    /// Index of a recorded variable by its dotted name.
    pub fn var_index(&self, name: &str) -> Option<usize> {
        self.var_names.iter().position(|n| n == name)
    }

    /// The parameter vector with the defaults of the model file.
    pub fn default_parameters(&self) -> Vec<f64> {
        self.parameters_with(&[])
    }

    /// The parameter vector with some parameters set to given values; parameters whose default
    /// is an expression of others are recomputed from the new values.
    pub fn parameters_with(&self, overrides: &[(usize, f64)]) -> Vec<f64> {
        self.programs.parameters(overrides)
    }

    /// Start values of the y slots for parameters `p` (derivatives start at zero; the
    /// integrator makes them consistent).
    pub fn start_values(&self, p: &[f64]) -> Vec<f64> {
        self.programs.starts(p)
    }

    /// Number of recorded variables.
    pub fn n_vars(&self) -> usize {
        self.var_names.len()
    }
}
