//! The FMI export layer: a plant implements [`Model`] and declares its interface in a
//! [`ModelTable`]; [`export_fmu!`] turns it into a library with every fmi2 and fmi3
//! function, for Co-Simulation and Model Exchange under one model identifier, and
//! [`model_description`] and [`model_description3`] write the matching
//! `modelDescription.xml` of each version.
//!
//! This is the only crate of the workspace with `extern "C"` code. Guarantees to importers:
//! the FMI 2.0 state machine is enforced; unknown value references, null pointers, fixed
//! parameters set after initialization and values outside `[min, max]` are rejected with
//! `fmi2Error` and a logged message naming the variable; a panic never crosses the C
//! boundary (it is logged and answered with `fmi2Fatal`).

pub mod api;
mod description;
mod export;
pub mod ffi;
mod instance;
pub mod integrator;
mod logger;
mod model;
pub mod phase;
mod serialize;
mod variables;

pub use description::{LOG_CATEGORIES, guid, model_description, model_description3, time_value_reference};
pub use model::Model;
pub use variables::{
    Causality, INTERNAL_STEP, Initial, ModelInfo, ModelTable, Role, TableBuilder, Variability, Variable,
};
