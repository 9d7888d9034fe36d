//! Validation: the problem file's text -> [`Problem`], one function per section.
//!
//! Syntax and type errors are reported by the TOML parser with line and column; semantic
//! errors (a signal that is not a variable of the FMU, a bound on an unknown gain) name
//! the key, and the line where the file has a position for it.

use super::error::ProblemError;
use super::l1_constraint::{self, L1Constraint};
use super::linear_constraint::{LinearConstraint, resolve};
use super::lti_constraint::LtiConstraint;
use super::schema::{InterfaceName, ObjectiveSpec, OutputSpec, ParameterValue, ProblemFile};
use super::space::DesignSpace;
use super::sweep::Sweep;
use super::validated::{Envelope, InterfaceRequest, Objective, Problem, Scenario, SignalRef};
use crate::controller::{Controller, ControllerFile, one_line};
use crate::fmu::Kind;
use crate::model_exchange::Method;
use crate::signal::Signal;
use crate::simulate::Setup;
use crate::variables::StartValue;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::Path;
use toml::Spanned;

/// Sorts `A2` before `A10`: the name with its trailing number as a number.
pub(super) fn natural_key(name: &str) -> (String, u64) {
    let digits = name.len() - name.trim_end_matches(|c: char| c.is_ascii_digit()).len();
    let (stem, number) = name.split_at(name.len() - digits);
    (stem.to_owned(), number.parse().unwrap_or(0))
}

/// `line L, column C` (both 1-based) of a byte offset.
fn position(text: &str, offset: usize) -> String {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rfind('\n').map_or(before.len(), |i| before.len() - i - 1) + 1;
    format!("line {line}, column {column}")
}

/// Longest name accepted for a scenario, a constraint, a plant variant or a signal, in
/// bytes: names go into file names, plots and every row of `result.json`.
pub const MAX_NAME_BYTES: usize = 200;

/// Refuses a name that is too long or holds control characters.
fn check_name(what: &str, name: &str) -> Result<(), String> {
    if name.len() > MAX_NAME_BYTES {
        let head: String = name.chars().take(40).collect();
        return Err(format!(
            "{what} \"{}...\" is {} bytes long; names have at most {MAX_NAME_BYTES}",
            head.escape_debug(),
            name.len()
        ));
    }
    if name.chars().any(char::is_control) {
        return Err(format!(
            "{what} \"{}\" holds a control character",
            name.escape_debug()
        ));
    }
    Ok(())
}

impl Problem {
    /// Reads and validates `path`. Errors start with the file name.
    pub fn load(path: &Path) -> Result<Problem, ProblemError> {
        let text = crate::files::read_text(path).map_err(ProblemError::Read)?;
        Self::from_text(path, &text)
    }

    /// Validates `text` as the content of `path` (relative paths in it are taken from
    /// `path`'s folder). Errors start with the file name.
    pub fn from_text(path: &Path, text: &str) -> Result<Problem, ProblemError> {
        parse(path, text).map_err(|reason| ProblemError::Invalid {
            path: path.to_path_buf(),
            reason,
        })
    }
}

/// The position in the file of a key's value, for messages.
type At<'t> = dyn Fn(&Spanned<String>) -> String + 't;

