//! The designs of a problem's `[sweep]`: every cell from every start, in parallel (each
//! design runs the last of the problem's `options.stages`), each written to
//! `cell-NN/start-K.json` with its `start-K.csv` history as soon as it ends; then each
//! cell's best design copied to `cell-NN/best.json` and checked again from scratch on the
//! FMU. `--resume` takes a finished design of an earlier sweep of the same problem and
//! bounds from its file instead of running it again. Once the sweep is stopped, the
//! designs in progress end after their current iteration and the others do not start.

use super::error::DriverError;
use crate::design::eval::optimize::Optimized;
use crate::design::eval::runner::Backend;
use crate::design::problem::Derived;
use crate::design::problem::Problem;
use crate::design::problem::derived::derive;
use crate::design::problem::sweep::{Cell, Sweep};
use crate::design::report;
use crate::design::settings::Stage;
use crate::design::solver::function::Evaluated;
use crate::fmu::Fmu;
use rayon::prelude::*;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// One design of the sweep, as its `start-K.json` records it.
#[derive(Clone, Debug)]
pub struct Run {
    pub start: usize,
    pub status: String,
    pub iterations: usize,
    /// The objective in the problem's units (not divided by its scale).
    pub objective: f64,
    pub max_violation: f64,
    pub feasible: bool,
    pub wall_time_s: f64,
    pub kappa: Vec<f64>,
    /// Line-search trials whose evaluation failed.
    pub failed_trials: usize,
}

/// A cell's outcome: its runs, the best feasible one checked again from scratch.
pub struct CellResult {
    pub cell: Cell,
    pub runs: Vec<Result<Run, DriverError>>,
    /// Index into `runs` and the maximum violation checked again.
    pub best: Option<(usize, f64)>,
}

/// A sweep to run: the problem, its `[sweep]`, the FMU, and where the designs go.
pub struct SweepRun<'a> {
    pub base: &'a Problem,
    pub sweep: &'a Sweep,
    pub fmu: &'a Fmu,
    /// The output folder: `cell-NN/` folders are made in it.
    pub out: &'a Path,
    /// Take finished designs of an earlier sweep from their files.
    pub resume: bool,
    pub backend: Backend,
    /// Ends every design after its current iteration.
    pub stop: &'a AtomicBool,
}

/// The bounds of `cell` by constraint name.
pub fn bounds(sweep: &Sweep, cell: &Cell) -> Vec<(String, f64)> {
    let mut b = vec![(sweep.x.name.clone(), cell.x)];
    if let (Some(s), Some(v)) = (&sweep.series, cell.series) {
        b.push((s.name.clone(), v));
    }
    b
}

/// The bounds of `cell` as a JSON object.
pub fn bounds_json(sweep: &Sweep, cell: &Cell) -> Value {
    Value::Object(
        bounds(sweep, cell)
            .into_iter()
            .map(|(k, v)| (k, json!(v)))
            .collect(),
    )
}

/// The folder of cell `index` (0-based) in `out`.
pub fn cell_dir(out: &Path, index: usize) -> PathBuf {
    out.join(format!("cell-{:02}", index + 1))
}

