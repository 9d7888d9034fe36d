//! The tangent program (23) of seed 002 as a convex QP, solved with Clarabel:
//!
//! ```text
//! minimize    t + delta/2 |h|^2
//! subject to  c_i + grad_i . h <= t     for every piece i
//!             lower - kappa <= h <= upper - kappa
//!             a_j . h <= b_j                 for every linear constraint
//!             sum_k w_k |c_k + a_k . h| <= u  for every L1 budget (lifted)
//! ```
//!
//! with `c_i = phi_i - f - mu g+` for soft pieces (objective branch of the progress
//! function (16)) and `c_i = phi_i - g+` for hard ones (constraint branch).

use super::error::NoStep;
use super::feasible_set::StepConstraints;
use super::function::Piece;
use super::qp::{SparseRow, constraint_matrix, tight_settings};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};
use nalgebra::DMatrix;

/// One row `c + grad . h` of the tangent model.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub c: f64,
    pub grad: Vec<f64>,
}

/// The rows of the tangent model of `F(., kappa)` from the pieces at `kappa`. With a
/// violation objective `f = max(0, ...)` (`smooth` false) its zero branch is a row too.
pub fn model_rows(pieces: &[Piece], f: f64, g: Option<f64>, mu: f64, q: usize, smooth: bool) -> Vec<Row> {
    let g_plus = g.unwrap_or(0.0).max(0.0);
    let mut rows = Vec::new();
    if !smooth {
        rows.push(Row {
            c: -f - mu * g_plus,
            grad: vec![0.0; q],
        });
    }
    for p in pieces {
        let c = if p.hard {
            p.value - g_plus
        } else {
            p.value - f - mu * g_plus
        };
        rows.push(Row {
            c,
            grad: p.grad.clone(),
        });
    }
    rows
}

