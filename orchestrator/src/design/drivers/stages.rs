//! A design run through the problem's stages (`options.stages`: the linear stage on the
//! FMU's linearization, then the nonlinear one on the FMU), each from the previous one's
//! result, with a checkpoint of the latest accepted iterate (at most a tenth of a second
//! old) so that a run cut short resumes where it was.

use super::error::DriverError;
use crate::design::eval::optimize::feasible_set;
use crate::design::eval::point::Point;
use crate::design::eval::runner::Backend;
use crate::design::eval::{EvalError, Evaluator};
use crate::design::problem::Problem;
use crate::design::report::CurvePair;
use crate::design::settings::Stage;
use crate::design::solver::error::InvalidCheckpoint;
use crate::design::solver::function::Evaluated;
use crate::design::solver::optimizer::Optimizer;
use crate::design::solver::solution::{Checkpoint, Outcome, Record, Status, Timing, TrialFailure};
use crate::files::{Replacer, write_atomic};
use crate::fmu::Fmu;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// What `checkpoint.json` holds: the stage, its state, and the rows of finished stages.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct StagedCheckpoint {
    pub problem_sha256: String,
    pub fmu_sha256: String,
    /// The stage the state belongs to (0-based).
    pub stage: usize,
    pub state: Checkpoint,
    /// The history rows of the finished stages.
    pub finished: Vec<(Stage, Record)>,
    /// One summary per finished stage (as in `result.json`'s `stages`).
    pub stages: Vec<serde_json::Value>,
}

impl StagedCheckpoint {
    /// The state of a new run of `problem` on the FMU whose bytes hash to `fmu_sha256`.
    pub fn start(problem: &Problem, fmu_sha256: &str) -> Self {
        StagedCheckpoint {
            problem_sha256: problem.sha256.clone(),
            fmu_sha256: fmu_sha256.to_owned(),
            stage: 0,
            state: Checkpoint::start(problem.space.get(&problem.controller), problem.options.delta),
            finished: vec![],
            stages: vec![],
        }
    }

    /// Checks a checkpoint read back from a file against the problem it resumes.
    pub fn validate(&self, problem: &Problem) -> Result<(), InvalidCheckpoint> {
        let stages = problem.options.stages.len();
        if self.stage > stages {
            return Err(InvalidCheckpoint(format!(
                "stage {} of a problem with {stages} stages",
                self.stage + 1
            )));
        }
        if self.stages.len() != self.stage {
            return Err(InvalidCheckpoint(format!(
                "{} stage summaries for {} finished stages",
                self.stages.len(),
                self.stage
            )));
        }
        self.state.validate(problem.space.vars.len())
    }

    /// Simulations of every finished stage.
    pub fn simulations(&self) -> usize {
        (self.stages.iter())
            .filter_map(|s| s["simulations"].as_u64())
            .sum::<u64>() as usize
    }
}

/// How a stage ended: its entry of `result.json`'s `stages`.
#[derive(Clone, Debug, serde::Serialize)]
pub struct StageSummary {
    pub stage: Stage,
    pub status: Status,
    pub iterations: usize,
    pub simulations: usize,
    pub wall_time_s: f64,
    pub timing: Timing,
    pub max_violation: f64,
    pub failed_trials: usize,
    /// Isolated worker processes started and lost.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub workers: Option<WorkerCounts>,
}

/// Isolated worker processes started and lost (crashed, or killed after the timeout).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct WorkerCounts {
    pub started: usize,
    pub lost: usize,
}

/// What a staged run tells its caller as it goes.
pub trait StageProgress {
    /// A stage begins.
    fn stage_started(&mut self, stage: Stage);
    /// An accepted iterate (and the start) of the running stage, with the trials that
    /// failed since the last call.
    fn iterate(&mut self, record: &Record, point: &Point, failed: &[TrialFailure]);
    /// A stage ended; `summary` is its entry of `result.json`'s `stages`.
    fn stage_finished(&mut self, summary: &StageSummary, failed: &[TrialFailure]);
    /// Something went wrong that does not end the run (a checkpoint not written).
    fn warn(&mut self, message: &str);
}

