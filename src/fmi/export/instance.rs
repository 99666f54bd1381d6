//! One FMU instance: the model behind the C ABI, its state machine, time and logger.
//!
//! Everything here is safe Rust on slices; `abi.rs` turns the C arguments into these calls. Each
//! method checks what it needs beyond the state machine (which `abi.rs` checks before calling)
//! and returns a [`Failure`] whose message names the variable, value or argument at fault.

use super::catalog::{Catalog, Kind};
use super::fmu_state::{self, LayerState, Snapshot};
use super::logger::Logger;
use super::phase::Phase;
use super::uri::file_uri_to_path;
use crate::fmi::model::{Causality, ModelError, StepError, ValueReference, Variable};
use crate::models::{find_by_guid, DynModel, RegisteredModel};
use std::ffi::CString;
use std::path::PathBuf;

/// Why a call did not succeed.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// fmi2Error: the instance goes to the error state.
    Error(String),
    /// fmi2Discard: the step was not taken, a smaller one may succeed.
    Discard(String),
}

impl From<String> for Failure {
    fn from(message: String) -> Self {
        Failure::Error(message)
    }
}

impl From<ModelError> for Failure {
    fn from(e: ModelError) -> Self {
        Failure::Error(e.0)
    }
}

/// Result of an instance call.
pub type CallResult<T = ()> = Result<T, Failure>;

/// Relative tolerance when comparing the master's communication point with the instance's time:
/// masters accumulate `t += h` in floating point, so exact equality is too strict.
const TIME_MATCH_TOLERANCE: f64 = 1e-9;

/// One instance of a registered model.
pub struct Instance {
    /// Where messages go.
    pub logger: Logger,
    catalog: Catalog,
    registered: RegisteredModel,
    resources: Option<PathBuf>,
    model: Box<dyn DynModel>,
    layer: LayerState,
    /// Backing store of the strings handed out by `fmi2GetString` (valid until the next call).
    string_buffer: Vec<CString>,
}

impl Instance {
    /// `fmi2Instantiate` for Co-Simulation: pick the model by `guid` in `registry`, resolve the
    /// resource location and create the model.
    pub fn new(
        registry: &[RegisteredModel],
        guid: &str,
        resource_location: Option<&str>,
        logger: Logger,
    ) -> Result<Instance, String> {
        let registered = *find_by_guid(registry, guid).ok_or_else(|| {
            let known: Vec<String> = registry
                .iter()
                .map(|m| {
                    let info = (m.info)();
                    format!("{} {}", info.model_identifier, info.guid)
                })
                .collect();
            format!(
                "no model has GUID '{guid}' (this binary provides: {})",
                known.join(", ")
            )
        })?;
        let resources = resource_location.map(file_uri_to_path).transpose()?;
        let model = (registered.instantiate)(resources.as_deref()).map_err(|e| e.0)?;
        let info = (registered.info)();
        let start_time = info.default_experiment.0;
        Ok(Instance {
            logger,
            catalog: Catalog::new(info),
            registered,
            resources,
            model,
            layer: LayerState {
                phase: Phase::Instantiated,
                time: start_time,
                start_time,
                stop_time: None,
            },
            string_buffer: Vec::new(),
        })
    }

    /// The state-machine state.
    pub fn phase(&self) -> Phase {
        self.layer.phase
    }

    /// Enter the error state (after any fmi2Error).
    pub fn enter_error_state(&mut self) {
        self.layer.phase = Phase::Error;
    }

