//! The problem file as written: the serde types of its sections. [`super::validate`]
//! turns them into the validated [`super::validated::Problem`].

use super::l1_constraint::L1ConstraintSpec;
use super::linear_constraint::LinearConstraintSpec;
use super::lti_constraint::{AbscissaSpec, NormSpec};
use super::sweep::SweepSpec;
use super::worst_case::WorstCase;
use crate::controller::ControllerFile;
use crate::design::settings::Options;
use crate::model_exchange::{Method, TimeBase};
use crate::signal::SignalSpec;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use toml::Spanned;

/// The file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemFile {
    pub plant: PlantSpec,
    /// `[controller]`: the form and start gains, fixed entries and bounds; none for a
    /// problem that designs FMU parameters only.
    pub controller: Option<ControllerFile>,
    #[serde(default, rename = "scenario")]
    pub scenarios: Vec<ScenarioSpec>,
    /// A smooth scalar to minimize; every envelope then becomes a constraint.
    #[serde(default)]
    pub objective: Option<ObjectiveSpec>,
    /// Frequency-domain and stability constraints on linearized closed loops.
    #[serde(default)]
    pub abscissa: Vec<AbscissaSpec>,
    #[serde(default)]
    pub hinf: Vec<NormSpec>,
    #[serde(default)]
    pub h2: Vec<NormSpec>,
    #[serde(default)]
    pub variance: Vec<NormSpec>,
    #[serde(default)]
    pub options: Options,
    /// Designs over a grid of constraint bounds (`fmusyn sweep`).
    pub sweep: Option<SweepSpec>,
    /// Design against the worst case over fault parameters.
    pub worst_case: Option<WorstCase>,
    /// Linear inequality constraints on the design (or worst-case) variables.
    #[serde(default, rename = "linear_constraint")]
    pub linear_constraints: Vec<LinearConstraintSpec>,
    /// Weighted L1 budgets on the design (or worst-case) variables.
    #[serde(default, rename = "l1_constraint")]
    pub l1_constraints: Vec<L1ConstraintSpec>,
}

/// `[objective]`: a functional of one signal of one scenario, or an FMU output at a
/// variant's operating point (e.g. a structural weight).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveSpec {
    pub scenario: Option<String>,
    pub signal: Option<String>,
    pub kind: Option<ObjectiveKind>,
    /// An FMU output after initialization, or a weighted sum of outputs
    /// (`{ name = weight, ... }`), instead of a scenario's signal.
    pub output: Option<OutputSpec>,
    /// With `output`: the plant variant (default `"nominal"`).
    pub variant: Option<String>,
    /// With `output`, instead of `variant`: the largest value over these variants (a
    /// worst case over a finite set).
    pub variants: Option<Vec<String>>,
    /// The objective is divided by this (default 1). The progress function compares
    /// objective changes with constraint violations (relative for frequency-domain
    /// constraints), so an objective in the thousands wants a scale of that order.
    pub scale: Option<f64>,
}

/// `objective.output`: one FMU output, or outputs with weights.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum OutputSpec {
    One(String),
    Weighted(BTreeMap<String, f64>),
}

/// What is minimized.
#[derive(Clone, Copy, Debug, Deserialize, serde::Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ObjectiveKind {
    /// The value at the end of the horizon.
    Final,
    /// The integral of the square over the horizon (trapezoidal rule), e.g. control energy.
    IntegralSquare,
}

/// A start value in a problem file: a number (Real, Integer, or an Enumeration's value),
/// a boolean, or a string (a String, or an Enumeration's item name).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum ParameterValue {
    Number(f64),
    Boolean(bool),
    Text(String),
}

impl std::fmt::Display for ParameterValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            // Display of an f64 is its shortest text that reads back to the same bits.
            ParameterValue::Number(v) => write!(f, "{v}"),
            ParameterValue::Boolean(b) => write!(f, "{b}"),
            ParameterValue::Text(s) => f.write_str(s),
        }
    }
}

/// `[plant]`: the FMU (path relative to the problem file), start values, named variants.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    pub fmu: PathBuf,
    #[serde(default)]
    pub start_values: BTreeMap<String, ParameterValue>,
    /// Named parameter sets (fault modes, operating points) applied over `start_values`.
    #[serde(default)]
    pub variants: BTreeMap<String, BTreeMap<String, ParameterValue>>,
    /// Variants simulated on the FMU's linearization at their initial operating point
    /// instead of the FMU itself (in every stage).
    #[serde(default)]
    pub linearized: Vec<String>,
    /// States left out of every linearization (see [`crate::linearize::Linearization::freeze`]):
    /// heading and position, whose zero eigenvalues no controller moves.
    #[serde(default)]
    pub frozen_states: Vec<String>,
    /// FMU parameters designed (structural design), with `[lower, upper]` bounds; each
    /// starts from its value in `start_values`.
    #[serde(default)]
    pub design: BTreeMap<String, [f64; 2]>,
    /// `"cs"` or `"me"`; default Co-Simulation where the FMU has it, else Model Exchange.
    pub interface: Option<InterfaceName>,
    /// Model Exchange: the ODE solver; default Tsit45 in designs, whose steps end on the
    /// communication grid, so that responses stay smooth in the gains for the
    /// finite-difference sensitivities (BDF's error control makes them noisier).
    pub solver: Option<Method>,
    /// Model Exchange: relative tolerance (default: the FMU's default experiment, else
    /// [`crate::model_exchange::DEFAULT_TOLERANCE`]).
    pub tolerance: Option<f64>,
    /// Model Exchange: how the controller acts (sampled by default).
    #[serde(default)]
    pub time_base: TimeBase,
}

/// An FMI interface as a problem file names it.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum InterfaceName {
    Cs,
    Me,
}

/// `[[scenario]]`: a plant variant, test signals, a horizon and envelopes.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    pub name: String,
    #[serde(default)]
    pub variant: Option<Spanned<String>>,
    pub stop_time: f64,
    pub step: f64,
    /// Reference signals by regulated output (zero where absent).
    #[serde(default)]
    pub references: BTreeMap<String, SignalSpec>,
    /// Signals on other FMU inputs (disturbances).
    #[serde(default)]
    pub inputs: BTreeMap<String, SignalSpec>,
    #[serde(default, rename = "envelope")]
    pub envelopes: Vec<EnvelopeSpec>,
}

/// `[[scenario.envelope]]`: piecewise-constant bounds on one signal.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvelopeSpec {
    /// An FMU output, a control, or `rate(<control>)` (its finite-difference rate).
    pub signal: Spanned<String>,
    /// Hard constraints must hold (g <= 0); soft ones are minimized (f).
    #[serde(default)]
    pub hard: bool,
    /// Multiplies every bound value (e.g. 0.0174533 to write bounds in degrees).
    #[serde(default = "one")]
    pub scale: f64,
    /// The unit of the bound values, for plot labels (default: `deg` for the scale pi/180).
    pub unit: Option<String>,
    /// `[[t0, v0], [t1, v1], ...]`: bound `v_i` on `[t_i, t_i+1)`, none before `t0`.
    #[serde(default)]
    pub upper: Vec<[f64; 2]>,
    #[serde(default)]
    pub lower: Vec<[f64; 2]>,
}

fn one() -> f64 {
    1.0
}
