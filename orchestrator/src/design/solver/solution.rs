//! What a run of Algorithm 1 gives and leaves behind: its status, history, failed trials,
//! timing, and the checkpoint it resumes from.

use super::error::InvalidCheckpoint;

/// Why the run ended. Not converging is an outcome, not an error.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Every constraint is met.
    Solved,
    /// The tangent step vanished: a stationary point of the violation.
    Stationary,
    /// Feasible, with a smooth objective that stopped falling: less than
    /// `objective_tolerance` (relative) over the last `OBJECTIVE_WINDOW` iterations.
    Converged,
    /// No step gives sufficient decrease, even with a tighter trust weight.
    LineSearchFailed,
    MaxIterations,
    Interrupted,
}

/// One row of the convergence history.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Record {
    pub iteration: usize,
    pub f: f64,
    pub g: Option<f64>,
    pub max_violation: f64,
    pub step_norm: f64,
    pub xi: f64,
    pub delta: f64,
    pub simulations: usize,
    pub time_s: f64,
}

/// A line-search trial whose evaluation failed (an FMU error, NaN, a crashed or timed-out
/// isolated worker); the line search backtracked past it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrialFailure {
    /// The iteration the trial belonged to (1 for the first step).
    pub iteration: usize,
    /// The trial's step fraction.
    pub xi: f64,
    pub error: String,
}

/// Where the wall time of a run went.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Timing {
    /// Simulations (responses, sensitivities, line-search trials).
    pub simulation_s: f64,
    /// Tangent programs.
    pub qp_s: f64,
    pub total_s: f64,
}

/// The outcome of a run.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct Outcome<P> {
    pub status: Status,
    pub initial: P,
    pub best: P,
    pub history: Vec<Record>,
    /// Every failed line-search trial, in order.
    pub failures: Vec<TrialFailure>,
    pub iterations: usize,
    pub timing: Timing,
}

impl<P> Outcome<P> {
    /// The first row of the history whose maximum violation is at most `target`: its
    /// iteration and the simulations spent up to it.
    pub fn simulations_to(&self, target: f64) -> Option<(usize, usize)> {
        (self.history.iter())
            .find(|r| r.max_violation <= target)
            .map(|r| (r.iteration, r.simulations))
    }
}

/// The state the iteration continues from: the start of a run, or a checkpoint.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Checkpoint {
    pub iteration: usize,
    pub kappa: Vec<f64>,
    pub delta: f64,
    pub history: Vec<Record>,
    /// The BFGS metric `B` (row-major), empty unless `metric = "bfgs"`.
    #[serde(default)]
    pub metric: Vec<f64>,
    /// The failed line-search trials so far.
    #[serde(default)]
    pub failures: Vec<TrialFailure>,
}

impl Checkpoint {
    /// Checks a state read back from a file against a problem with `q` design variables:
    /// every length, and every number finite.
    pub fn validate(&self, q: usize) -> Result<(), InvalidCheckpoint> {
        if self.kappa.len() != q {
            return Err(InvalidCheckpoint(format!(
                "the design has {} values; the problem has {q} design variables",
                self.kappa.len()
            )));
        }
        if let Some(v) = self.kappa.iter().find(|v| !v.is_finite()) {
            return Err(InvalidCheckpoint(format!(
                "the design has the value {v}, which is not finite"
            )));
        }
        if !(self.delta.is_finite() && self.delta > 0.0) {
            return Err(InvalidCheckpoint(format!(
                "the trust weight {} is not a positive number",
                self.delta
            )));
        }
        if !(self.metric.is_empty() || self.metric.len() == q * q) {
            return Err(InvalidCheckpoint(format!(
                "the metric has {} entries, not {} ({q} x {q})",
                self.metric.len(),
                q * q
            )));
        }
        if self.metric.iter().any(|v| !v.is_finite()) {
            return Err(InvalidCheckpoint(
                "the metric has a value that is not finite".into(),
            ));
        }
        // A started run has its row 0 and one row per iteration; a new one has none.
        let fresh = self.history.is_empty() && self.iteration == 0;
        if !fresh && self.history.len() != self.iteration + 1 {
            return Err(InvalidCheckpoint(format!(
                "{} history rows for {} iterations",
                self.history.len(),
                self.iteration
            )));
        }
        if let Some(r) = self
            .history
            .iter()
            .find(|r| !(r.f.is_finite() && r.max_violation.is_finite()))
        {
            return Err(InvalidCheckpoint(format!(
                "history row {} has a value that is not finite",
                r.iteration
            )));
        }
        Ok(())
    }

    /// The state of a new run from `kappa` with trust weight `delta`.
    pub fn start(kappa: Vec<f64>, delta: f64) -> Self {
        Checkpoint {
            iteration: 0,
            kappa,
            delta,
            history: vec![],
            metric: vec![],
            failures: vec![],
        }
    }
}
