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
//! Both the search and the designs are ordinary problems ([`subproblems`]) solved by
//! [`optimize`](super::optimize). The search ([`search`]) walks the fault set: the box of
//! the fault parameters, the `[[linear_constraint]]` rows and `[[l1_constraint]]` budgets
//! over them (exact), and the `[worst_case.limits]` on FMU outputs (hard constraints).

mod search;
mod subproblems;

use super::evaluate::Evaluator;
use super::isolation::Isolation;
use super::optimizer::{Outcome, optimize_from};
use super::problem::Problem;
use crate::fmu::Fmu;
pub use search::Evidence;
use search::Search;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::sync::atomic::AtomicBool;
use subproblems::design_problem;

/// `[worst_case]`.
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct WorstCase {
    /// The fault parameters searched, with `[lower, upper]` bounds.
    pub parameters: BTreeMap<String, [f64; 2]>,
    /// FMU outputs held within `[lower, upper]` during the search.
    #[serde(default)]
    pub limits: BTreeMap<String, [f64; 2]>,
    /// Hit-and-run points of the fault set simulated by each search, besides the known
    /// worst faults, the fault-free point and the box corners (default 30 per parameter).
    pub samples: Option<usize>,
    /// Local maximizations of each search, from the best candidates (default: one per
    /// parameter, and 2 more).
    pub starts: Option<usize>,
    /// Stop when `E_d` is below this (default 1e-3).
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// Design rounds at most (default 8).
    #[serde(default = "default_rounds")]
    pub rounds: usize,
    /// Iterations of each search (default: `options.max_iterations`).
    pub iterations: Option<usize>,
    /// Seed of the hit-and-run points.
    #[serde(default)]
    pub seed: u64,
}

fn default_tolerance() -> f64 {
    1e-3
}
fn default_rounds() -> usize {
    8
}

impl WorstCase {
    /// Hit-and-run points per search over `d` fault parameters.
    pub fn samples_for(&self, d: usize) -> usize {
        self.samples.unwrap_or(30 * d)
    }

    /// Local maximizations per search over `d` fault parameters.
    pub fn starts_for(&self, d: usize) -> usize {
        self.starts.unwrap_or(d + 2)
    }

    /// Checks the section against the rest of the problem file.
    pub fn check(
        &self,
        designed: &[String],
        has_controller: bool,
        output_objective: bool,
    ) -> Result<(), String> {
        if !output_objective {
            return Err("worst_case needs an [objective] with output (a weighted sum of FMU outputs)".into());
        }
        if has_controller {
            return Err("worst_case designs FMU parameters only: leave [controller] out".into());
        }
        if self.parameters.is_empty() {
            return Err("worst_case.parameters is empty".into());
        }
        for (name, [lo, hi]) in self.parameters.iter().chain(&self.limits) {
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return Err(format!(
                    "worst_case: the bounds [{lo}, {hi}] of {name} are not ordered"
                ));
            }
        }
        if let Some(name) = self.parameters.keys().find(|n| designed.contains(n)) {
            return Err(format!(
                "worst_case.parameters: {name} is a design variable in plant.design"
            ));
        }
        if self.starts == Some(0) {
            return Err("worst_case: starts must be at least 1".into());
        }
        if self.rounds == 0 || self.tolerance.is_nan() || self.tolerance < 0.0 {
            return Err("worst_case: rounds must be positive, tolerance not negative".into());
        }
        Ok(())
    }
}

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
    pub outcome: Outcome,
    /// Whether `E_d` fell below the tolerance.
    pub converged: bool,
}

impl WorstCaseOutcome {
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
    isolation: Option<Isolation>,
    stop: &AtomicBool,
) -> Result<Outcome, String> {
    let ev = Evaluator::build(p, fmu, false, isolation)?;
    optimize_from(&ev, &start, stop)
}

/// The sequential iterating search from the problem's start design, or on from the
/// rounds `done` of an earlier run of the same problem. `progress` sees every round as it
/// ends; a round cut short by `stop` is not reported, and the run ends with the design it
/// was at.
pub fn design_worst_case(
    base: &Problem,
    fmu: &Fmu,
    isolation: Option<Isolation>,
    stop: &AtomicBool,
    done: Vec<Round>,
    mut progress: impl FnMut(&Round),
) -> Result<WorstCaseOutcome, String> {
    let wc = base.worst_case.clone().ok_or("the problem has no [worst_case]")?;
    let search = Search {
        base,
        wc: &wc,
        fmu,
        isolation: isolation.clone(),
        stop,
    };
    let stopped = || stop.load(std::sync::atomic::Ordering::Relaxed);
    let mut rounds = done;
    for (k, r) in rounds.iter().enumerate() {
        if r.round != k || r.design.len() != base.space.vars.len() || r.worst.len() != wc.parameters.len() {
            return Err(format!(
                "round {} does not fit the problem's variables or order",
                r.round
            ));
        }
        let numbers = r.design.iter().chain(&r.worst).chain([&r.e_max]);
        if numbers.chain(&r.e_min).chain(&r.gap).any(|v| !v.is_finite()) {
            return Err(format!("round {} has a value that is not finite", r.round));
        }
    }
    if let Some(r) = rounds.last() {
        if r.gap.is_some_and(|g| g < wc.tolerance) {
            return Err(format!("the run converged already in round {}", r.round));
        }
        if r.round >= wc.rounds {
            return Err(format!(
                "all {} rounds are done already (raise worst_case.rounds to go on)",
                wc.rounds
            ));
        }
    } else {
        let kappa = base.space.get(&base.controller);
        let found = search.worst(&kappa, &[], 0)?;
        if stopped() {
            return Err("interrupted in round 0, before any design".into());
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
        let p = design_problem(base, &wc, &faults)?;
        let o = run(&p, fmu, kappa.clone(), isolation.clone(), stop)?;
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
