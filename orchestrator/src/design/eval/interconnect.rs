//! Closed loops of a linearized plant variant and the controller, between named points,
//! and the chain rule from closed-loop matrices back to the controller gains.
//!
//! The plant linearization `x' = A x + B u_all`, `y_all = C x + D u_all` (all FMU inputs
//! and outputs) and the controller `xK' = A_K xK + B_K v`, `u = C_K xK + D_K v` on
//! `v = [r - z_read; y_read]` (continuous time, the limit of the sampled controller the
//! simulations use) are connected with exogenous inputs `w` and performance outputs `z`
//! chosen by name ([`Input`], [`Output`]) into the generalized plant
//!
//! ```text
//! x' = A x + B1 w + B2 u,   z = C1 x + D11 w + D12 u,   v = C2 x + D21 w + D22 u
//! ```
//!
//! optionally with a shaping filter in front of `w` and a weight behind `z`. Absorbing the
//! controller state into the plant makes the controller the static gain
//! `K = [[A_K, B_K], [C_K, D_K]]` from `[xK; v]` to `[xK'; u]`; closing `u~ = K y~` gives
//! `M = (I - K D22~)^-1 K` and `A_cl = A~ + B2~ M C2~` etc. A function `phi` of the closed
//! loop with gradient `(G_A, G_B, G_C, G_D)` then has
//!
//! ```text
//! grad_K phi = L^T (B2~^T G_A C2~^T + B2~^T G_B D21~^T + D12~^T G_C C2~^T + D12~^T G_D D21~^T) R^T
//! ```
//!
//! with `L = (I - K D22~)^-1` and `R = I + D22~ M` (from `dM = L dK R`).

use crate::controller::Controller;
use crate::design::problem::lti_constraint::{Input, Output};
use crate::design::problem::space::DesignSpace;
use crate::linearize::Linearization;
use crate::norms::MatrixGradient;
use crate::statespace::StateSpace;
use nalgebra::DMatrix;

/// The generalized plant of one transfer (before the controller is connected).
#[derive(Clone, Debug, PartialEq)]
pub struct Generalized {
    pub a: DMatrix<f64>,
    pub b1: DMatrix<f64>,
    pub b2: DMatrix<f64>,
    pub c1: DMatrix<f64>,
    pub c2: DMatrix<f64>,
    pub d11: DMatrix<f64>,
    pub d12: DMatrix<f64>,
    pub d21: DMatrix<f64>,
    pub d22: DMatrix<f64>,
}

fn index(names: &[String], name: &str, what: &str) -> Result<usize, String> {
    names
        .iter()
        .position(|n| n == name)
        .ok_or_else(|| format!("'{name}' is not {what} of the linearization"))
}

/// The constant matrices that connect a linearization into a generalized plant: the
/// map is affine in the linearization's `B`, `C`, `D` (see [`Selection::apply`]).
#[derive(Clone, Debug)]
pub struct Selection {
    /// Plant inputs from the controls and from the exogenous inputs.
    su: DMatrix<f64>,
    sw: DMatrix<f64>,
    /// Performance outputs from the plant outputs, the controls and the exogenous inputs.
    pz_y: DMatrix<f64>,
    pz_u: DMatrix<f64>,
    pz_w: DMatrix<f64>,
    /// The controller's reads from the plant outputs and the exogenous inputs.
    pv_y: DMatrix<f64>,
    pv_w: DMatrix<f64>,
}

/// The derivative along the central difference of two linearizations `width` apart, of a
/// function whose gradient with respect to the linearization's `A`, `B`, `C`, `D` is `g`.
pub fn along_difference(g: &MatrixGradient, plus: &Linearization, minus: &Linearization, width: f64) -> f64 {
    let dot = |g: &DMatrix<f64>, p: &DMatrix<f64>, m: &DMatrix<f64>| g.dot(&(p - m));
    (dot(&g.a, &plus.a, &minus.a)
        + dot(&g.b, &plus.b, &minus.b)
        + dot(&g.c, &plus.c, &minus.c)
        + dot(&g.d, &plus.d, &minus.d))
        / width
}

