//! What the simulation loop steps (an FMU instance, a Model Exchange integrator, a linear
//! model) and reading and writing its variables as numbers whatever their type.
//!
//! As numbers, Integers and Enumerations are their integer value and Booleans 0 or 1.
//! Strings are not numbers: only [`read_texts`] reads them.

use crate::fmu::{FmuError, Instance, ModelDescription, VarType};
use crate::variables::{lookup, whole};

/// What the simulation loop steps: an FMU instance, or a linear model of one
/// ([`crate::lti::LtiPlant`]) addressed by the same value references.
pub trait Stepper {
    /// Name for messages.
    fn label(&self) -> &str;
    /// The time of the next step.
    fn set_communication_point(&mut self, t: f64);
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmuError>;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmuError>;
    /// Integers and Enumerations.
    fn get_integer(&mut self, vrs: &[u32], values: &mut [i64]) -> Result<(), FmuError> {
        let _ = (vrs, values);
        Err(self.only_real())
    }
    fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), FmuError> {
        let _ = (vrs, values);
        Err(self.only_real())
    }
    fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>, FmuError> {
        let _ = vrs;
        Err(self.only_real())
    }
    fn set_integer(&mut self, vrs: &[u32], values: &[i64]) -> Result<(), FmuError> {
        let _ = (vrs, values);
        Err(self.only_real())
    }
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmuError> {
        let _ = (vrs, values);
        Err(self.only_real())
    }
    fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), FmuError> {
        let _ = (vrs, values);
        Err(self.only_real())
    }
    /// The error of a stepper that has Real variables only (a linear model).
    fn only_real(&self) -> FmuError {
        FmuError::Variable {
            fmu: self.label().to_owned(),
            reason: "a linear model has Real variables only".into(),
        }
    }
    fn do_step(&mut self, h: f64) -> Result<(), FmuError>;
    /// The time at which the model asked to end the simulation, if it did (the
    /// `terminateSimulation` of a Model Exchange event).
    fn ended_at(&self) -> Option<f64> {
        None
    }
    /// From now on, read `numbers` and `texts` just before and just after every event
    /// (steppers without events ignore this).
    fn watch_events(&mut self, numbers: &Numeric, texts: &[u32]) {
        let _ = (numbers, texts);
    }
    /// The rows read at events since the last call, in time order.
    fn take_event_rows(&mut self) -> Vec<EventRow> {
        Vec::new()
    }
    /// A stepper that closes the loop itself (the continuous time base of Model
    /// Exchange): the controls it applies now. The caller then leaves the inputs and the
    /// controller to it and only records.
    fn loop_controls(&self) -> Option<Vec<f64>> {
        None
    }
    /// Ends a finished simulation (`fmi2Terminate`, where the FMU may write files or
    /// release resources).
    fn terminate(&mut self) -> Result<(), FmuError> {
        Ok(())
    }
}

impl Stepper for Instance {
    fn label(&self) -> &str {
        Instance::label(self)
    }
    fn set_communication_point(&mut self, t: f64) {
        Instance::set_communication_point(self, t)
    }
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmuError> {
        Instance::get_real(self, vrs, values)
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmuError> {
        Instance::set_real(self, vrs, values)
    }
    fn get_integer(&mut self, vrs: &[u32], values: &mut [i64]) -> Result<(), FmuError> {
        Instance::get_integer(self, vrs, values)
    }
    fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), FmuError> {
        Instance::get_boolean(self, vrs, values)
    }
    fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>, FmuError> {
        Instance::get_string(self, vrs)
    }
    fn set_integer(&mut self, vrs: &[u32], values: &[i64]) -> Result<(), FmuError> {
        Instance::set_integer(self, vrs, values)
    }
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmuError> {
        Instance::set_boolean(self, vrs, values)
    }
    fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), FmuError> {
        Instance::set_string(self, vrs, values)
    }
    fn do_step(&mut self, h: f64) -> Result<(), FmuError> {
        Instance::do_step(self, h)
    }
    fn terminate(&mut self) -> Result<(), FmuError> {
        Instance::terminate(self)
    }
}

/// The recorded variables at an event's time, just before or just after it.
#[derive(Clone, Debug, PartialEq)]
pub struct EventRow {
    pub time: f64,
    pub values: Vec<f64>,
    pub texts: Vec<String>,
}

