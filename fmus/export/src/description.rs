//! `modelDescription.xml` generated from the variable table, with a GUID derived from the
//! content, so that the XML and the library can never disagree.

mod fmi3;

pub use fmi3::{model_description3, time_value_reference};

use crate::variables::{Causality, Initial, ModelTable, Variability, Variable};
use sha2::{Digest, Sha256};
use std::collections::BTreeSet;
use std::fmt::Write;

/// Log categories the FMUs declare and honour in `fmi2SetDebugLogging`.
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    ("logEvents", "Initialization, resets and state restores"),
    ("logStatusWarning", "Calls that returned fmi2Warning"),
    ("logStatusError", "Calls that returned fmi2Error"),
    ("logStatusFatal", "Calls that returned fmi2Fatal"),
];

/// The GUID of a model: the first 128 bits of the SHA-256 of its description body.
pub fn guid(table: &ModelTable) -> String {
    table.guid.get_or_init(|| digest_guid(table)).clone()
}

fn digest_guid(table: &ModelTable) -> String {
    let digest = Sha256::digest(body(table).as_bytes());
    let h: String = digest[..16].iter().map(|b| format!("{b:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &h[0..8],
        &h[8..12],
        &h[12..16],
        &h[16..20],
        &h[20..32]
    )
}

/// The complete `modelDescription.xml`.
pub fn model_description(table: &ModelTable) -> String {
    let info = &table.info;
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        x,
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{}\" guid=\"{}\" \
         description=\"{}\" author=\"{}\" version=\"{}\" generationTool=\"fmusyn fmusyn-export\" \
         variableNamingConvention=\"structured\" numberOfEventIndicators=\"0\">",
        esc(info.name),
        guid(table),
        esc(info.description),
        esc(info.author),
        esc(info.version),
    );
    x.push_str(&body(table));
    x.push_str("</fmiModelDescription>\n");
    x
}

