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
//! Both the search and the designs are ordinary problems, written as TOML from the problem
//! file's own text and solved by [`optimize`]: the search maximizes `Gamma` over the fault
//! parameters from several starts with the `[worst_case.limits]` as hard constraints on FMU
//! outputs (e.g. an L1 budget on the fault) and the `[[linear_constraint]]` rows over the
//! fault parameters (e.g. a pointwise box), the design's own scenarios and bounds dropped.

use super::evaluate::Evaluator;
use super::isolation::Isolation;
use super::optimizer::{Outcome, optimize_from};
use super::problem::Problem;
use crate::fmu::Fmu;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::sync::atomic::AtomicBool;
use toml::{Table, Value};

/// `[worst_case]`.
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct WorstCase {
    /// The fault parameters searched, with `[lower, upper]` bounds.
    pub parameters: BTreeMap<String, [f64; 2]>,
    /// FMU outputs held within `[lower, upper]` during the search.
    #[serde(default)]
    pub limits: BTreeMap<String, [f64; 2]>,
    /// Seeded random starts of each search, besides the worst faults found so far and the
    /// fault-free point (default 2).
    #[serde(default = "default_starts")]
    pub starts: usize,
    /// Stop when `E_d` is below this (default 1e-3).
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// Design rounds at most (default 8).
    #[serde(default = "default_rounds")]
    pub rounds: usize,
    /// Iterations of each search (default: `options.max_iterations`).
    pub iterations: Option<usize>,
    /// Seed of the random starts.
    #[serde(default)]
    pub seed: u64,
    /// Random starts are drawn from this fraction of the box around the fault-free point
    /// (default 0.1).
    #[serde(default = "default_spread")]
    pub spread: f64,
}

fn default_spread() -> f64 {
    0.1
}

fn default_starts() -> usize {
    2
}
fn default_tolerance() -> f64 {
    1e-3
}
fn default_rounds() -> usize {
    8
}

impl WorstCase {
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

fn table<'t>(t: &'t mut Table, key: &str) -> &'t mut Table {
    let entry = t.entry(key).or_insert_with(|| Value::Table(Table::new()));
    if !entry.is_table() {
        *entry = Value::Table(Table::new());
    }
    entry.as_table_mut().expect("a table")
}

fn numbers(pairs: impl IntoIterator<Item = (String, f64)>) -> Table {
    pairs.into_iter().map(|(k, v)| (k, Value::Float(v))).collect()
}

/// The problem file's text as a table, without its `[worst_case]`.
fn source(base: &Problem) -> Result<Table, String> {
    let mut t: Table = toml::from_str(&base.source).map_err(|e| e.to_string())?;
    t.remove("worst_case");
    t.remove("sweep");
    Ok(t)
}

/// Keeps the `[[linear_constraint]]` rows over the fault parameters (`faults`) or over the
/// design variables (`!faults`).
fn keep_linear(t: &mut Table, wc: &WorstCase, faults: bool) {
    if let Some(Value::Array(rows)) = t.get_mut("linear_constraint") {
        rows.retain(|row| {
            let terms = row.get("terms").and_then(Value::as_table);
            let on_faults = terms.is_some_and(|t| t.keys().all(|k| wc.parameters.contains_key(k)));
            on_faults == faults
        });
    }
}

fn parse(base: &Problem, t: Table) -> Result<Problem, String> {
    let text = toml::to_string(&t).map_err(|e| e.to_string())?;
    let mut p = Problem::from_text(&base.path, &text)?;
    p.options = base.options.clone();
    Ok(p)
}

/// The search of the worst fault of design `kappa`: the fault parameters designed from
/// `start`, `-Gamma` minimized, the limits as the only (hard) constraints.
fn search_problem(base: &Problem, wc: &WorstCase, kappa: &[f64], start: &[f64]) -> Result<Problem, String> {
    let mut t = source(base)?;
    keep_linear(&mut t, wc, true);
    for key in ["scenario", "abscissa", "hinf", "h2", "variance"] {
        t.remove(key);
    }
    let plant = table(&mut t, "plant");
    let fixed = base.space.parameters(kappa).map(|(n, v)| (n.to_owned(), v));
    let faults = wc.parameters.keys().cloned().zip(start.iter().copied());
    let starts = table(plant, "start_values");
    starts.extend(numbers(fixed.chain(faults)));
    let design: Table = wc
        .parameters
        .iter()
        .map(|(n, [lo, hi])| {
            (
                n.clone(),
                Value::Array(vec![Value::Float(*lo), Value::Float(*hi)]),
            )
        })
        .collect();
    plant.insert("design".into(), Value::Table(design));
    let objective = table(&mut t, "objective");
    objective.remove("variants");
    objective.remove("variant");
    let output = match &base.objective {
        Some(super::Objective::Output { terms, .. }) => numbers(terms.iter().map(|(n, w)| (n.clone(), -w))),
        _ => return Err("worst_case needs an output objective".into()),
    };
    objective.insert("output".into(), Value::Table(output));
    let mut scenario = Table::new();
    scenario.insert("name".into(), Value::String("limits".into()));
    scenario.insert("stop_time".into(), Value::Float(0.01));
    scenario.insert("step".into(), Value::Float(0.01));
    let envelopes: Vec<Value> = wc
        .limits
        .iter()
        .map(|(name, [lo, hi])| {
            let mut e = Table::new();
            e.insert("signal".into(), Value::String(name.clone()));
            e.insert("hard".into(), Value::Boolean(true));
            let point = |v: f64| Value::Array(vec![Value::Array(vec![Value::Float(0.0), Value::Float(v)])]);
            e.insert("lower".into(), point(*lo));
            e.insert("upper".into(), point(*hi));
            Value::Table(e)
        })
        .collect();
    scenario.insert("envelope".into(), Value::Array(envelopes));
    t.insert("scenario".into(), Value::Array(vec![Value::Table(scenario)]));
    let mut p = parse(base, t)?;
    if let Some(n) = wc.iterations {
        p.options.max_iterations = n;
    }
    Ok(p)
}

