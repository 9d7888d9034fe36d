//! The peak of `sigma_max(G(jw))` over a frequency band `[w1, w2]` (seed 002, eqs.
//! (6)-(8)), the local peaks kept as the extended set of nearly active frequencies, and
//! the gradients of the top singular values at a fixed frequency (eq. (20)).
//!
//! The peak is found by the Bruinsma-Steinbuch iteration restricted to the band: from the
//! largest value on a frequency grid (band edges, a logarithmic grid and the natural
//! frequencies of the poles), set `gamma` just above it and read the frequencies where
//! some singular value crosses `gamma` off the imaginary eigenvalues of the Hamiltonian
//! `H(gamma)`; they split the band into intervals where `sigma_max - gamma` keeps its sign,
//! the midpoints of those intervals give a higher lower bound, and the iteration stops
//! when no interval lies above `gamma` (or none raises the bound by more than a relative
//! [`TOLERANCE`]). The returned value is `sigma_max` at the returned frequency, and no
//! frequency of the band exceeds it by more than `2 * TOLERANCE` relative, up to the
//! rounding of the Hamiltonian eigenvalues.
//!
//! A top singular value repeated within [`CLUSTER`] (relative) is not differentiable; its
//! subdifferential is `{Re(u_Y^H dG v_Y) : Y >= 0, tr Y = 1}` over the singular subspace.
//! [`top_singular_gradients`] returns one gradient per singular pair of the cluster (the
//! vertices `Y = e_i e_i^T`), which the tangent program treats as separate pieces.

use super::MatrixGradient;
use super::error::NormError;
use crate::statespace::{StateSpace, resolvent_solve, to_complex, to_faer};
use faer::c64;
use nalgebra::DMatrix;

/// Relative accuracy of the peak.
pub const TOLERANCE: f64 = 1e-12;
/// Singular values within this relative distance of the largest count as repeated.
pub const CLUSTER: f64 = 1e-6;
/// A Hamiltonian eigenvalue with `|Re| <= IMAGINARY * (1 + |lambda|)` counts as imaginary.
/// Too many candidates only cost midpoint evaluations; a missed crossing would stop early.
const IMAGINARY: f64 = 1e-6;

/// A frequency band in rad/s, `0 <= low < high <= inf`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    pub low: f64,
    pub high: f64,
}

impl Band {
    pub fn contains(&self, w: f64) -> bool {
        w >= self.low && w <= self.high
    }
}

/// The largest singular value at `w` (rad/s; `inf` gives `D`).
pub fn sigma_max(sys: &StateSpace, w: f64) -> f64 {
    let g = sys.frequency_response(w);
    if g.nrows() == 0 || g.ncols() == 0 {
        return 0.0;
    }
    g.singular_values().map_or(f64::NAN, |s| s[0])
}

/// Frequencies where the grid evaluates `sigma_max`: the band edges, 20 points per decade,
/// and the natural frequencies `|lambda|` of the poles that fall in the band.
pub fn grid(sys: &StateSpace, band: Band) -> Vec<f64> {
    let poles: Vec<f64> = super::abscissa::eigenvalues(&sys.a)
        .map(|l| l.iter().map(|l| l.norm()).collect())
        .unwrap_or_default();
    let (lo_pole, hi_pole) = poles
        .iter()
        .filter(|&&w| w > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(a, b), &w| (a.min(w), b.max(w)));
    let (lo_pole, hi_pole) = if hi_pole > 0.0 {
        (lo_pole, hi_pole)
    } else {
        (1.0, 1.0)
    };
    let start = if band.low > 0.0 {
        band.low
    } else {
        (lo_pole / 100.0).min(1e-3)
    };
    let stop = if band.high.is_finite() {
        band.high
    } else {
        (hi_pole * 100.0).max(start * 1e3)
    };
    let decades = (stop / start).log10().max(0.0);
    let count = ((decades * 20.0).ceil() as usize).clamp(2, 600);
    let mut w: Vec<f64> = (0..=count)
        .map(|i| start * 10f64.powf(decades * i as f64 / count as f64))
        .collect();
    w.extend(poles.into_iter().filter(|&p| band.contains(p)));
    w.push(band.low);
    if band.high.is_finite() {
        w.push(band.high);
    }
    w.retain(|&x| band.contains(x));
    w.sort_by(f64::total_cmp);
    w.dedup();
    w
}

