//! Looking FMU variables up by name, and applying start values (reading and writing them
//! as numbers is [`crate::stepper::Numeric`]).

use crate::fmu::{FmuError, Instance, ModelDescription, ScalarVariable, VarType};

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

/// `x` as an `i64` if it is a whole number in range.
pub fn whole(x: f64) -> Option<i64> {
    // -i64::MIN = 2^63 is exact as an f64; every whole f64 below it in magnitude fits.
    (x.fract() == 0.0 && x.abs() < -(i64::MIN as f64)).then_some(x as i64)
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
fn parse_whole(s: &str) -> Option<i64> {
    s.parse::<i64>()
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
                        .map(|&(_, value)| i64::from(value))
                        .ok_or_else(|| {
                            let names: Vec<&str> = items.iter().map(|(n, _)| n.as_str()).collect();
                            bad(&format!("an item of its enumeration ({})", names.join(", ")))
                        })?,
                };
                if !items.is_empty() && !items.iter().any(|&(_, value)| i64::from(value) == v) {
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
