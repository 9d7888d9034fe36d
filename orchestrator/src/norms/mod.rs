//! Closed-loop measures of a state-space system and their gradients with respect to its
//! matrices: the spectral abscissa, the H-infinity peak over a frequency band, the H2
//! norm (and output variance under white noise), with the Lyapunov solver they need.
//!
//! Every gradient is a [`MatrixGradient`] `(G_A, G_B, G_C, G_D)` with
//! `d phi = <G_A, dA> + <G_B, dB> + <G_C, dC> + <G_D, dD>` (`<X, Y> = sum X_ij Y_ij`);
//! the design loop maps it to the controller gains through the closed-loop interconnection.

pub mod abscissa;
mod error;
pub mod h2;
pub mod hinf;
pub mod lyapunov;

pub use error::NormError;

use nalgebra::DMatrix;

/// The gradient of a scalar function of `(A, B, C, D)`.
#[derive(Clone, Debug, PartialEq)]
pub struct MatrixGradient {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
}

impl MatrixGradient {
    /// Zero gradient for a system with `n` states, `m` inputs, `p` outputs.
    pub fn zeros(n: usize, m: usize, p: usize) -> Self {
        MatrixGradient {
            a: DMatrix::zeros(n, n),
            b: DMatrix::zeros(n, m),
            c: DMatrix::zeros(p, n),
            d: DMatrix::zeros(p, m),
        }
    }

    /// Scales every block.
    pub fn scaled(mut self, s: f64) -> Self {
        for m in [&mut self.a, &mut self.b, &mut self.c, &mut self.d] {
            *m *= s;
        }
        self
    }
}

#[cfg(test)]
pub(crate) mod testing {
    //! Random stable systems for the checks against independent computations.
    use crate::statespace::StateSpace;
    use nalgebra::DMatrix;

    /// A small deterministic generator (SplitMix64).
    pub struct Rng(pub u64);

    impl Rng {
        pub fn uniform(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        }

        pub fn normal(&mut self) -> f64 {
            let (u, v) = (self.uniform().max(1e-300), self.uniform());
            (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
        }

        pub fn matrix(&mut self, r: usize, c: usize) -> DMatrix<f64> {
            DMatrix::from_fn(r, c, |_, _| self.normal())
        }
    }

    /// A random stable system of order `n`: a random matrix shifted left of its abscissa,
    /// so some modes are lightly damped.
    pub fn stable(rng: &mut Rng, n: usize, m: usize, p: usize, with_d: bool) -> StateSpace {
        let mut a = rng.matrix(n, n);
        let alpha = a
            .complex_eigenvalues()
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max);
        let margin = 0.05 + 0.5 * rng.uniform();
        for i in 0..n {
            a[(i, i)] -= alpha + margin;
        }
        let d = if with_d {
            rng.matrix(p, m) * 0.3
        } else {
            DMatrix::zeros(p, m)
        };
        StateSpace::new(a, rng.matrix(n, m), rng.matrix(p, n), d).unwrap()
    }
}
