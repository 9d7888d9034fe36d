//! Structured controllers acting at communication points with sample and hold.
//!
//! The general form is a fixed-order state-space controller of order `k` driven by the
//! tracking errors and the measurements, `v = [r - z; y]`:
//!
//! ```text
//! u_k    = C_K xK_k + D_K v_k                      (applied over [t_k, t_k+1))
//! xK_k+1 = xK_k + (t_k+1 - t_k) (A_K xK_k + B_K v_k),  xK_0 = 0   (forward Euler)
//! ```
//!
//! Static output feedback `u = Kx y` is the case `k = 0`, `D_K = [0 Kx]`.
//! Static output feedback with integral action (Figure 4 of Simoes, Apkarian and Noll),
//! `u = Ki * integral(r - z) + Kx * y`, is the special case `k = dim z`, `A_K = 0`,
//! `B_K = [I 0]`, `C_K = Ki`, `D_K = [0 Kx]`: the controller reads `y_k`, `z_k`, applies
//! `u_k = Ki xi_k + Kx y_k` and integrates the error, `xi_k+1 = xi_k + h (r(t_k) - z_k)`.

use nalgebra::{DMatrix, DVector};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;
use toml::Spanned;

/// A controller as written (TOML): the `[controller]` section of a design problem, or the
/// file of `fmusyn simulate --controller`. Gains are given either as `ki` and `kx`
/// (integral form) or as `ak`, `bk`, `ck`, `dk` (state-space form), rows as arrays.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerFile {
    /// FMU inputs driven by the controller (u).
    pub controls: Vec<String>,
    /// FMU outputs that track the references (z); none for a static controller.
    #[serde(default)]
    pub regulated: Vec<String>,
    /// FMU outputs fed back (y).
    pub measured: Vec<String>,
    /// Integral gains, one row per control, one column per regulated output.
    pub ki: Option<Vec<Vec<f64>>>,
    /// Proportional gains, one row per control, one column per measurement.
    pub kx: Option<Vec<Vec<f64>>>,
    /// State-space form: `k x k`.
    pub ak: Option<Vec<Vec<f64>>>,
    /// `k x (dim z + dim y)`, acting on `[r - z; y]`.
    pub bk: Option<Vec<Vec<f64>>>,
    /// `dim u x k`.
    pub ck: Option<Vec<Vec<f64>>>,
    /// `dim u x (dim z + dim y)`.
    pub dk: Option<Vec<Vec<f64>>>,
    /// The sampled loop's period, s: a whole multiple of the communication step
    /// (default: the communication step). Between samples the control holds.
    pub sample_period: Option<f64>,
    /// Simulation only: step amplitudes at t = 0 on regulated outputs, by name.
    #[serde(default)]
    pub reference: BTreeMap<String, f64>,
    /// Design only: entries kept at their start value, by name (`"kx[2,5]"`, 1-based).
    #[serde(default)]
    pub fixed: Vec<Spanned<String>>,
    /// Design only: `"ki[1,1]" = [lower, upper]`, or `"ki" = [lower, upper]` for every
    /// free entry of `ki` (an entry's own bounds override the matrix's).
    #[serde(default)]
    pub bounds: BTreeMap<String, [f64; 2]>,
}

/// Which form the controller was given in (it decides the names of the design variables).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    /// `ki` and `kx`: `u = Ki integral(r - z) + Kx y`.
    Integral,
    /// `kx` alone: static output feedback `u = Kx y`.
    Static,
    /// `ak`, `bk`, `ck`, `dk`.
    StateSpace,
}

/// A validated controller.
#[derive(Clone, Debug, PartialEq)]
pub struct Controller {
    pub controls: Vec<String>,
    pub regulated: Vec<String>,
    pub measured: Vec<String>,
    pub form: Form,
    pub ak: DMatrix<f64>,
    pub bk: DMatrix<f64>,
    pub ck: DMatrix<f64>,
    pub dk: DMatrix<f64>,
    /// The sampled loop's period, s (`None`: every communication point).
    pub sample_period: Option<f64>,
}

fn matrix(rows: &[Vec<f64>], nrows: usize, ncols: usize, what: &str) -> Result<DMatrix<f64>, String> {
    if rows.len() != nrows || rows.iter().any(|r| r.len() != ncols) {
        let shape: Vec<usize> = rows.iter().map(Vec::len).collect();
        return Err(format!(
            "{what} must be {nrows} x {ncols} (rows of lengths {shape:?} given)"
        ));
    }
    if rows.iter().flatten().any(|v| !v.is_finite()) {
        return Err(format!("{what} has a value that is not finite"));
    }
    Ok(DMatrix::from_fn(nrows, ncols, |i, j| rows[i][j]))
}