/// The peak over a band.
#[derive(Clone, Debug, PartialEq)]
pub struct Peak {
    pub value: f64,
    /// Where it is attained (rad/s; `inf` when the peak is the feedthrough `sigma_max(D)`).
    pub frequency: f64,
    /// Hamiltonian eigenvalue solves used.
    pub iterations: usize,
    /// The local maxima of `sigma_max` on the grid, largest first, as `(frequency, value)`:
    /// the candidates for nearly active frequencies.
    pub local: Vec<(f64, f64)>,
}

/// Frequencies in the band where a singular value of `G(jw)` equals `gamma`.
fn crossings(sys: &StateSpace, gamma: f64, band: Band) -> Result<Vec<f64>, NormError> {
    let (a, b, c, d) = (&sys.a, &sys.b, &sys.c, &sys.d);
    let (n, m, p) = (sys.states(), sys.inputs(), sys.outputs());
    let g2 = gamma * gamma;
    let r = d.transpose() * d - DMatrix::identity(m, m) * g2;
    let s = d * d.transpose() - DMatrix::identity(p, p) * g2;
    let singular = || NormError::Undefined("gamma is a singular value of D".into());
    let ri = r.try_inverse().ok_or_else(singular)?;
    let si = s.try_inverse().ok_or_else(singular)?;
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n))
        .copy_from(&(a - b * &ri * d.transpose() * c));
    h.view_mut((0, n), (n, n))
        .copy_from(&(-(b * &ri * b.transpose()) * gamma));
    h.view_mut((n, 0), (n, n))
        .copy_from(&(c.transpose() * &si * c * gamma));
    h.view_mut((n, n), (n, n))
        .copy_from(&(-a.transpose() + c.transpose() * d * &ri * b.transpose()));
    let l = to_faer(&h)
        .eigenvalues()
        .map_err(|e| NormError::NoConvergence(format!("Hamiltonian eigenvalues did not converge: {e:?}")))?;
    let mut w: Vec<f64> = l
        .iter()
        .filter(|z| z.re.abs() <= IMAGINARY * (1.0 + z.norm()) && z.im >= 0.0)
        .map(|z| z.im)
        .filter(|&w| band.contains(w))
        .collect();
    w.sort_by(f64::total_cmp);
    Ok(w)
}

/// A frequency inside `(a, b)`: the geometric mean where possible.
fn inside(a: f64, b: f64) -> f64 {
    if b.is_infinite() {
        2.0 * a.max(0.5)
    } else if a > 0.0 {
        (a * b).sqrt()
    } else {
        b / 2.0
    }
}

/// The peak of `sigma_max(G(jw))` over `band`.
pub fn peak(sys: &StateSpace, band: Band) -> Result<Peak, NormError> {
    let w = grid(sys, band);
    let s: Vec<f64> = w.iter().map(|&w| sigma_max(sys, w)).collect();
    let mut local: Vec<(f64, f64)> = (0..w.len())
        .filter(|&i| (i == 0 || s[i] >= s[i - 1]) && (i + 1 == w.len() || s[i] >= s[i + 1]))
        .map(|i| (w[i], s[i]))
        .collect();
    local.sort_by(|x, y| y.1.total_cmp(&x.1));
    let mut best = Peak {
        value: f64::NEG_INFINITY,
        frequency: band.low,
        iterations: 0,
        local,
    };
    if let Some(&(w, v)) = best.local.first() {
        (best.frequency, best.value) = (w, v);
    }
    let consider = |w: f64, best: &mut Peak| {
        let v = sigma_max(sys, w);
        if v > best.value || v.is_nan() {
            best.value = v;
            best.frequency = w;
        }
    };
    if band.high.is_infinite() {
        consider(f64::INFINITY, &mut best);
    }
    if !best.value.is_finite() {
        return Err(NormError::Undefined(format!(
            "sigma_max is {} in the band",
            best.value
        )));
    }
    if sys.states() == 0 || best.value == 0.0 {
        return Ok(best);
    }
    for _ in 0..60 {
        let gamma = best.value * (1.0 + 2.0 * TOLERANCE);
        best.iterations += 1;
        let xs = match crossings(sys, gamma, band) {
            Ok(xs) => xs,
            // gamma on a singular value of D: nudge it.
            Err(_) => crossings(sys, gamma * (1.0 + 1e-8), band)?,
        };
        let mut ends = vec![band.low];
        ends.extend(xs);
        ends.push(band.high);
        let before = best.value;
        for pair in ends.windows(2) {
            if pair[1] > pair[0] {
                consider(inside(pair[0], pair[1]), &mut best);
            }
        }
        if !best.value.is_finite() {
            return Err(NormError::Undefined(format!(
                "sigma_max is {} in the band",
                best.value
            )));
        }
        if best.value <= before * (1.0 + TOLERANCE) {
            break;
        }
    }
    Ok(best)
}

