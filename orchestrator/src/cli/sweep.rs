//! `fmusyn sweep`: the designs of a problem's `[sweep]`, every cell from every start, in
//! parallel (each design runs the last of the problem's `options.stages`); then each
//! cell's best design re-checked from scratch on the FMU, a table beside the
//! reference and a plot of the objective against the swept bound.
//!
//! Output directory: `cell-NN/start-K.json` (a `result.json` per design, written as soon
//! as it ends) with its `start-K.csv` history, `cell-NN/best.json`, `sweep.json`, `sweep.csv`, `sweep.md`, `sweep.svg`.

use super::{RunArgs, stop_flag, thread_pool};
use anyhow::{Result, anyhow, bail};
use indicatif::{ProgressBar, ProgressStyle};
use orchestrator::design::{
    Cell, Checkpoint, Evaluator, Optimizer, Problem, Stage, Sweep, feasible_set, report,
};
use orchestrator::fmu::Fmu;
use orchestrator::plot::{SweepSeries, write_sweep_svg};
use rayon::prelude::*;
use serde_json::{Value, json};
use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// What `fmusyn sweep` was asked.
pub struct SweepArgs<'a> {
    pub problem: &'a Path,
    pub out: &'a Path,
    pub run: &'a RunArgs,
    pub resume: bool,
}

/// One design of the sweep, as its `start-K.json` records it.
struct Run {
    start: usize,
    status: String,
    iterations: usize,
    /// The objective in the problem's units (not divided by its scale).
    objective: f64,
    max_violation: f64,
    feasible: bool,
    wall_time_s: f64,
    kappa: Vec<f64>,
    /// Line-search trials whose evaluation failed.
    failed_trials: usize,
}

/// The bounds of `cell` by constraint name.
fn bounds(sweep: &Sweep, cell: &Cell) -> Vec<(String, f64)> {
    let mut b = vec![(sweep.x.name.clone(), cell.x)];
    if let (Some(s), Some(v)) = (&sweep.series, cell.series) {
        b.push((s.name.clone(), v));
    }
    b
}

/// The bounds of `cell` as a JSON object.
fn bounds_json(sweep: &Sweep, cell: &Cell) -> Value {
    Value::Object(
        bounds(sweep, cell)
            .into_iter()
            .map(|(k, v)| (k, json!(v)))
            .collect(),
    )
}

fn cell_dir(out: &Path, index: usize) -> PathBuf {
    out.join(format!("cell-{:02}", index + 1))
}

/// A finished run of an earlier sweep of the same problem file and bounds, for `--resume`.
fn earlier(path: &Path, problem: &Problem, bounds: &Value) -> Option<Run> {
    let v: Value = serde_json::from_str(&orchestrator::files::read_text(path).ok()?).ok()?;
    let finished = v["status"].as_str().is_some_and(|s| s != "interrupted");
    if !finished || v["problem_sha256"] != json!(problem.sha256) || &v["bounds"] != bounds {
        return None;
    }
    Some(Run {
        start: v["start"].as_u64()? as usize,
        status: v["status"].as_str()?.to_owned(),
        iterations: v["iterations"].as_u64()? as usize,
        objective: v["f"].as_f64()? * problem.objective_scale,
        max_violation: v["max_violation"].as_f64()?,
        feasible: v["feasible"].as_bool()?,
        wall_time_s: v["wall_time_s"].as_f64()?,
        kappa: report::read_design(problem, path).ok()?,
        failed_trials: v["failed_trials"].as_array().map_or(0, Vec::len),
    })
}

