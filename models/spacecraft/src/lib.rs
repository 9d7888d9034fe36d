//! The flexible spacecraft of seed 000: a rigid hub with identical I-beam appendages whose
//! half flange depth is a two-piece spline of the design variables, Euler-Bernoulli finite
//! elements, the time-optimal bang-bang slew of its control-design model, and the
//! performance degradation of that slew on a structure with a manufacturing fault. SI
//! units. No FMI, no I/O.

#![forbid(unsafe_code)]

mod degradation;
mod slew;
mod structure;
mod time_optimal;

pub use degradation::{EndState, SlewStates, attitude_error, degradation, end_state, state_at};
pub use slew::{Slew, solutions};
pub use structure::{Data, Section, Structure, spline};
pub use time_optimal::solve;

#[cfg(test)]
mod tests;
