//! `fmusyn design` and `fmusyn check`.

use super::{IsolationArgs, RunArgs, stop_flag, thread_pool};
use anyhow::{Result, anyhow, bail};
use indicatif::{ProgressBar, ProgressStyle};
use orchestrator::design::Backend;
use orchestrator::design::drivers::stages::{
    StageProgress, StageSummary, StagedCheckpoint, StagedOutcome, run_stages,
};
use orchestrator::design::{
    DriverError, Evaluated, Point, Problem, Record, RoundsCheckpoint, Stage, Status, TrialFailure,
    design_worst_case, report,
};
use orchestrator::fmu::Fmu;
use orchestrator::fmu::foreign;
use serde_json::json;
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// How a design run reports and where it resumes.
pub struct DesignArgs<'a> {
    pub problem: &'a Path,
    pub out: &'a Path,
    pub run: &'a RunArgs,
    pub json: bool,
    pub resume: bool,
    /// Constraint bounds replaced, by name.
    pub bounds: &'a [(String, f64)],
    /// Resume even if the problem file or the FMU changed since the checkpoint.
    pub force: bool,
    /// Where the FMU work runs.
    pub backend: Backend,
}

/// The SHA-256 of a file's bytes, in hex.
fn file_sha256(path: &Path) -> Result<String> {
    use sha2::{Digest, Sha256};
    use std::io::Read;
    let mut bytes = Vec::new();
    orchestrator::files::open_regular(path)
        .map_err(|e| anyhow!("{}: {e}", path.display()))?
        .read_to_end(&mut bytes)
        .map_err(|e| anyhow!("{}: {e}", path.display()))?;
    Ok(Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect())
}

/// Loads `path` with the constraint bounds of `bounds` replaced.
fn load(path: &Path, bounds: &[(String, f64)]) -> Result<Problem> {
    let mut problem = Problem::load(path).map_err(|e| anyhow!(e))?;
    for (name, value) in bounds {
        problem
            .set_bound(name, *value)
            .map_err(|e| anyhow!("{}: {e}", path.display()))?;
    }
    Ok(problem)
}

/// What `result.json` holds if the process ends before the run does (an FMU that calls
/// exit, a second signal): the design the run was at, marked as failed. The returned
/// cell is kept up to date by the run.
fn arm_rescue(out: &Path, problem: &Problem, kappa: &[f64]) -> Arc<Mutex<serde_json::Value>> {
    let partial = Arc::new(Mutex::new(rescued(problem, kappa, None, 0)));
    let (cell, path) = (partial.clone(), out.join("result.json"));
    foreign::set_rescue(move || {
        if let Ok(v) = cell.try_lock() {
            let _ = serde_json::to_vec_pretty(&*v)
                .map_err(|e| e.to_string())
                .and_then(|b| report::write_atomic(&path, &b));
        }
    });
    partial
}

/// The content of a rescued `result.json`.
fn rescued(
    problem: &Problem,
    kappa: &[f64],
    max_violation: Option<f64>,
    iterations: usize,
) -> serde_json::Value {
    json!({
        "status": "Failed",
        "error": "fmusyn ended before the run did (an FMU that ended the process, or a second signal); this is the design the run was at",
        "design": report::design_json(problem, kappa),
        "max_violation": max_violation,
        "iterations": iterations,
        "problem": problem.path.display().to_string(),
        "problem_sha256": problem.sha256,
    })
}

/// Fails unless the problem file and the FMU are those the checkpoint was written for
/// (`saved`: their hashes then), or `--force` is given.
fn unchanged(
    a: &DesignArgs,
    checkpoint: &Path,
    problem: &Problem,
    saved: [&str; 2],
    fmu_sha256: &str,
) -> Result<()> {
    let changed = [
        (saved[0] != problem.sha256, a.problem),
        (saved[1] != fmu_sha256, problem.fmu.as_path()),
    ];
    for (_, file) in changed.iter().filter(|(c, _)| *c) {
        if !a.force {
            bail!(
                "{}: {} changed since the checkpoint was written (--force resumes anyway)",
                checkpoint.display(),
                file.display()
            );
        }
        eprintln!(
            "fmusyn: warning: {} changed since the checkpoint was written; resuming anyway (--force)",
            file.display()
        );
    }
    Ok(())
}

