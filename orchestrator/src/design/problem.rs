//! The design problem file (TOML) and its validated form.
//!
//! Syntax and type errors are reported by the TOML parser with line and column; semantic
//! errors (a signal that is not a variable of the FMU, a bound on an unknown gain) name
//! the key, and the line where the file has a position for it.

use super::l1_constraint::{L1Constraint, L1ConstraintSpec};
use super::linear_constraint::{LinearConstraint, LinearConstraintSpec, resolve};
use super::lti_constraint::{AbscissaSpec, LtiConstraint, NormSpec};
use super::space::DesignSpace;
use super::sweep::{Sweep, SweepSpec};
use super::worst_case::WorstCase;
use crate::controller::{Controller, ControllerFile, one_line};
use crate::fmu::{Kind, ModelDescription};
use crate::model_exchange::{self, Method, TimeBase};
use crate::signal::{Signal, SignalSpec};
use crate::simulate::{Interface, Setup};
use crate::variables::StartValue;
use serde::Deserialize;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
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

/// How a problem asks its FMU to be simulated; the FMU decides the rest
/// ([`crate::simulate::Interface::choose`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InterfaceRequest {
    pub interface: Option<Kind>,
    pub solver: Method,
    pub tolerance: Option<f64>,
    pub time_base: TimeBase,
}

impl InterfaceRequest {
    /// The interface for the FMU described by `md`.
    pub fn choose(&self, md: &ModelDescription) -> Result<Interface, String> {
        let mut options = model_exchange::Options::for_model(md, self.solver, self.tolerance)
            .map_err(|e| format!("plant.tolerance: {e}"))?;
        options.time_base = self.time_base;
        let interface = Interface::choose(md, self.interface, options)?;
        if interface == Interface::CoSimulation && self.time_base == TimeBase::Continuous {
            return Err(
                "plant.time_base = \"continuous\" needs Model Exchange (plant.interface = \"me\")".into(),
            );
        }
        Ok(interface)
    }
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

/// `[options]` of the algorithm (seed 002, Algorithm 1), all with defaults.
#[derive(Clone, Debug, Deserialize, serde::Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Options {
    /// Iteration cap.
    pub max_iterations: usize,
    /// mu of the progress function (16).
    pub mu: f64,
    /// Armijo backtracking factor beta.
    pub beta: f64,
    /// Armijo sufficient-decrease fraction gamma.
    pub gamma: f64,
    /// Initial quadratic weight delta of the tangent program (22).
    pub delta: f64,
    /// Stop when the tangent step is shorter than `step_tolerance * (1 + |kappa|)`.
    pub step_tolerance: f64,
    /// Stop when the predicted decrease is smaller than this.
    pub model_tolerance: f64,
    /// Central instead of forward differences for the trajectory sensitivities.
    pub central_differences: bool,
    /// Local maxima of each envelope's violation kept in the tangent program.
    pub samples_per_envelope: usize,
    /// Local peaks of each H-infinity constraint kept beside the peak (nearly active
    /// frequencies).
    pub peaks_per_band: usize,
    /// Leading closed-loop modes of each abscissa constraint kept in the tangent program.
    pub modes_per_abscissa: usize,
    /// The quadratic term of the tangent program: `"identity"` (`delta I`, seed 002) or
    /// `"bfgs"` (`delta I + B`, `B` a damped BFGS estimate of the curvature of the
    /// tangent model's Lagrangian, for smooth problems with many variables).
    pub metric: Metric,
    /// The stages run in order, each starting from the previous one's result:
    /// `"linear"` (the FMU's linearization per variant) and `"nonlinear"` (the FMU).
    pub stages: Vec<Stage>,
}

/// The quadratic term of the tangent program.
#[derive(Clone, Copy, Debug, Deserialize, serde::Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Metric {
    Identity,
    Bfgs,
}

/// What a design stage simulates.
#[derive(Clone, Copy, Debug, Deserialize, serde::Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    Linear,
    Nonlinear,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            max_iterations: 300,
            mu: 1.0,
            beta: 0.5,
            gamma: 0.1,
            delta: 1.0,
            step_tolerance: 1e-8,
            model_tolerance: 1e-12,
            central_differences: false,
            samples_per_envelope: 12,
            peaks_per_band: 8,
            modes_per_abscissa: 4,
            metric: Metric::Identity,
            stages: vec![Stage::Nonlinear],
        }
    }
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
}

