//! The time-optimal rest-to-rest slew by duality, with the number of switches free.
//!
//! With the origin of time at mid-maneuver and the torque `u = U0 v`, `|v| <= 1`, odd in
//! time (the optimal slew is antisymmetric, Ref. 26 of seed 000), the control-design model
//! ends at rest at `theta*` after `2T` exactly when `-2 int_0^T tau v = theta* J* / U0`
//! and `int_0^T sin(w_i tau) v = 0` for every retained mode: (7) and (11). The largest
//! slew that `2T` allows is therefore a linear program in `v`, and its dual is an L1
//! approximation over the multipliers `lambda`:
//!
//! `max -int_0^T tau v  =  min_lambda F(lambda, T),  F = int_0^T |h|,
//!  h(tau) = tau - sum lambda_i sin(w_i tau),`
//!
//! attained by `v = -sign h`. `F` is convex in `lambda` and its minimum grows with `T`, so
//! the time-optimal half time is the one `T*` where that minimum equals
//! `theta* J* / (2 U0)`, and the switches are the zeros of `h` in `(0, T*)`, as many as
//! there are. Newton's method on the convex inner problem and a bracketed Newton's method
//! on `T` find them; no multi-start is needed, the answer is the global optimum (a
//! shorter slew would contradict weak duality), and `T*` moves continuously with the
//! frequencies, also where a pair of switches is born.

use nalgebra::{DMatrix, DVector};

use crate::slew::{Slew, residual};

/// Grid points between exact seeds of the rotated sines and cosines of `Switching::on_grid`.
const RESEED: usize = 64;

/// The switching function `h(tau) = tau - sum lambda_i sin(w_i tau)` of multipliers
/// `lambda` (s) for the modes `freqs` (rad/s).
struct Switching<'a> {
    freqs: &'a [f64],
    lambda: &'a [f64],
}

