//! The FMI 3.0 form of a model description: typed variable elements (`<Float64>`,
//! `<Int8>`, ...), arrays with `<Dimension>`, `instantiationToken`, and a model structure
//! addressed by value reference. Parsed into the same [`ScalarVariable`] list as FMI 2.0:
//! an array becomes one variable per element, `x[1]`, `x[2]`, ... (`x[1,2]` with more
//! dimensions, row-major as FMI 3.0 serializes them), each with a value reference of its
//! own above the FMU's largest; [`Fmi3Value`] says where the FMU keeps the value.

use super::{ModelDescription, ScalarVariable, VarType, real_attribute};
use std::collections::HashMap;

/// The type element of an FMI 3.0 variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fmi3Type {
    Float32,
    Float64,
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Boolean,
    String,
    Binary,
    Enumeration,
}

impl Fmi3Type {
    fn from_element(name: &str) -> Option<Self> {
        use Fmi3Type::*;
        Some(match name {
            "Float32" => Float32,
            "Float64" => Float64,
            "Int8" => Int8,
            "UInt8" => UInt8,
            "Int16" => Int16,
            "UInt16" => UInt16,
            "Int32" => Int32,
            "UInt32" => UInt32,
            "Int64" => Int64,
            "UInt64" => UInt64,
            "Boolean" => Boolean,
            "String" => String,
            "Binary" => Binary,
            "Enumeration" => Enumeration,
            _ => return None,
        })
    }

    /// The element name, as `info` shows it.
    pub fn name(self) -> &'static str {
        use Fmi3Type::*;
        match self {
            Float32 => "Float32",
            Float64 => "Float64",
            Int8 => "Int8",
            UInt8 => "UInt8",
            Int16 => "Int16",
            UInt16 => "UInt16",
            Int32 => "Int32",
            UInt32 => "UInt32",
            Int64 => "Int64",
            UInt64 => "UInt64",
            Boolean => "Boolean",
            String => "String",
            Binary => "Binary",
            Enumeration => "Enumeration",
        }
    }

    /// The class the rest of fmusyn reads the value as: floats as Real, integers as
    /// Integer, Binary as text (hexadecimal).
    fn var_type(self) -> VarType {
        use Fmi3Type::*;
        match self {
            Float32 | Float64 => VarType::Real,
            Int8 | UInt8 | Int16 | UInt16 | Int32 | UInt32 | Int64 | UInt64 => VarType::Integer,
            Boolean => VarType::Boolean,
            String | Binary => VarType::String,
            Enumeration => VarType::Enumeration,
        }
    }
}

/// Where an FMI 3.0 variable's value is: the FMU's value reference, and for an array
/// element its position among the array's `elements`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fmi3Value {
    pub ty: Fmi3Type,
    pub value_reference: u32,
    pub element: usize,
    pub elements: usize,
}

/// One array dimension: a fixed size, or the value reference of the structural
/// parameter that holds it.
#[derive(Clone, Debug)]
enum Dimension {
    Fixed(usize),
    Parameter(u32),
}

/// A variable as read, before arrays are expanded.
#[derive(Clone, Debug)]
pub(super) struct Declared {
    var: ScalarVariable,
    ty: Fmi3Type,
    dimensions: Vec<Dimension>,
    /// `<Start value=".."/>` children (String and Binary).
    starts: Vec<String>,
    /// The value reference of the state this variable is the derivative of.
    derivative_of: Option<u32>,
}

/// What the model structure names, by value reference.
#[derive(Clone, Debug, Default)]
pub(super) struct Structure {
    outputs: Vec<u32>,
    derivatives: Vec<u32>,
    indicators: Vec<u32>,
}

fn parse_vr(a: &HashMap<String, String>, what: &str) -> Result<u32, String> {
    let vr = a
        .get("valueReference")
        .ok_or_else(|| format!("{what} has no valueReference"))?;
    vr.trim()
        .parse()
        .map_err(|_| format!("valueReference=\"{vr}\" of {what} is not an unsigned 32-bit integer"))
}

