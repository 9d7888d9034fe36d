//! Nonlinear attitude dynamics of the Brazilian VLS satellite launcher during the
//! atmospheric flight phase, as printed in section 4.1 of Simões, Apkarian and Noll,
//! "Nonsmooth multi-objective synthesis with applications" (after Oliva and Leite Filho,
//! 2002).
//!
//! States `x = [v, w, p, q, r, theta, psi, phi]` (m/s, m/s, rad/s, rad/s, rad/s, rad, rad,
//! rad), inputs `u = [beta_z, beta_y, beta_r]` (nozzle deflections, rad):
//!
//! ```text
//! v'     = Yv v - g sin(theta) sin(phi) + g cos(theta) sin(psi) cos(phi) + Yr r + p w + Yby beta_y
//! w'     = Zw w - g sin(theta) cos(phi) - g cos(theta) sin(psi) sin(phi) + Zq q - p v + Zbz beta_z
//! p'     = Lp p + Lqr q r + Lbr beta_r
//! q'     = Mw w + Mq q + Mpr p r + Mbz beta_z
//! r'     = Nv v + Nr r + Npq p q + Nby beta_y
//! theta' = cos(phi) sec(psi) q - sin(phi) sec(psi) r
//! psi'   = sin(phi) q + cos(phi) r
//! phi'   = p - tan(psi) cos(phi) q + tan(psi) sin(phi) r
//! ```
//!
//! Two corrections to the printed text, both forced by consistency:
//!
//! * **phi equation.** The paper prints `- tan(psi) cos(psi) q`. The attitude kinematics of
//!   a pitch-yaw-roll sequence are the inverse of the map `(theta', psi', phi') -> (p, q, r)`;
//!   solving the printed `theta'` and `psi'` rows for `q` and `r` and substituting into
//!   `p = phi' + sin(psi) theta'` gives `phi' = p - tan(psi) (cos(phi) q - sin(phi) r)`. The
//!   printed `cos(psi)` is a typo of `cos(phi)`: with it the three rows would not be the
//!   kinematics of any rotation sequence, and `phi'` would not vanish for a pure yaw rate at
//!   `phi = 90 deg` as it must. We use `cos(phi)`.
//! * **N_pq.** The `r'` equation has the product `p q`, whose coefficient the paper's list
//!   names `N_pr = -0.9231`; it is the coefficient of `p q` and is called `n_pq` here.
//!
//! The model knows nothing of FMI: [`derivatives`] and [`jacobian`] are plain functions of
//! the state, the input and [`Params`].

#![forbid(unsafe_code)]

/// Number of continuous states.
pub const NX: usize = 8;
/// Number of control inputs.
pub const NU: usize = 3;

/// State names in state-vector order.
pub const STATE_NAMES: [&str; NX] = ["v", "w", "p", "q", "r", "theta", "psi", "phi"];
/// Input names in input-vector order.
pub const INPUT_NAMES: [&str; NU] = ["beta_z", "beta_y", "beta_r"];

/// Model coefficients (SI units, angles in radians) and gravity.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    /// Gravity acceleration, m/s^2.
    pub g: f64,
    pub y_v: f64,
    pub y_r: f64,
    pub y_beta_y: f64,
    pub z_w: f64,
    pub z_q: f64,
    pub z_beta_z: f64,
    pub l_p: f64,
    pub l_qr: f64,
    pub l_beta_r: f64,
    pub m_w: f64,
    pub m_q: f64,
    pub m_pr: f64,
    pub m_beta_z: f64,
    pub n_v: f64,
    pub n_r: f64,
    pub n_pq: f64,
    pub n_beta_y: f64,
}

impl Default for Params {
    /// The coefficients printed in section 4.1 of the paper.
    fn default() -> Self {
        Params {
            g: 9.81,
            y_v: -0.0162,
            y_r: -87.9,
            y_beta_y: -10.87,
            z_w: -0.0162,
            z_q: 87.9,
            z_beta_z: 10.87,
            l_p: -0.0289,
            l_qr: 0.0,
            l_beta_r: 25.89,
            m_w: 0.0022,
            m_q: 0.0148,
            m_pr: 0.8333,
            m_beta_z: 4.08,
            n_v: -0.0022,
            n_r: 0.0151,
            n_pq: -0.9231,
            n_beta_y: 4.08,
        }
    }
}

