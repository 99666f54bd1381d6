//! Parsing an FMI 2.0 `modelDescription.xml` into typed variables and capabilities.
//!
//! Two passes over the text: a quick-xml event pass checks that the file is well-formed (an
//! error names its line) and records the line of every `ScalarVariable`; then serde reads the
//! elements into raw string-valued structs, and the typed conversion reports a bad or missing
//! attribute with the line of the variable it belongs to.
//!
//! Causality `independent` is read as [`Causality::Local`] and variability `constant` as
//! [`Variability::Fixed`]: a co-simulation master never connects either, so the crate's model
//! enums suffice.

use crate::fmi::model::{Causality, ValueReference, Variability};
use quick_xml::events::Event;
use serde::Deserialize;
use std::str::FromStr;

/// What is wrong with a modelDescription.xml.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}:{line}: {reason}")]
pub struct DescriptionError {
    /// The file as named to the user (path of the .fmu plus `!/modelDescription.xml`).
    pub file: String,
    /// 1-based line of the offending element (1 when not attributable).
    pub line: usize,
    /// What is wrong, naming the attribute and value.
    pub reason: String,
}

/// Type, start value and unit of a scalar variable.
#[derive(Debug, Clone, PartialEq)]
pub enum VariableKind {
    /// A real.
    Real {
        /// Start value.
        start: Option<f64>,
        /// Unit name, e.g. `"m"`, `"N.m"`.
        unit: Option<String>,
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
    /// A string.
    String {
        /// Start value.
        start: Option<String>,
    },
    /// An enumeration (handled as its integer value).
    Enumeration {
        /// Start value.
        start: Option<i32>,
    },
}

impl VariableKind {
    /// The FMI type name: `Real`, `Integer`, `Boolean`, `String` or `Enumeration`.
    pub fn type_name(&self) -> &'static str {
        match self {
            VariableKind::Real { .. } => "Real",
            VariableKind::Integer { .. } => "Integer",
            VariableKind::Boolean { .. } => "Boolean",
            VariableKind::String { .. } => "String",
            VariableKind::Enumeration { .. } => "Enumeration",
        }
    }

    /// Whether the variable has a start value.
    pub fn has_start(&self) -> bool {
        match self {
            VariableKind::Real { start, .. } => start.is_some(),
            VariableKind::Integer { start } | VariableKind::Enumeration { start } => {
                start.is_some()
            }
            VariableKind::Boolean { start } => start.is_some(),
            VariableKind::String { start } => start.is_some(),
        }
    }
}

/// One `ScalarVariable` of a model description.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarVariable {
    /// FMI name, e.g. `"q[1]"`.
    pub name: String,
    /// Value reference (unique per type).
    pub value_reference: ValueReference,
    /// Description, empty when absent.
    pub description: String,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Type, start value and unit.
    pub kind: VariableKind,
    /// 1-based line of the declaration in modelDescription.xml (0 for in-process models).
    pub line: usize,
}

/// The Co-Simulation capabilities an FMU declares.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CoSimCapabilities {
    /// File stem of the binary in `binaries/<platform>/`.
    pub model_identifier: String,
    /// `canGetAndSetFMUstate`: the FMU can be rolled back.
    pub can_get_and_set_fmu_state: bool,
    /// `canSerializeFMUstate`.
    pub can_serialize_fmu_state: bool,
    /// `canInterpolateInputs`: inputs may be ramped with `fmi2SetRealInputDerivatives`.
    pub can_interpolate_inputs: bool,
    /// `canHandleVariableCommunicationStepSize`.
    pub can_handle_variable_communication_step_size: bool,
    /// `maxOutputDerivativeOrder`.
    pub max_output_derivative_order: u32,
    /// `providesDirectionalDerivative`.
    pub provides_directional_derivative: bool,
    /// `needsExecutionTool`.
    pub needs_execution_tool: bool,
    /// `canBeInstantiatedOnlyOncePerProcess`.
    pub can_be_instantiated_only_once_per_process: bool,
}

/// The DefaultExperiment element.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DefaultExperiment {
    /// Start time (s).
    pub start_time: Option<f64>,
    /// Stop time (s).
    pub stop_time: Option<f64>,
    /// Step size (s).
    pub step_size: Option<f64>,
    /// Relative tolerance.
    pub tolerance: Option<f64>,
}