/// The value of the tangent model at `h`.
pub fn model_value(rows: &[Row], h: &[f64]) -> f64 {
    rows.iter()
        .map(|r| r.c + r.grad.iter().zip(h).map(|(a, b)| a * b).sum::<f64>())
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Solution of the tangent program.
#[derive(Clone, Debug)]
pub struct Tangent {
    /// The step.
    pub h: Vec<f64>,
    /// The model value at `h` (the predicted `F(kappa + h, kappa)`; `F(kappa, kappa) = 0`).
    pub model: f64,
    /// Multipliers of the model rows (they sum to 1 at the optimum).
    pub multipliers: Vec<f64>,
}

/// The first working set of a tangent program with many rows: its highest
/// `max(FIRST_ROWS, FIRST_ROWS_PER_VARIABLE * (q + 1))` rows; a program with no more rows
/// is solved whole.
const FIRST_ROWS: usize = 64;
/// See [`FIRST_ROWS`].
const FIRST_ROWS_PER_VARIABLE: usize = 2;

/// A left-out row holds at the step when it is at most this far (relative) above `t`.
const ROW_TOLERANCE: f64 = 1e-10;

/// Solves the tangent program `min t + h^T (delta I + B) h / 2` over the rows; `metric`
/// is `B` (row-major `q x q`, symmetric positive semidefinite; empty for none),
/// `lower`/`upper` bound `h` (may be infinite) and `constraints` are the rows and budgets
/// of the feasible set as constraints on `h` (see [`StepConstraints`]).
///
/// Most of the many rows of an envelope-heavy problem lie far below the model's maximum
/// and are inactive at the step; their constraints only cost factorization time. So a
/// large program is solved over a working set, the highest rows first; every row left out
/// is then checked at the step, those above `t` join the set and the program is solved
/// again. The same holds for the bounds of a whitened program, where each bound is a
/// dense row: it starts with none, and a bound joins when the step crosses it. The
/// program over a working set is a relaxation, so the step it ends with, once every row
/// and bound holds, is the step of the whole program (what was left out has zero
/// multipliers). A program with few rows and no metric is solved whole, at once.
pub fn solve(
    rows: &[Row],
    delta: f64,
    metric: &[f64],
    lower: &[f64],
    upper: &[f64],
    constraints: &StepConstraints,
) -> Result<Tangent, NoStep> {
    // The whitening of the metric, factored once for every program over a working set.
    let whitening = Whitening::of(delta, metric, lower.len());
    let first = FIRST_ROWS.max(FIRST_ROWS_PER_VARIABLE * (lower.len() + 1));
    let mut kept = vec![rows.len() <= first; rows.len()];
    if rows.len() > first {
        let mut order: Vec<usize> = (0..rows.len()).collect();
        order.sort_by(|&i, &j| rows[j].c.total_cmp(&rows[i].c).then(i.cmp(&j)));
        for &i in &order[..first] {
            kept[i] = true;
        }
    }
    // The bounds in the working set: all of them unless whitened.
    let mut bounded = vec![whitening.is_none(); lower.len()];
    loop {
        let set: Vec<usize> = (0..rows.len()).filter(|&i| kept[i]).collect();
        let sub: Vec<Row> = set.iter().map(|&i| rows[i].clone()).collect();
        let kept_or = |bounds: &[f64], free: f64| -> Vec<f64> {
            bounds
                .iter()
                .zip(&bounded)
                .map(|(&b, &k)| if k { b } else { free })
                .collect()
        };
        let (low, high) = (kept_or(lower, f64::NEG_INFINITY), kept_or(upper, f64::INFINITY));
        let setting = Setting {
            delta,
            metric,
            lower: &low,
            upper: &high,
            constraints,
            whitening: whitening.as_ref(),
        };
        let solved = solve_rows(&sub, setting)?;
        let t = solved.model;
        let above = |r: &Row| {
            let value = r.c + r.grad.iter().zip(&solved.h).map(|(a, b)| a * b).sum::<f64>();
            value > t + ROW_TOLERANCE * (1.0 + t.abs())
        };
        let mut grown = false;
        for (i, r) in rows.iter().enumerate() {
            if !kept[i] && above(r) {
                kept[i] = true;
                grown = true;
            }
        }
        for (j, &h) in solved.h.iter().enumerate() {
            if !bounded[j] && (h > upper[j] || h < lower[j]) {
                bounded[j] = true;
                grown = true;
            }
        }
        if !grown {
            let mut multipliers = vec![0.0; rows.len()];
            for (&i, &m) in set.iter().zip(&solved.multipliers) {
                multipliers[i] = m;
            }
            return Ok(Tangent {
                model: model_value(rows, &solved.h),
                multipliers,
                h: solved.h,
            });
        }
    }
}

/// The change of variables `h = L^-T z` with `delta I + B = L L^T` (Cholesky), under which
/// the quadratic term is `|z|^2 / 2`. A dense metric `B` makes Clarabel's `P` a dense
/// `q x q` block, factored and multiplied in every interior-point iteration; whitened,
/// `P` is diagonal and only the few rows of the program turn dense, which makes the
/// program several times cheaper to solve. Its solution is the same step.
struct Whitening {
    /// `L^-1`, lower triangular.
    inverse: DMatrix<f64>,
}

impl Whitening {
    /// The whitening of `delta I + B` (`metric` is `B`, row-major `q x q`), or `None` if
    /// there is no metric or the sum is not numerically positive definite.
    fn of(delta: f64, metric: &[f64], q: usize) -> Option<Self> {
        if metric.is_empty() {
            return None;
        }
        let m = DMatrix::from_fn(q, q, |i, j| metric[i * q + j] + if i == j { delta } else { 0.0 });
        let l = m.cholesky()?.unpack();
        let inverse = l.solve_lower_triangular(&DMatrix::identity(q, q))?;
        inverse
            .iter()
            .all(|v| v.is_finite())
            .then_some(Whitening { inverse })
    }

    /// The row `a . h` over `z`: `(L^-1 a) . z`, as the nonzero `(j, value)` entries of
    /// `a` (`j < q`) map to.
    fn row(&self, a: impl Iterator<Item = (usize, f64)>) -> Vec<(usize, f64)> {
        let q = self.inverse.nrows();
        let mut w = vec![0.0; q];
        for (j, v) in a {
            for (i, wi) in w.iter_mut().enumerate().skip(j) {
                *wi += self.inverse[(i, j)] * v;
            }
        }
        w.into_iter().enumerate().filter(|(_, v)| *v != 0.0).collect()
    }

    /// The step `h = L^-T z`.
    fn step(&self, z: &[f64]) -> Vec<f64> {
        let q = z.len();
        (0..q)
            .map(|j| (j..q).map(|i| self.inverse[(i, j)] * z[i]).sum())
            .collect()
    }
}

/// What a tangent program has besides its rows (the arguments of [`solve`], and the
/// metric's whitening if it has one).
#[derive(Clone, Copy)]
struct Setting<'a> {
    delta: f64,
    metric: &'a [f64],
    lower: &'a [f64],
    upper: &'a [f64],
    constraints: &'a StepConstraints,
    whitening: Option<&'a Whitening>,
}

