//! Directional derivatives: the plants with analytic Jacobians (the launcher, the linear
//! truss) answer `fmi2GetDirectionalDerivative`, `linearize` uses it and agrees with
//! central differences, FMPy reads the same Jacobians through it, and an FMU without it
//! is linearized by differences.

use fmusyn_tests::{fmu, python, workspace};
use orchestrator::fmu::Fmu;
use orchestrator::linearize::{Jacobians, Linearization, linearize_with};
use orchestrator::simulate::Setup;
use orchestrator::variables::StartValue;
use std::process::Command;

fn setup(start: &[(&str, &str)]) -> Setup {
    Setup {
        start_time: 0.0,
        stop_time: 1.0,
        step: 0.01,
        start_values: (start.iter())
            .map(|(name, value)| StartValue {
                name: (*name).into(),
                value: (*value).into(),
            })
            .collect(),
    }
}

/// `[A B; C D]`, row by row.
fn stacked(l: &Linearization) -> Vec<Vec<f64>> {
    let (nx, ny) = (l.states.len(), l.outputs.len());
    (0..nx + ny)
        .map(|i| {
            (0..nx)
                .map(|j| if i < nx { l.a[(i, j)] } else { l.c[(i - nx, j)] })
                .chain((0..l.inputs.len()).map(|j| if i < nx { l.b[(i, j)] } else { l.d[(i - nx, j)] }))
                .collect()
        })
        .collect()
}

/// The launcher away from its trim (attitude, rates and velocities set, so that the
/// kinematic and aerodynamic couplings show), and the truss as built.
fn plants() -> [(&'static str, Setup); 2] {
    [
        (
            "Launcher",
            setup(&[
                ("theta0", "0.3"),
                ("psi0", "-0.2"),
                ("phi0", "0.4"),
                ("q0", "0.05"),
                ("w0", "3.0"),
                ("v0", "-2.0"),
            ]),
        ),
        ("Truss", setup(&[])),
    ]
}

#[test]
fn directional_derivatives_give_the_central_difference_linearization() {
    for (plant, setup) in plants() {
        let f = Fmu::open(fmu(plant)).unwrap();
        assert_eq!(
            Jacobians::best(f.description()),
            Jacobians::Directional,
            "{plant}"
        );
        let exact = stacked(&linearize_with(&f, &setup, Jacobians::Directional).unwrap());
        let differences = stacked(&linearize_with(&f, &setup, Jacobians::CentralDifferences).unwrap());
        let scale = exact.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut nonzero = 0;
        for (i, (e, d)) in exact.iter().zip(&differences).enumerate() {
            for (j, (e, d)) in e.iter().zip(d).enumerate() {
                // Central differences with h = eps^(1/3): truncation and rounding near
                // 1e-10 of the largest entry; a wrong or missing derivative term is of
                // the size of the entry.
                assert!(
                    (e - d).abs() <= 1e-8 * scale,
                    "{plant} [{i}, {j}]: {e} directional, {d} differences"
                );
                nonzero += (e.abs() > 1e-6 * scale) as usize;
            }
        }
        assert!(nonzero > 20, "{plant}: {nonzero} nonzero entries");
    }
}

#[test]
fn fmpy_reads_the_same_jacobians_through_fmi2_get_directional_derivative() {
    for (plant, _) in plants() {
        let path = fmu(plant);
        let out = Command::new(python())
            .arg(workspace().join("tests/python/fmpy_jacobian.py"))
            .arg(&path)
            .output()
            .expect("python runs");
        assert!(
            out.status.success(),
            "{plant}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let theirs: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let f = Fmu::open(&path).unwrap();
        let ours = linearize_with(&f, &setup(&[]), Jacobians::Directional).unwrap();
        let names: Vec<String> = (ours.states.iter().map(|s| format!("der({s})")))
            .chain(ours.outputs.iter().cloned())
            .collect();
        let rows: Vec<String> = serde_json::from_value(theirs["rows"].clone()).unwrap();
        let columns: Vec<String> = serde_json::from_value(theirs["columns"].clone()).unwrap();
        assert_eq!(rows, names, "{plant}");
        assert_eq!(
            columns,
            [ours.states.clone(), ours.inputs.clone()].concat(),
            "{plant}"
        );
        let jacobian: Vec<Vec<f64>> = serde_json::from_value(theirs["jacobian"].clone()).unwrap();
        assert_eq!(jacobian, stacked(&ours), "{plant}: the same bits through FMPy");
    }
}

#[test]
fn an_fmu_without_directional_derivatives_is_linearized_by_differences() {
    for plant in ["F16", "Spacecraft"] {
        let f = Fmu::open(fmu(plant)).unwrap();
        assert_eq!(
            Jacobians::best(f.description()),
            Jacobians::CentralDifferences,
            "{plant}"
        );
        let e = linearize_with(&f, &setup(&[]), Jacobians::Directional);
        let plant_has_states = !f.description().derivatives.is_empty();
        if plant_has_states {
            let e = e.unwrap_err().to_string();
            assert!(e.contains("fmi2GetDirectionalDerivative"), "{plant}: {e}");
        }
    }
}
