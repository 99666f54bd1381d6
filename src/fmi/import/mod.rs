//! The FMI 2.0 Co-Simulation importer: loading anyone's FMU.
//!
//! [`Fmu::open`] unpacks an `.fmu` (a zip) into a temporary directory, parses its
//! `modelDescription.xml` ([`description`]) and loads its Linux binary ([`library`]).
//! [`Fmu::instantiate`] creates an [`FmuInstance`], a safe wrapper over the fmi2 calls of one
//! instance. Warnings the FMU logs go to stderr (every message with
//! [`FmuInstance::set_verbose`]); the last discard or error message is kept and included in the
//! error returned by the call that failed, so that a failure reads as one line with the FMU's
//! reason.
//!
//! The variadic `fmi2CallbackLogger` is a C shim (`logger.c`, built by `build.rs`) that formats
//! the message with `vsnprintf` and calls [`uvlm_fmu_import_log_sink`].

pub mod description;
pub mod library;
pub mod unpack;

pub use description::{CoSimCapabilities, ModelDescription, ScalarVariable, VariableKind};
pub use library::LoadError;
use library::{CallbackFunctions, Component, Fmi2Status, FmuState, Library};

use crate::fmi::model::ValueReference;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// The platform folder of the binaries this build loads.
pub const PLATFORM: &str = "linux64";

/// Why an FMU could not be opened or an fmi2 call failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImportError {
    /// The .fmu file cannot be read.
    #[error("cannot read FMU {}: {reason}", path.display())]
    Io {
        /// The .fmu.
        path: PathBuf,
        /// The operating system's reason.
        reason: String,
    },
    /// The .fmu is not a readable zip archive.
    #[error("FMU {} is not a valid zip archive: {reason}", path.display())]
    Archive {
        /// The .fmu.
        path: PathBuf,
        /// The zip reader's reason.
        reason: String,
    },
    /// A required file is missing from the archive.
    #[error("FMU {} has no {entry}", path.display())]
    MissingEntry {
        /// The .fmu.
        path: PathBuf,
        /// The entry, e.g. `modelDescription.xml` or `binaries/linux64/X.so`.
        entry: String,
    },
    /// modelDescription.xml is malformed.
    #[error(transparent)]
    Description(#[from] description::DescriptionError),
    /// The binary cannot be loaded or lacks a function.
    #[error(transparent)]
    Load(#[from] LoadError),
    /// An fmi2 function returned fmi2Discard, fmi2Error, fmi2Fatal or fmi2Pending.
    #[error("{}", describe_call(instance, function, *status, message.as_deref()))]
    Call {
        /// Instance name.
        instance: String,
        /// The fmi2 function.
        function: &'static str,
        /// The status returned.
        status: Fmi2Status,
        /// The last error message the FMU logged, if any.
        message: Option<String>,
    },
    /// An argument cannot be passed to C (a string with a NUL byte).
    #[error("{instance}: {reason}")]
    Argument {
        /// Instance name.
        instance: String,
        /// What is wrong.
        reason: String,
    },
}

impl ImportError {
    /// Whether this is an fmi2Discard (the call may succeed with a smaller step).
    pub fn is_discard(&self) -> bool {
        matches!(self, ImportError::Call { status, .. } if *status == library::FMI2_DISCARD)
    }
}

/// "instance: function returned status: message", the message without the instance and
/// function names an FMU may already have put in front of it (so each is said once).
fn describe_call(
    instance: &str,
    function: &str,
    status: Fmi2Status,
    message: Option<&str>,
) -> String {
    let mut text = format!("{instance}: {function} returned {}", status_name(status));
    if let Some(mut m) = message.map(str::trim) {
        while let Some(rest) = [instance, function]
            .iter()
            .find_map(|p| m.strip_prefix(p).and_then(|r| r.strip_prefix(": ")))
        {
            m = rest.trim_start();
        }
        if !m.is_empty() {
            text.push_str(": ");
            text.push_str(m);
        }
    }
    text
}

/// The FMI name of a status code.
pub fn status_name(status: Fmi2Status) -> &'static str {
    match status {
        library::FMI2_OK => "fmi2OK",
        library::FMI2_WARNING => "fmi2Warning",
        library::FMI2_DISCARD => "fmi2Discard",
        library::FMI2_ERROR => "fmi2Error",
        library::FMI2_FATAL => "fmi2Fatal",
        library::FMI2_PENDING => "fmi2Pending",
        _ => "an unknown fmi2Status",
    }
}

