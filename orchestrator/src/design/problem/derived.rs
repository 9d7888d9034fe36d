//! Problems derived from a validated problem: a cell of its `[sweep]` (the swept bounds
//! set), and for the worst-case search of seed 000 the search of a design's worst fault
//! (the fault parameters designed, `-Gamma` minimized, the `[worst_case.limits]` hard
//! envelopes of one short scenario) and the design against a finite set of faults (each
//! a plant variant `worst<k>`, their largest `Gamma` minimized). Each is what the
//! problem file would give with those sections written into it; an isolated worker or
//! an MPI rank derives the same problem from the file and the [`Derived`] recipe.

use super::error::ProblemError;
use super::l1_constraint::L1Constraint;
use super::linear_constraint::LinearConstraint;
use super::schema::ParameterValue;
use super::space::DesignSpace;
use super::validated::{Derived, Envelope, Objective, Problem, Scenario, SignalRef};
use super::worst_case::WorstCase;
use crate::controller::Controller;
use crate::simulate::Setup;
use crate::variables::StartValue;

/// The problem `how` derives from `base` (the problem of a file with a `[sweep]` for a
/// cell, with a `[worst_case]` otherwise).
pub fn derive(base: &Problem, how: &Derived) -> Result<Problem, ProblemError> {
    let missing = |name: &str| ProblemError::Change(format!("a derived problem needs a [{name}] section"));
    let worst_case = || base.worst_case.as_ref().ok_or_else(|| missing("worst_case"));
    match how {
        Derived::Cell(cell) => {
            let sweep = base.sweep.as_ref().ok_or_else(|| missing("sweep"))?;
            let mut p = base.clone();
            sweep.apply(&mut p.lti, cell);
            p.derived = Some(how.clone());
            Ok(p)
        }
        Derived::Search { design } => {
            search_problem(base, worst_case()?, design).map_err(ProblemError::Change)
        }
        Derived::Design { faults } => {
            design_problem(base, worst_case()?, faults).map_err(ProblemError::Change)
        }
    }
}

/// A number as a start value, as the problem file gives it.
fn start_value(name: &str, value: f64) -> StartValue {
    StartValue {
        name: name.to_owned(),
        value: ParameterValue::Number(value).to_string(),
    }
}

/// `list` (sorted by name, as `plant.start_values` is) with `values` set in it, kept
/// sorted.
fn set_sorted(list: &[StartValue], values: impl IntoIterator<Item = StartValue>) -> Vec<StartValue> {
    let mut out = list.to_vec();
    for v in values {
        match out.binary_search_by(|s| s.name.as_str().cmp(&v.name)) {
            Ok(i) => out[i] = v,
            Err(i) => out.insert(i, v),
        }
    }
    out
}

/// The derived problem's common part: no `[worst_case]`, no `[sweep]`, no exact rows
/// over faults, and the recipe.
fn stripped(base: &Problem, how: Derived) -> Problem {
    let mut p = base.clone();
    p.worst_case = None;
    p.sweep = None;
    p.fault_rows = vec![];
    p.fault_budgets = vec![];
    p.derived = Some(how);
    p
}

/// `row` over the fault parameters in `[worst_case]` order, placed in the order of
/// the search problem's variables.
fn reorder(row: &[f64], order: &[usize]) -> Vec<f64> {
    order.iter().map(|&k| row[k]).collect()
}

/// For each variable of the search problem `p`, its index in `worst_case.parameters` (the
/// search's order may differ).
pub fn fault_order(p: &Problem, wc: &WorstCase) -> Vec<usize> {
    let names: Vec<&String> = wc.parameters.keys().collect();
    (p.space.vars.iter())
        .map(|v| {
            names
                .iter()
                .position(|n| **n == v.name)
                .expect("the fault parameters are designed")
        })
        .collect()
}