impl Selection {
    /// The connection of a linearization with the input and output names of `lin` and
    /// the controller's signal structure, with exogenous `inputs` and performance
    /// `outputs`.
    pub(super) fn new(
        lin: &Linearization,
        controller: &Controller,
        inputs: &[Input],
        outputs: &[Output],
    ) -> Result<Self, String> {
        let ctrl = controller
            .controls
            .iter()
            .map(|u| index(&lin.inputs, u, "an input"))
            .collect::<Result<Vec<_>, _>>()?;
        let reads = controller
            .regulated
            .iter()
            .chain(&controller.measured)
            .map(|y| index(&lin.outputs, y, "an output"))
            .collect::<Result<Vec<_>, _>>()?;
        let (ni, no) = (lin.inputs.len(), lin.outputs.len());
        let (nu, nz, nv) = (ctrl.len(), controller.regulated.len(), reads.len());
        let (nw, np) = (inputs.len(), outputs.len());
        let mut su = DMatrix::zeros(ni, nu);
        for (j, &i) in ctrl.iter().enumerate() {
            su[(i, j)] = 1.0;
        }
        let mut sw = DMatrix::zeros(ni, nw);
        let mut noise = DMatrix::zeros(nv, nw);
        let mut refs = DMatrix::zeros(nv, nw);
        for (c, w) in inputs.iter().enumerate() {
            match *w {
                Input::Reference(i) => refs[(i, c)] = 1.0,
                Input::Disturbance(i) => sw[(i, c)] = 1.0,
                Input::PlantInput(j) => sw[(ctrl[j], c)] = 1.0,
                Input::ReadNoise(i) => noise[(i, c)] = 1.0,
            }
        }
        // v = J (R y_all + N w) + Rw w, J = diag(-I_nz, I_ny).
        let mut read = DMatrix::zeros(nv, no);
        for (i, &o) in reads.iter().enumerate() {
            read[(i, o)] = 1.0;
        }
        let sign = DMatrix::from_diagonal(&nalgebra::DVector::from_fn(
            nv,
            |i, _| if i < nz { -1.0 } else { 1.0 },
        ));
        let pv_y = &sign * &read;
        let pv_w = &sign * &noise + refs.clone();
        let (mut pz_y, mut pz_u, mut pz_w) = (
            DMatrix::zeros(np, no),
            DMatrix::zeros(np, nu),
            DMatrix::zeros(np, nw),
        );
        for (r, z) in outputs.iter().enumerate() {
            match *z {
                Output::Plant(o) => pz_y[(r, o)] = 1.0,
                Output::Control(j) => pz_u[(r, j)] = 1.0,
                Output::PlantInput(j) => {
                    pz_u[(r, j)] = 1.0;
                    pz_w.set_row(r, &sw.row(ctrl[j]));
                }
                Output::Error(i) => {
                    pz_y[(r, reads[i])] = -1.0;
                    pz_w.set_row(r, &refs.row(i));
                }
                Output::Read(i) => pz_y.set_row(r, &read.row(i)),
                Output::ReadNoisy(i) => {
                    pz_y.set_row(r, &read.row(i));
                    pz_w.set_row(r, &noise.row(i));
                }
            }
        }
        Ok(Selection {
            su,
            sw,
            pz_y,
            pz_u,
            pz_w,
            pv_y,
            pv_w,
        })
    }

    /// The generalized plant of `lin` (which must have the names the selection was made
    /// for).
    pub(super) fn apply(&self, lin: &Linearization) -> Generalized {
        let (b, c, d) = (&lin.b, &lin.c, &lin.d);
        let (pz_d, pv_d) = (&self.pz_y * d, &self.pv_y * d);
        Generalized {
            a: lin.a.clone(),
            b1: b * &self.sw,
            b2: b * &self.su,
            c1: &self.pz_y * c,
            c2: &self.pv_y * c,
            d11: &pz_d * &self.sw + &self.pz_w,
            d12: &pz_d * &self.su + &self.pz_u,
            d21: &pv_d * &self.sw + &self.pv_w,
            d22: pv_d * &self.su,
        }
    }

