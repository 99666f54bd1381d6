//! The exported C functions of FMI 2.0 (fmi2Functions.h), one binary for every shipped model.
//!
//! Each function checks its pointers, checks the state machine, catches any panic and turns the
//! outcome into an fmi2Status with a logged reason. The logic is in [`Instance`]. The Model
//! Exchange functions are exported too (some importers resolve every symbol) and return fmi2Error:
//! these FMUs are Co-Simulation only.

#![allow(non_snake_case)]
#![allow(clippy::missing_safety_doc)]

use super::ffi::*;
use super::fmu_state::Snapshot;
use super::handles::{lock, try_lock, Registry};
use super::instance::{CallResult, Failure, Instance};
use super::logger::{Logger, LOG_CALLS};
use super::phase::{
    Phases, ANY, BEFORE_INITIALIZATION, GETTABLE, INITIALIZING, SETTABLE, STATUS_QUERY, STEPPABLE,
    TERMINABLE,
};
use std::any::Any;
use std::ffi::CStr;
use std::os::raw::{c_char, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;
use std::sync::{Arc, Mutex};

/// The live instances, behind their `fmi2Component` handles.
static INSTANCES: Registry<Instance> = Registry::new();
/// The live FMU states, each owned by the instance that made it and freed with it.
static STATES: Registry<Snapshot> = Registry::new();

#[cfg(not(test))]
fn registry() -> &'static [crate::models::RegisteredModel] {
    crate::models::REGISTRY
}

// Unit tests drive the C functions on a small test model as well as the shipped ones.
#[cfg(test)]
fn registry() -> &'static [crate::models::RegisteredModel] {
    super::tests::registry_with_test_model()
}

/// The text of a caught panic.
fn panic_text(payload: &(dyn Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Report a failure that happens where no logger is reachable (a null or foreign component).
fn report_without_logger(function: &str, message: &str) {
    eprintln!("uvlm-fmu: {function}: {message}");
}

/// Run `body` on the instance `c` if the call is allowed in its state, catching panics, logging
/// failures and the model's warnings (fmi2Warning), and entering the error state on fmi2Error.
unsafe fn guarded(
    c: fmi2Component,
    function: &'static str,
    allowed: Phases,
    body: impl FnOnce(&mut Instance) -> CallResult,
) -> fmi2Status {
    if c.is_null() {
        report_without_logger(function, "the fmi2Component is a null pointer");
        return fmi2Status::fmi2Error;
    }
    let Some(entry) = INSTANCES.get(c) else {
        report_without_logger(function, "the fmi2Component is not a live instance");
        return fmi2Status::fmi2Error;
    };
    let Some(mut guard) = try_lock(&entry) else {
        report_without_logger(
            function,
            "the instance is inside another call (calls on one instance must not overlap)",
        );
        return fmi2Status::fmi2Error;
    };
    let instance = &mut *guard;
    instance.logger.debug(LOG_CALLS, function);
    let phase = instance.phase();
    let outcome = if allowed.contains(phase) {
        catch_unwind(AssertUnwindSafe(|| body(&mut *instance))).unwrap_or_else(|panic| {
            Err(Failure::Error(format!(
                "internal error: {}",
                panic_text(panic.as_ref())
            )))
        })
    } else {
        Err(Failure::Error(format!(
            "not allowed in state {}; allowed in: {}",
            phase.name(),
            allowed.names()
        )))
    };
    // Warnings are logged whatever the outcome, so that none is left to a later call.
    let warnings = instance.take_warnings();
    for warning in &warnings {
        instance
            .logger
            .status(fmi2Status::fmi2Warning, &format!("{function}: {warning}"));
    }
    match outcome {
        Ok(()) if warnings.is_empty() => fmi2Status::fmi2OK,
        Ok(()) => fmi2Status::fmi2Warning,
        Err(Failure::Discard(m)) => {
            instance
                .logger
                .status(fmi2Status::fmi2Discard, &format!("{function}: {m}"));
            fmi2Status::fmi2Discard
        }
        Err(Failure::Error(m)) => {
            instance.enter_error_state();
            instance
                .logger
                .status(fmi2Status::fmi2Error, &format!("{function}: {m}"));
            fmi2Status::fmi2Error
        }
    }
}

/// `n` elements at `ptr`, or an error naming the argument when it is null with `n > 0`.
unsafe fn slice<'a, T>(ptr: *const T, n: usize, name: &str) -> Result<&'a [T], Failure> {
    if n == 0 {
        Ok(&[])
    } else if ptr.is_null() {
        Err(Failure::Error(format!(
            "argument '{name}' is a null pointer but {n} elements were passed"
        )))
    } else {
        Ok(std::slice::from_raw_parts(ptr, n))
    }
}

/// Mutable counterpart of [`slice`].
unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize, name: &str) -> Result<&'a mut [T], Failure> {
    if n == 0 {
        Ok(&mut [])
    } else if ptr.is_null() {
        Err(Failure::Error(format!(
            "argument '{name}' is a null pointer but {n} elements were passed"
        )))
    } else {
        Ok(std::slice::from_raw_parts_mut(ptr, n))
    }
}

