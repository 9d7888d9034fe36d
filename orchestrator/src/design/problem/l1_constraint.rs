//! Weighted L1 budgets on the design (or worst-case) variables,
//! `sum_k w_k |a_k . kappa| <= upper` (`[[l1_constraint]]`), e.g. `int |delta(x)| dx <=
//! Lambda` of a fault spline on a quadrature grid. Like the linear constraints they are
//! exact: the tangent program holds them through one auxiliary variable per row (see
//! [`super::feasible_set`]), so every iterate satisfies them and a search reaches their
//! boundary exactly, where a smooth FMU output would stop short of its kink.

use super::linear_constraint::Coefficients;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// `[[l1_constraint]]` as written: the rows inline (`terms`, `weights`) or in a CSV table.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct L1ConstraintSpec {
    /// Shown in reports and errors.
    pub name: Option<String>,
    /// Coefficient of each variable: a number, or an array with one number per row.
    pub terms: Option<BTreeMap<String, Coefficients>>,
    /// With `terms`: the weight of each row (default 1).
    pub weights: Option<Vec<f64>>,
    /// Instead of `terms`: a CSV file, relative to the problem file, with a `weight`
    /// column and one column of row coefficients per variable.
    pub table: Option<String>,
    /// The budget.
    pub upper: f64,
}

/// A budget read from its spec, with its variables by name (before they are placed in
/// the design vector).
#[derive(Clone, Debug)]
pub struct L1Rows {
    name: String,
    columns: Columns,
    weights: Vec<f64>,
    upper: f64,
}

/// One resolved budget over the design vector.
#[derive(Clone, Debug, PartialEq)]
pub struct L1Constraint {
    pub name: String,
    /// `a_k`, one row per term.
    pub rows: Vec<Vec<f64>>,
    /// `w_k >= 0`.
    pub weights: Vec<f64>,
    pub upper: f64,
}

impl L1Constraint {
    /// `sum_k w_k |a_k . kappa|`.
    pub fn value(&self, kappa: &[f64]) -> f64 {
        self.rows
            .iter()
            .zip(&self.weights)
            .map(|(a, w)| w * a.iter().zip(kappa).map(|(a, k)| a * k).sum::<f64>().abs())
            .sum()
    }

    /// How far the value at `kappa` is above the budget (0 within it).
    pub fn violation(&self, kappa: &[f64]) -> f64 {
        (self.value(kappa) - self.upper).max(0.0)
    }
}

/// The coefficients of each row by variable name, one column per variable.
type Columns = Vec<(String, Vec<f64>)>;

/// The coefficient columns and weights of a CSV table with a `weight` column.
fn read_table(path: &Path) -> Result<(Columns, Vec<f64>), String> {
    let file = path.display();
    let mut reader = csv::Reader::from_path(path).map_err(|e| format!("{file}: {e}"))?;
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| format!("{file}: {e}"))?
        .iter()
        .map(|h| h.trim().to_owned())
        .collect();
    let weight = header
        .iter()
        .position(|h| h == "weight")
        .ok_or_else(|| format!("{file}: no 'weight' column"))?;
    let mut columns: Vec<(String, Vec<f64>)> = header
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != weight)
        .map(|(_, h)| (h.clone(), Vec::new()))
        .collect();
    let mut weights = Vec::new();
    for (line, record) in reader.records().enumerate() {
        let record = record.map_err(|e| format!("{file}: {e}"))?;
        let mut others = columns.iter_mut();
        for (i, cell) in record.iter().enumerate() {
            let v: f64 = cell.trim().parse().map_err(|_| {
                format!(
                    "{file}, row {}: '{cell}' in column '{}' is not a number",
                    line + 2,
                    header[i]
                )
            })?;
            if i == weight {
                weights.push(v);
            } else {
                others.next().expect("one column per header").1.push(v);
            }
        }
    }
    Ok((columns, weights))
}

impl L1ConstraintSpec {
    /// The rows of the `i`-th spec (0-based), a table read relative to `base`.
    pub(super) fn load(&self, i: usize, base: &Path) -> Result<L1Rows, String> {
        let name = self
            .name
            .clone()
            .unwrap_or_else(|| format!("l1_constraint {}", i + 1));
        let err = |e: String| format!("[[l1_constraint]] '{name}': {e}");
        let (columns, weights) = match (&self.terms, &self.table) {
            (Some(terms), None) => {
                let count = terms
                    .values()
                    .find_map(|c| match c {
                        Coefficients::Rows(v) => Some(v.len()),
                        Coefficients::One(_) => None,
                    })
                    .unwrap_or(1);
                let mut columns = Vec::new();
                for (var, c) in terms {
                    let column = match c {
                        Coefficients::One(v) => vec![*v; count],
                        Coefficients::Rows(v) if v.len() == count => v.clone(),
                        Coefficients::Rows(v) => {
                            return Err(err(format!(
                                "the coefficient arrays differ in length ({var} has {})",
                                v.len()
                            )));
                        }
                    };
                    columns.push((var.clone(), column));
                }
                (columns, self.weights.clone().unwrap_or_else(|| vec![1.0; count]))
            }
            (None, Some(table)) if self.weights.is_none() => read_table(&base.join(table)).map_err(err)?,
            (None, Some(_)) => return Err(err("give the weights in the table's 'weight' column".into())),
            _ => return Err(err("give either terms or table".into())),
        };
        let rows = weights.len();
        if rows == 0 || columns.is_empty() {
            return Err(err("no rows".into()));
        }
        if let Some((var, c)) = columns.iter().find(|(_, c)| c.len() != rows) {
            return Err(err(format!(
                "{} weights but {} coefficients of {var}",
                rows,
                c.len()
            )));
        }
        if weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) {
            return Err(err("every weight must be a finite number of at least 0".into()));
        }
        if columns.iter().flat_map(|(_, c)| c).any(|v| !v.is_finite()) {
            return Err(err("a coefficient is not finite".into()));
        }
        if !(self.upper.is_finite() && self.upper >= 0.0) {
            return Err(err(format!(
                "the budget {} must be a finite number of at least 0",
                self.upper
            )));
        }
        Ok(L1Rows {
            name,
            columns,
            weights,
            upper: self.upper,
        })
    }
}