/// The singular values of `G(jw)` in the top cluster with their gradients.
pub fn top_singular_gradients(sys: &StateSpace, w: f64) -> Result<Vec<(f64, MatrixGradient)>, NormError> {
    let (n, m, p) = (sys.states(), sys.inputs(), sys.outputs());
    let finite = w.is_finite() && n > 0;
    // X = (jw - A)^-1 B, so G = C X + D.
    let x = if finite {
        resolvent_solve(&sys.a, w, &to_complex(&sys.b))
    } else {
        faer::Mat::zeros(n, m)
    };
    let g = to_complex(&sys.c) * &x + to_complex(&sys.d);
    let svd = (g.svd()).map_err(|e| NormError::NoConvergence(format!("the SVD did not converge: {e:?}")))?;
    let (u, s, v) = (svd.U(), svd.S(), svd.V());
    let top = s[0].re;
    let ct = to_complex(&sys.c.transpose());
    let at = sys.a.transpose();
    let mut out = Vec::new();
    for i in 0..m.min(p) {
        let si = s[i].re;
        if si < top * (1.0 - CLUSTER) {
            break;
        }
        let (ui, vi) = (u.col(i).to_owned(), v.col(i).to_owned());
        let outer = |l: &faer::Col<c64>, r: &faer::Col<c64>| {
            DMatrix::from_fn(l.nrows(), r.nrows(), |j, k| (l[j].conj() * r[k]).re)
        };
        let mut grad = MatrixGradient::zeros(n, m, p);
        grad.d = outer(&ui, &vi);
        if finite {
            // b = X v, a = (jw - A)^-H C^T u.
            let b = &x * &vi;
            let a = resolvent_solve(&at, -w, &(&ct * ui.as_mat()).to_owned());
            let a = a.col(0).to_owned();
            grad.a = outer(&a, &b);
            grad.b = outer(&a, &vi);
            grad.c = outer(&ui, &b);
        }
        out.push((si, grad));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::norms::testing::{Rng, stable};

    /// The maximum of a dense sweep, refined by golden-section search around its best point.
    fn sweep(sys: &StateSpace, band: Band) -> (f64, f64) {
        let hi = if band.high.is_finite() { band.high } else { 1e4 };
        let lo = band.low.max(1e-4);
        let count = 20000;
        let w: Vec<f64> = (0..=count)
            .map(|i| lo * (hi / lo).powf(i as f64 / count as f64))
            .collect();
        let (i, _) =
            w.iter()
                .map(|&x| sigma_max(sys, x))
                .enumerate()
                .fold(
                    (0, f64::NEG_INFINITY),
                    |b, (i, v)| if v > b.1 { (i, v) } else { b },
                );
        let (mut a, mut b) = (w[i.saturating_sub(1)], w[(i + 1).min(count)]);
        let r = (5f64.sqrt() - 1.0) / 2.0;
        for _ in 0..200 {
            let (c, d) = (b - r * (b - a), a + r * (b - a));
            if sigma_max(sys, c) > sigma_max(sys, d) {
                b = d;
            } else {
                a = c;
            }
        }
        let wm = (a + b) / 2.0;
        let mut best = (sigma_max(sys, wm), wm);
        for e in [band.low, band.high] {
            let v = sigma_max(sys, e);
            if v > best.0 {
                best = (v, e);
            }
        }
        best
    }

    #[test]
    fn peak_matches_a_dense_sweep_for_orders_2_to_30() {
        let mut rng = Rng(3);
        for (k, n) in [2, 3, 4, 6, 9, 12, 16, 20, 25, 30].into_iter().enumerate() {
            let sys = stable(&mut rng, n, 1 + k % 3, 1 + (k + 1) % 3, k % 2 == 0);
            for band in [
                Band {
                    low: 0.0,
                    high: f64::INFINITY,
                },
                Band { low: 0.5, high: 3.0 },
                Band {
                    low: 2.0,
                    high: f64::INFINITY,
                },
            ] {
                let p = peak(&sys, band).unwrap();
                let (s, ws) = sweep(&sys, band);
                assert!(band.contains(p.frequency) || p.frequency.is_infinite());
                // Never below the sweep (it is a maximum), and equal to it.
                assert!(
                    (p.value - s).abs() <= 1e-8 * s,
                    "n = {n}, band {band:?}: peak {} at {} vs sweep {s} at {ws}",
                    p.value,
                    p.frequency
                );
            }
        }
    }

    #[test]
    fn a_lightly_damped_resonance_between_grid_points_is_found() {
        // sigma_max of 1 / (s^2 + 2 zeta w0 s + w0^2) peaks at 1 / (2 zeta w0^2 sqrt(1 - zeta^2)).
        let (w0, zeta) = (7.3, 1e-4);
        let sys = StateSpace::from_tf(&[1.0], &[1.0, 2.0 * zeta * w0, w0 * w0]).unwrap();
        let p = peak(
            &sys,
            Band {
                low: 0.0,
                high: f64::INFINITY,
            },
        )
        .unwrap();
        let exact = 1.0 / (2.0 * zeta * w0 * w0 * (1.0 - zeta * zeta).sqrt());
        assert!((p.value - exact).abs() < 1e-8 * exact, "{} vs {exact}", p.value);
        // Better damped, the grid point at |lambda| = w0 is off the peak by zeta^2 / 2
        // (relative), far above the tolerance: the Hamiltonian iteration closes the gap.
        let zeta = 0.05;
        let sys = StateSpace::from_tf(&[1.0], &[1.0, 2.0 * zeta * w0, w0 * w0]).unwrap();
        let band = Band {
            low: 0.0,
            high: f64::INFINITY,
        };
        let p = peak(&sys, band).unwrap();
        let exact = 1.0 / (2.0 * zeta * w0 * w0 * (1.0 - zeta * zeta).sqrt());
        let on_grid = grid(&sys, band)
            .into_iter()
            .map(|w| sigma_max(&sys, w))
            .fold(0.0, f64::max);
        assert!(
            exact - on_grid > 1e-5 * exact,
            "the grid alone is close: {on_grid} vs {exact}"
        );
        assert!((p.value - exact).abs() < 1e-9 * exact, "{} vs {exact}", p.value);
        assert!((p.frequency - w0 * (1.0 - 2.0 * zeta * zeta).sqrt()).abs() < 1e-3);
        // Outside a band that excludes the resonance, the peak is at the band edge.
        let p = peak(
            &sys,
            Band {
                low: 10.0,
                high: 20.0,
            },
        )
        .unwrap();
        assert_eq!(p.frequency, 10.0);
    }

    #[test]
    fn singular_value_gradients_match_finite_differences() {
        let mut rng = Rng(9);
        for n in [2, 5, 10, 20, 30] {
            let sys = stable(&mut rng, n, 2, 3, true);
            let w = 0.7 + rng.uniform();
            let (s, grad) = top_singular_gradients(&sys, w).unwrap().remove(0);
            let dir = (
                rng.matrix(n, n),
                rng.matrix(n, 2),
                rng.matrix(3, n),
                rng.matrix(3, 2),
            );
            let at = |h: f64| {
                let moved = StateSpace::new(
                    &sys.a + &dir.0 * h,
                    &sys.b + &dir.1 * h,
                    &sys.c + &dir.2 * h,
                    &sys.d + &dir.3 * h,
                )
                .unwrap();
                sigma_max(&moved, w)
            };
            let h = 1e-6 * (1.0 + s);
            let fd = (at(h) - at(-h)) / (2.0 * h);
            let an = grad.a.dot(&dir.0) + grad.b.dot(&dir.1) + grad.c.dot(&dir.2) + grad.d.dot(&dir.3);
            assert!((fd - an).abs() < 1e-6 * (1.0 + an.abs()), "n = {n}: {an} vs {fd}");
        }
    }

    #[test]
    fn a_repeated_top_singular_value_gives_one_piece_per_pair() {
        // Two identical decoupled channels: sigma_1 = sigma_2 at every frequency.
        let g = StateSpace::from_tf(&[1.0], &[1.0, 0.4, 4.0]).unwrap();
        let sys = StateSpace::diagonal(&[g.clone(), g]);
        let pieces = top_singular_gradients(&sys, 1.3).unwrap();
        assert_eq!(pieces.len(), 2);
        assert!((pieces[0].0 - pieces[1].0).abs() < 1e-12 * pieces[0].0);
    }
}