/// A parsed FMI 2.0 model description (Co-Simulation part).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    /// `fmiVersion`, "2.0".
    pub fmi_version: String,
    /// `modelName`.
    pub model_name: String,
    /// `guid`, passed to `fmi2Instantiate`.
    pub guid: String,
    /// `description`, empty when absent.
    pub description: String,
    /// The CoSimulation element.
    pub co_simulation: CoSimCapabilities,
    /// The DefaultExperiment, when given.
    pub default_experiment: DefaultExperiment,
    /// The model variables in declaration order.
    pub variables: Vec<ScalarVariable>,
}

impl ModelDescription {
    /// The variable of a given name.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// Parse the text of a modelDescription.xml; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, DescriptionError> {
        let variable_lines = well_formed_variable_lines(text, file)?;
        let raw: RawModelDescription =
            quick_xml::de::from_str(text).map_err(|e| DescriptionError {
                file: file.to_string(),
                line: 1,
                reason: format!("not an FMI 2.0 model description: {e}"),
            })?;
        raw.into_typed(file, &variable_lines)
    }
}

/// 1-based line numbers of byte offsets of a text, counting each newline once when the offsets
/// grow (as a reader's do), so that numbering every variable is linear in the text.
struct LineCounter<'t> {
    text: &'t str,
    offset: usize,
    line: usize,
}

impl<'t> LineCounter<'t> {
    fn new(text: &'t str) -> Self {
        LineCounter {
            text,
            offset: 0,
            line: 1,
        }
    }

    fn line_of(&mut self, offset: u64) -> usize {
        let offset = (offset as usize).min(self.text.len());
        if offset < self.offset {
            *self = LineCounter::new(self.text);
        }
        self.line += self.text.as_bytes()[self.offset..offset]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        self.offset = offset;
        self.line
    }
}

/// Check well-formedness and return the 1-based line of each `ScalarVariable`, in order.
fn well_formed_variable_lines(text: &str, file: &str) -> Result<Vec<usize>, DescriptionError> {
    let mut counter = LineCounter::new(text);
    let mut reader = quick_xml::Reader::from_str(text);
    reader.config_mut().check_end_names = true;
    let mut lines = Vec::new();
    loop {
        let before = reader.buffer_position();
        match reader.read_event() {
            Ok(Event::Eof) => break,
            Ok(Event::Start(e)) | Ok(Event::Empty(e))
                if e.local_name().as_ref() == b"ScalarVariable" =>
            {
                // `before` may sit on whitespace preceding the tag; skip to the '<'.
                let start = text[before as usize..]
                    .find('<')
                    .map_or(before as usize, |i| before as usize + i);
                lines.push(counter.line_of(start as u64));
            }
            Ok(_) => {}
            Err(e) => {
                return Err(DescriptionError {
                    file: file.to_string(),
                    line: counter.line_of(reader.error_position()),
                    reason: format!("malformed XML: {e}"),
                })
            }
        }
    }
    Ok(lines)
}

#[derive(Deserialize)]
struct RawModelDescription {
    #[serde(rename = "@fmiVersion")]
    fmi_version: Option<String>,
    #[serde(rename = "@modelName")]
    model_name: Option<String>,
    #[serde(rename = "@guid")]
    guid: Option<String>,
    #[serde(rename = "@description")]
    description: Option<String>,
    #[serde(rename = "CoSimulation")]
    co_simulation: Option<RawCoSimulation>,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: Option<RawDefaultExperiment>,
    #[serde(rename = "ModelVariables")]
    model_variables: Option<RawModelVariables>,
}

#[derive(Deserialize)]
struct RawCoSimulation {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: Option<String>,
    #[serde(rename = "@canGetAndSetFMUstate")]
    can_get_and_set_fmu_state: Option<String>,
    #[serde(rename = "@canSerializeFMUstate")]
    can_serialize_fmu_state: Option<String>,
    #[serde(rename = "@canInterpolateInputs")]
    can_interpolate_inputs: Option<String>,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    can_handle_variable_communication_step_size: Option<String>,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: Option<String>,
    #[serde(rename = "@providesDirectionalDerivative")]
    provides_directional_derivative: Option<String>,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: Option<String>,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    can_be_instantiated_only_once_per_process: Option<String>,
}

#[derive(Deserialize)]
struct RawDefaultExperiment {
    #[serde(rename = "@startTime")]
    start_time: Option<String>,
    #[serde(rename = "@stopTime")]
    stop_time: Option<String>,
    #[serde(rename = "@stepSize")]
    step_size: Option<String>,
    #[serde(rename = "@tolerance")]
    tolerance: Option<String>,
}

#[derive(Deserialize)]
struct RawModelVariables {
    #[serde(rename = "ScalarVariable", default)]
    variables: Vec<RawScalarVariable>,
}

