//! The time-optimal rest-to-rest slew of the control-design model (Ref. 26 of seed 000):
//! a bang-bang torque `+-U0`, antisymmetric about mid-maneuver, with `k` switches in each
//! half (`k` = the number of retained flexible modes). With the origin of time at
//! mid-maneuver, the switches are at `-t_k, ..., -t_1, 0, t_1, ..., t_k` and the maneuver
//! lasts `2T`. The unknowns `(T, t_1, ..., t_k)` solve the rigid-body end condition (7),
//! `U0/J* (T^2 - 2 t_k^2 + 2 t_(k-1)^2 - ... + 2 (-1)^k t_1^2) = theta*`, and `C_i = 0`
//! (eq. (11)) for every retained mode, with
//! `C_i = cos(w_i T) - 2 cos(w_i t_k) + ... + 2 (-1)^k cos(w_i t_1) + (-1)^(k+1)`.
//!
//! These equations have many solutions. [`solutions`] collects the admissible ones
//! (`0 < t_1 < ... < t_k < T`) by Newton's method from seeded starts; the time-optimal
//! slew, whose number of switches may differ from `k`, is [`crate::solve`].

use nalgebra::{DMatrix, DVector};

/// A rest-to-rest bang-bang slew.
#[derive(Clone, Debug, PartialEq)]
pub struct Slew {
    /// Half the maneuver time, s.
    pub half_time: f64,
    /// Switching times in the second half, ascending, s from mid-maneuver.
    pub switches: Vec<f64>,
}

impl Slew {
    /// The maneuver time `t_f* = 2T`, s.
    pub fn time(&self) -> f64 {
        2.0 * self.half_time
    }

    /// The torque sign at time `t` from mid-maneuver: `+1` from `-T`, flipping at every
    /// switch and at 0 (so `u(t) = -u(-t)`).
    pub fn sign(&self, t: f64) -> f64 {
        let flips = self.switches.iter().filter(|&&s| s > t.abs()).count();
        let s = if flips % 2 == 0 { 1.0 } else { -1.0 };
        if t < 0.0 { s } else { -s }
    }

    /// The instants where the torque changes sign, from `-T` to `T` inclusive.
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut b = vec![-self.half_time];
        b.extend(self.switches.iter().rev().map(|s| -s));
        b.push(0.0);
        b.extend(&self.switches);
        b.push(self.half_time);
        b
    }

    /// `C_i` of eq. (11) at frequency `w`.
    pub fn c(&self, w: f64) -> f64 {
        c_bar(self.half_time, &self.switches, w)
    }
}

fn c_bar(t: f64, switches: &[f64], w: f64) -> f64 {
    let k = switches.len();
    let mut c = (w * t).cos();
    // -2 cos(w t_k) + 2 cos(w t_(k-1)) - ...
    for (j, s) in switches.iter().rev().enumerate() {
        let sign = if j % 2 == 0 { -2.0 } else { 2.0 };
        c += sign * (w * s).cos();
    }
    c + if k.is_multiple_of(2) { -1.0 } else { 1.0 }
}

/// The residuals of (7) (scaled by `J*/U0`) and (11) at `z = (T, t_1, ..., t_k)`, any `k`.
pub(crate) fn residual(z: &[f64], freqs: &[f64], theta: f64, j_over_u: f64) -> DVector<f64> {
    let (t, s) = (z[0], &z[1..]);
    let mut rigid = t * t;
    for (j, sj) in s.iter().rev().enumerate() {
        rigid += if j % 2 == 0 { -2.0 } else { 2.0 } * sj * sj;
    }
    let mut r = DVector::zeros(freqs.len() + 1);
    r[0] = rigid - theta * j_over_u;
    for (i, &w) in freqs.iter().enumerate() {
        r[i + 1] = c_bar(t, s, w);
    }
    r
}

fn jacobian(z: &[f64], freqs: &[f64]) -> DMatrix<f64> {
    let (t, s) = (z[0], &z[1..]);
    let k = s.len();
    let mut jac = DMatrix::zeros(k + 1, k + 1);
    jac[(0, 0)] = 2.0 * t;
    for (j, sj) in s.iter().enumerate() {
        // Position j (ascending) is (k - 1 - j) from the end.
        let sign = if (k - 1 - j) % 2 == 0 { -2.0 } else { 2.0 };
        jac[(0, j + 1)] = sign * 2.0 * sj;
        for (i, &w) in freqs.iter().enumerate() {
            jac[(i + 1, j + 1)] = -sign * w * (w * sj).sin();
        }
    }
    for (i, &w) in freqs.iter().enumerate() {
        jac[(i + 1, 0)] = -w * (w * t).sin();
    }
    jac
}

/// Newton's method from `z`; the admissible root it reaches, if any.
fn newton(mut z: Vec<f64>, freqs: &[f64], theta: f64, j_over_u: f64) -> Option<Vec<f64>> {
    let scale = theta * j_over_u;
    for _ in 0..60 {
        let r = residual(&z, freqs, theta, j_over_u);
        let size = r[0].abs() / scale + r.rows(1, r.len() - 1).amax();
        if size < 1e-14 {
            let admissible = z.windows(2).skip(1).all(|p| p[0] < p[1]) && z[1] > 0.0 && z[z.len() - 1] < z[0];
            return admissible.then_some(z);
        }
        let step = jacobian(&z, freqs).lu().solve(&(-r))?;
        // Limit the step to a fraction of the half time: Newton's method on these
        // trigonometric equations wanders otherwise.
        let limit = 0.2 * z[0];
        let factor = (limit / step.amax()).min(1.0);
        for (zi, si) in z.iter_mut().zip(step.iter()) {
            *zi += factor * si;
        }
        if !z.iter().all(|v| v.is_finite() && *v > 0.0) {
            return None;
        }
    }
    None
}

/// Every distinct admissible slew with `k = freqs.len()` switches per half found from
/// `starts` seeded starts, shortest first.
pub fn solutions(freqs: &[f64], theta: f64, inertia: f64, torque: f64, starts: usize) -> Vec<Slew> {
    let j_over_u = inertia / torque;
    let rigid = (theta * j_over_u).sqrt();
    let k = freqs.len();
    let mut rng = fastrand::Rng::with_seed(7);
    let mut found: Vec<Vec<f64>> = Vec::new();
    let try_from = |z: Vec<f64>, found: &mut Vec<Vec<f64>>| {
        if let Some(root) = newton(z, freqs, theta, j_over_u)
            && !found
                .iter()
                .any(|f| f.iter().zip(&root).all(|(a, b)| (a - b).abs() < 1e-7))
        {
            found.push(root);
        }
    };
    for n in 0..starts {
        // Two thirds of the starts near the rigid-body time, where the optimum of a stiff
        // design lies; a third up to four times it, for flexible ones.
        let spread = [0.1, 0.3, 3.0][n % 3];
        let t = rigid * (1.0 + spread * rng.f64());
        let mut s: Vec<f64> = (0..k).map(|_| t * rng.f64()).collect();
        s.sort_by(f64::total_cmp);
        let mut z = vec![t];
        z.extend(s);
        try_from(z, &mut found);
    }
    found.sort_by(|a, b| a[0].total_cmp(&b[0]));
    found
        .into_iter()
        .map(|z| Slew {
            half_time: z[0],
            switches: z[1..].to_vec(),
        })
        .collect()
}
