//! LinearConstraint inequality constraints on the design variables, `lower <= a . kappa <= upper`
//! (`[[linear_constraint]]`, e.g. a flange depth bound at sample points of a spline). They are exact
//! rows of the tangent program, never simulated: every iterate satisfies them, and a
//! start that does not is first projected onto them (see [`super::feasible_set`]).

use serde::Deserialize;
use std::collections::BTreeMap;

/// `[[linear_constraint]]` as written: one row, or a block of rows when the coefficients are arrays.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearConstraintSpec {
    /// Shown in reports and errors (rows of a block get `[k]`, 1-based).
    pub name: Option<String>,
    /// Coefficient of each variable: a number, or an array with one number per row.
    pub terms: BTreeMap<String, Coefficients>,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
}

/// The coefficient of one variable in a row or a block of rows.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum Coefficients {
    One(f64),
    Rows(Vec<f64>),
}

impl LinearConstraintSpec {
    /// The label of the `i`-th spec (0-based) in errors.
    fn label(&self, i: usize) -> String {
        self.name
            .clone()
            .unwrap_or_else(|| format!("linear_constraint {}", i + 1))
    }

    /// Whether every term names one of `names` (an empty row names none).
    pub fn only_in(&self, names: &[&str]) -> bool {
        self.terms.keys().all(|k| names.contains(&k.as_str()))
    }
}

/// One resolved row over the design vector.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearConstraint {
    pub name: String,
    pub a: Vec<f64>,
    pub lower: f64,
    pub upper: f64,
}

impl LinearConstraint {
    /// `a . kappa`.
    pub fn value(&self, kappa: &[f64]) -> f64 {
        self.a.iter().zip(kappa).map(|(a, k)| a * k).sum()
    }

    /// How far `kappa` is outside the row's bounds (0 inside).
    pub fn violation(&self, kappa: &[f64]) -> f64 {
        let v = self.value(kappa);
        (v - self.upper).max(self.lower - v).max(0.0)
    }
}

/// The rows of `specs` over the design variables `names`, in order.
pub(super) fn resolve(
    specs: &[LinearConstraintSpec],
    names: &[&str],
) -> Result<Vec<LinearConstraint>, String> {
    let mut rows = Vec::new();
    for (i, spec) in specs.iter().enumerate() {
        let label = spec.label(i);
        let err = |e: String| format!("[[linear_constraint]] '{label}': {e}");
        let lower = spec.lower.unwrap_or(f64::NEG_INFINITY);
        let upper = spec.upper.unwrap_or(f64::INFINITY);
        if spec.lower.is_none() && spec.upper.is_none() {
            return Err(err("give lower, upper or both".into()));
        }
        if lower.is_nan()
            || upper.is_nan()
            || lower > upper
            || lower == f64::INFINITY
            || upper == f64::NEG_INFINITY
        {
            return Err(err(format!("the bounds [{lower}, {upper}] are not ordered")));
        }
        if spec.terms.is_empty() {
            return Err(err("terms is empty".into()));
        }
        let mut count: Option<usize> = None;
        for (name, c) in &spec.terms {
            if !names.contains(&name.as_str()) {
                return Err(err(format!("'{name}' is not a design variable (plant.design)")));
            }
            if let Coefficients::Rows(v) = c {
                if count.is_some_and(|n| n != v.len()) || v.is_empty() {
                    return Err(err(format!(
                        "the coefficient arrays differ in length ({name} has {})",
                        v.len()
                    )));
                }
                count = Some(v.len());
            }
        }
        let block = count.is_some();
        for k in 0..count.unwrap_or(1) {
            let mut a = vec![0.0; names.len()];
            for (name, c) in &spec.terms {
                let j = names.iter().position(|n| n == name).expect("checked above");
                a[j] = match c {
                    Coefficients::One(v) => *v,
                    Coefficients::Rows(v) => v[k],
                };
            }
            if a.iter().any(|v| !v.is_finite()) {
                return Err(err("a coefficient is not finite".into()));
            }
            let name = if block {
                format!("{label}[{}]", k + 1)
            } else {
                label.clone()
            };
            rows.push(LinearConstraint {
                name,
                a,
                lower,
                upper,
            });
        }
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(text: &str) -> Vec<LinearConstraintSpec> {
        #[derive(Deserialize)]
        struct File {
            linear_constraint: Vec<LinearConstraintSpec>,
        }
        toml::from_str::<File>(text).unwrap().linear_constraint
    }

    #[test]
    fn a_block_gives_one_row_per_coefficient() {
        let s = spec(
            "[[linear_constraint]]\nname = \"depth\"\nterms = { a = [1.0, 2.0], b = 3.0 }\nupper = 1.0\n",
        );
        let rows = resolve(&s, &["b", "a"]).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[1].name, "depth[2]");
        assert_eq!(rows[1].a, vec![3.0, 2.0]);
        assert_eq!(rows[0].lower, f64::NEG_INFINITY);
        assert_eq!(rows[0].value(&[1.0, 1.0]), 4.0);
        assert_eq!(rows[0].violation(&[1.0, 1.0]), 3.0);
    }

    #[test]
    fn bad_rows_are_refused_by_name() {
        let cases = [
            ("terms = { c = 1.0 }\nupper = 1.0", "'c' is not a design variable"),
            ("terms = { a = 1.0 }", "give lower, upper or both"),
            ("terms = { a = 1.0 }\nlower = 2.0\nupper = 1.0", "not ordered"),
            (
                "terms = { a = [1.0], b = [1.0, 2.0] }\nupper = 1.0",
                "differ in length",
            ),
        ];
        for (body, message) in cases {
            let e = resolve(&spec(&format!("[[linear_constraint]]\n{body}\n")), &["a", "b"]).unwrap_err();
            assert!(e.contains(message) && e.contains("'linear_constraint 1'"), "{e}");
        }
    }
}
