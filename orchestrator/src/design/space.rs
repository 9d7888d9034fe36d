//! Design variables: the free gains of the controller, with bounds.

use crate::controller::IntegralController;

/// Which gain matrix an entry belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Gain {
    Ki,
    Kx,
}

/// One design variable: a gain entry (0-based inside, 1-based in its name).
#[derive(Clone, Debug, PartialEq)]
pub struct DesignVar {
    pub name: String,
    pub gain: Gain,
    pub row: usize,
    pub col: usize,
    pub lower: f64,
    pub upper: f64,
}

/// The free entries of `Ki` and `Kx`, in a fixed order (Ki row-major, then Kx).
#[derive(Clone, Debug, PartialEq)]
pub struct DesignSpace {
    pub vars: Vec<DesignVar>,
}

impl DesignSpace {
    /// Every entry of both gain matrices, unbounded.
    pub fn all_gains(c: &IntegralController) -> Self {
        let mut vars = Vec::new();
        for (gain, m, prefix) in [(Gain::Ki, &c.ki, "ki"), (Gain::Kx, &c.kx, "kx")] {
            for row in 0..m.nrows() {
                for col in 0..m.ncols() {
                    vars.push(DesignVar {
                        name: format!("{prefix}[{},{}]", row + 1, col + 1),
                        gain,
                        row,
                        col,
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

    /// Removes a variable: its gain keeps the start value.
    pub fn fix(&mut self, name: &str) -> Result<(), String> {
        let i = self.find(name)?;
        self.vars.remove(i);
        Ok(())
    }

    /// Sets the bounds of a variable.
    pub fn bound(&mut self, name: &str, lower: f64, upper: f64) -> Result<(), String> {
        if lower.is_nan() || upper.is_nan() || lower > upper {
            return Err(format!("lower bound {lower} is above upper bound {upper}"));
        }
        let i = self.find(name)?;
        self.vars[i].lower = lower;
        self.vars[i].upper = upper;
        Ok(())
    }

    /// Checks that the start gains lie inside their bounds.
    pub fn check_start(&self, c: &IntegralController) -> Result<(), String> {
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

    /// The design vector of a controller.
    pub fn get(&self, c: &IntegralController) -> Vec<f64> {
        self.vars
            .iter()
            .map(|v| match v.gain {
                Gain::Ki => c.ki[(v.row, v.col)],
                Gain::Kx => c.kx[(v.row, v.col)],
            })
            .collect()
    }

    /// Writes a design vector into a controller.
    pub fn set(&self, c: &mut IntegralController, kappa: &[f64]) {
        for (v, &x) in self.vars.iter().zip(kappa) {
            match v.gain {
                Gain::Ki => c.ki[(v.row, v.col)] = x,
                Gain::Kx => c.kx[(v.row, v.col)] = x,
            }
        }
    }
}
