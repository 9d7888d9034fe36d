//! Drivers: what runs the solver on problems. One run of Algorithm 1 within a problem's
//! bounds and exact constraints ([`optimize`]), a design through the problem's stages
//! with its checkpoints ([`stages`]), the sequential worst-case search of seed 000
//! ([`worst_case`]), and the designs of a `[sweep]` ([`sweep`]).

pub mod error;
pub mod optimize;
pub mod stages;
pub mod sweep;
pub mod worst_case;

pub use error::DriverError;
