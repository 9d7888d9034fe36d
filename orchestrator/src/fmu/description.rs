//! `modelDescription.xml` parsed into the crate's own types.
//!
//! The parser reads what simulation needs and keeps every attribute a user may want to
//! see (unit, min, max, nominal, description). It is lenient where the standard allows
//! more than strict parsers accept: namespaced attributes such as `xmlns:xsi`,
//! `Annotations`, `VendorAnnotations`, unknown capability flags and attributes (e.g.
//! `canHandleMultipleSetPerTimeInstant`) are skipped.

mod fmi3;

pub use fmi3::{Fmi3Type, Fmi3Value};
use quick_xml::XmlVersion;
use quick_xml::events::{BytesStart, Event};
use std::collections::HashMap;

/// The parts of a model description this crate uses.
#[derive(Clone, Debug, Default)]
pub struct ModelDescription {
    pub fmi_version: String,
    pub model_name: String,
    /// The `guid` (FMI 2.0) or the `instantiationToken` (FMI 3.0).
    pub guid: String,
    pub description: Option<String>,
    pub generation_tool: Option<String>,
    pub number_of_event_indicators: usize,
    pub co_simulation: Option<Interface>,
    pub model_exchange: Option<Interface>,
    /// FMI 3.0: a `ScheduledExecution` interface is declared (fmusyn does not run it).
    pub scheduled_execution: bool,
    pub default_experiment: DefaultExperiment,
    pub variables: Vec<ScalarVariable>,
    /// Indices into `variables` (0-based) of `ModelStructure/Outputs`.
    pub outputs: Vec<usize>,
    /// Indices into `variables` (0-based) of `ModelStructure/Derivatives`.
    pub derivatives: Vec<usize>,
    /// The items (name, value) of each enumeration type of `TypeDefinitions`, by type name.
    pub enumerations: HashMap<String, Vec<(String, i32)>>,
    /// The `SimpleType` being read (its items go here).
    current_type: Option<String>,
    /// FMI 3.0: the variables as declared, before arrays are expanded.
    fmi3: Vec<fmi3::Declared>,
    /// FMI 3.0: the model structure by value reference.
    structure3: fmi3::Structure,
    /// FMI 3.0: the unit of each float type of `TypeDefinitions`, by type name.
    type_units3: HashMap<String, String>,
    /// Index into `variables` of each name.
    by_name: HashMap<String, usize>,
}

/// A Co-Simulation or Model Exchange element: the library name and its flags.
#[derive(Clone, Debug, Default)]
pub struct Interface {
    pub model_identifier: String,
    /// Every boolean capability flag, by attribute name.
    pub flags: HashMap<String, bool>,
}

impl Interface {
    /// A capability flag; absent flags are false, as the standard says.
    pub fn flag(&self, name: &str) -> bool {
        self.flags.get(name).copied().unwrap_or(false)
    }
}

/// `DefaultExperiment`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

/// Variable type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

/// `ScalarVariable` with its type element.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub causality: String,
    pub variability: String,
    pub initial: Option<String>,
    pub description: Option<String>,
    pub var_type: VarType,
    pub start: Option<String>,
    pub unit: Option<String>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub nominal: Option<f64>,
    /// 1-based index of the state this variable is the derivative of.
    pub derivative: Option<usize>,
    /// The `declaredType` of the type element (an enumeration's type, for example).
    pub declared_type: Option<String>,
    /// FMI 3.0: the exact type and where the value is (an array element's array).
    pub fmi3: Option<Fmi3Value>,
}

impl ScalarVariable {
    /// The type's name as the model description spells it (`Real`, `Float32`, ...).
    pub fn type_name(&self) -> &'static str {
        match (self.fmi3, self.var_type) {
            (Some(v), _) => v.ty.name(),
            (None, VarType::Real) => "Real",
            (None, VarType::Integer) => "Integer",
            (None, VarType::Boolean) => "Boolean",
            (None, VarType::String) => "String",
            (None, VarType::Enumeration) => "Enumeration",
        }
    }

    /// The start value as a real, for Real variables that have one.
    pub fn start_real(&self) -> Option<f64> {
        self.start.as_deref().and_then(|s| s.trim().parse().ok())
    }
}