/// A C string argument as UTF-8, or an error naming the argument.
unsafe fn text<'a>(ptr: *const c_char, name: &str) -> Result<&'a str, String> {
    if ptr.is_null() {
        return Err(format!("argument '{name}' is a null pointer"));
    }
    CStr::from_ptr(ptr)
        .to_str()
        .map_err(|_| format!("argument '{name}' is not valid UTF-8"))
}

/// The output pointer `ptr`, or an error naming the argument when it is null.
unsafe fn out<'a, T>(ptr: *mut T, name: &str) -> Result<&'a mut T, Failure> {
    ptr.as_mut()
        .ok_or_else(|| Failure::Error(format!("argument '{name}' is a null pointer")))
}

/// The live snapshot behind an `fmi2FMUstate`, or an error when it is null or not live.
fn snapshot(state: fmi2FMUstate) -> Result<Arc<Mutex<Snapshot>>, Failure> {
    if state.is_null() {
        return Err(Failure::Error(
            "argument 'FMUstate' is a null pointer".into(),
        ));
    }
    STATES.get(state).ok_or_else(|| {
        Failure::Error(
            "FMU state pointer does not point to a live FMU state (freed, or not made by fmi2GetFMUstate or fmi2DeSerializeFMUstate of a live instance)"
                .into(),
        )
    })
}

// ----- inquiry -----

/// `fmi2GetTypesPlatform`: "default".
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`: "2.0".
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2SetDebugLogging`: switch debug logging and choose categories (all when none given).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    guarded(c, "fmi2SetDebugLogging", ANY, |inst| {
        let names = slice(categories, nCategories, "categories")?
            .iter()
            .enumerate()
            .map(|(i, &p)| text(p, &format!("categories[{i}]")).map(str::to_owned))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(inst
            .logger
            .set_debug_logging(loggingOn != FMI2_FALSE, &names)?)
    })
}

// ----- creation and destruction -----

/// `fmi2Instantiate`: a Co-Simulation instance of the model with `fmuGUID`, or null (with the
/// reason logged) when the GUID is unknown, the type is Model Exchange, or the resource location
/// is not a `file:` URI.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: std::os::raw::c_int,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let Some(functions) = functions.as_ref() else {
        report_without_logger("fmi2Instantiate", "argument 'functions' is a null pointer");
        return ptr::null_mut();
    };
    let functions = *functions;
    let outcome = catch_unwind(|| {
        let name = text(instanceName, "instanceName").unwrap_or("(unnamed)");
        let logger = Logger::new(
            functions.logger,
            functions.component_environment,
            name,
            loggingOn != FMI2_FALSE,
        );
        let created = (|| {
            if fmuType != FMI2_CO_SIMULATION {
                return Err(format!(
                    "fmuType {fmuType} is not supported: this FMU provides Co-Simulation ({FMI2_CO_SIMULATION}) only"
                ));
            }
            let guid = text(fmuGUID, "fmuGUID")?;
            let resources = if fmuResourceLocation.is_null() {
                None
            } else {
                Some(text(fmuResourceLocation, "fmuResourceLocation")?)
            };
            Instance::new(registry(), guid, resources, logger.clone())
        })();
        match created {
            Ok(instance) => {
                instance.logger.debug(LOG_CALLS, "fmi2Instantiate");
                INSTANCES.insert(instance, ptr::null())
            }
            Err(m) => {
                logger.status(fmi2Status::fmi2Error, &format!("fmi2Instantiate: {m}"));
                ptr::null_mut()
            }
        }
    });
    outcome.unwrap_or_else(|panic| {
        report_without_logger(
            "fmi2Instantiate",
            &format!("internal error: {}", panic_text(panic.as_ref())),
        );
        ptr::null_mut()
    })
}

