//! The one trait every shipped co-simulation model implements.
//!
//! A model is a few small functions: its variable table, get/set by value reference,
//! initialization and a step. Everything FMI-specific (the C ABI, the state machine, argument
//! checks, logging, FMU-state handling and the modelDescription.xml) is written once, generically,
//! on top of this trait. The in-process master drives the same trait without any FMI in between,
//! so "through the FMU" and "in-process" run the same numerics.

use serde::{de::DeserializeOwned, Serialize};
use std::path::Path;

/// How the description of an input begins when its model is meant to run with it unconnected
/// (its start value is the still state, e.g. UvlmAero's `w_gust` outside `gust_shape = input`):
/// the master does not report such an input as connected nowhere.
pub const OPTIONAL_INPUT: &str = "optional input";

/// FMI value reference: the model's handle for one variable.
pub type ValueReference = u32;

/// FMI 2.0 causality of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Set by the user before initialization (or between steps when tunable).
    Parameter,
    /// Computed from parameters during initialization.
    CalculatedParameter,
    /// Set by the environment before each step.
    Input,
    /// Computed by the model; valid after initialization and after each step.
    Output,
    /// Internal, exposed for inspection only.
    Local,
}

/// FMI 2.0 variability of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Never changes after initialization.
    Fixed,
    /// May change between steps through an explicit set.
    Tunable,
    /// Changes continuously in time (Real only).
    Continuous,
    /// Changes only at discrete instants.
    Discrete,
}

/// Type and start value of a variable.
#[derive(Debug, Clone, PartialEq)]
pub enum VariableType {
    /// A real; `unit` names an entry of [`ModelInfo::units`] (or is empty for dimensionless).
    Real {
        /// Start value, when the variable has one (parameters and inputs must).
        start: Option<f64>,
        /// Unit name as declared in the UnitDefinitions, e.g. `"m"`, `"rad"`, `"N.m"`.
        unit: Option<&'static str>,
    },
    /// An integer.
    Integer {
        /// Start value.
        start: Option<i32>,
    },
    /// A boolean.
    Boolean {
        /// Start value.
        start: Option<bool>,
    },
    /// A string (file paths, enumerated choices written as words).
    String {
        /// Start value.
        start: Option<&'static str>,
    },
}

/// One row of a model's variable table, the single source of truth for its modelDescription.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// FMI name, e.g. `"q[1]"`, `"U_inf"`.
    pub name: String,
    /// Value reference; unique per type within a model.
    pub value_reference: ValueReference,
    /// Human description, including unit and frame where it matters.
    pub description: String,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Type and start value.
    pub kind: VariableType,
}

/// A unit declared in the modelDescription's UnitDefinitions, with its SI base exponents.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitDefinition {
    /// Unit name as used by variables, e.g. `"N.m"`.
    pub name: &'static str,
    /// Exponents of kg, m, s, rad.
    pub kg: i32,
    /// Exponent of metre.
    pub m: i32,
    /// Exponent of second.
    pub s: i32,
    /// Exponent of radian.
    pub rad: i32,
}

/// The static description of a model: everything its modelDescription.xml says.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelInfo {
    /// FMI modelName and modelIdentifier (the shared library's file stem), e.g. `"UvlmAero"`.
    pub model_identifier: &'static str,
    /// GUID; `fmi2Instantiate` picks the model by it.
    pub guid: &'static str,
    /// One-sentence description.
    pub description: &'static str,
    /// Whether inputs may be extrapolated with derivatives set by `fmi2SetRealInputDerivatives`.
    pub can_interpolate_inputs: bool,
    /// Highest input derivative order accepted by [`Model::set_real_input_derivative`] (0 when
    /// inputs are held). FMI 2.0 has no attribute for it; the modelDescription always says
    /// `maxOutputDerivativeOrder="0"` because models provide no output derivatives.
    pub max_output_derivative_order: u32,
    /// DefaultExperiment: start time (s), stop time (s), step size (s).
    pub default_experiment: (f64, f64, f64),
    /// Units used by the variables.
    pub units: Vec<UnitDefinition>,
    /// The variable table.
    pub variables: Vec<Variable>,
}

/// A failure that the FMI layer reports as fmi2Error, with a message for the logger that names
/// the variable or file and the offending value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ModelError(pub String);

impl ModelError {
    /// Build an error from anything printable.
    pub fn new(message: impl Into<String>) -> Self {
        ModelError(message.into())
    }
}