impl ModelDescription {
    /// Looks a variable up by name.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.by_name.get(name).map(|&i| &self.variables[i])
    }

    /// The items (name, value) of an Enumeration variable's type; empty if the type is
    /// not declared.
    pub fn enumeration_items(&self, v: &ScalarVariable) -> &[(String, i32)] {
        v.declared_type
            .as_ref()
            .and_then(|t| self.enumerations.get(t))
            .map_or(&[], Vec::as_slice)
    }

    /// Variables with the given causality, in file order.
    pub fn by_causality<'a>(&'a self, causality: &'a str) -> impl Iterator<Item = &'a ScalarVariable> + 'a {
        self.variables.iter().filter(move |v| v.causality == causality)
    }

    /// Parses the XML text.
    pub fn parse(xml: &str) -> Result<Self, String> {
        Self::parse_reader(xml.as_bytes())
    }

    /// Parses XML read from `input` as it comes, holding one element at a time (a model
    /// description may be large).
    pub fn parse_reader(input: impl std::io::BufRead) -> Result<Self, String> {
        let mut reader = quick_xml::Reader::from_reader(input);
        let mut md = ModelDescription::default();
        let mut stack: Vec<String> = Vec::new();
        let mut saw_root = false;
        let mut buf = Vec::new();
        loop {
            let pos = reader.buffer_position();
            buf.clear();
            let event = reader
                .read_event_into(&mut buf)
                .map_err(|e| format!("malformed XML at byte {pos}: {e}"))?;
            let (e, empty) = match &event {
                Event::Start(e) => (e, false),
                Event::Empty(e) => (e, true),
                Event::End(_) => {
                    stack.pop();
                    continue;
                }
                Event::Eof => break,
                _ => continue,
            };
            let name = e.local_name().as_ref().to_owned();
            let attrs = attributes(e).map_err(|err| format!("malformed XML at byte {pos}: {err}"))?;
            let parent = stack.last().map(String::as_str);
            let in_annotations = stack.iter().any(|s| s.ends_with("Annotations"));
            if !in_annotations {
                if saw_root && md.fmi_version.trim().starts_with("3.") {
                    md.element3(&name, parent, &attrs, &stack)?;
                } else {
                    md.element(&name, parent, &attrs, &stack, &mut saw_root)?;
                }
            }
            if !empty {
                stack.push(name);
            }
        }
        if !saw_root {
            return Err("no fmiModelDescription element".into());
        }
        if !stack.is_empty() {
            return Err(format!("unclosed element <{}>", stack.join("><")));
        }
        if md.fmi_version.trim().starts_with("3.") {
            md.finish3()?;
        }
        let mut by_name = HashMap::with_capacity(md.variables.len());
        for (i, v) in md.variables.iter().enumerate() {
            if by_name.insert(v.name.clone(), i).is_some() {
                return Err(format!(
                    "two ScalarVariables are named '{}' (names must be unique)",
                    v.name
                ));
            }
        }
        md.by_name = by_name;
        Ok(md)
    }

    /// An `Item` of the enumeration type being read.
    fn enumeration_item(&mut self, a: &HashMap<String, String>) -> Result<(), String> {
        let type_name = (self.current_type.clone()).ok_or("an enumeration Item outside its type")?;
        let item = (a.get("name").cloned())
            .ok_or_else(|| format!("an Item of enumeration '{type_name}' has no name"))?;
        let value = a
            .get("value")
            .and_then(|v| v.trim().parse::<i32>().ok())
            .ok_or_else(|| {
                format!("Item '{item}' of enumeration '{type_name}' has no 32-bit integer value")
            })?;
        self.enumerations
            .entry(type_name)
            .or_default()
            .push((item, value));
        Ok(())
    }

    fn element(
        &mut self,
        name: &str,
        parent: Option<&str>,
        a: &HashMap<String, String>,
        stack: &[String],
        saw_root: &mut bool,
    ) -> Result<(), String> {
        let get = |k: &str| a.get(k).cloned();
        let real = |k: &str| real_attribute(a, k, name);
        match (name, parent) {
            ("fmiModelDescription", None) => {
                *saw_root = true;
                self.fmi_version = get("fmiVersion").ok_or("fmiModelDescription has no fmiVersion")?;
                self.model_name = get("modelName").unwrap_or_default();
                let token = if self.fmi_version.trim().starts_with("3.") {
                    "instantiationToken"
                } else {
                    "guid"
                };
                self.guid = get(token).unwrap_or_default();
                self.description = get("description");
                self.generation_tool = get("generationTool");
                self.number_of_event_indicators = match a.get("numberOfEventIndicators") {
                    Some(s) => s
                        .trim()
                        .parse()
                        .map_err(|_| format!("numberOfEventIndicators=\"{s}\" is not a count"))?,
                    None => 0,
                };
            }
            ("CoSimulation" | "ModelExchange", Some("fmiModelDescription")) => {
                let iface = Interface {
                    model_identifier: get("modelIdentifier")
                        .ok_or_else(|| format!("<{name}> has no modelIdentifier"))?,
                    flags: a
                        .iter()
                        .filter_map(|(k, v)| match v.as_str() {
                            "true" | "1" => Some((k.clone(), true)),
                            "false" | "0" => Some((k.clone(), false)),
                            _ => None,
                        })
                        .collect(),
                };
                if name == "CoSimulation" {
                    self.co_simulation = Some(iface);
                } else {
                    self.model_exchange = Some(iface);
                }
            }
            ("DefaultExperiment", Some("fmiModelDescription")) => {
                self.default_experiment = DefaultExperiment {
                    start_time: real("startTime")?,
                    stop_time: real("stopTime")?,
                    tolerance: real("tolerance")?,
                    step_size: real("stepSize")?,
                };
            }
            ("ScalarVariable", Some("ModelVariables")) => {
                let vr = a.get("valueReference").ok_or_else(|| {
                    format!(
                        "ScalarVariable '{}' has no valueReference",
                        a.get("name").map_or("?", |s| s)
                    )
                })?;
                self.variables.push(ScalarVariable {
                    name: get("name").ok_or("a ScalarVariable has no name")?,
                    value_reference: vr
                        .trim()
                        .parse()
                        .map_err(|_| format!("valueReference=\"{vr}\" is not an unsigned integer"))?,
                    causality: get("causality").unwrap_or_else(|| "local".into()),
                    variability: get("variability").unwrap_or_else(|| "continuous".into()),
                    initial: get("initial"),
                    description: get("description"),
                    var_type: VarType::Real,
                    start: None,
                    unit: None,
                    min: None,
                    max: None,
                    nominal: None,
                    derivative: None,
                    declared_type: None,
                    fmi3: None,
                });
            }
            ("Real" | "Integer" | "Boolean" | "String" | "Enumeration", Some("ScalarVariable")) => {
                let v = self
                    .variables
                    .last_mut()
                    .ok_or("type element outside a ScalarVariable")?;
                v.var_type = match name {
                    "Real" => VarType::Real,
                    "Integer" => VarType::Integer,
                    "Boolean" => VarType::Boolean,
                    "String" => VarType::String,
                    _ => VarType::Enumeration,
                };
                v.start = get("start");
                v.declared_type = get("declaredType");
                v.unit = get("unit");
                v.min = real("min")?;
                v.max = real("max")?;
                v.nominal = real("nominal")?;
                v.derivative = match a.get("derivative") {
                    Some(s) => Some(
                        s.trim()
                            .parse()
                            .map_err(|_| format!("derivative=\"{s}\" is not an index"))?,
                    ),
                    None => None,
                };
            }
            ("SimpleType", Some("TypeDefinitions")) => {
                self.current_type = get("name");
            }
            ("Item", Some("Enumeration")) if stack.iter().any(|s| s == "TypeDefinitions") => {
                self.enumeration_item(a)?;
            }
            ("Unknown", Some(section @ ("Outputs" | "Derivatives")))
                if stack.iter().any(|s| s == "ModelStructure") =>
            {
                let idx = a.get("index").ok_or("ModelStructure Unknown without index")?;
                let i: usize = idx
                    .trim()
                    .parse()
                    .map_err(|_| format!("Unknown index=\"{idx}\" is not an index"))?;
                if i == 0 {
                    return Err("ModelStructure index 0 (indices are 1-based)".into());
                }
                if section == "Outputs" {
                    self.outputs.push(i - 1);
                } else {
                    self.derivatives.push(i - 1);
                }
            }
            _ => {}
        }
        Ok(())
    }
}