/// `fmi2FreeInstance`: release the instance and its FMU states (null is ignored). A call still
/// running on the instance in another thread finishes first; then the memory is released.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    if let Some(entry) = INSTANCES.get(c) {
        if let Some(instance) = try_lock(&entry) {
            instance.logger.debug(LOG_CALLS, "fmi2FreeInstance");
        }
    }
    let released = catch_unwind(|| {
        let live = INSTANCES.remove(c);
        STATES.remove_owned_by(c);
        live
    });
    match released {
        Ok(true) => {}
        Ok(false) => report_without_logger(
            "fmi2FreeInstance",
            "the fmi2Component is not a live instance",
        ),
        Err(_) => report_without_logger(
            "fmi2FreeInstance",
            "internal error while releasing the instance",
        ),
    }
}

// ----- initialization, termination, reset -----

/// `fmi2SetupExperiment`: start and stop time (the tolerance is not used).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    guarded(c, "fmi2SetupExperiment", BEFORE_INITIALIZATION, |inst| {
        inst.setup_experiment(
            startTime,
            (stopTimeDefined != FMI2_FALSE).then_some(stopTime),
        )
    })
}

/// `fmi2EnterInitializationMode`.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    guarded(
        c,
        "fmi2EnterInitializationMode",
        BEFORE_INITIALIZATION,
        |inst| inst.enter_initialization_mode(),
    )
}

/// `fmi2ExitInitializationMode`: the model validates its parameters and initializes.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2ExitInitializationMode", INITIALIZING, |inst| {
        inst.exit_initialization_mode()
    })
}

/// `fmi2Terminate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2Terminate", TERMINABLE, |inst| inst.terminate())
}

/// `fmi2Reset`: back to the instantiated state with start values.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2Reset", ANY, |inst| inst.reset())
}

// ----- getting and setting variables -----

/// `fmi2GetReal`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    guarded(c, "fmi2GetReal", GETTABLE, |inst| {
        inst.get_reals(slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?)
    })
}

/// `fmi2GetInteger`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    guarded(c, "fmi2GetInteger", GETTABLE, |inst| {
        inst.get_integers(slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?)
    })
}

/// `fmi2GetBoolean`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    guarded(c, "fmi2GetBoolean", GETTABLE, |inst| {
        let out = slice_mut(value, nvr, "value")?;
        let mut values = vec![false; nvr];
        inst.get_booleans(slice(vr, nvr, "vr")?, &mut values)?;
        for (o, v) in out.iter_mut().zip(values) {
            *o = if v { FMI2_TRUE } else { FMI2_FALSE };
        }
        Ok(())
    })
}

/// `fmi2GetString`: the strings stay valid until the next `fmi2GetString` on this instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    guarded(c, "fmi2GetString", GETTABLE, |inst| {
        let out = slice_mut(value, nvr, "value")?;
        let strings = inst.get_strings(slice(vr, nvr, "vr")?)?;
        for (o, s) in out.iter_mut().zip(strings) {
            *o = s.as_ptr();
        }
        Ok(())
    })
}

/// `fmi2SetReal`: parameters before initialization ends, inputs until termination; non-finite
/// values are rejected.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    guarded(c, "fmi2SetReal", SETTABLE, |inst| {
        inst.set_reals(slice(vr, nvr, "vr")?, slice(value, nvr, "value")?)
    })
}

/// `fmi2SetInteger`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    guarded(c, "fmi2SetInteger", SETTABLE, |inst| {
        inst.set_integers(slice(vr, nvr, "vr")?, slice(value, nvr, "value")?)
    })
}

/// `fmi2SetBoolean`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    guarded(c, "fmi2SetBoolean", SETTABLE, |inst| {
        let values: Vec<bool> = slice(value, nvr, "value")?
            .iter()
            .map(|&b| b != FMI2_FALSE)
            .collect();
        inst.set_booleans(slice(vr, nvr, "vr")?, &values)
    })
}

