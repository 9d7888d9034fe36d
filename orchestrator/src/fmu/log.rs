//! Collects what an FMU logs, per instance, so that errors can carry the FMU's own words.

use std::collections::VecDeque;
use std::ffi::{CStr, c_char, c_int, c_void};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

/// Lines kept per instance; older ones are dropped.
const KEEP: usize = 64;

/// The log of one instance; its address is the `componentEnvironment`.
#[derive(Default)]
pub struct LogSink {
    lines: Mutex<VecDeque<String>>,
    /// Also print every line to stderr as it arrives.
    pub echo: AtomicBool,
}

impl LogSink {
    /// Takes the collected lines.
    pub fn take(&self) -> Vec<String> {
        let mut lines = self.lines.lock().unwrap_or_else(|e| e.into_inner());
        lines.drain(..).collect()
    }

    fn push(&self, line: String) {
        if self.echo.load(Ordering::Relaxed) {
            eprintln!("{line}");
        }
        let mut lines = self.lines.lock().unwrap_or_else(|e| e.into_inner());
        if lines.len() == KEEP {
            lines.pop_front();
        }
        lines.push_back(line);
    }
}

unsafe extern "C" {
    /// The C shim of `logger.c`, passed to FMUs as their logger.
    pub fn fmusyn_logger(
        env: *mut c_void,
        instance: *const c_char,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
    );
}

unsafe fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: the shim passes NUL-terminated strings or null.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// Receives the formatted messages from the C shim (FMI 2.0).
///
/// # Safety
/// `env` is null or the `LogSink` given to the instance as its environment.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmusyn_log_sink(
    env: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the caller's contract.
    unsafe { push(env, "fmi2", instance, status, category, message) }
}

/// Adds one message of an FMU of the standard `api` (`"fmi2"` or `"fmi3"`) to the sink
/// `env`.
///
/// # Safety
/// `env` is null or a live `LogSink`; the strings are null or NUL-terminated.
pub(super) unsafe fn push(
    env: *mut c_void,
    api: &str,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: see the function's contract.
        let Some(sink) = (unsafe { (env as *const LogSink).as_ref() }) else {
            return;
        };
        let status = super::error::Status::from_raw(status).spelled(api);
        let line = unsafe {
            format!(
                "[{status}] {} {}: {}",
                text(instance),
                text(category),
                text(message)
            )
        };
        sink.push(line);
    });
}