#[derive(Deserialize)]
struct RawScalarVariable {
    #[serde(rename = "@name")]
    name: Option<String>,
    #[serde(rename = "@valueReference")]
    value_reference: Option<String>,
    #[serde(rename = "@description")]
    description: Option<String>,
    #[serde(rename = "@causality")]
    causality: Option<String>,
    #[serde(rename = "@variability")]
    variability: Option<String>,
    #[serde(rename = "Real")]
    real: Option<RawTyped>,
    #[serde(rename = "Integer")]
    integer: Option<RawTyped>,
    #[serde(rename = "Boolean")]
    boolean: Option<RawTyped>,
    #[serde(rename = "String")]
    string: Option<RawTyped>,
    #[serde(rename = "Enumeration")]
    enumeration: Option<RawTyped>,
}

#[derive(Deserialize)]
struct RawTyped {
    #[serde(rename = "@start")]
    start: Option<String>,
    #[serde(rename = "@unit")]
    unit: Option<String>,
}

/// Converts attribute strings to typed values, naming file, line, attribute and value on error.
struct AttributeReader<'a> {
    file: &'a str,
    line: usize,
}

impl AttributeReader<'_> {
    fn error(&self, reason: String) -> DescriptionError {
        DescriptionError {
            file: self.file.to_string(),
            line: self.line,
            reason,
        }
    }

    fn number<T: FromStr>(
        &self,
        attribute: &str,
        value: &Option<String>,
    ) -> Result<Option<T>, DescriptionError> {
        value
            .as_deref()
            .map(|s| {
                s.trim().parse::<T>().map_err(|_| {
                    self.error(format!(
                        "attribute {attribute}=\"{s}\" is not a valid number"
                    ))
                })
            })
            .transpose()
    }

    fn boolean(
        &self,
        attribute: &str,
        value: &Option<String>,
    ) -> Result<Option<bool>, DescriptionError> {
        match value.as_deref().map(str::trim) {
            None => Ok(None),
            Some("true") | Some("1") => Ok(Some(true)),
            Some("false") | Some("0") => Ok(Some(false)),
            Some(other) => Err(self.error(format!(
                "attribute {attribute}=\"{other}\" is not a boolean"
            ))),
        }
    }

    fn required<'v>(
        &self,
        attribute: &str,
        value: &'v Option<String>,
    ) -> Result<&'v str, DescriptionError> {
        value
            .as_deref()
            .ok_or_else(|| self.error(format!("missing required attribute {attribute}")))
    }
}

impl RawModelDescription {
    fn into_typed(
        self,
        file: &str,
        variable_lines: &[usize],
    ) -> Result<ModelDescription, DescriptionError> {
        let top = AttributeReader { file, line: 1 };
        let fmi_version = top.required("fmiVersion", &self.fmi_version)?.to_string();
        if !fmi_version.starts_with("2.") {
            return Err(top.error(format!(
                "fmiVersion=\"{fmi_version}\": only FMI 2.0 is supported"
            )));
        }
        let co = self.co_simulation.ok_or_else(|| {
            top.error("no CoSimulation element: not a Co-Simulation FMU".to_string())
        })?;
        let flag =
            |name: &str, v: &Option<String>| top.boolean(name, v).map(|b| b.unwrap_or(false));
        let co_simulation = CoSimCapabilities {
            model_identifier: top
                .required("CoSimulation modelIdentifier", &co.model_identifier)?
                .to_string(),
            can_get_and_set_fmu_state: flag("canGetAndSetFMUstate", &co.can_get_and_set_fmu_state)?,
            can_serialize_fmu_state: flag("canSerializeFMUstate", &co.can_serialize_fmu_state)?,
            can_interpolate_inputs: flag("canInterpolateInputs", &co.can_interpolate_inputs)?,
            can_handle_variable_communication_step_size: flag(
                "canHandleVariableCommunicationStepSize",
                &co.can_handle_variable_communication_step_size,
            )?,
            max_output_derivative_order: top
                .number("maxOutputDerivativeOrder", &co.max_output_derivative_order)?
                .unwrap_or(0),
            provides_directional_derivative: flag(
                "providesDirectionalDerivative",
                &co.provides_directional_derivative,
            )?,
            needs_execution_tool: flag("needsExecutionTool", &co.needs_execution_tool)?,
            can_be_instantiated_only_once_per_process: flag(
                "canBeInstantiatedOnlyOncePerProcess",
                &co.can_be_instantiated_only_once_per_process,
            )?,
        };
        let default_experiment = match &self.default_experiment {
            None => DefaultExperiment::default(),
            Some(d) => DefaultExperiment {
                start_time: top.number("startTime", &d.start_time)?,
                stop_time: top.number("stopTime", &d.stop_time)?,
                step_size: top.number("stepSize", &d.step_size)?,
                tolerance: top.number("tolerance", &d.tolerance)?,
            },
        };
        let raw_variables = self
            .model_variables
            .map(|m| m.variables)
            .unwrap_or_default();
        let variables = raw_variables
            .into_iter()
            .enumerate()
            .map(|(i, raw)| {
                let line = variable_lines.get(i).copied().unwrap_or(1);
                raw.into_typed(&AttributeReader { file, line })
            })
            .collect::<Result<Vec<_>, _>>()?;
        check_unique_names(file, &variables)?;
        Ok(ModelDescription {
            fmi_version,
            model_name: top.required("modelName", &self.model_name)?.to_string(),
            guid: top.required("guid", &self.guid)?.to_string(),
            description: self.description.unwrap_or_default(),
            co_simulation,
            default_experiment,
            variables,
        })
    }
}

