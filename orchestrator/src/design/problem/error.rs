//! Why a problem is refused. Each error displays as one line.

use std::path::PathBuf;

/// What went wrong reading, validating or changing a design problem.
#[derive(Debug, thiserror::Error)]
pub enum ProblemError {
    /// The problem file cannot be read (missing, not a regular file, too large, not
    /// UTF-8); the message names the file.
    #[error("{0}")]
    Read(String),
    /// The file is not a valid problem; `reason` names the key and, where the file has a
    /// position for it, the line.
    #[error("{}: {reason}", path.display())]
    Invalid { path: PathBuf, reason: String },
    /// A change asked of a validated problem does not fit it: a `--bound` on an unknown
    /// constraint, or a worst-case sub-problem of a problem without `[worst_case]`.
    #[error("{0}")]
    Change(String),
}
