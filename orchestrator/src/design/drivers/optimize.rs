//! One run of Algorithm 1 on a problem: its bounds, linear rows and L1 budgets as the
//! solver's feasible set, its options as the settings.

use crate::design::eval::point::Point;
use crate::design::eval::{EvalError, Evaluator};
use crate::design::problem::Problem;
use crate::design::solver::error::SolverError;
use crate::design::solver::feasible_set::FeasibleSet;
use crate::design::solver::optimizer::Optimizer;
use crate::design::solver::solution::{Checkpoint, Outcome};
use std::sync::atomic::AtomicBool;

/// The designs the problem allows: its bounds, `[[linear_constraint]]` rows and
/// `[[l1_constraint]]` budgets.
pub fn feasible_set(p: &Problem) -> FeasibleSet {
    FeasibleSet {
        lower: p.space.vars.iter().map(|v| v.lower).collect(),
        upper: p.space.vars.iter().map(|v| v.upper).collect(),
        rows: p.linear_constraints.clone(),
        budgets: p.l1_constraints.clone(),
    }
}

/// Runs Algorithm 1 on the evaluator's problem from `start`, within the problem's bounds
/// and options: a new run with no checkpoint and no progress report.
pub fn optimize_from(
    ev: &Evaluator,
    start: &[f64],
    stop: &AtomicBool,
) -> Result<Outcome<Point>, SolverError<EvalError>> {
    let p = ev.problem();
    let optimizer = Optimizer {
        options: &p.options,
        set: feasible_set(p),
    };
    let from = Checkpoint::start(start.to_vec(), p.options.delta);
    optimizer.run(ev, start, from, stop, |_, _, _| {})
}