impl Controller {
    /// No controller: a problem that designs FMU parameters only.
    pub fn none() -> Self {
        Controller {
            controls: vec![],
            regulated: vec![],
            measured: vec![],
            form: Form::Static,
            ak: DMatrix::zeros(0, 0),
            bk: DMatrix::zeros(0, 0),
            ck: DMatrix::zeros(0, 0),
            dk: DMatrix::zeros(0, 0),
            sample_period: None,
        }
    }

    /// Checks names and shapes of a controller as written.
    pub fn new(g: &ControllerFile) -> Result<Self, String> {
        let (controls, regulated, measured) = (g.controls.clone(), g.regulated.clone(), g.measured.clone());
        let (nu, nz, ny) = (controls.len(), regulated.len(), measured.len());
        if nu == 0 {
            return Err("controls is empty".into());
        }
        let nv = nz + ny;
        let (form, ak, bk, ck, dk) = match (&g.ki, &g.kx, &g.ak, &g.bk, &g.ck, &g.dk) {
            (Some(ki), Some(kx), None, None, None, None) => {
                let ki = matrix(ki, nu, nz, "ki")?;
                let kx = matrix(kx, nu, ny, "kx")?;
                let mut bk = DMatrix::zeros(nz, nv);
                bk.view_mut((0, 0), (nz, nz)).fill_with_identity();
                let mut dk = DMatrix::zeros(nu, nv);
                dk.view_mut((0, nz), (nu, ny)).copy_from(&kx);
                (Form::Integral, DMatrix::zeros(nz, nz), bk, ki, dk)
            }
            (None, Some(kx), None, None, None, None) => {
                let kx = matrix(kx, nu, ny, "kx")?;
                let mut dk = DMatrix::zeros(nu, nv);
                dk.view_mut((0, nz), (nu, ny)).copy_from(&kx);
                (
                    Form::Static,
                    DMatrix::zeros(0, 0),
                    DMatrix::zeros(0, nv),
                    DMatrix::zeros(nu, 0),
                    dk,
                )
            }
            (None, None, Some(ak), Some(bk), Some(ck), Some(dk)) => {
                let k = ak.len();
                (
                    Form::StateSpace,
                    matrix(ak, k, k, "ak")?,
                    matrix(bk, k, nv, "bk")?,
                    matrix(ck, nu, k, "ck")?,
                    matrix(dk, nu, nv, "dk")?,
                )
            }
            _ => {
                return Err(
                    "give ki and kx (integral form), kx alone (static output feedback) or ak, bk, ck and dk (state-space form)".into(),
                );
            }
        };
        if let Some(p) = g.sample_period
            && !(p > 0.0 && p.is_finite())
        {
            return Err(format!(
                "sample_period must be a positive number of seconds, not {p}"
            ));
        }
        Ok(Controller {
            controls,
            regulated,
            measured,
            form,
            ak,
            bk,
            ck,
            dk,
            sample_period: g.sample_period,
        })
    }

    /// Reads a controller file and returns the controller with its step references.
    pub fn load(path: &Path) -> Result<(Self, Vec<f64>), String> {
        let at = |e: String| format!("{}: {e}", path.display());
        let text = crate::files::read_text(path)?;
        let f: ControllerFile = toml::from_str(&text).map_err(|e| at(one_line(&e.to_string())))?;
        let c = Self::new(&f).map_err(at)?;
        let mut r = vec![0.0; c.regulated.len()];
        for (name, value) in f.reference {
            r[c.regulated_index(&name).map_err(at)?] = value;
        }
        Ok((c, r))
    }

    /// The index of regulated output `name`.
    pub fn regulated_index(&self, name: &str) -> Result<usize, String> {
        self.regulated.iter().position(|z| z == name).ok_or_else(|| {
            format!(
                "reference '{name}' is not a regulated output ({})",
                self.regulated.join(", ")
            )
        })
    }

    /// Order of the controller (number of its states).
    pub fn order(&self) -> usize {
        self.ak.nrows()
    }

    /// The control `u = C_K xK + D_K v`.
    pub fn output(&self, x: &DVector<f64>, v: &DVector<f64>, u: &mut DVector<f64>) {
        u.gemv(1.0, &self.ck, x, 0.0);
        u.gemv(1.0, &self.dk, v, 1.0);
    }

    /// The state derivative `dx = A_K xK + B_K v` (of the continuous-time controller).
    pub fn derivative(&self, x: &DVector<f64>, v: &DVector<f64>, dx: &mut DVector<f64>) {
        dx.gemv(1.0, &self.ak, x, 0.0);
        dx.gemv(1.0, &self.bk, v, 1.0);
    }