/// `fmi2SetString` (UTF-8).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    guarded(c, "fmi2SetString", SETTABLE, |inst| {
        let values = slice(value, nvr, "value")?
            .iter()
            .enumerate()
            .map(|(i, &p)| text(p, &format!("value[{i}]")).map(str::to_owned))
            .collect::<Result<Vec<_>, _>>()?;
        inst.set_strings(slice(vr, nvr, "vr")?, &values)
    })
}

// ----- FMU state -----

/// `fmi2GetFMUstate`: a complete copy of the instance; overwrites `*FMUstate` if not null.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    guarded(c, "fmi2GetFMUstate", ANY, |inst| {
        let slot = out(FMUstate, "FMUstate")?;
        if slot.is_null() {
            if let Some(new) = inst.save_state(None)? {
                *slot = STATES.insert(new, c);
            }
        } else {
            inst.save_state(Some(&mut lock(&*snapshot(*slot)?)))?;
        }
        Ok(())
    })
}

/// `fmi2SetFMUstate`: restore a copy made by `fmi2GetFMUstate` or `fmi2DeSerializeFMUstate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    guarded(c, "fmi2SetFMUstate", ANY, |inst| {
        inst.restore_state(&lock(&*snapshot(FMUstate)?))
    })
}

/// `fmi2FreeFMUstate`: release a copy and set `*FMUstate` to null (a null copy is ignored).
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    guarded(c, "fmi2FreeFMUstate", ANY, |inst| {
        let slot = out(FMUstate, "FMUstate")?;
        if slot.is_null() {
            return Ok(());
        }
        inst.check_snapshot(&lock(&*snapshot(*slot)?))?;
        STATES.remove(*slot);
        *slot = ptr::null_mut();
        Ok(())
    })
}

/// `fmi2SerializedFMUstateSize`: bytes needed by `fmi2SerializeFMUstate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    guarded(c, "fmi2SerializedFMUstateSize", ANY, |inst| {
        let size = out(size, "size")?;
        *size = inst.serialized(&mut lock(&*snapshot(FMUstate)?))?.len();
        Ok(())
    })
}

/// `fmi2SerializeFMUstate`: the versioned bytes of a copy (see `fmu_state`).
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    guarded(c, "fmi2SerializeFMUstate", ANY, |inst| {
        let state = snapshot(FMUstate)?;
        let mut state = lock(&state);
        let bytes = inst.serialized(&mut state)?;
        if size < bytes.len() {
            return Err(Failure::Error(format!(
                "buffer of {size} bytes is too small for the {} bytes of the FMU state",
                bytes.len()
            )));
        }
        let target = slice_mut(serializedState as *mut u8, bytes.len(), "serializedState")?;
        target.copy_from_slice(bytes);
        Ok(())
    })
}

/// `fmi2DeSerializeFMUstate`: a copy from serialized bytes; another model's or a newer format's
/// bytes are rejected.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    guarded(c, "fmi2DeSerializeFMUstate", ANY, |inst| {
        let slot = out(FMUstate, "FMUstate")?;
        let bytes = slice(serializedState as *const u8, size, "serializedState")?;
        let new = inst.deserialize_state(bytes)?;
        if slot.is_null() {
            *slot = STATES.insert(new, c);
        } else {
            let existing = snapshot(*slot)?;
            let mut existing = lock(&existing);
            inst.check_snapshot(&existing)?;
            *existing = new;
        }
        Ok(())
    })
}

/// `fmi2GetDirectionalDerivative`: not provided (providesDirectionalDerivative is false).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    guarded(c, "fmi2GetDirectionalDerivative", ANY, |_| {
        Err(Failure::Error(
            "directional derivatives are not provided (providesDirectionalDerivative=\"false\")"
                .into(),
        ))
    })
}

// ----- Co-Simulation -----

/// `fmi2SetRealInputDerivatives`: input derivatives for extrapolation over the next step.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    guarded(c, "fmi2SetRealInputDerivatives", SETTABLE, |inst| {
        inst.set_real_input_derivatives(
            slice(vr, nvr, "vr")?,
            slice(order, nvr, "order")?,
            slice(value, nvr, "value")?,
        )
    })
}