    /// The adjoint of [`Selection::apply`]: from a gradient with respect to the
    /// generalized plant to the gradient with respect to the linearization's `A`, `B`,
    /// `C`, `D`.
    pub(super) fn adjoint(&self, g: &Generalized) -> MatrixGradient {
        let (swt, sut) = (self.sw.transpose(), self.su.transpose());
        let (pzt, pvt) = (self.pz_y.transpose(), self.pv_y.transpose());
        MatrixGradient {
            a: g.a.clone(),
            b: &g.b1 * &swt + &g.b2 * &sut,
            c: &pzt * &g.c1 + &pvt * &g.c2,
            d: &pzt * (&g.d11 * &swt + &g.d12 * &sut) + &pvt * (&g.d21 * &swt + &g.d22 * &sut),
        }
    }
}

impl Generalized {
    /// `W z` with `w = F w_ext`: a shaping filter `F` before the exogenous inputs and a
    /// weight `W` after the performance outputs.
    pub(super) fn weighted(&self, f: &StateSpace, w: &StateSpace) -> Result<Self, String> {
        let (n, nw, np) = (self.a.nrows(), self.b1.ncols(), self.c1.nrows());
        let (nu, nv) = (self.b2.ncols(), self.c2.nrows());
        if f.outputs() != nw {
            return Err(format!(
                "the filter has {} outputs for {nw} inputs of the transfer",
                f.outputs()
            ));
        }
        if w.inputs() != np {
            return Err(format!(
                "the weight has {} inputs for {np} outputs of the transfer",
                w.inputs()
            ));
        }
        let (nf, no, ne, nzw) = (f.states(), w.states(), f.inputs(), w.outputs());
        let nt = n + nf + no;
        let mut a = DMatrix::zeros(nt, nt);
        a.view_mut((0, 0), (n, n)).copy_from(&self.a);
        a.view_mut((0, n), (n, nf)).copy_from(&(&self.b1 * &f.c));
        a.view_mut((n, n), (nf, nf)).copy_from(&f.a);
        a.view_mut((n + nf, 0), (no, n)).copy_from(&(&w.b * &self.c1));
        a.view_mut((n + nf, n), (no, nf))
            .copy_from(&(&w.b * &self.d11 * &f.c));
        a.view_mut((n + nf, n + nf), (no, no)).copy_from(&w.a);
        let mut b1 = DMatrix::zeros(nt, ne);
        b1.view_mut((0, 0), (n, ne)).copy_from(&(&self.b1 * &f.d));
        b1.view_mut((n, 0), (nf, ne)).copy_from(&f.b);
        b1.view_mut((n + nf, 0), (no, ne))
            .copy_from(&(&w.b * &self.d11 * &f.d));
        let mut b2 = DMatrix::zeros(nt, nu);
        b2.view_mut((0, 0), (n, nu)).copy_from(&self.b2);
        b2.view_mut((n + nf, 0), (no, nu)).copy_from(&(&w.b * &self.d12));
        let mut c1 = DMatrix::zeros(nzw, nt);
        c1.view_mut((0, 0), (nzw, n)).copy_from(&(&w.d * &self.c1));
        c1.view_mut((0, n), (nzw, nf))
            .copy_from(&(&w.d * &self.d11 * &f.c));
        c1.view_mut((0, n + nf), (nzw, no)).copy_from(&w.c);
        let mut c2 = DMatrix::zeros(nv, nt);
        c2.view_mut((0, 0), (nv, n)).copy_from(&self.c2);
        c2.view_mut((0, n), (nv, nf)).copy_from(&(&self.d21 * &f.c));
        Ok(Generalized {
            a,
            b1,
            b2,
            c1,
            c2,
            d11: &w.d * &self.d11 * &f.d,
            d12: &w.d * &self.d12,
            d21: &self.d21 * &f.d,
            d22: self.d22.clone(),
        })
    }

