//! Design variables: the free entries of the controller matrices and FMU parameters
//! (structural design), with bounds.
//!
//! Integral form: `ki[i,j]` (an entry of `C_K`) and `kx[i,j]` (of the `y` columns of
//! `D_K`); static form: `kx[i,j]`; state-space form: `ak[i,j]`, `bk[i,j]`, `ck[i,j]`,
//! `dk[i,j]`. Names are 1-based. A parameter keeps its FMU name; its value is applied as a
//! start value before every initialization.

use crate::controller::{Controller, Form};
use nalgebra::DMatrix;

/// Which controller matrix an entry belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Gain {
    Ak,
    Bk,
    Ck,
    Dk,
}

/// What a design variable sets.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// A gain entry (0-based).
    Gain { gain: Gain, row: usize, col: usize },
    /// An FMU parameter, with its start value.
    Parameter { start: f64 },
}

/// One design variable.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignVar {
    pub name: String,
    pub target: Target,
    pub lower: f64,
    pub upper: f64,
}

impl DesignVar {
    /// Row and column of a gain entry in the stacked gain `[[A_K, B_K], [C_K, D_K]]` of a
    /// controller of order `k`; `None` for a parameter.
    pub fn stacked_index(&self, k: usize) -> Option<(usize, usize)> {
        let Target::Gain { gain, row, col } = self.target else {
            return None;
        };
        Some(match gain {
            Gain::Ak => (row, col),
            Gain::Bk => (row, k + col),
            Gain::Ck => (k + row, col),
            Gain::Dk => (k + row, k + col),
        })
    }

    /// Whether the variable is an FMU parameter.
    pub fn is_parameter(&self) -> bool {
        matches!(self.target, Target::Parameter { .. })
    }
}

/// The free entries, in a fixed order (matrix by matrix, row-major).
#[derive(Clone, Debug, PartialEq)]
pub struct DesignSpace {
    pub vars: Vec<DesignVar>,
}

impl DesignSpace {
    /// Every entry of the controller's form, unbounded: `ki`, `kx` for the integral form,
    /// `ak`, `bk`, `ck`, `dk` for the state-space form.
    pub fn all_gains(c: &Controller) -> Self {
        let nz = c.regulated.len();
        // (matrix, name prefix, first column in the matrix, columns, rows)
        let blocks: Vec<(Gain, &str, usize, usize, usize)> = match c.form {
            Form::Integral => vec![
                (Gain::Ck, "ki", 0, c.ck.ncols(), c.ck.nrows()),
                (Gain::Dk, "kx", nz, c.measured.len(), c.dk.nrows()),
            ],
            Form::Static => vec![(Gain::Dk, "kx", nz, c.measured.len(), c.dk.nrows())],
            Form::StateSpace => vec![
                (Gain::Ak, "ak", 0, c.ak.ncols(), c.ak.nrows()),
                (Gain::Bk, "bk", 0, c.bk.ncols(), c.bk.nrows()),
                (Gain::Ck, "ck", 0, c.ck.ncols(), c.ck.nrows()),
                (Gain::Dk, "dk", 0, c.dk.ncols(), c.dk.nrows()),
            ],
        };
        let mut vars = Vec::new();
        for (gain, prefix, col0, ncols, nrows) in blocks {
            for row in 0..nrows {
                for col in 0..ncols {
                    vars.push(DesignVar {
                        name: format!("{prefix}[{},{}]", row + 1, col + 1),
                        target: Target::Gain {
                            gain,
                            row,
                            col: col0 + col,
                        },
                        lower: f64::NEG_INFINITY,
                        upper: f64::INFINITY,
                    });
                }
            }
        }
        DesignSpace { vars }
    }

    fn find(&self, name: &str) -> Result<usize, String> {
        let key: String = name.chars().filter(|c| !c.is_whitespace()).collect();
        self.vars
            .iter()
            .position(|v| v.name == key)
            .ok_or_else(|| format!("no design variable '{name}' (names look like \"ki[1,1]\", 1-based)"))
    }

