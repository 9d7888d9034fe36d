//! Why the solver stopped without an outcome, or refused a state to resume from.

/// What ended a run of Algorithm 1 without an outcome. `E` is the design function's error.
#[derive(Debug, thiserror::Error, serde::Serialize, serde::Deserialize)]
pub enum SolverError<E> {
    /// The design function failed where the run cannot go on without it: at the start,
    /// or for the problem's own start design. (A failed line-search trial only
    /// backtracks.)
    #[error(transparent)]
    Function(E),
    /// The start design cannot be projected onto the linear constraints and budgets.
    #[error(transparent)]
    Projection(#[from] NoProjection),
}

/// The feasible set has no point nearest to a design: its rows, budgets and bounds
/// leave no feasible design, or the projection's QP failed.
#[derive(Debug, thiserror::Error, serde::Serialize, serde::Deserialize)]
#[error("{0}")]
pub struct NoProjection(pub String);

/// The tangent program of an iterate has no solution: Clarabel failed or stopped short.
/// The optimizer raises the trust weight and tries again, as after a failed line search.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct NoStep(pub String);

/// A checkpoint that does not fit the problem; the message says which value is wrong.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct InvalidCheckpoint(pub String);