impl ModelDescription {
    /// One element of an FMI 3.0 description (the root is read by the caller).
    pub(super) fn element3(
        &mut self,
        name: &str,
        parent: Option<&str>,
        a: &HashMap<String, String>,
        stack: &[String],
    ) -> Result<(), String> {
        let get = |k: &str| a.get(k).cloned();
        let real = |k: &str| real_attribute(a, k, name);
        let in_variables = stack.iter().any(|s| s == "ModelVariables");
        match (name, parent) {
            ("CoSimulation" | "ModelExchange" | "DefaultExperiment", Some("fmiModelDescription")) => {
                // The same elements as in FMI 2.0.
                return self.element(name, parent, a, stack, &mut true);
            }
            ("ScheduledExecution", Some("fmiModelDescription")) => self.scheduled_execution = true,
            ("Clock", Some("ModelVariables")) => {
                return Err(format!(
                    "variable '{}' is a Clock: FMUs with clocks are not supported",
                    a.get("name").map_or("?", |s| s)
                ));
            }
            (element, Some("ModelVariables")) => {
                let Some(ty) = Fmi3Type::from_element(element) else {
                    return Ok(());
                };
                let var_name = get("name").ok_or_else(|| format!("a <{element}> variable has no name"))?;
                let what = format!("variable '{var_name}'");
                if a.contains_key("clocks") {
                    return Err(format!("{what} is clocked: FMUs with clocks are not supported"));
                }
                let derivative_of = match a.get("derivative") {
                    Some(s) => Some(
                        s.trim()
                            .parse()
                            .map_err(|_| format!("derivative=\"{s}\" of {what} is not a value reference"))?,
                    ),
                    None => None,
                };
                let continuous = matches!(ty, Fmi3Type::Float32 | Fmi3Type::Float64);
                let var = ScalarVariable {
                    value_reference: parse_vr(a, &what)?,
                    name: var_name,
                    causality: get("causality").unwrap_or_else(|| "local".into()),
                    variability: get("variability")
                        .unwrap_or_else(|| if continuous { "continuous" } else { "discrete" }.into()),
                    initial: get("initial"),
                    description: get("description"),
                    var_type: ty.var_type(),
                    start: get("start"),
                    unit: get("unit"),
                    min: real("min")?,
                    max: real("max")?,
                    nominal: real("nominal")?,
                    derivative: None,
                    declared_type: get("declaredType"),
                    fmi3: None,
                };
                self.fmi3.push(Declared {
                    var,
                    ty,
                    dimensions: Vec::new(),
                    starts: Vec::new(),
                    derivative_of,
                });
            }
            ("Dimension", Some(_)) if in_variables => {
                let d = self.fmi3.last_mut().ok_or("a Dimension outside a variable")?;
                let dim =
                    match (a.get("start"), a.get("valueReference")) {
                        (Some(s), _) => Dimension::Fixed(s.trim().parse().map_err(|_| {
                            format!("Dimension start=\"{s}\" of '{}' is not a size", d.var.name)
                        })?),
                        (None, Some(_)) => Dimension::Parameter(parse_vr(a, "a Dimension")?),
                        (None, None) => {
                            return Err(format!(
                                "a Dimension of '{}' has neither start nor valueReference",
                                d.var.name
                            ));
                        }
                    };
                d.dimensions.push(dim);
            }
            ("Start", Some("String" | "Binary")) if in_variables => {
                let d = self.fmi3.last_mut().ok_or("a Start outside a variable")?;
                d.starts.push(get("value").unwrap_or_default());
            }
            ("EnumerationType", Some("TypeDefinitions")) => self.current_type = get("name"),
            ("Float64Type" | "Float32Type", Some("TypeDefinitions")) => {
                if let (Some(t), Some(u)) = (get("name"), get("unit")) {
                    self.type_units3.insert(t, u);
                }
            }
            ("Item", Some("EnumerationType")) => self.enumeration_item(a)?,
            (
                section @ ("Output" | "ContinuousStateDerivative" | "EventIndicator"),
                Some("ModelStructure"),
            ) => {
                let vr = parse_vr(a, &format!("a ModelStructure <{section}>"))?;
                let list = match section {
                    "Output" => &mut self.structure3.outputs,
                    "ContinuousStateDerivative" => &mut self.structure3.derivatives,
                    _ => &mut self.structure3.indicators,
                };
                list.push(vr);
            }
            _ => {}
        }
        Ok(())
    }