fn parse(path: &Path, text: &str) -> Result<Problem, String> {
    let file: ProblemFile = toml::from_str(text).map_err(|e| one_line(&e.to_string()))?;
    let base = path.parent().unwrap_or(Path::new("."));
    let at = |s: &Spanned<String>| position(text, s.span().start);
    let (controller, mut space) = controller(&file, &at)?;
    design_parameters(&file, &mut space)?;
    let variants = variants(&file)?;
    let scenarios = scenarios(&file, &controller, base, &at)?;
    let objective = objective(&file, &scenarios)?;
    options(&file)?;
    let lti = lti_constraints(&file, &controller)?;
    let objective_scale = file.objective.as_ref().and_then(|o| o.scale).unwrap_or(1.0);
    if !(objective_scale > 0.0 && objective_scale.is_finite()) {
        return Err(format!("objective.scale must be positive, not {objective_scale}"));
    }
    if let Some(Objective::Output { variants: used, .. }) = &objective
        && let Some(v) = used.iter().find(|v| !variants.contains_key(*v))
    {
        return Err(format!("objective: no plant variant '{v}'"));
    }
    if scenarios.is_empty() && lti.is_empty() {
        return Err(
            "nothing to design for: no [[scenario]] and no [[abscissa]], [[hinf]], [[h2]] or [[variance]]"
                .into(),
        );
    }
    let mut lti_names = std::collections::HashSet::new();
    for k in &lti {
        check_name(k.kind.label(), &k.name)?;
        if !lti_names.insert(k.name.as_str()) {
            return Err(format!("{} '{}': the name is used twice", k.kind.label(), k.name));
        }
        if let Some(v) = k.variants.iter().find(|v| !variants.contains_key(*v)) {
            return Err(format!("{} '{}': no plant variant '{v}'", k.kind.label(), k.name));
        }
    }
    let sweep = file.sweep.as_ref().map(|s| Sweep::new(s, &lti)).transpose()?;
    if let Some(wc) = &file.worst_case {
        let designed: Vec<String> = file.plant.design.keys().cloned().collect();
        let output = matches!(objective, Some(Objective::Output { .. }));
        wc.check(&designed, file.controller.is_some(), output)?;
    }
    let rows = exact_rows(&file, &space, base)?;
    Ok(Problem {
        path: path.to_path_buf(),
        fmu: base.join(&file.plant.fmu),
        sha256: Sha256::digest(text.as_bytes())
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect(),
        source: text.to_owned(),
        controller,
        space,
        scenarios,
        objective,
        objective_scale,
        lti,
        variants,
        frozen_states: file.plant.frozen_states,
        linearized: file.plant.linearized,
        interface: InterfaceRequest {
            interface: file.plant.interface.map(|i| match i {
                InterfaceName::Cs => Kind::CoSimulation,
                InterfaceName::Me => Kind::ModelExchange,
            }),
            solver: file.plant.solver.unwrap_or(Method::Tsit45),
            tolerance: file.plant.tolerance,
            time_base: file.plant.time_base,
        },
        options: file.options,
        sweep,
        worst_case: file.worst_case,
        linear_constraints: rows.linear_constraints,
        l1_constraints: rows.l1_constraints,
        fault_rows: rows.fault_rows,
        fault_budgets: rows.fault_budgets,
        derived: None,
    })
}

/// `[controller]`: the controller and the design space of its gains.
fn controller(file: &ProblemFile, at: &At) -> Result<(Controller, DesignSpace), String> {
    let none = ControllerFile::default();
    let c = file.controller.as_ref().unwrap_or(&none);
    if !c.reference.is_empty() {
        return Err(
            "controller.reference: references belong to the scenarios ([[scenario]] references)".into(),
        );
    }
    let controller = match &file.controller {
        Some(c) => Controller::new(c).map_err(|e| format!("controller: {e}"))?,
        None => Controller::none(),
    };
    let mut space = DesignSpace::all_gains(&controller);
    for name in &c.fixed {
        space
            .fix(name.get_ref())
            .map_err(|e| format!("{}: controller.fixed: {e}", at(name)))?;
    }
    // Whole matrices first, so that the bounds of single entries override theirs.
    let (matrices, entries): (Vec<_>, Vec<_>) = c.bounds.iter().partition(|(name, _)| !name.contains('['));
    for (name, [lo, hi]) in matrices.into_iter().chain(entries) {
        space
            .bound(name, *lo, *hi)
            .map_err(|e| format!("controller.bounds.\"{name}\": {e}"))?;
    }
    space
        .check_start(&controller)
        .map_err(|e| format!("controller: {e}"))?;
    Ok((controller, space))
}

