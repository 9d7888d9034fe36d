//! Drivers: what runs the solver on problems. A design through the problem's stages with
//! its checkpoints ([`stages`]), the sequential worst-case search of seed 000
//! ([`worst_case`]), and the designs of a `[sweep]` ([`sweep`]); each run of Algorithm 1
//! is [`optimize`](crate::design::eval::optimize) on an evaluator or a whole run on the
//! backend.

pub mod error;
pub mod stages;
pub mod sweep;
pub mod worst_case;

pub use error::DriverError;
