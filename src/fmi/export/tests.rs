//! Tests of the C ABI, calling the exported functions directly on a small test model.

use super::abi::*;
use super::ffi::*;
use super::fmu_state::{FORMAT_VERSION, MAGIC};
use super::model_description::{check_model_info, model_description};
use crate::fmi::model::*;
use crate::models::{RegisteredModel, REGISTRY};
use serde::{Deserialize, Serialize};
use std::ffi::{CStr, CString};
use std::os::raw::c_char;
use std::path::Path;
use std::ptr;
use std::sync::{Mutex, OnceLock};

/// A scalar integrator y' = gain * u, exact for a held input and for a linearly extrapolated one
/// (input derivative of order 1). Steps longer than `max_step` are discarded; `panic_on_step`
/// makes the next step panic (to test that no panic crosses the ABI).
#[derive(Clone, Serialize, Deserialize)]
struct Integrator {
    gain: f64,
    max_step: f64,
    label: String,
    panic_on_step: bool,
    count: i32,
    u: f64,
    du_dt: f64,
    y: f64,
    #[serde(skip)]
    warnings: Vec<String>,
}

/// Gains above this initialize with a warning.
const LARGE_GAIN: f64 = 1e3;

const GAIN: u32 = 0;
const MAX_STEP: u32 = 1;
const U: u32 = 2;
const Y: u32 = 3;
const LABEL: u32 = 0;
const PANIC: u32 = 0;
const COUNT: u32 = 0;
const GUID: &str = "{00000000-test-4000-8000-integrator00}";

fn var(
    name: &str,
    vr: u32,
    causality: Causality,
    variability: Variability,
    kind: VariableType,
) -> Variable {
    Variable {
        name: name.into(),
        value_reference: vr,
        description: format!("test variable {name}"),
        causality,
        variability,
        kind,
    }
}

