//! The damped BFGS metric of the tangent program (option `metric = "bfgs"`).

use super::function::Piece;

/// The damped BFGS update (Powell) of `b` with the step `kappa -> next` and the change of
/// the tangent model's Lagrangian gradient `sum_i z_i grad_i` between the two designs. The
/// pieces must correspond one to one (the same constraints in the same order, as in
/// problems whose pieces do not come from sampled envelopes); otherwise `b` is kept.
pub fn update_bfgs(b: &mut [f64], kappa: &[f64], next: &[f64], old: &[Piece], new: &[Piece], z: &[f64]) {
    let q = kappa.len();
    if old.len() != new.len() || z.len() < old.len() {
        return;
    }
    let s: Vec<f64> = next.iter().zip(kappa).map(|(a, b)| a - b).collect();
    let mut y = vec![0.0; q];
    for ((p0, p1), zi) in old.iter().zip(new).zip(z) {
        for (yj, (a, b)) in y.iter_mut().zip(p1.grad.iter().zip(&p0.grad)) {
            *yj += zi * (a - b);
        }
    }
    let sy: f64 = s.iter().zip(&y).map(|(a, b)| a * b).sum();
    let times = |b: &[f64]| -> Vec<f64> {
        (0..q)
            .map(|i| (0..q).map(|j| b[i * q + j] * s[j]).sum())
            .collect()
    };
    let mut bs = times(b);
    let mut sbs: f64 = s.iter().zip(&bs).map(|(a, b)| a * b).sum();
    if sbs <= 0.0 {
        // B s = 0 (at the start, B = 0): start from the secant scaling (y^T y / s^T y) I.
        let yy: f64 = y.iter().map(|v| v * v).sum();
        if !(sy > 0.0 && yy > 0.0) {
            return;
        }
        for i in 0..q {
            b[i * q + i] = yy / sy;
        }
        bs = times(b);
        sbs = s.iter().zip(&bs).map(|(a, b)| a * b).sum();
    }
    let theta = if sy >= 0.2 * sbs {
        1.0
    } else {
        0.8 * sbs / (sbs - sy)
    };
    let r: Vec<f64> = y
        .iter()
        .zip(&bs)
        .map(|(y, bs)| theta * y + (1.0 - theta) * bs)
        .collect();
    let sr: f64 = s.iter().zip(&r).map(|(a, b)| a * b).sum();
    if !(sr > 0.0 && sr.is_finite()) {
        return;
    }
    for i in 0..q {
        for j in 0..q {
            b[i * q + j] += r[i] * r[j] / sr - bs[i] * bs[j] / sbs;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn piece(grad: Vec<f64>) -> Piece {
        Piece {
            value: 0.0,
            grad,
            hard: true,
        }
    }

    #[test]
    fn bfgs_learns_the_curvature_of_a_quadratic() {
        // One piece, the gradient of 0.5 x^T H x: after every step the secant condition
        // B s = y holds and B stays symmetric positive definite.
        let h = [[4.0, 1.0], [1.0, 2.0]];
        let grad = |x: &[f64]| vec![h[0][0] * x[0] + h[0][1] * x[1], h[1][0] * x[0] + h[1][1] * x[1]];
        let mut b = vec![0.0; 4];
        let mut x = vec![1.0, 1.0];
        for step in [[0.5, 0.0], [0.0, 0.5], [0.3, -0.2], [-0.1, 0.4]] {
            let next = vec![x[0] + step[0], x[1] + step[1]];
            update_bfgs(
                &mut b,
                &x,
                &next,
                &[piece(grad(&x))],
                &[piece(grad(&next))],
                &[1.0],
            );
            let bs = [b[0] * step[0] + b[1] * step[1], b[2] * step[0] + b[3] * step[1]];
            let y = [grad(&next)[0] - grad(&x)[0], grad(&next)[1] - grad(&x)[1]];
            assert!(
                (bs[0] - y[0]).abs() < 1e-12 && (bs[1] - y[1]).abs() < 1e-12,
                "{b:?}"
            );
            assert!((b[1] - b[2]).abs() < 1e-12 && b[0] > 0.0 && b[0] * b[3] - b[1] * b[2] > 0.0);
            x = next;
        }
        // Negative curvature along a step (s^T y < 0) is damped: B stays positive definite.
        let next = vec![x[0] + 0.2, x[1]];
        update_bfgs(
            &mut b,
            &x,
            &next,
            &[piece(vec![1.0, 0.0])],
            &[piece(vec![0.5, 0.0])],
            &[1.0],
        );
        assert!(b[0] > 0.0 && b[0] * b[3] - b[1] * b[2] > 0.0, "{b:?}");
        // Pieces that do not correspond leave B alone.
        let kept = b.clone();
        update_bfgs(&mut b, &x, &[0.0, 0.0], &[], &[piece(vec![1.0, 1.0])], &[1.0]);
        assert_eq!(b, kept);
    }
}
