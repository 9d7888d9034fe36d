//! `fmusyn design` and `fmusyn check`.

use anyhow::{Result, anyhow, bail};
use indicatif::{ProgressBar, ProgressStyle};
use orchestrator::design::{Checkpoint, Evaluator, Problem, Status, optimize, report};
use orchestrator::fmu::Fmu;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// How a design run reports and where it resumes.
pub struct DesignArgs<'a> {
    pub problem: &'a Path,
    pub out: &'a Path,
    pub threads: Option<usize>,
    pub quiet: bool,
    pub json: bool,
    pub resume: bool,
    pub max_iterations: Option<usize>,
}

fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        b = b.num_threads(n);
    }
    b.build()
        .map_err(|e| anyhow!("cannot start the thread pool: {e}"))
}

fn checkpoint_path(out: &Path) -> std::path::PathBuf {
    out.join("checkpoint.json")
}

/// Runs the design loop and writes its report into `out`.
pub fn design(a: DesignArgs) -> Result<()> {
    let mut problem = Problem::load(a.problem).map_err(|e| anyhow!(e))?;
    if let Some(n) = a.max_iterations {
        problem.options.max_iterations = n;
    }
    let fmu = Fmu::open(&problem.fmu)?;
    let ev = Evaluator::new(&problem, &fmu).map_err(|e| anyhow!("{}: {e}", a.problem.display()))?;
    std::fs::create_dir_all(a.out).map_err(|e| anyhow!("{}: {e}", a.out.display()))?;
    let kappa0 = problem.space.get(&problem.controller);
    let from = if a.resume {
        let path = checkpoint_path(a.out);
        let text = std::fs::read_to_string(&path).map_err(|e| anyhow!("{}: {e}", path.display()))?;
        let saved: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| anyhow!("{}: {e}", path.display()))?;
        if saved["problem_sha256"] != serde_json::json!(problem.sha256) {
            bail!(
                "{}: the checkpoint belongs to another version of {}",
                path.display(),
                a.problem.display()
            );
        }
        serde_json::from_value::<Checkpoint>(saved["state"].clone())
            .map_err(|e| anyhow!("{}: {e}", path.display()))?
    } else {
        Checkpoint {
            iteration: 0,
            kappa: kappa0.clone(),
            delta: problem.options.delta,
            history: vec![],
        }
    };
    let lower: Vec<f64> = problem.space.vars.iter().map(|v| v.lower).collect();
    let upper: Vec<f64> = problem.space.vars.iter().map(|v| v.upper).collect();
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // A second Ctrl-C ends the process at once.
        let _ = ctrlc::set_handler(move || {
            if stop.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
        });
    }
    let bar = if a.quiet || a.json {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(problem.options.max_iterations as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} {msg}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    let started = Instant::now();
    let sha = problem.sha256.clone();
    let outcome = pool(a.threads)?.install(|| {
        optimize(
            &ev,
            &kappa0,
            from,
            &lower,
            &upper,
            &problem.options,
            &stop,
            |r, _, state| {
                bar.set_position(r.iteration as u64);
                bar.set_message(format!(
                    "f {:.3e}  g {}  max violation {:.3e}  step {:.2e}  sims {}",
                    r.f,
                    r.g.map_or("-".into(), |g| format!("{g:.3e}")),
                    r.max_violation,
                    r.step_norm,
                    r.simulations
                ));
                let saved = serde_json::json!({ "problem_sha256": sha, "state": state });
                if let Err(e) = report::write_atomic(&checkpoint_path(a.out), saved.to_string().as_bytes()) {
                    bar.println(format!("fmusyn: warning: {e}"));
                }
            },
        )
    });
    bar.finish_and_clear();
    let outcome = outcome.map_err(|e| anyhow!("{}: {e}", a.problem.display()))?;
    let wall = started.elapsed().as_secs_f64();
    let result = report::result_json(&problem, &outcome, ev.simulations(), wall);
    report::write_all(a.out, &problem, &outcome, &result).map_err(|e| anyhow!(e))?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&result)?);
    } else if !a.quiet {
        print!("{}", report::table(&report::constraints(&problem, &outcome.best)));
        println!(
            "{:?} after {} iterations, {} simulations, {:.2} s: max violation {:.3e} (start {:.3e}); report in {}",
            outcome.status,
            outcome.iterations,
            ev.simulations(),
            wall,
            outcome.best.max_violation(),
            outcome.initial.max_violation(),
            a.out.display()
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

/// Re-evaluates a design from scratch and prints every constraint.
pub fn check(problem: &Path, design: &Path, json: bool) -> Result<()> {
    let problem = Problem::load(problem).map_err(|e| anyhow!(e))?;
    let kappa = report::read_design(&problem, design).map_err(|e| anyhow!(e))?;
    let fmu = Fmu::open(&problem.fmu)?;
    let ev = Evaluator::new(&problem, &fmu).map_err(|e| anyhow!("{}: {e}", problem.path.display()))?;
    let point = ev
        .evaluate(&kappa)
        .map_err(|e| anyhow!("{}: {e}", problem.path.display()))?;
    let rows = report::constraints(&problem, &point);
    if json {
        let v = serde_json::json!({
            "f": point.f, "g": point.g, "max_violation": point.max_violation(),
            "feasible": point.g.is_none_or(|g| g <= 0.0), "constraints": rows,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        print!("{}", report::table(&rows));
        println!(
            "f (soft) {:.5e}, g (hard) {}, max violation {:.5e}",
            point.f,
            point.g.map_or("-".into(), |g| format!("{g:.5e}")),
            point.max_violation()
        );
    }
    Ok(())
}