impl Model for Integrator {
    fn info() -> ModelInfo {
        use Causality::*;
        use Variability::*;
        let real = |start, unit| VariableType::Real { start, unit };
        ModelInfo {
            model_identifier: "Integrator",
            guid: GUID,
            description: "y' = gain u",
            can_interpolate_inputs: true,
            max_output_derivative_order: 1,
            default_experiment: (0.0, 1.0, 0.1),
            units: vec![UnitDefinition {
                name: "m",
                kg: 0,
                m: 1,
                s: 0,
                rad: 0,
            }],
            variables: vec![
                var("gain", GAIN, Parameter, Fixed, real(Some(1.0), None)),
                var(
                    "max_step",
                    MAX_STEP,
                    Parameter,
                    Tunable,
                    real(Some(1.0), None),
                ),
                var("u", U, Input, Continuous, real(Some(0.0), None)),
                var("y", Y, Output, Continuous, real(None, Some("m"))),
                var(
                    "label",
                    LABEL,
                    Parameter,
                    Fixed,
                    VariableType::String { start: Some("x") },
                ),
                var(
                    "panic_on_step",
                    PANIC,
                    Parameter,
                    Tunable,
                    VariableType::Boolean { start: Some(false) },
                ),
                var(
                    "count",
                    COUNT,
                    Output,
                    Discrete,
                    VariableType::Integer { start: None },
                ),
            ],
        }
    }
    fn instantiate(_resources: Option<&Path>) -> Result<Self, ModelError> {
        Ok(Integrator {
            gain: 1.0,
            max_step: 1.0,
            label: "x".into(),
            panic_on_step: false,
            count: 0,
            u: 0.0,
            du_dt: 0.0,
            y: 0.0,
            warnings: Vec::new(),
        })
    }
    fn set_real(&mut self, vr: ValueReference, value: f64) -> Result<(), ModelError> {
        match vr {
            GAIN => self.gain = value,
            MAX_STEP => self.max_step = value,
            U => {
                self.u = value;
                self.du_dt = 0.0;
            }
            _ => return Err(ModelError::new(format!("cannot set {vr}"))),
        }
        Ok(())
    }
    fn get_real(&self, vr: ValueReference) -> Result<f64, ModelError> {
        match vr {
            GAIN => Ok(self.gain),
            MAX_STEP => Ok(self.max_step),
            U => Ok(self.u),
            Y => Ok(self.y),
            _ => Err(ModelError::new(format!("no real {vr}"))),
        }
    }
    fn get_integer(&self, _vr: ValueReference) -> Result<i32, ModelError> {
        Ok(self.count)
    }
    fn set_boolean(&mut self, _vr: ValueReference, value: bool) -> Result<(), ModelError> {
        self.panic_on_step = value;
        Ok(())
    }
    fn get_boolean(&self, _vr: ValueReference) -> Result<bool, ModelError> {
        Ok(self.panic_on_step)
    }
    fn set_string(&mut self, _vr: ValueReference, value: &str) -> Result<(), ModelError> {
        self.label = value.into();
        Ok(())
    }
    fn get_string(&self, _vr: ValueReference) -> Result<String, ModelError> {
        Ok(self.label.clone())
    }
    fn set_real_input_derivative(
        &mut self,
        _vr: ValueReference,
        _order: u32,
        value: f64,
    ) -> Result<(), ModelError> {
        self.du_dt = value;
        Ok(())
    }
    fn initialize(&mut self, _start_time: f64) -> Result<(), ModelError> {
        if self.gain < 0.0 {
            return Err(ModelError::new(format!(
                "gain = {} must not be negative",
                self.gain
            )));
        }
        if self.gain > LARGE_GAIN {
            self.warnings.push(format!(
                "gain = {} is over {LARGE_GAIN}: the output may overflow",
                self.gain
            ));
        }
        Ok(())
    }
    fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.warnings)
    }
    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), StepError> {
        if self.panic_on_step {
            panic!("test panic inside do_step");
        }
        if h > self.max_step {
            return Err(StepError::Discard(format!(
                "h = {h} exceeds max_step = {}",
                self.max_step
            )));
        }
        self.y += self.gain * (self.u * h + 0.5 * self.du_dt * h * h);
        self.u += self.du_dt * h;
        self.count += 1;
        Ok(())
    }
}

/// The test model's registry entry.
pub(crate) fn test_model() -> RegisteredModel {
    RegisteredModel::of::<Integrator>()
}

/// The shipped models plus the test model (the ABI's registry in unit tests).
pub(super) fn registry_with_test_model() -> &'static [RegisteredModel] {
    static ALL: OnceLock<Vec<RegisteredModel>> = OnceLock::new();
    ALL.get_or_init(|| {
        let mut all = REGISTRY.to_vec();
        all.push(test_model());
        all
    })
}

/// Messages received by the test logger: (status, category, message).
type Log = Mutex<Vec<(i32, String, String)>>;

extern "C" fn record(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
) {
    // SAFETY: env is the &Log the test passed; the strings are valid for the call.
    unsafe {
        let log = &*(env as *const Log);
        let text = |p: *const c_char| CStr::from_ptr(p).to_string_lossy().into_owned();
        log.lock()
            .unwrap()
            .push((status as i32, text(category), text(message)));
    }
}

/// A test harness: a logger collecting messages and helpers around the raw calls.
struct Harness {
    log: Box<Log>,
    functions: fmi2CallbackFunctions,
}

impl Harness {
    fn new() -> Self {
        let log: Box<Log> = Box::default();
        // SAFETY: a logger that takes no variadic arguments is called correctly through the
        // variadic pointer type on the supported platforms, since the FMU never passes any.
        let logger: fmi2CallbackLogger = unsafe { std::mem::transmute(record as *const ()) };
        let functions = fmi2CallbackFunctions {
            logger,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*log as *const Log as *mut _,
        };
        Harness { log, functions }
    }