/// Designs `cell` from start `k` and writes its `start-K.json`.
fn design_cell(
    base: &Problem,
    sweep: &Sweep,
    fmu: &Fmu,
    (index, cell, k): (usize, Cell, usize),
    a: &SweepArgs,
    stop: &AtomicBool,
) -> Result<Run, String> {
    let mut problem = base.clone();
    sweep.apply(&mut problem.lti, &cell);
    let bounds = bounds_json(sweep, &cell);
    let dir = cell_dir(a.out, index);
    let path = dir.join(format!("start-{k}.json"));
    if a.resume
        && let Some(run) = earlier(&path, &problem, &bounds)
    {
        return Ok(run);
    }
    let t0 = Instant::now();
    let kappa = sweep.start(&problem.space, &problem.space.get(&problem.controller), k);
    // One stage per design: the last of options.stages.
    let stage = problem.options.stages.last().copied().unwrap_or(Stage::Nonlinear);
    let isolation = a.run.isolation.isolation().map_err(|e| e.to_string())?;
    let ev = Evaluator::build(&problem, fmu, stage == Stage::Linear, isolation)?;
    let from = Checkpoint::start(kappa.clone(), problem.options.delta);
    let optimizer = Optimizer {
        options: &problem.options,
        set: feasible_set(&problem),
    };
    let outcome = optimizer.run(&ev, &kappa, from, stop, |_, _, _| {})?;
    let wall = t0.elapsed().as_secs_f64();
    let mut result = report::result_json(&problem, &outcome, ev.simulations(), wall);
    result["bounds"] = bounds;
    result["start"] = json!(k);
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    report::write_atomic(
        &path,
        &serde_json::to_vec_pretty(&result).map_err(|e| e.to_string())?,
    )?;
    let history: Vec<_> = outcome.history.iter().map(|r| (stage, r.clone())).collect();
    report::write_history(&dir.join(format!("start-{k}.csv")), &history)?;
    Ok(Run {
        start: k,
        status: result["status"].as_str().unwrap_or("?").to_owned(),
        iterations: outcome.iterations,
        objective: outcome.best.f * problem.objective_scale,
        max_violation: outcome.best.max_violation(),
        feasible: outcome.best.g.is_none_or(|g| g <= 0.0),
        wall_time_s: wall,
        kappa: outcome.best.kappa,
        failed_trials: outcome.failures.len(),
    })
}

/// A cell's outcome: its runs, the best feasible one re-checked from scratch.
struct CellResult {
    cell: Cell,
    runs: Vec<Result<Run, String>>,
    /// Index into `runs` and the re-checked maximum violation.
    best: Option<(usize, f64)>,
}

