//! `fmusyn design` and `fmusyn check`.

use super::{IsolationArgs, RunArgs, stop_flag, thread_pool};
use anyhow::{Result, anyhow, bail};
use indicatif::{ProgressBar, ProgressStyle};
use orchestrator::design::{
    Checkpoint, Evaluator, Problem, Record, Round, Stage, Status, TrialFailure, design_worst_case, optimize,
    report,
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

/// What `checkpoint.json` holds: the stage, its state, and the rows of finished stages.
#[derive(serde::Serialize, serde::Deserialize)]
struct Saved {
    problem_sha256: String,
    fmu_sha256: String,
    stage: usize,
    state: Checkpoint,
    finished: Vec<(Stage, Record)>,
    stages: Vec<serde_json::Value>,
}

/// What `checkpoint.json` holds for a worst-case run: every finished round.
#[derive(serde::Serialize, serde::Deserialize)]
struct SavedRounds {
    problem_sha256: String,
    fmu_sha256: String,
    rounds: Vec<Round>,
}

/// Checks a design checkpoint against the problem it is resumed on.
fn validate(s: &Saved, problem: &Problem) -> Result<(), String> {
    let stages = problem.options.stages.len();
    if s.stage > stages {
        return Err(format!("stage {} of a problem with {stages} stages", s.stage + 1));
    }
    if s.stages.len() != s.stage {
        return Err(format!(
            "{} stage summaries for {} finished stages",
            s.stages.len(),
            s.stage
        ));
    }
    s.state.validate(problem.space.vars.len())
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

/// The frequency-domain plots' data at the start and at the result.
fn curve_pairs(ev: &Evaluator, initial: &[f64], best: &[f64]) -> Result<Vec<report::CurvePair>, String> {
    Ok(ev
        .lti_curves(initial)?
        .into_iter()
        .zip(ev.lti_curves(best)?)
        .map(|((name, variant, initial), (_, _, last))| report::CurvePair {
            name,
            variant,
            initial,
            last,
        })
        .collect())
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
    let at = |e: String| anyhow!("{}: {e}", a.problem.display());
    if problem.worst_case.is_some() {
        return worst_case(&a, &problem, &fmu, &fmu_sha256);
    }
    let checkpoint = a.out.join("checkpoint.json");
    let kappa0 = problem.space.get(&problem.controller);
    let mut saved = if a.resume {
        let text = orchestrator::files::read_text(&checkpoint).map_err(|e| anyhow!(e))?;
        let mut s: Saved =
            serde_json::from_str(&text).map_err(|e| anyhow!("{}: {e}", checkpoint.display()))?;
        validate(&s, &problem).map_err(|e| anyhow!("{}: {e}", checkpoint.display()))?;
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
        Saved {
            problem_sha256: problem.sha256.clone(),
            fmu_sha256: fmu_sha256.clone(),
            stage: 0,
            state: Checkpoint::start(kappa0.clone(), problem.options.delta),
            finished: vec![],
            stages: vec![],
        }
    };
    let lower: Vec<f64> = problem.space.vars.iter().map(|v| v.lower).collect();
    let upper: Vec<f64> = problem.space.vars.iter().map(|v| v.upper).collect();
    let partial = arm_rescue(a.out, &problem, &saved.state.kappa);
    // Kept until the results are written: freeing their FMU instances may crash.
    let mut evaluators = Vec::new();
    let stop = stop_flag();
    let started = Instant::now();
    let threads = thread_pool(a.run.threads)?;
    let stages = problem.options.stages.clone();
    let mut last = None;
    for (k, &stage) in stages.iter().enumerate().skip(saved.stage) {
        let t0 = Instant::now();
        let ev = Evaluator::build(
            &problem,
            &fmu,
            stage == Stage::Linear,
            a.run.isolation.isolation()?,
        )
        .map_err(at)?;
        let bar = if a.run.quiet || a.json {
            ProgressBar::hidden()
        } else {
            ProgressBar::new(problem.options.max_iterations as u64)
        };
        let template = format!(
            "{} {{elapsed_precise}} [{{bar:30}}] {{pos}}/{{len}} {{msg}}",
            stage_name(stage)
        );
        bar.set_style(
            ProgressStyle::with_template(&template)
                .expect("valid template")
                .progress_chars("=> "),
        );
        let from = saved.state.clone();
        let mut reported = from.failures.len();
        let outcome = threads
            .install(|| {
                optimize(
                    &ev,
                    &kappa0,
                    from,
                    &lower,
                    &upper,
                    &problem.options,
                    &stop,
                    |r, point, state| {
                        *partial.lock().unwrap_or_else(|e| e.into_inner()) =
                            rescued(&problem, &point.kappa, Some(r.max_violation), r.iteration);
                        bar.set_position(r.iteration as u64);
                        bar.set_message(format!(
                            "max violation {:.3e}  f {:.3e}  g {}  step {:.2e}  sims {}",
                            r.max_violation,
                            r.f,
                            r.g.map_or("-".into(), |g| format!("{g:.3e}")),
                            r.step_norm,
                            r.simulations
                        ));
                        for f in &state.failures[reported..] {
                            say(&bar, &failure_line(f));
                        }
                        reported = state.failures.len();
                        saved.stage = k;
                        saved.state = state.clone();
                        if let Err(e) = serde_json::to_vec(&saved)
                            .map_err(|e| e.to_string())
                            .and_then(|b| report::write_atomic(&checkpoint, &b))
                        {
                            say(&bar, &format!("fmusyn: warning: {e}"));
                        }
                    },
                )
            })
            .map_err(at)?;
        bar.finish_and_clear();
        for f in outcome.failures.iter().skip(reported) {
            say(&bar, &failure_line(f));
        }
        let mut summary = json!({
            "stage": stage, "status": outcome.status, "iterations": outcome.iterations,
            "simulations": ev.simulations(), "wall_time_s": t0.elapsed().as_secs_f64(), "timing": outcome.timing,
            "max_violation": outcome.best.max_violation(), "failed_trials": outcome.failures.len(),
        });
        if let Some((started, lost)) = ev.workers() {
            summary["workers"] = json!({ "started": started, "lost": lost });
        }
        if !a.run.quiet && !a.json {
            outln!(
                "{} stage: {:?} after {} iterations, {} simulations, {:.2} s, max violation {:.3e}",
                stage_name(stage),
                outcome.status,
                outcome.iterations,
                ev.simulations(),
                t0.elapsed().as_secs_f64(),
                outcome.best.max_violation()
            );
        }
        saved.stages.push(summary);
        saved
            .finished
            .extend(outcome.history.iter().cloned().map(|r| (stage, r)));
        saved.stage = k + 1;
        saved.state = Checkpoint::start(outcome.best.kappa.clone(), problem.options.delta);
        let interrupted = outcome.status == Status::Interrupted;
        let curves = curve_pairs(&ev, &outcome.initial.kappa, &outcome.best.kappa).map_err(at)?;
        evaluators.push(ev);
        last = Some((stage, outcome, curves));
        if interrupted {
            break;
        }
    }
    let Some((stage, outcome, curves)) = last else {
        bail!(
            "{}: every stage of the checkpoint is finished already",
            checkpoint.display()
        );
    };
    let simulations: u64 = saved
        .stages
        .iter()
        .filter_map(|s| s["simulations"].as_u64())
        .sum();
    let mut result = report::result_json(
        &problem,
        &outcome,
        simulations as usize,
        started.elapsed().as_secs_f64(),
    );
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
    let at = |e: String| anyhow!("{}: {e}", a.problem.display());
    let checkpoint = a.out.join("checkpoint.json");
    let rounds = if a.resume {
        let text = orchestrator::files::read_text(&checkpoint).map_err(|e| anyhow!(e))?;
        let s: SavedRounds = serde_json::from_str(&text).map_err(|e| {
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
    let mut saved = SavedRounds {
        problem_sha256: problem.sha256.clone(),
        fmu_sha256: fmu_sha256.to_string(),
        rounds,
    };
    let wc = problem.worst_case.as_ref().expect("checked by the caller");
    let names: Vec<&String> = wc.parameters.keys().collect();
    let stop = stop_flag();
    let started = Instant::now();
    let isolation = a.run.isolation.isolation()?;
    let quiet = a.run.quiet || a.json;
    let start = saved
        .rounds
        .last()
        .map_or_else(|| problem.space.get(&problem.controller), |r| r.design.clone());
    let partial = arm_rescue(a.out, problem, &start);
    let done = thread_pool(a.run.threads)?
        .install(|| {
            design_worst_case(problem, fmu, isolation, &stop, saved.rounds.clone(), |r| {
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
    let worst: serde_json::Map<String, serde_json::Value> = names
        .iter()
        .zip(&last.worst)
        .map(|(n, v)| ((*n).clone(), json!(v)))
        .collect();
    let best = done.best_round();
    result["worst_case"] = json!({
        "rounds": done.rounds, "parameters": names, "worst": worst, "gap": last.gap,
        "fault_index": last.e_max, "converged": done.converged, "faults_designed_against": done.faults,
        "best_round": best.round, "best_e_max": best.e_max,
    });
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
    let ev = Evaluator::build(&problem, &fmu, false, isolation.isolation()?)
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