/// Sorts `A2` before `A10`: the name with its trailing number as a number.
fn natural_key(name: &str) -> (String, u64) {
    let digits = name.len() - name.trim_end_matches(|c: char| c.is_ascii_digit()).len();
    let (stem, number) = name.split_at(name.len() - digits);
    (stem.to_owned(), number.parse().unwrap_or(0))
}

/// `line L, column C` (both 1-based) of a byte offset.
fn position(text: &str, offset: usize) -> String {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rfind('\n').map_or(before.len(), |i| before.len() - i - 1) + 1;
    format!("line {line}, column {column}")
}

/// Longest name accepted for a scenario, a constraint, a plant variant or a signal, in
/// bytes: names go into file names, plots and every row of `result.json`.
pub const MAX_NAME_BYTES: usize = 200;

/// Refuses a name that is too long or holds control characters.
fn check_name(what: &str, name: &str) -> Result<(), String> {
    if name.len() > MAX_NAME_BYTES {
        let head: String = name.chars().take(40).collect();
        return Err(format!(
            "{what} \"{}...\" is {} bytes long; names have at most {MAX_NAME_BYTES}",
            head.escape_debug(),
            name.len()
        ));
    }
    if name.chars().any(char::is_control) {
        return Err(format!(
            "{what} \"{}\" holds a control character",
            name.escape_debug()
        ));
    }
    Ok(())
}

impl Problem {
    /// Reads and validates `path`. Errors start with the file name.
    pub fn load(path: &Path) -> Result<Problem, String> {
        let text = crate::files::read_text(path)?;
        Self::from_text(path, &text)
    }

    /// Validates `text` as the content of `path` (relative paths in it are taken from
    /// `path`'s folder). Errors start with the file name.
    pub fn from_text(path: &Path, text: &str) -> Result<Problem, String> {
        Self::parse(path, text).map_err(|e| format!("{}: {e}", path.display()))
    }