/// An unpacked FMU with its parsed description and loaded binary.
pub struct Fmu {
    path: PathBuf,
    unpacked: tempfile::TempDir,
    /// The parsed modelDescription.xml.
    pub description: ModelDescription,
    library: Arc<Library>,
}

impl Fmu {
    /// Unpack the .fmu at `path`, parse its description and load its binary.
    pub fn open(path: &Path) -> Result<Self, ImportError> {
        let io = |e: std::io::Error| ImportError::Io {
            path: path.to_path_buf(),
            reason: e.to_string(),
        };
        let file = std::fs::File::open(path).map_err(io)?;
        let mut archive = zip::ZipArchive::new(file).map_err(|e| ImportError::Archive {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        let archive_error = |reason: String| ImportError::Archive {
            path: path.to_path_buf(),
            reason,
        };
        let limit = unpack::max_extracted_bytes().map_err(archive_error)?;
        let unpacked = unpack::new_folder().map_err(io)?;
        unpack::extract(&mut archive, unpacked.path(), limit).map_err(archive_error)?;
        let md_path = unpacked.path().join("modelDescription.xml");
        let text = std::fs::read_to_string(&md_path).map_err(|_| ImportError::MissingEntry {
            path: path.to_path_buf(),
            entry: "modelDescription.xml".into(),
        })?;
        let description =
            ModelDescription::parse(&text, &format!("{}!/modelDescription.xml", path.display()))?;
        let entry = format!(
            "binaries/{PLATFORM}/{}.so",
            description.co_simulation.model_identifier
        );
        let binary = unpacked.path().join(&entry);
        // A regular file, not a link (extraction writes none; this also guards the folder).
        if !std::fs::symlink_metadata(&binary).is_ok_and(|m| m.is_file()) {
            return Err(ImportError::MissingEntry {
                path: path.to_path_buf(),
                entry,
            });
        }
        let library = Arc::new(Library::load(&binary)?);
        Ok(Fmu {
            path: path.to_path_buf(),
            unpacked,
            description,
            library,
        })
    }

    /// The .fmu file this was opened from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The unpacked `resources/` folder.
    pub fn resources_dir(&self) -> PathBuf {
        self.unpacked.path().join("resources")
    }

    /// Create an instance (`fmi2Instantiate`, Co-Simulation, not visible, logging on).
    pub fn instantiate(&self, instance_name: &str) -> Result<FmuInstance, ImportError> {
        let argument = |reason: &str| ImportError::Argument {
            instance: instance_name.to_string(),
            reason: reason.to_string(),
        };
        let c_name = CString::new(instance_name)
            .map_err(|_| argument("instance name contains a NUL byte"))?;
        let c_guid = CString::new(self.description.guid.as_str())
            .map_err(|_| argument("GUID contains a NUL byte"))?;
        let c_resources = CString::new(file_uri(&self.resources_dir()))
            .map_err(|_| argument("resource path contains a NUL byte"))?;
        let environment = Box::new(LogEnvironment {
            verbose: AtomicBool::new(false),
            last_error: Mutex::new(None),
        });
        let callbacks = Box::new(CallbackFunctions {
            logger: uvlm_fmu_import_logger,
            allocate_memory: libc::calloc,
            free_memory: libc::free,
            step_finished: None,
            component_environment: (&*environment as *const LogEnvironment).cast_mut().cast(),
        });
        const FMI2_CO_SIMULATION: c_int = 1;
        // SAFETY: all pointers are valid C strings / a callbacks struct that outlives the
        // instance (both boxes move into the FmuInstance, which frees the instance first).
        let component = unsafe {
            (self.library.functions.instantiate)(
                c_name.as_ptr(),
                FMI2_CO_SIMULATION,
                c_guid.as_ptr(),
                c_resources.as_ptr(),
                &*callbacks,
                0,
                1,
            )
        };
        if component.is_null() {
            return Err(ImportError::Call {
                instance: instance_name.to_string(),
                function: "fmi2Instantiate",
                status: library::FMI2_ERROR,
                message: environment.take_last_error(),
            });
        }
        Ok(FmuInstance {
            library: Arc::clone(&self.library),
            component,
            name: instance_name.to_string(),
            saved_state: std::ptr::null_mut(),
            initialized: false,
            _callbacks: callbacks,
            environment,
        })
    }
}

/// Read only the modelDescription.xml of the .fmu at `path` (no unpacking, no binary).
pub fn read_description(path: &Path) -> Result<ModelDescription, ImportError> {
    let file = std::fs::File::open(path).map_err(|e| ImportError::Io {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    let archive_error = |e: zip::result::ZipError| ImportError::Archive {
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    let mut archive = zip::ZipArchive::new(file).map_err(archive_error)?;
    let mut entry =
        archive
            .by_name("modelDescription.xml")
            .map_err(|_| ImportError::MissingEntry {
                path: path.to_path_buf(),
                entry: "modelDescription.xml".into(),
            })?;
    let mut text = String::new();
    std::io::Read::read_to_string(&mut entry, &mut text).map_err(|e| ImportError::Archive {
        path: path.to_path_buf(),
        reason: format!("modelDescription.xml: {e}"),
    })?;
    Ok(ModelDescription::parse(
        &text,
        &format!("{}!/modelDescription.xml", path.display()),
    )?)
}

/// A `file:///` URI for a local path, percent-encoding all but unreserved characters and `/`.
pub fn file_uri(path: &Path) -> String {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut uri = String::from("file://");
    for byte in absolute.as_os_str().as_encoded_bytes() {
        match byte {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'.' | b'_' | b'~' | b'/' => {
                uri.push(*byte as char)
            }
            other => uri.push_str(&format!("%{other:02X}")),
        }
    }
    uri
}

/// Per-instance logger state; its address is the FMU's `componentEnvironment`.
struct LogEnvironment {
    verbose: AtomicBool,
    last_error: Mutex<Option<String>>,
}

impl LogEnvironment {
    fn take_last_error(&self) -> Option<String> {
        self.last_error
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .take()
    }
}

extern "C" {
    /// The C shim in `logger.c` (variadic, formats with vsnprintf).
    fn uvlm_fmu_import_logger(
        environment: *mut c_void,
        instance_name: *const c_char,
        status: Fmi2Status,
        category: *const c_char,
        message: *const c_char,
        ...
    );
}

fn c_text(s: *const c_char) -> String {
    if s.is_null() {
        String::new()
    } else {
        // SAFETY: the FMU passes NUL-terminated strings.
        unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned()
    }
}

/// Receives every formatted message an imported FMU logs (called by the C shim).
///
/// # Safety
/// `environment` must be the `componentEnvironment` of an instance created by
/// [`Fmu::instantiate`]; the strings must be NUL-terminated or null.
#[no_mangle]
pub unsafe extern "C" fn uvlm_fmu_import_log_sink(
    environment: *mut c_void,
    instance_name: *const c_char,
    status: Fmi2Status,
    category: *const c_char,
    message: *const c_char,
) {
    // No panic may unwind into the FMU's C code.
    let _ = std::panic::catch_unwind(|| {
        let (instance, category, message) =
            (c_text(instance_name), c_text(category), c_text(message));
        // SAFETY: per the function contract; a null environment (a non-conforming FMU) is
        // tolerated by printing only.
        let env = unsafe { environment.cast::<LogEnvironment>().as_ref() };
        let verbose = env.is_some_and(|e| e.verbose.load(Ordering::Relaxed));
        // Discard and error messages come back in the error of the failing call instead.
        if status == library::FMI2_WARNING || verbose {
            eprintln!("[{instance}] {} {category}: {message}", status_name(status));
        }
        if status >= library::FMI2_DISCARD {
            if let Some(env) = env {
                *env.last_error.lock().unwrap_or_else(|p| p.into_inner()) = Some(message);
            }
        }
    });
}

/// One instance of an imported FMU; terminated and freed on drop.
pub struct FmuInstance {
    library: Arc<Library>,
    component: Component,
    name: String,
    saved_state: FmuState,
    initialized: bool,
    _callbacks: Box<CallbackFunctions>,
    environment: Box<LogEnvironment>,
}

// SAFETY: an instance is used from one thread at a time (&mut self for every call), which FMI
// permits; the FMU is told nothing about threads.
unsafe impl Send for FmuInstance {}

impl FmuInstance {
    /// Instance name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Echo every message the FMU logs, not only warnings and errors.
    pub fn set_verbose(&self, verbose: bool) {
        self.environment.verbose.store(verbose, Ordering::Relaxed);
    }

    fn check(&self, function: &'static str, status: Fmi2Status) -> Result<(), ImportError> {
        if status == library::FMI2_OK || status == library::FMI2_WARNING {
            Ok(())
        } else {
            Err(ImportError::Call {
                instance: self.name.clone(),
                function,
                status,
                message: self.environment.take_last_error(),
            })
        }
    }

    /// `fmi2SetupExperiment` + `fmi2EnterInitializationMode`: parameters and initial inputs may
    /// be set afterwards, until [`FmuInstance::exit_initialization_mode`].
    pub fn enter_initialization_mode(
        &mut self,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), ImportError> {
        let f = &self.library.functions;
        // SAFETY: live component.
        let status = unsafe {
            (f.setup_experiment)(
                self.component,
                0,
                0.0,
                start_time,
                c_int::from(stop_time.is_some()),
                stop_time.unwrap_or(0.0),
            )
        };
        self.check("fmi2SetupExperiment", status)?;
        // SAFETY: live component.
        let status = unsafe { (f.enter_initialization_mode)(self.component) };
        self.check("fmi2EnterInitializationMode", status)
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Result<(), ImportError> {
        // SAFETY: live component.
        let status = unsafe { (self.library.functions.exit_initialization_mode)(self.component) };
        self.check("fmi2ExitInitializationMode", status)?;
        self.initialized = true;
        Ok(())
    }

    /// `fmi2SetReal`.
    pub fn set_real(&mut self, vrs: &[ValueReference], values: &[f64]) -> Result<(), ImportError> {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: slices of equal length.
        let status = unsafe {
            (self.library.functions.set_real)(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
            )
        };
        self.check("fmi2SetReal", status)
    }

    /// `fmi2GetReal`.
    pub fn get_real(
        &mut self,
        vrs: &[ValueReference],
        values: &mut [f64],
    ) -> Result<(), ImportError> {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: slices of equal length.
        let status = unsafe {
            (self.library.functions.get_real)(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                values.as_mut_ptr(),
            )
        };
        self.check("fmi2GetReal", status)
    }

    /// `fmi2SetInteger`.
    pub fn set_integer(
        &mut self,
        vrs: &[ValueReference],
        values: &[i32],
    ) -> Result<(), ImportError> {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: slices of equal length.
        let status = unsafe {
            (self.library.functions.set_integer)(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
            )
        };
        self.check("fmi2SetInteger", status)
    }

    /// `fmi2SetBoolean`.
    pub fn set_boolean(
        &mut self,
        vrs: &[ValueReference],
        values: &[bool],
    ) -> Result<(), ImportError> {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        let ints: Vec<c_int> = values.iter().map(|&b| c_int::from(b)).collect();
        // SAFETY: slices of equal length.
        let status = unsafe {
            (self.library.functions.set_boolean)(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                ints.as_ptr(),
            )
        };
        self.check("fmi2SetBoolean", status)
    }

    /// `fmi2SetString`.
    pub fn set_string(
        &mut self,
        vrs: &[ValueReference],
        values: &[&str],
    ) -> Result<(), ImportError> {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        let owned = values
            .iter()
            .map(|s| CString::new(*s))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| ImportError::Argument {
                instance: self.name.clone(),
                reason: "string value contains a NUL byte".into(),
            })?;
        let pointers: Vec<*const c_char> = owned.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: slices of equal length; strings outlive the call.
        let status = unsafe {
            (self.library.functions.set_string)(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                pointers.as_ptr(),
            )
        };
        self.check("fmi2SetString", status)
    }

    /// `fmi2GetString`.
    pub fn get_string(&mut self, vrs: &[ValueReference]) -> Result<Vec<String>, ImportError> {
        let mut pointers: Vec<*const c_char> = vec![std::ptr::null(); vrs.len()];
        // SAFETY: slices of equal length.
        let status = unsafe {
            (self.library.functions.get_string)(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                pointers.as_mut_ptr(),
            )
        };
        self.check("fmi2GetString", status)?;
        Ok(pointers.into_iter().map(c_text).collect())
    }

    /// `fmi2SetRealInputDerivatives` with the same `order` for every reference.
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[ValueReference],
        order: i32,
        values: &[f64],
    ) -> Result<(), ImportError> {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        let orders = vec![order as c_int; vrs.len()];
        // SAFETY: slices of equal length.
        let status = unsafe {
            (self.library.functions.set_real_input_derivatives)(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                values.as_ptr(),
            )
        };
        self.check("fmi2SetRealInputDerivatives", status)
    }

    /// `fmi2DoStep(t, h)`; an fmi2Discard is reported as [`ImportError::is_discard`].
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), ImportError> {
        // noSetFMUStatePriorToCurrentPoint = false: the master may roll back.
        // SAFETY: live component.
        let status = unsafe { (self.library.functions.do_step)(self.component, t, h, 0) };
        self.check("fmi2DoStep", status)
    }

    /// Save the FMU state into this instance's one checkpoint (`fmi2GetFMUstate`, reusing the
    /// previous checkpoint's memory).
    pub fn save_state(&mut self) -> Result<(), ImportError> {
        let mut state = self.saved_state;
        // SAFETY: `state` is null or a state this instance got before.
        let status = unsafe { (self.library.functions.get_fmu_state)(self.component, &mut state) };
        self.check("fmi2GetFMUstate", status)?;
        self.saved_state = state;
        Ok(())
    }

    /// Restore the checkpoint of [`FmuInstance::save_state`] (`fmi2SetFMUstate`).
    pub fn restore_state(&mut self) -> Result<(), ImportError> {
        if self.saved_state.is_null() {
            return Err(ImportError::Argument {
                instance: self.name.clone(),
                reason: "no FMU state saved to restore".into(),
            });
        }
        // SAFETY: a state from fmi2GetFMUstate of this instance.
        let status =
            unsafe { (self.library.functions.set_fmu_state)(self.component, self.saved_state) };
        self.check("fmi2SetFMUstate", status)
    }

    /// `fmi2Terminate` (also done on drop when not called).
    pub fn terminate(&mut self) -> Result<(), ImportError> {
        if !self.initialized {
            return Ok(());
        }
        self.initialized = false;
        // SAFETY: live component.
        let status = unsafe { (self.library.functions.terminate)(self.component) };
        self.check("fmi2Terminate", status)
    }
}

impl Drop for FmuInstance {
    fn drop(&mut self) {
        let f = &self.library.functions;
        // SAFETY: the component is live until fmi2FreeInstance; errors while tearing down are
        // logged by the FMU and otherwise ignored.
        unsafe {
            if !self.saved_state.is_null() {
                (f.free_fmu_state)(self.component, &mut self.saved_state);
            }
            if self.initialized {
                (f.terminate)(self.component);
            }
            (f.free_instance)(self.component);
        }
    }
}