    fn instantiate_with(&self, guid: &str, resources: Option<&str>, kind: i32) -> fmi2Component {
        let name = CString::new("test").unwrap();
        let guid = CString::new(guid).unwrap();
        let resources = resources.map(|r| CString::new(r).unwrap());
        unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                kind,
                guid.as_ptr(),
                resources.as_ref().map_or(ptr::null(), |r| r.as_ptr()),
                &self.functions,
                FMI2_FALSE,
                FMI2_FALSE,
            )
        }
    }

    fn instantiate(&self) -> fmi2Component {
        let c = self.instantiate_with(GUID, Some("file:///tmp/resources"), FMI2_CO_SIMULATION);
        assert!(!c.is_null(), "{:?}", self.messages());
        c
    }

    /// An initialized instance with gain 2.
    fn initialized(&self) -> fmi2Component {
        let c = self.instantiate();
        unsafe {
            assert_eq!(set(c, GAIN, 2.0), fmi2Status::fmi2OK);
            assert_eq!(
                fmi2SetupExperiment(c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0),
                fmi2Status::fmi2OK
            );
            assert_eq!(fmi2EnterInitializationMode(c), fmi2Status::fmi2OK);
            assert_eq!(fmi2ExitInitializationMode(c), fmi2Status::fmi2OK);
        }
        c
    }

    fn messages(&self) -> Vec<(i32, String, String)> {
        self.log.lock().unwrap().clone()
    }

    /// The last message, which must explain an fmi2Error and contain `needle`.
    fn assert_last_error(&self, needle: &str) {
        let messages = self.messages();
        let (status, category, message) = messages.last().expect("a message was logged");
        assert_eq!(*status, fmi2Status::fmi2Error as i32, "{message}");
        assert_eq!(category, "logStatusError");
        assert!(
            message.contains(needle),
            "'{message}' does not contain '{needle}'"
        );
    }
}

unsafe fn set(c: fmi2Component, vr: u32, value: f64) -> fmi2Status {
    fmi2SetReal(c, &vr, 1, &value)
}

unsafe fn get(c: fmi2Component, vr: u32) -> f64 {
    let mut value = f64::NAN;
    assert_eq!(fmi2GetReal(c, &vr, 1, &mut value), fmi2Status::fmi2OK);
    value
}

#[test]
fn steps_a_model_through_its_lifecycle() {
    let h = Harness::new();
    let c = h.initialized();
    unsafe {
        assert_eq!(set(c, U, 3.0), fmi2Status::fmi2OK);
        let mut t = 0.0;
        for step in [0.25, 0.5, 0.25] {
            assert_eq!(fmi2DoStep(c, t, step, FMI2_TRUE), fmi2Status::fmi2OK);
            t += step;
        }
        assert_eq!(get(c, Y), 6.0);
        let mut count = 0;
        assert_eq!(fmi2GetInteger(c, &COUNT, 1, &mut count), fmi2Status::fmi2OK);
        assert_eq!(count, 3);
        let mut label = ptr::null();
        assert_eq!(fmi2GetString(c, &LABEL, 1, &mut label), fmi2Status::fmi2OK);
        assert_eq!(CStr::from_ptr(label).to_str().unwrap(), "x");
        assert_eq!(fmi2Terminate(c), fmi2Status::fmi2OK);
        fmi2FreeInstance(c);
    }
    assert!(h.messages().is_empty(), "{:?}", h.messages());
}

