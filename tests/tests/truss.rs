//! The DRAPER I truss FMU against seed 001: the open-loop output response under the
//! unit white-noise disturbances at node 1, through the FMU's linearization and the
//! design loop's variance computation.

use fmusyn_tests::fmu;
use orchestrator::design::{Evaluator, Problem};
use orchestrator::fmu::Fmu;

/// Open loop (static output feedback with zero gains on the six colocated rate sensors),
/// all areas equal to `area`.
fn open_loop(area: f64) -> String {
    let areas: Vec<String> = (1..=12).map(|i| format!("A{i} = {area}")).collect();
    format!(
        r#"
[plant]
fmu = "{}"
start_values = {{ {} }}

[controller]
controls = ["u7", "u8", "u9", "u10", "u11", "u12"]
measured = ["rate7", "rate8", "rate9", "rate10", "rate11", "rate12"]
kx = {:?}

[[variance]]
name = "line of sight"
from = ["w1", "w2"]
to = ["los_x", "los_y"]
bound = 1e-5
"#,
        fmu("Truss").display(),
        areas.join(", "),
        vec![vec![0.0; 6]; 6]
    )
}

fn response(area: f64) -> f64 {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("open.toml");
    std::fs::write(&path, open_loop(area)).unwrap();
    let problem = Problem::load(&path).unwrap();
    let fmu = Fmu::open(&problem.fmu).unwrap();
    let ev = Evaluator::new(&problem, &fmu).unwrap();
    let point = ev.evaluate(&problem.space.get(&problem.controller)).unwrap();
    point.lti[0].measure
}

#[test]
fn open_loop_output_response_reproduces_the_seed() {
    // Seed 001, section 5.2: E[y_d' y_d] with K = 0 and all areas equal.
    let mut at = Vec::new();
    for (area, seed) in [(120.0, 2.067e-5), (90.0, 3.674e-5), (60.0, 8.266e-5)] {
        let e = response(area);
        eprintln!("A = {area} in^2: E[y_d' y_d] = {e:.5e} (seed {seed:.3e})");
        // The seed prints four digits: agree to half a unit in the last one.
        assert!(
            (e - seed).abs() <= 0.5e-3 * seed * 1.0001,
            "A = {area}: {e:e} vs {seed:e}"
        );
        at.push(e);
    }
    // Mass and stiffness both scale with A (no nonstructural mass), so the response
    // scales with 1/A^2.
    for (e, area) in at.iter().zip([120.0f64, 90.0, 60.0]) {
        let scaled = e * (area / 120.0).powi(2);
        assert!((scaled - at[0]).abs() < 1e-8 * at[0], "{scaled:e} vs {:e}", at[0]);
    }
}

/// The bundled H = G^T problem, pointed at the FMU the tests built.
fn gt_problem(dir: &std::path::Path) -> std::path::PathBuf {
    let text = std::fs::read_to_string(fmusyn_tests::workspace().join("models/truss/problems/gt.toml"))
        .unwrap()
        .replace("../../../target/fmu/Truss.fmu", fmu("Truss").to_str().unwrap());
    let path = dir.join("gt.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn gradients_with_respect_to_the_areas() {
    let dir = tempfile::tempdir().unwrap();
    let problem = Problem::load(&gt_problem(dir.path())).unwrap();
    let fmu = Fmu::open(&problem.fmu).unwrap();
    let ev = Evaluator::new(&problem, &fmu).unwrap();
    let kappa = problem.space.get(&problem.controller);
    let (point, pieces) = ev.linearize(&kappa).unwrap();
    let names = problem.space.names();
    // The weight objective (the last piece): d weight / d A_i = 0.1 lbf/in^3 * L_i, over
    // the objective scale of 1000 lbf; the gains do not change it.
    let objective = pieces.last().unwrap();
    let lengths = truss_lengths();
    for (j, name) in names.iter().enumerate() {
        let expect = match name.strip_prefix('A') {
            Some(i) => 0.1 * lengths[i.parse::<usize>().unwrap() - 1] / 1000.0,
            None => 0.0,
        };
        assert!(
            (objective.grad[j] - expect).abs() < 1e-9,
            "{name}: {} vs {expect}",
            objective.grad[j]
        );
    }
    // The variance constraints' area derivatives against central differences of their
    // values with a step 170 times larger. (Not the abscissa: at the uniform truss its
    // leading modes are a near-double pair, 31.394 and 31.395 rad/s open loop, where it is
    // not smooth.)
    let lti = ev.lti_pieces(&kappa).unwrap();
    for (i, value) in point.lti.iter().enumerate().filter(|(_, v)| v.kind == "variance") {
        for (j, name) in names.iter().enumerate().filter(|(_, n)| n.starts_with('A')) {
            let h = 1e-3 * kappa[j];
            let at = |s: f64| {
                let mut k = kappa.clone();
                k[j] += s * h;
                ev.evaluate(&k).unwrap().lti[i].violation
            };
            let fd = (at(1.0) - at(-1.0)) / (2.0 * h);
            let an = lti[i][0].grad[j];
            assert!(
                (fd - an).abs() < 1e-4 * an.abs().max(1e-6),
                "{} / {name}: {an} vs {fd}",
                value.name
            );
        }
    }
}

fn truss_lengths() -> Vec<f64> {
    // Member lengths from the data's coordinates, independently of the model crate.
    let text =
        std::fs::read_to_string(fmusyn_tests::workspace().join("models/truss/data/draper_i_truss.json"))
            .unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    (1..=12)
        .map(|e| {
            let ends = &v["elements"][e.to_string()];
            let node = |k: usize| {
                let id = ends[k].as_u64().unwrap().to_string();
                let p: Vec<f64> = v["nodes"][&id]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|c| c.as_f64().unwrap())
                    .collect();
                p
            };
            let (a, b) = (node(0), node(1));
            a.iter().zip(&b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt()
        })
        .collect()
}

#[test]
fn a_short_structural_design_run_lowers_the_weight_and_meets_every_constraint() {
    let dir = tempfile::tempdir().unwrap();
    let p = gt_problem(dir.path());
    fmusyn_tests::fmusyn_ok(
        dir.path(),
        &[
            "design",
            p.to_str().unwrap(),
            "--out",
            "out",
            "--max-iterations",
            "60",
            "--quiet",
        ],
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("out/result.json")).unwrap()).unwrap();
    assert_eq!(r["feasible"], true);
    assert_eq!(r["max_violation"], 0.0);
    let weight = r["f"].as_f64().unwrap() * 1000.0;
    assert!(weight < 0.7 * 11084.0, "weight {weight} lbf after 60 iterations");
    for c in r["constraints"].as_array().unwrap() {
        assert!(c["value"].as_f64().unwrap() <= 0.0, "{c}");
    }
    // The designed areas respect their lower bound.
    for (name, v) in r["design"].as_object().unwrap() {
        if name.starts_with('A') {
            assert!(v.as_f64().unwrap() >= 0.1, "{name} = {v}");
        }
    }
}