    /// Expands arrays into their elements and resolves the model structure and the
    /// derivatives' states, from value references to positions in `variables`.
    pub(super) fn finish3(&mut self) -> Result<(), String> {
        let declared = std::mem::take(&mut self.fmi3);
        let mut by_vr: HashMap<u32, usize> = HashMap::with_capacity(declared.len());
        for (k, d) in declared.iter().enumerate() {
            if let Some(other) = by_vr.insert(d.var.value_reference, k) {
                return Err(format!(
                    "variables '{}' and '{}' have the same valueReference {}",
                    declared[other].var.name, d.var.name, d.var.value_reference
                ));
            }
        }
        let mut next_vr = declared
            .iter()
            .map(|d| u64::from(d.var.value_reference) + 1)
            .max()
            .unwrap_or(0);
        // Where each declared variable's elements are in `variables`.
        let mut ranges = Vec::with_capacity(declared.len());
        for d in &declared {
            let sizes = d
                .dimensions
                .iter()
                .map(|dim| match dim {
                    Dimension::Fixed(n) => Ok(*n),
                    Dimension::Parameter(vr) => {
                        let p = by_vr.get(vr).map(|&k| &declared[k]).ok_or_else(|| {
                            format!("a Dimension of '{}' names valueReference {vr}, which no variable has", d.var.name)
                        })?;
                        p.var
                            .start
                            .as_deref()
                            .and_then(|s| s.trim().parse::<usize>().ok())
                            .ok_or_else(|| {
                                format!(
                                    "a Dimension of '{}' is the structural parameter '{}', which has no size as its start",
                                    d.var.name, p.var.name
                                )
                            })
                    }
                })
                .collect::<Result<Vec<usize>, String>>()?;
            let start = self.variables.len();
            let mut d = d.clone();
            if d.var.unit.is_none() {
                // A variable without a unit of its own has its declared type's.
                d.var.unit = (d.var.declared_type.as_ref()).and_then(|t| self.type_units3.get(t).cloned());
            }
            if sizes.is_empty() {
                let mut var = d.var.clone();
                if let Some(s) = d.starts.first() {
                    var.start = Some(s.clone());
                }
                var.fmi3 = Some(Fmi3Value {
                    ty: d.ty,
                    value_reference: d.var.value_reference,
                    element: 0,
                    elements: 1,
                });
                self.variables.push(var);
            } else {
                let elements = sizes
                    .iter()
                    .try_fold(1usize, |n, &s| n.checked_mul(s))
                    .filter(|&n| n <= 1 << 24)
                    .ok_or_else(|| format!("array '{}' has more than 2^24 elements", d.var.name))?;
                let starts: Vec<String> = match (&d.var.start, d.starts.is_empty()) {
                    (Some(s), _) => s.split_whitespace().map(str::to_owned).collect(),
                    (None, false) => d.starts.clone(),
                    (None, true) => Vec::new(),
                };
                if !starts.is_empty() && starts.len() != elements && starts.len() != 1 {
                    return Err(format!(
                        "array '{}' has {elements} elements but {} start values",
                        d.var.name,
                        starts.len()
                    ));
                }
                for element in 0..elements {
                    let mut var = d.var.clone();
                    var.name = format!("{}[{}]", d.var.name, index_text(element, &sizes));
                    var.value_reference = u32::try_from(next_vr).map_err(|_| {
                        "too many array elements to number (value references above 2^32)".to_owned()
                    })?;
                    next_vr += 1;
                    var.start = starts.get(element).or(starts.first()).cloned();
                    var.fmi3 = Some(Fmi3Value {
                        ty: d.ty,
                        value_reference: d.var.value_reference,
                        element,
                        elements,
                    });
                    self.variables.push(var);
                }
            }
            ranges.push(start..self.variables.len());
        }
        let elements_of = |vr: u32, role: &str| -> Result<std::ops::Range<usize>, String> {
            by_vr.get(&vr).map(|&k| ranges[k].clone()).ok_or_else(|| {
                format!("ModelStructure names valueReference {vr} as {role}, which no variable has")
            })
        };
        for (k, d) in declared.iter().enumerate() {
            let Some(state) = d.derivative_of else { continue };
            let states = elements_of(state, "a state")?;
            if states.len() != ranges[k].len() {
                return Err(format!(
                    "'{}' is the derivative of a variable with {} elements, but has {}",
                    d.var.name,
                    states.len(),
                    ranges[k].len()
                ));
            }
            for (der, s) in ranges[k].clone().zip(states) {
                self.variables[der].derivative = Some(s + 1);
            }
        }
        let structure = std::mem::take(&mut self.structure3);
        for vr in structure.outputs {
            self.outputs.extend(elements_of(vr, "an output")?);
        }
        for vr in structure.derivatives {
            self.derivatives.extend(elements_of(vr, "a state derivative")?);
        }
        self.number_of_event_indicators = structure
            .indicators
            .iter()
            .map(|&vr| elements_of(vr, "an event indicator").map(|r| r.len()))
            .sum::<Result<usize, String>>()?;
        Ok(())
    }
}

/// `1`, or `2,3` with more dimensions: the 1-based row-major index of `element`.
fn index_text(element: usize, sizes: &[usize]) -> String {
    let mut rest = element;
    let mut index = vec![0; sizes.len()];
    for (i, &n) in sizes.iter().enumerate().rev() {
        index[i] = rest % n + 1;
        rest /= n;
    }
    index.iter().map(usize::to_string).collect::<Vec<_>>().join(",")
}