    /// Adds FMU parameter `name` as a design variable with its start value and bounds.
    pub(super) fn add_parameter(
        &mut self,
        name: &str,
        start: f64,
        lower: f64,
        upper: f64,
    ) -> Result<(), String> {
        if self.vars.iter().any(|v| v.name == name) {
            return Err(format!("'{name}' is a design variable twice"));
        }
        if lower.is_nan() || upper.is_nan() || lower > upper {
            return Err(format!("lower bound {lower} is above upper bound {upper}"));
        }
        if !(start >= lower && start <= upper) {
            return Err(format!(
                "start value {start} of {name} is outside its bounds [{lower}, {upper}]"
            ));
        }
        self.vars.push(DesignVar {
            name: name.to_owned(),
            target: Target::Parameter { start },
            lower,
            upper,
        });
        Ok(())
    }

    /// The FMU parameters of a design vector, as `(name, value)`.
    pub fn parameters<'s>(&'s self, kappa: &'s [f64]) -> impl Iterator<Item = (&'s str, f64)> + 's {
        self.vars
            .iter()
            .zip(kappa)
            .filter(|(v, _)| v.is_parameter())
            .map(|(v, &x)| (v.name.as_str(), x))
    }

    /// Whether any design variable is an FMU parameter.
    pub fn has_parameters(&self) -> bool {
        self.vars.iter().any(DesignVar::is_parameter)
    }

    /// Removes a variable: its gain keeps the start value.
    pub(super) fn fix(&mut self, name: &str) -> Result<(), String> {
        let i = self.find(name)?;
        self.vars.remove(i);
        Ok(())
    }

    /// Sets the bounds of a variable, or of every free entry of a gain matrix named
    /// without an index (`"kx"`).
    pub(super) fn bound(&mut self, name: &str, lower: f64, upper: f64) -> Result<(), String> {
        if lower.is_nan() || upper.is_nan() || lower > upper {
            return Err(format!("lower bound {lower} is above upper bound {upper}"));
        }
        let key: String = name.chars().filter(|c| !c.is_whitespace()).collect();
        let entries = format!("{key}[");
        let matrix: Vec<usize> = (0..self.vars.len())
            .filter(|&i| !self.vars[i].is_parameter() && self.vars[i].name.starts_with(&entries))
            .collect();
        let chosen = if key.contains('[') || matrix.is_empty() {
            vec![self.find(name)?]
        } else {
            matrix
        };
        for i in chosen {
            self.vars[i].lower = lower;
            self.vars[i].upper = upper;
        }
        Ok(())
    }

    /// Checks that the start gains lie inside their bounds.
    pub(super) fn check_start(&self, c: &Controller) -> Result<(), String> {
        for (v, x) in self.vars.iter().zip(self.get(c)) {
            if x < v.lower || x > v.upper {
                return Err(format!(
                    "start value {x} of {} is outside its bounds [{}, {}]",
                    v.name, v.lower, v.upper
                ));
            }
        }
        Ok(())
    }

    /// Names in order.
    pub fn names(&self) -> Vec<&str> {
        self.vars.iter().map(|v| v.name.as_str()).collect()
    }

    /// Number of design variables.
    pub fn len(&self) -> usize {
        self.vars.len()
    }

    /// Whether there is nothing to design.
    pub fn is_empty(&self) -> bool {
        self.vars.is_empty()
    }

    /// The design vector of a controller (parameters at their start values).
    pub fn get(&self, c: &Controller) -> Vec<f64> {
        self.vars
            .iter()
            .map(|v| match v.target {
                Target::Gain { gain, row, col } => matrix(c, gain)[(row, col)],
                Target::Parameter { start } => start,
            })
            .collect()
    }

    /// Writes the gains of a design vector into a controller.
    pub fn set(&self, c: &mut Controller, kappa: &[f64]) {
        for (v, &x) in self.vars.iter().zip(kappa) {
            if let Target::Gain { gain, row, col } = v.target {
                matrix_mut(c, gain)[(row, col)] = x;
            }
        }
    }
}

fn matrix(c: &Controller, g: Gain) -> &DMatrix<f64> {
    match g {
        Gain::Ak => &c.ak,
        Gain::Bk => &c.bk,
        Gain::Ck => &c.ck,
        Gain::Dk => &c.dk,
    }
}

fn matrix_mut(c: &mut Controller, g: Gain) -> &mut DMatrix<f64> {
    match g {
        Gain::Ak => &mut c.ak,
        Gain::Bk => &mut c.bk,
        Gain::Ck => &mut c.ck,
        Gain::Dk => &mut c.dk,
    }
}
