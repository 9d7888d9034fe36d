//! Drivers: what runs the solver on problems. One run of Algorithm 1 within a problem's
//! bounds and exact constraints ([`optimize`]), a design through the problem's stages
//! with its checkpoints ([`stages`]), and the sequential worst-case search of seed 000
//! ([`worst_case`]).

pub mod optimize;
pub mod stages;
pub mod worst_case;
