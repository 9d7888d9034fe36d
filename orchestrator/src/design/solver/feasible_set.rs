//! The exact feasible set of a problem's variables: the box, the linear rows and the L1
//! budgets, a convex polytope. The tangent program and the start projection hold it
//! through the same lifted rows (one auxiliary variable per budget term,
//! `s_k >= |c_k + a_k . h|`, `sum_k w_k s_k <= upper`); the worst-case search walks it
//! by hit-and-run and along rays to its boundary.

use super::error::NoProjection;
use super::qp::{SparseRow, constraint_matrix, tight_settings};
use crate::design::problem::l1_constraint::L1Constraint;
use crate::design::problem::linear_constraint::LinearConstraint;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};

/// Box, linear rows and L1 budgets over one vector of variables.
#[derive(Clone, Debug)]
pub struct FeasibleSet {
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    pub rows: Vec<LinearConstraint>,
    pub budgets: Vec<L1Constraint>,
}

/// Constraints on a step `h` beyond its box, over the columns `[h, s]`: `h` the `q` step
/// entries, `s` the `extra` auxiliary variables of the budgets.
#[derive(Clone, Debug, Default)]
pub struct StepConstraints {
    pub rows: Vec<SparseRow>,
    pub extra: usize,
}

fn sparse(a: impl IntoIterator<Item = f64>) -> Vec<(usize, f64)> {
    a.into_iter().enumerate().filter(|(_, v)| *v != 0.0).collect()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

impl FeasibleSet {
    /// The box widths, 1 where a variable is unbounded or fixed.
    fn widths(&self) -> Vec<f64> {
        (self.lower.iter().zip(&self.upper))
            .map(|(l, u)| if (u - l).is_finite() && u > l { u - l } else { 1.0 })
            .collect()
    }

    /// The largest violation of a row or a budget at `x` and its name (the box is not
    /// checked), none if the set has neither.
    pub fn worst(&self, x: &[f64]) -> Option<(f64, &str)> {
        let rows = self.rows.iter().map(|r| (r.violation(x), r.name.as_str()));
        let budgets = self.budgets.iter().map(|b| (b.violation(x), b.name.as_str()));
        rows.chain(budgets).max_by(|a, b| a.0.total_cmp(&b.0))
    }

    /// Whether `x` is within the box and within `tolerance` of every row and budget.
    pub fn contains(&self, x: &[f64], tolerance: f64) -> bool {
        let in_box = x
            .iter()
            .zip(self.lower.iter().zip(&self.upper))
            .all(|(v, (l, u))| l <= v && v <= u);
        in_box && self.worst(x).is_none_or(|(v, _)| v <= tolerance)
    }

    /// The rows and budgets as constraints on `h = (x - kappa) / scale` (entrywise),
    /// lifted over the budgets' auxiliary variables.
    pub fn step_constraints(&self, kappa: &[f64], scale: &[f64]) -> StepConstraints {
        let q = kappa.len();
        let mut out = StepConstraints::default();
        for r in &self.rows {
            let at = r.value(kappa);
            let scaled = || r.a.iter().zip(scale).map(|(a, s)| a * s);
            if r.upper.is_finite() {
                out.rows.push((sparse(scaled()), r.upper - at));
            }
            if r.lower.is_finite() {
                out.rows.push((sparse(scaled().map(|v| -v)), at - r.lower));
            }
        }
        for b in &self.budgets {
            let first = q + out.extra;
            for (k, a) in b.rows.iter().enumerate() {
                let c = dot(a, kappa);
                let s = (first + k, -1.0);
                let mut plus = sparse(a.iter().zip(scale).map(|(a, s)| a * s));
                let mut minus: Vec<(usize, f64)> = plus.iter().map(|&(j, v)| (j, -v)).collect();
                plus.push(s);
                minus.push(s);
                out.rows.push((plus, -c));
                out.rows.push((minus, c));
            }
            let total = b.weights.iter().enumerate().filter(|(_, w)| **w != 0.0);
            out.rows
                .push((total.map(|(k, w)| (first + k, *w)).collect(), b.upper));
            out.extra += b.rows.len();
        }
        out
    }

    /// The point nearest to `x` (Euclidean, relative to the box widths) in the set.
    pub fn project(&self, x: &[f64]) -> Result<Vec<f64>, NoProjection> {
        let q = x.len();
        // Scaled variables y = (z - x) / s, s the box widths.
        let s = self.widths();
        let lifted = self.step_constraints(x, &s);
        let mut a_rows = lifted.rows;
        for j in 0..q {
            if self.upper[j].is_finite() {
                a_rows.push((vec![(j, 1.0)], (self.upper[j] - x[j]) / s[j]));
            }
            if self.lower[j].is_finite() {
                a_rows.push((vec![(j, -1.0)], (x[j] - self.lower[j]) / s[j]));
            }
        }
        let n = q + lifted.extra;
        let (a, b) = constraint_matrix(&a_rows, n);
        let p = CscMatrix::new(
            n,
            n,
            (0..=n).map(|j| j.min(q)).collect(),
            (0..q).collect(),
            vec![1.0; q],
        );
        let cones = [NonnegativeConeT(b.len())];
        let settings = tight_settings().map_err(NoProjection)?;
        let mut solver = DefaultSolver::new(&p, &vec![0.0; n], &a, &b, &cones, settings)
            .map_err(|e| NoProjection(format!("projection setup: {e:?}")))?;
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return Err(NoProjection(
                    "the linear constraints, the L1 budgets and the bounds leave no feasible design".into(),
                ));
            }
            other => {
                return Err(NoProjection(format!(
                    "the projection onto the linear constraints failed ({other:?})"
                )));
            }
        }
        // The interior point ends within its tolerance of the boundary: clamp to the box.
        Ok((0..q)
            .map(|j| (x[j] + s[j] * solver.solution.x[j]).clamp(self.lower[j], self.upper[j]))
            .collect())
    }

    /// The chord `[t_lo, t_hi]` (`t_lo <= 0 <= t_hi`) of the line `x + t d` through the
    /// set, for `x` in it: exact for the box and the rows, to the last bits for the
    /// budgets (each convex and piecewise linear in `t`, cut by bisection).
    pub fn chord(&self, x: &[f64], d: &[f64]) -> (f64, f64) {
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut cut = |value: f64, slope: f64, lower: f64, upper: f64| {
            if slope == 0.0 {
                return;
            }
            let (a, b) = ((lower - value) / slope, (upper - value) / slope);
            let (a, b) = if slope > 0.0 { (a, b) } else { (b, a) };
            lo = lo.max(a.min(0.0));
            hi = hi.min(b.max(0.0));
        };
        for j in 0..x.len() {
            cut(x[j], d[j], self.lower[j], self.upper[j]);
        }
        for r in &self.rows {
            cut(r.value(x), dot(&r.a, d), r.lower, r.upper);
        }
        for b in &self.budgets {
            let terms: Vec<(f64, f64, f64)> = b
                .rows
                .iter()
                .zip(&b.weights)
                .map(|(a, w)| (*w, dot(a, x), dot(a, d)))
                .collect();
            let value = |t: f64| terms.iter().map(|(w, c, e)| w * (c + t * e).abs()).sum::<f64>();
            hi = reach(&value, b.upper, hi);
            lo = -reach(&|t: f64| value(-t), b.upper, -lo);
        }
        (lo, hi)
    }

    /// `count` points of the set by hit-and-run from `from` (in the set): each after
    /// `thin` moves along a random direction (scaled by the box widths) to a uniform point
    /// of its chord.
    pub fn hit_and_run(
        &self,
        from: &[f64],
        count: usize,
        thin: usize,
        rng: &mut fastrand::Rng,
    ) -> Vec<Vec<f64>> {
        let widths = self.widths();
        let mut x = from.to_vec();
        let mut out = Vec::with_capacity(count);
        for _ in 0..count {
            for _ in 0..thin {
                let d: Vec<f64> = widths.iter().map(|w| w * normal(rng)).collect();
                let (lo, hi) = self.chord(&x, &d);
                if lo.is_finite() && hi.is_finite() && hi > lo {
                    let t = lo + (hi - lo) * rng.f64();
                    let next: Vec<f64> = x.iter().zip(&d).map(|(x, d)| x + t * d).collect();
                    if self.contains(&next, 1e-12) {
                        x = next;
                    }
                }
            }
            out.push(x.clone());
        }
        out
    }

    /// The point where the ray from `from` (in the set) through `to` leaves the set, or
    /// `to` if it is inside.
    pub fn toward(&self, from: &[f64], to: &[f64]) -> Vec<f64> {
        let d: Vec<f64> = to.iter().zip(from).map(|(t, f)| t - f).collect();
        let t = self.chord(from, &d).1.min(1.0);
        from.iter().zip(&d).map(|(f, d)| f + t * d).collect()
    }
}