/// `plant.design`: the designed FMU parameters, in natural order, added to the space.
fn design_parameters(file: &ProblemFile, space: &mut DesignSpace) -> Result<(), String> {
    let mut designed: Vec<(&String, &[f64; 2])> = file.plant.design.iter().collect();
    designed.sort_by_key(|(name, _)| natural_key(name));
    for (name, [lo, hi]) in designed {
        let start = match file.plant.start_values.get(name) {
            Some(ParameterValue::Number(v)) => *v,
            Some(other) => {
                return Err(format!(
                    "plant.design.{name}: its start value {other:?} in plant.start_values is not a number"
                ));
            }
            None => {
                return Err(format!(
                    "plant.design.{name}: give its start value in plant.start_values"
                ));
            }
        };
        space
            .add_parameter(name, start, *lo, *hi)
            .map_err(|e| format!("plant.design.{name}: {e}"))?;
    }
    Ok(())
}

/// A map of start values as the FMU takes them.
fn values(m: &BTreeMap<String, ParameterValue>) -> Vec<StartValue> {
    m.iter()
        .map(|(k, v)| StartValue {
            name: k.clone(),
            value: v.to_string(),
        })
        .collect()
}

/// `plant.variants` (and `plant.linearized`): the start values of every variant,
/// `"nominal"` the plant's own.
fn variants(file: &ProblemFile) -> Result<BTreeMap<String, Vec<StartValue>>, String> {
    for v in &file.plant.linearized {
        if v != "nominal" && !file.plant.variants.contains_key(v) {
            return Err(format!("plant.linearized: no plant variant '{v}'"));
        }
    }
    for name in file.plant.variants.keys() {
        check_name("plant variant", name)?;
    }
    let mut variants = BTreeMap::from([("nominal".to_owned(), values(&file.plant.start_values))]);
    for (name, v) in &file.plant.variants {
        let mut all = values(&file.plant.start_values);
        all.extend(values(v));
        variants.insert(name.clone(), all);
    }
    Ok(variants)
}