#[test]
fn rejects_calls_in_the_wrong_state_and_recovers_by_reset() {
    let h = Harness::new();
    let c = h.instantiate();
    unsafe {
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, FMI2_TRUE), fmi2Status::fmi2Error);
        h.assert_last_error("fmi2DoStep: not allowed in state instantiated");
        // fmi2Error leaves the instance in the error state until reset.
        assert_eq!(fmi2EnterInitializationMode(c), fmi2Status::fmi2Error);
        h.assert_last_error("not allowed in state error");
        assert_eq!(fmi2Reset(c), fmi2Status::fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2Status::fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2Status::fmi2OK);
        // A fixed parameter cannot change after initialization; an output never.
        assert_eq!(set(c, GAIN, 5.0), fmi2Status::fmi2Error);
        h.assert_last_error("'gain' (value reference 0) cannot be set in state stepComplete");
        fmi2Reset(c);
        assert_eq!(set(c, Y, 1.0), fmi2Status::fmi2Error);
        h.assert_last_error("'y' (value reference 3) is output and cannot be set");
        fmi2FreeInstance(c);
    }
}

#[test]
fn rejects_bad_arguments_naming_them() {
    let h = Harness::new();
    unsafe {
        let mut value = 0.0;
        assert_eq!(
            fmi2GetReal(ptr::null_mut(), &Y, 1, &mut value),
            fmi2Status::fmi2Error
        );
        type Call = Box<dyn Fn(fmi2Component) -> fmi2Status>;
        let cases: Vec<(Call, &str)> = vec![
            (
                Box::new(|c| fmi2GetReal(c, ptr::null(), 1, &mut 0.0)),
                "'vr' is a null pointer",
            ),
            (
                Box::new(|c| fmi2GetReal(c, &Y, 1, ptr::null_mut())),
                "'value' is a null pointer",
            ),
            (
                Box::new(|c| fmi2GetReal(c, &99, 1, &mut 0.0)),
                "unknown Real value reference 99",
            ),
            (
                Box::new(|c| set(c, U, f64::NAN)),
                "'u' (value reference 2) cannot be set to the non-finite value NaN",
            ),
            (
                Box::new(|c| set(c, U, f64::INFINITY)),
                "non-finite value inf",
            ),
            (
                Box::new(|c| fmi2SetString(c, &LABEL, 1, &ptr::null())),
                "'value[0]' is a null pointer",
            ),
            (
                Box::new(|c| fmi2DoStep(c, 0.5, 0.1, FMI2_TRUE)),
                "currentCommunicationPoint 0.5 s does not match the instance's time 0 s",
            ),
            (
                Box::new(|c| fmi2DoStep(c, 0.0, -0.1, FMI2_TRUE)),
                "communicationStepSize is -0.1",
            ),
            (
                Box::new(|c| fmi2DoStep(c, 0.0, f64::NAN, FMI2_TRUE)),
                "communicationStepSize is NaN",
            ),
            (
                Box::new(|c| fmi2SetFMUstate(c, ptr::null_mut())),
                "'FMUstate' is a null pointer",
            ),
            (
                Box::new(|c| fmi2GetFMUstate(c, ptr::null_mut())),
                "'FMUstate' is a null pointer",
            ),
            (
                Box::new(|c| {
                    fmi2GetDirectionalDerivative(
                        c,
                        ptr::null(),
                        0,
                        ptr::null(),
                        0,
                        ptr::null(),
                        ptr::null_mut(),
                    )
                }),
                "directional derivatives are not provided",
            ),
            (
                Box::new(|c| fmi2GetStatus(c, FMI2_DO_STEP_STATUS, &mut fmi2Status::fmi2OK)),
                "status kind 0",
            ),
            (
                Box::new(|c| fmi2SetTime(c, 0.0)),
                "Model Exchange is not provided",
            ),
            (
                Box::new(|c| fmi2SetRealInputDerivatives(c, &U, 1, &2, &1.0)),
                "derivative order 2 of 'u' is out of range 1..=1",
            ),
            (
                Box::new(|c| fmi2SetRealInputDerivatives(c, &Y, 1, &1, &1.0)),
                "'y' (value reference 3) is output",
            ),
            (
                Box::new(|c| fmi2SetDebugLogging(c, FMI2_TRUE, 1, &c"logNothing".as_ptr())),
                "unknown log category 'logNothing'",
            ),
        ];
        for (call, needle) in cases {
            // A fresh initialized instance per case: every fmi2Error leaves the error state.
            let c = h.initialized();
            assert_eq!(call(c), fmi2Status::fmi2Error, "{needle}");
            h.assert_last_error(needle);
            fmi2FreeInstance(c);
        }
    }
}