/// The index of the feasible run with the smallest objective.
pub fn best_run(runs: &[Result<Run, DriverError>]) -> Option<usize> {
    runs.iter()
        .enumerate()
        .filter_map(|(i, r)| r.as_ref().ok().filter(|r| r.feasible).map(|r| (i, r.objective)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

/// A finished run of an earlier sweep of the same problem file and bounds, for `--resume`.
fn earlier(path: &Path, problem: &Problem, bounds: &Value) -> Option<Run> {
    let v: Value = serde_json::from_str(&crate::files::read_text(path).ok()?).ok()?;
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

impl SweepRun<'_> {
    /// The problem of `cell`: the base problem with the cell's bounds.
    fn problem(&self, cell: &Cell) -> Result<Problem, DriverError> {
        Ok(derive(self.base, &Derived::Cell(*cell))?)
    }

    /// Every design of every cell in parallel (on the backend's threads: the current rayon
    /// pool, or one per MPI rank), then each cell's best one checked again. `done` sees
    /// each design as it ends, with its cell index and start.
    pub fn run(
        &self,
        done: impl Fn(usize, usize, &Result<Run, DriverError>) + Sync,
    ) -> Result<Vec<CellResult>, DriverError> {
        let cells = self.sweep.cells();
        let jobs: Vec<(usize, Cell, usize)> = cells
            .iter()
            .enumerate()
            .flat_map(|(i, &c)| (0..self.sweep.starts).map(move |k| (i, c, k)))
            .collect();
        let runs: Vec<Result<Run, DriverError>> = self.backend.install(|| {
            jobs.par_iter()
                .map(|&(index, cell, k)| {
                    let run = self.design(index, &cell, k);
                    done(index, k, &run);
                    run
                })
                .collect()
        });
        let mut runs = runs.into_iter();
        let mut results = Vec::new();
        for (index, &cell) in cells.iter().enumerate() {
            let runs: Vec<_> = runs.by_ref().take(self.sweep.starts).collect();
            let best = match best_run(&runs) {
                None => None,
                Some(i) => {
                    let run = runs[i].as_ref().expect("a feasible run");
                    Some((i, self.check(index, &cell, run)?))
                }
            };
            results.push(CellResult { cell, runs, best });
        }
        Ok(results)
    }

    /// Designs `cell` (number `index`) from start `k` and writes its `start-K.json`.
    fn design(&self, index: usize, cell: &Cell, k: usize) -> Result<Run, DriverError> {
        let problem = self.problem(cell)?;
        let bounds = bounds_json(self.sweep, cell);
        let dir = cell_dir(self.out, index);
        let path = dir.join(format!("start-{k}.json"));
        if self.resume
            && let Some(run) = earlier(&path, &problem, &bounds)
        {
            return Ok(run);
        }
        if self.stop.load(Ordering::Relaxed) {
            return Err(DriverError::NotStarted);
        }
        let t0 = Instant::now();
        let kappa = self
            .sweep
            .start(&problem.space, &problem.space.get(&problem.controller), k);
        // One stage per design: the last of options.stages.
        let stage = problem.options.stages.last().copied().unwrap_or(Stage::Nonlinear);
        let Optimized { outcome, simulations } =
            (self.backend).optimize(&problem, self.fmu, &kappa, stage == Stage::Linear, self.stop)?;
        let wall = t0.elapsed().as_secs_f64();
        let mut result = report::result_json(&problem, &outcome, simulations, wall);
        result["bounds"] = bounds;
        result["start"] = json!(k);
        let text = serde_json::to_vec_pretty(&result).expect("a result of numbers and names serializes");
        std::fs::create_dir_all(&dir)
            .map_err(|e| format!("{}: {e}", dir.display()))
            .and_then(|()| report::write_atomic(&path, &text))
            .map_err(DriverError::Output)?;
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

    /// Copies the best run of cell `index` to `best.json` and checks its design again
    /// from scratch (a new evaluator, so no model of the run is reused): its maximum
    /// violation.
    fn check(&self, index: usize, cell: &Cell, run: &Run) -> Result<f64, DriverError> {
        let dir = cell_dir(self.out, index);
        std::fs::copy(
            dir.join(format!("start-{}.json", run.start)),
            dir.join("best.json"),
        )
        .map_err(|e| DriverError::Output(format!("{}: {e}", dir.display())))?;
        let problem = self.problem(cell)?;
        let file = self.base.path.display().to_string();
        let ev = self
            .backend
            .evaluator(&problem, self.fmu, false)
            .map_err(|e| e.about(&file))?;
        let point = ev.evaluate(&run.kappa).map_err(|e| e.about(&file))?;
        Ok(point.max_violation())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::problem::ProblemError;

    fn run(objective: f64, feasible: bool) -> Result<Run, DriverError> {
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
            Err(ProblemError::Change("failed".into()).into()),
            run(2.0, true),
        ];
        assert_eq!(best_run(&runs), Some(3));
        assert_eq!(best_run(&runs[1..3]), None);
    }
}
