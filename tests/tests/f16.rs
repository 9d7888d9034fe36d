//! The F-16 FMU: FMPy runs both interfaces and agrees with fmusyn, the trim holds, the
//! linearization through Model Exchange predicts the nonlinear response to small surface
//! steps, and the open loop at the default condition has the classic modes.

use fmusyn_tests::{fmu, fmusyn, python, workspace};
use nalgebra::DMatrix;
use orchestrator::drive::Drive;
use orchestrator::fmu::{Fmu, Kind};
use orchestrator::linearize::{Linearization, linearize};
use orchestrator::lti::LtiModel;
use orchestrator::signal::Signal;
use orchestrator::simulate::{Setup, initialize, run};
use orchestrator::trajectory::Trajectory;
use std::process::Command;
use std::sync::Arc;

fn setup(stop: f64) -> Setup {
    Setup {
        start_time: 0.0,
        stop_time: stop,
        step: 0.01,
        start_values: vec![],
    }
}

#[test]
fn fmpy_runs_both_interfaces_and_agrees_with_fmusyn() {
    let dir = tempfile::tempdir().unwrap();
    let f16 = fmu("F16");
    let input = dir.path().join("in.csv");
    let mut t = Trajectory::new(vec![
        "d_stab_right".into(),
        "d_stab_left".into(),
        "d_ail_right".into(),
        "d_rudder".into(),
    ]);
    // Constant deflections from t = 0: FMPy's Model Exchange run interpolates inputs
    // linearly and a co-simulation holds them over each step, which then agree.
    for k in 0..=300 {
        t.push(k as f64 * 0.01, &[0.5, 0.5, 0.3, 0.2]);
    }
    t.write_csv(&input).unwrap();
    let ours = dir.path().join("fmusyn.csv");
    let o = fmusyn(
        dir.path(),
        &[
            "simulate",
            f16.to_str().unwrap(),
            "--stop-time",
            "3",
            "--step",
            "0.01",
            "--input",
            input.to_str().unwrap(),
            "--output",
            ours.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let script = workspace().join("tests/python/fmpy_simulate.py");
    for kind in ["CoSimulation", "ModelExchange"] {
        let theirs = dir.path().join(format!("{kind}.csv"));
        let o = Command::new(python())
            .arg(&script)
            .arg(&f16)
            .args(["3", "0.01"])
            .arg(&theirs)
            .args([
                "--input",
                input.to_str().unwrap(),
                "--fmi-type",
                kind,
                "--relative-tolerance",
                "1e-10",
            ])
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "FMPy {kind}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let (a, b) = (
            Trajectory::read_csv(&ours).unwrap(),
            Trajectory::read_csv(&theirs).unwrap(),
        );
        assert_eq!(a.names, b.names);
        // Co-simulation: the same steps, so the same numbers; Model Exchange: FMPy's CVode at
        // a relative tolerance of 1e-10 against our fixed-step RK4.
        let tolerance = if kind == "CoSimulation" { 1e-12 } else { 1e-6 };
        for name in ["vt", "alpha", "beta", "p", "q", "r", "altitude", "mu_dot"] {
            let j = a.index(name).unwrap();
            // At least 1e-3: CVode's absolute tolerance (1e-10 per state) bounds what
            // can agree on a signal as small as beta here (3.5e-4 rad).
            let scale = a.column(j).map(f64::abs).fold(1e-3, f64::max);
            let worst = (0..a.len().min(b.len()))
                .map(|i| (a.row(i)[j] - b.row(i)[j]).abs() / scale)
                .fold(0.0, f64::max);
            eprintln!("{kind}: {name}: largest difference {worst:.2e} of the largest |{name}| = {scale:.3e}");
            assert!(worst <= tolerance, "{kind}: {name}");
        }
    }
}

#[test]
fn the_trim_holds_without_input() {
    let f = Fmu::open(fmu("F16")).unwrap();
    let md = f.description();
    let mut inst = f.instantiate(Kind::CoSimulation, "trim").unwrap();
    let s = setup(10.0);
    initialize(&mut inst, md, &s, true).unwrap();
    let traj = run(&mut inst, md, &s, &Drive::default()).unwrap();
    let last = traj.len() - 1;
    for (name, at_trim) in [
        ("vt", 250.0),
        ("altitude", 10000.0),
        ("dalpha", 0.0),
        ("dq", 0.0),
        ("mu_dot", 0.0),
    ] {
        let v = traj.row(last)[traj.index(name).unwrap()];
        assert!((v - at_trim).abs() < 1e-6, "{name} = {v} after 10 s");
    }
    let alpha = traj.row(0)[traj.index("alpha_trim").unwrap()];
    assert!((alpha - 17.056).abs() < 1e-3, "alpha at trim {alpha} deg");
}

/// The largest deviation of the nonlinear response to a step of `amplitude` deg on
/// `input` from the linear model's, relative to the largest linear response, over the
/// outputs `outputs`.
fn linear_error(f: &Fmu, model: &Arc<LtiModel>, input: &str, amplitude: f64, outputs: &[&str]) -> f64 {
    let md = f.description();
    let s = setup(2.0);
    let drive = Drive {
        inputs: vec![(input.to_owned(), Signal::Step { amplitude, at: 0.0 })],
        ..Drive::default()
    };
    let mut inst = f.instantiate(Kind::CoSimulation, "step").unwrap();
    initialize(&mut inst, md, &s, true).unwrap();
    let nonlinear = run(&mut inst, md, &s, &drive).unwrap();
    let mut plant = model.plant();
    let linear = run(&mut plant, md, &s, &drive).unwrap();
    let (mut error, mut size) = (0.0f64, 0.0f64);
    for name in outputs {
        let j = nonlinear.index(name).unwrap();
        let y0 = linear.row(0)[j];
        for i in 0..linear.len() {
            error = error.max((nonlinear.row(i)[j] - linear.row(i)[j]).abs());
            size = size.max((linear.row(i)[j] - y0).abs());
        }
    }
    assert!(size > 0.0, "{input} moves {outputs:?}");
    error / size
}

#[test]
fn the_linearization_predicts_small_nonlinear_responses() {
    let f = Fmu::open(fmu("F16")).unwrap();
    let lin = linearize(&f, &setup(1.0)).unwrap();
    let model = Arc::new(LtiModel::new(lin, f.description(), "F16").unwrap());
    for (input, outputs) in [
        ("d_stab_right", &["du", "dw", "dq", "dalpha"][..]),
        ("d_ail_right", &["dp", "dr", "dbeta", "mu_dot"][..]),
        ("d_rudder", &["dp", "dr", "dbeta"][..]),
    ] {
        let (e1, e2) = (
            linear_error(&f, &model, input, 0.2, outputs),
            linear_error(&f, &model, input, 0.1, outputs),
        );
        // The difference is the second-order term: relative to the response it halves
        // with the amplitude.
        assert!(e1 < 2e-2, "{input}: {e1}");
        assert!((0.4..0.6).contains(&(e2 / e1)), "{input}: {e1} then {e2}");
    }
}

/// Eigenvalues of `A` restricted to `states`, sorted by real part.
fn modes(lin: &Linearization, states: &[&str]) -> Vec<nalgebra::Complex<f64>> {
    let idx: Vec<usize> = states
        .iter()
        .map(|s| lin.states.iter().position(|n| n == s).unwrap())
        .collect();
    let a = DMatrix::from_fn(idx.len(), idx.len(), |i, j| lin.a[(idx[i], idx[j])]);
    let mut e: Vec<_> = a.complex_eigenvalues().iter().copied().collect();
    e.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    e
}

#[test]
fn the_open_loop_has_the_classic_modes() {
    let f = Fmu::open(fmu("F16")).unwrap();
    let lin = linearize(&f, &setup(1.0)).unwrap();
    let long = modes(&lin, &["vt", "alpha", "theta", "q"]);
    let lat = modes(&lin, &["beta", "phi", "p", "r"]);
    eprintln!("longitudinal: {long:?}\nlateral-directional: {lat:?}");
    let complex =
        |m: &[nalgebra::Complex<f64>]| m.iter().filter(|z| z.im > 1e-9).copied().collect::<Vec<_>>();
    // Two oscillatory longitudinal modes: the short period (faster) and the phugoid.
    let (sp, ph) = match complex(&long)[..] {
        [a, b] if a.norm() > b.norm() => (a, b),
        [a, b] => (b, a),
        _ => panic!("longitudinal modes {long:?}"),
    };
    assert!(
        sp.norm() > 3.0 * ph.norm() && ph.norm() < 0.3,
        "short period {sp}, phugoid {ph}"
    );
    // Lateral: the dutch roll (oscillatory, lightly damped), the roll subsidence (fast,
    // real) and the spiral (slow, real).
    let dr = complex(&lat);
    assert_eq!(dr.len(), 1, "{lat:?}");
    let (wn, zeta) = (dr[0].norm(), -dr[0].re / dr[0].norm());
    assert!(
        (1.0..5.0).contains(&wn) && (0.0..0.5).contains(&zeta),
        "dutch roll {}",
        dr[0]
    );
    let real: Vec<f64> = lat.iter().filter(|z| z.im.abs() <= 1e-9).map(|z| z.re).collect();
    assert_eq!(real.len(), 2, "{lat:?}");
    assert!(
        real[0] < -0.3 && real[1].abs() < 0.1,
        "roll {}, spiral {}",
        real[0],
        real[1]
    );
}

/// `models/f16/problems/<name>` pointed at the FMU the tests built, written into `dir`.
fn f16_problem(dir: &std::path::Path, name: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(workspace().join("models/f16/problems").join(name))
        .unwrap()
        .replace("../../../target/fmu/F16.fmu", fmu("F16").to_str().unwrap());
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap()
}

#[test]
fn the_problem_files_are_what_their_generator_writes() {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new("python3")
        .arg(workspace().join("models/f16/problems/generate.py"))
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for name in ["design.toml", "verify.toml"] {
        let fresh = std::fs::read_to_string(dir.path().join(name)).unwrap();
        let kept = std::fs::read_to_string(workspace().join("models/f16/problems").join(name)).unwrap();
        assert!(
            fresh == kept,
            "{name} differs from generate.py's output: run it again"
        );
    }
}

#[test]
fn the_reliable_design_meets_its_requirements_and_stays_stable_on_the_nonlinear_fmu() {
    let dir = tempfile::tempdir().unwrap();
    let design = f16_problem(dir.path(), "design.toml");
    let verify = f16_problem(dir.path(), "verify.toml");
    let out = dir.path().join("out");
    let o = fmusyn(
        dir.path(),
        &[
            "design",
            design.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = json(&std::fs::read_to_string(out.join("result.json")).unwrap());
    assert_eq!(
        r["status"], "solved",
        "every requirement of the 18 scenarios, the six abscissas and the gust norm"
    );
    for (name, v) in r["design"].as_object().unwrap() {
        if name.starts_with("ki") {
            assert!(v.as_f64().unwrap().abs() <= 15.0, "{name} = {v}");
        }
    }
    let o = fmusyn(
        dir.path(),
        &[
            "check",
            verify.to_str().unwrap(),
            "--design",
            out.join("result.json").to_str().unwrap(),
            "--json",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let c = json(&String::from_utf8_lossy(&o.stdout));
    let rows = c["constraints"].as_array().unwrap();
    let abscissas: Vec<&serde_json::Value> = rows.iter().filter(|r| r["kind"] == "abscissa").collect();
    assert_eq!(abscissas.len(), 8, "every mode, with the 25% and 50% impairments");
    for a in &abscissas {
        assert!(a["measure"].as_f64().unwrap() < 0.0, "unstable: {a}");
    }
    // The worst degradation on the nonlinear FMU, as in the seed: angle-of-attack tracking
    // under 75% stabilator impairment.
    let worst = rows
        .iter()
        .filter(|r| r["kind"] == "envelope")
        .max_by(|a, b| {
            a["value"]
                .as_f64()
                .unwrap()
                .total_cmp(&b["value"].as_f64().unwrap())
        })
        .unwrap();
    eprintln!("worst envelope on the nonlinear FMU: {worst}");
    assert_eq!(worst["scenario"], "stab_75_impaired-alpha", "{worst}");
    assert!(worst["value"].as_f64().unwrap() < 0.1, "{worst}");
}

#[test]
fn an_unknown_frozen_state_is_a_one_line_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = f16_problem(dir.path(), "design.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("frozen_states = [\"phi\"", "frozen_states = [\"phii\"");
    std::fs::write(&path, text).unwrap();
    let o = fmusyn(dir.path(), &["design", path.to_str().unwrap(), "--out", "out"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("design.toml: plant.frozen_states: 'phii' is not a state of"),
        "{err}"
    );
}
