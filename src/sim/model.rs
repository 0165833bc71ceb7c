//! The compiled model: compiled once from a model file, then simulated many times with
//! different parameter vectors. Immutable and `Send + Sync`; each simulation makes its own
//! workspace.
//!
//! Besides the evaluators it keeps one names table per kind of index (slots, flat variables,
//! parameters, events), each looked up by name through a hash map built once; the ids they hand
//! out are typed ([`SlotId`], [`FlatVarId`], [`ParamId`], [`EventId`]), so a column of the
//! recorded trajectory cannot be used as a parameter. Parameter vectors are built with
//! [`ParamSet`].

use crate::eval::{CompiledDae, CompiledOde, DaeSpec, EvalError, OdeSpec, ParamPrograms};
use crate::expr::{CmpOp, ExprId, Symbol};
use std::sync::Arc;

use crate::reduce::{
    EventId, FlatVarId, Names, ParamId, ParamTable, ReducedSystem, SlotId, SourceTable,
    StructureReport, Table,
};

use super::options::{OptionsError, VarSelection};
use super::params::ParamSet;

/// The name of the placeholder state of a model without unknowns (see
/// [`CompiledModel::compile`]); not a valid model name, so it cannot clash.
pub const PLACEHOLDER: &str = "(no unknowns)";

/// An event as the simulator needs it (its name is in [`CompiledModel::events`]).
#[derive(Clone, Debug)]
pub struct EventInfo {
    /// SUNDIALS root direction: −1 when the condition `lhs < rhs` becomes true (lhs − rhs
    /// falls through zero), +1 for `lhs > rhs`.
    pub direction: i32,
    /// `(slot, index into the outputs)` of each re-initialisation.
    pub reinit: Vec<(SlotId, usize)>,
    /// Whether the simulation stops.
    pub stop: bool,
}

/// A model ready to simulate.
#[derive(Clone, Debug)]
pub struct CompiledModel {
    name: String,
    dae: CompiledDae,
    ode: Option<CompiledOde>,
    slots: Names<SlotId>,
    n_states: usize,
    vars: Names<FlatVarId>,
    outputs: Vec<FlatVarId>,
    params: ParamTable,
    events: Table<EventId, EventInfo>,
    report: StructureReport,
    /// Parameter defaults and start values, compiled (evaluated once per simulation).
    programs: ParamPrograms,
    /// The equations as written, read only to explain a run-time fault (shared by clones).
    sources: Arc<SourceTable>,
}

impl CompiledModel {
    /// Compiles the reduced system into evaluators.
    pub fn compile(mut sys: ReducedSystem) -> Result<Self, EvalError> {
        let n_p = sys.params().len();
        let n_vars = sys.var_values().len();
        let mut outputs: Vec<ExprId> = sys.var_values().iter().map(|e| e.id()).collect();
        let ids: Vec<EventId> = sys.events().names().ids().collect();
        let roots: Vec<ExprId> = ids.into_iter().map(|k| sys.crossing(k).id()).collect();
        // Each re-initialisation value is one more output, after the recorded variables.
        let events = sys.events().map(|ev| EventInfo {
            direction: match ev.cmp {
                CmpOp::Lt | CmpOp::Le => -1,
                CmpOp::Gt | CmpOp::Ge => 1,
            },
            reinit: ev
                .reinit
                .iter()
                .map(|&(slot, value)| {
                    outputs.push(value.id());
                    (slot, outputs.len() - 1)
                })
                .collect(),
            stop: ev.stop,
        });
        let ids = |es: &[crate::reduce::SlotExpr]| es.iter().map(|e| e.id()).collect::<Vec<_>>();
        let mut residuals = ids(sys.residuals());
        let mut rhs = sys.ode_rhs().map(ids);
        let mut starts = ids(sys.starts());
        // A model whose every unknown was solved explicitly (`2*x = time`) has no slot, but the
        // integrator must still step time, find event roots and record: it gets one placeholder
        // state, constant zero (`der = 0`), which no output reads.
        let placeholder = sys.slots().is_empty();
        if placeholder {
            let zero = sys.arena_mut().constant(0.0);
            residuals.push(sys.arena_mut().symbol(Symbol::Der(0)));
            rhs.get_or_insert_with(Vec::new).push(zero);
            starts.push(zero);
        }
        let n_y = residuals.len();
        let dae = CompiledDae::compile(
            sys.arena_mut(),
            &DaeSpec {
                n_y,
                n_p,
                residuals,
                roots: roots.clone(),
                outputs: outputs.clone(),
            },
        )?;
        let ode = match rhs {
            Some(rhs) => Some(CompiledOde::compile(
                sys.arena_mut(),
                &OdeSpec {
                    n_y,
                    n_p,
                    rhs,
                    roots,
                    outputs,
                },
            )?),
            None => None,
        };
        debug_assert!(n_vars <= dae.n_outputs());
        let programs = ParamPrograms::compile(sys.arena(), &ids(sys.param_values()), &starts)?;
        let mut t = sys.into_tables();
        if placeholder {
            t.slots = Names::new(vec![PLACEHOLDER.to_string()]);
            t.n_states = 1;
        }
        Ok(Self {
            name: t.name,
            dae,
            ode,
            slots: t.slots,
            n_states: t.n_states,
            vars: t.vars,
            outputs: t.outputs,
            params: t.params,
            events,
            report: t.report,
            programs,
            sources: Arc::new(t.sources),
        })
    }