/// The largest `t` in `[0, limit]` with `value(t) <= upper`, for `value` convex with
/// `value(0) <= upper`: `limit` itself when it is finite and within, else by doubling and
/// bisection.
fn reach(value: &dyn Fn(f64) -> f64, upper: f64, limit: f64) -> f64 {
    if limit <= 0.0 || value(0.0) > upper {
        return 0.0;
    }
    let mut hi = limit;
    if hi.is_infinite() {
        hi = 1.0;
        while value(hi) <= upper {
            hi *= 2.0;
            if hi > 1e300 {
                return f64::INFINITY;
            }
        }
    } else if value(hi) <= upper {
        return hi;
    }
    let mut lo = 0.0;
    while hi - lo > f64::EPSILON * hi.abs() {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if value(mid) <= upper {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// A standard normal draw (Box-Muller).
fn normal(rng: &mut fastrand::Rng) -> f64 {
    let u = 1.0 - rng.f64();
    let v = rng.f64();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(a: Vec<f64>, lower: f64, upper: f64) -> LinearConstraint {
        LinearConstraint {
            name: "row".into(),
            a,
            lower,
            upper,
        }
    }

    /// |x| + |y| <= 1 in the box [-2, 2]^2, with x + y <= 0.8.
    fn diamond() -> FeasibleSet {
        FeasibleSet {
            lower: vec![-2.0; 2],
            upper: vec![2.0; 2],
            rows: vec![row(vec![1.0, 1.0], f64::NEG_INFINITY, 0.8)],
            budgets: vec![L1Constraint {
                name: "budget".into(),
                rows: vec![vec![1.0, 0.0], vec![0.0, 1.0]],
                weights: vec![1.0, 1.0],
                upper: 1.0,
            }],
        }
    }

    #[test]
    fn the_projection_is_the_nearest_feasible_point() {
        // x + y <= 1 from (1, 1) in the box [0, 2]^2 (equal widths): (0.5, 0.5).
        let set = FeasibleSet {
            lower: vec![0.0; 2],
            upper: vec![2.0; 2],
            rows: vec![row(vec![1.0, 1.0], f64::NEG_INFINITY, 1.0)],
            budgets: vec![],
        };
        let p = set.project(&[1.0, 1.0]).unwrap();
        assert!((p[0] - 0.5).abs() < 1e-9 && (p[1] - 0.5).abs() < 1e-9, "{p:?}");
        assert!(set.worst(&p).unwrap().0 < 1e-9);
        // x + y >= 5 cannot hold in the box.
        let set = FeasibleSet {
            rows: vec![row(vec![1.0, 1.0], 5.0, f64::INFINITY)],
            ..set
        };
        let e = set.project(&[1.0, 1.0]).unwrap_err().to_string();
        assert!(e.contains("no feasible design"), "{e}");
    }

    #[test]
    fn the_projection_reaches_the_l1_ball() {
        // From (2, -1.5), the nearest point of |x| + |y| <= 1 is the foot of the
        // perpendicular on its edge x - y = 1: (0.75, -0.25), inside the row x + y <= 0.8.
        let set = diamond();
        let p = set.project(&[2.0, -1.5]).unwrap();
        assert!((p[0] - 0.75).abs() < 1e-8 && (p[1] + 0.25).abs() < 1e-8, "{p:?}");
        assert!(set.contains(&p, 1e-9));
    }

    #[test]
    fn chords_end_on_the_boundary() {
        let set = diamond();
        // Along x from the origin: the budget ends it at -1, the row at 0.8.
        let (lo, hi) = set.chord(&[0.0, 0.0], &[1.0, 0.0]);
        assert!((lo + 1.0).abs() < 1e-15 && (hi - 0.8).abs() < 1e-15, "{lo} {hi}");
        // Along (1, 1): the row x + y <= 0.8 ends it at t = 0.4, the budget at -0.5.
        let (lo, hi) = set.chord(&[0.0, 0.0], &[1.0, 1.0]);
        assert!((hi - 0.4).abs() < 1e-15 && (lo + 0.5).abs() < 1e-15, "{lo} {hi}");
        let p = set.toward(&[0.0, 0.0], &[2.0, -2.0]);
        assert!((p[0] - 0.5).abs() < 1e-15 && (p[1] + 0.5).abs() < 1e-15, "{p:?}");
    }

    #[test]
    fn hit_and_run_fills_the_set_uniformly() {
        let set = diamond();
        let mut rng = fastrand::Rng::with_seed(7);
        let points = set.hit_and_run(&[0.0, 0.0], 4000, 5, &mut rng);
        assert!(points.iter().all(|p| set.contains(p, 1e-12)));
        // The set is the diamond (area 2) with the strip 0.8 < x + y <= 1 of its first
        // quadrant cut off (area 0.5 - 0.32): that quadrant holds 0.32 / 1.82 of it.
        let share = points.iter().filter(|p| p[0] > 0.0 && p[1] > 0.0).count() as f64 / 4000.0;
        assert!((share - 0.32 / 1.82).abs() < 0.02, "{share}");
        let again = set.hit_and_run(&[0.0, 0.0], 4000, 5, &mut fastrand::Rng::with_seed(7));
        assert_eq!(points, again, "seeded, so reproducible");
    }

    #[test]
    fn lifted_rows_hold_the_budget_exactly() {
        // The rows of a step h from (0.2, 0.1), at the lifted point s_k = |c_k + a_k . h|:
        // all hold for a step into the set, the budget's sum row fails for one out of it.
        let set = diamond();
        let c = set.step_constraints(&[0.2, 0.1], &[1.0, 1.0]);
        assert_eq!(c.extra, 2);
        let holds = |x: [f64; 4]| {
            c.rows
                .iter()
                .all(|(e, b)| e.iter().map(|(j, v)| v * x[*j]).sum::<f64>() <= b + 1e-15)
        };
        assert!(holds([0.3, -0.2, 0.5, 0.1]));
        assert!(!holds([0.9, 0.0, 1.1, 0.1]));
    }
}