/// The search of the worst fault of design `design`: the fault parameters designed
/// (from 0), `-Gamma` minimized, the fault set's rows and budgets exact and the limits
/// hard constraints on FMU outputs in a scenario of one step.
fn search_problem(base: &Problem, wc: &WorstCase, design: &[f64]) -> Result<Problem, String> {
    let Some(Objective::Output { terms, .. }) = &base.objective else {
        return Err("worst_case needs an output objective".into());
    };
    let mut p = stripped(
        base,
        Derived::Search {
            design: design.to_vec(),
        },
    );
    // The designed parameters fixed at `design`, the faults from 0.
    let fixed: Vec<StartValue> = (base.space.parameters(design))
        .map(|(n, v)| start_value(n, v))
        .chain(wc.parameters.keys().map(|n| start_value(n, 0.0)))
        .collect();
    let nominal = &base.variants["nominal"];
    let own = nominal.len();
    for (name, values) in p.variants.iter_mut() {
        let overrides = if name == "nominal" {
            &[][..]
        } else {
            &values[own..]
        };
        let mut all = set_sorted(nominal, fixed.iter().cloned());
        all.extend_from_slice(overrides);
        *values = all;
    }
    p.controller = Controller::none();
    p.space = DesignSpace::all_gains(&p.controller);
    let mut faults: Vec<(&String, &[f64; 2])> = wc.parameters.iter().collect();
    faults.sort_by_key(|(name, _)| super::validate::natural_key(name));
    for (name, [lo, hi]) in faults {
        p.space
            .add_parameter(name, 0.0, *lo, *hi)
            .map_err(|e| format!("worst_case.parameters.{name}: {e}"))?;
    }
    p.objective = Some(Objective::Output {
        terms: terms.iter().map(|(n, w)| (n.clone(), -w)).collect(),
        variants: vec!["nominal".into()],
    });
    p.lti = vec![];
    let envelopes = (wc.limits.iter())
        .map(|(name, [lo, hi])| Envelope {
            name: format!("limits/{name}"),
            signal: SignalRef::parse(name),
            hard: true,
            upper: vec![(0.0, *hi)],
            lower: vec![(0.0, *lo)],
            scale: 1.0,
            unit: None,
        })
        .collect();
    p.scenarios = vec![Scenario {
        name: "limits".into(),
        variant: "nominal".into(),
        setup: Setup {
            start_time: 0.0,
            stop_time: 0.01,
            step: 0.01,
            start_values: p.variants["nominal"].clone(),
        },
        references: vec![],
        inputs: vec![],
        envelopes,
        linearized: base.linearized.iter().any(|v| v == "nominal"),
    }];
    if let Some(n) = wc.iterations {
        p.options.max_iterations = n;
    }
    let order = fault_order(&p, wc);
    p.linear_constraints = (base.fault_rows.iter())
        .map(|r| LinearConstraint {
            a: reorder(&r.a, &order),
            ..r.clone()
        })
        .collect();
    p.l1_constraints = (base.fault_budgets.iter())
        .map(|b| L1Constraint {
            rows: b.rows.iter().map(|a| reorder(a, &order)).collect(),
            ..b.clone()
        })
        .collect();
    Ok(p)
}

