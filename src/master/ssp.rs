//! SSP 1.0 system structure descriptions (`.ssd`) read into a [`System`].
//!
//! Supported: one `ssd:System` of `ssd:Component`s (FMUs, `source` relative to the .ssd file),
//! their `ssd:Connectors`, `ssd:Connections` between component connectors, parameter values as
//! `ssd:ParameterBindings` (inline `ssd:ParameterValues` or an `.ssv` file named by `source`,
//! relative to the .ssd), with Real, Integer, Boolean and String values, and the
//! `ssd:DefaultExperiment` start and stop times. A String parameter value that names an existing
//! file relative to the .ssd's folder (a mode-set file, say) is passed to the FMU as that file's
//! absolute path. Files are written with the `ssd:`, `ssc:` and
//! `ssv:` prefixes so that libcosim reads them too.
//!
//! Checked before the run: a connection or connector naming a missing component or variable, a
//! connector whose kind or type disagrees with the FMU, a type or causality mismatch in a
//! connection, a parameter value of the wrong type, and an input left unconnected without a
//! start value.

use crate::fmi::import::VariableKind;
use crate::fmi::model::Causality;
use crate::master::system::{System, SystemError, Value, VariableRef};
use crate::master::unit::CoSimUnit;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Why an .ssd could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum SspError {
    /// The file cannot be read.
    #[error("cannot read {}: {reason}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        reason: String,
    },
    /// The file is not a valid SSD.
    #[error("{}: {reason}", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A component's unit could not be created (FMU missing, corrupt, lacking a function).
    #[error("{}: component \"{component}\": {reason}", path.display())]
    Component {
        /// The .ssd file.
        path: PathBuf,
        /// The component.
        component: String,
        /// The loader's message.
        reason: String,
    },
    /// The system is inconsistent.
    #[error("{}: {source}", path.display())]
    System {
        /// The .ssd file.
        path: PathBuf,
        /// What is inconsistent.
        source: SystemError,
    },
}

/// A component as the .ssd declares it, for the unit factory.
#[derive(Debug, Clone, PartialEq)]
pub struct ComponentSpec {
    /// Component (instance) name.
    pub name: String,
    /// The FMU, resolved against the .ssd's folder.
    pub source: PathBuf,
}

/// A loaded system with the .ssd's default experiment.
pub struct SspSystem {
    /// The SSD's name.
    pub name: String,
    /// Units, connections and parameters.
    pub system: System,
    /// DefaultExperiment startTime (s), when given.
    pub start_time: Option<f64>,
    /// DefaultExperiment stopTime (s), when given.
    pub stop_time: Option<f64>,
    /// The Real outputs the .ssd declares as connectors, in order (recorded even when they
    /// are connected nowhere, such as `aero.CL`).
    pub output_connectors: Vec<VariableRef>,
}

/// Creates the unit of a component, or says why it cannot.
pub type UnitOpener<'a> = dyn FnMut(&ComponentSpec) -> Result<Box<dyn CoSimUnit>, String> + 'a;

