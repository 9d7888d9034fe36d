//! Why a driver stopped. Each error displays as one line.

use crate::design::eval::EvalError;
use crate::design::problem::ProblemError;
use crate::design::report::ReportError;
use crate::design::solver::error::{InvalidCheckpoint, SolverError};

/// What ended a design, a worst-case search or a sweep without a result.
#[derive(Debug, thiserror::Error)]
pub enum DriverError {
    /// A problem derived from the file's (a worst-case sub-problem) is refused.
    #[error(transparent)]
    Problem(#[from] ProblemError),
    /// The problem does not fit the FMU, or a design needed to go on cannot be evaluated.
    #[error(transparent)]
    Eval(#[from] EvalError),
    /// A run of Algorithm 1 failed.
    #[error(transparent)]
    Solver(#[from] SolverError<EvalError>),
    /// A checkpoint read back does not fit the problem it is to resume.
    #[error(transparent)]
    Checkpoint(#[from] InvalidCheckpoint),
    /// A file of the run's report cannot be written.
    #[error(transparent)]
    Report(#[from] ReportError),
    /// A file of the run's output (a checkpoint, a sweep design) cannot be written; the
    /// message names it.
    #[error("{0}")]
    Output(String),
    /// The worst-case search found no fault to design against, or was stopped before its
    /// first design.
    #[error("{0}")]
    WorstCase(String),
    /// A design of a sweep was not started, since the sweep had been stopped.
    #[error("not started: the sweep was stopped")]
    NotStarted,
}
