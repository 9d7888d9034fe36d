//! The FMI 3.0 `modelDescription.xml` of the same variable table: `<Float64>` and `<Int32>`
//! elements under the FMI 2.0 value references, the `time` variable FMI 3.0 requires after
//! them, and the model structure by value reference. The instantiation token is the FMI 2.0
//! GUID, so one library answers both with the same check.

use super::{categories_experiment, causality, esc, guid, unit_definitions, units, value_attributes};
use crate::variables::{Initial, ModelTable, Variability};
use std::fmt::Write;

/// The value reference of the independent variable `time`: the first after the table's.
pub fn time_value_reference(table: &ModelTable) -> usize {
    table.variables.len()
}

/// The complete FMI 3.0 `modelDescription.xml`.
pub fn model_description3(table: &ModelTable) -> String {
    let info = &table.info;
    let id = esc(info.name);
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        x,
        "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"{}\" instantiationToken=\"{}\" \
         description=\"{}\" author=\"{}\" version=\"{}\" generationTool=\"fmusyn fmusyn-export\" \
         variableNamingConvention=\"structured\">",
        esc(info.name),
        guid(table),
        esc(info.description),
        esc(info.author),
        esc(info.version),
    );
    let common = format!(
        "needsExecutionTool=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\" \
         canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"{}\"",
        table.directional
    );
    let _ = writeln!(
        x,
        "  <ModelExchange modelIdentifier=\"{id}\" needsCompletedIntegratorStep=\"false\" {common}/>"
    );
    let _ = writeln!(
        x,
        "  <CoSimulation modelIdentifier=\"{id}\" canHandleVariableCommunicationStepSize=\"true\" \
         hasEventMode=\"false\" maxOutputDerivativeOrder=\"0\" {common}/>"
    );
    unit_definitions(&mut x, table);
    // A Float64 type per unit, which the variables name as their declaredType (the style
    // of Modelica tools' exports, and the form every FMI 3.0 importer reads).
    let units = units(table);
    if !units.is_empty() {
        x.push_str("  <TypeDefinitions>\n");
        for u in units {
            let _ = writeln!(x, "    <Float64Type name=\"{0}\" unit=\"{0}\"/>", esc(u));
        }
        x.push_str("  </TypeDefinitions>\n");
    }
    categories_experiment(&mut x, table);
    x.push_str("  <ModelVariables>\n");
    let _ = writeln!(
        x,
        "    <Float64 name=\"time\" valueReference=\"{}\" causality=\"independent\" variability=\"continuous\"/>",
        time_value_reference(table)
    );
    for (vr, v) in table.variables.iter().enumerate() {
        let element = if v.integer { "Int32" } else { "Float64" };
        let _ = write!(
            x,
            "    <{element} name=\"{}\" valueReference=\"{vr}\" causality=\"{}\" variability=\"{}\"",
            esc(&v.name),
            causality(v.causality),
            match (v.variability, v.integer) {
                (Variability::Fixed, _) => "fixed",
                (Variability::Tunable, _) => "tunable",
                // An FMI 3.0 integer cannot be continuous.
                (Variability::Continuous, true) => "discrete",
                (Variability::Continuous, false) => "continuous",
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
        value_attributes(&mut x, v, "declaredType");
        if let Some(s) = v.derivative_of {
            let _ = write!(x, " derivative=\"{s}\"");
        }
        x.push_str("/>\n");
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    for vr in table.outputs() {
        let _ = writeln!(x, "    <Output valueReference=\"{vr}\"/>");
    }
    for vr in &table.derivatives {
        let _ = writeln!(x, "    <ContinuousStateDerivative valueReference=\"{vr}\"/>");
    }
    for vr in super::initial_unknowns(table) {
        let _ = writeln!(x, "    <InitialUnknown valueReference=\"{vr}\"/>");
    }
    x.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::{ModelInfo, TableBuilder, Variable};

    #[test]
    fn the_fmi3_description_types_each_variable_and_names_states_by_reference() {
        let mut b = TableBuilder::new(ModelInfo {
            name: "Demo",
            description: "d",
            author: "",
            version: "1",
            default_stop_time: 1.0,
            default_step: 0.1,
            internal_step: 0.01,
        });
        b.add(Variable::parameter("choice", 2.0).integer().min(1.0).max(3.0));
        let x = b.state(Variable::output("x").unit("m"));
        let table = b.build();
        let xml = model_description3(&table);
        assert!(xml.contains("fmiVersion=\"3.0\""), "{xml}");
        assert!(xml.contains(&format!("instantiationToken=\"{}\"", guid(&table))));
        assert!(xml.contains("<Int32 name=\"choice\" valueReference=\"0\" causality=\"parameter\""));
        assert!(xml.contains("start=\"2\" min=\"1\" max=\"3\""));
        let der = table.derivatives[0];
        assert!(xml.contains(&format!("derivative=\"{x}\"")), "{xml}");
        assert!(xml.contains("<Float64Type name=\"m\" unit=\"m\"/>"), "{xml}");
        assert!(xml.contains("declaredType=\"m\""), "{xml}");
        assert!(xml.contains(&format!("<ContinuousStateDerivative valueReference=\"{der}\"/>")));
        assert!(xml.contains(&format!("<Output valueReference=\"{x}\"/>")));
        let time = time_value_reference(&table);
        assert!(xml.contains(&format!(
            "<Float64 name=\"time\" valueReference=\"{time}\" causality=\"independent\""
        )));
    }
}