/// `[[scenario]]`: each with its variant's start values, signals and envelopes.
fn scenarios(
    file: &ProblemFile,
    controller: &Controller,
    base: &Path,
    at: &At,
) -> Result<Vec<Scenario>, String> {
    let mut scenarios = Vec::new();
    let mut scenario_names = std::collections::HashSet::new();
    for (i, s) in file.scenarios.iter().enumerate() {
        check_name(&format!("scenario {}: name", i + 1), &s.name)?;
        let key = format!("scenario {} ('{}')", i + 1, s.name);
        if !scenario_names.insert(s.name.as_str()) {
            return Err(format!("{key}: the name is used twice"));
        }
        let variant = s
            .variant
            .as_ref()
            .map_or("nominal".to_owned(), |v| v.get_ref().clone());
        let mut start_values = values(&file.plant.start_values);
        match (file.plant.variants.get(&variant), &s.variant) {
            (Some(v), _) => start_values.extend(values(v)),
            (None, Some(v)) if variant != "nominal" => {
                return Err(format!("{}: {key}: no plant variant '{variant}'", at(v)));
            }
            _ => {}
        }
        let setup = Setup {
            start_time: 0.0,
            stop_time: s.stop_time,
            step: s.step,
            start_values,
        };
        setup.grid().map_err(|e| format!("{key}: {e}"))?;
        let mut references = vec![Signal::step(0.0); controller.regulated.len()];
        for (z, spec) in &s.references {
            let i = controller
                .regulated_index(z)
                .map_err(|e| format!("{key}: references: {e}"))?;
            references[i] = spec
                .resolve(base)
                .map_err(|e| format!("{key}: references.{z}: {e}"))?;
        }
        let inputs = s
            .inputs
            .iter()
            .map(|(u, spec)| {
                Ok((
                    u.clone(),
                    spec.resolve(base)
                        .map_err(|e| format!("{key}: inputs.{u}: {e}"))?,
                ))
            })
            .collect::<Result<Vec<_>, String>>()?;
        let mut envelopes = Vec::new();
        for e in &s.envelopes {
            let raw = e.signal.get_ref();
            check_name("envelope signal", raw).map_err(|why| format!("{}: {key}: {why}", at(&e.signal)))?;
            let signal = SignalRef::parse(raw);
            if signal.rate && !controller.controls.contains(&signal.column) {
                return Err(format!(
                    "{}: {key}: rate() applies to controls, and '{}' is not one",
                    at(&e.signal),
                    signal.column
                ));
            }
            let scaled = |pts: &[[f64; 2]], what: &str| -> Result<Vec<(f64, f64)>, String> {
                let v: Vec<(f64, f64)> = pts.iter().map(|[t, b]| (*t, b * e.scale)).collect();
                if v.windows(2).any(|w| w[1].0 <= w[0].0) || v.iter().any(|p| p.0.is_nan() || p.1.is_nan()) {
                    return Err(format!(
                        "{}: {key}: envelope {what} times must increase",
                        at(&e.signal)
                    ));
                }
                Ok(v)
            };
            let env = Envelope {
                name: format!("{}/{raw}", s.name),
                signal,
                hard: e.hard,
                upper: scaled(&e.upper, "upper")?,
                lower: scaled(&e.lower, "lower")?,
                scale: e.scale,
                unit: e.unit.clone().or_else(|| {
                    let degree = std::f64::consts::PI / 180.0;
                    ((e.scale - degree).abs() <= 1e-9 * degree).then(|| "deg".to_owned())
                }),
            };
            if env.upper.is_empty() && env.lower.is_empty() {
                return Err(format!(
                    "{}: {key}: envelope on '{raw}' has neither upper nor lower bounds",
                    at(&e.signal)
                ));
            }
            envelopes.push(env);
        }
        let linearized = file.plant.linearized.contains(&variant);
        scenarios.push(Scenario {
            name: s.name.clone(),
            variant,
            setup,
            references,
            inputs,
            envelopes,
            linearized,
        });
    }
    Ok(scenarios)
}

/// `[objective]`: a response of a scenario, or a weighted sum of FMU outputs.
fn objective(file: &ProblemFile, scenarios: &[Scenario]) -> Result<Option<Objective>, String> {
    Ok(match &file.objective {
        None => None,
        Some(ObjectiveSpec {
            scenario: None,
            signal: None,
            kind: None,
            output: Some(output),
            variant,
            variants: listed,
            ..
        }) => {
            let terms: Vec<(String, f64)> = match output {
                OutputSpec::One(name) => vec![(name.clone(), 1.0)],
                OutputSpec::Weighted(m) => m.iter().map(|(k, v)| (k.clone(), *v)).collect(),
            };
            if terms.is_empty() || terms.iter().any(|(_, w)| !w.is_finite()) {
                return Err("objective.output: give at least one output, with finite weights".into());
            }
            let variants = match (variant, listed) {
                (Some(_), Some(_)) => return Err("objective: give variant or variants, not both".into()),
                (_, Some(v)) if v.is_empty() => return Err("objective.variants is empty".into()),
                (_, Some(v)) => v.clone(),
                (Some(v), None) => vec![v.clone()],
                (None, None) => vec!["nominal".into()],
            };
            Some(Objective::Output { terms, variants })
        }
        Some(ObjectiveSpec {
            scenario: Some(scenario),
            signal: Some(signal),
            kind: Some(kind),
            output: None,
            variant: None,
            variants: None,
            ..
        }) => {
            let scenario = scenarios
                .iter()
                .position(|s| &s.name == scenario)
                .ok_or_else(|| format!("objective: no scenario '{scenario}'"))?;
            let signal = SignalRef::parse(signal);
            Some(Objective::Response {
                scenario,
                signal,
                kind: *kind,
            })
        }
        Some(_) => {
            return Err(
                "objective: give scenario, signal and kind (a response), or output (and variant)".into(),
            );
        }
    })
}

