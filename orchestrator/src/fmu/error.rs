//! Errors of FMU loading and calls. Each displays as one line that names the FMU file.

use std::path::PathBuf;

/// An `fmi2Status` or `fmi3Status` as returned by a foreign library.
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

impl Status {
    /// The status as the standard of `api` (`"fmi2"` or `"fmi3"`) spells it.
    pub fn spelled(self, api: &str) -> String {
        let name = match self {
            Status::Ok => "OK",
            Status::Warning => "Warning",
            Status::Discard => "Discard",
            Status::Error => "Error",
            Status::Fatal => "Fatal",
            Status::Pending => "Pending",
            Status::Invalid(v) => return format!("the invalid status {v}"),
        };
        format!("{api}{name}")
    }
}

/// The standard a function name belongs to: its `fmi2` or `fmi3` prefix.
fn api_of(function: &str) -> &str {
    function.get(..4).filter(|p| *p == "fmi3").unwrap_or("fmi2")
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
    #[error("{fmu}: {function} returned {}{}{}", status.spelled(api_of(function)), time.map(|t| format!(" at t = {t}")).unwrap_or_default(), last_log(log))]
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_call_spells_the_status_as_its_standard_does() {
        let call = |function: &'static str, status: Status| {
            FmuError::Call {
                fmu: "p.fmu".into(),
                function,
                status,
                time: Some(0.5),
                log: vec!["[fmi3Error]  logStatusError: too far".into()],
            }
            .to_string()
        };
        assert_eq!(
            call("fmi3GetFloat64", Status::Error),
            "p.fmu: fmi3GetFloat64 returned fmi3Error at t = 0.5: [fmi3Error]  logStatusError: too far"
        );
        assert!(call("fmi2DoStep", Status::Discard).contains("fmi2DoStep returned fmi2Discard at t = 0.5"));
        assert!(call("fmi3DoStep", Status::Invalid(9)).contains("returned the invalid status 9"));
    }
}
