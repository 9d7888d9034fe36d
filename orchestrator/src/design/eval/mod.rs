//! The evaluation layer: the FMU implementation of the solver's
//! [`DesignFunction`](crate::design::solver::function::DesignFunction). The
//! [`Evaluator`] turns a design into responses, envelope violations, frequency-domain
//! values and tangent pieces; its FMU work (simulations, linearizations) runs in batches
//! on a [`Runner`](runner::Runner): in this process, or in isolated worker processes.
//!
//! Sensitivities are finite differences: forward, `dz/dk_j = (z(k + h_j e_j) - z(k)) / h_j`
//! with `h_j = 1e-7 * max(1, |k_j|)`, one extra simulation per variable and scenario; or
//! central (option `central_differences`) with `h_j = eps^(1/3) * max(1, |k_j|)`, two.
//! With fixed-step integration the responses are smooth in the gains and rounding is the
//! only noise, but it accumulates over the steps of a simulation to about 1e-14 of the
//! signal rather than machine epsilon; the forward step balances the truncation error
//! `h |z''| / 2` against the rounding error `2 * noise / h`, and 1e-7 is where the
//! measured error (against Richardson-extrapolated central differences, on the launcher)
//! is smallest, about 3e-7 of the sensitivity. Every simulation is independent and
//! deterministic, so serial and parallel runs give the same bits.
//!
//! A scenario on a linearization has exact gain sensitivities instead
//! ([`gain_sensitivity`]); only designed FMU parameters are differenced there.

pub mod envelope;
mod error;
mod evaluator;
pub mod gain_sensitivity;
pub mod interconnect;
pub mod lti_evaluate;
mod models;
pub mod optimize;
pub mod point;
pub mod runner;

pub use error::EvalError;
pub use evaluator::Evaluator;