/// `[options]`: the factors of Algorithm 1 in range, at least one stage.
fn options(file: &ProblemFile) -> Result<(), String> {
    let o = &file.options;
    if !(o.beta > 0.0 && o.beta < 1.0 && o.gamma > 0.0 && o.gamma < 1.0 && o.mu > 0.0 && o.delta > 0.0) {
        return Err("options: need 0 < beta < 1, 0 < gamma < 1, mu > 0, delta > 0".into());
    }
    if o.stages.is_empty() {
        return Err("options.stages is empty".into());
    }
    if let Some(t) = o.target_violation.filter(|t| !(t.is_finite() && *t >= 0.0)) {
        return Err(format!(
            "options.target_violation is {t}; it must be a number >= 0"
        ));
    }
    if let Some(s) = o.initial_step.filter(|s| !(s.is_finite() && *s > 0.0)) {
        return Err(format!("options.initial_step is {s}; it must be a number > 0"));
    }
    Ok(())
}

/// `[[abscissa]]`, `[[hinf]]`, `[[h2]]`, `[[variance]]`, in that order.
fn lti_constraints(file: &ProblemFile, controller: &Controller) -> Result<Vec<LtiConstraint>, String> {
    let mut lti = Vec::new();
    for (i, spec) in file.abscissa.iter().enumerate() {
        lti.push(LtiConstraint::abscissa(spec, i)?);
    }
    for (table, specs) in [
        ("hinf", &file.hinf),
        ("h2", &file.h2),
        ("variance", &file.variance),
    ] {
        for (i, spec) in specs.iter().enumerate() {
            lti.push(LtiConstraint::norm(spec, table, i, controller)?);
        }
    }
    Ok(lti)
}

/// The exact rows of a problem.
struct ExactRows {
    linear_constraints: Vec<LinearConstraint>,
    l1_constraints: Vec<L1Constraint>,
    fault_rows: Vec<LinearConstraint>,
    fault_budgets: Vec<L1Constraint>,
}