/// The number attribute `key` of element `element`, if it has one.
fn real_attribute(a: &HashMap<String, String>, key: &str, element: &str) -> Result<Option<f64>, String> {
    a.get(key)
        .map(|s| {
            s.trim()
                .parse::<f64>()
                .map_err(|_| format!("attribute {key}=\"{s}\" of <{element}> is not a number"))
        })
        .transpose()
}

/// Whether everything `input` yields is UTF-8 text, read in chunks (a sequence split
/// between two chunks is carried over).
pub fn is_utf8(mut input: impl std::io::Read) -> std::io::Result<bool> {
    let mut chunk = vec![0u8; 1 << 16];
    let mut pending: Vec<u8> = Vec::new();
    loop {
        let n = input.read(&mut chunk)?;
        if n == 0 {
            return Ok(pending.is_empty());
        }
        pending.extend_from_slice(&chunk[..n]);
        match std::str::from_utf8(&pending) {
            Ok(_) => pending.clear(),
            Err(e) if e.error_len().is_some() => return Ok(false),
            Err(e) => {
                let valid = e.valid_up_to();
                pending.drain(..valid);
            }
        }
    }
}

/// Attributes of an element by local name; namespaced declarations are dropped.
fn attributes(e: &BytesStart) -> Result<HashMap<String, String>, String> {
    let mut out = HashMap::new();
    for attr in e.attributes() {
        let attr = attr.map_err(|e| e.to_string())?;
        let key = attr.key.as_ref();
        if key.starts_with("xmlns") || key.contains(':') {
            continue;
        }
        let value = attr
            .normalized_value(XmlVersion::Implicit1_0)
            .map_err(|e| e.to_string())?;
        out.insert(key.to_owned(), value.into_owned());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" fmiVersion="2.0"
  modelName="M" guid="{abc}" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="m" canHandleVariableCommunicationStepSize="true"
     canHandleMultipleSetPerTimeInstant="false"/>
  <DefaultExperiment stopTime="2" stepSize="1e-2"/>
  <VendorAnnotations><Tool name="x"><ScalarVariable name="bogus"/></Tool></VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="3" causality="output" description="a &lt; b">
      <Real unit="m" min="-1" max="1" nominal="0.5"/>
      <Annotations><Tool name="t"/></Annotations>
    </ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="4"><Real derivative="1"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="5" causality="parameter" variability="fixed">
      <Integer start="2"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/></Outputs>
    <Derivatives><Unknown index="2"/></Derivatives>
  </ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn utf8_is_checked_across_chunk_borders() {
        // "é" is two bytes; a reader that yields one byte at a time splits it.
        struct OneByte<'a>(&'a [u8]);
        impl std::io::Read for OneByte<'_> {
            fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
                let Some((&b, rest)) = self.0.split_first() else {
                    return Ok(0);
                };
                buf[0] = b;
                self.0 = rest;
                Ok(1)
            }
        }
        assert!(is_utf8(OneByte("a é b".as_bytes())).unwrap());
        assert!(!is_utf8(OneByte(b"a \xc3")).unwrap(), "cut short at the end");
        assert!(!is_utf8(&b"a \xff b"[..]).unwrap());
        let md =
            ModelDescription::parse_reader(std::io::BufReader::with_capacity(7, XML.as_bytes())).unwrap();
        assert_eq!(md.variables.len(), 3, "a small buffer parses the same");
    }

    #[test]
    fn duplicate_variable_names_are_refused() {
        let twice = XML.replace("name=\"k\"", "name=\"x\"");
        let e = ModelDescription::parse(&twice).unwrap_err();
        assert!(e.contains("two ScalarVariables are named 'x'"), "{e}");
    }

    #[test]
    fn parses_lenient_valid_xml() {
        let md = ModelDescription::parse(XML).unwrap();
        assert_eq!(md.fmi_version, "2.0");
        assert_eq!(md.guid, "{abc}");
        let cs = md.co_simulation.as_ref().unwrap();
        assert_eq!(cs.model_identifier, "m");
        assert!(cs.flag("canHandleVariableCommunicationStepSize"));
        assert!(!cs.flag("canGetAndSetFMUstate"));
        assert_eq!(md.default_experiment.step_size, Some(0.01));
        assert_eq!(md.variables.len(), 3);
        let x = &md.variables[0];
        assert_eq!(
            (x.value_reference, x.unit.as_deref(), x.min, x.max, x.nominal),
            (3, Some("m"), Some(-1.0), Some(1.0), Some(0.5))
        );
        assert_eq!(x.description.as_deref(), Some("a < b"));
        assert_eq!(md.variables[1].derivative, Some(1));
        assert_eq!(md.variables[2].var_type, VarType::Integer);
        assert_eq!((md.outputs.clone(), md.derivatives.clone()), (vec![0], vec![1]));
    }

    #[test]
    fn rejects_broken_xml_with_a_position() {
        let err = ModelDescription::parse(
            "<fmiModelDescription fmiVersion=\"2.0\"><ModelVariables></fmiModelDescription>",
        )
        .unwrap_err();
        assert!(err.contains("malformed XML") || err.contains("unclosed"), "{err}");
        assert!(
            ModelDescription::parse("<other/>")
                .unwrap_err()
                .contains("no fmiModelDescription")
        );
        let bad_vr = r#"<fmiModelDescription fmiVersion="2.0"><ModelVariables><ScalarVariable name="a" valueReference="-1"/></ModelVariables></fmiModelDescription>"#;
        assert!(
            ModelDescription::parse(bad_vr)
                .unwrap_err()
                .contains("valueReference")
        );
    }
}
