//! The continuous Lyapunov equation `A X + X A^T + Q = 0` for a stable `A`, by the
//! matrix sign function (Roberts 1971) with Byers' determinant scaling.
//!
//! `Z = [[A, Q], [0, -A^T]]` has `sign(Z) = [[-I, 2 X], [0, I]]` when `A` is stable; the
//! Newton iteration `Z <- (c Z + Z^-1 / c) / 2` keeps the block structure, so it runs on
//! `E <- (c E + E^-1 / c) / 2`, `G <- (c G + E^-1 G E^-T / c) / 2` from `E = A`, `G = Q`,
//! with `c = |det E|^(-1/n)`, and `X = G / 2` once `E = -I`. It needs only LU inverses and
//! converges quadratically (about ten iterations here). A Schur-based (Bartels-Stewart)
//! solver would also handle unstable `A`, but no maintained Rust crate exposes a robust
//! Schur form (faer keeps its own private; nalgebra's fails to converge on ordinary
//! closed loops with repeated poles), and the design loop needs Gramians of stable closed
//! loops only.

use super::error::NormError;
use nalgebra::DMatrix;

/// Solves `A X + X A^T + Q = 0` for a stable `A` and symmetric `Q`; `X` is symmetric.
pub fn solve(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, NormError> {
    let [x] = sign_iteration(a, [(q, Side::Left)])?;
    Ok(x)
}

/// Solves `A X + X A^T + P = 0` and `A^T Y + Y A + Q = 0` (the two Gramians of one
/// system) in one sign iteration of `A`, for a stable `A` and symmetric `P`, `Q`.
pub fn solve_both(
    a: &DMatrix<f64>,
    p: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), NormError> {
    let [x, y] = sign_iteration(a, [(p, Side::Left), (q, Side::Right)])?;
    Ok((x, y))
}

/// Which equation a right-hand side belongs to: `A X + X A^T` (left) or `A^T Y + Y A` (right).
#[derive(Clone, Copy)]
enum Side {
    Left,
    Right,
}

/// The sign iteration of `A`, carrying each right-hand side's `G` along with it (the
/// equation of `A^T` has the iterates `E^T`, so it shares their inverses).
fn sign_iteration<const K: usize>(
    a: &DMatrix<f64>,
    rhs: [(&DMatrix<f64>, Side); K],
) -> Result<[DMatrix<f64>; K], NormError> {
    let n = a.nrows();
    if n == 0 {
        return Ok(std::array::from_fn(|_| DMatrix::zeros(0, 0)));
    }
    let mut e = a.clone();
    let mut g: [DMatrix<f64>; K] = std::array::from_fn(|k| rhs[k].0.clone());
    let identity = DMatrix::<f64>::identity(n, n);
    for _ in 0..100 {
        let lu = e.clone().lu();
        let log_det: f64 = lu.u().diagonal().iter().map(|d| d.abs().ln()).sum();
        let inv = lu.try_inverse().ok_or_else(|| {
            NormError::Undefined("the Lyapunov equation is singular: A has an eigenvalue at zero".into())
        })?;
        let c = (-log_det / n as f64).exp();
        let c = if c.is_finite() && c > 0.0 { c } else { 1.0 };
        let inv_t = inv.transpose();
        for (g, (_, side)) in g.iter_mut().zip(&rhs) {
            let moved = match side {
                Side::Left => &inv * &*g * &inv_t,
                Side::Right => &inv_t * &*g * &inv,
            };
            *g = (&*g * c + moved / c) * 0.5;
        }
        let next_e = (&e * c + &inv / c) * 0.5;
        let change = (&next_e - &e).norm();
        e = next_e;
        if !e.iter().all(|v| v.is_finite()) {
            break;
        }
        if change <= 1e-13 * e.norm() {
            if (&e + &identity).norm() > 1e-8 * (n as f64).sqrt() {
                return Err(NormError::Undefined(
                    "the Lyapunov equation needs a stable A (the sign iteration did not reach -I)".into(),
                ));
            }
            return Ok(g.map(|g| {
                let x = g * 0.5;
                (&x + x.transpose()) * 0.5
            }));
        }
    }
    Err(NormError::NoConvergence(
        "the Lyapunov sign iteration did not converge (is A stable?)".into(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::norms::testing::{Rng, stable};

    #[test]
    fn residual_is_at_rounding_level_for_orders_2_to_30() {
        let mut rng = Rng(7);
        for n in [2, 3, 5, 8, 13, 21, 30] {
            let g = stable(&mut rng, n, 2, 2, false);
            let q = &g.b * g.b.transpose();
            let x = solve(&g.a, &q).unwrap();
            let r = &g.a * &x + &x * g.a.transpose() + &q;
            let scale = g.a.norm() * x.norm() + q.norm();
            assert!(
                r.norm() < 1e-12 * scale,
                "n = {n}: residual {:e}",
                r.norm() / scale
            );
            // The controllability Gramian of a stable system is positive semidefinite.
            let min = x.symmetric_eigenvalues().min();
            assert!(min > -1e-10 * x.norm(), "n = {n}: eigenvalue {min}");
        }
    }

    #[test]
    fn both_gramians_in_one_iteration_solve_their_equations() {
        let mut rng = Rng(11);
        for n in [1, 4, 9, 24] {
            let g = stable(&mut rng, n, 2, 3, false);
            let (p, q) = (&g.b * g.b.transpose(), g.c.transpose() * &g.c);
            let (x, y) = solve_both(&g.a, &p, &q).unwrap();
            let at = g.a.transpose();
            for (r, scale) in [
                (&g.a * &x + &x * &at + &p, g.a.norm() * x.norm() + p.norm()),
                (&at * &y + &y * &g.a + &q, g.a.norm() * y.norm() + q.norm()),
            ] {
                assert!(
                    r.norm() < 1e-12 * scale,
                    "n = {n}: residual {:e}",
                    r.norm() / scale
                );
            }
            assert_eq!(x, solve(&g.a, &p).unwrap(), "n = {n}: the same iterates as alone");
        }
        assert!(
            solve_both(
                &DMatrix::identity(2, 2),
                &DMatrix::identity(2, 2),
                &DMatrix::identity(2, 2)
            )
            .is_err()
        );
    }

    #[test]
    fn repeated_poles_and_a_scalar_equation() {
        // -2 x - 2 x + 4 = 0 -> x = 1.
        let x = solve(
            &DMatrix::from_element(1, 1, -2.0),
            &DMatrix::from_element(1, 1, 4.0),
        )
        .unwrap();
        assert!((x[(0, 0)] - 1.0).abs() < 1e-15);
        // A Jordan block at -1 (defective): X from the closed form.
        let a = DMatrix::from_row_slice(2, 2, &[-1.0, 1.0, 0.0, -1.0]);
        let q = DMatrix::identity(2, 2);
        let x = solve(&a, &q).unwrap();
        let r = &a * &x + &x * a.transpose() + &q;
        assert!(r.norm() < 1e-14, "{r}");
        for unstable in [
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, 0.0]),
            DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]),
        ] {
            assert!(solve(&unstable, &DMatrix::identity(2, 2)).is_err());
        }
    }
}
