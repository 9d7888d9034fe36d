//! Design against the worst case over a set of FMU parameters (faults): the sequential
//! iterating search of seed 000, section 4.1.
//!
//! The objective `Gamma(xi, delta)` is the problem's output objective (a weighted sum of
//! FMU outputs). Round 0 searches the worst fault `delta^1` of the start design; round `k`
//! designs `xi^k` against the finite set of worst faults found so far (each a plant
//! variant; the objective is their largest value, `E_m`), then searches the worst fault of
//! `xi^k` over the whole set (`E_M`); it stops when the relative gap
//! `E_d = (E_M - E_m) / E_M` is below the tolerance, and otherwise adds that fault.
//!
//! Both the search and the designs are ordinary problems
//! ([`derived`](crate::design::problem::derived)) solved by
//! [`optimize`](super::optimize). The search ([`search`]) walks the fault set: the box of
//! the fault parameters, the `[[linear_constraint]]` rows and `[[l1_constraint]]` budgets
//! over them (exact), and the `[worst_case.limits]` on FMU outputs (hard constraints).

mod search;

use crate::design::drivers::error::DriverError;
use crate::design::eval::optimize::optimize_from;
use crate::design::eval::point::Point;
use crate::design::eval::runner::Backend;
use crate::design::problem::Derived;
use crate::design::problem::Problem;
use crate::design::problem::derived::derive;
use crate::design::problem::worst_case::WorstCase;
use crate::design::solver::error::InvalidCheckpoint;
use crate::design::solver::solution::Outcome;
use crate::fmu::Fmu;
pub use search::Evidence;
use search::Search;
use serde::Deserialize;
use std::sync::atomic::AtomicBool;

/// One round of the search.
#[derive(Clone, Debug, PartialEq, serde::Serialize, Deserialize)]
pub struct Round {
    pub round: usize,
    /// `E_m`: the design's objective over the faults found before (none in round 0).
    pub e_min: Option<f64>,
    /// `E_M`: the objective at the worst fault of the design.
    pub e_max: f64,
    /// `E_d = (E_M - E_m) / E_M`.
    pub gap: Option<f64>,
    /// The design variables, in the problem's order.
    pub design: Vec<f64>,
    /// The worst fault parameters found, in the order of `worst_case.parameters`.
    pub worst: Vec<f64>,
    /// How the search found it.
    #[serde(default)]
    pub search: Option<Evidence>,
}

/// The outcome of the search.
pub struct WorstCaseOutcome {
    pub rounds: Vec<Round>,
    /// Every fault designed against in the last design, in order.
    pub faults: Vec<Vec<f64>>,
    /// The last design problem (its variants are the faults) and its run.
    pub problem: Problem,
    pub outcome: Outcome<Point>,
    /// Whether `E_d` fell below the tolerance.
    pub converged: bool,
}

/// What `checkpoint.json` holds for a worst-case run: every finished round.
#[derive(Clone, Debug, serde::Serialize, Deserialize)]
pub struct RoundsCheckpoint {
    pub problem_sha256: String,
    pub fmu_sha256: String,
    pub rounds: Vec<Round>,
}

impl WorstCaseOutcome {
    /// The `worst_case` block of `result.json`: the rounds, the worst fault of the last
    /// round by name, its gap and fault index, the faults designed against, and the best
    /// round.
    pub fn summary(&self, wc: &WorstCase) -> serde_json::Value {
        let names: Vec<&String> = wc.parameters.keys().collect();
        let last = self.rounds.last().expect("a round");
        let worst: serde_json::Map<String, serde_json::Value> = (names.iter())
            .zip(&last.worst)
            .map(|(n, v)| ((*n).clone(), serde_json::json!(v)))
            .collect();
        let best = self.best_round();
        serde_json::json!({
            "rounds": self.rounds, "parameters": names, "worst": worst, "gap": last.gap,
            "fault_index": last.e_max, "converged": self.converged, "faults_designed_against": self.faults,
            "best_round": best.round, "best_e_max": best.e_max,
        })
    }

    /// The round whose design has the lowest `E_M` (the first of equals): the best
    /// minimax design found, which need not be the last, since each round designs
    /// against the known faults only.
    pub fn best_round(&self) -> &Round {
        (self.rounds.iter())
            .reduce(|best, r| if r.e_max < best.e_max { r } else { best })
            .expect("a round")
    }
}