    /// The model's GUID.
    pub fn guid(&self) -> &'static str {
        self.catalog.info.guid
    }

    /// `fmi2SetupExperiment` (the tolerance is not used: the solvers have no error control).
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> CallResult {
        if !start.is_finite() {
            return Err(format!("startTime is {start}; it must be finite").into());
        }
        if let Some(stop) = stop {
            if !(stop.is_finite() && stop >= start) {
                return Err(format!(
                    "stopTime is {stop}; it must be finite and not before startTime {start}"
                )
                .into());
            }
        }
        self.layer.start_time = start;
        self.layer.time = start;
        self.layer.stop_time = stop;
        Ok(())
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> CallResult {
        self.layer.phase = Phase::InitializationMode;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: the model validates its parameters and initializes.
    pub fn exit_initialization_mode(&mut self) -> CallResult {
        self.model.initialize(self.layer.start_time)?;
        self.layer.time = self.layer.start_time;
        self.layer.phase = Phase::StepComplete;
        Ok(())
    }

    /// The warnings of the call that just succeeded (see `Model::take_warnings`).
    pub fn take_warnings(&mut self) -> Vec<String> {
        self.model.take_warnings()
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> CallResult {
        self.layer.phase = Phase::Terminated;
        Ok(())
    }

    /// `fmi2Reset`: a fresh model with start values, back to the instantiated state.
    pub fn reset(&mut self) -> CallResult {
        self.model = (self.registered.instantiate)(self.resources.as_deref())?;
        let start_time = self.catalog.info.default_experiment.0;
        self.layer = LayerState {
            phase: Phase::Instantiated,
            time: start_time,
            start_time,
            stop_time: None,
        };
        Ok(())
    }

    /// `fmi2DoStep` from `t` to `t + h` (s).
    pub fn do_step(&mut self, t: f64, h: f64) -> CallResult {
        if !t.is_finite() {
            return Err(format!("currentCommunicationPoint is {t}; it must be finite").into());
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(
                format!("communicationStepSize is {h}; it must be positive and finite").into(),
            );
        }
        let now = self.layer.time;
        if (t - now).abs() > TIME_MATCH_TOLERANCE * now.abs().max(1.0) {
            return Err(format!(
                "currentCommunicationPoint {t} s does not match the instance's time {now} s"
            )
            .into());
        }
        if let Some(stop) = self.layer.stop_time {
            if t + h > stop + TIME_MATCH_TOLERANCE * stop.abs().max(1.0) {
                return Err(format!("step to {} s goes beyond stopTime {stop} s", t + h).into());
            }
        }
        match self.model.do_step(t, h) {
            Ok(()) => {
                self.layer.time = t + h;
                Ok(())
            }
            Err(StepError::Discard(m)) => {
                self.layer.phase = Phase::StepFailed;
                Err(Failure::Discard(format!(
                    "step from {t} s by {h} s not taken: {m}"
                )))
            }
            Err(StepError::Error(m)) => Err(Failure::Error(format!(
                "step from {t} s by {h} s failed: {m}"
            ))),
        }
    }

    /// Time up to which the last step succeeded (s), for `fmi2GetRealStatus`.
    pub fn last_successful_time(&self) -> f64 {
        self.layer.time
    }

    /// The variable of type `kind` at `vr` (error names both).
    fn variable(&self, kind: Kind, vr: ValueReference) -> Result<&Variable, String> {
        self.catalog.lookup(kind, vr)
    }

    /// Check that variable `vr` of type `kind` exists and may be set now.
    fn settable(&self, kind: Kind, vr: ValueReference) -> Result<&Variable, String> {
        let variable = self.variable(kind, vr)?;
        Catalog::check_settable(variable, self.layer.phase)?;
        Ok(variable)
    }

    /// `fmi2SetReal`; non-finite values are rejected naming the variable.
    pub fn set_reals(&mut self, vrs: &[ValueReference], values: &[f64]) -> CallResult {
        for (&vr, &value) in vrs.iter().zip(values) {
            let variable = self.settable(Kind::Real, vr)?;
            if !value.is_finite() {
                return Err(format!(
                    "variable '{}' (value reference {vr}) cannot be set to the non-finite value {value}",
                    variable.name
                )
                .into());
            }
            self.model.set_real(vr, value)?;
        }
        Ok(())
    }

    /// `fmi2GetReal`; a non-finite value is never handed out: it is an error naming the variable.
    pub fn get_reals(&self, vrs: &[ValueReference], values: &mut [f64]) -> CallResult {
        for (&vr, value) in vrs.iter().zip(values) {
            let variable = self.variable(Kind::Real, vr)?;
            let v = self.model.get_real(vr)?;
            if !v.is_finite() {
                return Err(format!(
                    "variable '{}' (value reference {vr}) is {v}: the model produced a non-finite value",
                    variable.name
                )
                .into());
            }
            *value = v;
        }
        Ok(())
    }

    /// `fmi2SetInteger`.
    pub fn set_integers(&mut self, vrs: &[ValueReference], values: &[i32]) -> CallResult {
        for (&vr, &value) in vrs.iter().zip(values) {
            self.settable(Kind::Integer, vr)?;
            self.model.set_integer(vr, value)?;
        }
        Ok(())
    }

    /// `fmi2GetInteger`.
    pub fn get_integers(&self, vrs: &[ValueReference], values: &mut [i32]) -> CallResult {
        for (&vr, value) in vrs.iter().zip(values) {
            self.variable(Kind::Integer, vr)?;
            *value = self.model.get_integer(vr)?;
        }
        Ok(())
    }

    /// `fmi2SetBoolean`.
    pub fn set_booleans(&mut self, vrs: &[ValueReference], values: &[bool]) -> CallResult {
        for (&vr, &value) in vrs.iter().zip(values) {
            self.settable(Kind::Boolean, vr)?;
            self.model.set_boolean(vr, value)?;
        }
        Ok(())
    }

    /// `fmi2GetBoolean`.
    pub fn get_booleans(&self, vrs: &[ValueReference], values: &mut [bool]) -> CallResult {
        for (&vr, value) in vrs.iter().zip(values) {
            self.variable(Kind::Boolean, vr)?;
            *value = self.model.get_boolean(vr)?;
        }
        Ok(())
    }

    /// `fmi2SetString`.
    pub fn set_strings(&mut self, vrs: &[ValueReference], values: &[String]) -> CallResult {
        for (&vr, value) in vrs.iter().zip(values) {
            self.settable(Kind::String, vr)?;
            self.model.set_string(vr, value)?;
        }
        Ok(())
    }

    /// `fmi2GetString`: the strings stay valid until the next `fmi2GetString` on this instance.
    pub fn get_strings(&mut self, vrs: &[ValueReference]) -> CallResult<&[CString]> {
        let mut strings = Vec::with_capacity(vrs.len());
        for &vr in vrs {
            self.variable(Kind::String, vr)?;
            let text = self.model.get_string(vr)?;
            strings.push(CString::new(text).map_err(|_| {
                format!("string variable with value reference {vr} contains a NUL byte")
            })?);
        }
        self.string_buffer = strings;
        Ok(&self.string_buffer)
    }

    /// `fmi2SetRealInputDerivatives`: derivatives of order 1 up to the model's maximum, for
    /// real inputs, when the model declares `canInterpolateInputs`.
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[ValueReference],
        orders: &[i32],
        values: &[f64],
    ) -> CallResult {
        let info = &self.catalog.info;
        if !info.can_interpolate_inputs {
            return Err(format!(
                "model {} does not interpolate inputs (canInterpolateInputs is false)",
                info.model_identifier
            )
            .into());
        }
        let max_order = info.max_output_derivative_order;
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            let variable = self.settable(Kind::Real, vr)?;
            if variable.causality != Causality::Input {
                return Err(format!(
                    "variable '{}' (value reference {vr}) is not an input, so it has no input derivative",
                    variable.name
                )
                .into());
            }
            let order = u32::try_from(order)
                .ok()
                .filter(|o| (1..=max_order).contains(o))
                .ok_or_else(|| {
                    format!(
                        "derivative order {order} of '{}' is out of range 1..={max_order}",
                        variable.name
                    )
                })?;
            if !value.is_finite() {
                return Err(format!(
                    "derivative of order {order} of '{}' cannot be the non-finite value {value}",
                    variable.name
                )
                .into());
            }
            self.model.set_real_input_derivative(vr, order, value)?;
        }
        Ok(())
    }

    /// `fmi2GetFMUstate`: a complete copy, written into `existing` when the environment passes one.
    pub fn save_state(&self, existing: Option<&mut Snapshot>) -> CallResult<Option<Snapshot>> {
        let model = self.model.clone_box();
        match existing {
            Some(snapshot) => {
                self.check_snapshot(snapshot)?;
                snapshot.layer = self.layer;
                snapshot.model = model;
                snapshot.serialized = None;
                Ok(None)
            }
            None => Ok(Some(Snapshot::new(self.guid(), self.layer, model))),
        }
    }

    /// `fmi2SetFMUstate`: restore a copy made by this model type.
    pub fn restore_state(&mut self, snapshot: &Snapshot) -> CallResult {
        self.check_snapshot(snapshot)?;
        self.model = snapshot.model.clone_box();
        self.layer = snapshot.layer;
        Ok(())
    }

    /// `fmi2SerializedFMUstateSize` and `fmi2SerializeFMUstate`: the bytes of `snapshot`.
    pub fn serialized<'s>(&self, snapshot: &'s mut Snapshot) -> CallResult<&'s [u8]> {
        self.check_snapshot(snapshot)?;
        if snapshot.serialized.is_none() {
            snapshot.serialized = Some(fmu_state::serialize(snapshot)?);
        }
        Ok(snapshot.serialized.as_deref().unwrap_or_default())
    }

    /// `fmi2DeSerializeFMUstate`: a snapshot from bytes written by [`Instance::serialized`].
    pub fn deserialize_state(&self, bytes: &[u8]) -> CallResult<Snapshot> {
        Ok(fmu_state::deserialize(
            bytes,
            self.guid(),
            self.model.as_ref(),
        )?)
    }

    /// Check that `snapshot` is an FMU state of this instance's model.
    pub fn check_snapshot(&self, snapshot: &Snapshot) -> Result<(), String> {
        if snapshot.guid != self.guid() {
            return Err(format!(
                "FMU state belongs to the model with GUID {}, not to this one ({})",
                snapshot.guid,
                self.guid()
            ));
        }
        Ok(())
    }
}
