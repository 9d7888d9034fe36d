//! Errors of FMU loading and calls. Each displays as one line that names the FMU file.

use std::fmt;
use std::path::PathBuf;

/// An `fmi2Status` as returned by a foreign library.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
    /// A value outside the enumeration.
    Invalid(i32),
}

impl Status {
    /// Decodes the C value.
    pub fn from_raw(raw: i32) -> Self {
        match raw {
            0 => Status::Ok,
            1 => Status::Warning,
            2 => Status::Discard,
            3 => Status::Error,
            4 => Status::Fatal,
            5 => Status::Pending,
            other => Status::Invalid(other),
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Status::Ok => f.write_str("fmi2OK"),
            Status::Warning => f.write_str("fmi2Warning"),
            Status::Discard => f.write_str("fmi2Discard"),
            Status::Error => f.write_str("fmi2Error"),
            Status::Fatal => f.write_str("fmi2Fatal"),
            Status::Pending => f.write_str("fmi2Pending"),
            Status::Invalid(v) => write!(f, "the invalid status {v}"),
        }
    }
}

/// What went wrong with an FMU.
#[derive(Debug, thiserror::Error)]
pub enum FmuError {
    /// The archive cannot be read or unpacked safely.
    #[error("{}: {reason}", path.display())]
    Archive { path: PathBuf, reason: String },
    /// `modelDescription.xml` is missing, malformed or not FMI 2.0.
    #[error("{}: modelDescription.xml: {reason}", path.display())]
    Description { path: PathBuf, reason: String },
    /// The shared library is missing, does not load or lacks a function.
    #[error("{}: {reason}", path.display())]
    Library { path: PathBuf, reason: String },
    /// An fmi2 function returned a failure status.
    #[error("{fmu}: {function} returned {status}{}{}", time.map(|t| format!(" at t = {t}")).unwrap_or_default(), last_log(log))]
    Call {
        fmu: String,
        function: &'static str,
        status: Status,
        time: Option<f64>,
        /// The FMU's log lines since the previous call.
        log: Vec<String>,
    },
    /// An fmi2 function returned NULL where the standard requires a value.
    #[error("{fmu}: {function} returned NULL{}", last_log(log))]
    Null {
        fmu: String,
        function: &'static str,
        /// The FMU's log lines up to the call.
        log: Vec<String>,
    },
    /// A variable name or value the FMU does not accept.
    #[error("{fmu}: {reason}")]
    Variable { fmu: String, reason: String },
    /// The ODE solver of a Model Exchange simulation failed.
    #[error("{fmu}: the ODE solver failed at t = {time}: {reason}")]
    Solver { fmu: String, time: f64, reason: String },
    /// An FMU returned NaN or an infinite value.
    #[error("{fmu}: '{variable}' is {value} at t = {time}")]
    NonFinite {
        fmu: String,
        variable: String,
        value: f64,
        time: f64,
    },
}

/// The most characters of the FMU's log that an error message carries.
const EXCERPT: usize = 300;

/// The first line of the FMU's last log message, cut to [`EXCERPT`] characters.
fn last_log(log: &[String]) -> String {
    let Some(line) = log.last() else {
        return String::new();
    };
    let first = line.lines().next().unwrap_or_default().trim();
    let n = first.chars().count();
    if n <= EXCERPT {
        format!(": {first}")
    } else {
        let kept: String = first.chars().take(EXCERPT).collect();
        format!(": {kept}... ({} more characters)", n - EXCERPT)
    }
}