fn stage_name(s: Stage) -> &'static str {
    match s {
        Stage::Linear => "linear",
        Stage::Nonlinear => "nonlinear",
    }
}

/// Prints a line on stderr above the progress bar (which draws nothing, and prints
/// nothing, when stderr is not a terminal).
fn say(bar: &ProgressBar, line: &str) {
    if bar.is_hidden() {
        eprintln!("{line}");
    } else {
        bar.println(line);
    }
}

/// The log line of a failed line-search trial.
fn failure_line(f: &TrialFailure) -> String {
    format!(
        "fmusyn: iteration {}: the trial at step {:.3e} failed, backtracking: {}",
        f.iteration, f.xi, f.error
    )
}

/// What the terminal shows of a staged run: a progress bar per stage, failed trials, a
/// line per finished stage; and the rescued `result.json` kept up to date.
struct Shown<'p> {
    problem: &'p Problem,
    partial: Arc<Mutex<serde_json::Value>>,
    bar: ProgressBar,
    /// No progress bar and no stage lines (`--quiet`, `--json`).
    quiet: bool,
}

impl StageProgress for Shown<'_> {
    fn stage_started(&mut self, stage: Stage) {
        self.bar = if self.quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::new(self.problem.options.max_iterations as u64)
        };
        let template = format!(
            "{} {{elapsed_precise}} [{{bar:30}}] {{pos}}/{{len}} {{msg}}",
            stage_name(stage)
        );
        self.bar.set_style(
            ProgressStyle::with_template(&template)
                .expect("valid template")
                .progress_chars("=> "),
        );
    }

    fn iterate(&mut self, r: &Record, point: &Point, failed: &[TrialFailure]) {
        *self.partial.lock().unwrap_or_else(|e| e.into_inner()) =
            rescued(self.problem, &point.kappa, Some(r.max_violation), r.iteration);
        self.bar.set_position(r.iteration as u64);
        self.bar.set_message(format!(
            "max violation {:.3e}  f {:.3e}  g {}  step {:.2e}  sims {}",
            r.max_violation,
            r.f,
            r.g.map_or("-".into(), |g| format!("{g:.3e}")),
            r.step_norm,
            r.simulations
        ));
        for f in failed {
            say(&self.bar, &failure_line(f));
        }
    }

    fn stage_finished(&mut self, summary: &StageSummary, failed: &[TrialFailure]) {
        self.bar.finish_and_clear();
        for f in failed {
            say(&self.bar, &failure_line(f));
        }
        if !self.quiet {
            outln!(
                "{} stage: {:?} after {} iterations, {} simulations, {:.2} s, max violation {:.3e}",
                stage_name(summary.stage),
                summary.status,
                summary.iterations,
                summary.simulations,
                summary.wall_time_s,
                summary.max_violation
            );
        }
    }

    fn warn(&mut self, message: &str) {
        say(&self.bar, &format!("fmusyn: warning: {message}"));
    }
}