/// Name, unit and meaning of each coefficient, in the order of [`Params::to_array`].
pub const PARAM_INFO: [(&str, &str, &str); 18] = [
    ("g", "m/s2", "Gravity acceleration"),
    ("Y_v", "1/s", "Sideslip velocity damping"),
    ("Y_r", "m/s", "Lateral force per yaw rate"),
    ("Y_beta_y", "m/s2", "Lateral force per yaw nozzle deflection"),
    ("Z_w", "1/s", "Normal velocity damping"),
    ("Z_q", "m/s", "Normal force per pitch rate"),
    ("Z_beta_z", "m/s2", "Normal force per pitch nozzle deflection"),
    ("L_p", "1/s", "Roll damping"),
    ("L_qr", "1", "Roll acceleration per pitch rate times yaw rate"),
    ("L_beta_r", "1/s2", "Roll acceleration per roll nozzle deflection"),
    ("M_w", "1/(m.s)", "Pitch acceleration per normal velocity"),
    ("M_q", "1/s", "Pitch damping"),
    ("M_pr", "1", "Pitch acceleration per roll rate times yaw rate"),
    (
        "M_beta_z",
        "1/s2",
        "Pitch acceleration per pitch nozzle deflection",
    ),
    ("N_v", "1/(m.s)", "Yaw acceleration per sideslip velocity"),
    ("N_r", "1/s", "Yaw damping"),
    (
        "N_pq",
        "1",
        "Yaw acceleration per roll rate times pitch rate (printed as N_pr)",
    ),
    ("N_beta_y", "1/s2", "Yaw acceleration per yaw nozzle deflection"),
];

impl Params {
    /// The coefficients in the order of [`PARAM_INFO`].
    pub fn to_array(&self) -> [f64; 18] {
        [
            self.g,
            self.y_v,
            self.y_r,
            self.y_beta_y,
            self.z_w,
            self.z_q,
            self.z_beta_z,
            self.l_p,
            self.l_qr,
            self.l_beta_r,
            self.m_w,
            self.m_q,
            self.m_pr,
            self.m_beta_z,
            self.n_v,
            self.n_r,
            self.n_pq,
            self.n_beta_y,
        ]
    }

    /// The inverse of [`Params::to_array`].
    pub fn from_array(a: &[f64; 18]) -> Self {
        let [
            g,
            y_v,
            y_r,
            y_beta_y,
            z_w,
            z_q,
            z_beta_z,
            l_p,
            l_qr,
            l_beta_r,
            m_w,
            m_q,
            m_pr,
            m_beta_z,
            n_v,
            n_r,
            n_pq,
            n_beta_y,
        ] = *a;
        Params {
            g,
            y_v,
            y_r,
            y_beta_y,
            z_w,
            z_q,
            z_beta_z,
            l_p,
            l_qr,
            l_beta_r,
            m_w,
            m_q,
            m_pr,
            m_beta_z,
            n_v,
            n_r,
            n_pq,
            n_beta_y,
        }
    }
}

/// State derivatives `dx = f(x, u)`.
pub fn derivatives(p: &Params, x: &[f64; NX], u: &[f64; NU], dx: &mut [f64; NX]) {
    let [v, w, pr, q, r, theta, psi, phi] = *x;
    let [beta_z, beta_y, beta_r] = *u;
    let (s_th, c_th) = theta.sin_cos();
    let (s_ps, c_ps) = psi.sin_cos();
    let (s_ph, c_ph) = phi.sin_cos();
    let g = p.g;
    dx[0] = p.y_v * v - g * s_th * s_ph + g * c_th * s_ps * c_ph + p.y_r * r + pr * w + p.y_beta_y * beta_y;
    dx[1] = p.z_w * w - g * s_th * c_ph - g * c_th * s_ps * s_ph + p.z_q * q - pr * v + p.z_beta_z * beta_z;
    dx[2] = p.l_p * pr + p.l_qr * q * r + p.l_beta_r * beta_r;
    dx[3] = p.m_w * w + p.m_q * q + p.m_pr * pr * r + p.m_beta_z * beta_z;
    dx[4] = p.n_v * v + p.n_r * r + p.n_pq * pr * q + p.n_beta_y * beta_y;
    dx[5] = (c_ph * q - s_ph * r) / c_ps;
    dx[6] = s_ph * q + c_ph * r;
    dx[7] = pr - s_ps / c_ps * (c_ph * q - s_ph * r);
}

