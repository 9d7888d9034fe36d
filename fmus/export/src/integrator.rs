//! The fixed-step explicit integrator used by `fmi2DoStep`.
//!
//! Fixed steps (no error control) keep trajectories smooth functions of parameters and
//! inputs, which the design loop needs: it differentiates them by finite differences.

/// Classical fourth-order Runge-Kutta with preallocated stages.
#[derive(Clone, Debug)]
pub struct Rk4 {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
}

impl Rk4 {
    /// Work space for `n` states.
    pub fn new(n: usize) -> Self {
        Rk4 {
            k1: vec![0.0; n],
            k2: vec![0.0; n],
            k3: vec![0.0; n],
            k4: vec![0.0; n],
            tmp: vec![0.0; n],
        }
    }

    /// Advances `x` from `t` over `h` in `n` equal steps of `x' = f(t, x)`.
    pub fn integrate(
        &mut self,
        mut f: impl FnMut(f64, &[f64], &mut [f64]),
        t: f64,
        x: &mut [f64],
        h: f64,
        n: usize,
    ) {
        let dt = h / n as f64;
        for i in 0..n {
            let ti = t + i as f64 * dt;
            self.step(&mut f, ti, x, dt);
        }
    }

    fn step(&mut self, f: &mut impl FnMut(f64, &[f64], &mut [f64]), t: f64, x: &mut [f64], dt: f64) {
        let half = 0.5 * dt;
        f(t, x, &mut self.k1);
        for ((y, x), k) in self.tmp.iter_mut().zip(x.iter()).zip(&self.k1) {
            *y = x + half * k;
        }
        f(t + half, &self.tmp, &mut self.k2);
        for ((y, x), k) in self.tmp.iter_mut().zip(x.iter()).zip(&self.k2) {
            *y = x + half * k;
        }
        f(t + half, &self.tmp, &mut self.k3);
        for ((y, x), k) in self.tmp.iter_mut().zip(x.iter()).zip(&self.k3) {
            *y = x + dt * k;
        }
        f(t + dt, &self.tmp, &mut self.k4);
        let sixth = dt / 6.0;
        for (i, xi) in x.iter_mut().enumerate() {
            *xi += sixth * (self.k1[i] + 2.0 * (self.k2[i] + self.k3[i]) + self.k4[i]);
        }
    }
}

/// Number of equal substeps that keep each at most `max_step` long.
pub fn substeps(h: f64, max_step: f64) -> usize {
    // The small slack keeps h = k * max_step (up to rounding) at k substeps.
    ((h / max_step) * (1.0 - 1e-12)).ceil().max(1.0) as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fourth_order_convergence_on_exponential() {
        let err = |n: usize| {
            let mut x = [1.0];
            Rk4::new(1).integrate(|_, x, dx| dx[0] = -x[0], 0.0, &mut x, 1.0, n);
            (x[0] - (-1.0f64).exp()).abs()
        };
        let ratio = err(10) / err(20);
        assert!((ratio - 16.0).abs() < 1.0, "error ratio {ratio}");
    }

    #[test]
    fn time_argument_advances() {
        // x' = t integrates to t^2 / 2 exactly with RK4.
        let mut x = [0.0];
        Rk4::new(1).integrate(|t, _, dx| dx[0] = t, 1.0, &mut x, 2.0, 3);
        assert!((x[0] - (9.0 - 1.0) / 2.0).abs() < 1e-14);
    }

    #[test]
    fn substeps_round_up_but_not_on_exact_multiples() {
        assert_eq!(substeps(0.01, 0.001), 10);
        assert_eq!(substeps(0.0105, 0.001), 11);
        assert_eq!(substeps(1e-4, 0.001), 1);
        assert_eq!(substeps(0.1 + 0.2, 0.1), 3);
    }
}