/// Everything inside the root element; the GUID hashes this.
fn body(table: &ModelTable) -> String {
    let info = &table.info;
    let id = esc(info.name);
    let mut x = String::new();
    let common = format!(
        "needsExecutionTool=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\" \
         canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" \
         canSerializeFMUstate=\"true\" providesDirectionalDerivative=\"{}\"",
        table.directional
    );
    let _ = writeln!(
        x,
        "  <ModelExchange modelIdentifier=\"{id}\" completedIntegratorStepNotNeeded=\"true\" {common}/>"
    );
    let _ = writeln!(
        x,
        "  <CoSimulation modelIdentifier=\"{id}\" canHandleVariableCommunicationStepSize=\"true\" \
         canInterpolateInputs=\"false\" maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" {common}/>"
    );
    unit_definitions(&mut x, table);
    categories_experiment(&mut x, table);
    x.push_str("  <ModelVariables>\n");
    for (vr, v) in table.variables.iter().enumerate() {
        let _ = write!(
            x,
            "    <ScalarVariable name=\"{}\" valueReference=\"{vr}\" causality=\"{}\" variability=\"{}\"",
            esc(&v.name),
            causality(v.causality),
            match v.variability {
                Variability::Fixed => "fixed",
                Variability::Tunable => "tunable",
                Variability::Continuous => "continuous",
            },
        );
        if let Some(initial) = v.initial {
            let _ = write!(
                x,
                " initial=\"{}\"",
                match initial {
                    Initial::Exact => "exact",
                    Initial::Calculated => "calculated",
                }
            );
        }
        if !v.description.is_empty() {
            let _ = write!(x, " description=\"{}\"", esc(&v.description));
        }
        x.push_str(if v.integer {
            ">\n      <Integer"
        } else {
            ">\n      <Real"
        });
        value_attributes(&mut x, v, "unit");
        if let Some(s) = v.derivative_of {
            let _ = write!(x, " derivative=\"{}\"", s + 1);
        }
        x.push_str("/>\n    </ScalarVariable>\n");
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let outputs: Vec<usize> = table.outputs().collect();
    section(&mut x, "Outputs", &outputs);
    section(&mut x, "Derivatives", &table.derivatives);
    section(&mut x, "InitialUnknowns", &initial_unknowns(table));
    x.push_str("  </ModelStructure>\n");
    x
}

/// The units the variables use, in order.
fn units(table: &ModelTable) -> BTreeSet<&str> {
    table.variables.iter().filter_map(|v| v.unit.as_deref()).collect()
}

/// `UnitDefinitions`, the same in both versions.
fn unit_definitions(x: &mut String, table: &ModelTable) {
    let units = units(table);
    if !units.is_empty() {
        x.push_str("  <UnitDefinitions>\n");
        for u in units {
            let _ = writeln!(x, "    <Unit name=\"{}\"/>", esc(u));
        }
        x.push_str("  </UnitDefinitions>\n");
    }
}

/// `LogCategories` and `DefaultExperiment`, the same in both versions.
fn categories_experiment(x: &mut String, table: &ModelTable) {
    x.push_str("  <LogCategories>\n");
    for (name, text) in LOG_CATEGORIES {
        let _ = writeln!(x, "    <Category name=\"{name}\" description=\"{text}\"/>");
    }
    x.push_str("  </LogCategories>\n");
    let _ = writeln!(
        x,
        "  <DefaultExperiment startTime=\"0\" stopTime=\"{:?}\" stepSize=\"{:?}\"/>",
        table.info.default_stop_time, table.info.default_step
    );
}

fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

/// A variable's start, unit and range: an integer's start, min and max as whole numbers
/// (no unit or nominal), a real's start, unit (as `unit`, or as the `declaredType` named
/// after it), min, max and nominal.
fn value_attributes(x: &mut String, v: &Variable, unit_key: &str) {
    if v.integer {
        for (key, val) in [("start", v.start), ("min", v.min), ("max", v.max)] {
            if let Some(val) = val {
                let _ = write!(x, " {key}=\"{}\"", val as i32);
            }
        }
        return;
    }
    if let Some(s) = v.start {
        let _ = write!(x, " start=\"{s:?}\"");
    }
    if let Some(u) = &v.unit {
        let _ = write!(x, " {unit_key}=\"{}\"", esc(u));
    }
    for (key, val) in [("min", v.min), ("max", v.max), ("nominal", v.nominal)] {
        if let Some(val) = val {
            let _ = write!(x, " {key}=\"{val:?}\"");
        }
    }
}

/// The calculated outputs and derivatives, in value-reference order.
fn initial_unknowns(table: &ModelTable) -> Vec<usize> {
    (table.variables.iter().enumerate())
        .filter(|(_, v)| {
            v.initial == Some(Initial::Calculated)
                && (v.causality == Causality::Output || v.derivative_of.is_some())
        })
        .map(|(i, _)| i)
        .collect()
}

fn section(x: &mut String, name: &str, vrs: &[usize]) {
    if vrs.is_empty() {
        return;
    }
    let _ = writeln!(x, "    <{name}>");
    for vr in vrs {
        let _ = writeln!(x, "      <Unknown index=\"{}\"/>", vr + 1);
    }
    let _ = writeln!(x, "    </{name}>");
}

/// Escapes text for an XML attribute.
fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::{ModelInfo, TableBuilder, Variable};

    fn table(k: f64) -> ModelTable {
        let mut b = TableBuilder::new(ModelInfo {
            name: "Demo",
            description: "a <demo> & \"test\"",
            author: "",
            version: "1",
            default_stop_time: 1.0,
            default_step: 0.1,
            internal_step: 0.01,
        });
        b.add(Variable::parameter("k", k).unit("1/s"));
        b.state(Variable::output("x").unit("m"));
        b.build()
    }

    #[test]
    fn guid_follows_the_content() {
        assert_eq!(guid(&table(1.0)), guid(&table(1.0)));
        assert_ne!(guid(&table(1.0)), guid(&table(2.0)));
        assert_eq!(guid(&table(1.0)).len(), 38);
    }

    #[test]
    fn description_has_structure_indices_and_escapes() {
        let xml = model_description(&table(1.0));
        assert!(xml.contains("description=\"a &lt;demo&gt; &amp; &quot;test&quot;\""));
        assert!(xml.contains("<Real unit=\"m/s\" derivative=\"2\"/>"));
        assert!(xml.contains("<Outputs>\n      <Unknown index=\"2\"/>"));
        assert!(xml.contains("<Unit name=\"1/s\"/>"));
    }

    #[test]
    fn an_integer_parameter_is_declared_as_an_fmi_integer() {
        let mut b = TableBuilder::new(table(1.0).info);
        b.add(Variable::parameter("choice", 2.0).integer().min(1.0).max(3.0));
        let xml = model_description(&b.build());
        assert!(
            xml.contains("<Integer start=\"2\" min=\"1\" max=\"3\"/>"),
            "{xml}"
        );
    }
}