/// The tangent program over all of `rows` (see [`solve`]): whitened when there is a
/// metric, and solved again as it stands if the whitened program is not solved to the
/// full tolerance (an interior point on an ill-conditioned metric may stall short of it).
fn solve_rows(rows: &[Row], setting: Setting) -> Result<Tangent, NoStep> {
    if setting.whitening.is_some()
        && let Ok((tangent, SolverStatus::Solved)) = solve_program(rows, setting)
    {
        return Ok(tangent);
    }
    let plain = Setting {
        whitening: None,
        ..setting
    };
    solve_program(rows, plain).map(|(tangent, _)| tangent)
}

/// The tangent program over `rows`, in the variables `z` of the setting's whitening if
/// it has one; with the interior point's status.
fn solve_program(rows: &[Row], setting: Setting) -> Result<(Tangent, SolverStatus), NoStep> {
    let Setting {
        delta,
        metric,
        lower,
        upper,
        constraints,
        whitening,
    } = setting;
    let q = lower.len();
    // Variables: t, then h (z when whitened), then the budgets' auxiliary variables.
    let n = q + 1 + constraints.extra;
    // The entries over the variables of a row whose entries `(j, v)` are over h (`j < q`)
    // and the auxiliary variables (`j >= q`).
    let over_variables = |entries: &mut dyn Iterator<Item = (usize, f64)>| -> Vec<(usize, f64)> {
        match whitening {
            None => entries.map(|(j, v)| (j + 1, v)).collect(),
            Some(w) => {
                let (on_h, aux): (Vec<_>, Vec<_>) = entries.partition(|&(j, _)| j < q);
                let mut row: Vec<_> = w
                    .row(on_h.into_iter())
                    .into_iter()
                    .map(|(j, v)| (j + 1, v))
                    .collect();
                row.extend(aux.into_iter().map(|(j, v)| (j + 1, v)));
                row
            }
        }
    };
    // Constraint rows: model rows, the feasible set's, then finite bounds.
    let mut a_rows: Vec<SparseRow> = rows
        .iter()
        .map(|r| {
            let mut entries = vec![(0, -1.0)];
            entries.extend(over_variables(
                &mut r.grad.iter().copied().enumerate().filter(|(_, g)| *g != 0.0),
            ));
            (entries, -r.c)
        })
        .collect();
    for (entries, b) in &constraints.rows {
        a_rows.push((over_variables(&mut entries.iter().copied()), *b));
    }
    for j in 0..q {
        if upper[j].is_finite() {
            a_rows.push((over_variables(&mut std::iter::once((j, 1.0))), upper[j]));
        }
        if lower[j].is_finite() {
            a_rows.push((over_variables(&mut std::iter::once((j, -1.0))), -lower[j]));
        }
    }
    let (a, b) = constraint_matrix(&a_rows, n);
    let m = b.len();
    // Upper triangle of P = blkdiag(0, delta I + B), column by column (the identity when
    // whitened).
    let (mut pcol, mut prow, mut pval) = (vec![0usize, 0], Vec::new(), Vec::new());
    for j in 0..q {
        for i in 0..=j {
            let diagonal = if i == j { 1.0 } else { 0.0 };
            let v = match whitening {
                Some(_) => diagonal,
                None if metric.is_empty() => delta * diagonal,
                None => metric[i * q + j] + delta * diagonal,
            };
            if v != 0.0 {
                prow.push(i + 1);
                pval.push(v);
            }
        }
        pcol.push(prow.len());
    }
    pcol.resize(n + 1, prow.len());
    let p = CscMatrix::new(n, n, pcol, prow, pval);
    let mut lin = vec![0.0; n];
    lin[0] = 1.0;
    let settings = tight_settings().map_err(NoStep)?;
    let cones = [NonnegativeConeT(m)];
    let mut solver = DefaultSolver::new(&p, &lin, &a, &b, &cones, settings)
        .map_err(|e| NoStep(format!("QP setup: {e:?}")))?;
    solver.solve();
    // A stalled interior point (insufficient progress, iteration cap) still returns its
    // last iterate; it is only a search direction, which the line search accepts or not.
    match solver.solution.status {
        SolverStatus::Solved
        | SolverStatus::AlmostSolved
        | SolverStatus::InsufficientProgress
        | SolverStatus::MaxIterations => {}
        other => return Err(NoStep(format!("the tangent QP was not solved ({other:?})"))),
    }
    let x = &solver.solution.x[1..=q];
    let h = match whitening {
        None => x.to_vec(),
        Some(w) => w.step(x),
    };
    if h.iter().any(|v| !v.is_finite()) {
        return Err(NoStep(format!(
            "the tangent QP was not solved ({:?})",
            solver.solution.status
        )));
    }
    let tangent = Tangent {
        model: model_value(rows, &h),
        multipliers: solver.solution.z[..rows.len()].to_vec(),
        h,
    };
    Ok((tangent, solver.solution.status))
}