#[test]
fn instantiate_rejects_unknown_guids_types_and_non_file_resources() {
    let h = Harness::new();
    let cases = [
        (
            "{nope}",
            Some("file:///tmp"),
            FMI2_CO_SIMULATION,
            "no model has GUID '{nope}'",
        ),
        (
            GUID,
            Some("http://host/r"),
            FMI2_CO_SIMULATION,
            "'http://host/r' is not a file: URI",
        ),
        (
            GUID,
            Some("file://server/r"),
            FMI2_CO_SIMULATION,
            "remote host 'server'",
        ),
        (
            GUID,
            Some("file:///tmp"),
            FMI2_MODEL_EXCHANGE,
            "fmuType 0 is not supported",
        ),
    ];
    for (guid, resources, kind, needle) in cases {
        assert!(
            h.instantiate_with(guid, resources, kind).is_null(),
            "{needle}"
        );
        h.assert_last_error(needle);
    }
    // A missing resource location is allowed (the model then has no resources folder).
    let c = h.instantiate_with(GUID, None, FMI2_CO_SIMULATION);
    assert!(!c.is_null());
    unsafe { fmi2FreeInstance(c) };
    assert!(unsafe {
        fmi2Instantiate(ptr::null(), 1, ptr::null(), ptr::null(), ptr::null(), 0, 0)
    }
    .is_null());
}

#[test]
fn a_model_warning_is_fmi2warning_with_its_message_once() {
    let h = Harness::new();
    let c = h.instantiate();
    unsafe {
        set(c, GAIN, 2.0 * LARGE_GAIN);
        assert_eq!(
            fmi2SetupExperiment(c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0),
            fmi2Status::fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode(c), fmi2Status::fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2Status::fmi2Warning);
        let (status, category, message) = h.messages().last().cloned().unwrap();
        assert_eq!(
            (status, category.as_str()),
            (fmi2Status::fmi2Warning as i32, "logStatusWarning")
        );
        assert!(
            message.contains("fmi2ExitInitializationMode: gain = 2000 is over 1000"),
            "{message}"
        );
        // A warning does not stop the instance, and it is reported once.
        assert_eq!(fmi2DoStep(c, 0.0, 0.5, FMI2_TRUE), fmi2Status::fmi2OK);
        fmi2FreeInstance(c);
    }
}

#[test]
fn a_panic_in_the_model_becomes_fmi2error() {
    let h = Harness::new();
    let c = h.initialized();
    unsafe {
        assert_eq!(fmi2SetBoolean(c, &PANIC, 1, &FMI2_TRUE), fmi2Status::fmi2OK);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, FMI2_TRUE), fmi2Status::fmi2Error);
        h.assert_last_error("internal error: test panic inside do_step");
        fmi2FreeInstance(c);
    }
}