/// Runs the design stages and writes the report into `out`.
pub fn design(a: DesignArgs) -> Result<()> {
    let mut problem = load(a.problem, a.bounds)?;
    if let Some(n) = a.run.max_iterations {
        problem.options.max_iterations = n;
    }
    let _lock = super::out_lock::lock(a.out)?;
    let fmu = Fmu::open(&problem.fmu)?;
    let fmu_sha256 = file_sha256(&problem.fmu)?;
    let at = |e: DriverError| anyhow!("{}: {e}", a.problem.display());
    if problem.worst_case.is_some() {
        return worst_case(&a, &problem, &fmu, &fmu_sha256);
    }
    let checkpoint = a.out.join("checkpoint.json");
    let saved = if a.resume {
        let text = orchestrator::files::read_text(&checkpoint).map_err(|e| anyhow!(e))?;
        let mut s: StagedCheckpoint =
            serde_json::from_str(&text).map_err(|e| anyhow!("{}: {e}", checkpoint.display()))?;
        s.validate(&problem)
            .map_err(|e| anyhow!("{}: {e}", checkpoint.display()))?;
        unchanged(
            &a,
            &checkpoint,
            &problem,
            [&s.problem_sha256, &s.fmu_sha256],
            &fmu_sha256,
        )?;
        // From here on the checkpoint is that of the files as they are (after --force).
        (s.problem_sha256, s.fmu_sha256) = (problem.sha256.clone(), fmu_sha256.clone());
        s
    } else {
        StagedCheckpoint::start(&problem, &fmu_sha256)
    };
    let mut shown = Shown {
        problem: &problem,
        partial: arm_rescue(a.out, &problem, &saved.state.kappa),
        bar: ProgressBar::hidden(),
        quiet: a.run.quiet || a.json,
    };
    let stop = stop_flag();
    let started = Instant::now();
    let staged = thread_pool(a.run.threads)?
        .install(|| run_stages(&problem, &fmu, &a.backend, saved, &checkpoint, &stop, &mut shown))
        .map_err(at)?;
    let Some(StagedOutcome {
        stage,
        outcome,
        curves,
        checkpoint: saved,
        evaluators,
    }) = staged
    else {
        bail!(
            "{}: every stage of the checkpoint is finished already",
            checkpoint.display()
        );
    };
    let simulations = saved.simulations();
    let mut result = report::result_json(&problem, &outcome, simulations, started.elapsed().as_secs_f64());
    result["stage"] = json!(stage);
    result["stages"] = json!(saved.stages);
    report::write_all(a.out, &problem, &outcome, &saved.finished, &result, &curves)
        .map_err(|e| anyhow!(e))?;
    foreign::clear_rescue();
    super::output::flush();
    drop(evaluators);
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&result)?);
    } else if !a.run.quiet {
        out!("{}", report::table(&report::constraints(&problem, &outcome.best)));
        outln!(
            "{:?}: max violation {:.3e} (start {:.3e}), {} simulations, {:.2} s; report in {}",
            outcome.status,
            outcome.best.max_violation(),
            outcome.initial.max_violation(),
            simulations,
            started.elapsed().as_secs_f64(),
            a.out.display()
        );
    }
    if !outcome.failures.is_empty() {
        eprintln!(
            "fmusyn: warning: {} line-search trials failed and were backtracked (failed_trials in {})",
            outcome.failures.len(),
            a.out.join("result.json").display()
        );
    }
    if outcome.status == Status::Interrupted {
        eprintln!(
            "fmusyn: interrupted; the best design so far is in {}",
            a.out.join("result.json").display()
        );
    }
    Ok(())
}