#[cfg(test)]
mod tests {
    use super::super::feasible_set::FeasibleSet;
    use super::*;
    use crate::design::problem::l1_constraint::L1Constraint;

    fn rows() -> Vec<Row> {
        vec![
            Row {
                c: 0.0,
                grad: vec![1.0, 0.0],
            },
            Row {
                c: -0.1,
                grad: vec![-1.0, 2.0],
            },
            Row {
                c: -0.5,
                grad: vec![0.0, -1.0],
            },
        ]
    }

    /// KKT of min t + d/2 |h|^2, s.t. c_i + g_i h <= t: sum lambda = 1,
    /// d h + sum lambda_i g_i = 0, lambda >= 0, lambda_i (c_i + g_i h - t) = 0.
    #[test]
    fn the_solution_satisfies_the_kkt_conditions() {
        let inf = [f64::INFINITY; 2];
        let r = rows();
        let delta = 2.0;
        let sol = solve(
            &r,
            delta,
            &[],
            &inf.map(|x: f64| -x),
            &inf,
            &StepConstraints::default(),
        )
        .unwrap();
        let lam = &sol.multipliers;
        assert!((lam.iter().sum::<f64>() - 1.0).abs() < 1e-8, "{lam:?}");
        for j in 0..2 {
            let stat = delta * sol.h[j] + lam.iter().zip(&r).map(|(l, row)| l * row.grad[j]).sum::<f64>();
            assert!(stat.abs() < 1e-8, "stationarity {j}: {stat}");
        }
        for (l, row) in lam.iter().zip(&r) {
            let slack = sol.model - (row.c + row.grad.iter().zip(&sol.h).map(|(a, b)| a * b).sum::<f64>());
            assert!(
                *l >= -1e-10 && (l * slack).abs() < 1e-8,
                "complementarity: {l} * {slack}"
            );
        }
        assert!(sol.model < 0.0, "a descent step: {}", sol.model);
    }

    #[test]
    fn bounds_limit_the_step() {
        let r = vec![Row {
            c: 0.0,
            grad: vec![-1.0],
        }];
        let sol = solve(&r, 1e-3, &[], &[-0.2], &[0.25], &StepConstraints::default()).unwrap();
        assert!((sol.h[0] - 0.25).abs() < 1e-7, "{:?}", sol.h);
    }

    #[test]
    fn halfspaces_limit_the_step() {
        // Descent along x + y, cut by x + 2 y <= 0.1: the step ends on the cut.
        let r = vec![Row {
            c: 0.0,
            grad: vec![-1.0, -1.0],
        }];
        let inf = [f64::INFINITY; 2];
        let cut = StepConstraints {
            rows: vec![(vec![(0, 1.0), (1, 2.0)], 0.1)],
            extra: 0,
        };
        let sol = solve(&r, 1e-2, &[], &[-1.0, -1.0], &inf, &cut).unwrap();
        let on_cut = sol.h[0] + 2.0 * sol.h[1];
        assert!((on_cut - 0.1).abs() < 1e-7, "{:?}", sol.h);
        let free = solve(&r, 1e-2, &[], &[-1.0, -1.0], &inf, &StepConstraints::default()).unwrap();
        assert!(free.h[0] + 2.0 * free.h[1] > 0.2, "{:?}", free.h);
    }