#[test]
fn discarded_step_reports_last_successful_time_and_state_rollback_recovers() {
    let h = Harness::new();
    let c = h.initialized();
    unsafe {
        set(c, U, 1.0);
        assert_eq!(fmi2DoStep(c, 0.0, 0.5, FMI2_TRUE), fmi2Status::fmi2OK);
        let mut saved: fmi2FMUstate = ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut saved), fmi2Status::fmi2OK);
        assert_eq!(fmi2DoStep(c, 0.5, 2.0, FMI2_TRUE), fmi2Status::fmi2Discard);
        let (status, category, message) = h.messages().last().cloned().unwrap();
        assert_eq!(
            (status, category.as_str()),
            (fmi2Status::fmi2Discard as i32, "logStatusDiscard")
        );
        assert!(message.contains("h = 2 exceeds max_step = 1"), "{message}");
        let mut last = 0.0;
        assert_eq!(
            fmi2GetRealStatus(c, FMI2_LAST_SUCCESSFUL_TIME, &mut last),
            fmi2Status::fmi2OK
        );
        assert_eq!(last, 0.5);
        assert_eq!(fmi2DoStep(c, 0.5, 0.5, FMI2_TRUE), fmi2Status::fmi2Error);
        h.assert_last_error("not allowed in state stepFailed");
        assert_eq!(fmi2SetFMUstate(c, saved), fmi2Status::fmi2OK);
        assert_eq!(fmi2DoStep(c, 0.5, 0.5, FMI2_TRUE), fmi2Status::fmi2OK);
        assert_eq!(get(c, Y), 2.0);
        assert_eq!(fmi2FreeFMUstate(c, &mut saved), fmi2Status::fmi2OK);
        assert!(saved.is_null());
        fmi2FreeInstance(c);
    }
}

#[test]
fn fmu_state_restores_bit_for_bit_and_serializes_into_a_fresh_instance() {
    let h = Harness::new();
    let c = h.initialized();
    unsafe {
        set(c, U, 0.3);
        fmi2DoStep(c, 0.0, 0.1, FMI2_TRUE);
        let mut state: fmi2FMUstate = ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut state), fmi2Status::fmi2OK);
        let run = |c: fmi2Component| {
            let mut t = 0.1;
            let mut ys = Vec::new();
            for k in 0..5 {
                set(c, U, 0.1 * k as f64 + 0.7);
                assert_eq!(fmi2DoStep(c, t, 0.1, FMI2_TRUE), fmi2Status::fmi2OK);
                t += 0.1;
                ys.push(get(c, Y).to_bits());
            }
            ys
        };
        let first = run(c);
        assert_eq!(fmi2SetFMUstate(c, state), fmi2Status::fmi2OK);
        assert_eq!(run(c), first);

        let mut size = 0;
        assert_eq!(
            fmi2SerializedFMUstateSize(c, state, &mut size),
            fmi2Status::fmi2OK
        );
        let mut bytes = vec![0 as fmi2Byte; size];
        assert_eq!(
            fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size),
            fmi2Status::fmi2OK
        );
        assert_eq!(
            fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size - 1),
            fmi2Status::fmi2Error
        );
        h.assert_last_error(&format!("buffer of {} bytes is too small", size - 1));
        // Freeing works in the error state the failed call left behind.
        assert_eq!(fmi2FreeFMUstate(c, &mut state), fmi2Status::fmi2OK);
        fmi2FreeInstance(c);

        let fresh = h.instantiate();
        let mut restored: fmi2FMUstate = ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(fresh, bytes.as_ptr(), size, &mut restored),
            fmi2Status::fmi2OK
        );
        assert_eq!(fmi2SetFMUstate(fresh, restored), fmi2Status::fmi2OK);
        assert_eq!(run(fresh), first);
        assert_eq!(fmi2FreeFMUstate(fresh, &mut restored), fmi2Status::fmi2OK);
        fmi2FreeInstance(fresh);
    }
}