    /// The adjoint of [`Generalized::weighted`] (which is affine): from a gradient `g` with
    /// respect to the weighted plant to the gradient with respect to the plant before
    /// weighting, which has `n` states.
    pub(super) fn unweighted_gradient(
        g: &Generalized,
        n: usize,
        f: &StateSpace,
        w: &StateSpace,
    ) -> Generalized {
        let (nf, no) = (f.states(), w.states());
        let (fct, fdt, wbt, wdt) = (f.c.transpose(), f.d.transpose(), w.b.transpose(), w.d.transpose());
        let ga = |r: usize, c: usize, nr: usize, nc: usize| g.a.view((r, c), (nr, nc)).into_owned();
        let low = n + nf;
        Generalized {
            a: ga(0, 0, n, n),
            b1: ga(0, n, n, nf) * &fct + g.b1.rows(0, n) * &fdt,
            b2: g.b2.rows(0, n).into_owned(),
            c1: &wbt * ga(low, 0, no, n) + &wdt * g.c1.columns(0, n),
            c2: g.c2.columns(0, n).into_owned(),
            d11: &wbt * (ga(low, n, no, nf) * &fct + g.b1.rows(low, no) * &fdt)
                + &wdt * (g.c1.columns(n, nf) * &fct + &g.d11 * &fdt),
            d12: &wbt * g.b2.rows(low, no) + &wdt * &g.d12,
            d21: g.c2.columns(n, nf) * &fct + &g.d21 * &fdt,
            d22: g.d22.clone(),
        }
    }

    /// Closes the loop with `controller`.
    pub(super) fn close(&self, controller: &Controller) -> Result<ClosedLoop, String> {
        let (n, k) = (self.a.nrows(), controller.order());
        let (nw, np, nu, nv) = (self.b1.ncols(), self.c1.nrows(), self.b2.ncols(), self.c2.nrows());
        let mut at = DMatrix::zeros(n + k, n + k);
        at.view_mut((0, 0), (n, n)).copy_from(&self.a);
        let mut b1 = DMatrix::zeros(n + k, nw);
        b1.view_mut((0, 0), (n, nw)).copy_from(&self.b1);
        let mut b2 = DMatrix::zeros(n + k, k + nu);
        b2.view_mut((0, k), (n, nu)).copy_from(&self.b2);
        b2.view_mut((n, 0), (k, k)).fill_with_identity();
        let mut c1 = DMatrix::zeros(np, n + k);
        c1.view_mut((0, 0), (np, n)).copy_from(&self.c1);
        let mut d12 = DMatrix::zeros(np, k + nu);
        d12.view_mut((0, k), (np, nu)).copy_from(&self.d12);
        let mut c2 = DMatrix::zeros(k + nv, n + k);
        c2.view_mut((0, n), (k, k)).fill_with_identity();
        c2.view_mut((k, 0), (nv, n)).copy_from(&self.c2);
        let mut d21 = DMatrix::zeros(k + nv, nw);
        d21.view_mut((k, 0), (nv, nw)).copy_from(&self.d21);
        let mut d22 = DMatrix::zeros(k + nv, k + nu);
        d22.view_mut((k, k), (nv, nu)).copy_from(&self.d22);
        let gain = stacked(controller);
        let l = (DMatrix::identity(k + nu, k + nu) - &gain * &d22)
            .try_inverse()
            .ok_or("the loop is not well posed: I - K D22 is singular")?;
        let m = &l * &gain;
        let r = DMatrix::identity(k + nv, k + nv) + &d22 * &m;
        let sys = StateSpace::new(
            &at + &b2 * &m * &c2,
            &b1 + &b2 * &m * &d21,
            &c1 + &d12 * &m * &c2,
            &self.d11 + &d12 * &m * &d21,
        )?;
        Ok(ClosedLoop {
            sys,
            b2,
            c2,
            d12,
            d21,
            l,
            m,
            r,
            order: k,
        })
    }
}

/// `[[A_K, B_K], [C_K, D_K]]`.
pub fn stacked(c: &Controller) -> DMatrix<f64> {
    let (k, nu, nv) = (c.order(), c.ck.nrows(), c.bk.ncols());
    let mut g = DMatrix::zeros(k + nu, k + nv);
    g.view_mut((0, 0), (k, k)).copy_from(&c.ak);
    g.view_mut((0, k), (k, nv)).copy_from(&c.bk);
    g.view_mut((k, 0), (nu, k)).copy_from(&c.ck);
    g.view_mut((k, k), (nu, nv)).copy_from(&c.dk);
    g
}

