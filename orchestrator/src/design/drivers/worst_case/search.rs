//! The search of a design's worst fault over the fault set (the box of
//! `worst_case.parameters`, the linear rows and the L1 budgets over them, all exact):
//!
//! 1. candidates spread over the whole set: the known worst faults, the fault-free point,
//!    every box corner pulled back along its ray onto the set's boundary (the extreme
//!    faults), and hit-and-run points of the set;
//! 2. one simulation of each (in parallel), the objective `Gamma` and the limits;
//! 3. local maximizations (whole runs of Algorithm 1 on the search problem, on the
//!    backend: [`Backend::optimize`]) from the candidates that are the best of their
//!    neighbourhood (one per ridge the samples see), the best first, then from the best
//!    of the others;
//! 4. the largest value found, with its evidence: how many local searches ran and how many
//!    ended within 0.1% of it.

use crate::design::drivers::error::DriverError;
use crate::design::eval::EvalError;
use crate::design::eval::optimize::feasible_set;
use crate::design::eval::runner::Backend;
use crate::design::problem::Derived;
use crate::design::problem::Problem;
use crate::design::problem::derived::{derive, fault_order};
use crate::design::problem::worst_case::WorstCase;
use crate::design::solver::error::SolverError;
use crate::design::solver::feasible_set::FeasibleSet;
use crate::fmu::Fmu;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::AtomicBool;

/// Local searches ending within this relative distance of the best value agree with it.
const AGREEMENT: f64 = 1e-3;

/// Box corners are all candidates up to this dimension; above it, this many random ones.
const ALL_CORNERS: usize = 10;

/// How a search's worst fault was found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evidence {
    /// Candidate faults simulated (known worst faults, the fault-free point, boundary
    /// points of the box corners, hit-and-run points).
    pub candidates: usize,
    /// Local maximizations run from the best candidates.
    pub starts: usize,
    /// Of those, how many ended within 0.1% of the worst value found.
    pub within: usize,
    /// Candidates and local searches the FMU refused or that ended outside the limits
    /// (skipped).
    pub failed: usize,
}

/// What every search of a run shares.
pub struct Search<'a> {
    pub base: &'a Problem,
    pub wc: &'a WorstCase,
    pub fmu: &'a Fmu,
    pub backend: Backend,
    pub stop: &'a AtomicBool,
}

/// The worst fault found (in the order of `worst_case.parameters`), its value and how it
/// was found.
pub struct Found {
    pub fault: Vec<f64>,
    pub value: f64,
    pub evidence: Evidence,
}

/// The candidates to start `count` local searches from: first those whose value is the
/// largest among their `k` nearest neighbours (distances relative to the spread of the
/// candidates in each coordinate), the best first; then the best of the others. A
/// candidate without a value (failed, or outside the limits) is never chosen.
fn local_starts(candidates: &[Vec<f64>], values: &[Option<f64>], count: usize, k: usize) -> Vec<usize> {
    let valued: Vec<usize> = (0..candidates.len()).filter(|&i| values[i].is_some()).collect();
    let d = candidates.first().map_or(0, Vec::len);
    let n = valued.len() as f64;
    let spread: Vec<f64> = (0..d)
        .map(|j| {
            let mean = valued.iter().map(|&i| candidates[i][j]).sum::<f64>() / n;
            let var = valued
                .iter()
                .map(|&i| (candidates[i][j] - mean).powi(2))
                .sum::<f64>()
                / n;
            if var > 0.0 { var.sqrt() } else { 1.0 }
        })
        .collect();
    let distance = |a: &[f64], b: &[f64]| -> f64 {
        (a.iter().zip(b).zip(&spread))
            .map(|((a, b), s)| ((a - b) / s).powi(2))
            .sum::<f64>()
    };
    let value = |i: usize| values[i].expect("valued");
    let mut order = valued.clone();
    order.sort_by(|&a, &b| value(b).total_cmp(&value(a)).then(a.cmp(&b)));
    let is_peak = |i: usize| {
        let mut near: Vec<(f64, usize)> = (valued.iter())
            .filter(|&&j| j != i)
            .map(|&j| (distance(&candidates[i], &candidates[j]), j))
            .collect();
        near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        near.iter().take(k).all(|&(_, j)| value(j) <= value(i))
    };
    let (peaks, others): (Vec<usize>, Vec<usize>) = order.into_iter().partition(|&i| is_peak(i));
    peaks.into_iter().chain(others).take(count).collect()
}

/// The box corners of `set` (all of them, or `count` seeded random ones in high dimension).
fn corners(set: &FeasibleSet, count: usize, rng: &mut fastrand::Rng) -> Vec<Vec<f64>> {
    let d = set.lower.len();
    let corner = |bits: &dyn Fn(usize) -> bool| -> Vec<f64> {
        (0..d)
            .map(|j| if bits(j) { set.upper[j] } else { set.lower[j] })
            .collect()
    };
    if d <= ALL_CORNERS {
        (0..1usize << d).map(|m| corner(&|j| m >> j & 1 == 1)).collect()
    } else {
        (0..count)
            .map(|_| {
                let bits: Vec<bool> = (0..d).map(|_| rng.bool()).collect();
                corner(&|j| bits[j])
            })
            .collect()
    }
}