#[test]
fn serialized_states_of_other_formats_or_models_are_rejected() {
    let h = Harness::new();
    let c = h.initialized();
    unsafe {
        let mut state: fmi2FMUstate = ptr::null_mut();
        fmi2GetFMUstate(c, &mut state);
        let mut size = 0;
        fmi2SerializedFMUstateSize(c, state, &mut size);
        let mut good = vec![0 as fmi2Byte; size];
        fmi2SerializeFMUstate(c, state, good.as_mut_ptr(), size);
        fmi2FreeFMUstate(c, &mut state);
        let good: Vec<u8> = good.into_iter().map(|b| b as u8).collect();
        assert_eq!(&good[..8], MAGIC);

        let mut newer = good.clone();
        newer[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
        let mut other_model = good.clone();
        other_model[17] ^= 0x01;
        let mut truncated = good.clone();
        truncated.truncate(good.len() - 3);
        let cases = [
            (
                newer,
                format!(
                    "format version {}; this release reads version {FORMAT_VERSION}",
                    FORMAT_VERSION + 1
                ),
            ),
            (other_model, "belongs to the model with GUID".to_string()),
            (truncated, "damaged".to_string()),
            (b"not a state at all".to_vec(), "magic bytes".to_string()),
            (vec![1, 2, 3], "3 bytes, too short".to_string()),
        ];
        for (bytes, needle) in cases {
            let c = h.initialized();
            let mut out: fmi2FMUstate = ptr::null_mut();
            let status = fmi2DeSerializeFMUstate(
                c,
                bytes.as_ptr() as *const fmi2Byte,
                bytes.len(),
                &mut out,
            );
            assert_eq!(status, fmi2Status::fmi2Error, "{needle}");
            assert!(out.is_null());
            h.assert_last_error(&needle);
            fmi2FreeInstance(c);
        }
        // Any one damaged byte, anywhere, is refused (CRC-32 finds every burst of 32 bits).
        let target = h.initialized();
        for i in 0..good.len() {
            for flip in [0x01u8, 0x80, 0xff] {
                let mut bad = good.clone();
                bad[i] ^= flip;
                let mut out: fmi2FMUstate = ptr::null_mut();
                let status = fmi2DeSerializeFMUstate(
                    target,
                    bad.as_ptr() as *const fmi2Byte,
                    bad.len(),
                    &mut out,
                );
                assert_eq!(status, fmi2Status::fmi2Error, "byte {i} ^ {flip:#x}");
                assert!(out.is_null());
            }
        }
        fmi2FreeInstance(target);
        fmi2FreeInstance(c);
    }
}

/// Handles are looked up, never dereferenced: a freed, bogus or mistyped handle is an error.
#[test]
fn freed_bogus_and_mistyped_handles_are_errors() {
    let h = Harness::new();
    let c = h.initialized();
    let bogus: fmi2Component = ptr::without_provenance_mut(0xdead_bee0);
    unsafe {
        let mut state: fmi2FMUstate = ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut state), fmi2Status::fmi2OK);
        let freed = state;
        assert_eq!(fmi2FreeFMUstate(c, &mut state), fmi2Status::fmi2OK);
        for s in [freed, bogus, c] {
            assert_eq!(fmi2SetFMUstate(c, s), fmi2Status::fmi2Error);
            h.assert_last_error("does not point to a live FMU state");
        }
        let mut again = freed;
        assert_eq!(fmi2FreeFMUstate(c, &mut again), fmi2Status::fmi2Error);
        let mut state: fmi2FMUstate = ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut state), fmi2Status::fmi2OK);
        fmi2FreeInstance(c);
        // The instance's states went with it.
        for dead in [c, bogus, state] {
            assert_eq!(fmi2DoStep(dead, 0.0, 0.1, FMI2_TRUE), fmi2Status::fmi2Error);
            assert_eq!(fmi2SetFMUstate(dead, state), fmi2Status::fmi2Error);
            fmi2FreeInstance(dead);
        }
    }
}

#[test]
fn input_derivatives_extrapolate_the_input_over_the_step() {
    let h = Harness::new();
    let c = h.initialized();
    unsafe {
        set(c, U, 0.0);
        assert_eq!(
            fmi2SetRealInputDerivatives(c, &U, 1, &1, &1.0),
            fmi2Status::fmi2OK
        );
        assert_eq!(fmi2DoStep(c, 0.0, 1.0, FMI2_TRUE), fmi2Status::fmi2OK);
        // y = gain * integral of t dt over [0, 1] = 2 * 1/2.
        assert_eq!(get(c, Y), 1.0);
        fmi2FreeInstance(c);
    }
}