/// The design against `faults`: each a plant variant `worst<k>` (the plant's start
/// values with the fault's parameters), the objective their largest value, the design
/// variables' rows and budgets those of the problem.
fn design_problem(base: &Problem, wc: &WorstCase, faults: &[Vec<f64>]) -> Result<Problem, String> {
    let Some(Objective::Output { terms, .. }) = &base.objective else {
        return Err("worst_case needs an output objective".into());
    };
    let mut p = stripped(
        base,
        Derived::Design {
            faults: faults.to_vec(),
        },
    );
    let nominal = base.variants["nominal"].clone();
    let mut names = Vec::new();
    for (k, f) in faults.iter().enumerate() {
        let name = format!("worst{}", k + 1);
        let mut values = nominal.clone();
        values.extend(wc.parameters.keys().zip(f).map(|(n, v)| start_value(n, *v)));
        p.variants.insert(name.clone(), values);
        names.push(name);
    }
    p.objective = Some(Objective::Output {
        terms: terms.clone(),
        variants: names,
    });
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    const BASE: &str = r#"
[plant]
fmu = "plant.fmu"
start_values = { a = 2.0, xi = 0.5, z = "text" }
design = { xi = [-1.0, 1.0] }
variants = { heavy = { a = 3.0 } }

[objective]
output = { gamma = 1.0, eta = 0.5 }
scale = 2.0

[[scenario]]
name = "slew"
variant = "heavy"
stop_time = 1.0
step = 0.1
[[scenario.envelope]]
signal = "y"
upper = [[0.0, 5.0]]

[worst_case]
parameters = { d10 = [-1.0, 1.0], d2 = [-0.5, 0.5] }
limits = { y = [-4.0, 4.0] }
iterations = 7

[[linear_constraint]]
terms = { d2 = 1.0, d10 = -1.0 }
upper = 0.9

[[linear_constraint]]
terms = { xi = 1.0 }
upper = 0.8
"#;

    fn problem(text: &str) -> Problem {
        Problem::from_text(Path::new("dir/p.toml"), text).unwrap()
    }

    /// The parts of a problem that decide what is simulated and solved.
    fn essence(p: &Problem) -> String {
        format!(
            "{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{}",
            p.space.vars,
            p.scenarios,
            p.variants,
            p.objective,
            p.lti.len(),
            p.linear_constraints,
            p.l1_constraints,
            p.options,
            p.objective_scale
        )
    }

    #[test]
    fn the_fault_search_is_the_problem_its_sections_would_write() {
        let base = problem(BASE);
        let p = derive(&base, &Derived::Search { design: vec![0.25] }).unwrap();
        let written = problem(
            r#"
[plant]
fmu = "plant.fmu"
start_values = { a = 2.0, xi = 0.25, z = "text", d10 = 0.0, d2 = 0.0 }
design = { d10 = [-1.0, 1.0], d2 = [-0.5, 0.5] }
variants = { heavy = { a = 3.0 } }

[objective]
output = { gamma = -1.0, eta = -0.5 }
scale = 2.0

[options]
max_iterations = 7

[[scenario]]
name = "limits"
stop_time = 0.01
step = 0.01
[[scenario.envelope]]
signal = "y"
hard = true
lower = [[0.0, -4.0]]
upper = [[0.0, 4.0]]

[[linear_constraint]]
terms = { d2 = 1.0, d10 = -1.0 }
upper = 0.9
"#,
        );
        assert_eq!(essence(&p), essence(&written));
        // The search's variables are in natural order (d2 before d10); the rows follow.
        assert_eq!(p.space.names(), ["d2", "d10"]);
        assert_eq!(p.linear_constraints[0].a, [1.0, -1.0]);
        assert_eq!(
            (p.sha256.as_str(), p.derived.is_some()),
            (base.sha256.as_str(), true)
        );
    }

    #[test]
    fn the_design_against_faults_is_the_problem_its_sections_would_write() {
        let base = problem(BASE);
        let faults = vec![vec![0.5, -0.25], vec![-1.0, 0.5]];
        let p = derive(&base, &Derived::Design { faults }).unwrap();
        let written = problem(
            r#"
[plant]
fmu = "plant.fmu"
start_values = { a = 2.0, xi = 0.5, z = "text" }
design = { xi = [-1.0, 1.0] }
variants = { heavy = { a = 3.0 }, worst1 = { d10 = 0.5, d2 = -0.25 }, worst2 = { d10 = -1.0, d2 = 0.5 } }

[objective]
output = { gamma = 1.0, eta = 0.5 }
variants = ["worst1", "worst2"]
scale = 2.0

[[scenario]]
name = "slew"
variant = "heavy"
stop_time = 1.0
step = 0.1
[[scenario.envelope]]
signal = "y"
upper = [[0.0, 5.0]]

[[linear_constraint]]
terms = { xi = 1.0 }
upper = 0.8
"#,
        );
        assert_eq!(essence(&p), essence(&written));
        assert!(p.worst_case.is_none() && p.fault_rows.is_empty());
    }

    #[test]
    fn a_problem_without_a_worst_case_derives_nothing() {
        let text = BASE.replace("[worst_case]", "[unused]");
        let cut = &text[..text.find("[unused]").unwrap()];
        let err = derive(&problem(cut), &Derived::Search { design: vec![0.0] })
            .unwrap_err()
            .to_string();
        assert!(err.contains("[worst_case]"), "{err}");
    }
}
