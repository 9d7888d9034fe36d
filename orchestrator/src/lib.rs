//! fmusyn orchestrator: loads any FMI 2.0 FMU at run time and simulates it open loop or in
//! closed loop with a structured controller, and linearizes it through Model Exchange.
//!
//! Data flow: [`fmu::Fmu::open`] unpacks and checks an archive, [`fmu::Fmu::instantiate`]
//! gives `Send` instances, [`simulate::run`] steps an instance on a communication grid
//! (driven by an input [`trajectory::Trajectory`] and/or a [`controller::Controller`])
//! and returns a `Trajectory`; [`linearize::linearize`] gives `A, B, C, D`, and
//! [`norms`] measures closed loops built from it ([`statespace::StateSpace`]) with
//! gradients; [`design`] runs the nonsmooth design loop over all of it.
//! The library knows nothing of any particular plant.

pub mod controller;
pub mod design;
pub mod drive;
pub mod files;
pub mod fmu;
pub mod linearize;
pub mod lti;
pub mod model_exchange;
pub mod norms;
pub mod plot;
pub mod signal;
pub mod simulate;
pub mod statespace;
pub mod stepper;
pub mod trajectory;
pub mod variables;
