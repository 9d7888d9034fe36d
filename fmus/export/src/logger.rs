//! The importer's logger, copied at instantiation, filtered by `fmi2SetDebugLogging`.

use crate::description::LOG_CATEGORIES;
use crate::ffi::{CallbackFunctions, CallbackLogger, ComponentEnvironment, Status};
use std::ffi::CString;

/// Where and what an instance logs.
pub struct Logger {
    callback: CallbackLogger,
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
            callback: functions.and_then(|f| f.logger),
            environment: functions.map_or(std::ptr::null_mut(), |f| f.component_environment),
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
        let Some(callback) = self.callback else {
            return;
        };
        // The message is a printf format for the importer: escape '%' rather than pass
        // varargs, so that loggers that print the format unformatted still read right.
        let text = CString::new(message.replace('%', "%%").replace('\0', "")).unwrap_or_default();
        let cat = CString::new(LOG_CATEGORIES[category].0).unwrap_or_default();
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
}