/// A design against the worst case over the `[worst_case]` parameters: every round on a
/// line, the last design's report in `a.out` with the rounds, the worst fault and the gap
/// in `result.json` (`worst_case`).
fn worst_case(a: &DesignArgs, problem: &Problem, fmu: &Fmu, fmu_sha256: &str) -> Result<()> {
    let at = |e: DriverError| anyhow!("{}: {e}", a.problem.display());
    let checkpoint = a.out.join("checkpoint.json");
    let rounds = if a.resume {
        let text = orchestrator::files::read_text(&checkpoint).map_err(|e| anyhow!(e))?;
        let s: RoundsCheckpoint = serde_json::from_str(&text).map_err(|e| {
            anyhow!(
                "{}: not the checkpoint of a worst-case run: {e}",
                checkpoint.display()
            )
        })?;
        unchanged(
            a,
            &checkpoint,
            problem,
            [&s.problem_sha256, &s.fmu_sha256],
            fmu_sha256,
        )?;
        s.rounds
    } else {
        vec![]
    };
    // The checkpoint from here on is that of the files as they are (also after --force).
    let mut saved = RoundsCheckpoint {
        problem_sha256: problem.sha256.clone(),
        fmu_sha256: fmu_sha256.to_string(),
        rounds,
    };
    let wc = problem.worst_case.as_ref().expect("checked by the caller");
    let stop = stop_flag();
    let started = Instant::now();
    let quiet = a.run.quiet || a.json;
    let start = saved
        .rounds
        .last()
        .map_or_else(|| problem.space.get(&problem.controller), |r| r.design.clone());
    let partial = arm_rescue(a.out, problem, &start);
    let done = thread_pool(a.run.threads)?
        .install(|| {
            design_worst_case(problem, fmu, &a.backend, &stop, saved.rounds.clone(), |r| {
                let mut v = rescued(problem, &r.design, None, 0);
                v["worst_case_rounds_finished"] = json!(r.round + 1);
                *partial.lock().unwrap_or_else(|e| e.into_inner()) = v;
                saved.rounds.push(r.clone());
                if let Err(e) = serde_json::to_vec(&saved)
                    .map_err(|e| e.to_string())
                    .and_then(|b| report::write_atomic(&checkpoint, &b))
                {
                    eprintln!("fmusyn: warning: {e}");
                }
                if !quiet {
                    let em = r.e_min.map_or("-".into(), |v| format!("{v:.6e}"));
                    let gap = r.gap.map_or("-".into(), |v| format!("{v:.3e}"));
                    let agree = (r.search.as_ref()).map_or(String::new(), |s| {
                        format!(", {} of {} searches agree", s.within, s.starts)
                    });
                    outln!(
                        "round {}: E_m {em}  E_M {:.6e}  E_d {gap}  ({:.1} s{agree})",
                        r.round,
                        r.e_max,
                        started.elapsed().as_secs_f64()
                    );
                }
            })
        })
        .map_err(at)?;
    let last = done.rounds.last().expect("a round");
    let simulations = done.outcome.history.last().map_or(0, |r| r.simulations);
    let mut result = report::result_json(
        &done.problem,
        &done.outcome,
        simulations,
        started.elapsed().as_secs_f64(),
    );
    result["worst_case"] = done.summary(wc);
    let best = done.best_round();
    let history: Vec<(Stage, Record)> = done
        .outcome
        .history
        .iter()
        .cloned()
        .map(|r| (Stage::Nonlinear, r))
        .collect();
    report::write_all(a.out, &done.problem, &done.outcome, &history, &result, &[]).map_err(|e| anyhow!(e))?;
    foreign::clear_rescue();
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&result)?);
    } else if !a.run.quiet {
        outln!(
            "{}: E_M {:.6e} at the worst fault, E_d {}, {} rounds, {:.1} s; report in {}",
            if done.converged {
                "Converged"
            } else {
                "Not converged"
            },
            last.e_max,
            last.gap.map_or("-".into(), |g| format!("{g:.3e}")),
            done.rounds.len() - 1,
            started.elapsed().as_secs_f64(),
            a.out.display()
        );
        if best.round != last.round {
            outln!(
                "note: round {}'s design has a lower E_M, {:.6e} (worst_case.rounds[{}] in result.json)",
                best.round,
                best.e_max,
                best.round
            );
        }
    }
    if stop.load(std::sync::atomic::Ordering::Relaxed) {
        eprintln!(
            "fmusyn: interrupted; {} finished rounds are in {} (--resume goes on from them)",
            done.rounds.len(),
            checkpoint.display()
        );
    }
    Ok(())
}

/// Re-evaluates a design from scratch on the FMU and prints every constraint.
pub fn check(
    problem: &Path,
    design: &Path,
    bounds: &[(String, f64)],
    json: bool,
    isolation: &IsolationArgs,
) -> Result<()> {
    let problem = load(problem, bounds)?;
    let kappa = report::read_design(&problem, design).map_err(|e| anyhow!(e))?;
    let fmu = Fmu::open(&problem.fmu)?;
    let ev = Backend::of(isolation.isolation()?)
        .evaluator(&problem, &fmu, false)
        .map_err(|e| anyhow!("{}: {e}", problem.path.display()))?;
    let point = ev
        .evaluate(&kappa)
        .map_err(|e| anyhow!("{}: {e}", problem.path.display()))?;
    let rows = report::constraints(&problem, &point);
    if json {
        let v = json!({
            "f": point.f, "g": point.g, "max_violation": point.max_violation(),
            "feasible": point.g.is_none_or(|g| g <= 0.0), "constraints": rows,
        });
        outln!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        out!("{}", report::table(&rows));
        outln!(
            "f (soft) {:.5e}, g (hard) {}, max violation {:.5e}",
            point.f,
            point.g.map_or("-".into(), |g| format!("{g:.5e}")),
            point.max_violation()
        );
    }
    Ok(())
}