    /// One forward-Euler step of the controller state over `h`; `dx` is work space of the
    /// controller's order.
    pub fn advance(&self, x: &mut DVector<f64>, v: &DVector<f64>, h: f64, dx: &mut DVector<f64>) {
        self.derivative(x, v, dx);
        x.axpy(h, dx, 1.0);
    }
}

/// TOML errors span lines (with a caret drawing); keep the message on one line.
pub fn one_line(message: &str) -> String {
    let mut parts = message
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('|') && !l.chars().all(|c| c == '^' || c == ' '));
    let head = parts.next().unwrap_or_default().to_owned();
    let rest: Vec<&str> = parts
        .filter(|l| !l.chars().next().is_some_and(|c| c.is_ascii_digit()))
        .collect();
    if rest.is_empty() {
        head
    } else {
        format!("{head} {}", rest.join(" "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    fn integral_file() -> ControllerFile {
        ControllerFile {
            controls: names(&["u"]),
            regulated: names(&["z"]),
            measured: names(&["y1", "y2"]),
            ki: Some(vec![vec![2.0]]),
            kx: Some(vec![vec![-1.0, 0.5]]),
            ..ControllerFile::default()
        }
    }

    #[test]
    fn the_integral_form_is_u_ki_xi_plus_kx_y() {
        let c = Controller::new(&integral_file()).unwrap();
        assert_eq!((c.form, c.order()), (Form::Integral, 1));
        // v = [r - z; y1; y2]; xi = 1.5.
        let v = DVector::from_vec(vec![0.25, 2.0, 4.0]);
        let mut x = DVector::from_element(1, 1.5);
        let mut u = DVector::zeros(1);
        c.output(&x, &v, &mut u);
        assert_eq!(u[0], 2.0 * 1.5 - 2.0 + 2.0);
        c.advance(&mut x, &v, 0.1, &mut DVector::zeros(1));
        assert_eq!(x[0], 1.5 + 0.1 * 0.25, "xi integrates the tracking error only");
    }

    #[test]
    fn kx_alone_is_static_output_feedback() {
        let f = ControllerFile {
            controls: names(&["u1", "u2"]),
            measured: names(&["y"]),
            kx: Some(vec![vec![2.0], vec![-3.0]]),
            ..ControllerFile::default()
        };
        let c = Controller::new(&f).unwrap();
        assert_eq!((c.form, c.order()), (Form::Static, 0));
        let mut u = DVector::zeros(2);
        c.output(&DVector::zeros(0), &DVector::from_element(1, 0.5), &mut u);
        assert_eq!(u.as_slice(), [1.0, -1.5]);
    }

    #[test]
    fn load_reads_references() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.toml");
        std::fs::write(&path, "controls = [\"u\"]\nregulated = [\"z\"]\nmeasured = [\"y\"]\nki = [[2.0]]\nkx = [[-1.0]]\nreference = { z = 3.0 }\n").unwrap();
        let (c, r) = Controller::load(&path).unwrap();
        assert_eq!((c.ck[(0, 0)], r), (2.0, vec![3.0]));
    }

    #[test]
    fn state_space_form_and_shape_errors() {
        let ss = ControllerFile {
            controls: names(&["u"]),
            regulated: names(&["z"]),
            measured: names(&["y"]),
            ak: Some(vec![vec![-1.0, 0.0], vec![0.0, -2.0]]),
            bk: Some(vec![vec![1.0, 0.0], vec![0.0, 1.0]]),
            ck: Some(vec![vec![1.0, 1.0]]),
            dk: Some(vec![vec![0.0, 0.5]]),
            ..ControllerFile::default()
        };
        let c = Controller::new(&ss).unwrap();
        assert_eq!((c.form, c.order()), (Form::StateSpace, 2));
        let bad = ControllerFile {
            kx: Some(vec![vec![1.0]]),
            ..integral_file()
        };
        assert!(Controller::new(&bad).unwrap_err().contains("kx must be 1 x 2"));
        let mixed = ControllerFile {
            ak: Some(vec![vec![0.0]]),
            ..integral_file()
        };
        assert!(Controller::new(&mixed).unwrap_err().contains("give ki and kx"));
        let c = Controller::new(&integral_file()).unwrap();
        assert!(
            c.regulated_index("nope")
                .unwrap_err()
                .contains("'nope' is not a regulated output")
        );
    }

    #[test]
    fn toml_errors_keep_line_and_column() {
        let e = toml::from_str::<ControllerFile>("controls = [\"u\"]\nki = oops\n").unwrap_err();
        let line = one_line(&e.to_string());
        assert!(line.contains("line 2"), "{line}");
        assert!(!line.contains('\n'));
    }
}