    fn parse(path: &Path, text: &str) -> Result<Problem, String> {
        let file: ProblemFile = toml::from_str(text).map_err(|e| one_line(&e.to_string()))?;
        let base = path.parent().unwrap_or(Path::new("."));
        let at = |s: &Spanned<String>| position(text, s.span().start);
        let none = ControllerFile::default();
        let c = file.controller.as_ref().unwrap_or(&none);
        if !c.reference.is_empty() {
            return Err(
                "controller.reference: references belong to the scenarios ([[scenario]] references)".into(),
            );
        }
        let controller = match &file.controller {
            Some(c) => Controller::new(c).map_err(|e| format!("controller: {e}"))?,
            None => Controller::none(),
        };
        let mut space = DesignSpace::all_gains(&controller);
        for name in &c.fixed {
            space
                .fix(name.get_ref())
                .map_err(|e| format!("{}: controller.fixed: {e}", at(name)))?;
        }
        for (name, [lo, hi]) in &c.bounds {
            space
                .bound(name, *lo, *hi)
                .map_err(|e| format!("controller.bounds.\"{name}\": {e}"))?;
        }
        space
            .check_start(&controller)
            .map_err(|e| format!("controller: {e}"))?;
        let mut designed: Vec<(&String, &[f64; 2])> = file.plant.design.iter().collect();
        designed.sort_by_key(|(name, _)| natural_key(name));
        for (name, [lo, hi]) in designed {
            let start = match file.plant.start_values.get(name) {
                Some(ParameterValue::Number(v)) => *v,
                Some(other) => {
                    return Err(format!(
                        "plant.design.{name}: its start value {other:?} in plant.start_values is not a number"
                    ));
                }
                None => {
                    return Err(format!(
                        "plant.design.{name}: give its start value in plant.start_values"
                    ));
                }
            };
            space
                .add_parameter(name, start, *lo, *hi)
                .map_err(|e| format!("plant.design.{name}: {e}"))?;
        }
        for v in &file.plant.linearized {
            if v != "nominal" && !file.plant.variants.contains_key(v) {
                return Err(format!("plant.linearized: no plant variant '{v}'"));
            }
        }
        let values = |m: &BTreeMap<String, ParameterValue>| {
            m.iter()
                .map(|(k, v)| StartValue {
                    name: k.clone(),
                    value: v.to_string(),
                })
                .collect::<Vec<_>>()
        };
        for name in file.plant.variants.keys() {
            check_name("plant variant", name)?;
        }
        let mut scenarios = Vec::new();
        let mut scenario_names = std::collections::HashSet::new();
        for (i, s) in file.scenarios.iter().enumerate() {
            check_name(&format!("scenario {}: name", i + 1), &s.name)?;
            let key = format!("scenario {} ('{}')", i + 1, s.name);
            if !scenario_names.insert(s.name.as_str()) {
                return Err(format!("{key}: the name is used twice"));
            }
            let variant = s
                .variant
                .as_ref()
                .map_or("nominal".to_owned(), |v| v.get_ref().clone());
            let mut start_values = values(&file.plant.start_values);
            match (file.plant.variants.get(&variant), &s.variant) {
                (Some(v), _) => start_values.extend(values(v)),
                (None, Some(v)) if variant != "nominal" => {
                    return Err(format!("{}: {key}: no plant variant '{variant}'", at(v)));
                }
                _ => {}
            }
            let setup = Setup {
                start_time: 0.0,
                stop_time: s.stop_time,
                step: s.step,
                start_values,
            };
            setup.grid().map_err(|e| format!("{key}: {e}"))?;
            let mut references = vec![Signal::step(0.0); controller.regulated.len()];
            for (z, spec) in &s.references {
                let i = controller
                    .regulated_index(z)
                    .map_err(|e| format!("{key}: references: {e}"))?;
                references[i] = spec
                    .resolve(base)
                    .map_err(|e| format!("{key}: references.{z}: {e}"))?;
            }
            let inputs = s
                .inputs
                .iter()
                .map(|(u, spec)| {
                    Ok((
                        u.clone(),
                        spec.resolve(base)
                            .map_err(|e| format!("{key}: inputs.{u}: {e}"))?,
                    ))
                })
                .collect::<Result<Vec<_>, String>>()?;
            let mut envelopes = Vec::new();
            for e in &s.envelopes {
                let raw = e.signal.get_ref();
                check_name("envelope signal", raw)
                    .map_err(|why| format!("{}: {key}: {why}", at(&e.signal)))?;
                let signal = SignalRef::parse(raw);
                if signal.rate && !controller.controls.contains(&signal.column) {
                    return Err(format!(
                        "{}: {key}: rate() applies to controls, and '{}' is not one",
                        at(&e.signal),
                        signal.column
                    ));
                }
                let scaled = |pts: &[[f64; 2]], what: &str| -> Result<Vec<(f64, f64)>, String> {
                    let v: Vec<(f64, f64)> = pts.iter().map(|[t, b]| (*t, b * e.scale)).collect();
                    if v.windows(2).any(|w| w[1].0 <= w[0].0)
                        || v.iter().any(|p| p.0.is_nan() || p.1.is_nan())
                    {
                        return Err(format!(
                            "{}: {key}: envelope {what} times must increase",
                            at(&e.signal)
                        ));
                    }
                    Ok(v)
                };
                let env = Envelope {
                    name: format!("{}/{raw}", s.name),
                    signal,
                    hard: e.hard,
                    upper: scaled(&e.upper, "upper")?,
                    lower: scaled(&e.lower, "lower")?,
                    scale: e.scale,
                    unit: e.unit.clone().or_else(|| {
                        let degree = std::f64::consts::PI / 180.0;
                        ((e.scale - degree).abs() <= 1e-9 * degree).then(|| "deg".to_owned())
                    }),
                };
                if env.upper.is_empty() && env.lower.is_empty() {
                    return Err(format!(
                        "{}: {key}: envelope on '{raw}' has neither upper nor lower bounds",
                        at(&e.signal)
                    ));
                }
                envelopes.push(env);
            }
            let linearized = file.plant.linearized.contains(&variant);
            scenarios.push(Scenario {
                name: s.name.clone(),
                variant,
                setup,
                references,
                inputs,
                envelopes,
                linearized,
            });
        }
        let objective = match &file.objective {
            None => None,
            Some(ObjectiveSpec {
                scenario: None,
                signal: None,
                kind: None,
                output: Some(output),
                variant,
                variants: listed,
                ..
            }) => {
                let terms: Vec<(String, f64)> = match output {
                    OutputSpec::One(name) => vec![(name.clone(), 1.0)],
                    OutputSpec::Weighted(m) => m.iter().map(|(k, v)| (k.clone(), *v)).collect(),
                };
                if terms.is_empty() || terms.iter().any(|(_, w)| !w.is_finite()) {
                    return Err("objective.output: give at least one output, with finite weights".into());
                }
                let variants = match (variant, listed) {
                    (Some(_), Some(_)) => return Err("objective: give variant or variants, not both".into()),
                    (_, Some(v)) if v.is_empty() => return Err("objective.variants is empty".into()),
                    (_, Some(v)) => v.clone(),
                    (Some(v), None) => vec![v.clone()],
                    (None, None) => vec!["nominal".into()],
                };
                Some(Objective::Output { terms, variants })
            }
            Some(ObjectiveSpec {
                scenario: Some(scenario),
                signal: Some(signal),
                kind: Some(kind),
                output: None,
                variant: None,
                variants: None,
                ..
            }) => {
                let scenario = scenarios
                    .iter()
                    .position(|s| &s.name == scenario)
                    .ok_or_else(|| format!("objective: no scenario '{scenario}'"))?;
                let signal = SignalRef::parse(signal);
                Some(Objective::Response {
                    scenario,
                    signal,
                    kind: *kind,
                })
            }
            Some(_) => {
                return Err(
                    "objective: give scenario, signal and kind (a response), or output (and variant)".into(),
                );
            }
        };
        let o = &file.options;
        if !(o.beta > 0.0 && o.beta < 1.0 && o.gamma > 0.0 && o.gamma < 1.0 && o.mu > 0.0 && o.delta > 0.0) {
            return Err("options: need 0 < beta < 1, 0 < gamma < 1, mu > 0, delta > 0".into());
        }
        if o.stages.is_empty() {
            return Err("options.stages is empty".into());
        }
        let mut variants = BTreeMap::from([("nominal".to_owned(), values(&file.plant.start_values))]);
        for (name, v) in &file.plant.variants {
            let mut all = values(&file.plant.start_values);
            all.extend(values(v));
            variants.insert(name.clone(), all);
        }
        let mut lti = Vec::new();
        for (i, spec) in file.abscissa.iter().enumerate() {
            lti.push(LtiConstraint::abscissa(spec, i)?);
        }
        for (table, specs) in [
            ("hinf", &file.hinf),
            ("h2", &file.h2),
            ("variance", &file.variance),
        ] {
            for (i, spec) in specs.iter().enumerate() {
                lti.push(LtiConstraint::norm(spec, table, i, &controller)?);
            }
        }
        let objective_scale = file.objective.as_ref().and_then(|o| o.scale).unwrap_or(1.0);
        if !(objective_scale > 0.0 && objective_scale.is_finite()) {
            return Err(format!("objective.scale must be positive, not {objective_scale}"));
        }
        if let Some(Objective::Output { variants: used, .. }) = &objective
            && let Some(v) = used.iter().find(|v| !variants.contains_key(*v))
        {
            return Err(format!("objective: no plant variant '{v}'"));
        }
        if scenarios.is_empty() && lti.is_empty() {
            return Err("nothing to design for: no [[scenario]] and no [[abscissa]], [[hinf]], [[h2]] or [[variance]]".into());
        }
        let mut lti_names = std::collections::HashSet::new();
        for k in &lti {
            check_name(k.kind.label(), &k.name)?;
            if !lti_names.insert(k.name.as_str()) {
                return Err(format!("{} '{}': the name is used twice", k.kind.label(), k.name));
            }
            if let Some(v) = k.variants.iter().find(|v| !variants.contains_key(*v)) {
                return Err(format!("{} '{}': no plant variant '{v}'", k.kind.label(), k.name));
            }
        }
        let sweep = file.sweep.as_ref().map(|s| Sweep::new(s, &lti)).transpose()?;
        if let Some(wc) = &file.worst_case {
            let designed: Vec<String> = file.plant.design.keys().cloned().collect();
            let output = matches!(objective, Some(Objective::Output { .. }));
            wc.check(&designed, file.controller.is_some(), output)?;
        }
        // Rows over worst-case parameters belong to the fault searches, which check them.
        let faults: Vec<&str> = file
            .worst_case
            .iter()
            .flat_map(|wc| wc.parameters.keys().map(String::as_str))
            .collect();
        let names: Vec<&str> = space.vars.iter().map(|v| v.name.as_str()).collect();
        let (fault_rows, design_rows): (Vec<_>, Vec<_>) = file
            .linear_constraints
            .iter()
            .cloned()
            .partition(|s| !faults.is_empty() && s.only_in(&faults));
        let fault_rows = resolve(&fault_rows, &faults)?;
        let linear_constraints = resolve(&design_rows, &names)?;
        let budgets = (file.l1_constraints.iter().enumerate())
            .map(|(i, spec)| spec.load(i, base))
            .collect::<Result<Vec<_>, String>>()?;
        let (fault_budgets, design_budgets): (Vec<_>, Vec<_>) =
            (budgets.into_iter()).partition(|b| !faults.is_empty() && b.only_in(&faults));
        let resolve_all = |budgets: &[super::l1_constraint::L1Rows], names: &[&str]| {
            budgets
                .iter()
                .map(|b| b.resolve(names))
                .collect::<Result<Vec<_>, String>>()
        };
        let fault_budgets = resolve_all(&fault_budgets, &faults)?;
        let l1_constraints = resolve_all(&design_budgets, &names)?;
        Ok(Problem {
            path: path.to_path_buf(),
            fmu: base.join(&file.plant.fmu),
            sha256: Sha256::digest(text.as_bytes())
                .iter()
                .map(|b| format!("{b:02x}"))
                .collect(),
            source: text.to_owned(),
            controller,
            space,
            scenarios,
            objective,
            objective_scale,
            lti,
            variants,
            frozen_states: file.plant.frozen_states,
            interface: InterfaceRequest {
                interface: file.plant.interface.map(|i| match i {
                    InterfaceName::Cs => Kind::CoSimulation,
                    InterfaceName::Me => Kind::ModelExchange,
                }),
                solver: file.plant.solver.unwrap_or(Method::Tsit45),
                tolerance: file.plant.tolerance,
                time_base: file.plant.time_base,
            },
            options: file.options,
            sweep,
            worst_case: file.worst_case,
            linear_constraints,
            l1_constraints,
            fault_rows,
            fault_budgets,
        })
    }

