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
