//! `[worst_case]`: the fault parameters searched, the limits held during the search, and
//! the settings of the sequential iterating search (seed 000, section 4.1).

use serde::Deserialize;
use std::collections::BTreeMap;

/// `[worst_case]`.
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct WorstCase {
    /// The fault parameters searched, with `[lower, upper]` bounds.
    pub parameters: BTreeMap<String, [f64; 2]>,
    /// FMU outputs held within `[lower, upper]` during the search.
    #[serde(default)]
    pub limits: BTreeMap<String, [f64; 2]>,
    /// Hit-and-run points of the fault set simulated by each search, besides the known
    /// worst faults, the fault-free point and the box corners (default 30 per parameter).
    pub samples: Option<usize>,
    /// Local maximizations of each search, from the best candidates (default: one per
    /// parameter, and 2 more).
    pub starts: Option<usize>,
    /// Stop when `E_d` is below this (default 1e-3).
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// Design rounds at most (default 8).
    #[serde(default = "default_rounds")]
    pub rounds: usize,
    /// Iterations of each search (default: `options.max_iterations`).
    pub iterations: Option<usize>,
    /// Seed of the hit-and-run points.
    #[serde(default)]
    pub seed: u64,
}

fn default_tolerance() -> f64 {
    1e-3
}
fn default_rounds() -> usize {
    8
}

impl WorstCase {
    /// Hit-and-run points per search over `d` fault parameters.
    pub fn samples_for(&self, d: usize) -> usize {
        self.samples.unwrap_or(30 * d)
    }

    /// Local maximizations per search over `d` fault parameters.
    pub fn starts_for(&self, d: usize) -> usize {
        self.starts.unwrap_or(d + 2)
    }

    /// Checks the section against the rest of the problem file.
    pub(super) fn check(
        &self,
        designed: &[String],
        has_controller: bool,
        output_objective: bool,
    ) -> Result<(), String> {
        if !output_objective {
            return Err("worst_case needs an [objective] with output (a weighted sum of FMU outputs)".into());
        }
        if has_controller {
            return Err("worst_case designs FMU parameters only: leave [controller] out".into());
        }
        if self.parameters.is_empty() {
            return Err("worst_case.parameters is empty".into());
        }
        for (name, [lo, hi]) in self.parameters.iter().chain(&self.limits) {
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return Err(format!(
                    "worst_case: the bounds [{lo}, {hi}] of {name} are not ordered"
                ));
            }
        }
        if let Some(name) = self.parameters.keys().find(|n| designed.contains(n)) {
            return Err(format!(
                "worst_case.parameters: {name} is a design variable in plant.design"
            ));
        }
        if self.starts == Some(0) {
            return Err("worst_case: starts must be at least 1".into());
        }
        if self.rounds == 0 || self.tolerance.is_nan() || self.tolerance < 0.0 {
            return Err("worst_case: rounds must be positive, tolerance not negative".into());
        }
        Ok(())
    }
}
