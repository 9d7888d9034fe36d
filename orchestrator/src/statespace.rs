//! Continuous-time linear systems `x' = A x + B u`, `y = C x + D u`: realization of
//! transfer functions, diagonal and series connection, frequency response.

use faer::c64;
use faer::prelude::Solve;
use nalgebra::DMatrix;

/// A continuous-time state-space system.
#[derive(Clone, Debug, PartialEq)]
pub struct StateSpace {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
}

/// A real matrix as a faer matrix of complex numbers.
pub fn to_complex(m: &DMatrix<f64>) -> faer::Mat<c64> {
    faer::Mat::from_fn(m.nrows(), m.ncols(), |i, j| c64::new(m[(i, j)], 0.0))
}

/// A real matrix as a faer matrix.
pub fn to_faer(m: &DMatrix<f64>) -> faer::Mat<f64> {
    faer::Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

impl StateSpace {
    /// Checks that the shapes agree.
    pub fn new(a: DMatrix<f64>, b: DMatrix<f64>, c: DMatrix<f64>, d: DMatrix<f64>) -> Result<Self, String> {
        let n = a.nrows();
        if a.ncols() != n
            || b.nrows() != n
            || c.ncols() != n
            || d.nrows() != c.nrows()
            || d.ncols() != b.ncols()
        {
            return Err(format!(
                "state-space shapes do not agree: A {}x{}, B {}x{}, C {}x{}, D {}x{}",
                a.nrows(),
                a.ncols(),
                b.nrows(),
                b.ncols(),
                c.nrows(),
                c.ncols(),
                d.nrows(),
                d.ncols()
            ));
        }
        if a.iter()
            .chain(b.iter())
            .chain(c.iter())
            .chain(d.iter())
            .any(|v| !v.is_finite())
        {
            return Err("a state-space matrix has a value that is not finite".into());
        }
        Ok(StateSpace { a, b, c, d })
    }

    /// The static gain `y = D u`.
    pub fn gain(d: DMatrix<f64>) -> Self {
        let (p, m) = d.shape();
        StateSpace {
            a: DMatrix::zeros(0, 0),
            b: DMatrix::zeros(0, m),
            c: DMatrix::zeros(p, 0),
            d,
        }
    }

    /// The identity on `m` channels.
    pub fn identity(m: usize) -> Self {
        Self::gain(DMatrix::identity(m, m))
    }

    /// A proper SISO transfer function `num(s) / den(s)`, coefficients from the highest
    /// power down, in controllable canonical form.
    pub fn from_tf(num: &[f64], den: &[f64]) -> Result<Self, String> {
        let first = den
            .iter()
            .position(|&v| v != 0.0)
            .ok_or("the denominator is zero")?;
        let den = &den[first..];
        let num = &num[num.iter().position(|&v| v != 0.0).unwrap_or(num.len())..];
        let n = den.len() - 1;
        if num.len() > den.len() {
            return Err(format!(
                "the transfer function is improper (numerator degree {} above denominator degree {n})",
                num.len().saturating_sub(1)
            ));
        }
        if num.iter().chain(den).any(|v| !v.is_finite()) {
            return Err("a transfer-function coefficient is not finite".into());
        }
        let a0 = den[0];
        let den: Vec<f64> = den.iter().map(|v| v / a0).collect();
        let mut padded = vec![0.0; den.len() - num.len()];
        padded.extend(num.iter().map(|v| v / a0));
        // y = d u + sum_i (b_i - d a_i) x_i, with x_1' = -sum a_i x_i + u.
        let d = padded[0];
        let mut a = DMatrix::zeros(n, n);
        let mut b = DMatrix::zeros(n, 1);
        let mut c = DMatrix::zeros(1, n);
        for i in 0..n {
            a[(0, i)] = -den[i + 1];
            c[(0, i)] = padded[i + 1] - d * den[i + 1];
            if i + 1 < n {
                a[(i + 1, i)] = 1.0;
            }
        }
        if n > 0 {
            b[(0, 0)] = 1.0;
        }
        Self::new(a, b, c, DMatrix::from_element(1, 1, d))
    }

    pub fn states(&self) -> usize {
        self.a.nrows()
    }

    pub fn inputs(&self) -> usize {
        self.b.ncols()
    }

    pub fn outputs(&self) -> usize {
        self.c.nrows()
    }

    /// `blkdiag(G_1, ..., G_k)`: channel `i` of the result is channel of block `i`.
    pub fn diagonal(blocks: &[StateSpace]) -> Self {
        let n: usize = blocks.iter().map(Self::states).sum();
        let m: usize = blocks.iter().map(Self::inputs).sum();
        let p: usize = blocks.iter().map(Self::outputs).sum();
        let (mut a, mut b) = (DMatrix::zeros(n, n), DMatrix::zeros(n, m));
        let (mut c, mut d) = (DMatrix::zeros(p, n), DMatrix::zeros(p, m));
        let (mut x, mut u, mut y) = (0, 0, 0);
        for g in blocks {
            let (nx, nu, ny) = (g.states(), g.inputs(), g.outputs());
            a.view_mut((x, x), (nx, nx)).copy_from(&g.a);
            b.view_mut((x, u), (nx, nu)).copy_from(&g.b);
            c.view_mut((y, x), (ny, nx)).copy_from(&g.c);
            d.view_mut((y, u), (ny, nu)).copy_from(&g.d);
            (x, u, y) = (x + nx, u + nu, y + ny);
        }
        StateSpace { a, b, c, d }
    }

    /// `G(s)` at `s = j w`; `w = inf` gives `D`.
    pub fn frequency_response(&self, w: f64) -> faer::Mat<c64> {
        let d = to_complex(&self.d);
        if w.is_infinite() || self.states() == 0 {
            return d;
        }
        let x = resolvent_solve(&self.a, w, &to_complex(&self.b));
        to_complex(&self.c) * x + d
    }
}

/// `(j w I - A)^-1 R`.
pub fn resolvent_solve(a: &DMatrix<f64>, w: f64, r: &faer::Mat<c64>) -> faer::Mat<c64> {
    let n = a.nrows();
    let m = faer::Mat::from_fn(n, n, |i, j| c64::new(-a[(i, j)], if i == j { w } else { 0.0 }));
    m.partial_piv_lu().solve(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_transfer_function_realizes_its_frequency_response() {
        // G(s) = (2 s + 3) / (s^2 + 0.5 s + 4) at s = 1.5 j.
        let g = StateSpace::from_tf(&[2.0, 3.0], &[1.0, 0.5, 4.0]).unwrap();
        let s = c64::new(0.0, 1.5);
        let expect = (s * 2.0 + 3.0) / (s * s + s * 0.5 + 4.0);
        let got = g.frequency_response(1.5)[(0, 0)];
        assert!((got - expect).norm() < 1e-14, "{got} vs {expect}");
        // Biproper: (s + 1) / (2 s + 4) -> D = 1/2.
        let h = StateSpace::from_tf(&[1.0, 1.0], &[2.0, 4.0]).unwrap();
        assert_eq!(h.d[(0, 0)], 0.5);
        let s = c64::new(0.0, 3.0);
        assert!((h.frequency_response(3.0)[(0, 0)] - (s + 1.0) / (s * 2.0 + 4.0)).norm() < 1e-14);
        assert!(StateSpace::from_tf(&[1.0, 0.0, 0.0], &[1.0, 1.0]).is_err());
        assert!(StateSpace::from_tf(&[1.0], &[0.0]).is_err());
    }

    #[test]
    fn diagonal_connection_keeps_channels_apart() {
        let g1 = StateSpace::from_tf(&[1.0], &[1.0, 1.0]).unwrap();
        let g2 = StateSpace::gain(DMatrix::from_element(1, 1, 3.0));
        let g = StateSpace::diagonal(&[g1, g2]);
        let r = g.frequency_response(1.0);
        assert!((r[(0, 0)] - c64::new(1.0, 0.0) / c64::new(1.0, 1.0)).norm() < 1e-15);
        assert_eq!(
            (r[(0, 1)], r[(1, 0)], r[(1, 1)]),
            (c64::ZERO, c64::ZERO, c64::new(3.0, 0.0))
        );
    }
}
