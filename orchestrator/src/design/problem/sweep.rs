//! Sweeps over constraint bounds (the problem file's `[sweep]`): one design per cell, a
//! combination of bounds, from several starts, to map a trade-off curve and the spread
//! of its local minima.
//!
//! A cell is the base problem with the bound of the `x` constraint (and of the `series`
//! constraint, if any) replaced. Start 0 is the problem's own start; start `k > 0` scales
//! every free design variable by a factor drawn uniformly from `[1 - spread, 1 + spread]`
//! (seeded by `seed + k`, so every cell gets the same starts and a run repeats exactly),
//! clamped to the variable's bounds.

use super::lti_constraint::LtiConstraint;
use super::space::DesignSpace;
use serde::Deserialize;

/// `[sweep]` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// The bound swept along the horizontal axis.
    pub x: AxisSpec,
    /// A second bound: one curve per value.
    pub series: Option<AxisSpec>,
    /// Designs per cell (default 1).
    pub starts: Option<usize>,
    /// Relative perturbation of the starts after the first (default 0.25).
    pub spread: Option<f64>,
    /// Seed of the perturbations (default 0).
    pub seed: Option<u64>,
    /// Objective values to compare against.
    pub reference: Option<ReferenceSpec>,
}

/// One swept bound: a frequency-domain or stability constraint by name, and its values.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    pub constraint: String,
    pub values: Vec<f64>,
}

/// Published objective values per cell: `values[series][x]` (one row without a series);
/// `nan` where there is none.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    pub label: String,
    pub values: Vec<Vec<f64>>,
}

/// A swept bound, its constraint resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Index into `Problem::lti`.
    pub constraint: usize,
    pub name: String,
    pub values: Vec<f64>,
}

/// A validated sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    pub x: Axis,
    pub series: Option<Axis>,
    pub starts: usize,
    pub spread: f64,
    pub seed: u64,
    pub reference: Option<(String, Vec<Vec<f64>>)>,
}

/// One combination of bounds.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Cell {
    /// Index of the `x` value.
    pub i: usize,
    /// Index of the `series` value (0 without a series).
    pub j: usize,
    pub x: f64,
    pub series: Option<f64>,
}

fn axis(spec: &AxisSpec, lti: &[LtiConstraint], key: &str) -> Result<Axis, String> {
    let constraint = lti
        .iter()
        .position(|k| k.name == spec.constraint)
        .ok_or_else(|| {
            format!(
                "{key}.constraint: no [[abscissa]], [[hinf]], [[h2]] or [[variance]] named '{}'",
                spec.constraint
            )
        })?;
    if spec.values.is_empty() {
        return Err(format!("{key}.values: give at least one bound"));
    }
    if let Some(v) = spec.values.iter().find(|v| !v.is_finite()) {
        return Err(format!("{key}.values: every bound must be finite, not {v}"));
    }
    let abscissa = lti[constraint].kind == super::lti_constraint::LtiKind::Abscissa;
    if !abscissa && let Some(v) = spec.values.iter().find(|&&v| v <= 0.0) {
        return Err(format!("{key}.values: a norm bound must be positive, not {v}"));
    }
    Ok(Axis {
        constraint,
        name: spec.constraint.clone(),
        values: spec.values.clone(),
    })
}