    #[test]
    fn an_l1_budget_limits_the_step_exactly() {
        // Descent along 2x + y from (0.1, 0) with |x| + |y| <= 0.5: the step ends on the
        // vertex x = 0.5, y = 0 of the budget, not short of its kink.
        let set = FeasibleSet {
            lower: vec![-1.0; 2],
            upper: vec![1.0; 2],
            rows: vec![],
            budgets: vec![L1Constraint {
                name: "budget".into(),
                rows: vec![vec![1.0, 0.0], vec![0.0, 1.0]],
                weights: vec![1.0, 1.0],
                upper: 0.5,
            }],
        };
        let r = vec![Row {
            c: 0.0,
            grad: vec![-2.0, -1.0],
        }];
        let inf = [f64::INFINITY; 2];
        let c = set.step_constraints(&[0.1, 0.0], &[1.0, 1.0]);
        let sol = solve(&r, 1e-4, &[], &inf.map(|x: f64| -x), &inf, &c).unwrap();
        assert!(
            (sol.h[0] - 0.4).abs() < 1e-7 && sol.h[1].abs() < 1e-7,
            "{:?}",
            sol.h
        );
    }

    /// A program under a dense, badly conditioned metric (rank 2 of 4 plus a small delta),
    /// with bounds on both sides, a half-space and an L1 budget.
    struct DenseProgram {
        metric: Vec<f64>,
        rows: Vec<Row>,
        constraints: StepConstraints,
        lower: [f64; 4],
        upper: [f64; 4],
    }

    impl DenseProgram {
        const DELTA: f64 = 1e-4;

