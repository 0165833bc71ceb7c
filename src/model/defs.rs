//! Component and connector definitions: what a model file (or Rust code) declares, before any
//! instance exists. Equations and values are kept as text with their location; they are parsed by
//! `flatten`, which knows the scope each name lives in.

use std::collections::BTreeMap;
use std::sync::Arc;

use super::source::{Located, Location};

/// A piece of model text (an equation, a condition, a value) and where its first character is.
#[derive(Clone, Debug)]
pub struct Text {
    /// The text.
    pub text: String,
    /// Location of the first character of `text`.
    pub loc: Location,
}

impl Text {
    /// Text defined in Rust code (errors point at `what`).
    pub fn builtin(text: &str, what: &str) -> Self {
        Self {
            text: text.to_string(),
            loc: Location::builtin(what),
        }
    }
}

/// A value as written: a bare number (SI) or text, which is a quantity with a unit (`"10.5 deg"`)
/// or an expression of parameters (`"2*m_arm"`).
#[derive(Clone, Debug)]
pub enum Value {
    /// A TOML number: SI units of the declared unit.
    Number(f64),
    /// A quantity or an expression.
    Text(Text),
}

/// A parameter declaration: constant during a simulation, changeable between simulations.
#[derive(Clone, Debug)]
pub struct ParamDecl {
    /// Name within the component.
    pub name: String,
    /// Unit text (`"kg*m^2"`); `"1"` for dimensionless.
    pub unit: String,
    /// Default value, if any (a parameter without one must be given by the user of the component).
    pub value: Option<Value>,
    /// Whether the value is final (Modelica's `final`): no modification of an enclosing
    /// component may change it, and the flat model marks it so that run-time overrides refuse
    /// it too. Used for parameters derived from others (`T_v = r*T_h`), whose value setting
    /// directly would contradict the relation they stand for.
    pub is_final: bool,
    /// What it means.
    pub description: String,
    /// Where it is declared.
    pub loc: Location,
}

/// What values a discrete variable takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DiscreteKind {
    /// `true` or `false` (stored as 1 and 0); usable as a condition on its own.
    Boolean,
    /// Whole numbers (an assigned value is rounded to the nearest one).
    Integer,
    /// Any number, with a unit.
    Real,
}

impl DiscreteKind {
    /// Reads `Boolean`, `Integer` or `Real`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "Boolean" => Some(Self::Boolean),
            "Integer" => Some(Self::Integer),
            "Real" => Some(Self::Real),
            _ => None,
        }
    }

    /// The name as written in model files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Boolean => "Boolean",
            Self::Integer => "Integer",
            Self::Real => "Real",
        }
    }
}

/// A discrete variable: not an unknown of the equations, constant between events, changed only
/// by the assignments of events (a mode, a latch, a counter).
#[derive(Clone, Debug)]
pub struct DiscreteDecl {
    /// Name within the component.
    pub name: String,
    /// What values it takes.
    pub kind: DiscreteKind,
    /// Unit (`"1"` for Booleans and Integers).
    pub unit: String,
    /// Start value (a number, or an expression of parameters); `false`/0 without one.
    pub start: Option<Value>,
    /// What it means.
    pub description: String,
    /// Where it is declared.
    pub loc: Location,
}

/// A variable declaration (an unknown of the model).
#[derive(Clone, Debug)]
pub struct VarDecl {
    /// Name within the component or connector.
    pub name: String,
    /// Unit text.
    pub unit: String,
    /// Start value: the initial value of a state, a first guess for an algebraic variable.
    pub start: Option<Value>,
    /// Whether the start value is an initial condition (`true`) or a guess (`false`). `None` lets
    /// the engine decide: fixed for states, guess for algebraic variables.
    pub fixed: Option<bool>,
    /// What it means.
    pub description: String,
    /// Where it is declared.
    pub loc: Location,
    /// Whether it is a declared output (`output = true`): recorded by default with the states.
    pub output: bool,
}

/// A connector type: potential variables (equal across a connection) and flow variables (sum to
/// zero across a connection, positive into the component).
#[derive(Clone, Debug)]
pub struct ConnectorDef {
    /// Type name.
    pub name: String,
    /// What it models.
    pub description: String,
    /// Potential (across) variables.
    pub potentials: Vec<VarDecl>,
    /// Flow (through) variables.
    pub flows: Vec<VarDecl>,
    /// Where it is declared.
    pub loc: Location,
}