fn best_run(runs: &[Result<Run, String>]) -> Option<usize> {
    runs.iter()
        .enumerate()
        .filter_map(|(i, r)| r.as_ref().ok().filter(|r| r.feasible).map(|r| (i, r.objective)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

/// Runs the sweep of the problem file and writes its report.
pub fn sweep(a: SweepArgs) -> Result<()> {
    let mut base = Problem::load(a.problem).map_err(|e| anyhow!(e))?;
    if let Some(n) = a.run.max_iterations {
        base.options.max_iterations = n;
    }
    let file = a.problem.display().to_string();
    let Some(sweep) = base.sweep.clone() else {
        bail!("{file}: no [sweep] section");
    };
    let objective_name = match &base.objective {
        Some(o) => o.label(),
        None => bail!("{file}: a sweep compares objective values, so it needs an [objective]"),
    };
    let _lock = super::out_lock::lock(a.out)?;
    let fmu = Fmu::open(&base.fmu)?;
    let unit = fmu
        .description()
        .variable(&objective_name)
        .and_then(|v| v.unit.clone());
    let objective_name = match unit {
        Some(u) => format!("{objective_name} ({u})"),
        None => objective_name,
    };
    let cells = sweep.cells();
    let jobs: Vec<(usize, Cell, usize)> = cells
        .iter()
        .enumerate()
        .flat_map(|(i, &c)| (0..sweep.starts).map(move |k| (i, c, k)))
        .collect();
    let stop = stop_flag();
    let bar = if a.run.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(jobs.len() as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("sweep {elapsed_precise} [{bar:30}] {pos}/{len} designs {msg}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    let started = Instant::now();
    let runs: Vec<Result<Run, String>> = thread_pool(a.run.threads)?.install(|| {
        jobs.par_iter()
            .map(|&job| {
                let run = design_cell(&base, &sweep, &fmu, job, &a, &stop);
                bar.inc(1);
                if let Ok(r) = &run {
                    bar.set_message(format!(
                        "last: cell {} start {}: {:.1}",
                        job.0 + 1,
                        job.2,
                        r.objective
                    ));
                }
                run
            })
            .collect()
    });
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let mut runs = runs.into_iter();
    let mut results = Vec::new();
    for (index, &cell) in cells.iter().enumerate() {
        let runs: Vec<_> = runs.by_ref().take(sweep.starts).collect();
        for (k, r) in runs.iter().enumerate() {
            if let Err(e) = r {
                eprintln!("fmusyn: warning: {file}: cell {} start {k}: {e}", index + 1);
            }
        }
        let best = match best_run(&runs) {
            None => None,
            Some(i) => {
                let run = runs[i].as_ref().expect("a feasible run");
                let mut problem = base.clone();
                sweep.apply(&mut problem.lti, &cell);
                let dir = cell_dir(a.out, index);
                std::fs::copy(
                    dir.join(format!("start-{}.json", run.start)),
                    dir.join("best.json"),
                )
                .map_err(|e| anyhow!("{}: {e}", dir.display()))?;
                // From scratch: a new evaluator, so no model of the run is reused.
                let ev = Evaluator::build(&problem, &fmu, false, a.run.isolation.isolation()?)
                    .map_err(|e| anyhow!("{file}: {e}"))?;
                let point = ev.evaluate(&run.kappa).map_err(|e| anyhow!("{file}: {e}"))?;
                Some((i, point.max_violation()))
            }
        };
        results.push(CellResult { cell, runs, best });
    }
    write_report(&a, &base, &sweep, &objective_name, &results, wall)?;
    let designs = results
        .iter()
        .flat_map(|c| &c.runs)
        .filter_map(|r| r.as_ref().ok());
    let (count, time): (usize, f64) = designs.fold((0, 0.0), |(n, t), r| (n + 1, t + r.wall_time_s));
    if !a.run.quiet {
        out!("{}", table(&sweep, &objective_name, &results));
        outln!(
            "{} cells x {} starts in {wall:.1} s wall time ({:.2} s per design on average); report in {}",
            cells.len(),
            sweep.starts,
            time / count.max(1) as f64,
            a.out.display()
        );
    }
    if results.iter().any(|c| c.best.is_some_and(|(_, v)| v > 0.0)) {
        bail!("{file}: a best design violates its constraints when checked again (see sweep.md)");
    }
    if stop.load(std::sync::atomic::Ordering::SeqCst) {
        eprintln!("fmusyn: interrupted; finished designs are in {}", a.out.display());
    }
    Ok(())
}

fn axis_label(sweep: &Sweep, j: usize) -> String {
    match &sweep.series {
        None => "best".into(),
        Some(s) => format!("{} = {}", s.name, s.values[j]),
    }
}

/// The Markdown table: per `x` value and series, the best objective, the range over the
/// feasible starts, the reference and the change against it.
fn table(sweep: &Sweep, objective: &str, results: &[CellResult]) -> String {
    let rows = sweep.series.as_ref().map_or(1, |s| s.values.len());
    let reference = sweep.reference.as_ref().map(|(l, _)| l.as_str());
    let mut t = format!("| {} bound |", sweep.x.name);
    let mut rule = String::from("|---:|");
    for j in 0..rows {
        let _ = write!(
            t,
            " {objective}, {} | starts: range (feasible) |",
            axis_label(sweep, j)
        );
        rule.push_str("---:|---:|");
        if let Some(r) = reference {
            let _ = write!(t, " {r} | change |");
            rule.push_str("---:|---:|");
        }
    }
    let _ = writeln!(t, "\n{rule}");
    for (i, x) in sweep.x.values.iter().enumerate() {
        let _ = write!(t, "| {x:e} |");
        for c in results.iter().filter(|c| c.cell.i == i) {
            let ok: Vec<f64> = c
                .runs
                .iter()
                .filter_map(|r| r.as_ref().ok().filter(|r| r.feasible).map(|r| r.objective))
                .collect();
            let best = c
                .best
                .map(|(b, _)| c.runs[b].as_ref().expect("feasible").objective);
            let range = if ok.is_empty() {
                format!("- (0/{})", c.runs.len())
            } else {
                let (lo, hi) = ok.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
                    (l.min(v), h.max(v))
                });
                format!("{lo:.1} - {hi:.1} ({}/{})", ok.len(), c.runs.len())
            };
            let _ = write!(
                t,
                " {} | {range} |",
                best.map_or("none feasible".into(), |b| format!("{b:.1}"))
            );
            if reference.is_some() {
                match (sweep.reference_at(&c.cell), best) {
                    (Some(r), Some(b)) => {
                        let _ = write!(t, " {r:.1} | {:+.1}% |", 100.0 * (b / r - 1.0));
                    }
                    (Some(r), None) => {
                        let _ = write!(t, " {r:.1} | - |");
                    }
                    (None, _) => t.push_str(" - | - |"),
                }
            }
        }
        t.push('\n');
    }
    t
}

fn write_report(
    a: &SweepArgs,
    base: &Problem,
    sweep: &Sweep,
    objective: &str,
    results: &[CellResult],
    wall: f64,
) -> Result<()> {
    let write =
        |name: &str, bytes: &[u8]| report::write_atomic(&a.out.join(name), bytes).map_err(|e| anyhow!(e));
    let mut csv =
        String::from("cell,x,series,start,status,iterations,objective,max_violation,feasible,wall_time_s\n");
    let mut cells = Vec::new();
    for (index, c) in results.iter().enumerate() {
        let mut runs = Vec::new();
        for (k, r) in c.runs.iter().enumerate() {
            let series = c.cell.series.map_or(String::new(), |s| s.to_string());
            match r {
                Ok(r) => {
                    let _ = writeln!(
                        csv,
                        "{},{},{series},{k},{},{},{},{},{},{}",
                        index + 1,
                        c.cell.x,
                        r.status,
                        r.iterations,
                        r.objective,
                        r.max_violation,
                        r.feasible,
                        r.wall_time_s
                    );
                    runs.push(json!({
                        "start": r.start, "status": r.status, "iterations": r.iterations,
                        "objective": r.objective, "max_violation": r.max_violation, "feasible": r.feasible,
                        "wall_time_s": r.wall_time_s, "failed_trials": r.failed_trials,
                    }));
                }
                Err(e) => {
                    let _ = writeln!(csv, "{},{},{series},{k},failed,,,,false,", index + 1, c.cell.x);
                    runs.push(json!({ "start": k, "status": "failed", "error": e }));
                }
            }
        }
        let bounds = bounds(sweep, &c.cell);
        let check = c.best.map(|_| {
            let mut cmd = format!(
                "fmusyn check {} --design {}",
                base.path.display(),
                cell_dir(a.out, index).join("best.json").display()
            );
            for (name, v) in &bounds {
                let _ = write!(cmd, " --bound '{name}={v:e}'");
            }
            cmd
        });
        cells.push(json!({
            "cell": index + 1,
            "bounds": bounds_json(sweep, &c.cell),
            "reference": sweep.reference_at(&c.cell),
            "best": c.best.map(|(i, checked)| {
                let r = c.runs[i].as_ref().expect("feasible");
                json!({ "start": r.start, "objective": r.objective, "checked_max_violation": checked })
            }),
            "check": check,
            "runs": runs,
        }));
    }
    let summary = json!({
        "problem": base.path.display().to_string(), "problem_sha256": base.sha256,
        "objective": objective, "objective_scale": base.objective_scale,
        "x": { "constraint": sweep.x.name, "values": sweep.x.values },
        "series": sweep.series.as_ref().map(|s| json!({ "constraint": s.name, "values": s.values })),
        "starts": sweep.starts, "spread": sweep.spread, "seed": sweep.seed,
        "reference": sweep.reference.as_ref().map(|(l, _)| l),
        "wall_time_s": wall, "cells": cells,
    });
    write("sweep.json", &serde_json::to_vec_pretty(&summary)?)?;
    write("sweep.csv", csv.as_bytes())?;
    write("sweep.md", table(sweep, objective, results).as_bytes())?;
    let rows = sweep.series.as_ref().map_or(1, |s| s.values.len());
    let series: Vec<SweepSeries> = (0..rows)
        .map(|j| {
            let mine: Vec<&CellResult> = results.iter().filter(|c| c.cell.j == j).collect();
            SweepSeries {
                label: axis_label(sweep, j),
                best: mine
                    .iter()
                    .filter_map(|c| {
                        c.best
                            .map(|(b, _)| (c.cell.x, c.runs[b].as_ref().expect("feasible").objective))
                    })
                    .collect(),
                starts: mine
                    .iter()
                    .flat_map(|c| {
                        c.runs.iter().filter_map(|r| {
                            r.as_ref()
                                .ok()
                                .filter(|r| r.feasible)
                                .map(|r| (c.cell.x, r.objective))
                        })
                    })
                    .collect(),
                reference: mine
                    .iter()
                    .filter_map(|c| sweep.reference_at(&c.cell).map(|r| (c.cell.x, r)))
                    .collect(),
            }
        })
        .collect();
    write_sweep_svg(
        &a.out.join("sweep.svg"),
        &format!("{objective} against the {} bound", sweep.x.name),
        (&format!("{} bound", sweep.x.name), objective),
        sweep.reference.as_ref().map_or("", |(l, _)| l.as_str()),
        &series,
    )
    .map_err(|e| anyhow!(e))?;
    let title = format!("{}: sweep of {objective}", base.path.display());
    orchestrator::design::report::html::write_sweep_report(a.out, &title, &csv).map_err(|e| anyhow!(e))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(objective: f64, feasible: bool) -> Result<Run, String> {
        Ok(Run {
            start: 0,
            status: "stationary".into(),
            iterations: 1,
            objective,
            max_violation: 0.0,
            feasible,
            wall_time_s: 0.0,
            kappa: vec![],
            failed_trials: 0,
        })
    }

    #[test]
    fn the_best_run_is_the_lightest_feasible_one() {
        let runs = vec![
            run(3.0, true),
            run(1.0, false),
            Err("failed".into()),
            run(2.0, true),
        ];
        assert_eq!(best_run(&runs), Some(3));
        assert_eq!(best_run(&runs[1..3]), None);
    }
}
