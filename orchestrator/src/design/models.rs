//! Linear models of the FMU per plant variant and per value of the designed FMU
//! parameters, made on first use through Model Exchange and shared by every simulation,
//! constraint and objective that needs them.
//!
//! Without designed parameters there is one model per variant for the whole run; with
//! them, each design the loop visits gets its own (the cache is emptied when it grows
//! past [`CAPACITY`]; a linearization is deterministic, so this changes no result).

use super::isolation::Workers;
use crate::fmu::Fmu;
use crate::linearize::linearize;
use crate::lti::LtiModel;
use crate::simulate::Setup;
use crate::variables::StartValue;
use std::collections::{BTreeMap, HashMap};
use std::sync::{Arc, Mutex};

/// Models kept before the cache is emptied.
const CAPACITY: usize = 512;

type Key = (String, Vec<u64>);

/// The cache.
pub struct Models<'a> {
    fmu: &'a Fmu,
    variants: &'a BTreeMap<String, Vec<StartValue>>,
    frozen: &'a [String],
    cache: Mutex<HashMap<Key, Arc<LtiModel>>>,
    /// Isolated mode: linearize in these workers.
    workers: Option<Arc<Workers>>,
}

impl<'a> Models<'a> {
    /// Linearizations of `fmu` with `frozen` states left out; through `workers` if given.
    pub fn new(
        fmu: &'a Fmu,
        variants: &'a BTreeMap<String, Vec<StartValue>>,
        frozen: &'a [String],
        workers: Option<Arc<Workers>>,
    ) -> Self {
        Models {
            fmu,
            variants,
            frozen,
            cache: Mutex::new(HashMap::new()),
            workers,
        }
    }

    /// The start values of `variant` with the designed parameters applied over them.
    pub fn start_values(&self, variant: &str, parameters: &[(&str, f64)]) -> Vec<StartValue> {
        let mut v = self.variants[variant].clone();
        v.extend(parameters.iter().map(|(name, value)| StartValue {
            name: (*name).to_owned(),
            value: format!("{value:?}"),
        }));
        v
    }

    /// The linear model of `variant` with `parameters` at its initial operating point.
    pub fn get(&self, variant: &str, parameters: &[(&str, f64)]) -> Result<Arc<LtiModel>, String> {
        let key = (
            variant.to_owned(),
            parameters.iter().map(|(_, v)| v.to_bits()).collect(),
        );
        if let Some(m) = self.cache.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
            return Ok(m.clone());
        }
        let lin = match &self.workers {
            Some(workers) => workers.linearize(variant, parameters)?,
            None => {
                let setup = Setup {
                    start_time: 0.0,
                    stop_time: 1.0,
                    step: 1.0,
                    start_values: self.start_values(variant, parameters),
                };
                let lin = linearize(self.fmu, &setup)
                    .map_err(|e| format!("linearizing variant '{variant}': {e}"))?;
                lin.freeze(self.frozen)
                    .map_err(|e| format!("plant.frozen_states: {e} of {}", self.fmu.path().display()))?
            }
        };
        let model = Arc::new(LtiModel::new(
            lin,
            self.fmu.description(),
            &self.fmu.path().display().to_string(),
        )?);
        let mut cache = self.cache.lock().unwrap_or_else(|e| e.into_inner());
        if cache.len() >= CAPACITY {
            cache.clear();
        }
        Ok(cache.entry(key).or_insert(model).clone())
    }
}