impl Search<'_> {
    /// The worst fault of design `kappa` over the fault set; `known` are the worst faults
    /// of earlier rounds (in the order of `worst_case.parameters`), each a candidate.
    pub fn worst(&self, kappa: &[f64], known: &[Vec<f64>], round: usize) -> Result<Found, DriverError> {
        let wc = self.wc;
        let p = derive(
            self.base,
            &Derived::Search {
                design: kappa.to_vec(),
            },
        )?;
        let ev = self.backend.evaluator(&p, self.fmu, false)?;
        let order = fault_order(&p, wc);
        let to_search = |f: &[f64]| -> Vec<f64> { order.iter().map(|&k| f[k]).collect() };
        let to_faults = |x: &[f64]| -> Vec<f64> {
            let mut f = vec![0.0; x.len()];
            for (j, &k) in order.iter().enumerate() {
                f[k] = x[j];
            }
            f
        };
        let set = feasible_set(&p);
        let d = set.lower.len();
        let mut rng = fastrand::Rng::with_seed(wc.seed.wrapping_add(round as u64));

        let zero: Vec<f64> = (set.lower.iter().zip(&set.upper))
            .map(|(l, u)| 0f64.clamp(*l, *u))
            .collect();
        let center = if set.contains(&zero, 0.0) {
            zero
        } else {
            set.project(&zero)
                .map_err(|e| DriverError::WorstCase(format!("worst_case: the fault set is empty: {e}")))?
        };
        let mut candidates: Vec<Vec<f64>> = known.iter().map(|f| to_search(f)).collect();
        candidates.push(center.clone());
        let samples = wc.samples_for(d);
        for c in corners(&set, samples, &mut rng) {
            candidates.push(set.toward(&center, &c));
        }
        candidates.extend(set.hit_and_run(&center, samples, d, &mut rng));

        // One simulation per candidate: the objective where the limits hold.
        let scale = p.objective_scale;
        let value_at = |x: &[f64]| -> Result<Option<f64>, EvalError> {
            let point = ev.evaluate(x)?;
            Ok(point.g.is_none_or(|g| g <= 0.0).then_some(-point.f * scale))
        };
        let screened: Vec<Option<f64>> = self.backend.install(|| {
            (candidates.par_iter())
                .map(|x| value_at(x).ok().flatten())
                .collect()
        });
        let mut failed = screened.iter().filter(|v| v.is_none()).count();

        // Local searches from the best candidates that are each the best of their
        // neighbourhood (one per ridge the samples see), then from the best of the others.
        let chosen = local_starts(&candidates, &screened, wc.starts_for(d), 2 * d);
        // An interior-point step may end a hair outside a row or budget: the end is pulled
        // back along its ray from the center onto the set and simulated there.
        // Each end and its value (none where the limits fail).
        type End = Result<(Vec<f64>, Option<f64>), SolverError<EvalError>>;
        let local: Vec<End> = self.backend.install(|| {
            (chosen.par_iter())
                .map(|&i| {
                    let o = (self
                        .backend
                        .optimize(&p, self.fmu, &candidates[i], false, self.stop)?)
                    .outcome;
                    if set.contains(&o.best.kappa, 0.0) {
                        let feasible = o.best.g.is_none_or(|g| g <= 0.0);
                        return Ok((o.best.kappa.clone(), feasible.then_some(-o.best.f * scale)));
                    }
                    let x = set.toward(&center, &o.best.kappa);
                    let value = value_at(&x).map_err(SolverError::Function)?;
                    Ok((x, value))
                })
                .collect()
        });
        let mut best: Option<(Vec<f64>, f64)> = None;
        for (x, v) in candidates.iter().zip(&screened) {
            if let Some(v) = *v
                && best.as_ref().is_none_or(|(_, b)| v > *b)
            {
                best = Some((x.clone(), v));
            }
        }
        let mut ends = Vec::new();
        let mut first_error = None;
        for r in local {
            match r {
                Ok((x, Some(v))) => {
                    if best.as_ref().is_none_or(|(_, b)| v > *b) {
                        best = Some((x, v));
                    }
                    ends.push(v);
                }
                Ok((_, None)) => failed += 1,
                Err(e) => {
                    failed += 1;
                    first_error.get_or_insert(e);
                }
            }
        }
        let (x, value) = best.ok_or_else(|| {
            DriverError::WorstCase(match first_error {
                Some(e) => format!("worst_case: no candidate fault met the limits (a search failed: {e})"),
                None => "worst_case: no candidate fault met the limits".into(),
            })
        })?;
        let within = (ends.iter())
            .filter(|v| **v >= value - AGREEMENT * value.abs())
            .count();
        Ok(Found {
            fault: to_faults(&x),
            value,
            evidence: Evidence {
                candidates: candidates.len(),
                starts: ends.len(),
                within,
                failed,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn local_starts_take_one_peak_per_ridge_before_the_shoulders() {
        // Two ridges on a line, the higher one with a high shoulder: the second start goes
        // to the lower ridge's peak (x = 8), not to the shoulder (x = 3); a failed
        // candidate (x = 5) is never chosen.
        let xs: Vec<Vec<f64>> = (0..11).map(|x| vec![x as f64]).collect();
        let values = [1.0, 3.0, 5.0, 4.5, 2.0, f64::NAN, 2.0, 3.0, 4.0, 3.0, 1.0];
        let values: Vec<Option<f64>> = values.iter().map(|v| (!v.is_nan()).then_some(*v)).collect();
        assert_eq!(local_starts(&xs, &values, 2, 2), [2, 8]);
        // Past the peaks, the best of the others in value order.
        assert_eq!(local_starts(&xs, &values, 4, 2), [2, 8, 3, 1]);
    }
}
