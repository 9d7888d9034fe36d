//! The importer's logger, copied at instantiation, filtered by `fmi2SetDebugLogging` (or
//! `fmi3SetDebugLogging`).

use crate::description::LOG_CATEGORIES;
use crate::ffi::{CallbackFunctions, CallbackLogger, ComponentEnvironment, LogMessage3, Status};
use std::ffi::CString;

/// The importer's function: FMI 2.0's takes a printf format, FMI 3.0's plain text.
enum Callback {
    Fmi2(CallbackLogger),
    Fmi3(LogMessage3),
}

/// Where and what an instance logs.
pub struct Logger {
    callback: Callback,
    environment: ComponentEnvironment,
    instance_name: CString,
    debug: bool,
    enabled: [bool; LOG_CATEGORIES.len()],
}

// SAFETY: the environment pointer is only handed back to the importer's own callback.
unsafe impl Send for Logger {}

impl Logger {
    /// Copies the callbacks; debug logging starts as the importer asked.
    pub fn new(functions: Option<&CallbackFunctions>, instance_name: &str, debug: bool) -> Self {
        Logger {
            callback: Callback::Fmi2(functions.and_then(|f| f.logger)),
            environment: functions.map_or(std::ptr::null_mut(), |f| f.component_environment),
            instance_name: CString::new(instance_name.replace('\0', "")).unwrap_or_default(),
            debug,
            enabled: [true; LOG_CATEGORIES.len()],
        }
    }

    /// The FMI 3.0 logger `log_message` with its `environment`.
    pub fn new3(
        log_message: LogMessage3,
        environment: ComponentEnvironment,
        instance_name: &str,
        debug: bool,
    ) -> Self {
        Logger {
            callback: Callback::Fmi3(log_message),
            environment,
            instance_name: CString::new(instance_name.replace('\0', "")).unwrap_or_default(),
            debug,
            enabled: [true; LOG_CATEGORIES.len()],
        }
    }

    /// Applies `fmi2SetDebugLogging`: no categories means all of them.
    pub fn set_debug(&mut self, on: bool, categories: &[String]) -> Result<(), String> {
        let mut enabled = [categories.is_empty(); LOG_CATEGORIES.len()];
        for c in categories {
            let i = LOG_CATEGORIES
                .iter()
                .position(|(name, _)| name == c)
                .ok_or_else(|| format!("unknown log category '{c}'"))?;
            enabled[i] = true;
        }
        self.debug = on;
        self.enabled = enabled;
        Ok(())
    }

    /// Logs `message` under the category that fits `status`. Errors and fatal errors are
    /// always logged (an importer needs them to report the failure); warnings and events
    /// only when debug logging is on for their category.
    pub fn log(&self, status: Status, message: &str) {
        let category = match status {
            Status::Ok | Status::Pending => 0,
            Status::Warning | Status::Discard => 1,
            Status::Error => 2,
            Status::Fatal => 3,
        };
        let always = status >= Status::Error;
        if !(always || (self.debug && self.enabled[category])) {
            return;
        }
        let cat = CString::new(LOG_CATEGORIES[category].0).unwrap_or_default();
        match self.callback {
            Callback::Fmi2(Some(callback)) => {
                // The message is a printf format for the importer: escape '%' rather than
                // pass varargs, so that loggers that print the format unformatted still
                // read right.
                let text = CString::new(message.replace('%', "%%").replace('\0', "")).unwrap_or_default();
                // SAFETY: the callback was supplied by the importer for exactly this use.
                unsafe {
                    callback(
                        self.environment,
                        self.instance_name.as_ptr(),
                        status,
                        cat.as_ptr(),
                        text.as_ptr(),
                    );
                }
            }
            Callback::Fmi3(Some(callback)) => {
                let text = CString::new(message.replace('\0', "")).unwrap_or_default();
                // SAFETY: as for FMI 2.0; FMI 3.0 has no Pending status to pass.
                unsafe { callback(self.environment, status, cat.as_ptr(), text.as_ptr()) }
            }
            Callback::Fmi2(None) | Callback::Fmi3(None) => {}
        }
    }
}