/// The last stage run, with its frequency-domain curves and the evaluators of every
/// stage (their FMU instances live until the caller drops them).
pub struct StagedOutcome<'a> {
    pub stage: Stage,
    pub outcome: Outcome<Point>,
    pub curves: Vec<CurvePair>,
    pub checkpoint: StagedCheckpoint,
    pub evaluators: Vec<Evaluator<'a>>,
}

/// The frequency-domain plots' data at the start and at the result.
pub fn curve_pairs(ev: &Evaluator, initial: &[f64], best: &[f64]) -> Result<Vec<CurvePair>, EvalError> {
    Ok(ev
        .lti_curves(initial)?
        .into_iter()
        .zip(ev.lti_curves(best)?)
        .map(|((name, variant, initial), (_, _, last))| CurvePair {
            name,
            variant,
            initial,
            last,
        })
        .collect())
}

/// Runs the stages of `problem` from `saved` (a new run's or a checkpoint's), replacing
/// `checkpoint` with the latest accepted iterate at most every [`Replacer::INTERVAL`]
/// while a stage runs, and whenever its run ends (synced then); a stop ends the run after
/// the current iteration. `None` if every stage was finished already.
pub fn run_stages<'a>(
    problem: &'a Problem,
    fmu: &'a Fmu,
    backend: &Backend,
    mut saved: StagedCheckpoint,
    checkpoint: &Path,
    stop: &AtomicBool,
    progress: &mut impl StageProgress,
) -> Result<Option<StagedOutcome<'a>>, DriverError> {
    let optimizer = Optimizer {
        options: &problem.options,
        set: feasible_set(problem),
    };
    let kappa0 = problem.space.get(&problem.controller);
    let mut evaluators = Vec::new();
    let mut last = None;
    for (k, &stage) in problem.options.stages.iter().enumerate().skip(saved.stage) {
        let t0 = Instant::now();
        let ev = backend.evaluator(problem, fmu, stage == Stage::Linear)?;
        progress.stage_started(stage);
        let from = saved.state.clone();
        let mut reported = from.failures.len();
        // Replaced at most ten times a second and synced now and then while the run goes;
        // written and synced whatever way it ends.
        let mut replacer = Replacer::new();
        let write = |saved: &StagedCheckpoint, replacer: Option<&mut Replacer>| {
            let written = serde_json::to_vec(saved)
                .map_err(|e| e.to_string())
                .and_then(|b| match replacer {
                    None => write_atomic(checkpoint, &b),
                    Some(r) => r.write(checkpoint, &b),
                });
            written.err()
        };
        let outcome = optimizer.run(&ev, &kappa0, from, stop, |r, point, state| {
            progress.iterate(r, point, &state.failures[reported..]);
            reported = state.failures.len();
            saved.stage = k;
            saved.state = state;
            if replacer.due()
                && let Some(e) = write(&saved, Some(&mut replacer))
            {
                progress.warn(&e);
            }
        });
        if let Some(e) = write(&saved, None) {
            progress.warn(&e);
        }
        let outcome = outcome?;
        let summary = StageSummary {
            stage,
            status: outcome.status,
            iterations: outcome.iterations,
            simulations: ev.simulations(),
            wall_time_s: t0.elapsed().as_secs_f64(),
            timing: outcome.timing,
            max_violation: outcome.best.max_violation(),
            failed_trials: outcome.failures.len(),
            workers: ev.workers().map(|(started, lost)| WorkerCounts { started, lost }),
        };
        progress.stage_finished(
            &summary,
            &outcome.failures[reported.min(outcome.failures.len())..],
        );
        let summary = serde_json::to_value(&summary).expect("a summary of numbers and names serializes");
        saved.stages.push(summary);
        saved
            .finished
            .extend(outcome.history.iter().cloned().map(|r| (stage, r)));
        saved.stage = k + 1;
        saved.state = Checkpoint::start(outcome.best.kappa.clone(), problem.options.delta);
        let interrupted = outcome.status == Status::Interrupted;
        let curves = curve_pairs(&ev, &outcome.initial.kappa, &outcome.best.kappa)?;
        evaluators.push(ev);
        last = Some((stage, outcome, curves));
        if interrupted {
            break;
        }
    }
    Ok(last.map(|(stage, outcome, curves)| StagedOutcome {
        stage,
        outcome,
        curves,
        checkpoint: saved,
        evaluators,
    }))
}