/// Load the .ssd at `path`, creating each component's unit with `open_unit`.
pub fn load(path: &Path, open_unit: &mut UnitOpener<'_>) -> Result<SspSystem, SspError> {
    let malformed = |reason: String| SspError::Malformed {
        path: path.to_path_buf(),
        reason,
    };
    let text = std::fs::read_to_string(path).map_err(|e| SspError::Read {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    check_well_formed(&text).map_err(&malformed)?;
    let ssd: RawSsd = quick_xml::de::from_str(&text)
        .map_err(|e| malformed(format!("not an SSP 1.0 system structure description: {e}")))?;
    let base = path.parent().unwrap_or(Path::new("."));
    let system_error = |source: SystemError| SspError::System {
        path: path.to_path_buf(),
        source,
    };

    let mut system = System::new();
    let components = ssd
        .system
        .elements
        .map(|e| e.components)
        .unwrap_or_default();
    if components.is_empty() {
        return Err(malformed("the system has no components".into()));
    }
    for c in &components {
        let spec = ComponentSpec {
            name: c.name.clone(),
            source: base.join(&c.source),
        };
        let unit = open_unit(&spec).map_err(|reason| SspError::Component {
            path: path.to_path_buf(),
            component: c.name.clone(),
            reason,
        })?;
        system.add_unit(unit).map_err(system_error)?;
    }
    let mut output_connectors = Vec::new();
    for c in &components {
        for connector in c.connectors.iter().flat_map(|c| &c.connectors) {
            let r = check_connector(&system, &c.name, connector).map_err(system_error)?;
            let v = system.variable(r);
            if v.causality == Causality::Output && matches!(v.kind, VariableKind::Real { .. }) {
                output_connectors.push(r);
            }
        }
        for binding in c.parameter_bindings.iter().flat_map(|b| &b.bindings) {
            let set = parameter_set(binding, base, path)?;
            for p in set.parameters.map(|p| p.parameters).unwrap_or_default() {
                let context = format!("parameter \"{}\" of component \"{}\"", p.name, c.name);
                let value = p
                    .value()
                    .map_err(|e| malformed(format!("{context}: {e}")))?;
                let value = resolve_relative_file(value, base);
                let r = system
                    .find(&c.name, &p.name, &context)
                    .map_err(system_error)?;
                system.set_parameter(r, value).map_err(system_error)?;
            }
        }
    }
    for conn in ssd
        .system
        .connections
        .map(|c| c.connections)
        .unwrap_or_default()
    {
        let (Some(start), Some(end)) = (&conn.start_element, &conn.end_element) else {
            return Err(malformed(format!(
                "connection {} -> {}: connections to the system's own connectors are not supported",
                conn.start_connector, conn.end_connector
            )));
        };
        let context = format!(
            "connection {start}.{} -> {end}.{}",
            conn.start_connector, conn.end_connector
        );
        let from = system
            .find(start, &conn.start_connector, &context)
            .map_err(system_error)?;
        let to = system
            .find(end, &conn.end_connector, &context)
            .map_err(system_error)?;
        system.connect(from, to).map_err(system_error)?;
    }
    system.check_inputs().map_err(system_error)?;
    let number = |what: &str, v: &Option<String>| -> Result<Option<f64>, SspError> {
        v.as_deref()
            .map(|s| {
                s.trim().parse::<f64>().map_err(|_| {
                    malformed(format!("DefaultExperiment {what}=\"{s}\" is not a number"))
                })
            })
            .transpose()
    };
    let (start_time, stop_time) = match &ssd.default_experiment {
        Some(d) => (
            number("startTime", &d.start_time)?,
            number("stopTime", &d.stop_time)?,
        ),
        None => (None, None),
    };
    Ok(SspSystem {
        name: ssd.name.unwrap_or_default(),
        system,
        start_time,
        stop_time,
        output_connectors,
    })
}

/// A String value naming an existing file relative to the .ssd's folder becomes that file's
/// absolute path, so that a system runs from any working directory.
fn resolve_relative_file(value: Value, base: &Path) -> Value {
    match value {
        Value::String(s)
            if !s.is_empty() && Path::new(&s).is_relative() && base.join(&s).is_file() =>
        {
            let joined = base.join(&s);
            Value::String(
                std::path::absolute(&joined)
                    .unwrap_or(joined)
                    .display()
                    .to_string(),
            )
        }
        other => other,
    }
}

fn check_well_formed(text: &str) -> Result<(), String> {
    let mut reader = quick_xml::Reader::from_str(text);
    reader.config_mut().check_end_names = true;
    loop {
        match reader.read_event() {
            Ok(quick_xml::events::Event::Eof) => return Ok(()),
            Ok(_) => {}
            Err(e) => {
                let at = (reader.error_position() as usize).min(text.len());
                let line = text[..at].matches('\n').count() + 1;
                return Err(format!("line {line}: malformed XML: {e}"));
            }
        }
    }
}

/// The variable of connector `c`, checked against the FMU's kind and type.
fn check_connector(
    system: &System,
    component: &str,
    c: &RawConnector,
) -> Result<VariableRef, SystemError> {
    let context = format!("connector \"{}\" of component \"{component}\"", c.name);
    let r = system.find(component, &c.name, &context)?;
    let v = system.variable(r);
    let causality_matches = match c.kind.as_str() {
        "input" => v.causality == Causality::Input,
        "output" => v.causality == Causality::Output,
        "parameter" => v.causality == Causality::Parameter,
        "calculatedParameter" => v.causality == Causality::CalculatedParameter,
        "inout" => matches!(v.causality, Causality::Input | Causality::Output),
        _ => true,
    };
    if !causality_matches {
        return Err(SystemError::Invalid(format!(
            "{context}: kind \"{}\" but the FMU's variable has causality {:?}",
            c.kind, v.causality
        )));
    }
    let declared = c.type_name();
    if let Some(declared) = declared {
        let actual = match v.kind {
            VariableKind::Enumeration { .. } => "Enumeration",
            ref k => k.type_name(),
        };
        if declared != actual {
            return Err(SystemError::Invalid(format!(
                "{context}: declared {declared} but the FMU's variable is {actual}"
            )));
        }
    }
    Ok(r)
}

fn parameter_set(
    binding: &RawParameterBinding,
    base: &Path,
    ssd: &Path,
) -> Result<RawParameterSet, SspError> {
    let malformed = |reason: String| SspError::Malformed {
        path: ssd.to_path_buf(),
        reason,
    };
    if binding.prefix.as_deref().is_some_and(|p| !p.is_empty()) {
        return Err(malformed("ParameterBinding prefix is not supported".into()));
    }
    if let Some(source) = &binding.source {
        let ssv = base.join(source);
        let text = std::fs::read_to_string(&ssv).map_err(|e| SspError::Read {
            path: ssv.clone(),
            reason: e.to_string(),
        })?;
        check_well_formed(&text).map_err(|reason| SspError::Malformed {
            path: ssv.clone(),
            reason,
        })?;
        return quick_xml::de::from_str(&text).map_err(|e| SspError::Malformed {
            path: ssv,
            reason: format!("not an SSP 1.0 parameter set: {e}"),
        });
    }
    binding
        .values
        .as_ref()
        .map(|v| v.set.clone())
        .ok_or_else(|| malformed("ParameterBinding without source or ParameterValues".into()))
}

#[derive(Deserialize)]
struct RawSsd {
    #[serde(rename = "@name")]
    name: Option<String>,
    #[serde(rename = "System")]
    system: RawSystem,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: Option<RawDefaultExperiment>,
}

#[derive(Deserialize)]
struct RawDefaultExperiment {
    #[serde(rename = "@startTime")]
    start_time: Option<String>,
    #[serde(rename = "@stopTime")]
    stop_time: Option<String>,
}

#[derive(Deserialize)]
struct RawSystem {
    #[serde(rename = "Elements")]
    elements: Option<RawElements>,
    #[serde(rename = "Connections")]
    connections: Option<RawConnections>,
}

#[derive(Deserialize)]
struct RawElements {
    #[serde(rename = "Component", default)]
    components: Vec<RawComponent>,
}

#[derive(Deserialize)]
struct RawComponent {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@source")]
    source: String,
    #[serde(rename = "Connectors")]
    connectors: Option<RawConnectors>,
    #[serde(rename = "ParameterBindings")]
    parameter_bindings: Option<RawParameterBindings>,
}

#[derive(Deserialize)]
struct RawConnectors {
    #[serde(rename = "Connector", default)]
    connectors: Vec<RawConnector>,
}

#[derive(Deserialize)]
struct RawConnector {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@kind")]
    kind: String,
    #[serde(rename = "Real")]
    real: Option<serde::de::IgnoredAny>,
    #[serde(rename = "Integer")]
    integer: Option<serde::de::IgnoredAny>,
    #[serde(rename = "Boolean")]
    boolean: Option<serde::de::IgnoredAny>,
    #[serde(rename = "String")]
    string: Option<serde::de::IgnoredAny>,
    #[serde(rename = "Enumeration")]
    enumeration: Option<serde::de::IgnoredAny>,
}

impl RawConnector {
    fn type_name(&self) -> Option<&'static str> {
        [
            (self.real.is_some(), "Real"),
            (self.integer.is_some(), "Integer"),
            (self.boolean.is_some(), "Boolean"),
            (self.string.is_some(), "String"),
            (self.enumeration.is_some(), "Enumeration"),
        ]
        .into_iter()
        .find(|(present, _)| *present)
        .map(|(_, name)| name)
    }
}

#[derive(Deserialize)]
struct RawParameterBindings {
    #[serde(rename = "ParameterBinding", default)]
    bindings: Vec<RawParameterBinding>,
}

#[derive(Deserialize)]
struct RawParameterBinding {
    #[serde(rename = "@source")]
    source: Option<String>,
    #[serde(rename = "@prefix")]
    prefix: Option<String>,
    #[serde(rename = "ParameterValues")]
    values: Option<RawParameterValues>,
}

#[derive(Deserialize)]
struct RawParameterValues {
    #[serde(rename = "ParameterSet")]
    set: RawParameterSet,
}

#[derive(Deserialize, Clone)]
struct RawParameterSet {
    #[serde(rename = "Parameters")]
    parameters: Option<RawParameters>,
}

#[derive(Deserialize, Clone)]
struct RawParameters {
    #[serde(rename = "Parameter", default)]
    parameters: Vec<RawParameter>,
}

#[derive(Deserialize, Clone)]
struct RawParameter {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "Real")]
    real: Option<RawValue>,
    #[serde(rename = "Integer")]
    integer: Option<RawValue>,
    #[serde(rename = "Boolean")]
    boolean: Option<RawValue>,
    #[serde(rename = "String")]
    string: Option<RawValue>,
}

