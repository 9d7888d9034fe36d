//! The `fmusyn` binary on our launcher FMU and on a foreign FMU written in C: the same
//! binary runs both, without recompiling.

use fmusyn_tests::{fmu, fmusyn_ok as ok, lag_fmu, workspace};
use orchestrator::trajectory::Trajectory;

#[test]
fn info_lists_capabilities_variables_and_experiment() {
    let dir = tempfile::tempdir().unwrap();
    let out = ok(dir.path(), &["info", fmu("Launcher").to_str().unwrap()]);
    for expected in [
        "Model       Launcher",
        "Co-Simulation  Launcher [canGetAndSetFMUstate",
        "Model Exchange Launcher",
        "8 continuous, 0 event indicators",
        "stop 5 s, step 0.01 s",
        "Parameters (27)",
        "Inputs (3)",
        "Outputs (8)",
        "internal_step",
    ] {
        assert!(out.contains(expected), "missing {expected:?} in\n{out}");
    }
}

#[test]
fn foreign_c_fmu_runs_info_simulate_and_closed_loop() {
    let (dir, lag) = lag_fmu(&[]);
    let lag = lag.to_str().unwrap();
    let info = ok(dir.path(), &["info", lag]);
    assert!(
        info.contains("Model       Lag") && info.contains("hand-written C") && info.contains("Inputs (1)"),
        "{info}"
    );

    // Open loop, unit step on u from t = 0: y = k (1 - exp(-t / tau)), stepped exactly.
    let input = dir.path().join("u.csv");
    std::fs::write(&input, "\"time\",\"u\"\n0,1\n2,1\n").unwrap();
    let out = dir.path().join("open.csv");
    ok(
        dir.path(),
        &[
            "simulate",
            lag,
            "--input",
            input.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
            "--start-values",
            "k=2",
        ],
    );
    let t = Trajectory::read_csv(&out).unwrap();
    assert_eq!(t.len(), 201);
    for i in [10, 100, 200] {
        let exact = 2.0 * (1.0 - (-t.time[i] / 0.5).exp());
        assert!(
            (t.row(i)[0] - exact).abs() < 1e-12,
            "y({}) = {} vs {exact}",
            t.time[i],
            t.row(i)[0]
        );
    }

    // Closed loop: PI control of the lag tracks a step of 3.
    let ctrl = dir.path().join("pi.toml");
    std::fs::write(&ctrl, "controls = [\"u\"]\nregulated = [\"y\"]\nmeasured = [\"y\"]\nki = [[4.0]]\nkx = [[-1.0]]\nreference = { y = 3.0 }\n").unwrap();
    let cl = dir.path().join("closed.csv");
    let svg = dir.path().join("closed.svg");
    ok(
        dir.path(),
        &[
            "simulate",
            lag,
            "--stop-time",
            "8",
            "--controller",
            ctrl.to_str().unwrap(),
            "--output",
            cl.to_str().unwrap(),
            "--plot",
            svg.to_str().unwrap(),
        ],
    );
    let t = Trajectory::read_csv(&cl).unwrap();
    assert_eq!(t.names, ["y", "u", "ref(y)"]);
    let y_end = t.row(t.len() - 1)[0];
    assert!((y_end - 3.0).abs() < 1e-3, "y(8) = {y_end}");
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
}

#[test]
fn closed_loop_launcher_writes_csv_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let ctrl = workspace().join("models/launcher/problems/controller26.toml");
    let csv = dir.path().join("pitch.csv");
    let svg = dir.path().join("steps.svg");
    ok(
        dir.path(),
        &[
            "simulate",
            fmu("Launcher").to_str().unwrap(),
            "--controller",
            ctrl.to_str().unwrap(),
            "--output",
            csv.to_str().unwrap(),
        ],
    );
    let t = Trajectory::read_csv(&csv).unwrap();
    assert_eq!(t.len(), 501);
    assert!(t.index("beta_z").is_some() && t.index("ref(theta)").is_some());
    ok(
        dir.path(),
        &[
            "plot",
            csv.to_str().unwrap(),
            "--output",
            svg.to_str().unwrap(),
            "--columns",
            "theta,psi,phi",
            "--scale",
            "57.29577951308232",
            "--y-label",
            "deg",
        ],
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("<svg") && text.contains("theta") && text.contains("deg"));
}

#[test]
fn linearize_matches_the_analytic_jacobian() {
    let dir = tempfile::tempdir().unwrap();
    let starts = [
        "theta0=0.1",
        "psi0=-0.2",
        "phi0=0.3",
        "q0=0.02",
        "r0=-0.01",
        "p0=0.03",
        "v0=0.5",
        "w0=-1",
    ];
    let mut args = vec!["linearize", "--json"];
    let launcher = fmu("Launcher");
    args.push(launcher.to_str().unwrap());
    args.push("--start-values");
    args.extend(starts);
    let out = ok(dir.path(), &args);
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    let x0: Vec<f64> = serde_json::from_value(j["x0"].clone()).unwrap();
    let x: [f64; 8] = x0.clone().try_into().unwrap();
    assert_eq!(x, [0.5, -1.0, 0.03, 0.02, -0.01, 0.1, -0.2, 0.3]);
    let (a, b) = launcher::jacobian(&launcher::Params::default(), &x, &[0.0; 3]);
    let fd_a: Vec<Vec<f64>> = serde_json::from_value(j["A"].clone()).unwrap();
    let fd_b: Vec<Vec<f64>> = serde_json::from_value(j["B"].clone()).unwrap();
    let fd_c: Vec<Vec<f64>> = serde_json::from_value(j["C"].clone()).unwrap();
    for i in 0..8 {
        for k in 0..8 {
            let err = (fd_a[i][k] - a[i][k]).abs();
            assert!(
                err <= 1e-8 * (1.0 + a[i][k].abs()),
                "A[{i}][{k}]: {} vs {}",
                fd_a[i][k],
                a[i][k]
            );
            assert!(
                (fd_c[i][k] - if i == k { 1.0 } else { 0.0 }).abs() < 1e-9,
                "outputs are the states"
            );
        }
        for k in 0..3 {
            assert!(
                (fd_b[i][k] - b[i][k]).abs() <= 1e-8 * (1.0 + b[i][k].abs()),
                "B[{i}][{k}]"
            );
        }
    }
}
