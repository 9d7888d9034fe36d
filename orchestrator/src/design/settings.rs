//! `[options]`: the settings of Algorithm 1 (seed 002) and of the sensitivities and
//! tangent pieces it reads, all with defaults.

use serde::Deserialize;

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
    /// How delta follows a step accepted at full length: `"halve"` always halves it;
    /// `"ratio"` divides it by 10 where the progress made is at least 3/4 of the
    /// tangent model's prediction (the model is trusted), and halves it otherwise;
    /// `"auto"` (the default) is `"ratio"` with a first step of [`AUTO_INITIAL_STEP`]
    /// when the objective is a violation, `"halve"` when it is smooth (see
    /// [`Options::trust_rule`]).
    pub trust: Trust,
    /// If given, the first tangent step of a new run is about this fraction of
    /// `1 + |kappa|` long: delta is lowered from `delta` (by tangent programs only, with
    /// no simulation) until the step is that long or stops growing.
    pub initial_step: Option<f64>,
    /// Stop when the tangent step is shorter than `step_tolerance * (1 + |kappa|)`.
    pub step_tolerance: f64,
    /// Stop when the predicted decrease is smaller than this.
    pub model_tolerance: f64,
    /// Stop (`Converged`) when a run with a smooth objective, feasible over its last
    /// [`OBJECTIVE_WINDOW`] iterations, lowered the objective by less than
    /// `objective_tolerance * (1 + |f|)` over them: seed 001's test on the objective's
    /// change over successive iterations. 0 turns the test off.
    pub objective_tolerance: f64,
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
    /// The maximum violation at which a design counts as done for `result.json`'s
    /// `simulations_to_target` (the simulations spent to reach it); by default the final
    /// one. The search goes on past it: this measures, it does not stop.
    pub target_violation: Option<f64>,
    /// The stages run in order, each starting from the previous one's result:
    /// `"linear"` (the FMU's linearization per variant) and `"nonlinear"` (the FMU).
    pub stages: Vec<Stage>,
}

/// The iterations over which [`Options::objective_tolerance`] measures the objective's
/// change.
pub const OBJECTIVE_WINDOW: usize = 10;

/// How the quadratic weight follows a step accepted at full length.
#[derive(Clone, Copy, Debug, Deserialize, serde::Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Trust {
    Halve,
    Ratio,
    /// `Ratio` for a violation objective, `Halve` for a smooth one.
    Auto,
}

/// The first step of a run with a violation objective under `trust = "auto"`, as a
/// fraction of `1 + |kappa|` (see [`Options::initial_step`]).
pub const AUTO_INITIAL_STEP: f64 = 0.3;

impl Options {
    /// The trust rule and first step of a run whose objective is smooth or a violation.
    /// Under `"auto"`, a violation objective gets `"ratio"` and a first step of
    /// [`AUTO_INITIAL_STEP`] (unless `initial_step` is given): there `delta` is only a
    /// trust weight, and longer steps save simulations on every bundled problem. A
    /// smooth objective gets `"halve"`: there `delta` is also the curvature the tangent
    /// program assumes, and longer steps move the run to other local optima.
    pub fn trust_rule(&self, smooth: bool) -> (Trust, Option<f64>) {
        match self.trust {
            Trust::Auto if smooth => (Trust::Halve, self.initial_step),
            Trust::Auto => (Trust::Ratio, self.initial_step.or(Some(AUTO_INITIAL_STEP))),
            rule => (rule, self.initial_step),
        }
    }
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
            trust: Trust::Auto,
            initial_step: None,
            step_tolerance: 1e-8,
            model_tolerance: 1e-12,
            objective_tolerance: 1e-9,
            central_differences: false,
            samples_per_envelope: 12,
            peaks_per_band: 8,
            modes_per_abscissa: 4,
            metric: Metric::Identity,
            target_violation: None,
            stages: vec![Stage::Nonlinear],
        }
    }
}