/// Analytic Jacobians `(df/dx, df/du)` at `(x, u)`, row-major.
pub fn jacobian(p: &Params, x: &[f64; NX], _u: &[f64; NU]) -> ([[f64; NX]; NX], [[f64; NU]; NX]) {
    let [v, w, pr, q, r, theta, psi, phi] = *x;
    let (s_th, c_th) = theta.sin_cos();
    let (s_ps, c_ps) = psi.sin_cos();
    let (s_ph, c_ph) = phi.sin_cos();
    let g = p.g;
    let mut a = [[0.0; NX]; NX];
    let mut b = [[0.0; NU]; NX];
    // Indices: v=0 w=1 p=2 q=3 r=4 theta=5 psi=6 phi=7.
    a[0][0] = p.y_v;
    a[0][1] = pr;
    a[0][2] = w;
    a[0][4] = p.y_r;
    a[0][5] = -g * c_th * s_ph - g * s_th * s_ps * c_ph;
    a[0][6] = g * c_th * c_ps * c_ph;
    a[0][7] = -g * s_th * c_ph - g * c_th * s_ps * s_ph;
    b[0][1] = p.y_beta_y;

    a[1][0] = -pr;
    a[1][1] = p.z_w;
    a[1][2] = -v;
    a[1][3] = p.z_q;
    a[1][5] = -g * c_th * c_ph + g * s_th * s_ps * s_ph;
    a[1][6] = -g * c_th * c_ps * s_ph;
    a[1][7] = g * s_th * s_ph - g * c_th * s_ps * c_ph;
    b[1][0] = p.z_beta_z;

    a[2][2] = p.l_p;
    a[2][3] = p.l_qr * r;
    a[2][4] = p.l_qr * q;
    b[2][2] = p.l_beta_r;

    a[3][1] = p.m_w;
    a[3][2] = p.m_pr * r;
    a[3][3] = p.m_q;
    a[3][4] = p.m_pr * pr;
    b[3][0] = p.m_beta_z;

    a[4][0] = p.n_v;
    a[4][2] = p.n_pq * q;
    a[4][3] = p.n_pq * pr;
    a[4][4] = p.n_r;
    b[4][1] = p.n_beta_y;

    let k = c_ph * q - s_ph * r; // common kinematic term
    let dk_dphi = -s_ph * q - c_ph * r;
    a[5][3] = c_ph / c_ps;
    a[5][4] = -s_ph / c_ps;
    a[5][6] = k * s_ps / (c_ps * c_ps);
    a[5][7] = dk_dphi / c_ps;

    a[6][3] = s_ph;
    a[6][4] = c_ph;
    a[6][7] = c_ph * q - s_ph * r;

    a[7][2] = 1.0;
    a[7][3] = -s_ps / c_ps * c_ph;
    a[7][4] = s_ps / c_ps * s_ph;
    a[7][6] = -k / (c_ps * c_ps);
    a[7][7] = -s_ps / c_ps * dk_dphi;
    (a, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_point() -> ([f64; NX], [f64; NU]) {
        (
            [0.3, -0.7, 0.05, -0.02, 0.04, 0.2, -0.3, 0.6],
            [0.01, -0.02, 0.03],
        )
    }

    #[test]
    fn parameter_array_round_trips() {
        let p = Params::default();
        assert_eq!(Params::from_array(&p.to_array()), p);
        assert_eq!(p.to_array()[16], -0.9231);
    }

    #[test]
    fn origin_is_an_equilibrium() {
        let mut dx = [1.0; NX];
        derivatives(&Params::default(), &[0.0; NX], &[0.0; NU], &mut dx);
        assert_eq!(dx, [0.0; NX]);
    }

    #[test]
    fn analytic_jacobian_matches_central_differences() {
        let p = Params::default();
        let (x, u) = sample_point();
        let (a, b) = jacobian(&p, &x, &u);
        let h = 1e-6;
        for j in 0..NX + NU {
            let (mut xp, mut xm, mut up, mut um) = (x, x, u, u);
            if j < NX {
                xp[j] += h;
                xm[j] -= h;
            } else {
                up[j - NX] += h;
                um[j - NX] -= h;
            }
            let (mut fp, mut fm) = ([0.0; NX], [0.0; NX]);
            derivatives(&p, &xp, &up, &mut fp);
            derivatives(&p, &xm, &um, &mut fm);
            for i in 0..NX {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                let exact = if j < NX { a[i][j] } else { b[i][j - NX] };
                assert!(
                    (fd - exact).abs() <= 1e-7 * (1.0 + exact.abs()),
                    "d f{i} / d x{j}: analytic {exact}, finite difference {fd}"
                );
            }
        }
    }

    #[test]
    fn euler_kinematics_invert_the_body_rate_map() {
        // For a pitch-yaw-roll sequence, body rates are p = phi' + sin(psi) theta',
        // q = cos(psi) cos(phi) theta' + sin(phi) psi', r = -cos(psi) sin(phi) theta' + cos(phi) psi'.
        let (theta, psi, phi): (f64, f64, f64) = (0.3, -0.4, 0.7);
        let (dth, dps, dph): (f64, f64, f64) = (0.11, -0.05, 0.08);
        let pr = dph + psi.sin() * dth;
        let q = psi.cos() * phi.cos() * dth + phi.sin() * dps;
        let r = -psi.cos() * phi.sin() * dth + phi.cos() * dps;
        let x = [0.0, 0.0, pr, q, r, theta, psi, phi];
        let mut dx = [0.0; NX];
        derivatives(&Params::default(), &x, &[0.0; NU], &mut dx);
        for (got, want) in dx[5..].iter().zip([dth, dps, dph]) {
            assert!((got - want).abs() < 1e-14, "{got} vs {want}");
        }
    }
}
