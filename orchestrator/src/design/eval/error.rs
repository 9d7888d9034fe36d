//! Why a design cannot be evaluated. Each error displays as one line that names the
//! scenario, variant, constraint or file concerned.

/// What went wrong evaluating a problem on an FMU. It crosses the isolated workers'
/// socket as it is, so a worker's error keeps its kind.
#[derive(Clone, Debug, PartialEq, thiserror::Error, serde::Serialize, serde::Deserialize)]
pub enum EvalError {
    /// The problem does not fit the FMU: a name that is not a variable of the right
    /// causality, an interface the FMU lacks, a problem a worker cannot open, a
    /// linearization without the inputs or outputs a constraint names.
    #[error("{0}")]
    Setup(String),
    /// A simulation or linearization failed: the FMU returned an error, NaN or a value
    /// out of range.
    #[error("{0}")]
    Job(String),
    /// The worker process running a job was lost: it crashed, or was killed after the
    /// timeout.
    #[error("{0}")]
    Lost(String),
    /// A design's measures cannot be computed from its responses: a NaN in a constrained
    /// signal or the objective, a frequency-domain measure that fails.
    #[error("{0}")]
    Measure(String),
}

impl EvalError {
    /// The same error with `what` (a scenario, a variant) said first.
    pub fn about(self, what: &str) -> Self {
        let with = |m: String| format!("{what}: {m}");
        match self {
            EvalError::Setup(m) => EvalError::Setup(with(m)),
            EvalError::Job(m) => EvalError::Job(with(m)),
            EvalError::Lost(m) => EvalError::Lost(with(m)),
            EvalError::Measure(m) => EvalError::Measure(with(m)),
        }
    }
}
