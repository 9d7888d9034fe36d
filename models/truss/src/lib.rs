//! The DRAPER I tetrahedral truss of seed 001 (section 5): a pinned space truss of 12 bar
//! elements, four free nodes (12 degrees of freedom), six bipod legs to the ground that
//! carry force actuators, and white-noise disturbance forces at node 1.
//!
//! Finite elements, in inches, pounds (force) and seconds: element `e` between nodes `a`
//! and `b` with unit vector `n` from `a` to `b`, length `L`, area `A` has the stiffness
//! `(E A / L) [[n n^T, -n n^T], [-n n^T, n n^T]]` and the consistent mass
//! `(rho A L / 6) [[2 I, I], [I, 2 I]]` (`rho` = weight density / g); ground nodes are
//! fixed. Damping is the seed's physical realization `C = 0.1 M + 0.001 Ks`. With
//! `q` the 12 nodal displacements (x, y, z of nodes 1 to 4),
//!
//! ```text
//! M q'' + C q' + Ks q = B_u f + B_w w
//! ```
//!
//! where actuator `j` (in element `e`) pushes its nodes apart along the element with force
//! `f_j` (column of `B_u`: `-n` at `a`, `+n` at `b`), and `w_1`, `w_2` act along x and y at
//! node 1. Colocated rate sensors read the elongation rates `B_u^T q'`. The geometry and
//! material come from `data/draper_i_truss.json` (provenance in its `about` text), embedded
//! at compile time. No FMI, no I/O.

#![forbid(unsafe_code)]

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::sync::OnceLock;

/// Elements (and design areas).
pub const NE: usize = 12;
/// Degrees of freedom: x, y, z of the four free nodes.
pub const NDOF: usize = 12;
/// States: displacements then velocities.
pub const NX: usize = 2 * NDOF;
/// Actuators (the bipod elements 7 to 12).
pub const NU: usize = 6;
/// Disturbance forces at node 1 (x, y).
pub const NW: usize = 2;

#[derive(Deserialize)]
struct DataMaterial {
    #[serde(rename = "E_psi")]
    e: f64,
    weight_density_lb_per_in3: f64,
    g_in_per_s2: f64,
}

#[derive(Deserialize)]
struct Data {
    nodes: BTreeMap<String, [f64; 3]>,
    free_nodes: Vec<usize>,
    elements: BTreeMap<String, [usize; 2]>,
    actuator_elements: Vec<usize>,
    material: DataMaterial,
}

/// The truss geometry (0-based indices inside, 1-based in the data and in names).
#[derive(Clone, Debug)]
pub struct Geometry {
    /// Node coordinates, in.
    pub nodes: Vec<[f64; 3]>,
    /// Node index -> first degree of freedom, for free nodes.
    pub dof: Vec<Option<usize>>,
    /// `[a, b]` node indices of each element.
    pub elements: Vec<[usize; 2]>,
    /// Element index of each actuator.
    pub actuators: Vec<usize>,
    /// Young's modulus from the data, psi.
    pub e: f64,
    /// Weight density from the data, lb/in^3.
    pub weight_density: f64,
    /// Gravity from the data, in/s^2.
    pub g: f64,
}

/// The embedded geometry.
pub fn geometry() -> &'static Geometry {
    static G: OnceLock<Geometry> = OnceLock::new();
    G.get_or_init(|| {
        let d: Data = serde_json::from_str(include_str!("../data/draper_i_truss.json"))
            .expect("the embedded truss data parses");
        let count = d.nodes.len();
        let nodes = (1..=count).map(|i| d.nodes[&i.to_string()]).collect();
        let mut dof = vec![None; count];
        for (k, &n) in d.free_nodes.iter().enumerate() {
            dof[n - 1] = Some(3 * k);
        }
        let elements: Vec<[usize; 2]> = (1..=d.elements.len())
            .map(|i| {
                let [a, b] = d.elements[&i.to_string()];
                [a - 1, b - 1]
            })
            .collect();
        assert_eq!(
            (elements.len(), d.free_nodes.len() * 3),
            (NE, NDOF),
            "DRAPER I layout"
        );
        Geometry {
            nodes,
            dof,
            elements,
            actuators: d.actuator_elements.iter().map(|e| e - 1).collect(),
            e: d.material.e,
            weight_density: d.material.weight_density_lb_per_in3,
            g: d.material.g_in_per_s2,
        }
    })
}

impl Geometry {
    /// Unit vector from node `a` to node `b` of element `e`, and its length.
    pub fn direction(&self, e: usize) -> (Vector3<f64>, f64) {
        let [a, b] = self.elements[e];
        let d = Vector3::from(self.nodes[b]) - Vector3::from(self.nodes[a]);
        let l = d.norm();
        (d / l, l)
    }

    /// Element lengths, in.
    pub fn lengths(&self) -> [f64; NE] {
        std::array::from_fn(|e| self.direction(e).1)
    }
}