    /// Replaces the bound of the frequency-domain or stability constraint `name` (a
    /// norm bound must be positive).
    pub fn set_bound(&mut self, name: &str, value: f64) -> Result<(), String> {
        let k = self.lti.iter_mut().find(|k| k.name == name).ok_or_else(|| {
            format!("--bound: no [[abscissa]], [[hinf]], [[h2]] or [[variance]] named '{name}'")
        })?;
        if !value.is_finite() || (k.kind != super::LtiKind::Abscissa && value <= 0.0) {
            return Err(format!("--bound: '{name}' cannot have the bound {value}"));
        }
        k.bound = value;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OK: &str = r#"
[plant]
fmu = "lag.fmu"
start_values = { k = 1.0 }
variants = { slow = { tau = 2.0 } }
linearized = ["slow"]

[controller]
controls = ["u"]
regulated = ["y"]
measured = ["y"]
ki = [[1.0]]
kx = [[0.0]]
fixed = ["kx[1,1]"]
bounds = { "ki[1,1]" = [0.0, 10.0] }

[[scenario]]
name = "step"
variant = "slow"
stop_time = 4.0
step = 0.05
references = { y = { kind = "step", amplitude = 1.0 } }

[[scenario.envelope]]
signal = "y"
upper = [[0.0, 1.1]]
lower = [[2.0, 0.9]]
scale = 2.0

[[scenario.envelope]]
signal = "rate(u)"
hard = true
upper = [[0.0, 5.0]]
"#;

    fn parse(text: &str) -> Result<Problem, String> {
        Problem::parse(Path::new("dir/p.toml"), text)
    }

    #[test]
    fn a_complete_problem_parses() {
        let p = parse(OK).unwrap();
        assert_eq!(p.fmu, Path::new("dir/lag.fmu"));
        assert_eq!(p.space.names(), ["ki[1,1]"]);
        let s = &p.scenarios[0];
        assert_eq!(s.variant, "slow");
        assert!(s.linearized);
        assert_eq!(s.setup.start_values.len(), 2);
        let e = &s.envelopes[0];
        assert_eq!(
            (e.upper_at(1.0), e.lower_at(1.0), e.lower_at(2.5)),
            (2.2, f64::NEG_INFINITY, 1.8)
        );
        assert!(s.envelopes[1].signal.rate && s.envelopes[1].hard);
        assert_eq!(p.sha256.len(), 64);
    }

    #[test]
    fn start_values_of_every_type_reach_the_scenarios_as_written() {
        let typed = OK.replace(
            "variants = { slow = { tau = 2.0 } }",
            "variants = { slow = { tau = 2.0, mode = \"Double\", enable = false, n = 3 } }",
        );
        assert_ne!(typed, OK);
        let p = parse(&typed).unwrap();
        let values: Vec<(&str, &str)> = p.scenarios[0]
            .setup
            .start_values
            .iter()
            .map(|v| (v.name.as_str(), v.value.as_str()))
            .collect();
        for pair in [("tau", "2"), ("mode", "Double"), ("enable", "false"), ("n", "3")] {
            assert!(values.contains(&pair), "{pair:?} in {values:?}");
        }
        let designed = typed
            .replace(
                "linearized = [\"slow\"]",
                "linearized = [\"slow\"]\ndesign = { mode = [0.0, 1.0] }",
            )
            .replace(
                "start_values = { k = 1.0 }",
                "start_values = { k = 1.0, mode = \"Double\" }",
            );
        let e = parse(&designed).unwrap_err();
        assert!(
            e.contains("plant.design.mode") && e.contains("not a number"),
            "{e}"
        );
    }

    #[test]
    fn frequency_constraints_are_validated_with_the_problem() {
        let extra = "\n[[abscissa]]\nbound = -0.5\nhard = true\nvariants = [\"nominal\", \"slow\"]\n\n[[hinf]]\nname = \"robust\"\nloop = \"input\"\ntransfer = \"T\"\nband = [10.0, inf]\nbound = 0.5\n";
        let p = parse(&format!("{OK}{extra}")).unwrap();
        assert_eq!(p.lti.len(), 2);
        assert_eq!(
            (p.lti[0].name.as_str(), p.lti[0].variants.len()),
            ("abscissa 1", 2)
        );
        assert_eq!(
            p.variants["slow"].len(),
            2,
            "the plant's start values and the variant's"
        );
        let twice = format!("{OK}{extra}\n[[h2]]\nname = \"robust\"\nfrom = [\"u\"]\nto = [\"y\"]\n");
        assert!(
            parse(&twice)
                .unwrap_err()
                .contains("h2 'robust': the name is used twice")
        );
        let unknown = extra.replace("\"slow\"", "\"fast\"");
        assert!(
            parse(&format!("{OK}{unknown}"))
                .unwrap_err()
                .contains("no plant variant 'fast'")
        );
        let only = format!("{}{extra}", &OK[..OK.find("[[scenario]]").unwrap()]);
        assert!(
            parse(&only).unwrap().scenarios.is_empty(),
            "constraints alone make a problem"
        );
        let none = &OK[..OK.find("[[scenario]]").unwrap()];
        assert!(parse(none).unwrap_err().contains("nothing to design for"));
    }

    #[test]
    fn errors_name_the_key_and_line() {
        let e = parse(&OK.replace("variant = \"slow\"", "variant = \"fast\"")).unwrap_err();
        assert!(
            e.contains("line 19, column 11") && e.contains("no plant variant 'fast'"),
            "{e}"
        );
        let e = parse(&OK.replace("signal = \"rate(u)\"", "signal = \"rate(y)\"")).unwrap_err();
        assert!(
            e.contains("line 31") && e.contains("rate() applies to controls"),
            "{e}"
        );
        let e = parse(&OK.replace("\"ki[1,1]\" = [0.0, 10.0]", "\"ki[1,2]\" = [0.0, 10.0]")).unwrap_err();
        assert!(
            e.contains("controller.bounds.\"ki[1,2]\"") && e.contains("no design variable"),
            "{e}"
        );
        let e = parse(&OK.replace("stop_time = 4.0", "stop_tme = 4.0")).unwrap_err();
        assert!(e.contains("line") && e.contains("stop_tme"), "{e}");
        let e = parse(&OK.replace("[0.0, 10.0]", "[2.0, 10.0]")).unwrap_err();
        assert!(e.contains("outside its bounds"), "{e}");
    }
}