    /// Model name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The residual system (always available; IDA integrates it).
    pub fn dae(&self) -> &CompiledDae {
        &self.dae
    }

    /// The explicit ODE form, when the model reduced to one (CVODE integrates it).
    pub fn ode(&self) -> Option<&CompiledOde> {
        self.ode.as_ref()
    }

    /// Names of the integrator slots (states first).
    pub fn slots(&self) -> &Names<SlotId> {
        &self.slots
    }

    /// Number of states (the first slots).
    pub fn n_states(&self) -> usize {
        self.n_states
    }

    /// Names of the recorded variables (every flat variable; the columns of a result).
    pub fn vars(&self) -> &Names<FlatVarId> {
        &self.vars
    }

    /// Number of recorded variables.
    pub fn n_vars(&self) -> usize {
        self.vars.len()
    }

    /// The variables declared `output = true`, in declaration order.
    pub fn declared_outputs(&self) -> &[FlatVarId] {
        &self.outputs
    }

    /// The variables a selection records, in the model's order (patterns) or as given (ids).
    pub fn select_vars(&self, sel: &VarSelection) -> Result<Vec<FlatVarId>, OptionsError> {
        match sel {
            VarSelection::All => Ok(self.vars.ids().collect()),
            VarSelection::Ids(ids) => Ok(ids.clone()),
            VarSelection::StatesAndOutputs => {
                let mut ids: Vec<FlatVarId> = (0..self.n_states)
                    .filter_map(|i| self.vars.get(&self.slots.as_slice()[i]))
                    .collect();
                ids.extend(
                    self.outputs
                        .iter()
                        .filter(|v| !ids.contains(v))
                        .collect::<Vec<_>>(),
                );
                Ok(ids)
            }
            VarSelection::Patterns(patterns) => {
                let mut keep = vec![false; self.vars.len()];
                for text in patterns {
                    let pattern =
                        glob::Pattern::new(text).map_err(|e| OptionsError::BadPattern {
                            pattern: text.clone(),
                            message: e.msg.to_string(),
                        })?;
                    let mut hit = false;
                    for (k, name) in self.vars.as_slice().iter().enumerate() {
                        if pattern.matches(name) {
                            keep[k] = true;
                            hit = true;
                        }
                    }
                    if !hit {
                        return Err(OptionsError::NoMatch {
                            pattern: text.clone(),
                            model: self.name.clone(),
                            similar: self.vars.as_slice().iter().take(5).cloned().collect(),
                        });
                    }
                }
                Ok(self.vars.ids().filter(|v| keep[v.index()]).collect())
            }
        }
    }

    /// A recorded variable by its dotted name.
    pub fn var_id(&self, name: &str) -> Option<FlatVarId> {
        self.vars.get(name)
    }

    /// The parameters: names, declared units (values are SI) and whether each may be set.
    pub fn params(&self) -> &ParamTable {
        &self.params
    }

    /// A parameter by its dotted name.
    pub fn param_id(&self, name: &str) -> Option<ParamId> {
        self.params.get(name)
    }

    /// Events, in the order of the user root functions.
    pub fn events(&self) -> &Table<EventId, EventInfo> {
        &self.events
    }

    /// What the structural simplification did.
    pub fn report(&self) -> &StructureReport {
        &self.report
    }

    /// The defaults of the model file, to override some of ([`ParamSet::set`]).
    pub fn param_set(&self) -> ParamSet<'_> {
        ParamSet::new(self)
    }

    /// The parameter vector with the defaults of the model file.
    pub fn default_parameters(&self) -> Vec<f64> {
        self.programs.parameters(&[])
    }

    /// Start values of the y slots for parameters `p` (derivatives start at zero; the
    /// integrator makes them consistent).
    pub fn start_values(&self, p: &[f64]) -> Vec<f64> {
        self.programs.starts(p)
    }

    /// The equations, parameter values and start values as the model file writes them, with
    /// their locations: what names the cause of a run-time fault.
    pub fn sources(&self) -> &SourceTable {
        &self.sources
    }

    /// The compiled parameter programs (for [`ParamSet::values`]).
    pub(super) fn programs(&self) -> &ParamPrograms {
        &self.programs
    }
}
