//! Looking FMU variables up by name, reading and writing them as numbers whatever their
//! type, and applying start values.
//!
//! As numbers, Integers and Enumerations are their integer value and Booleans 0 or 1.
//! Strings are not numbers: only [`read_texts`] reads them.

use crate::fmu::{FmuError, Instance, ModelDescription, ScalarVariable, VarType};
use crate::simulate::Stepper;

/// Value reference of the Real variable `name`.
pub fn real_vr(md: &ModelDescription, fmu: &str, name: &str) -> Result<u32, FmuError> {
    match md.variable(name) {
        Some(v) if v.var_type == VarType::Real => Ok(v.value_reference),
        Some(v) => Err(FmuError::Variable {
            fmu: fmu.to_owned(),
            reason: format!(
                "'{name}' is of type {:?}; a Real variable is needed here",
                v.var_type
            ),
        }),
        None => Err(FmuError::Variable {
            fmu: fmu.to_owned(),
            reason: format!("no variable named '{name}'"),
        }),
    }
}

/// Value references of several Real variables.
pub fn real_vrs(md: &ModelDescription, fmu: &str, names: &[String]) -> Result<Vec<u32>, FmuError> {
    names.iter().map(|n| real_vr(md, fmu, n)).collect()
}

/// The variable `name`, or an error that says there is none.
pub fn lookup<'m>(md: &'m ModelDescription, fmu: &str, name: &str) -> Result<&'m ScalarVariable, FmuError> {
    md.variable(name).ok_or_else(|| FmuError::Variable {
        fmu: fmu.to_owned(),
        reason: format!("no variable named '{name}'"),
    })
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
                    out[i] = f64::from(x);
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
                .collect::<Result<Vec<i32>, _>>()?;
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

/// `x` as an `i32` if it is a whole number in range.
fn whole(x: f64) -> Option<i32> {
    (x.fract() == 0.0 && x.abs() <= f64::from(i32::MAX)).then_some(x as i32)
}

/// Reads String variables by value reference.
pub fn read_texts<P: Stepper + ?Sized>(p: &mut P, vrs: &[u32]) -> Result<Vec<String>, FmuError> {
    if vrs.is_empty() {
        return Ok(Vec::new());
    }
    p.get_string(vrs)
}

/// A `name=value` start value, as given on the command line or in a file.
#[derive(Clone, Debug, PartialEq)]
pub struct StartValue {
    pub name: String,
    pub value: String,
}

impl std::str::FromStr for StartValue {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (name, value) = s
            .split_once('=')
            .ok_or_else(|| format!("start value \"{s}\" is not of the form name=value"))?;
        Ok(StartValue {
            name: name.trim().to_owned(),
            value: value.trim().to_owned(),
        })
    }
}

/// `s` as an integer, also when written as a whole real number ("3.0", from a TOML float).
fn parse_whole(s: &str) -> Option<i32> {
    s.parse::<i32>()
        .ok()
        .or_else(|| s.parse::<f64>().ok().and_then(whole))
}

/// Sets start values before initialization, each according to its variable's type.
pub fn apply_start_values(
    inst: &mut Instance,
    md: &ModelDescription,
    values: &[StartValue],
) -> Result<(), FmuError> {
    let fmu = inst.label().to_owned();
    for sv in values {
        let var = md.variable(&sv.name).ok_or_else(|| FmuError::Variable {
            fmu: fmu.clone(),
            reason: format!("no variable named '{}'", sv.name),
        })?;
        if !matches!(var.causality.as_str(), "parameter" | "input") && var.initial.as_deref() != Some("exact")
        {
            return Err(FmuError::Variable {
                fmu: fmu.clone(),
                reason: format!(
                    "'{}' is a {} variable; only parameters, inputs and exact initial values can be set",
                    sv.name, var.causality
                ),
            });
        }
        let bad = |kind: &str| FmuError::Variable {
            fmu: fmu.clone(),
            reason: format!("start value '{}' = \"{}\" is not {kind}", sv.name, sv.value),
        };
        let vr = [var.value_reference];
        match var.var_type {
            VarType::Real => {
                let v: f64 = sv.value.parse().map_err(|_| bad("a number"))?;
                inst.set_real(&vr, &[v])?;
            }
            VarType::Integer => {
                // A whole number also when written as a real one ("3.0", from a TOML float).
                let v = parse_whole(&sv.value).ok_or_else(|| bad("an integer"))?;
                inst.set_integer(&vr, &[v])?;
            }
            VarType::Enumeration => {
                let items = md.enumeration_items(var);
                let v = match parse_whole(&sv.value) {
                    Some(v) => v,
                    None => items
                        .iter()
                        .find(|(name, _)| *name == sv.value)
                        .map(|&(_, value)| value)
                        .ok_or_else(|| {
                            let names: Vec<&str> = items.iter().map(|(n, _)| n.as_str()).collect();
                            bad(&format!("an item of its enumeration ({})", names.join(", ")))
                        })?,
                };
                if !items.is_empty() && !items.iter().any(|&(_, value)| value == v) {
                    return Err(bad("the value of an item of its enumeration"));
                }
                inst.set_integer(&vr, &[v])?;
            }
            VarType::Boolean => {
                let v = match sv.value.as_str() {
                    "true" | "1" => true,
                    "false" | "0" => false,
                    _ => return Err(bad("a boolean (true, false, 1, 0)")),
                };
                inst.set_boolean(&vr, &[v])?;
            }
            VarType::String => inst.set_string(&vr, &[sv.value.as_str()])?,
        }
    }
    Ok(())
}
