//! Linear models of the FMU per plant variant and per value of the designed FMU
//! parameters, made on first use through Model Exchange and shared by every simulation,
//! constraint and objective that needs them.
//!
//! Without designed parameters there is one model per variant for the whole run; with
//! them, each design the loop visits gets its own (the cache is emptied when it grows
//! past [`CAPACITY`]; a linearization is deterministic, so this changes no result).

use super::error::EvalError;
use super::runner::Runner;
use crate::fmu::Fmu;
use crate::lti::LtiModel;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Models kept before the cache is emptied.
const CAPACITY: usize = 512;

type Key = (String, Vec<u64>);

/// The cache.
pub struct Models<'a> {
    fmu: &'a Fmu,
    cache: Mutex<HashMap<Key, Arc<LtiModel>>>,
    /// Where the linearizations run.
    runner: Arc<dyn Runner + 'a>,
}

impl<'a> Models<'a> {
    /// Linearizations of `fmu`, run by `runner`.
    pub fn new(fmu: &'a Fmu, runner: Arc<dyn Runner + 'a>) -> Self {
        Models {
            fmu,
            cache: Mutex::new(HashMap::new()),
            runner,
        }
    }

    /// The linear model of `variant` with `parameters` at its initial operating point.
    pub fn get(&self, variant: &str, parameters: &[(&str, f64)]) -> Result<Arc<LtiModel>, EvalError> {
        let key = (
            variant.to_owned(),
            parameters.iter().map(|(_, v)| v.to_bits()).collect(),
        );
        if let Some(m) = self.cache.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
            return Ok(m.clone());
        }
        let owned: Vec<(String, f64)> = parameters.iter().map(|(n, v)| ((*n).to_owned(), *v)).collect();
        let lin = self.runner.linearize(variant, &owned)?;
        let model = Arc::new(
            LtiModel::new(
                lin,
                self.fmu.description(),
                &self.fmu.path().display().to_string(),
            )
            .map_err(EvalError::Setup)?,
        );
        let mut cache = self.cache.lock().unwrap_or_else(|e| e.into_inner());
        if cache.len() >= CAPACITY {
            cache.clear();
        }
        Ok(cache.entry(key).or_insert(model).clone())
    }
}
