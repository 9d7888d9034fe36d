//! The validated problem: what every later layer reads. It holds no FMU, runs no
//! simulation and solves nothing.

use super::error::ProblemError;
use super::l1_constraint::L1Constraint;
use super::linear_constraint::LinearConstraint;
use super::lti_constraint::{LtiConstraint, LtiKind};
use super::schema::ObjectiveKind;
use super::space::DesignSpace;
use super::sweep::{Cell, Sweep};
use super::worst_case::WorstCase;
use crate::controller::Controller;
use crate::design::settings::Options;
use crate::fmu::Kind;
use crate::model_exchange::{Method, TimeBase};
use crate::signal::Signal;
use crate::simulate::Setup;
use crate::variables::StartValue;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// A validated objective.
#[derive(Clone, Debug, PartialEq)]
pub enum Objective {
    /// A functional of a scenario's response.
    Response {
        scenario: usize,
        signal: SignalRef,
        kind: ObjectiveKind,
    },
    /// A weighted sum of FMU outputs at the operating point (read off the linearization),
    /// the largest over the variants.
    Output {
        terms: Vec<(String, f64)>,
        variants: Vec<String>,
    },
}

impl Objective {
    /// A short name for reports: the output, or `objective` for a combination.
    pub fn label(&self) -> String {
        match self {
            Objective::Output { terms, .. } if terms.len() == 1 && terms[0].1 == 1.0 => terms[0].0.clone(),
            Objective::Response { signal, .. } => signal.column.clone(),
            Objective::Output { .. } => "objective".into(),
        }
    }
}

/// How a problem asks its FMU to be simulated; the FMU decides the rest
/// ([`crate::design::eval::runner::choose_interface`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InterfaceRequest {
    pub interface: Option<Kind>,
    pub solver: Method,
    pub tolerance: Option<f64>,
    pub time_base: TimeBase,
}

/// Which recorded signal an envelope bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct SignalRef {
    /// Column of the closed-loop trajectory (an output or a control).
    pub column: String,
    /// Bound the rate `(s_k+1 - s_k) / (t_k+1 - t_k)` instead of the value.
    pub rate: bool,
}

impl SignalRef {
    /// `rate(<control>)` or a plain column name.
    pub fn parse(raw: &str) -> Self {
        match raw.strip_prefix("rate(").and_then(|r| r.strip_suffix(')')) {
            Some(inner) => SignalRef {
                column: inner.to_owned(),
                rate: true,
            },
            None => SignalRef {
                column: raw.to_owned(),
                rate: false,
            },
        }
    }
}

/// Piecewise-constant bounds, already scaled.
#[derive(Clone, Debug, PartialEq)]
pub struct Envelope {
    /// `scenario/signal`, for reports.
    pub name: String,
    pub signal: SignalRef,
    pub hard: bool,
    pub upper: Vec<(f64, f64)>,
    pub lower: Vec<(f64, f64)>,
    /// The file's unit of the bound values (plots show the signal divided by it).
    pub scale: f64,
    /// The name of that unit, if known.
    pub unit: Option<String>,
}

fn piecewise(points: &[(f64, f64)], t: f64, none: f64) -> f64 {
    let k = points.partition_point(|&(ti, _)| ti <= t);
    if k == 0 { none } else { points[k - 1].1 }
}

impl Envelope {
    /// The upper bound at `t` (infinite where none is set).
    pub fn upper_at(&self, t: f64) -> f64 {
        piecewise(&self.upper, t, f64::INFINITY)
    }

    /// The lower bound at `t`.
    pub fn lower_at(&self, t: f64) -> f64 {
        piecewise(&self.lower, t, f64::NEG_INFINITY)
    }
}

/// One scenario, validated.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub name: String,
    pub variant: String,
    pub setup: Setup,
    /// One reference signal per regulated output.
    pub references: Vec<Signal>,
    pub inputs: Vec<(String, Signal)>,
    pub envelopes: Vec<Envelope>,
    /// Runs on the FMU's linearization (its variant is in `plant.linearized`).
    pub linearized: bool,
}

/// How a problem is derived from its problem file's.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Derived {
    /// One cell of the `[sweep]`: its bounds set on the swept constraints.
    Cell(Cell),
    /// The search of the worst fault of the design `design`.
    Search { design: Vec<f64> },
    /// The design against the faults `faults` (in `worst_case.parameters` order).
    Design { faults: Vec<Vec<f64>> },
}

/// A validated problem.
#[derive(Clone, Debug)]
pub struct Problem {
    pub path: PathBuf,
    pub fmu: PathBuf,
    pub sha256: String,
    /// The file's text as read (isolated workers parse the same text).
    pub source: String,
    pub controller: Controller,
    pub space: DesignSpace,
    pub scenarios: Vec<Scenario>,
    pub objective: Option<Objective>,
    /// The smooth objective is divided by this.
    pub objective_scale: f64,
    /// Constraints on linearized closed loops.
    pub lti: Vec<LtiConstraint>,
    /// Start values of every plant variant (`"nominal"`: the plant's own).
    pub variants: BTreeMap<String, Vec<StartValue>>,
    /// States left out of every linearization.
    pub frozen_states: Vec<String>,
    /// The variants whose scenarios run on the FMU's linearization (`plant.linearized`).
    pub linearized: Vec<String>,
    /// The FMI interface and, for Model Exchange, the solver.
    pub interface: InterfaceRequest,
    pub options: Options,
    /// The `[sweep]` section, if any.
    pub sweep: Option<Sweep>,
    /// The `[worst_case]` section, if any.
    pub worst_case: Option<WorstCase>,
    /// The linear constraints on the design variables, one per row.
    pub linear_constraints: Vec<LinearConstraint>,
    /// The L1 budgets on the design variables.
    pub l1_constraints: Vec<L1Constraint>,
    /// The linear rows and L1 budgets over the `[worst_case]` parameters, in the order of
    /// `worst_case.parameters`: the fault set the searches walk.
    pub fault_rows: Vec<LinearConstraint>,
    pub fault_budgets: Vec<L1Constraint>,
    /// How this problem was derived from its file's, if it was (the worst-case search's
    /// problems).
    pub derived: Option<Derived>,
}

impl Problem {
    /// The controller with the gains of design `kappa`.
    pub fn controller_at(&self, kappa: &[f64]) -> Controller {
        let mut c = self.controller.clone();
        self.space.set(&mut c, kappa);
        c
    }

    /// The start values of `variant` with the designed `parameters` applied over them.
    pub fn start_values(&self, variant: &str, parameters: &[(&str, f64)]) -> Vec<StartValue> {
        let mut v = self.variants[variant].clone();
        v.extend(parameters.iter().map(|(name, value)| StartValue {
            name: (*name).to_owned(),
            value: format!("{value:?}"),
        }));
        v
    }

    /// Replaces the bound of the frequency-domain or stability constraint `name` (a
    /// norm bound must be positive).
    pub fn set_bound(&mut self, name: &str, value: f64) -> Result<(), ProblemError> {
        let k = self.lti.iter_mut().find(|k| k.name == name).ok_or_else(|| {
            ProblemError::Change(format!(
                "--bound: no [[abscissa]], [[hinf]], [[h2]] or [[variance]] named '{name}'"
            ))
        })?;
        if !value.is_finite() || (k.kind != LtiKind::Abscissa && value <= 0.0) {
            return Err(ProblemError::Change(format!(
                "--bound: '{name}' cannot have the bound {value}"
            )));
        }
        k.bound = value;
        Ok(())
    }
}