/// Variable names must be unique (FMI 2.0, 2.2.7): the error names each repeated one with its
/// lines.
fn check_unique_names(file: &str, variables: &[ScalarVariable]) -> Result<(), DescriptionError> {
    let mut first_line: std::collections::HashMap<&str, usize> = Default::default();
    let mut repeated: Vec<(&str, usize, usize)> = Vec::new();
    for v in variables {
        if let Some(&first) = first_line.get(v.name.as_str()) {
            repeated.push((&v.name, first, v.line));
        } else {
            first_line.insert(&v.name, v.line);
        }
    }
    let Some(&(_, _, line)) = repeated.first() else {
        return Ok(());
    };
    let listed: Vec<String> = repeated
        .iter()
        .take(10)
        .map(|(name, first, again)| {
            format!(
                "\"{}\" (lines {first} and {again})",
                crate::fmi::model::abbreviate(name, 120)
            )
        })
        .collect();
    let more = repeated.len().saturating_sub(listed.len());
    Err(DescriptionError {
        file: file.to_string(),
        line,
        reason: format!(
            "duplicate variable names: {}{}",
            listed.join(", "),
            if more > 0 {
                format!(" and {more} more")
            } else {
                String::new()
            }
        ),
    })
}

impl RawScalarVariable {
    fn into_typed(self, at: &AttributeReader<'_>) -> Result<ScalarVariable, DescriptionError> {
        let name = at.required("name", &self.name)?.to_string();
        let named = |e: DescriptionError| DescriptionError {
            reason: format!("variable \"{name}\": {}", e.reason),
            ..e
        };
        let value_reference = at
            .number::<ValueReference>("valueReference", &self.value_reference)
            .and_then(|v| {
                v.ok_or_else(|| at.error("missing required attribute valueReference".into()))
            })
            .map_err(named)?;
        let causality = match self.causality.as_deref().unwrap_or("local") {
            "parameter" => Causality::Parameter,
            "calculatedParameter" => Causality::CalculatedParameter,
            "input" => Causality::Input,
            "output" => Causality::Output,
            "local" | "independent" => Causality::Local,
            other => return Err(named(at.error(format!("unknown causality \"{other}\"")))),
        };
        let variability = match self.variability.as_deref().unwrap_or("continuous") {
            "constant" | "fixed" => Variability::Fixed,
            "tunable" => Variability::Tunable,
            "discrete" => Variability::Discrete,
            "continuous" => Variability::Continuous,
            other => return Err(named(at.error(format!("unknown variability \"{other}\"")))),
        };
        let kind = if let Some(t) = &self.real {
            VariableKind::Real {
                start: at.number("start", &t.start).map_err(named)?,
                unit: t.unit.clone(),
            }
        } else if let Some(t) = &self.integer {
            VariableKind::Integer {
                start: at.number("start", &t.start).map_err(named)?,
            }
        } else if let Some(t) = &self.boolean {
            VariableKind::Boolean {
                start: at.boolean("start", &t.start).map_err(named)?,
            }
        } else if let Some(t) = &self.string {
            VariableKind::String {
                start: t.start.clone(),
            }
        } else if let Some(t) = &self.enumeration {
            VariableKind::Enumeration {
                start: at.number("start", &t.start).map_err(named)?,
            }
        } else {
            return Err(named(at.error(
                "no type element (Real, Integer, Boolean, String or Enumeration)".into(),
            )));
        };
        Ok(ScalarVariable {
            name,
            value_reference,
            description: self.description.unwrap_or_default(),
            causality,
            variability,
            kind,
            line: at.line,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Osc" guid="{abc}" description="test">
  <CoSimulation modelIdentifier="Osc" canGetAndSetFMUstate="true" canInterpolateInputs="true"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="F" valueReference="1" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="file" valueReference="0" causality="parameter" variability="fixed">
      <String start="a.json"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="1"/></Outputs></ModelStructure>
</fmiModelDescription>"#;

    /// A description of `n` variables, one per line after the header.
    fn with_variables(n: usize) -> String {
        let mut text = GOOD.split("<ModelVariables>").next().unwrap().to_string();
        text.push_str("<ModelVariables>\n");
        for i in 0..n {
            text.push_str(&format!(
                "    <ScalarVariable name=\"v{i}\" valueReference=\"{i}\" causality=\"input\"><Real start=\"0\"/></ScalarVariable>\n"
            ));
        }
        text.push_str("  </ModelVariables>\n</fmiModelDescription>\n");
        text
    }

    /// Parsing is linear in the number of variables (it used to count lines from the start
    /// for every variable: 400k variables did not finish in 120 s).
    #[test]
    fn four_hundred_thousand_variables_parse_in_linear_time() {
        let text = with_variables(400_000);
        let start = std::time::Instant::now();
        let d = ModelDescription::parse(&text, "big.xml").unwrap();
        eprintln!(
            "400000 variables ({} MB) parsed in {:.2} s",
            text.len() / 1_000_000,
            start.elapsed().as_secs_f64()
        );
        assert_eq!(d.variables.len(), 400_000);
        assert_eq!(d.variables[399_999].line, 400_005);
    }

    #[test]
    fn duplicate_variable_names_are_an_error_naming_them() {
        let text = with_variables(4)
            .replace("name=\"v2\"", "name=\"v0\"")
            .replace("name=\"v3\"", "name=\"v1\"");
        let e = ModelDescription::parse(&text, "dup.xml").unwrap_err();
        assert_eq!(
            e.to_string(),
            "dup.xml:8: duplicate variable names: \"v0\" (lines 6 and 8), \"v1\" (lines 7 and 9)"
        );
    }

    #[test]
    fn parses_variables_and_capabilities() {
        let d = ModelDescription::parse(GOOD, "md.xml").unwrap();
        assert_eq!(d.co_simulation.model_identifier, "Osc");
        assert!(d.co_simulation.can_get_and_set_fmu_state);
        assert!(d.co_simulation.can_interpolate_inputs);
        assert!(!d.co_simulation.can_serialize_fmu_state);
        assert_eq!(d.default_experiment.step_size, Some(0.01));
        assert_eq!(d.variables.len(), 3);
        let x = d.variable("x").unwrap();
        assert_eq!(x.causality, Causality::Output);
        assert_eq!(x.line, 6);
        assert_eq!(
            x.kind,
            VariableKind::Real {
                start: None,
                unit: Some("m".into())
            }
        );
        assert_eq!(d.variable("F").unwrap().line, 9);
        assert_eq!(
            d.variable("file").unwrap().kind,
            VariableKind::String {
                start: Some("a.json".into())
            }
        );
    }

    #[test]
    fn malformed_xml_names_the_line() {
        let broken = GOOD.replace(
            "</ScalarVariable>\n    <ScalarVariable name=\"F\"",
            "</ScalarVar>\n    <ScalarVariable name=\"F\"",
        );
        let e = ModelDescription::parse(&broken, "md.xml").unwrap_err();
        assert_eq!(e.line, 8, "{e}");
        assert!(e.to_string().starts_with("md.xml:8: malformed XML"), "{e}");
    }

    #[test]
    fn bad_attribute_names_variable_line_and_value() {
        let bad = GOOD.replace("valueReference=\"1\"", "valueReference=\"one\"");
        let e = ModelDescription::parse(&bad, "md.xml").unwrap_err();
        assert_eq!(e.line, 9);
        assert!(
            e.reason.contains("variable \"F\"") && e.reason.contains("\"one\""),
            "{e}"
        );
    }

    #[test]
    fn model_exchange_only_is_rejected() {
        let me = GOOD.replace("<CoSimulation modelIdentifier=\"Osc\" canGetAndSetFMUstate=\"true\" canInterpolateInputs=\"true\"/>", "<ModelExchange modelIdentifier=\"Osc\"/>");
        let e = ModelDescription::parse(&me, "md.xml").unwrap_err();
        assert!(e.reason.contains("CoSimulation"), "{e}");
    }
}