#[cfg(test)]
mod tests {
    use super::super::*;
    use super::*;

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Ball" instantiationToken="{tok}">
  <ModelExchange modelIdentifier="ball" providesDirectionalDerivatives="false"/>
  <TypeDefinitions>
    <Float64Type name="Height" unit="m"/>
    <EnumerationType name="Mode"><Item name="off" value="0"/><Item name="on" value="1"/></EnumerationType>
  </TypeDefinitions>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="h" valueReference="1" causality="output" start="1" initial="exact" declaredType="Height"/>
    <Float64 name="der(h)" valueReference="2" derivative="1"/>
    <UInt16 name="n" valueReference="3" causality="structuralParameter" variability="fixed" start="2"/>
    <Float32 name="x" valueReference="4" causality="output" start="0.5 1.5" initial="exact">
      <Dimension valueReference="3"/>
    </Float32>
    <Float32 name="der(x)" valueReference="5" derivative="4"><Dimension start="2"/></Float32>
    <Int8 name="m" valueReference="6" causality="parameter" variability="tunable" start="1 2 3 4 5 6">
      <Dimension start="2"/><Dimension start="3"/>
    </Int8>
    <String name="label" valueReference="7" causality="parameter" variability="fixed"><Start value="hi"/></String>
    <Enumeration name="mode" valueReference="8" declaredType="Mode" causality="input" start="1"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
    <Output valueReference="4"/>
    <ContinuousStateDerivative valueReference="2"/>
    <ContinuousStateDerivative valueReference="5"/>
    <EventIndicator valueReference="1"/>
  </ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn arrays_become_one_variable_per_element_and_the_structure_follows() {
        let md = ModelDescription::parse(XML).unwrap();
        assert_eq!(md.guid, "{tok}");
        let names: Vec<&str> = md.variables.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "time",
                "h",
                "der(h)",
                "n",
                "x[1]",
                "x[2]",
                "der(x)[1]",
                "der(x)[2]",
                "m[1,1]",
                "m[1,2]",
                "m[1,3]",
                "m[2,1]",
                "m[2,2]",
                "m[2,3]",
                "label",
                "mode"
            ]
        );
        let x2 = md.variable("x[2]").unwrap();
        assert_eq!(x2.start.as_deref(), Some("1.5"));
        assert_eq!(x2.var_type, VarType::Real);
        assert_eq!(
            x2.fmi3,
            Some(Fmi3Value {
                ty: Fmi3Type::Float32,
                value_reference: 4,
                element: 1,
                elements: 2
            })
        );
        assert!(
            x2.value_reference > 8,
            "elements are numbered above the FMU's references"
        );
        assert_eq!(md.variable("m[2,1]").unwrap().start.as_deref(), Some("4"));
        assert_eq!(md.variable("n").unwrap().variability, "fixed");
        assert_eq!(
            md.variable("h").unwrap().unit.as_deref(),
            Some("m"),
            "the declared type's unit"
        );
        assert_eq!(md.variable("label").unwrap().start.as_deref(), Some("hi"));
        assert_eq!(md.variable("mode").unwrap().var_type, VarType::Enumeration);
        assert_eq!(md.enumeration_items(md.variable("mode").unwrap()).len(), 2);
        let index = |n: &str| md.variables.iter().position(|v| v.name == n).unwrap();
        assert_eq!(md.outputs, [index("h"), index("x[1]"), index("x[2]")]);
        assert_eq!(
            md.derivatives,
            [index("der(h)"), index("der(x)[1]"), index("der(x)[2]")]
        );
        assert_eq!(
            md.variable("der(x)[2]").unwrap().derivative,
            Some(index("x[2]") + 1)
        );
        assert_eq!(md.number_of_event_indicators, 1);
    }

    #[test]
    fn clocks_and_broken_references_are_refused_with_the_reason() {
        let clocked = XML.replace(
            "<Float64 name=\"time\"",
            "<Clock name=\"tick\" valueReference=\"99\"/><Float64 name=\"time\"",
        );
        let e = ModelDescription::parse(&clocked).unwrap_err();
        assert!(e.contains("'tick' is a Clock"), "{e}");
        let e = ModelDescription::parse(&XML.replace("derivative=\"4\"", "derivative=\"1\"")).unwrap_err();
        assert!(
            e.contains("derivative of a variable with 1 elements, but has 2"),
            "{e}"
        );
        let e = ModelDescription::parse(&XML.replace(
            "<Output valueReference=\"1\"/>",
            "<Output valueReference=\"77\"/>",
        ))
        .unwrap_err();
        assert!(e.contains("valueReference 77 as an output"), "{e}");
        let e = ModelDescription::parse(&XML.replace("valueReference=\"8\"", "valueReference=\"7\""))
            .unwrap_err();
        assert!(e.contains("the same valueReference 7"), "{e}");
        let e =
            ModelDescription::parse(&XML.replace("start=\"0.5 1.5\"", "start=\"0.5 1.5 2\"")).unwrap_err();
        assert!(e.contains("2 elements but 3 start values"), "{e}");
    }
}
