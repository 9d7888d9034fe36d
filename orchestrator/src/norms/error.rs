//! Why a closed-loop measure could not be computed.

/// What went wrong computing a measure of a state-space system.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum NormError {
    /// A decomposition or iteration did not converge (eigenvalues, SVD, the Lyapunov
    /// sign iteration).
    #[error("{0}")]
    NoConvergence(String),
    /// The measure is not defined for this system: the H2 norm with direct feedthrough, a
    /// Lyapunov equation of an unstable or singular `A`, a peak that is not finite.
    #[error("{0}")]
    Undefined(String),
}