/// A closed-loop system with what the chain rule needs.
#[derive(Clone, Debug)]
pub struct ClosedLoop {
    pub sys: StateSpace,
    b2: DMatrix<f64>,
    c2: DMatrix<f64>,
    d12: DMatrix<f64>,
    d21: DMatrix<f64>,
    l: DMatrix<f64>,
    /// `(I - K D22~)^-1 K`.
    m: DMatrix<f64>,
    r: DMatrix<f64>,
    /// The controller's order, the states absorbed after the plant's.
    order: usize,
}

impl ClosedLoop {
    /// `B2~^T G_A C2~^T + B2~^T G_B D21~^T + D12~^T G_C C2~^T + D12~^T G_D D21~^T`, the
    /// gradient with respect to `M`.
    fn inner(&self, g: &MatrixGradient) -> DMatrix<f64> {
        self.b2.transpose() * (&g.a * self.c2.transpose() + &g.b * self.d21.transpose())
            + self.d12.transpose() * (&g.c * self.c2.transpose() + &g.d * self.d21.transpose())
    }

    /// The gradient with respect to the stacked controller gain `K`.
    pub fn gain_gradient(&self, g: &MatrixGradient) -> DMatrix<f64> {
        self.l.transpose() * self.inner(g) * self.r.transpose()
    }

    /// The gradient with respect to the matrices of the generalized plant the loop was
    /// closed on (in its shapes), from `A_cl = A~ + B2~ M C2~` and its siblings, with
    /// `dM = M dD22~ M`: the derivative along a change `dP` of the plant is then
    /// `gradient.dot(dP)` ([`Generalized::dot`]), with no loop closed again.
    pub fn plant_gradient(&self, g: &MatrixGradient) -> Generalized {
        let k = self.order;
        let n = self.b2.nrows() - k;
        let (mc, md) = (&self.m * &self.c2, &self.m * &self.d21);
        let (bm, dm) = (&self.b2 * &self.m, &self.d12 * &self.m);
        let (mct, mdt, bmt, dmt) = (mc.transpose(), md.transpose(), bm.transpose(), dm.transpose());
        let b2 = &g.a * &mct + &g.b * &mdt;
        let c2 = &bmt * &g.a + &dmt * &g.c;
        let d12 = &g.c * &mct + &g.d * &mdt;
        let d21 = &bmt * &g.b + &dmt * &g.d;
        let d22 = self.m.transpose() * self.inner(g) * self.m.transpose();
        let (nu, nv) = (b2.ncols() - k, c2.nrows() - k);
        Generalized {
            a: g.a.view((0, 0), (n, n)).into_owned(),
            b1: g.b.rows(0, n).into_owned(),
            b2: b2.view((0, k), (n, nu)).into_owned(),
            c1: g.c.columns(0, n).into_owned(),
            c2: c2.view((k, 0), (nv, n)).into_owned(),
            d11: g.d.clone(),
            d12: d12.columns(k, nu).into_owned(),
            d21: d21.rows(k, nv).into_owned(),
            d22: d22.view((k, k), (nv, nu)).into_owned(),
        }
    }