/// Runs one design of `p` from `start`.
fn run(
    p: &Problem,
    fmu: &Fmu,
    start: Vec<f64>,
    backend: &Backend,
    stop: &AtomicBool,
) -> Result<Outcome<Point>, DriverError> {
    let ev = backend.evaluator(p, fmu, false)?;
    Ok(optimize_from(&ev, &start, stop)?)
}

/// The sequential iterating search from the problem's start design, or on from the
/// rounds `done` of an earlier run of the same problem. `progress` sees every round as it
/// ends; a round cut short by `stop` is not reported, and the run ends with the design it
/// was at.
pub fn design_worst_case(
    base: &Problem,
    fmu: &Fmu,
    backend: &Backend,
    stop: &AtomicBool,
    done: Vec<Round>,
    mut progress: impl FnMut(&Round),
) -> Result<WorstCaseOutcome, DriverError> {
    let wc = (base.worst_case.clone())
        .ok_or_else(|| DriverError::WorstCase("the problem has no [worst_case]".into()))?;
    let unfit = |m: String| DriverError::Checkpoint(InvalidCheckpoint(m));
    let search = Search {
        base,
        wc: &wc,
        fmu,
        backend: backend.clone(),
        stop,
    };
    let stopped = || stop.load(std::sync::atomic::Ordering::Relaxed);
    let mut rounds = done;
    for (k, r) in rounds.iter().enumerate() {
        if r.round != k || r.design.len() != base.space.vars.len() || r.worst.len() != wc.parameters.len() {
            return Err(unfit(format!(
                "round {} does not fit the problem's variables or order",
                r.round
            )));
        }
        let numbers = r.design.iter().chain(&r.worst).chain([&r.e_max]);
        if numbers.chain(&r.e_min).chain(&r.gap).any(|v| !v.is_finite()) {
            return Err(unfit(format!("round {} has a value that is not finite", r.round)));
        }
    }
    if let Some(r) = rounds.last() {
        if r.gap.is_some_and(|g| g < wc.tolerance) {
            return Err(unfit(format!("the run converged already in round {}", r.round)));
        }
        if r.round >= wc.rounds {
            return Err(unfit(format!(
                "all {} rounds are done already (raise worst_case.rounds to go on)",
                wc.rounds
            )));
        }
    } else {
        let kappa = base.space.get(&base.controller);
        let found = search.worst(&kappa, &[], 0)?;
        if stopped() {
            return Err(DriverError::WorstCase(
                "interrupted in round 0, before any design".into(),
            ));
        }
        rounds.push(Round {
            round: 0,
            e_min: None,
            e_max: found.value,
            gap: None,
            design: kappa,
            worst: found.fault,
            search: Some(found.evidence),
        });
        progress(&rounds[0]);
    }
    let mut kappa = rounds.last().expect("a round").design.clone();
    let mut faults: Vec<Vec<f64>> = rounds.iter().map(|r| r.worst.clone()).collect();
    let first = rounds.len();
    let mut last = None;
    let mut converged = false;
    for round in first..=wc.rounds {
        let p = derive(
            base,
            &Derived::Design {
                faults: faults.clone(),
            },
        )?;
        let o = run(&p, fmu, kappa.clone(), backend, stop)?;
        kappa = o.best.kappa.clone();
        let e_min = o.best.f * p.objective_scale;
        last = Some((p, o, faults.len()));
        if stopped() {
            break;
        }
        let found = search.worst(&kappa, &faults, round)?;
        if stopped() {
            break;
        }
        let (fault, e_max) = (found.fault, found.value);
        let gap = (e_max - e_min) / e_max.abs();
        let r = Round {
            round,
            e_min: Some(e_min),
            e_max,
            gap: Some(gap),
            design: kappa.clone(),
            worst: fault.clone(),
            search: Some(found.evidence),
        };
        progress(&r);
        rounds.push(r);
        if gap < wc.tolerance {
            converged = true;
            break;
        }
        faults.push(fault);
    }
    let (problem, outcome, used) = last.expect("at least one round");
    faults.truncate(used);
    Ok(WorstCaseOutcome {
        rounds,
        faults,
        problem,
        outcome,
        converged,
    })
}