/// `fmi2GetRealOutputDerivatives`: not provided (maxOutputDerivativeOrder is 0).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    guarded(c, "fmi2GetRealOutputDerivatives", GETTABLE, |_| {
        Err(Failure::Error(
            "output derivatives are not provided (maxOutputDerivativeOrder=\"0\")".into(),
        ))
    })
}

/// `fmi2DoStep`: advance from `currentCommunicationPoint` by `communicationStepSize` (s).
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    guarded(c, "fmi2DoStep", STEPPABLE, |inst| {
        inst.do_step(currentCommunicationPoint, communicationStepSize)
    })
}

/// `fmi2CancelStep`: there is never an asynchronous step to cancel.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2CancelStep", ANY, |_| {
        Err(Failure::Error(
            "no asynchronous step is running (canRunAsynchronuously=\"false\")".into(),
        ))
    })
}

fn unsupported_status(kind: std::os::raw::c_int, function: &str) -> Failure {
    Failure::Error(format!(
        "status kind {kind} is not available from {function}: steps are synchronous, so there is no pending or asynchronous status"
    ))
}

/// `fmi2GetStatus`: no status kind applies (steps are synchronous).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: std::os::raw::c_int,
    _value: *mut fmi2Status,
) -> fmi2Status {
    guarded(c, "fmi2GetStatus", STATUS_QUERY, |_| {
        Err(unsupported_status(s, "fmi2GetStatus"))
    })
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` (s).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: std::os::raw::c_int,
    value: *mut fmi2Real,
) -> fmi2Status {
    guarded(c, "fmi2GetRealStatus", STATUS_QUERY, |inst| {
        if s != FMI2_LAST_SUCCESSFUL_TIME {
            return Err(unsupported_status(s, "fmi2GetRealStatus"));
        }
        *out(value, "value")? = inst.last_successful_time();
        Ok(())
    })
}

/// `fmi2GetIntegerStatus`: no integer status exists in FMI 2.0.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: std::os::raw::c_int,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    guarded(c, "fmi2GetIntegerStatus", STATUS_QUERY, |_| {
        Err(unsupported_status(s, "fmi2GetIntegerStatus"))
    })
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` (always false: the models never ask to stop).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: std::os::raw::c_int,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    guarded(c, "fmi2GetBooleanStatus", STATUS_QUERY, |_| {
        if s != FMI2_TERMINATED {
            return Err(unsupported_status(s, "fmi2GetBooleanStatus"));
        }
        *out(value, "value")? = FMI2_FALSE;
        Ok(())
    })
}

/// `fmi2GetStringStatus`: no pending step to describe.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: std::os::raw::c_int,
    _value: *mut fmi2String,
) -> fmi2Status {
    guarded(c, "fmi2GetStringStatus", STATUS_QUERY, |_| {
        Err(unsupported_status(s, "fmi2GetStringStatus"))
    })
}

// ----- Model Exchange (not provided) -----

/// Export Model Exchange functions that log and return fmi2Error.
macro_rules! model_exchange_not_provided {
    ($($name:ident($($arg:ident: $ty:ty),*);)*) => {$(
        #[doc = concat!("`", stringify!($name), "`: Model Exchange is not provided (fmi2Error).")]
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: fmi2Component, $($arg: $ty),*) -> fmi2Status {
            guarded(c, stringify!($name), ANY, |_| {
                Err(Failure::Error(
                    "Model Exchange is not provided: these FMUs are Co-Simulation only".into(),
                ))
            })
        }
    )*};
}

model_exchange_not_provided! {
    fmi2EnterEventMode();
    fmi2NewDiscreteStates(_event_info: *mut c_void);
    fmi2EnterContinuousTimeMode();
    fmi2CompletedIntegratorStep(
        _no_set_prior: fmi2Boolean,
        _enter_event_mode: *mut fmi2Boolean,
        _terminate_simulation: *mut fmi2Boolean
    );
    fmi2SetTime(_time: fmi2Real);
    fmi2SetContinuousStates(_x: *const fmi2Real, _nx: usize);
    fmi2GetDerivatives(_derivatives: *mut fmi2Real, _nx: usize);
    fmi2GetEventIndicators(_indicators: *mut fmi2Real, _ni: usize);
    fmi2GetContinuousStates(_x: *mut fmi2Real, _nx: usize);
    fmi2GetNominalsOfContinuousStates(_x_nominal: *mut fmi2Real, _nx: usize);
}
