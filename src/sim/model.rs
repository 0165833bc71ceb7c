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
use std::collections::HashMap;
use std::sync::Arc;

use crate::expr::{display, CmpOp, ExprId, Symbol};
use crate::model::{DiscreteKind, Location};
use crate::reduce::{
    DiscreteId, EventId, FlatVarId, Names, ParamId, ParamTable, PreSource, ReducedSystem, SlotId,
    SourceTable, StructureReport, Table,
};

use super::options::{OptionsError, VarSelection};
use super::params::ParamSet;

/// The name of the placeholder state of a model without unknowns (see
/// [`CompiledModel::compile`]); not a valid model name, so it cannot clash.
pub const PLACEHOLDER: &str = "(no unknowns)";

/// An event (a `when` clause) as the simulator needs it (its name is in
/// [`CompiledModel::events`]). Indices point into the evaluators' event values.
#[derive(Clone, Debug)]
pub struct EventInfo {
    /// The event value that is the condition's truth value (1 or 0).
    pub condition: usize,
    /// The condition as written.
    pub text: String,
    /// `(slot, event value)` of each re-initialisation.
    pub reinit: Vec<(SlotId, usize)>,
    /// `(discrete variable, event value)` of each assignment.
    pub assign: Vec<(DiscreteId, usize)>,
    /// Whether the simulation stops.
    pub stop: bool,
    /// Where it is declared.
    pub loc: Location,
}

/// A continuous condition as messages name it.
#[derive(Clone, Debug)]
struct ConditionName {
    /// `condition `x < 0` in equation `der(x) = ...``.
    what: String,
    /// Where the equation or event is written.
    loc: Option<Location>,
}

/// Names the continuous conditions of both evaluators: their text in the model's names, and the
/// equation or event they are written in (the reduction relabels the flat comparisons the same
/// way as the equations, so the sides match).
fn name_conditions(
    sys: &ReducedSystem,
    dae: &CompiledDae,
    ode: Option<&CompiledOde>,
) -> HashMap<(CmpOp, ExprId, ExprId), ConditionName> {
    let (n_params, n_discrete) = (sys.params().len(), sys.discrete().len());
    let name = |s: Symbol| -> String {
        match s {
            Symbol::Time => "time".into(),
            Symbol::Var(i) | Symbol::Der(i) => sys.slots().as_slice()[i as usize].clone(),
            Symbol::Param(k) if (k as usize) < n_params => {
                sys.params().names().as_slice()[k as usize].clone()
            }
            Symbol::Param(k) if (k as usize) < n_params + n_discrete => {
                sys.discrete()[k as usize - n_params].name.clone()
            }
            Symbol::Param(k) => match sys.pre().get(k as usize - n_params - n_discrete) {
                Some(PreSource::Discrete(d)) => format!("pre({})", sys.discrete()[d.index()].name),
                Some(PreSource::Var(v)) => format!("pre({})", sys.vars().name(*v)),
                None => format!("p[{k}]"),
            },
            Symbol::Disc(j) => format!("d[{j}]"),
        }
    };
    let mut out = HashMap::new();
    let conditions = (0..dae.n_crossing_roots()).map(|k| dae.condition(k)).chain(
        ode.into_iter()
            .flat_map(|o| (0..o.n_crossing_roots()).map(|k| o.condition(k))),
    );
    for key @ (cmp, lhs, rhs) in conditions {
        let arena = sys.arena();
        // Bounded: after the reduction a side can be a DAG whose tree is astronomically long
        // (a penetration at the end of a kinematic chain; expr::display's module docs).
        let side = |e| display::to_text_bounded(arena, e, &name, display::MESSAGE_TEXT_MAX);
        let text = format!("{} {} {}", side(lhs), cmp.symbol(), side(rhs));
        let origin = sys
            .relations()
            .iter()
            .find(|r| (r.cmp, r.lhs.id(), r.rhs.id()) == key);
        let named = match origin {
            Some(r) => ConditionName {
                what: format!("condition `{text}` in {}", r.text),
                loc: Some(r.loc.clone()),
            },
            None => ConditionName {
                what: format!("condition `{text}`"),
                loc: None,
            },
        };
        out.entry(key).or_insert(named);
    }
    out
}

/// A discrete variable as the simulator needs it.
#[derive(Clone, Debug)]
pub struct DiscreteInfo {
    /// Flat name.
    pub name: String,
    /// Boolean, Integer or Real (an assigned value is made 0/1, rounded, or kept).
    pub kind: DiscreteKind,
    /// Where it is declared.
    pub loc: Location,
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
    discrete: Vec<DiscreteInfo>,
    pre: Vec<PreSource>,
    /// The continuous conditions of both evaluators, by `(cmp, lhs, rhs)`, named for messages.
    condition_names: HashMap<(CmpOp, ExprId, ExprId), ConditionName>,
    report: StructureReport,
    /// Parameter defaults and start values, compiled (evaluated once per simulation).
    programs: ParamPrograms,
    /// The equations as written, read only to explain a run-time fault (shared by clones).
    sources: Arc<SourceTable>,
}

impl CompiledModel {
    /// Compiles the reduced system into evaluators run by the process default backend
    /// ([`default_backend`](crate::eval::default_backend)).
    pub fn compile(sys: ReducedSystem) -> Result<Self, EvalError> {
        Self::compile_with_backend(sys, crate::eval::default_backend())
    }