impl Switching<'_> {
    fn terms(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.freqs.iter().copied().zip(self.lambda.iter().copied())
    }

    fn h(&self, t: f64) -> f64 {
        t - self.terms().map(|(w, l)| l * (w * t).sin()).sum::<f64>()
    }

    fn dh(&self, t: f64) -> f64 {
        1.0 - self.terms().map(|(w, l)| l * w * (w * t).cos()).sum::<f64>()
    }

    fn ddh(&self, t: f64) -> f64 {
        self.terms().map(|(w, l)| l * w * w * (w * t).sin()).sum()
    }

    /// A primitive of `h`.
    fn primitive(&self, t: f64) -> f64 {
        0.5 * t * t + self.terms().map(|(w, l)| l * (w * t).cos() / w).sum::<f64>()
    }

    /// The sign of `h` at `t`, and just after it where `t = 0` (`h` is odd, `h'(0)`).
    fn sign_at(&self, t: f64) -> f64 {
        let v = if t == 0.0 { self.dh(0.0) } else { self.h(t) };
        if v < 0.0 { -1.0 } else { 1.0 }
    }

    /// The zeros of `h` in `(0, half)`, ascending. `h` is sampled at 32 points per period
    /// of the fastest mode; a cell whose ends differ in sign holds a zero, and a cell where
    /// `h'` changes sign is split at the extremum, where a pair of close zeros may hide.
    fn zeros(&self, half: f64) -> Vec<f64> {
        let fastest = self.freqs.iter().copied().fold(0.0, f64::max);
        let cells = if fastest > 0.0 {
            (half * fastest / (2.0 * std::f64::consts::PI) * 32.0)
                .ceil()
                .max(1.0) as usize
        } else {
            1
        };
        let ends = self.on_grid(half, cells);
        let sign = |v: f64| if v < 0.0 { -1.0 } else { 1.0 };
        // `sign_at` of a cell end: `h'` at 0, where `h` vanishes.
        let end_sign = |c: usize| sign(if c == 0 { ends[0].1 } else { ends[c].0 });
        let mut zeros = Vec::new();
        let bracket = |a: f64, sa: f64, b: f64, sb: f64, zeros: &mut Vec<f64>| {
            if sa != sb {
                zeros.push(root(|t| (self.h(t), self.dh(t)), a, b, sa));
            }
        };
        for c in 0..cells {
            let a = half * c as f64 / cells as f64;
            let b = half * (c + 1) as f64 / cells as f64;
            let (da, db) = (ends[c].1, ends[c + 1].1);
            let (sa, sb) = (end_sign(c), end_sign(c + 1));
            if (da < 0.0) != (db < 0.0) {
                let slope_sign = if da < 0.0 { -1.0 } else { 1.0 };
                let m = root(|t| (self.dh(t), self.ddh(t)), a, b, slope_sign);
                let sm = self.sign_at(m);
                bracket(a, sa, m, sm, &mut zeros);
                bracket(m, sm, b, sb, &mut zeros);
            } else {
                bracket(a, sa, b, sb, &mut zeros);
            }
        }
        zeros
    }

    /// `h` and `h'` at the `cells + 1` points `half c / cells`. The sines and cosines
    /// advance from point to point by the rotation of one cell, seeded exactly every
    /// [`RESEED`] points, so they stay within a few hundred epsilon of `sin` and `cos`:
    /// the grid only brackets the zeros by its signs, and [`root`] refines each zero on
    /// `h` itself.
    fn on_grid(&self, half: f64, cells: usize) -> Vec<(f64, f64)> {
        let step = half / cells as f64;
        let rotations: Vec<(f64, f64)> = self.freqs.iter().map(|w| (w * step).sin_cos()).collect();
        let mut phases = vec![(0.0, 1.0); self.freqs.len()];
        (0..=cells)
            .map(|c| {
                let t = half * c as f64 / cells as f64;
                if c % RESEED == 0 {
                    for (p, w) in phases.iter_mut().zip(self.freqs) {
                        *p = (w * t).sin_cos();
                    }
                }
                let (mut h, mut dh) = (t, 1.0);
                for (&(sn, cs), (w, l)) in phases.iter().zip(self.terms()) {
                    h -= l * sn;
                    dh -= l * w * cs;
                }
                for (p, &(rs, rc)) in phases.iter_mut().zip(&rotations) {
                    *p = (p.0 * rc + p.1 * rs, p.1 * rc - p.0 * rs);
                }
                (h, dh)
            })
            .collect()
    }

    /// `F = int_0^T |h|`, its gradient in `lambda` and its Hessian
    /// `sum_z 2 sin(w_i z) sin(w_k z) / |h'(z)|` over the zeros `z`.
    fn l1(&self, half: f64) -> (f64, DVector<f64>, DMatrix<f64>) {
        let n = self.freqs.len();
        let zeros = self.zeros(half);
        let mut ends = vec![0.0];
        ends.extend(&zeros);
        ends.push(half);
        let (mut f, mut g) = (0.0, DVector::zeros(n));
        for p in ends.windows(2) {
            let s = self.sign_at(0.5 * (p[0] + p[1]));
            f += s * (self.primitive(p[1]) - self.primitive(p[0]));
            for (i, &w) in self.freqs.iter().enumerate() {
                g[i] += s * ((w * p[1]).cos() - (w * p[0]).cos()) / w;
            }
        }
        let mut hess = DMatrix::zeros(n, n);
        for &z in &zeros {
            let slope = self.dh(z).abs().max(f64::MIN_POSITIVE);
            let sines = DVector::from_iterator(n, self.freqs.iter().map(|w| (w * z).sin()));
            hess += (2.0 / slope) * &sines * sines.transpose();
        }
        (f, g, hess)
    }
}

/// A zero of `f` (returning value and derivative) in `[a, b]`, where `f` has sign `sa`
/// just after `a` and the other sign at `b`: Newton's method kept inside the bracket.
fn root(f: impl Fn(f64) -> (f64, f64), mut a: f64, mut b: f64, sa: f64) -> f64 {
    let mut t = 0.5 * (a + b);
    for _ in 0..200 {
        let (v, d) = f(t);
        if v == 0.0 {
            return t;
        }
        if (v < 0.0) == (sa < 0.0) {
            a = t;
        } else {
            b = t;
        }
        if b - a <= 4.0 * f64::EPSILON * b.abs() {
            break;
        }
        let newton = t - v / d;
        t = if newton > a && newton < b {
            newton
        } else {
            0.5 * (a + b)
        };
    }
    t
}