impl Sweep {
    /// Resolves `spec` against the problem's constraints.
    pub(super) fn new(spec: &SweepSpec, lti: &[LtiConstraint]) -> Result<Self, String> {
        let x = axis(&spec.x, lti, "sweep.x")?;
        let series = spec
            .series
            .as_ref()
            .map(|s| axis(s, lti, "sweep.series"))
            .transpose()?;
        if series.as_ref().is_some_and(|s| s.constraint == x.constraint) {
            return Err("sweep.series: the same constraint as sweep.x".into());
        }
        let starts = spec.starts.unwrap_or(1);
        if starts == 0 {
            return Err("sweep.starts must be at least 1".into());
        }
        let spread = spec.spread.unwrap_or(0.25);
        if !(0.0..1.0).contains(&spread) {
            return Err(format!("sweep.spread must be in [0, 1), not {spread}"));
        }
        let rows = series.as_ref().map_or(1, |s| s.values.len());
        let reference = match &spec.reference {
            None => None,
            Some(r) => {
                if r.values.len() != rows || r.values.iter().any(|v| v.len() != x.values.len()) {
                    return Err(format!(
                        "sweep.reference.values: want {rows} row(s) of {} values (one row per series value, one \
                         value per x value)",
                        x.values.len()
                    ));
                }
                Some((r.label.clone(), r.values.clone()))
            }
        };
        Ok(Sweep {
            x,
            series,
            starts,
            spread,
            seed: spec.seed.unwrap_or(0),
            reference,
        })
    }

    /// Every cell, series by series, `x` ascending within each as written.
    pub fn cells(&self) -> Vec<Cell> {
        let series: Vec<Option<f64>> = match &self.series {
            None => vec![None],
            Some(s) => s.values.iter().copied().map(Some).collect(),
        };
        series
            .iter()
            .enumerate()
            .flat_map(|(j, &s)| {
                self.x
                    .values
                    .iter()
                    .enumerate()
                    .map(move |(i, &x)| Cell { i, j, x, series: s })
            })
            .collect()
    }

    /// Sets the bounds of `cell` on the problem's frequency-domain constraints `lti`.
    pub fn apply(&self, lti: &mut [LtiConstraint], cell: &Cell) {
        lti[self.x.constraint].bound = cell.x;
        if let (Some(s), Some(v)) = (&self.series, cell.series) {
            lti[s.constraint].bound = v;
        }
    }

    /// The `k`-th start from the problem's start `kappa0`.
    pub fn start(&self, space: &DesignSpace, kappa0: &[f64], k: usize) -> Vec<f64> {
        if k == 0 {
            return kappa0.to_vec();
        }
        let mut rng = fastrand::Rng::with_seed(self.seed.wrapping_add(k as u64));
        space
            .vars
            .iter()
            .zip(kappa0)
            .map(|(v, &x)| {
                let factor = 1.0 + self.spread * (2.0 * rng.f64() - 1.0);
                (x * factor).clamp(v.lower, v.upper)
            })
            .collect()
    }

    /// The reference value of `cell`, if the sweep has one there.
    pub fn reference_at(&self, cell: &Cell) -> Option<f64> {
        let (_, values) = self.reference.as_ref()?;
        values[cell.j].get(cell.i).copied().filter(|v| v.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis(constraint: usize, values: &[f64]) -> Axis {
        Axis {
            constraint,
            name: format!("c{constraint}"),
            values: values.to_vec(),
        }
    }

    #[test]
    fn cells_run_series_by_series_and_references_skip_nan() {
        let s = Sweep {
            x: axis(0, &[1.0, 2.0, 3.0]),
            series: Some(axis(1, &[50.0, 60.0])),
            starts: 1,
            spread: 0.0,
            seed: 0,
            reference: Some(("r".into(), vec![vec![10.0, f64::NAN, 30.0], vec![1.0, 2.0, 3.0]])),
        };
        let cells = s.cells();
        let order: Vec<(f64, Option<f64>)> = cells.iter().map(|c| (c.x, c.series)).collect();
        assert_eq!(
            order,
            [1.0, 2.0, 3.0, 1.0, 2.0, 3.0]
                .iter()
                .zip([50.0, 50.0, 50.0, 60.0, 60.0, 60.0])
                .map(|(&x, s)| (x, Some(s)))
                .collect::<Vec<_>>()
        );
        let refs: Vec<Option<f64>> = cells.iter().map(|c| s.reference_at(c)).collect();
        assert_eq!(
            refs,
            [Some(10.0), None, Some(30.0), Some(1.0), Some(2.0), Some(3.0)]
        );
    }
}
