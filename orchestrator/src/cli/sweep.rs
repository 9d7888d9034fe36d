//! `fmusyn sweep`: runs the designs of a problem's `[sweep]` (see
//! [`orchestrator::design::drivers::sweep`]) with a progress bar, then writes a table
//! beside the reference and a plot of the objective against the swept bound.
//!
//! Output directory: `cell-NN/start-K.json` (a `result.json` per design, written as soon
//! as it ends) with its `start-K.csv` history, `cell-NN/best.json`, `sweep.json`, `sweep.csv`, `sweep.md`, `sweep.svg`.

use super::{RunArgs, stop_flag, thread_pool};
use anyhow::{Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use orchestrator::design::drivers::sweep::{bounds, bounds_json, cell_dir};
use orchestrator::design::{Backend, CellResult, DriverError, Problem, Run, Sweep, SweepRun, report};
use orchestrator::fmu::Fmu;
use orchestrator::plot::{SweepSeries, write_sweep_svg};
use serde_json::json;
use std::fmt::Write;
use std::path::Path;
use std::time::Instant;

/// What `fmusyn sweep` was asked.
pub struct SweepArgs<'a> {
    pub problem: &'a Path,
    pub out: &'a Path,
    pub run: &'a RunArgs,
    pub resume: bool,
    /// Where the FMU work runs.
    pub backend: Backend,
}

/// Runs the sweep of the problem file and writes its report.
pub fn sweep(a: SweepArgs) -> Result<()> {
    let mut base = Problem::load(a.problem)?;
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
    let stop = stop_flag();
    let bar = if a.run.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new((cells.len() * sweep.starts) as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("sweep {elapsed_precise} [{bar:30}] {pos}/{len} designs {msg}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    let started = Instant::now();
    let run = SweepRun {
        base: &base,
        sweep: &sweep,
        fmu: &fmu,
        out: a.out,
        resume: a.resume,
        backend: a.backend.clone(),
        stop: &stop,
    };
    let results = thread_pool(a.run.threads)?.install(|| {
        run.run(|cell, start, run| {
            bar.inc(1);
            if let Ok(r) = run {
                bar.set_message(format!(
                    "last: cell {} start {start}: {:.1}",
                    cell + 1,
                    r.objective
                ));
            }
        })
    });
    bar.finish_and_clear();
    let results = results?;
    let wall = started.elapsed().as_secs_f64();
    for (index, c) in results.iter().enumerate() {
        for (k, r) in c.runs.iter().enumerate() {
            if let Err(e) = r
                && !not_started(r)
            {
                eprintln!("fmusyn: warning: {file}: cell {} start {k}: {e}", index + 1);
            }
        }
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

/// Whether a design of the sweep did not start, since the sweep had been stopped.
fn not_started(run: &Result<Run, DriverError>) -> bool {
    matches!(run, Err(DriverError::NotStarted))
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
        |name: &str, bytes: &[u8]| report::write_atomic(&a.out.join(name), bytes).map_err(anyhow::Error::msg);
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
                Err(_) if not_started(r) => {
                    let _ = writeln!(
                        csv,
                        "{},{},{series},{k},not_started,,,,false,",
                        index + 1,
                        c.cell.x
                    );
                    runs.push(json!({ "start": k, "status": "not_started" }));
                }
                Err(e) => {
                    let _ = writeln!(csv, "{},{},{series},{k},failed,,,,false,", index + 1, c.cell.x);
                    runs.push(json!({ "start": k, "status": "failed", "error": e.to_string() }));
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
    .map_err(anyhow::Error::msg)?;
    let title = format!("{}: sweep of {objective}", base.path.display());
    Ok(report::html::write_sweep_report(a.out, &title, &csv)?)
}
