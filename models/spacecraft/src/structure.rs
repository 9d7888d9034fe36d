//! The spacecraft of seed 000, section 5: a rigid cylindrical hub with `N` identical
//! I-beam appendages clamped to it, Euler-Bernoulli beam finite elements with Hermite
//! cubics (equations (2)-(6)), the constrained eigenproblem (3) and the modal control
//! influence (4).

use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// The seed's Table 1 (SI units).
#[derive(Clone, Debug, PartialEq)]
pub struct Data {
    /// Appendage material density, kg/m^3.
    pub density: f64,
    /// Young's modulus, N/m^2.
    pub modulus: f64,
    /// Hub radius, m.
    pub hub_radius: f64,
    /// Hub mass, kg (a solid cylinder: J = m R^2 / 2).
    pub hub_mass: f64,
    /// Appendage length, m.
    pub length: f64,
    /// Number of appendages.
    pub appendages: usize,
    /// Torque limit U0, N m.
    pub torque: f64,
    /// Web width b, m.
    pub web_width: f64,
    /// Web thickness t1, m.
    pub web_thickness: f64,
    /// Flange thickness t2, m.
    pub flange_thickness: f64,
    /// Distributed payload, kg/m.
    pub payload: f64,
    /// Finite elements per half span.
    pub elements_per_half: usize,
}

impl Default for Data {
    fn default() -> Self {
        Data {
            density: 1880.0,
            modulus: 2.76e11,
            hub_radius: 12.0,
            hub_mass: 4500.0,
            length: 30.0,
            appendages: 2,
            torque: 6.0e4,
            web_width: 0.05,
            web_thickness: 0.0175,
            flange_thickness: 0.0075,
            payload: 9.0,
            elements_per_half: 15,
        }
    }
}

/// How the half flange depth `h` sets the cross section (the seed's Fig. 2 is not in its
/// text; these are the readings of its words).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Section {
    /// (a) An I-beam of total depth `2h`: two flanges of width `b` and thickness `t2`, a
    /// web of thickness `t1` between them; bending about the strong axis.
    Depth,
    /// (b) Two flanges of width `2h` and thickness `t2` on a web of depth `b` and thickness
    /// `t1`; bending about the strong axis (parallel to the flanges).
    Width,
    /// (c) The section of (b) bending about its weak axis (across the flanges).
    WidthWeak,
}

impl Section {
    /// Area (m^2) and second moment of area (m^4) at half flange depth `h` (m).
    pub fn properties(self, d: &Data, h: f64) -> (f64, f64) {
        let (b, t1, t2) = (d.web_width, d.web_thickness, d.flange_thickness);
        match self {
            Section::Depth => {
                let web = 2.0 * h - 2.0 * t2;
                let area = 2.0 * b * t2 + t1 * web;
                let inertia = (b * (2.0 * h).powi(3) - (b - t1) * web.powi(3)) / 12.0;
                (area, inertia)
            }
            Section::Width | Section::WidthWeak => {
                let w = 2.0 * h;
                let area = 2.0 * w * t2 + t1 * b;
                let inertia = if self == Section::Width {
                    (w * (b + 2.0 * t2).powi(3) - (w - t1) * b.powi(3)) / 12.0
                } else {
                    (2.0 * t2 * w.powi(3) + b * t1.powi(3)) / 12.0
                };
                (area, inertia)
            }
        }
    }
}

/// The two-piece spline of eqs. (35) and (37) on `[0, L]`: a cubic on `[0, L/2]` and a
/// cubic continuing it with continuous value and slope on `(L/2, L]`.
pub fn spline(c: &[f64; 6], x: f64, length: f64) -> f64 {
    let s = x / length;
    if s <= 0.5 {
        c[0] + c[1] * s + c[2] * s * s + c[3] * s * s * s
    } else {
        let mid = c[0] + c[1] * 0.5 + c[2] * 0.25 + c[3] * 0.125;
        let slope = (c[1] + c[2] + 0.75 * c[3]) / length;
        let d = x - 0.5 * length;
        mid + slope * d + c[4] * (d / length).powi(2) + c[5] * (d / length).powi(3)
    }
}

/// The structural model of one design: the matrices of eqs. (2) and the modes of (3).
#[derive(Clone, Debug)]
pub struct Structure {
    /// Rotational moment `J*` of the whole spacecraft held rigid, kg m^2.
    pub inertia: f64,
    /// Mass of the appendages' material (payload excluded), kg.
    pub appendage_mass: f64,
    /// Natural frequencies, rad/s, ascending.
    pub frequencies: Vec<f64>,
    /// Modal control influence `beta_0^i` of eq. (4), for each frequency.
    pub influence: Vec<f64>,
}

