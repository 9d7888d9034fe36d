//! The two problems of every round, built from the problem file: the search of a
//! design's worst fault (the fault parameters designed, `-Gamma` minimized) and the design
//! against a finite set of faults (each a plant variant, their largest `Gamma` minimized).
//! The exact rows and budgets come from the validated problem, not from the text.

use super::WorstCase;
use crate::design::l1_constraint::L1Constraint;
use crate::design::linear_constraint::LinearConstraint;
use crate::design::problem::{Objective, Problem};
use toml::{Table, Value};

fn table<'t>(t: &'t mut Table, key: &str) -> &'t mut Table {
    let entry = t.entry(key).or_insert_with(|| Value::Table(Table::new()));
    if !entry.is_table() {
        *entry = Value::Table(Table::new());
    }
    entry.as_table_mut().expect("a table")
}

fn numbers(pairs: impl IntoIterator<Item = (String, f64)>) -> Table {
    pairs.into_iter().map(|(k, v)| (k, Value::Float(v))).collect()
}

/// The problem file's text as a table, without its `[worst_case]`, `[sweep]` and exact
/// rows (each sub-problem gets its own rows from the validated problem).
fn source(base: &Problem) -> Result<Table, String> {
    let mut t: Table = toml::from_str(&base.source).map_err(|e| e.to_string())?;
    for key in ["worst_case", "sweep", "linear_constraint", "l1_constraint"] {
        t.remove(key);
    }
    Ok(t)
}

fn parse(base: &Problem, t: Table) -> Result<Problem, String> {
    let text = toml::to_string(&t).map_err(|e| e.to_string())?;
    let mut p = Problem::from_text(&base.path, &text)?;
    p.options = base.options.clone();
    p.sha256 = base.sha256.clone();
    Ok(p)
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

/// The search of the worst fault of design `kappa`: the fault parameters designed,
/// `-Gamma` minimized, the fault set's rows and budgets exact and the limits hard
/// constraints on FMU outputs.
pub fn search_problem(base: &Problem, wc: &WorstCase, kappa: &[f64]) -> Result<Problem, String> {
    let mut t = source(base)?;
    for key in ["scenario", "abscissa", "hinf", "h2", "variance"] {
        t.remove(key);
    }
    let plant = table(&mut t, "plant");
    let fixed = base.space.parameters(kappa).map(|(n, v)| (n.to_owned(), v));
    let faults = wc.parameters.keys().map(|n| (n.clone(), 0f64));
    let starts = table(plant, "start_values");
    starts.extend(numbers(fixed.chain(faults)));
    let design: Table = wc
        .parameters
        .iter()
        .map(|(n, [lo, hi])| {
            (
                n.clone(),
                Value::Array(vec![Value::Float(*lo), Value::Float(*hi)]),
            )
        })
        .collect();
    plant.insert("design".into(), Value::Table(design));
    let objective = table(&mut t, "objective");
    objective.remove("variants");
    objective.remove("variant");
    let output = match &base.objective {
        Some(Objective::Output { terms, .. }) => numbers(terms.iter().map(|(n, w)| (n.clone(), -w))),
        _ => return Err("worst_case needs an output objective".into()),
    };
    objective.insert("output".into(), Value::Table(output));
    let mut scenario = Table::new();
    scenario.insert("name".into(), Value::String("limits".into()));
    scenario.insert("stop_time".into(), Value::Float(0.01));
    scenario.insert("step".into(), Value::Float(0.01));
    let envelopes: Vec<Value> = wc
        .limits
        .iter()
        .map(|(name, [lo, hi])| {
            let mut e = Table::new();
            e.insert("signal".into(), Value::String(name.clone()));
            e.insert("hard".into(), Value::Boolean(true));
            let point = |v: f64| Value::Array(vec![Value::Array(vec![Value::Float(0.0), Value::Float(v)])]);
            e.insert("lower".into(), point(*lo));
            e.insert("upper".into(), point(*hi));
            Value::Table(e)
        })
        .collect();
    scenario.insert("envelope".into(), Value::Array(envelopes));
    t.insert("scenario".into(), Value::Array(vec![Value::Table(scenario)]));
    let mut p = parse(base, t)?;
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

/// The design against `faults`: each a plant variant `worst<k>`, the objective their
/// largest value, the design variables' rows and budgets those of the problem.
pub fn design_problem(base: &Problem, wc: &WorstCase, faults: &[Vec<f64>]) -> Result<Problem, String> {
    let mut t = source(base)?;
    let variants = table(table(&mut t, "plant"), "variants");
    let mut names = Vec::new();
    for (k, f) in faults.iter().enumerate() {
        let name = format!("worst{}", k + 1);
        variants.insert(
            name.clone(),
            Value::Table(numbers(wc.parameters.keys().cloned().zip(f.iter().copied()))),
        );
        names.push(Value::String(name));
    }
    let objective = table(&mut t, "objective");
    objective.remove("variant");
    objective.insert("variants".into(), Value::Array(names));
    let mut p = parse(base, t)?;
    p.linear_constraints = base.linear_constraints.clone();
    p.l1_constraints = base.l1_constraints.clone();
    Ok(p)
}