/// Minimizes `F(., half)` from `lambda` (Newton's method with a Levenberg term and
/// backtracking; `F` is convex). Returns the minimum.
fn minimize(freqs: &[f64], lambda: &mut Vec<f64>, half: f64) -> f64 {
    let n = freqs.len();
    let eval = |l: &[f64]| Switching { freqs, lambda: l }.l1(half);
    let (mut f, mut g, mut hess) = eval(lambda);
    let mut mu = 1e-6;
    for _ in 0..500 {
        if g.amax() <= 1e-15 * half {
            break;
        }
        let scale = 1.0 + hess.diagonal().amax();
        let mut accepted = false;
        while mu < 1e12 {
            let m = &hess + DMatrix::identity(n, n) * (mu * scale);
            let Some(step) = m.cholesky().map(|c| c.solve(&(-&g))) else {
                mu *= 10.0;
                continue;
            };
            // A step below the resolution of lambda: the minimum to rounding.
            let resolution =
                8.0 * f64::EPSILON * lambda.iter().fold(f64::MIN_POSITIVE, |m, l| m.max(l.abs()));
            if step.amax() <= resolution {
                return f;
            }
            let trial: Vec<f64> = lambda.iter().zip(step.iter()).map(|(l, s)| l + s).collect();
            let (ft, gt, ht) = eval(&trial);
            // Armijo's condition while F resolves the decrease; near the minimum, where F
            // changes below its rounding, a smaller gradient.
            let decrease = ft <= f + 1e-4 * g.dot(&step);
            let rounding = ft <= f + 1e-14 * f.abs() && gt.amax() < g.amax();
            if decrease || rounding {
                (*lambda, f, g, hess) = (trial, ft, gt, ht);
                mu = (mu * 0.1).max(1e-12);
                accepted = true;
                break;
            }
            mu *= 10.0;
        }
        if !accepted {
            break;
        }
    }
    f
}

/// The time-optimal slew of `theta` (rad) for a control-design model with rotational
/// moment `inertia` (kg m^2), torque limit `torque` (N m) and the retained flexible modes
/// `freqs` (rad/s): bang-bang, antisymmetric, with as many switches as the optimum has.
pub fn solve(freqs: &[f64], theta: f64, inertia: f64, torque: f64) -> Result<Slew, String> {
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if let Some(w) = freqs.iter().find(|w| !positive(**w)) {
        return Err(format!("a retained mode has the frequency {w} rad/s"));
    }
    if !(positive(theta) && positive(inertia) && positive(torque)) {
        return Err(format!(
            "the slew angle {theta} rad, inertia {inertia} kg m^2 and torque {torque} N m must be positive"
        ));
    }
    let target = 0.5 * theta * inertia / torque;
    let rigid = (2.0 * target).sqrt();
    let mut lambda = vec![0.0; freqs.len()];
    // Bracket T*: the rigid-body half time is a lower bound; grow an upper one.
    let (mut lo, mut hi) = (rigid, rigid);
    loop {
        hi *= 1.1;
        if minimize(freqs, &mut lambda, hi) >= target {
            break;
        }
        lo = hi;
        if hi > 1e3 * rigid {
            return Err(format!("no slew of {theta} rad within {} s", 2.0 * hi));
        }
    }
    // Newton's method on T: dF*/dT = |h(T)| at the inner optimum.
    let mut t = hi;
    for _ in 0..100 {
        let f = minimize(freqs, &mut lambda, t);
        let excess = f - target;
        if excess.abs() <= 1e-15 * target {
            break;
        }
        if excess > 0.0 {
            hi = t;
        } else {
            lo = t;
        }
        if hi - lo <= 4.0 * f64::EPSILON * hi {
            break;
        }
        let slope = Switching {
            freqs,
            lambda: &lambda,
        }
        .h(t)
        .abs();
        let newton = t - excess / slope;
        t = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
    }
    let h = Switching {
        freqs,
        lambda: &lambda,
    };
    if h.h(t) < 0.0 {
        return Err(format!(
            "the slew of {theta} rad ends accelerating; not a rest-to-rest bang-bang slew"
        ));
    }
    let slew = Slew {
        half_time: t,
        switches: h.zeros(t),
    };
    let mut z = vec![t];
    z.extend(&slew.switches);
    let r = residual(&z, freqs, theta, inertia / torque);
    let size = r[0].abs() / (2.0 * target) + r.rows(1, r.len() - 1).amax();
    if size.is_nan() || size >= 1e-8 {
        return Err(format!(
            "the time-optimal slew for the modes {freqs:?} rad/s misses rest by {size:.1e}"
        ));
    }
    Ok(slew)
}
