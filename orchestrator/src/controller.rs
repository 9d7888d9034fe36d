//! Static output feedback with integral action (Figure 4 of Simoes, Apkarian and Noll):
//! `u = Ki * xi + Kx * y`, with `xi` the integral of the tracking error `r - z`.
//!
//! Discretization: the controller acts at communication points `t_k` with sample and
//! hold. It reads `y_k`, `z_k` from the FMU, applies `u_k = Ki xi_k + Kx y_k` over
//! `[t_k, t_k+1)`, then integrates the error by forward Euler:
//! `xi_k+1 = xi_k + (t_k+1 - t_k) (r(t_k) - z_k)`, with `xi_0 = 0`.

use nalgebra::{DMatrix, DVector};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// The controller file (TOML), as written by a user.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerFile {
    /// FMU inputs driven by the controller (u).
    pub controls: Vec<String>,
    /// FMU outputs that track the references (z).
    pub regulated: Vec<String>,
    /// FMU outputs fed back through Kx (y).
    pub measured: Vec<String>,
    /// Integral gains, one row per control, one column per regulated output.
    pub ki: Vec<Vec<f64>>,
    /// Proportional gains, one row per control, one column per measurement.
    pub kx: Vec<Vec<f64>>,
    /// Step amplitudes at t = 0 on regulated outputs, by name (default 0).
    #[serde(default)]
    pub reference: BTreeMap<String, f64>,
}

/// A validated controller with its gain matrices.
#[derive(Clone, Debug)]
pub struct IntegralController {
    pub controls: Vec<String>,
    pub regulated: Vec<String>,
    pub measured: Vec<String>,
    pub ki: DMatrix<f64>,
    pub kx: DMatrix<f64>,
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

impl IntegralController {
    /// Checks shapes and names.
    pub fn from_file(f: ControllerFile) -> Result<Self, String> {
        let (nu, nz, ny) = (f.controls.len(), f.regulated.len(), f.measured.len());
        if nu == 0 {
            return Err("controls is empty".into());
        }
        let ki = matrix(&f.ki, nu, nz, "ki")?;
        let kx = matrix(&f.kx, nu, ny, "kx")?;
        Ok(IntegralController {
            controls: f.controls,
            regulated: f.regulated,
            measured: f.measured,
            ki,
            kx,
        })
    }

    /// Reads a controller file and returns the controller with its step references.
    pub fn load(path: &Path) -> Result<(Self, Vec<f64>), String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let file: ControllerFile =
            toml::from_str(&text).map_err(|e| format!("{}: {}", path.display(), one_line(&e.to_string())))?;
        let steps = file.reference.clone();
        let c = Self::from_file(file).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut r = vec![0.0; c.regulated.len()];
        for (name, value) in steps {
            r[c.regulated_index(&name)
                .map_err(|e| format!("{}: {e}", path.display()))?] = value;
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

    /// The control `u = Ki xi + Kx y`.
    pub fn control(&self, xi: &DVector<f64>, y: &DVector<f64>) -> DVector<f64> {
        &self.ki * xi + &self.kx * y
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

    fn file() -> ControllerFile {
        toml::from_str(
            r#"
            controls = ["u"]
            regulated = ["z"]
            measured = ["y1", "y2"]
            ki = [[2.0]]
            kx = [[-1.0, 0.5]]
            reference = { z = 3.0 }
            "#,
        )
        .unwrap()
    }

    #[test]
    fn control_law() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.toml");
        std::fs::write(&path, "controls = [\"u\"]\nregulated = [\"z\"]\nmeasured = [\"y1\", \"y2\"]\nki = [[2.0]]\nkx = [[-1.0, 0.5]]\nreference = { z = 3.0 }\n").unwrap();
        let (c, r) = IntegralController::load(&path).unwrap();
        let u = c.control(&DVector::from_element(1, 1.5), &DVector::from_vec(vec![2.0, 4.0]));
        assert_eq!(u[0], 2.0 * 1.5 - 2.0 + 2.0);
        assert_eq!(r, [3.0]);
    }

    #[test]
    fn shape_and_name_errors() {
        let mut f = file();
        f.kx = vec![vec![1.0]];
        assert!(
            IntegralController::from_file(f)
                .unwrap_err()
                .contains("kx must be 1 x 2")
        );
        let c = IntegralController::from_file(file()).unwrap();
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