/// Value references of variables of any type but String, grouped by type, with their
/// positions in the caller's list.
#[derive(Clone, Debug, Default)]
pub struct Numeric {
    real: (Vec<usize>, Vec<u32>),
    integer: (Vec<usize>, Vec<u32>),
    boolean: (Vec<usize>, Vec<u32>),
    /// All variables are Real, in order: one `fmi2GetReal` fills the whole list.
    all_real: bool,
    names: Vec<String>,
}

impl Numeric {
    /// The variables `names`; `role` says in an error what they are for ("an output",
    /// "a measured signal").
    pub fn new(md: &ModelDescription, fmu: &str, names: &[String], role: &str) -> Result<Self, FmuError> {
        let mut n = Numeric {
            names: names.to_vec(),
            ..Numeric::default()
        };
        for (i, name) in names.iter().enumerate() {
            let v = lookup(md, fmu, name)?;
            let group = match v.var_type {
                VarType::Real => &mut n.real,
                VarType::Integer | VarType::Enumeration => &mut n.integer,
                VarType::Boolean => &mut n.boolean,
                VarType::String => {
                    return Err(FmuError::Variable {
                        fmu: fmu.to_owned(),
                        reason: format!("'{name}' is a String; {role} must be a number"),
                    });
                }
            };
            group.0.push(i);
            group.1.push(v.value_reference);
        }
        n.all_real = n.real.0.len() == names.len();
        Ok(n)
    }

    /// How many variables there are.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Reads every variable into `out` (as long as the list); a Real that is NaN or
    /// infinite is an error at `time`.
    pub fn read<P: Stepper + ?Sized>(&self, p: &mut P, out: &mut [f64], time: f64) -> Result<(), FmuError> {
        if self.all_real {
            p.get_real(&self.real.1, out)?;
        } else {
            let mut reals = vec![0.0; self.real.1.len()];
            p.get_real(&self.real.1, &mut reals)?;
            for (&i, x) in self.real.0.iter().zip(reals) {
                out[i] = x;
            }
            if !self.integer.1.is_empty() {
                let mut ints = vec![0; self.integer.1.len()];
                p.get_integer(&self.integer.1, &mut ints)?;
                for (&i, x) in self.integer.0.iter().zip(ints) {
                    // Exact up to 2^53, the nearest number beyond.
                    out[i] = x as f64;
                }
            }
            if !self.boolean.1.is_empty() {
                let mut bools = vec![false; self.boolean.1.len()];
                p.get_boolean(&self.boolean.1, &mut bools)?;
                for (&i, x) in self.boolean.0.iter().zip(bools) {
                    out[i] = f64::from(u8::from(x));
                }
            }
        }
        if let Some(i) = out.iter().position(|v| !v.is_finite()) {
            return Err(FmuError::NonFinite {
                fmu: p.label().to_owned(),
                variable: self.names[i].clone(),
                value: out[i],
                time,
            });
        }
        Ok(())
    }

    /// Writes `values` (as long as the list): Integers and Enumerations must be whole
    /// numbers, Booleans are true where nonzero.
    pub fn write<P: Stepper + ?Sized>(&self, p: &mut P, values: &[f64], time: f64) -> Result<(), FmuError> {
        if self.all_real {
            return p.set_real(&self.real.1, values);
        }
        if !self.real.1.is_empty() {
            let reals: Vec<f64> = self.real.0.iter().map(|&i| values[i]).collect();
            p.set_real(&self.real.1, &reals)?;
        }
        if !self.integer.1.is_empty() {
            let ints = self
                .integer
                .0
                .iter()
                .map(|&i| {
                    whole(values[i]).ok_or_else(|| FmuError::Variable {
                        fmu: p.label().to_owned(),
                        reason: format!(
                            "'{}' is an integer variable; {} at t = {time} is not a whole number",
                            self.names[i], values[i]
                        ),
                    })
                })
                .collect::<Result<Vec<i64>, _>>()?;
            p.set_integer(&self.integer.1, &ints)?;
        }
        if !self.boolean.1.is_empty() {
            let bools: Vec<bool> = self.boolean.0.iter().map(|&i| values[i] != 0.0).collect();
            p.set_boolean(&self.boolean.1, &bools)?;
        }
        Ok(())
    }

    /// Whether variable `i` of the list is a Real.
    pub fn is_real(&self, i: usize) -> bool {
        self.all_real || self.real.0.contains(&i)
    }
}

/// Reads String variables by value reference.
pub fn read_texts<P: Stepper + ?Sized>(p: &mut P, vrs: &[u32]) -> Result<Vec<String>, FmuError> {
    if vrs.is_empty() {
        return Ok(Vec::new());
    }
    p.get_string(vrs)
}