/// The exact rows: `[[linear_constraint]]` rows and `[[l1_constraint]]` budgets, those
/// over the `[worst_case]` parameters apart (the fault set).
fn exact_rows(file: &ProblemFile, space: &DesignSpace, base: &Path) -> Result<ExactRows, String> {
    // Rows over worst-case parameters belong to the fault searches, which check them.
    let faults: Vec<&str> = file
        .worst_case
        .iter()
        .flat_map(|wc| wc.parameters.keys().map(String::as_str))
        .collect();
    let names: Vec<&str> = space.vars.iter().map(|v| v.name.as_str()).collect();
    let (fault_rows, design_rows): (Vec<_>, Vec<_>) = file
        .linear_constraints
        .iter()
        .cloned()
        .partition(|s| !faults.is_empty() && s.only_in(&faults));
    let fault_rows = resolve(&fault_rows, &faults)?;
    let linear_constraints = resolve(&design_rows, &names)?;
    let budgets = (file.l1_constraints.iter().enumerate())
        .map(|(i, spec)| spec.load(i, base))
        .collect::<Result<Vec<_>, String>>()?;
    let (fault_budgets, design_budgets): (Vec<_>, Vec<_>) =
        (budgets.into_iter()).partition(|b| !faults.is_empty() && b.only_in(&faults));
    let resolve_all = |budgets: &[l1_constraint::L1Rows], names: &[&str]| {
        budgets
            .iter()
            .map(|b| b.resolve(names))
            .collect::<Result<Vec<_>, String>>()
    };
    let fault_budgets = resolve_all(&fault_budgets, &faults)?;
    let l1_constraints = resolve_all(&design_budgets, &names)?;
    Ok(ExactRows {
        linear_constraints,
        l1_constraints,
        fault_rows,
        fault_budgets,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::settings::Trust;

    const OK: &str = r#"
[plant]
fmu = "lag.fmu"
start_values = { k = 1.0 }
variants = { slow = { tau = 2.0 } }
linearized = ["slow"]

[controller]
controls = ["u"]
regulated = ["y"]
measured = ["y"]
ki = [[1.0]]
kx = [[0.0]]
fixed = ["kx[1,1]"]
bounds = { "ki[1,1]" = [0.0, 10.0] }

[[scenario]]
name = "step"
variant = "slow"
stop_time = 4.0
step = 0.05
references = { y = { kind = "step", amplitude = 1.0 } }

[[scenario.envelope]]
signal = "y"
upper = [[0.0, 1.1]]
lower = [[2.0, 0.9]]
scale = 2.0

[[scenario.envelope]]
signal = "rate(u)"
hard = true
upper = [[0.0, 5.0]]
"#;

    fn parse(text: &str) -> Result<Problem, String> {
        super::parse(Path::new("dir/p.toml"), text)
    }

    #[test]
    fn a_complete_problem_parses() {
        let p = parse(OK).unwrap();
        assert_eq!(p.fmu, Path::new("dir/lag.fmu"));
        assert_eq!(p.space.names(), ["ki[1,1]"]);
        let s = &p.scenarios[0];
        assert_eq!(s.variant, "slow");
        assert!(s.linearized);
        assert_eq!(s.setup.start_values.len(), 2);
        let e = &s.envelopes[0];
        assert_eq!(
            (e.upper_at(1.0), e.lower_at(1.0), e.lower_at(2.5)),
            (2.2, f64::NEG_INFINITY, 1.8)
        );
        assert!(s.envelopes[1].signal.rate && s.envelopes[1].hard);
        assert_eq!(p.sha256.len(), 64);
    }

    #[test]
    fn start_values_of_every_type_reach_the_scenarios_as_written() {
        let typed = OK.replace(
            "variants = { slow = { tau = 2.0 } }",
            "variants = { slow = { tau = 2.0, mode = \"Double\", enable = false, n = 3 } }",
        );
        assert_ne!(typed, OK);
        let p = parse(&typed).unwrap();
        let values: Vec<(&str, &str)> = p.scenarios[0]
            .setup
            .start_values
            .iter()
            .map(|v| (v.name.as_str(), v.value.as_str()))
            .collect();
        for pair in [("tau", "2"), ("mode", "Double"), ("enable", "false"), ("n", "3")] {
            assert!(values.contains(&pair), "{pair:?} in {values:?}");
        }
        let designed = typed
            .replace(
                "linearized = [\"slow\"]",
                "linearized = [\"slow\"]\ndesign = { mode = [0.0, 1.0] }",
            )
            .replace(
                "start_values = { k = 1.0 }",
                "start_values = { k = 1.0, mode = \"Double\" }",
            );
        let e = parse(&designed).unwrap_err();
        assert!(
            e.contains("plant.design.mode") && e.contains("not a number"),
            "{e}"
        );
    }

    #[test]
    fn frequency_constraints_are_validated_with_the_problem() {
        let extra = "\n[[abscissa]]\nbound = -0.5\nhard = true\nvariants = [\"nominal\", \"slow\"]\n\n[[hinf]]\nname = \"robust\"\nloop = \"input\"\ntransfer = \"T\"\nband = [10.0, inf]\nbound = 0.5\n";
        let p = parse(&format!("{OK}{extra}")).unwrap();
        assert_eq!(p.lti.len(), 2);
        assert_eq!(
            (p.lti[0].name.as_str(), p.lti[0].variants.len()),
            ("abscissa 1", 2)
        );
        assert_eq!(
            p.variants["slow"].len(),
            2,
            "the plant's start values and the variant's"
        );
        let twice = format!("{OK}{extra}\n[[h2]]\nname = \"robust\"\nfrom = [\"u\"]\nto = [\"y\"]\n");
        assert!(
            parse(&twice)
                .unwrap_err()
                .contains("h2 'robust': the name is used twice")
        );
        let unknown = extra.replace("\"slow\"", "\"fast\"");
        assert!(
            parse(&format!("{OK}{unknown}"))
                .unwrap_err()
                .contains("no plant variant 'fast'")
        );
        let only = format!("{}{extra}", &OK[..OK.find("[[scenario]]").unwrap()]);
        assert!(
            parse(&only).unwrap().scenarios.is_empty(),
            "constraints alone make a problem"
        );
        let none = &OK[..OK.find("[[scenario]]").unwrap()];
        assert!(parse(none).unwrap_err().contains("nothing to design for"));
    }

    #[test]
    fn errors_name_the_key_and_line() {
        let e = parse(&OK.replace("variant = \"slow\"", "variant = \"fast\"")).unwrap_err();
        assert!(
            e.contains("line 19, column 11") && e.contains("no plant variant 'fast'"),
            "{e}"
        );
        let e = parse(&OK.replace("signal = \"rate(u)\"", "signal = \"rate(y)\"")).unwrap_err();
        assert!(
            e.contains("line 31") && e.contains("rate() applies to controls"),
            "{e}"
        );
        let e = parse(&OK.replace("\"ki[1,1]\" = [0.0, 10.0]", "\"ki[1,2]\" = [0.0, 10.0]")).unwrap_err();
        assert!(
            e.contains("controller.bounds.\"ki[1,2]\"") && e.contains("no design variable"),
            "{e}"
        );
        let e = parse(&OK.replace("stop_time = 4.0", "stop_tme = 4.0")).unwrap_err();
        assert!(e.contains("line") && e.contains("stop_tme"), "{e}");
        let e = parse(&OK.replace("[0.0, 10.0]", "[2.0, 10.0]")).unwrap_err();
        assert!(e.contains("outside its bounds"), "{e}");
    }

    #[test]
    fn a_matrix_bound_covers_its_free_entries_and_an_entry_bound_overrides_it() {
        let bounded = |bounds: &str| {
            let p = parse(&OK.replace("bounds = { \"ki[1,1]\" = [0.0, 10.0] }", bounds))?;
            let v = &p.space.vars[0];
            Ok::<_, String>((v.name.clone(), v.lower, v.upper))
        };
        let ki = |lo: f64, hi: f64| Ok(("ki[1,1]".to_string(), lo, hi));
        assert_eq!(bounded("bounds = { ki = [-1.0, 5.0] }"), ki(-1.0, 5.0));
        assert_eq!(
            bounded("bounds = { \"ki[1,1]\" = [0.0, 10.0], ki = [-1.0, 5.0] }"),
            ki(0.0, 10.0)
        );
        // kx's one entry is fixed: no free entry to bound.
        let e = bounded("bounds = { kx = [-1.0, 1.0] }").unwrap_err();
        assert!(
            e.contains("controller.bounds.\"kx\"") && e.contains("no design variable 'kx'"),
            "{e}"
        );
    }

    #[test]
    fn the_trust_options_are_read_and_checked() {
        let options = |lines: &str| parse(&format!("{OK}\n[options]\n{lines}\n"));
        let o = options("trust = \"ratio\"\ninitial_step = 0.3\ntarget_violation = 2e-4")
            .unwrap()
            .options;
        assert_eq!(
            (o.trust, o.initial_step, o.target_violation),
            (Trust::Ratio, Some(0.3), Some(2e-4))
        );
        let e = options("target_violation = -1.0").unwrap_err();
        assert!(e.contains("options.target_violation is -1"), "{e}");
        let e = options("initial_step = 0.0").unwrap_err();
        assert!(e.contains("options.initial_step is 0"), "{e}");
        let e = options("trust = \"double\"").unwrap_err();
        assert!(
            e.contains("unknown variant `double`") && e.contains("line"),
            "{e}"
        );
    }
}
