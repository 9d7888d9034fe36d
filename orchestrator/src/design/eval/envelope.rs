//! Envelope violations on sampled responses, and the samples that enter the tangent
//! program (seed 002, section 3.2: active times plus near-active extrema).

use super::error::EvalError;
use crate::design::problem::{Envelope, SignalRef};
use crate::trajectory::Trajectory;

/// The values of a constrained signal on the grid: the column itself, or its
/// forward-difference rate (one sample fewer, at the left end of each interval).
pub fn signal_values(traj: &Trajectory, signal: &SignalRef) -> Result<(Vec<f64>, Vec<f64>), EvalError> {
    let j = traj.index(&signal.column).ok_or_else(|| {
        EvalError::Measure(format!(
            "no signal '{}' in the closed-loop response",
            signal.column
        ))
    })?;
    let v: Vec<f64> = traj.column(j).collect();
    if !signal.rate {
        return Ok((traj.time.clone(), v));
    }
    let n = v.len().saturating_sub(1);
    let rate = (0..n)
        .map(|k| (v[k + 1] - v[k]) / (traj.time[k + 1] - traj.time[k]))
        .collect();
    Ok((traj.time[..n].to_vec(), rate))
}

/// The value of a constrained signal at sample `k` (as in [`signal_values`], without
/// copying the column).
pub fn signal_at(traj: &Trajectory, column: usize, rate: bool, k: usize) -> f64 {
    let row = |i: usize| traj.row(i)[column];
    if rate {
        (row(k + 1) - row(k)) / (traj.time[k + 1] - traj.time[k])
    } else {
        row(k)
    }
}

/// The signed violation `psi_k = max(z_k - upper(t_k), lower(t_k) - z_k)` (negative
/// inside the envelope) and which side is active: +1 upper, -1 lower.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Violation {
    pub times: Vec<f64>,
    pub psi: Vec<f64>,
    pub side: Vec<f64>,
}

impl Violation {
    /// Evaluates `env` on the values `z` at `times`.
    pub fn new(env: &Envelope, times: &[f64], z: &[f64]) -> Self {
        let mut psi = Vec::with_capacity(z.len());
        let mut side = Vec::with_capacity(z.len());
        for (&t, &zk) in times.iter().zip(z) {
            let (above, below) = (zk - env.upper_at(t), env.lower_at(t) - zk);
            if above >= below {
                psi.push(above);
                side.push(1.0);
            } else {
                psi.push(below);
                side.push(-1.0);
            }
        }
        Violation {
            times: times.to_vec(),
            psi,
            side,
        }
    }

    /// The largest violation and the time where it occurs.
    pub fn worst(&self) -> (f64, f64) {
        let mut best = (f64::NEG_INFINITY, 0.0);
        for (&p, &t) in self.psi.iter().zip(&self.times) {
            if p > best.0 || p.is_nan() {
                best = (p, t);
            }
        }
        best
    }

    /// The samples for the tangent program: the `k` largest local maxima of `psi`
    /// (always including the global maximum), plus up to `k` violating samples taken at
    /// regular intervals from the violating stretches. Sorted by index.
    pub fn samples(&self, k: usize) -> Vec<usize> {
        let p = &self.psi;
        let n = p.len();
        if n == 0 {
            return Vec::new();
        }
        let mut maxima: Vec<usize> = (0..n)
            .filter(|&i| (i == 0 || p[i] >= p[i - 1]) && (i + 1 == n || p[i] >= p[i + 1]) && p[i].is_finite())
            .collect();
        maxima.sort_by(|&a, &b| p[b].total_cmp(&p[a]).then(a.cmp(&b)));
        maxima.truncate(k.max(1));
        let violating: Vec<usize> = (0..n).filter(|&i| p[i] > 0.0).collect();
        let stride = violating.len().div_ceil(k.max(1)).max(1);
        maxima.extend(violating.iter().step_by(stride));
        maxima.sort_unstable();
        maxima.dedup();
        maxima
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env() -> Envelope {
        Envelope {
            name: "s/z".into(),
            signal: SignalRef {
                column: "z".into(),
                rate: false,
            },
            hard: false,
            upper: vec![(0.0, 1.0)],
            lower: vec![(1.0, 0.5)],
            scale: 1.0,
            unit: None,
        }
    }

    #[test]
    fn violation_sides_and_worst() {
        let times = [0.0, 0.5, 1.0, 1.5];
        let v = Violation::new(&env(), &times, &[0.0, 1.2, 0.4, 0.7]);
        assert_eq!(v.side, [1.0, 1.0, -1.0, -1.0]);
        assert!((v.psi[1] - 0.2).abs() < 1e-15 && (v.psi[2] - 0.1).abs() < 1e-15);
        assert_eq!(v.psi[0], -1.0, "only the upper bound applies before t = 1");
        assert_eq!(v.worst().1, 0.5);
    }

    #[test]
    fn samples_keep_the_largest_local_maxima_and_violators() {
        let psi = vec![-1.0, -0.5, -0.8, 0.3, 0.2, 0.25, -0.1, -0.05, -0.2];
        let v = Violation {
            times: (0..9).map(f64::from).collect(),
            side: vec![1.0; 9],
            psi,
        };
        assert_eq!(
            v.samples(1),
            vec![3],
            "the global maximum, which is also the one violator kept"
        );
        assert_eq!(
            v.samples(3),
            vec![3, 4, 5, 7],
            "three local maxima and every violating sample"
        );
    }

    #[test]
    fn rate_is_a_forward_difference() {
        let mut t = Trajectory::new(vec!["u".into()]);
        for (k, u) in [0.0, 1.0, 3.0].iter().enumerate() {
            t.push(k as f64 * 0.5, &[*u]);
        }
        let (times, r) = signal_values(
            &t,
            &SignalRef {
                column: "u".into(),
                rate: true,
            },
        )
        .unwrap();
        assert_eq!((times, r), (vec![0.0, 0.5], vec![2.0, 4.0]));
    }
}