impl L1Rows {
    /// Whether every variable is one of `names`.
    pub fn only_in(&self, names: &[&str]) -> bool {
        self.columns.iter().all(|(k, _)| names.contains(&k.as_str()))
    }

    /// The budget over the design vector `names`.
    pub(super) fn resolve(&self, names: &[&str]) -> Result<L1Constraint, String> {
        let mut rows = vec![vec![0.0; names.len()]; self.weights.len()];
        for (var, column) in &self.columns {
            let j = names.iter().position(|n| n == var).ok_or_else(|| {
                format!(
                    "[[l1_constraint]] '{}': '{var}' is not a design variable (plant.design)",
                    self.name
                )
            })?;
            for (row, v) in rows.iter_mut().zip(column) {
                row[j] = *v;
            }
        }
        Ok(L1Constraint {
            name: self.name.clone(),
            rows,
            weights: self.weights.clone(),
            upper: self.upper,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn specs(text: &str) -> Vec<L1ConstraintSpec> {
        #[derive(Deserialize)]
        struct File {
            l1_constraint: Vec<L1ConstraintSpec>,
        }
        toml::from_str::<File>(text).unwrap().l1_constraint
    }

    #[test]
    fn inline_rows_give_the_weighted_sum_of_absolute_values() {
        let s = specs(
            "[[l1_constraint]]\nterms = { a = [1.0, 1.0], b = [0.0, -2.0] }\nweights = [0.5, 1.0]\nupper = 1.0\n",
        );
        let rows = s[0].load(0, Path::new(".")).unwrap();
        let c = rows.resolve(&["b", "a"]).unwrap();
        assert_eq!(c.rows, vec![vec![0.0, 1.0], vec![-2.0, 1.0]]);
        // 0.5 |3| + |3 - 2 (-1)| = 1.5 + 5.
        assert_eq!(c.value(&[-1.0, 3.0]), 6.5);
        assert_eq!(c.violation(&[-1.0, 3.0]), 5.5);
        assert_eq!(c.violation(&[0.0, 0.0]), 0.0);
    }

    #[test]
    fn a_table_is_read_with_its_weight_column() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("rows.csv"), "x,weight,y\n1,0.5,0\n0,2,1\n").unwrap();
        let s = specs("[[l1_constraint]]\nname = \"budget\"\ntable = \"rows.csv\"\nupper = 1.0\n");
        let c = s[0].load(0, dir.path()).unwrap().resolve(&["x", "y"]).unwrap();
        assert_eq!(c.weights, vec![0.5, 2.0]);
        assert_eq!(c.value(&[2.0, -1.0]), 0.5 * 2.0 + 2.0);
        std::fs::write(dir.path().join("rows.csv"), "x,y\n1,0\n").unwrap();
        let e = s[0].load(0, dir.path()).unwrap_err();
        assert!(e.contains("'budget'") && e.contains("no 'weight' column"), "{e}");
        std::fs::write(dir.path().join("rows.csv"), "x,weight\n1,one\n").unwrap();
        let e = s[0].load(0, dir.path()).unwrap_err();
        assert!(
            e.contains("row 2: 'one' in column 'weight' is not a number"),
            "{e}"
        );
    }

    #[test]
    fn bad_budgets_are_refused_by_name() {
        let cases = [
            ("terms = { a = 1.0 }\nupper = -1.0", "at least 0"),
            ("terms = { a = [1.0] }\nweights = [-1.0]\nupper = 1.0", "weight"),
            (
                "terms = { a = [1.0, 2.0] }\nweights = [1.0]\nupper = 1.0",
                "1 weights but 2",
            ),
            ("upper = 1.0", "either terms or table"),
        ];
        for (body, message) in cases {
            let s = specs(&format!("[[l1_constraint]]\n{body}\n"));
            let e = s[0].load(0, Path::new(".")).unwrap_err();
            assert!(e.contains(message) && e.contains("'l1_constraint 1'"), "{e}");
        }
        let s = specs("[[l1_constraint]]\nterms = { c = 1.0 }\nupper = 1.0\n");
        let e = s[0].load(0, Path::new(".")).unwrap().resolve(&["a"]).unwrap_err();
        assert!(e.contains("'c' is not a design variable"), "{e}");
    }
}