    /// The gradient with respect to the design variables (zero for FMU parameters, which
    /// act through the linearization instead).
    pub fn design_gradient(&self, space: &DesignSpace, order: usize, g: &MatrixGradient) -> Vec<f64> {
        let gk = self.gain_gradient(g);
        space
            .vars
            .iter()
            .map(|v| v.stacked_index(order).map_or(0.0, |(i, j)| gk[(i, j)]))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::ControllerFile;
    use crate::norms::testing::Rng;
    use crate::norms::{abscissa, hinf};
    use faer::c64;

    fn connect(
        lin: &Linearization,
        c: &Controller,
        i: &[Input],
        o: &[Output],
    ) -> Result<Generalized, String> {
        Ok(Selection::new(lin, c, i, o)?.apply(lin))
    }

    fn names(prefix: &str, n: usize) -> Vec<String> {
        (0..n).map(|i| format!("{prefix}{i}")).collect()
    }

    /// x' = -x + u, y = x; u = ki xi + kx y, xi' = r - y.
    fn lag(ki: f64, kx: f64) -> (Linearization, Controller) {
        let one = |v: f64| DMatrix::from_element(1, 1, v);
        let lin = Linearization {
            states: names("x", 1),
            inputs: names("u", 1),
            outputs: names("y", 1),
            x0: vec![0.0],
            u0: vec![0.0],
            y0: vec![0.0],
            a: one(-1.0),
            b: one(1.0),
            c: one(1.0),
            d: one(0.0),
        };
        let c = Controller::new(&ControllerFile {
            controls: names("u", 1),
            regulated: names("y", 1),
            measured: names("y", 1),
            ki: Some(vec![vec![ki]]),
            kx: Some(vec![vec![kx]]),
            ..ControllerFile::default()
        })
        .unwrap();
        (lin, c)
    }

    #[test]
    fn loops_of_a_first_order_plant_with_integral_action() {
        let (ki, kx) = (2.0, -0.5);
        let (lin, c) = lag(ki, kx);
        let tracking = connect(&lin, &c, &[Input::Reference(0)], &[Output::Plant(0)]).unwrap();
        let cl = tracking.close(&c).unwrap();
        // States [x, xi]: x' = (-1 + kx) x + ki xi, xi' = r - x.
        let expect = DMatrix::from_row_slice(2, 2, &[-1.0 + kx, ki, -1.0, 0.0]);
        assert!((&cl.sys.a - expect).norm() < 1e-15);
        // Integral action: unit DC gain from the reference.
        assert!((cl.sys.frequency_response(0.0)[(0, 0)] - c64::new(1.0, 0.0)).norm() < 1e-12);
        // Loop broken at the plant input: L = (ki / s - kx) / (s + 1), T = L / (1 + L).
        let t = connect(&lin, &c, &[Input::PlantInput(0)], &[Output::Control(0)])
            .unwrap()
            .close(&c)
            .unwrap();
        let s_in = connect(&lin, &c, &[Input::PlantInput(0)], &[Output::PlantInput(0)])
            .unwrap()
            .close(&c)
            .unwrap();
        for w in [0.1, 1.0, 7.0] {
            let s = c64::new(0.0, w);
            let loop_gain = (c64::new(ki, 0.0) / s - kx) / (s + 1.0);
            let t_exact = loop_gain / (loop_gain + 1.0);
            let got = t.sys.frequency_response(w)[(0, 0)];
            assert!((got.norm() - t_exact.norm()).abs() < 1e-12, "w = {w}");
            let s_got = s_in.sys.frequency_response(w)[(0, 0)];
            assert!((s_got - (c64::new(1.0, 0.0) / (loop_gain + 1.0))).norm() < 1e-12);
        }
    }

    #[test]
    fn filters_and_weights_multiply_the_transfer() {
        let (lin, c) = lag(2.0, -0.5);
        let g = connect(&lin, &c, &[Input::Reference(0)], &[Output::Error(0)]).unwrap();
        let f = StateSpace::from_tf(&[3.0], &[1.0, 2.0]).unwrap();
        let w = StateSpace::from_tf(&[1.0, 1.0], &[1.0, 10.0]).unwrap();
        let plain = g.close(&c).unwrap().sys;
        let shaped = g.weighted(&f, &w).unwrap().close(&c).unwrap().sys;
        for x in [0.3, 2.0, 30.0] {
            let expect = w.frequency_response(x)[(0, 0)]
                * plain.frequency_response(x)[(0, 0)]
                * f.frequency_response(x)[(0, 0)];
            assert!((shaped.frequency_response(x)[(0, 0)] - expect).norm() < 1e-12);
        }
        assert!(
            g.weighted(&StateSpace::identity(2), &StateSpace::identity(1))
                .is_err()
        );
    }

    /// A random plant with feedthrough everywhere (including from the controls to the
    /// measurements) and a second-order state-space controller.
    fn with_feedthrough(rng: &mut Rng) -> (Linearization, Controller) {
        let (n, k) = (5, 2);
        let lin = Linearization {
            states: names("x", n),
            inputs: names("u", 3),
            outputs: names("y", 3),
            x0: vec![0.0; n],
            u0: vec![0.0; 3],
            y0: vec![0.0; 3],
            a: rng.matrix(n, n) - DMatrix::identity(n, n) * 3.0,
            b: rng.matrix(n, 3),
            c: rng.matrix(3, n),
            d: rng.matrix(3, 3) * 0.2,
        };
        let rows = |r: usize, c: usize, rng: &mut Rng| -> Vec<Vec<f64>> {
            (0..r)
                .map(|_| (0..c).map(|_| 0.3 * rng.normal()).collect())
                .collect()
        };
        let file = ControllerFile {
            controls: vec!["u0".into(), "u1".into()],
            regulated: vec!["y0".into()],
            measured: vec!["y1".into(), "y2".into()],
            ak: Some(rows(k, k, rng)),
            bk: Some(rows(k, 3, rng)),
            ck: Some(rows(2, k, rng)),
            dk: Some(rows(2, 3, rng)),
            ..ControllerFile::default()
        };
        (lin, Controller::new(&file).unwrap())
    }

    const INPUTS: [Input; 3] = [Input::Disturbance(2), Input::Reference(0), Input::PlantInput(1)];
    const OUTPUTS: [Output; 3] = [Output::Plant(0), Output::Error(0), Output::Control(1)];

    /// The chain rule against finite differences of the stacked gain.
    #[test]
    fn the_chain_rule_matches_finite_differences_with_feedthrough() {
        let mut rng = Rng(1);
        let (lin, c) = with_feedthrough(&mut rng);
        let (n, k) = (lin.states.len(), c.order());
        let g = connect(&lin, &c, &INPUTS, &OUTPUTS).unwrap();
        let space = DesignSpace::all_gains(&c);
        let kappa = space.get(&c);
        let at = |kap: &[f64]| {
            let mut cc = c.clone();
            space.set(&mut cc, kap);
            g.close(&cc).unwrap()
        };
        let cl = at(&kappa);
        // sigma_max at a fixed frequency, and the real part of the leading pole.
        let w = 1.7;
        let (_, grad) = hinf::top_singular_gradients(&cl.sys, w).unwrap().remove(0);
        let mode = abscissa::leading_modes(&cl.sys.a, 1).unwrap().remove(0);
        let mode_grad = MatrixGradient {
            a: mode.grad.clone(),
            ..MatrixGradient::zeros(n + k, 3, 3)
        };
        let sigma_an = cl.design_gradient(&space, k, &grad);
        let alpha_an = cl.design_gradient(&space, k, &mode_grad);
        for j in 0..kappa.len() {
            let h = 1e-6;
            let (mut p, mut m) = (kappa.clone(), kappa.clone());
            p[j] += h;
            m[j] -= h;
            let fd = (hinf::sigma_max(&at(&p).sys, w) - hinf::sigma_max(&at(&m).sys, w)) / (2.0 * h);
            assert!(
                (fd - sigma_an[j]).abs() < 1e-6 * (1.0 + fd.abs()),
                "{}: {} vs {fd}",
                space.vars[j].name,
                sigma_an[j]
            );
            let re = |kap: &[f64]| abscissa::spectral_abscissa(&at(kap).sys.a).unwrap();
            let fd = (re(&p) - re(&m)) / (2.0 * h);
            assert!(
                (fd - alpha_an[j]).abs() < 1e-6 * (1.0 + fd.abs()),
                "{}: {} vs {fd}",
                space.vars[j].name,
                alpha_an[j]
            );
        }
    }

    /// `(x - y) / width`, matrix by matrix.
    fn difference(x: &Generalized, y: &Generalized, width: f64) -> Generalized {
        let d = |x: &DMatrix<f64>, y: &DMatrix<f64>| (x - y) / width;
        Generalized {
            a: d(&x.a, &y.a),
            b1: d(&x.b1, &y.b1),
            b2: d(&x.b2, &y.b2),
            c1: d(&x.c1, &y.c1),
            c2: d(&x.c2, &y.c2),
            d11: d(&x.d11, &y.d11),
            d12: d(&x.d12, &y.d12),
            d21: d(&x.d21, &y.d21),
            d22: d(&x.d22, &y.d22),
        }
    }

    /// `sum <X, Y>` over the nine matrices.
    fn dot(x: &Generalized, y: &Generalized) -> f64 {
        x.a.dot(&y.a)
            + x.b1.dot(&y.b1)
            + x.b2.dot(&y.b2)
            + x.c1.dot(&y.c1)
            + x.c2.dot(&y.c2)
            + x.d11.dot(&y.d11)
            + x.d12.dot(&y.d12)
            + x.d21.dot(&y.d21)
            + x.d22.dot(&y.d22)
    }

    /// The gradient through the generalized plant, weighted, with feedthrough from the
    /// controls to the measurements, against finite differences of the closed loop along
    /// random changes of every matrix of the linearization.
    #[test]
    fn the_plant_gradient_matches_finite_differences_of_the_closed_loop() {
        let mut rng = Rng(4);
        let (lin, c) = with_feedthrough(&mut rng);
        let f = StateSpace::from_tf(&[3.0], &[1.0, 2.0]).unwrap();
        let f = StateSpace::new(
            DMatrix::identity(3, 3) * f.a[(0, 0)],
            DMatrix::identity(3, 3) * f.b[(0, 0)],
            DMatrix::identity(3, 3) * f.c[(0, 0)],
            DMatrix::identity(3, 3) * 0.5,
        )
        .unwrap();
        let weight = StateSpace::new(
            DMatrix::identity(3, 3) * -10.0,
            DMatrix::identity(3, 3),
            DMatrix::identity(3, 3) * -9.0,
            DMatrix::identity(3, 3),
        )
        .unwrap();
        let selection = Selection::new(&lin, &c, &INPUTS, &OUTPUTS).unwrap();
        let plant = |l: &Linearization| selection.apply(l).weighted(&f, &weight).unwrap();
        let cl = plant(&lin).close(&c).unwrap();
        let w = 1.3;
        let (_, grad) = hinf::top_singular_gradients(&cl.sys, w).unwrap().remove(0);
        let mode = abscissa::leading_modes(&cl.sys.a, 1).unwrap().remove(0);
        let mode_grad = MatrixGradient {
            a: mode.grad.clone(),
            ..MatrixGradient::zeros(cl.sys.states(), 3, 3)
        };
        let back = |g: &MatrixGradient| {
            let through = cl.plant_gradient(g);
            let plain = Generalized::unweighted_gradient(&through, lin.a.nrows(), &f, &weight);
            (through, selection.adjoint(&plain))
        };
        let (sigma_plant, sigma_lin) = back(&grad);
        let (alpha_plant, alpha_lin) = back(&mode_grad);
        for trial in 0..3 {
            let (a, b, cc, d) = (
                rng.matrix(5, 5),
                rng.matrix(5, 3),
                rng.matrix(3, 5),
                rng.matrix(3, 3) * 0.2,
            );
            let moved = |h: f64| Linearization {
                a: &lin.a + &a * h,
                b: &lin.b + &b * h,
                c: &lin.c + &cc * h,
                d: &lin.d + &d * h,
                ..lin.clone()
            };
            let h = 1e-6;
            let dp = difference(&plant(&moved(h)), &plant(&moved(-h)), 2.0 * h);
            let sigma = |h: f64| hinf::sigma_max(&plant(&moved(h)).close(&c).unwrap().sys, w);
            let alpha =
                |h: f64| abscissa::spectral_abscissa(&plant(&moved(h)).close(&c).unwrap().sys.a).unwrap();
            let (fd_sigma, fd_alpha) = (
                (sigma(h) - sigma(-h)) / (2.0 * h),
                (alpha(h) - alpha(-h)) / (2.0 * h),
            );
            let (plus, minus) = (moved(h), moved(-h));
            for (what, an, fd) in [
                ("sigma through the plant", dot(&sigma_plant, &dp), fd_sigma),
                ("alpha through the plant", dot(&alpha_plant, &dp), fd_alpha),
                (
                    "sigma through the linearization",
                    along_difference(&sigma_lin, &plus, &minus, 2.0 * h),
                    fd_sigma,
                ),
                (
                    "alpha through the linearization",
                    along_difference(&alpha_lin, &plus, &minus, 2.0 * h),
                    fd_alpha,
                ),
            ] {
                assert!(
                    (fd - an).abs() < 1e-6 * (1.0 + fd.abs()),
                    "trial {trial}, {what}: {an} vs {fd}"
                );
            }
        }
    }
}