    /// Compiles the reduced system into evaluators run by `backend`.
    pub fn compile_with_backend(
        mut sys: ReducedSystem,
        backend: crate::eval::Backend,
    ) -> Result<Self, EvalError> {
        // The evaluators' parameter vector: the model's parameters, the discrete variables,
        // the pre() values.
        let n_p = sys.params().len() + sys.discrete().len() + sys.pre().len();
        let n_vars = sys.var_values().len();
        let outputs: Vec<ExprId> = sys.var_values().iter().map(|e| e.id()).collect();
        // Each event contributes its condition's truth value and its actions' right-hand sides
        // to the event values.
        let mut values: Vec<ExprId> = Vec::new();
        let mut push = |e: ExprId| {
            values.push(e);
            values.len() - 1
        };
        let events = sys.events().map(|ev| EventInfo {
            condition: push(ev.condition.id()),
            text: ev.text.clone(),
            reinit: ev
                .reinit
                .iter()
                .map(|&(slot, value)| (slot, push(value.id())))
                .collect(),
            assign: ev
                .assign
                .iter()
                .map(|&(d, value)| (d, push(value.id())))
                .collect(),
            stop: ev.stop,
            loc: ev.loc.clone(),
        });
        let discrete = sys
            .discrete()
            .iter()
            .map(|d| DiscreteInfo {
                name: d.name.clone(),
                kind: d.kind,
                loc: d.loc.clone(),
            })
            .collect();
        let pre = sys.pre().to_vec();
        let roots: Vec<ExprId> = Vec::new();
        let ids = |es: &[crate::reduce::SlotExpr]| es.iter().map(|e| e.id()).collect::<Vec<_>>();
        let mut residuals = ids(sys.residuals());
        let mut rhs = sys.ode_rhs().map(ids);
        // A model whose every unknown was solved explicitly (`2*x = time`) has no slot, but the
        // integrator must still step time, find event roots and record: it gets one placeholder
        // state, constant zero (`der = 0`), which no output reads.
        let placeholder = sys.slots().is_empty();
        let mut placeholder_start = None;
        if placeholder {
            let zero = sys.arena_mut().constant(0.0);
            residuals.push(sys.arena_mut().symbol(Symbol::Der(0)));
            rhs.get_or_insert_with(Vec::new).push(zero);
            placeholder_start = Some(zero);
        }
        let n_y = residuals.len();
        let dae = CompiledDae::compile_with_backend(
            sys.arena_mut(),
            &DaeSpec {
                n_y,
                n_p,
                residuals,
                roots: roots.clone(),
                outputs: outputs.clone(),
            },
            &values,
            backend,
        )?;
        let ode = match rhs {
            Some(rhs) => Some(CompiledOde::compile_with_backend(
                sys.arena_mut(),
                &OdeSpec {
                    n_y,
                    n_p,
                    rhs,
                    roots,
                    outputs,
                },
                &values,
                backend,
            )?),
            None => None,
        };
        debug_assert!(n_vars <= dae.n_outputs());
        let condition_names = name_conditions(&sys, &dae, ode.as_ref());
        // Start values: the slots' (and the placeholder's), then the discrete variables'.
        let mut starts = ids(sys.starts());
        starts.extend(placeholder_start);
        starts.extend(sys.discrete().iter().map(|d| d.start.id()));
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
            discrete,
            pre,
            condition_names,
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

    /// Names of the recorded variables (every flat variable, then every discrete variable; the
    /// columns of a result).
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
                // The discrete variables (recorded after the flat variables) are part of the
                // model's state too: a mode, a counter.
                let first_discrete = self.vars.len() - self.discrete.len();
                ids.extend(self.vars.ids().skip(first_discrete));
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
        let mut s = self.programs.starts(p);
        s.truncate(self.slots.len());
        s
    }

    /// The discrete variables (recorded after the flat variables, see [`vars`](Self::vars)).
    pub fn discrete(&self) -> &[DiscreteInfo] {
        &self.discrete
    }

    /// What each `pre()` value of the evaluators' parameter vector holds.
    pub fn pre(&self) -> &[PreSource] {
        &self.pre
    }

    /// The evaluators' parameter vector for model parameters `p`: `p`, then the discrete
    /// variables' start values, then the `pre()` values (a discrete variable's start; a
    /// continuous variable's is set at each event).
    pub fn evaluator_parameters(&self, p: &[f64]) -> Vec<f64> {
        let starts = self.programs.starts(p);
        let discrete = &starts[self.slots.len()..];
        let mut full = p.to_vec();
        full.extend_from_slice(discrete);
        full.extend(self.pre.iter().map(|s| match *s {
            PreSource::Discrete(j) => discrete[j.index()],
            PreSource::Var(_) => 0.0,
        }));
        full
    }

    /// A continuous condition of the evaluator whose table is `conds`, for messages: its text
    /// and, when known, where it is written.
    pub(super) fn describe_condition(
        &self,
        conds: &super::adapter::ConditionTable,
        c: usize,
    ) -> (String, Option<Location>) {
        match conds
            .conditions
            .get(c)
            .and_then(|k| self.condition_names.get(k))
        {
            Some(n) => (n.what.clone(), n.loc.clone()),
            None => (format!("event condition #{c}"), None),
        }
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
