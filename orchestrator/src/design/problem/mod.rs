//! The design problem: the file as written ([`schema`]), its validation ([`validate`]),
//! and the validated form every later layer reads ([`validated`]), with one module per
//! kind of section.

pub mod derived;
pub mod error;
pub mod l1_constraint;
pub mod linear_constraint;
pub mod lti_constraint;
pub mod schema;
pub mod space;
pub mod sweep;
pub mod validate;
pub mod validated;
pub mod worst_case;

pub use error::ProblemError;
pub use schema::ObjectiveKind;
pub use validate::MAX_NAME_BYTES;
pub use validated::{Derived, Envelope, InterfaceRequest, Objective, Problem, Scenario, SignalRef};