/// The design against `faults`: each a plant variant `worst<k>`, the objective their
/// largest value.
fn design_problem(base: &Problem, wc: &WorstCase, faults: &[Vec<f64>]) -> Result<Problem, String> {
    let mut t = source(base)?;
    keep_linear(&mut t, wc, false);
    let variants = table(table(&mut t, "plant"), "variants");
    let mut names = Vec::new();
    for (k, f) in faults.iter().enumerate() {
        let name = format!("worst{}", k + 1);
        variants.insert(
            name.clone(),
            Value::Table(numbers(wc.parameters.keys().cloned().zip(f.iter().copied()))),
        );
        names.push(Value::String(name));
    }
    let objective = table(&mut t, "objective");
    objective.remove("variant");
    objective.insert("variants".into(), Value::Array(names));
    parse(base, t)
}

/// Runs one optimization of `p` from `start` on two threads' worth of the current pool.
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

/// What every search of a run shares.
struct Search<'a> {
    base: &'a Problem,
    wc: &'a WorstCase,
    fmu: &'a Fmu,
    isolation: Option<Isolation>,
    stop: &'a AtomicBool,
}

impl Search<'_> {
    /// The worst fault of design `kappa` (the largest feasible `Gamma` over the starts:
    /// the faults `known` so far, the fault-free point, seeded random points) and its
    /// value.
    fn worst(&self, kappa: &[f64], known: &[Vec<f64>], round: usize) -> Result<(Vec<f64>, f64), String> {
        let wc = self.wc;
        let mut rng = fastrand::Rng::with_seed(wc.seed.wrapping_add(round as u64));
        let count = known.len() + 1 + wc.starts;
        let mut starts: Vec<Vec<f64>> = known.to_vec();
        let zero: Vec<f64> = wc
            .parameters
            .values()
            .map(|[lo, hi]| 0f64.clamp(*lo, *hi))
            .collect();
        starts.push(zero.clone());
        while starts.len() < count {
            let point = |(z, [lo, hi]): (f64, &[f64; 2])| {
                (z + wc.spread * (lo + (hi - lo) * rng.f64() - z)).clamp(*lo, *hi)
            };
            starts.push(
                zero.iter()
                    .copied()
                    .zip(wc.parameters.values())
                    .map(point)
                    .collect(),
            );
        }
        let mut best: Option<(Vec<f64>, f64)> = None;
        let mut failed = Vec::new();
        for start in starts {
            let p = search_problem(self.base, wc, kappa, &start)?;
            // A start the FMU refuses (a fault that leaves no physical structure) is skipped.
            let o = match run(&p, self.fmu, start, self.isolation.clone(), self.stop) {
                Ok(o) => o,
                Err(e) => {
                    failed.push(e);
                    continue;
                }
            };
            if o.best.g.is_none_or(|g| g <= 0.0) {
                let value = -o.best.f * p.objective_scale;
                if best.as_ref().is_none_or(|(_, v)| value > *v) {
                    best = Some((o.best.kappa.clone(), value));
                }
            }
        }
        best.ok_or_else(|| match failed.first() {
            Some(e) => format!("worst_case: no search ended within the limits (a start failed: {e})"),
            None => "worst_case: no search ended within the limits".into(),
        })
    }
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
        let (fault, e_max) = search.worst(&kappa, &[], 0)?;
        if stopped() {
            return Err("interrupted in round 0, before any design".into());
        }
        rounds.push(Round {
            round: 0,
            e_min: None,
            e_max,
            gap: None,
            design: kappa,
            worst: fault,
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
        let (fault, e_max) = search.worst(&kappa, &faults, round)?;
        if stopped() {
            break;
        }
        let gap = (e_max - e_min) / e_max.abs();
        let r = Round {
            round,
            e_min: Some(e_min),
            e_max,
            gap: Some(gap),
            design: kappa.clone(),
            worst: fault.clone(),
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
