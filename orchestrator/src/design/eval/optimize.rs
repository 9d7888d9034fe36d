//! One run of Algorithm 1 on a problem's evaluator: the problem's bounds, linear rows and
//! L1 budgets as the solver's feasible set, its options as the settings. A whole new run
//! ([`Optimized`]) is also a unit of work of its own: a sweep's cell design or a
//! worst-case search's local maximization, which an MPI rank runs from start to end.

use super::error::EvalError;
use super::evaluator::Evaluator;
use super::point::Point;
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

/// A whole new run of Algorithm 1 and the simulations it spent.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct Optimized {
    pub outcome: Outcome<Point>,
    pub simulations: usize,
}

impl Optimized {
    /// A new run on `ev` from `start` ([`optimize_from`]).
    pub fn run(ev: &Evaluator, start: &[f64], stop: &AtomicBool) -> Result<Self, SolverError<EvalError>> {
        let outcome = optimize_from(ev, start, stop)?;
        Ok(Optimized {
            outcome,
            simulations: ev.simulations(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::eval::envelope::Violation;
    use crate::design::eval::lti_evaluate::LtiValue;
    use crate::design::solver::solution::{Record, Status, Timing, TrialFailure};
    use crate::trajectory::Trajectory;

    /// A design with every optional value both absent and present somewhere.
    fn point(g: Option<f64>, frequency: Option<f64>) -> Point {
        let mut response = Trajectory::new(vec!["y".into()]);
        response.push(0.0, &[1.0]);
        response.push(0.1, &[f64::NAN]);
        let lti = |frequency| LtiValue {
            name: "peak".into(),
            variant: "nominal".into(),
            kind: "hinf".into(),
            hard: true,
            measure: 2.0,
            violation: -0.5,
            frequency,
        };
        Point {
            kappa: vec![0.5, -1.0],
            responses: vec![response],
            violations: vec![vec![Violation {
                times: vec![0.0],
                psi: vec![-0.1],
                side: vec![1.0],
            }]],
            lti: vec![lti(frequency), lti(None)],
            f: 0.25,
            g,
            smooth: false,
        }
    }

    /// A whole run crosses to and from an MPI rank as postcard bytes, which carry no
    /// field names: every field, absent options included, must come back as it went.
    #[test]
    fn a_whole_run_comes_back_from_postcard_bytes_unchanged() {
        let row = |g| Record {
            iteration: 0,
            f: 1.0,
            g,
            max_violation: 1.0,
            step_norm: 0.0,
            xi: 1.0,
            delta: 1.0,
            simulations: 3,
            time_s: 0.1,
        };
        let run = Optimized {
            outcome: Outcome {
                status: Status::Stationary,
                initial: point(None, Some(3.0)),
                best: point(Some(-0.1), None),
                history: vec![row(None), row(Some(0.5))],
                failures: vec![TrialFailure {
                    iteration: 1,
                    xi: 0.5,
                    error: "NaN".into(),
                }],
                iterations: 1,
                timing: Timing::default(),
            },
            simulations: 7,
        };
        let bytes = postcard::to_stdvec(&run).unwrap();
        let back: Optimized = postcard::from_bytes(&bytes).unwrap();
        // NaN is not equal to itself: compare the encodings.
        assert_eq!(postcard::to_stdvec(&back).unwrap(), bytes);
        assert_eq!(back.outcome.best.lti, run.outcome.best.lti);
        assert_eq!(back.outcome.initial.lti[0].frequency, Some(3.0));
        assert_eq!(back.outcome.history, run.outcome.history);
    }
}