#[test]
fn debug_logging_sends_call_traces_only_when_enabled() {
    let h = Harness::new();
    let c = h.initialized();
    unsafe {
        get(c, Y);
        assert!(h.messages().is_empty());
        let categories = [c"logCalls".as_ptr()];
        assert_eq!(
            fmi2SetDebugLogging(c, FMI2_TRUE, 1, categories.as_ptr()),
            fmi2Status::fmi2OK
        );
        get(c, Y);
        let (status, category, message) = h.messages().last().cloned().unwrap();
        assert_eq!(
            (status, category.as_str(), message.as_str()),
            (0, "logCalls", "fmi2GetReal")
        );
        fmi2SetDebugLogging(c, FMI2_FALSE, 0, ptr::null());
        let before = h.messages().len();
        get(c, Y);
        assert_eq!(h.messages().len(), before);
        fmi2FreeInstance(c);
    }
}

#[test]
fn instances_run_independently_on_several_threads() {
    let h = Harness::new();
    let handles: Vec<_> = (0..4)
        .map(|k| {
            let c = h.initialized() as usize;
            std::thread::spawn(move || unsafe {
                let c = c as fmi2Component;
                set(c, U, k as f64);
                let mut t = 0.0;
                for _ in 0..1000 {
                    assert_eq!(fmi2DoStep(c, t, 0.001, FMI2_TRUE), fmi2Status::fmi2OK);
                    t += 0.001;
                }
                let y = get(c, Y);
                fmi2FreeInstance(c);
                y
            })
        })
        .collect();
    for (k, handle) in handles.into_iter().enumerate() {
        let y = handle.join().unwrap();
        assert!((y - 2.0 * k as f64).abs() < 1e-9, "instance {k}: y = {y}");
    }
}

#[test]
fn version_and_platform_are_fmi2_defaults() {
    unsafe {
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_str().unwrap(), "2.0");
        assert_eq!(
            CStr::from_ptr(fmi2GetTypesPlatform()).to_str().unwrap(),
            "default"
        );
    }
}

#[test]
fn model_description_lists_every_variable_and_the_outputs() {
    let xml = model_description(&Integrator::info()).unwrap();
    assert!(xml.contains(r#"guid="{00000000-test-4000-8000-integrator00}""#));
    assert!(xml.contains(r#"<Unit name="m">"#) && xml.contains(r#"<BaseUnit m="1"/>"#));
    assert!(xml.contains(r#"<Category name="logCalls""#));
    assert!(xml.contains(r#"<DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>"#));
    assert!(xml.contains(r#"<Real unit="m"/>"#));
    assert!(xml.contains(r#"<String start="x"/>"#));
    // y and count are the 4th and 7th variables.
    assert!(
        xml.contains(
            "<Outputs>\n      <Unknown index=\"4\"/>\n      <Unknown index=\"7\"/>\n    </Outputs>"
        ),
        "{xml}"
    );
}

#[test]
fn inconsistent_variable_tables_are_rejected_naming_the_variable() {
    let mut info = Integrator::info();
    info.variables[1].value_reference = GAIN;
    assert!(check_model_info(&info)
        .unwrap_err()
        .contains("'max_step': value reference 0 is used twice"));
    let mut info = Integrator::info();
    info.variables[3].kind = VariableType::Real {
        start: None,
        unit: Some("furlong"),
    };
    assert!(check_model_info(&info)
        .unwrap_err()
        .contains("'y': unit 'furlong'"));
    let mut info = Integrator::info();
    info.variables[2].kind = VariableType::Real {
        start: None,
        unit: None,
    };
    assert!(check_model_info(&info)
        .unwrap_err()
        .contains("'u': a parameter or input needs a start value"));
    let mut info = Integrator::info();
    info.variables[0].description.clear();
    assert!(check_model_info(&info)
        .unwrap_err()
        .contains("'gain': has no description"));
}