/// Gauss-Legendre points and weights on [0, 1].
const GAUSS: [(f64, f64); 3] = [
    (0.112_701_665_379_258_3, 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.887_298_334_620_741_7, 5.0 / 18.0),
];

/// Hermite cubics on an element of length `l` at `s` in [0, 1]: values and second
/// derivatives (with respect to x), for the DOFs (w0, w0', w1, w1').
fn hermite(s: f64, l: f64) -> ([f64; 4], [f64; 4]) {
    let (s2, s3) = (s * s, s * s * s);
    let n = [
        1.0 - 3.0 * s2 + 2.0 * s3,
        l * (s - 2.0 * s2 + s3),
        3.0 * s2 - 2.0 * s3,
        l * (s3 - s2),
    ];
    let dd = [
        (-6.0 + 12.0 * s) / (l * l),
        (-4.0 + 6.0 * s) / l,
        (6.0 - 12.0 * s) / (l * l),
        (6.0 * s - 2.0) / l,
    ];
    (n, dd)
}

impl Structure {
    /// Assembles and solves the model with half flange depth `h(x)` (m) along the span.
    /// Fails where the section is not physical (non-positive depth, area or stiffness).
    pub fn new(d: &Data, section: Section, h: impl Fn(f64) -> f64) -> Result<Structure, String> {
        let ne = 2 * d.elements_per_half;
        let l = d.length / ne as f64;
        let ndof = 2 * ne; // node 0 clamped
        let n = d.appendages as f64;
        let mut mass = DMatrix::<f64>::zeros(ndof, ndof);
        let mut stiff = DMatrix::<f64>::zeros(ndof, ndof);
        let mut coupling = DVector::<f64>::zeros(ndof);
        let (mut inertia, mut material) = (0.5 * d.hub_mass * d.hub_radius.powi(2), 0.0);
        for e in 0..ne {
            let x0 = e as f64 * l;
            // Global DOF of each local DOF (None: clamped).
            let dof = |k: usize| (2 * e + k).checked_sub(2);
            for (s, w) in GAUSS {
                let x = x0 + s * l;
                let hx = h(x);
                let (area, second) = section.properties(d, hx);
                if !(hx > 0.0 && area > 0.0 && second > 0.0 && hx.is_finite()) {
                    return Err(format!(
                        "the half flange depth {:.4} cm at x = {x:.2} m gives no physical section",
                        hx * 100.0
                    ));
                }
                let rho = d.density * area + d.payload;
                let ei = d.modulus * second;
                let wl = w * l;
                material += n * d.density * area * wl;
                inertia += n * rho * (d.hub_radius + x).powi(2) * wl;
                let (shape, curv) = hermite(s, l);
                for a in 0..4 {
                    let Some(i) = dof(a) else { continue };
                    coupling[i] += n * rho * (d.hub_radius + x) * shape[a] * wl;
                    for b in 0..4 {
                        let Some(j) = dof(b) else { continue };
                        mass[(i, j)] += n * rho * shape[a] * shape[b] * wl;
                        stiff[(i, j)] += n * ei * curv[a] * curv[b] * wl;
                    }
                }
            }
        }
        // Eq. (3): K v = w^2 (M - m m^T / J*) v, through the Cholesky factor of the
        // constrained mass.
        let constrained: DMatrix<f64> = &mass - &coupling * coupling.transpose() / inertia;
        let chol = constrained
            .cholesky()
            .ok_or("the constrained mass matrix is not positive definite")?;
        let linv = chol
            .l()
            .try_inverse()
            .ok_or("the constrained mass matrix is singular")?;
        let reduced = &linv * &stiff * linv.transpose();
        let eig = SymmetricEigen::new((&reduced + reduced.transpose()) * 0.5);
        let mut order: Vec<usize> = (0..ndof).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let mut frequencies = Vec::with_capacity(ndof);
        let mut influence = Vec::with_capacity(ndof);
        for &k in &order {
            let w2 = eig.eigenvalues[k];
            if w2 <= 0.0 {
                return Err(format!("a non-positive squared frequency {w2:e}"));
            }
            // v = L^-T y, normalized so that v^T (M - m m^T/J*) v = 1.
            let mut v = linv.transpose() * eig.eigenvectors.column(k);
            // The seed's convention: the first nonzero component is positive.
            if v.iter().find(|c| c.abs() > 1e-12).is_some_and(|&c| c < 0.0) {
                v = -v;
            }
            let omega = w2.sqrt();
            frequencies.push(omega);
            influence.push(-(v.dot(&coupling)) / (inertia * omega));
        }
        Ok(Structure {
            inertia,
            appendage_mass: material,
            frequencies,
            influence,
        })
    }
}