#[derive(Deserialize, Clone)]
struct RawValue {
    #[serde(rename = "@value")]
    value: String,
}

impl RawParameter {
    fn value(&self) -> Result<Value, String> {
        if let Some(v) = &self.real {
            v.value
                .trim()
                .parse()
                .map(Value::Real)
                .map_err(|_| format!("Real value \"{}\" is not a number", v.value))
        } else if let Some(v) = &self.integer {
            v.value
                .trim()
                .parse()
                .map(Value::Integer)
                .map_err(|_| format!("Integer value \"{}\" is not an integer", v.value))
        } else if let Some(v) = &self.boolean {
            match v.value.trim() {
                "true" | "1" => Ok(Value::Boolean(true)),
                "false" | "0" => Ok(Value::Boolean(false)),
                other => Err(format!("Boolean value \"{other}\" is not true or false")),
            }
        } else if let Some(v) = &self.string {
            Ok(Value::String(v.value.clone()))
        } else {
            Err("no Real, Integer, Boolean or String value".into())
        }
    }
}

#[derive(Deserialize)]
struct RawConnections {
    #[serde(rename = "Connection", default)]
    connections: Vec<RawConnection>,
}

#[derive(Deserialize)]
struct RawConnection {
    #[serde(rename = "@startElement")]
    start_element: Option<String>,
    #[serde(rename = "@startConnector")]
    start_connector: String,
    #[serde(rename = "@endElement")]
    end_element: Option<String>,
    #[serde(rename = "@endConnector")]
    end_connector: String,
}