        /// The program as it stands, with every bound and no whitening.
        fn plain(&self) -> Setting<'_> {
            Setting {
                delta: Self::DELTA,
                metric: &self.metric,
                lower: &self.lower,
                upper: &self.upper,
                constraints: &self.constraints,
                whitening: None,
            }
        }
    }

    fn dense_program() -> DenseProgram {
        let q = 4;
        let (u, v) = ([1.0, 2.0, -1.0, 0.5], [0.0, 1.0, 3.0, -2.0]);
        let metric: Vec<f64> = (0..q * q)
            .map(|k| {
                let (i, j) = (k / q, k % q);
                5.0 * u[i] * u[j] + 0.5 * v[i] * v[j]
            })
            .collect();
        let r = vec![
            Row {
                c: 0.0,
                grad: vec![-1.0, 0.3, 0.2, -0.7],
            },
            Row {
                c: -0.2,
                grad: vec![0.5, -1.0, 0.0, 0.4],
            },
            Row {
                c: -0.4,
                grad: vec![0.0, 0.0, -1.0, 0.0],
            },
        ];
        let set = FeasibleSet {
            lower: vec![-1.0; q],
            upper: vec![1.0; q],
            rows: vec![],
            budgets: vec![L1Constraint {
                name: "budget".into(),
                rows: vec![vec![1.0, 0.0, 1.0, 0.0], vec![0.0, 1.0, 0.0, -1.0]],
                weights: vec![1.0, 2.0],
                upper: 0.9,
            }],
        };
        let mut c = set.step_constraints(&[0.1, 0.0, -0.1, 0.2], &[1.0; 4]);
        c.rows.push((vec![(0, 1.0), (1, 1.0), (3, 1.0)], 0.3));
        let (lower, upper) = (
            [-0.5, -0.25, -2.0, f64::NEG_INFINITY],
            [0.4, 0.6, f64::INFINITY, 0.5],
        );
        DenseProgram {
            metric,
            rows: r,
            constraints: c,
            lower,
            upper,
        }
    }

    /// The whitened program and the program as it stands give the same step and
    /// multipliers.
    #[test]
    fn a_whitened_program_has_the_step_of_the_program_as_it_stands() {
        let q = 4;
        let program = dense_program();
        let (metric, r) = (&program.metric, &program.rows);
        let w = Whitening::of(DenseProgram::DELTA, metric, q).expect("positive definite");
        let plain = program.plain();
        let white = Setting {
            whitening: Some(&w),
            ..plain
        };
        let (white, status) = solve_program(r, white).unwrap();
        let (plain, _) = solve_program(r, plain).unwrap();
        assert_eq!(status, SolverStatus::Solved);
        for (a, b) in white.h.iter().zip(&plain.h) {
            assert!((a - b).abs() < 1e-7, "{:?} against {:?}", white.h, plain.h);
        }
        for (a, b) in white.multipliers.iter().zip(&plain.multipliers) {
            assert!(
                (a - b).abs() < 1e-7,
                "{:?}",
                (&white.multipliers, &plain.multipliers)
            );
        }
        assert!(
            plain.h.iter().any(|h| h.abs() > 0.1),
            "a step that moves: {:?}",
            plain.h
        );
        assert!(Whitening::of(0.0, metric, q).is_none(), "singular: no whitening");
    }

    #[test]
    fn a_whitened_program_ends_with_the_bounds_its_step_reaches() {
        let mut program = dense_program();
        // Tighter than the free step of the program (0.13 and 0.19 in h3 and h4).
        program.upper = [0.4, 0.6, 0.1, 0.1];
        let (r, lower, upper) = (&program.rows, program.lower, program.upper);
        let (whole, _) = solve_program(r, program.plain()).unwrap();
        let active = (0..4)
            .filter(|&j| (whole.h[j] - upper[j]).abs() < 1e-7 || (whole.h[j] - lower[j]).abs() < 1e-7)
            .count();
        assert!(active > 0, "a bound binds: {:?}", whole.h);
        let step = solve(
            r,
            DenseProgram::DELTA,
            &program.metric,
            &lower,
            &upper,
            &program.constraints,
        )
        .unwrap();
        for (a, b) in step.h.iter().zip(&whole.h) {
            assert!((a - b).abs() < 1e-7, "{:?} against {:?}", step.h, whole.h);
        }
        for (j, h) in step.h.iter().enumerate() {
            assert!(*h <= upper[j] + 1e-9 && *h >= lower[j] - 1e-9, "{:?}", step.h);
        }
    }

    #[test]
    fn model_rows_follow_the_progress_function() {
        let pieces = vec![
            Piece {
                value: 0.3,
                grad: vec![1.0],
                hard: false,
            },
            Piece {
                value: 0.2,
                grad: vec![2.0],
                hard: true,
            },
        ];
        // Infeasible (g = 0.2 > 0): soft rows shift by -f - mu g, hard by -g.
        let r = model_rows(&pieces, 0.3, Some(0.2), 1.0, 1, false);
        assert_eq!(r.iter().map(|r| r.c).collect::<Vec<_>>(), [-0.5, 0.3 - 0.5, 0.0]);
        assert!((model_value(&r, &[0.0])).abs() < 1e-15, "F(kappa, kappa) = 0");
        // Feasible: g+ = 0.
        let r = model_rows(&pieces, 0.3, Some(-0.1), 1.0, 1, false);
        assert_eq!(r[2].c, 0.2);
    }

    /// Rows whose constant is low but whose gradient is steep: the first working set
    /// (the highest constants) misses the rows active at the step, which then join it.
    #[test]
    fn a_working_set_ends_at_the_step_of_the_whole_program() {
        let q = 4;
        let rows: Vec<Row> = (0..400)
            .map(|i| {
                let x = i as f64;
                if i % 100 == 99 {
                    Row {
                        c: -0.5,
                        grad: vec![10.0, 3.0, -2.0, 1.0],
                    }
                } else {
                    Row {
                        c: -1e-3 * x,
                        grad: (0..q)
                            .map(|j| -1.0 + 0.3 * ((x + 1.0) * (j as f64 + 0.5)).sin())
                            .collect(),
                    }
                }
            })
            .collect();
        let (lower, upper) = ([-1.0; 4], [1.0; 4]);
        let none = StepConstraints::default();
        let setting = Setting {
            delta: 0.1,
            metric: &[],
            lower: &lower,
            upper: &upper,
            constraints: &none,
            whitening: None,
        };
        let whole = solve_rows(&rows, setting).unwrap();
        let set = solve(&rows, 0.1, &[], &lower, &upper, &none).unwrap();
        let first = FIRST_ROWS.max(FIRST_ROWS_PER_VARIABLE * (q + 1));
        let mut highest: Vec<usize> = (0..rows.len()).collect();
        highest.sort_by(|&i, &j| rows[j].c.total_cmp(&rows[i].c));
        let active: Vec<usize> = (0..rows.len()).filter(|&i| whole.multipliers[i] > 1e-6).collect();
        assert!(
            active.iter().any(|i| !highest[..first].contains(i)),
            "an active row is outside the first working set: {active:?}"
        );
        for (a, b) in set.h.iter().zip(&whole.h) {
            assert!((a - b).abs() < 1e-7, "{:?} against {:?}", set.h, whole.h);
        }
        assert!((set.model - whole.model).abs() < 1e-9);
        assert_eq!(set.multipliers.len(), rows.len());
        assert!((set.multipliers.iter().sum::<f64>() - 1.0).abs() < 1e-8);
    }
}
