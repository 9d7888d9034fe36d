//! The nonsmooth multi-scenario design loop of seed 002 (section 3, Algorithm 1) over
//! the gains of a structured controller, on any FMI 2.0 Co-Simulation FMU.
//!
//! Data flow: [`Problem::load`] reads the problem file; an [`Evaluator`] simulates every
//! scenario in closed loop and differentiates the responses by extra simulations;
//! [`optimize`] runs the descent; [`report`] writes `result.json`, `history.csv` and plots.
//! The optimizer knows nothing of any plant.

mod envelope;
mod evaluate;
mod feasible_set;
pub mod html;
pub mod interconnect;
mod isolation;
mod l1_constraint;
mod linear_constraint;
mod lti_constraint;
mod lti_evaluate;
mod models;
mod optimizer;
mod problem;
mod qp;
pub mod report;
mod space;
mod sweep;
mod tangent;
mod worst_case;

pub use envelope::{Violation, signal_values};
pub use evaluate::{Evaluator, Piece, Point, Sensitivities};
pub use feasible_set::{FeasibleSet, StepConstraints};
pub use isolation::{Isolation, serve, serve_stdio};
pub use l1_constraint::{L1Constraint, L1ConstraintSpec};
pub use linear_constraint::{LinearConstraint, LinearConstraintSpec};
pub use lti_constraint::{LtiConstraint, LtiKind};
pub use lti_evaluate::{LtiCurve, LtiValue};
pub use optimizer::{
    Checkpoint, Outcome, Record, Status, Timing, TrialFailure, optimize, optimize_from, progress,
};
pub use problem::{Envelope, Metric, Objective, ObjectiveKind, Options, Problem, Scenario, SignalRef, Stage};
pub use space::{DesignSpace, DesignVar, Gain, Target};
pub use sweep::{Axis, Cell, Sweep};
pub use tangent::{Row, Tangent, model_rows, model_value, solve};
pub use worst_case::{Round, WorstCase, WorstCaseOutcome, design_worst_case};
