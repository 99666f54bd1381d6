//! Messages to the environment through its logger callback, with the declared log categories.
//!
//! Messages that explain a non-OK status (categories `logStatusError`, `logStatusDiscard`,
//! `logStatusWarning`) are always sent: they are the only way the user learns why a call failed.
//! Debug messages (`logCalls`, one line per fmi2 call) are sent only while debug logging is on
//! (`loggingOn` of `fmi2Instantiate`, then `fmi2SetDebugLogging`) and their category is enabled.

use super::ffi::{fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status};
use std::ffi::CString;

/// A log category declared in every modelDescription's LogCategories.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LogCategory {
    /// Category name, as passed to the logger and accepted by `fmi2SetDebugLogging`.
    pub name: &'static str,
    /// What it carries.
    pub description: &'static str,
}

/// Messages explaining an fmi2Error.
pub const LOG_STATUS_ERROR: LogCategory = LogCategory {
    name: "logStatusError",
    description: "Why a call returned fmi2Error (always logged).",
};
/// Messages explaining an fmi2Discard.
pub const LOG_STATUS_DISCARD: LogCategory = LogCategory {
    name: "logStatusDiscard",
    description: "Why a step returned fmi2Discard (always logged).",
};
/// Messages explaining an fmi2Warning.
pub const LOG_STATUS_WARNING: LogCategory = LogCategory {
    name: "logStatusWarning",
    description: "Why a call returned fmi2Warning (always logged).",
};
/// One debug line per fmi2 call.
pub const LOG_CALLS: LogCategory = LogCategory {
    name: "logCalls",
    description: "Every fmi2 function call with its arguments (debug logging).",
};
/// Shorthand for every category in `fmi2SetDebugLogging`.
pub const LOG_ALL: LogCategory = LogCategory {
    name: "logAll",
    description: "All categories (debug logging).",
};

/// Every category, in the order of the modelDescription.
pub const CATEGORIES: [LogCategory; 5] = [
    LOG_STATUS_ERROR,
    LOG_STATUS_DISCARD,
    LOG_STATUS_WARNING,
    LOG_CALLS,
    LOG_ALL,
];

/// The environment's logger and the instance's debug-logging switches.
#[derive(Clone)]
pub struct Logger {
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    debug_on: bool,
    /// Enabled debug categories, by index into [`CATEGORIES`].
    enabled: [bool; CATEGORIES.len()],
}

// The environment pointer is only handed back to the environment's own callback, on the thread
// that calls into the instance; FMI allows an instance to be driven from any one thread at a time.
unsafe impl Send for Logger {}

impl Logger {
    /// A logger that calls `callback` (if any) with `environment` and `instance_name`.
    pub fn new(
        callback: fmi2CallbackLogger,
        environment: fmi2ComponentEnvironment,
        instance_name: &str,
        debug_on: bool,
    ) -> Self {
        Logger {
            callback,
            environment,
            instance_name: c_string_lossy(instance_name),
            debug_on,
            enabled: [true; CATEGORIES.len()],
        }
    }

    /// `fmi2SetDebugLogging`: switch debug logging and choose its categories (all when
    /// `categories` is empty). An unknown category name is an error naming it.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Result<(), String> {
        let mut enabled = [categories.is_empty(); CATEGORIES.len()];
        for name in categories {
            match CATEGORIES.iter().position(|c| c.name == name) {
                Some(i) if CATEGORIES[i] == LOG_ALL => enabled = [true; CATEGORIES.len()],
                Some(i) => enabled[i] = true,
                None => {
                    let known: Vec<_> = CATEGORIES.iter().map(|c| c.name).collect();
                    return Err(format!(
                        "unknown log category '{name}' (declared: {})",
                        known.join(", ")
                    ));
                }
            }
        }
        self.debug_on = on;
        self.enabled = enabled;
        Ok(())
    }

    /// Whether debug messages of `category` are currently sent (lets callers skip formatting).
    pub fn debug_enabled(&self, category: LogCategory) -> bool {
        self.debug_on
            && CATEGORIES
                .iter()
                .position(|c| *c == category)
                .is_some_and(|i| self.enabled[i])
    }

    /// Send a debug message of `category` if enabled.
    pub fn debug(&self, category: LogCategory, message: &str) {
        if self.debug_enabled(category) {
            self.send(fmi2Status::fmi2OK, category, message);
        }
    }

    /// Send a message explaining `status` (always sent).
    pub fn status(&self, status: fmi2Status, message: &str) {
        let category = match status {
            fmi2Status::fmi2Discard => LOG_STATUS_DISCARD,
            fmi2Status::fmi2Warning => LOG_STATUS_WARNING,
            _ => LOG_STATUS_ERROR,
        };
        self.send(status, category, message);
    }

    fn send(&self, status: fmi2Status, category: LogCategory, message: &str) {
        // A backstop: whatever a message echoes, it stays a readable line.
        let message = &*crate::fmi::model::abbreviate(message, MAX_MESSAGE_CHARS);
        let Some(callback) = self.callback else {
            // FMI 2.0 requires a logger; without one, a failure is still worth telling.
            if status != fmi2Status::fmi2OK {
                eprintln!(
                    "uvlm-fmu: {}: {message}",
                    self.instance_name.to_string_lossy()
                );
            }
            return;
        };
        // The logger treats the message as a printf format: escape '%' so it needs no arguments.
        let message = c_string_lossy(&message.replace('%', "%%"));
        let category = c_string_lossy(category.name);
        // SAFETY: the callback was provided by the environment for exactly this use; every pointer
        // passed is a valid null-terminated string that outlives the call.
        unsafe {
            callback(
                self.environment,
                self.instance_name.as_ptr(),
                status,
                category.as_ptr(),
                message.as_ptr(),
            );
        }
    }
}

/// Longest message sent to the logger, in characters.
const MAX_MESSAGE_CHARS: usize = 2000;

/// A C string from Rust text, with interior NULs replaced (a message must never be lost).
pub fn c_string_lossy(text: &str) -> CString {
    CString::new(text.replace('\0', "\u{FFFD}")).unwrap_or_default()
}
