//! Simulation settings, and why a set of them (with a parameter vector) cannot run.

use thiserror::Error;

/// Which integrator runs the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolverChoice {
    /// CVODE BDF when the model reduced to an explicit ODE, IDA otherwise.
    Auto,
    /// IDA (variable-order BDF for DAEs), always applicable.
    Ida,
    /// CVODE with BDF (stiff problems); needs an explicit ODE.
    CvodeBdf,
    /// CVODE with Adams-Moulton (smooth non-stiff problems); needs an explicit ODE.
    CvodeAdams,
}

impl SolverChoice {
    /// Parses `auto`, `ida`, `cvode-bdf`, `cvode-adams`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "auto" => Some(Self::Auto),
            "ida" => Some(Self::Ida),
            "cvode-bdf" | "cvode" => Some(Self::CvodeBdf),
            "cvode-adams" => Some(Self::CvodeAdams),
            _ => None,
        }
    }

    /// The name as written in model files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Ida => "ida",
            Self::CvodeBdf => "cvode-bdf",
            Self::CvodeAdams => "cvode-adams",
        }
    }
}

/// When results are recorded (always also at the start, at every event and at the end).
#[derive(Clone, Debug, PartialEq)]
pub enum OutputTimes {
    /// Every `dt` from the start time.
    Interval(f64),
    /// These times (ascending, inside the interval).
    Times(Vec<f64>),
}

/// Settings of one simulation.
#[derive(Clone, Debug)]
pub struct SimOptions {
    /// Start time, s.
    pub t_start: f64,
    /// Stop time, s.
    pub t_end: f64,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance (for every unknown not in `atol_of`).
    pub atol: f64,
    /// Absolute tolerances of particular integrator unknowns, by name.
    pub atol_of: Vec<(String, f64)>,
    /// Integrator.
    pub solver: SolverChoice,
    /// Recorded times.
    pub output: OutputTimes,
    /// Largest step, s (None: the integrator decides).
    pub max_step: Option<f64>,
    /// Internal step budget between two outputs (`max_num_steps` in a model file,
    /// `--max-steps`), > 0.
    pub max_steps: i64,
    /// First step the integrator tries, s (None: the integrator estimates it from the
    /// tolerances and the initial derivative, which is right unless the model changes abruptly
    /// right after the start).
    pub initial_step: Option<f64>,
    /// Whether IDA's local error test includes the algebraic unknowns (SUNDIALS' default). In an
    /// index-1 model they follow from the states, so their error is controlled through them;
    /// excluding them (`false`, IDASetSuppressAlg) saves many steps when they are torn
    /// accelerations or constraint forces that vary fast (the golfer: 3.2x fewer steps, same
    /// results to 1e-8). No effect on CVODE.
    pub algebraic_error_test: bool,
}

impl Default for SimOptions {
    /// 1 s with rtol 1e-6 / atol 1e-8 (about six significant digits, the usual engineering
    /// default of Modelica tools and SUNDIALS examples), 500 output intervals, automatic solver.
    fn default() -> Self {
        Self {
            t_start: 0.0,
            t_end: 1.0,
            rtol: 1e-6,
            atol: 1e-8,
            atol_of: Vec::new(),
            solver: SolverChoice::Auto,
            output: OutputTimes::Interval(1.0 / 500.0),
            max_step: None,
            max_steps: 100_000,
            initial_step: None,
            algebraic_error_test: true,
        }
    }
}

/// Settings or inputs a simulation refuses before it starts.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum OptionsError {
    /// `max_step` or `initial_step` not positive and finite.
    #[error("{what} must be positive and finite ({value} s)")]
    StepSize {
        /// `max_step` or `initial_step`.
        what: &'static str,
        /// The value given, s.
        value: f64,
    },
    /// A step budget that is not positive.
    #[error("max_num_steps must be at least 1 ({0})")]
    StepBudget(i64),
    /// The parameter vector does not fit the model.
    #[error("{given} parameter values for {expected} parameters")]
    ParameterCount {
        /// Values passed.
        given: usize,
        /// Parameters of the model.
        expected: usize,
    },
    /// A parameter value is NaN or infinite.
    #[error("parameter `{name}` is not finite ({value})")]
    ParameterNotFinite {
        /// The parameter.
        name: String,
        /// Its value.
        value: f64,
    },
    /// The interval is empty, reversed or not finite.
    #[error("the stop time ({t_end}) must be after the start time ({t_start})")]
    TimeSpan {
        /// Start time, s.
        t_start: f64,
        /// Stop time, s.
        t_end: f64,
    },
    /// A scalar tolerance is not positive and finite.
    #[error("tolerances must be positive (rtol {rtol}, atol {atol})")]
    Tolerances {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
    /// `OutputTimes::Interval` with a spacing that is not positive and finite.
    #[error("output interval must be positive ({dt})")]
    OutputInterval {
        /// The spacing, s.
        dt: f64,
    },
    /// `OutputTimes::Times` not finite or not ascending.
    #[error("output times must be finite and ascending")]
    OutputTimes,
    /// A per-unknown absolute tolerance for a name that is not an integrator unknown.
    #[error(
        "absolute tolerance given for `{name}`, which is not an integrator unknown of `{model}` (unknowns: {})",
        .unknowns.join(", ")
    )]
    UnknownAtol {
        /// The name given.
        name: String,
        /// Model name.
        model: String,
        /// The integrator unknowns.
        unknowns: Vec<String>,
    },
    /// A per-unknown absolute tolerance that is not positive and finite.
    #[error("absolute tolerance of `{name}` must be positive ({atol})")]
    BadAtol {
        /// The unknown.
        name: String,
        /// The tolerance given.
        atol: f64,
    },
}
