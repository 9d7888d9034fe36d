//! The nonsmooth multi-scenario design loop of seed 002 (section 3, Algorithm 1) over
//! the gains of a structured controller and the parameters of any FMI 2.0 FMU.
//!
//! Layers, each importing only the ones above it:
//!
//! 1. [`settings`] and [`problem`]: the validated problem file (no FMU, no threads, no
//!    QP): scenarios, envelopes, design space, linear rows and L1 budgets,
//!    frequency-domain specs, the `[sweep]` and `[worst_case]` sections.
//! 2. [`solver`]: Algorithm 1 over any
//!    [`DesignFunction`](solver::function::DesignFunction), with the tangent QP
//!    (Clarabel), the feasible set and the BFGS metric. It never names an FMU.
//! 3. [`eval`]: the FMU's `DesignFunction` (the [`Evaluator`]: envelopes,
//!    sensitivities, linearizations, frequency-domain pieces), its FMU work run in
//!    batches by a [`Runner`](eval::runner::Runner): in process or in isolated workers.
//! 4. [`report`]: `result.json`, `history.csv`, plots and `report.html`.
//! 5. [`drivers`]: what runs the solver on problems: one run within a problem's bounds,
//!    a design through its stages with checkpoints, the worst-case search and the
//!    sweep.
//!
//! Each folder's errors cross its boundary as one thiserror type ([`ProblemError`],
//! [`SolverError`], [`EvalError`], [`ReportError`], [`DriverError`]); only the CLI
//! turns them into `anyhow` errors.
//!
//! This file and every `mod.rs` below it only declare modules and re-export; a module
//! never imports from its own folder's `mod.rs`, so there is no import circle.

pub mod drivers;
pub mod eval;
pub mod problem;
pub mod report;
pub mod settings;
pub mod solver;

pub use drivers::DriverError;
pub use drivers::sweep::{CellResult, Run, SweepRun};
pub use drivers::worst_case::{Evidence, Round, RoundsCheckpoint, WorstCaseOutcome, design_worst_case};
pub use eval::envelope::{Violation, signal_values};
pub use eval::lti_evaluate::{LtiCurve, LtiValue};
pub use eval::optimize::{Optimized, feasible_set, optimize_from};
pub use eval::point::{Point, Sensitivities};
pub use eval::runner::{Backend, Isolation, serve, serve_stdio};
pub use eval::{EvalError, Evaluator};
pub use problem::l1_constraint::{L1Constraint, L1ConstraintSpec};
pub use problem::linear_constraint::{LinearConstraint, LinearConstraintSpec};
pub use problem::lti_constraint::{LtiConstraint, LtiKind};
pub use problem::space::{DesignSpace, DesignVar, Gain, Target};
pub use problem::sweep::{Axis, Cell, Sweep};
pub use problem::worst_case::WorstCase;
pub use problem::{Envelope, Objective, ObjectiveKind, Problem, ProblemError, Scenario, SignalRef};
pub use report::ReportError;
pub use settings::{Metric, Options, Stage};
pub use solver::error::{InvalidCheckpoint, NoProjection, NoStep, SolverError};
pub use solver::feasible_set::{FeasibleSet, StepConstraints};
pub use solver::function::{DesignFunction, Evaluated, Piece};
pub use solver::optimizer::{Optimizer, progress};
pub use solver::solution::{Checkpoint, Record, Status, Timing, TrialFailure};
pub use solver::tangent::{Row, Tangent, model_rows, model_value, solve};

/// The outcome of a run on an FMU.
pub type Outcome = solver::solution::Outcome<Point>;