/// A connector instance on a component.
#[derive(Clone, Debug)]
pub struct ConnectorUse {
    /// Name on the component (`p`, `frame_a`).
    pub name: String,
    /// Connector type name.
    pub type_name: Located<String>,
    /// Where it is declared.
    pub loc: Location,
}

/// A modification of a parameter or start value of a sub-component (or deeper: the name may be
/// dotted, `arm.m`). The value is written in the scope of the component that contains the
/// sub-component.
#[derive(Clone, Debug)]
pub struct Modification {
    /// Dotted name relative to the sub-component.
    pub name: Located<String>,
    /// The new value.
    pub value: Value,
}

/// A sub-component: an instance of another component type inside this one.
#[derive(Clone, Debug)]
pub struct SubComponent {
    /// Instance name.
    pub name: String,
    /// Component type name.
    pub type_name: Located<String>,
    /// Parameter values given to it.
    pub parameters: Vec<Modification>,
    /// Start values given to it.
    pub starts: Vec<Modification>,
    /// Where it is declared.
    pub loc: Location,
}

/// A connection set: every named connector (`R.p`, or `p` for the component's own connector) is
/// connected to every other.
#[derive(Clone, Debug)]
pub struct Connection {
    /// The connectors, at least two.
    pub ends: Vec<Located<String>>,
    /// Where it is written.
    pub loc: Location,
}

/// A discrete event (a `when` clause): when `condition` becomes true, `reinit` assigns new values
/// to states and `assign` to discrete variables (right-hand sides are evaluated with the values
/// just before the event), then the simulation stops if `stop` is set.
#[derive(Clone, Debug)]
pub struct EventDef {
    /// Optional name used in reports.
    pub name: Option<String>,
    /// A condition such as `h < 0` or `locked and tau < 0`; the event fires when it switches
    /// from false to true.
    pub condition: Text,
    /// Variables to re-initialise and their new values.
    pub reinit: Vec<(Located<String>, Text)>,
    /// Discrete variables to assign and their new values.
    pub assign: Vec<(Located<String>, Text)>,
    /// Whether the simulation ends at this event.
    pub stop: bool,
    /// Where it is declared.
    pub loc: Location,
}

/// A component type.
#[derive(Clone, Debug)]
pub struct ComponentDef {
    /// Type name.
    pub name: String,
    /// What it models.
    pub description: String,
    /// Types whose declarations are copied into this one first (single or multiple inheritance of
    /// declarations, as Modelica's `extends`).
    pub extends: Vec<Located<String>>,
    /// Parameters.
    pub parameters: Vec<ParamDecl>,
    /// Variables.
    pub variables: Vec<VarDecl>,
    /// Discrete variables.
    pub discrete: Vec<DiscreteDecl>,
    /// Connectors.
    pub connectors: Vec<ConnectorUse>,
    /// Sub-components.
    pub components: Vec<SubComponent>,
    /// Equations, `lhs = rhs`.
    pub equations: Vec<Text>,
    /// Connection sets.
    pub connections: Vec<Connection>,
    /// Events.
    pub events: Vec<EventDef>,
    /// Where it is declared.
    pub loc: Location,
}

impl ComponentDef {
    /// An empty component type defined in Rust.
    pub fn new(name: &str, description: &str) -> Self {
        Self {
            name: name.to_string(),
            description: description.to_string(),
            extends: Vec::new(),
            parameters: Vec::new(),
            variables: Vec::new(),
            discrete: Vec::new(),
            connectors: Vec::new(),
            components: Vec::new(),
            equations: Vec::new(),
            connections: Vec::new(),
            events: Vec::new(),
            loc: Location::builtin(name),
        }
    }

    /// Adds a parameter with a default value written as text (`"1 kg"`).
    pub fn parameter(mut self, name: &str, unit: &str, value: &str, description: &str) -> Self {
        self.parameters.push(ParamDecl {
            name: name.to_string(),
            unit: unit.to_string(),
            value: Some(Value::Text(Text::builtin(value, &self.name))),
            is_final: false,
            description: description.to_string(),
            loc: Location::builtin(&self.name),
        });
        self
    }

    /// Adds a `final` parameter (derived from others, never modified; see
    /// [`ParamDecl::is_final`]) with its value written as text (`"r*T_h"`).
    pub fn final_parameter(self, name: &str, unit: &str, value: &str, description: &str) -> Self {
        let mut d = self.parameter(name, unit, value, description);
        if let Some(p) = d.parameters.last_mut() {
            p.is_final = true;
        }
        d
    }