/// Material and damping (the FMU's parameters besides the areas).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Young's modulus, psi.
    pub e: f64,
    /// Weight density, lb/in^3.
    pub weight_density: f64,
    /// Gravity, in/s^2 (mass density = weight density / g).
    pub g: f64,
    /// `a` of `C = a M + b Ks`, 1/s.
    pub damping_mass: f64,
    /// `b` of `C = a M + b Ks`, s.
    pub damping_stiffness: f64,
}

impl Default for Material {
    /// The seed's values: E = 20,000 psi, 0.1 lb/in^3, g = 386.09 in/s^2, C = 0.1 M + 0.001 Ks.
    fn default() -> Self {
        let g = geometry();
        Material {
            e: g.e,
            weight_density: g.weight_density,
            g: g.g,
            damping_mass: 0.1,
            damping_stiffness: 0.001,
        }
    }
}

/// The assembled structure, with the matrices of `q'' = -M^-1 Ks q - M^-1 C q' + M^-1 (B_u f + B_w w)`.
#[derive(Clone, Debug)]
pub struct Truss {
    pub areas: [f64; NE],
    pub material: Material,
    pub mass: DMatrix<f64>,
    pub stiffness: DMatrix<f64>,
    pub damping: DMatrix<f64>,
    /// Actuator influence `B_u` (12 x 6).
    pub b_u: DMatrix<f64>,
    /// Disturbance influence `B_w` (12 x 2).
    pub b_w: DMatrix<f64>,
    minv_k: DMatrix<f64>,
    minv_c: DMatrix<f64>,
    minv_b: DMatrix<f64>,
}

impl Truss {
    /// Assembles the truss; every area must be positive and the material physical.
    pub fn new(areas: [f64; NE], material: Material) -> Result<Self, String> {
        if let Some(i) = areas.iter().position(|a| !(a.is_finite() && *a > 0.0)) {
            return Err(format!("area A{} = {} in^2 must be positive", i + 1, areas[i]));
        }
        let Material {
            e,
            weight_density,
            g,
            damping_mass,
            damping_stiffness,
        } = material;
        if !(e > 0.0 && weight_density > 0.0 && g > 0.0 && damping_mass >= 0.0 && damping_stiffness >= 0.0) {
            return Err("E, the weight density and g must be positive, the damping coefficients >= 0".into());
        }
        let geo = geometry();
        let rho = weight_density / g;
        let (mut m, mut k) = (DMatrix::zeros(NDOF, NDOF), DMatrix::zeros(NDOF, NDOF));
        let add = |mat: &mut DMatrix<f64>, i: usize, j: usize, block: &Matrix3<f64>| {
            if let (Some(a), Some(b)) = (geo.dof[i], geo.dof[j]) {
                let mut v = mat.view_mut((a, b), (3, 3));
                v += block;
            }
        };
        for (el, &[a, b]) in geo.elements.iter().enumerate() {
            let (n, l) = geo.direction(el);
            let nn = n * n.transpose() * (e * areas[el] / l);
            let mm = Matrix3::identity() * (rho * areas[el] * l / 6.0);
            for (i, j, sign) in [(a, a, 1.0), (b, b, 1.0), (a, b, -1.0), (b, a, -1.0)] {
                add(&mut k, i, j, &(nn * sign));
                add(&mut m, i, j, &(mm * if sign > 0.0 { 2.0 } else { 1.0 }));
            }
        }
        let mut b_u = DMatrix::zeros(NDOF, NU);
        for (j, &el) in geo.actuators.iter().enumerate() {
            let (n, _) = geo.direction(el);
            let [a, b] = geo.elements[el];
            for (node, sign) in [(a, -1.0), (b, 1.0)] {
                if let Some(d) = geo.dof[node] {
                    b_u.view_mut((d, j), (3, 1)).copy_from(&(n * sign));
                }
            }
        }
        let mut b_w = DMatrix::zeros(NDOF, NW);
        let top = geo.dof[0].expect("node 1 is free");
        b_w[(top, 0)] = 1.0;
        b_w[(top + 1, 1)] = 1.0;
        let c = &m * damping_mass + &k * damping_stiffness;
        let chol = m
            .clone()
            .cholesky()
            .ok_or("the mass matrix is not positive definite")?;
        let mut b = DMatrix::zeros(NDOF, NU + NW);
        b.view_mut((0, 0), (NDOF, NU)).copy_from(&b_u);
        b.view_mut((0, NU), (NDOF, NW)).copy_from(&b_w);
        Ok(Truss {
            areas,
            material,
            minv_k: chol.solve(&k),
            minv_c: chol.solve(&c),
            minv_b: chol.solve(&b),
            mass: m,
            stiffness: k,
            damping: c,
            b_u,
            b_w,
        })
    }

    /// The truss with every area equal to `area`.
    pub fn uniform(area: f64) -> Result<Self, String> {
        Self::new([area; NE], Material::default())
    }