/// Longest echoed value in a message, in characters.
pub const ECHO_CHARS: usize = 120;

/// `text` as echoed in a message: whole when it has at most `max_chars` characters, else its
/// start and its size ("abc... (1048576 bytes in all)"), so that a huge value never floods a log.
pub fn abbreviate(text: &str, max_chars: usize) -> std::borrow::Cow<'_, str> {
    match text.char_indices().nth(max_chars) {
        None => text.into(),
        Some((end, _)) => format!("{}... ({} bytes in all)", &text[..end], text.len()).into(),
    }
}

/// Why a step failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepError {
    /// The step cannot be completed at this size, but a smaller one may succeed (fmi2Discard).
    #[error("step discarded: {0}")]
    Discard(String),
    /// The instance is unusable (fmi2Error).
    #[error("{0}")]
    Error(String),
}

impl From<ModelError> for StepError {
    fn from(e: ModelError) -> Self {
        StepError::Error(e.0)
    }
}

/// A co-simulation model.
///
/// Lifecycle (driven by the FMI layer or by the in-process master):
/// [`Model::instantiate`] with every variable at its start value; setters for parameters and
/// initial inputs; [`Model::initialize`] (validate parameters, build solvers, compute outputs at the
/// start time); then any number of setters for inputs and [`Model::do_step`] calls, with getters
/// valid after each. A clone is a complete snapshot of the state (FMU-state get/set); serde
/// serialization must restore it bit for bit (FMU-state serialization).
pub trait Model: Clone + Send + Serialize + DeserializeOwned + 'static {
    /// The model's static description (identical for every instance).
    fn info() -> ModelInfo;

    /// Create an instance with every variable at its start value. `resources` is the FMU's
    /// unpacked `resources/` folder when known.
    fn instantiate(resources: Option<&Path>) -> Result<Self, ModelError>;

    /// Set a real variable. Non-finite values and unknown references are errors.
    fn set_real(&mut self, vr: ValueReference, value: f64) -> Result<(), ModelError>;
    /// Get a real variable.
    fn get_real(&self, vr: ValueReference) -> Result<f64, ModelError>;

    /// Set an integer variable (default: the model has none).
    fn set_integer(&mut self, vr: ValueReference, _value: i32) -> Result<(), ModelError> {
        Err(ModelError(format!("unknown integer value reference {vr}")))
    }
    /// Get an integer variable (default: the model has none).
    fn get_integer(&self, vr: ValueReference) -> Result<i32, ModelError> {
        Err(ModelError(format!("unknown integer value reference {vr}")))
    }
    /// Set a boolean variable (default: the model has none).
    fn set_boolean(&mut self, vr: ValueReference, _value: bool) -> Result<(), ModelError> {
        Err(ModelError(format!("unknown boolean value reference {vr}")))
    }
    /// Get a boolean variable (default: the model has none).
    fn get_boolean(&self, vr: ValueReference) -> Result<bool, ModelError> {
        Err(ModelError(format!("unknown boolean value reference {vr}")))
    }
    /// Set a string variable (default: the model has none).
    fn set_string(&mut self, vr: ValueReference, _value: &str) -> Result<(), ModelError> {
        Err(ModelError(format!("unknown string value reference {vr}")))
    }
    /// Get a string variable (default: the model has none).
    fn get_string(&self, vr: ValueReference) -> Result<String, ModelError> {
        Err(ModelError(format!("unknown string value reference {vr}")))
    }

    /// Set the `order`-th time derivative of a real input, used to extrapolate it over the next
    /// step (only called when [`ModelInfo::can_interpolate_inputs`]).
    fn set_real_input_derivative(
        &mut self,
        vr: ValueReference,
        order: u32,
        _value: f64,
    ) -> Result<(), ModelError> {
        Err(ModelError(format!(
            "input derivatives (order {order}, value reference {vr}) are not supported"
        )))
    }

    /// Validate the parameters, build the solver and compute the outputs at `start_time` (s).
    fn initialize(&mut self, start_time: f64) -> Result<(), ModelError>;

    /// Advance from `t` to `t + h` (s) under the current inputs; outputs then refer to `t + h`.
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), StepError>;

    /// Warnings of the call that just succeeded, taken out of the model (default: none). The C ABI
    /// logs each under `logStatusWarning` and returns fmi2Warning instead of fmi2OK.
    fn take_warnings(&mut self) -> Vec<String> {
        Vec::new()
    }
}