    /// Adds a variable with an optional start value written as text.
    pub fn variable(
        mut self,
        name: &str,
        unit: &str,
        start: Option<&str>,
        description: &str,
    ) -> Self {
        self.variables.push(VarDecl {
            name: name.to_string(),
            unit: unit.to_string(),
            start: start.map(|s| Value::Text(Text::builtin(s, &self.name))),
            fixed: None,
            description: description.to_string(),
            loc: Location::builtin(&self.name),
            output: false,
        });
        self
    }

    /// Adds an equation written as text.
    pub fn equation(mut self, text: &str) -> Self {
        let t = Text::builtin(text, &self.name);
        self.equations.push(t);
        self
    }

    /// Adds a connector of type `type_name`.
    pub fn connector(mut self, name: &str, type_name: &str) -> Self {
        let loc = Location::builtin(&self.name);
        self.connectors.push(ConnectorUse {
            name: name.to_string(),
            type_name: Located::new(type_name.to_string(), loc.clone()),
            loc,
        });
        self
    }

    /// Adds a sub-component of type `type_name` with parameter values (`("R", "10 ohm")`).
    pub fn component(mut self, name: &str, type_name: &str, parameters: &[(&str, &str)]) -> Self {
        let loc = Location::builtin(&self.name);
        let what = self.name.clone();
        self.components.push(SubComponent {
            name: name.to_string(),
            type_name: Located::new(type_name.to_string(), loc.clone()),
            parameters: parameters
                .iter()
                .map(|(n, v)| Modification {
                    name: Located::new((*n).to_string(), loc.clone()),
                    value: Value::Text(Text::builtin(v, &what)),
                })
                .collect(),
            starts: Vec::new(),
            loc,
        });
        self
    }

    /// Adds the start value of a sub-component's variable (`("capacitor", "v", "1 V")`).
    pub fn start(mut self, component: &str, var: &str, value: &str) -> Self {
        let loc = Location::builtin(&self.name);
        let what = self.name.clone();
        if let Some(c) = self.components.iter_mut().find(|c| c.name == component) {
            c.starts.push(Modification {
                name: Located::new(var.to_string(), loc),
                value: Value::Text(Text::builtin(value, &what)),
            });
        }
        self
    }

    /// Adds a connection set.
    pub fn connect(mut self, ends: &[&str]) -> Self {
        let loc = Location::builtin(&self.name);
        self.connections.push(Connection {
            ends: ends
                .iter()
                .map(|e| Located::new((*e).to_string(), loc.clone()))
                .collect(),
            loc,
        });
        self
    }
}

impl ConnectorDef {
    /// An empty connector type defined in Rust.
    pub fn new(name: &str, description: &str) -> Self {
        Self {
            name: name.to_string(),
            description: description.to_string(),
            potentials: Vec::new(),
            flows: Vec::new(),
            loc: Location::builtin(name),
        }
    }

    fn var(&self, name: &str, unit: &str) -> VarDecl {
        VarDecl {
            name: name.to_string(),
            unit: unit.to_string(),
            start: None,
            fixed: None,
            description: String::new(),
            loc: Location::builtin(&self.name),
            output: false,
        }
    }

    /// Adds a potential (across) variable.
    pub fn potential(mut self, name: &str, unit: &str) -> Self {
        let v = self.var(name, unit);
        self.potentials.push(v);
        self
    }

    /// Adds a flow (through) variable, positive into the component.
    pub fn flow(mut self, name: &str, unit: &str) -> Self {
        let v = self.var(name, unit);
        self.flows.push(v);
        self
    }
}

/// All connector and component types known to a model: the ones in the loaded file and in every
/// file it uses, plus any registered from Rust.
#[derive(Clone, Debug, Default)]
pub struct Library {
    /// Connector types by name.
    pub connectors: BTreeMap<String, Arc<ConnectorDef>>,
    /// Component types by name.
    pub components: BTreeMap<String, Arc<ComponentDef>>,
}

impl Library {
    /// Registers a component type, replacing any of the same name.
    pub fn add_component(&mut self, def: ComponentDef) {
        self.components.insert(def.name.clone(), Arc::new(def));
    }

    /// Registers a connector type, replacing any of the same name.
    pub fn add_connector(&mut self, def: ConnectorDef) {
        self.connectors.insert(def.name.clone(), Arc::new(def));
    }
}