    /// Structural weight `weight density * sum(A_i L_i)`, lb.
    pub fn weight(&self) -> f64 {
        let l = geometry().lengths();
        self.material.weight_density * self.areas.iter().zip(l).map(|(a, l)| a * l).sum::<f64>()
    }

    /// Undamped natural frequencies `sqrt(eig(Ks, M))`, rad/s, ascending.
    pub fn natural_frequencies(&self) -> Vec<f64> {
        let l = self.mass.clone().cholesky().expect("checked in new").l();
        let li = l.clone().try_inverse().expect("Cholesky factor is invertible");
        let s = &li * &self.stiffness * li.transpose();
        let mut w: Vec<f64> = s
            .symmetric_eigenvalues()
            .iter()
            .map(|v| v.max(0.0).sqrt())
            .collect();
        w.sort_by(f64::total_cmp);
        w
    }

    /// `x' = f(x, u, w)` with `x = [q; q']`, actuator forces `u` and disturbances `w` (lb).
    pub fn derivatives(&self, x: &[f64; NX], u: &[f64; NU], w: &[f64; NW], dx: &mut [f64; NX]) {
        let (q, qd) = x.split_at(NDOF);
        dx[..NDOF].copy_from_slice(qd);
        for i in 0..NDOF {
            let mut a = 0.0;
            for j in 0..NDOF {
                a -= self.minv_k[(i, j)] * q[j] + self.minv_c[(i, j)] * qd[j];
            }
            for (j, f) in u.iter().chain(w).enumerate() {
                a += self.minv_b[(i, j)] * f;
            }
            dx[NDOF + i] = a;
        }
    }

    /// Elongation rates of the actuator elements `B_u^T q'`, in/s.
    pub fn elongation_rates(&self, x: &[f64; NX]) -> [f64; NU] {
        let qd = DVector::from_column_slice(&x[NDOF..]);
        let r = self.b_u.transpose() * qd;
        std::array::from_fn(|j| r[j])
    }

    /// The first-order model `x' = A x + B [u; w]`.
    pub fn state_space(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let mut a = DMatrix::zeros(NX, NX);
        a.view_mut((0, NDOF), (NDOF, NDOF)).fill_with_identity();
        a.view_mut((NDOF, 0), (NDOF, NDOF)).copy_from(&(-&self.minv_k));
        a.view_mut((NDOF, NDOF), (NDOF, NDOF)).copy_from(&(-&self.minv_c));
        let mut b = DMatrix::zeros(NX, NU + NW);
        b.view_mut((NDOF, 0), (NDOF, NU + NW)).copy_from(&self.minv_b);
        (a, b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn natural_frequencies_match_the_data_and_do_not_depend_on_the_area() {
        // The data's "about" text: 31.394, 31.395, 72.888, 72.890, 74.904, 122.81 rad/s.
        let expect = [31.394, 31.395, 72.888, 72.890, 74.904, 122.81];
        for area in [120.0, 7.5] {
            let w = Truss::uniform(area).unwrap().natural_frequencies();
            for (got, want) in w.iter().zip(expect) {
                assert!((got - want).abs() < 6e-4 * want, "A = {area}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn weight_and_the_pinned_structure() {
        // 0.1 lb/in^3 * sum(A L) = 11,084 lb at 120 in^2 (the data's "about" text).
        let t = Truss::uniform(120.0).unwrap();
        assert!((t.weight() - 11084.0).abs() < 1.0, "{}", t.weight());
        // Symmetric, positive definite stiffness: no rigid-body mode.
        assert!((&t.stiffness - t.stiffness.transpose()).norm() < 1e-9 * t.stiffness.norm());
        assert!(t.stiffness.clone().cholesky().is_some());
        // A bipod leg to the ground moves only its free node.
        let geo = geometry();
        assert_eq!(geo.actuators, (6..12).collect::<Vec<_>>());
        assert_eq!(t.b_u.column(0).iter().filter(|v| **v != 0.0).count(), 3);
    }

    #[test]
    fn rates_are_colocated_with_the_actuators() {
        // Power balance: the actuators' work rate f . (B_u^T q') equals (B_u f) . q'.
        let t = Truss::uniform(100.0).unwrap();
        let mut x = [0.0; NX];
        for (i, v) in x.iter_mut().enumerate().skip(NDOF) {
            *v = (i as f64 * 0.37).sin();
        }
        let f = [1.0, -2.0, 0.5, 3.0, -1.0, 0.25];
        let rates = t.elongation_rates(&x);
        let lhs: f64 = f.iter().zip(rates).map(|(f, r)| f * r).sum();
        let force = &t.b_u * DVector::from_column_slice(&f);
        let rhs: f64 = force.iter().zip(&x[NDOF..]).map(|(a, b)| a * b).sum();
        assert!((lhs - rhs).abs() < 1e-12);
        assert!(
            Truss::new([0.0; NE], Material::default())
                .unwrap_err()
                .contains("A1")
        );
    }
}
