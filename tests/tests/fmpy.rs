//! Conformance with FMPy: every plant FMU validates (FMI 2.0 and FMI 3.0), and FMPy and
//! fmusyn simulate the same FMU, start values and inputs to the same numbers.

use fmusyn_tests::{fmpy_simulate, fmu, fmu3, fmusyn, python};
use orchestrator::trajectory::Trajectory;
use std::process::Command;

fn fmpy_cli() -> std::path::PathBuf {
    python().with_file_name("fmpy")
}

#[test]
fn every_plant_fmu_passes_fmpy_validate_as_fmi2_and_as_fmi3() {
    let both = |p: &fmu_pack::Plant| [fmu(p.identifier), fmu3(p.identifier)];
    for path in fmu_pack::PLANTS.iter().flat_map(both) {
        let out = Command::new(fmpy_cli())
            .arg("validate")
            .arg(&path)
            .output()
            .expect("fmpy runs");
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success() && text.contains("No problems found"),
            "{}: {text}{}",
            path.display(),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

/// A smooth input on the communication grid, so that interpolation is exact for both tools.
fn write_input(path: &std::path::Path, stop: f64, h: f64) {
    let mut t = Trajectory::new(vec!["beta_z".into(), "beta_y".into(), "beta_r".into()]);
    let n = (stop / h).round() as usize;
    for k in 0..=n {
        let tk = k as f64 * h;
        t.push(
            tk,
            &[0.01 * (2.0 * tk).sin(), 0.005 * (3.0 * tk).cos(), 0.002 * tk],
        );
    }
    t.write_csv(path).unwrap();
}

#[test]
fn fmpy_and_fmusyn_agree_to_1e_12_on_every_output() {
    let dir = tempfile::tempdir().unwrap();
    let (stop, h) = (3.0, 0.01);
    let input = dir.path().join("in.csv");
    write_input(&input, stop, h);
    let launcher = fmu("Launcher");
    let starts = ["theta0=0.05", "phi0=-0.1", "w0=2", "r0=0.01"];
    let ours = dir.path().join("fmusyn.csv");
    let mut args = vec![
        "simulate",
        launcher.to_str().unwrap(),
        "--stop-time",
        "3",
        "--step",
        "0.01",
    ];
    args.extend([
        "--input",
        input.to_str().unwrap(),
        "--output",
        ours.to_str().unwrap(),
        "--start-values",
    ]);
    args.extend(starts);
    let o = fmusyn(dir.path(), &args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let theirs = dir.path().join("fmpy.csv");
    let mut extra = vec!["--input", input.to_str().unwrap()];
    extra.extend(starts);
    fmpy_simulate(&launcher, stop, h, &theirs, &extra);

    let a = Trajectory::read_csv(&ours).unwrap();
    let b = Trajectory::read_csv(&theirs).unwrap();
    assert_eq!(a.names, b.names, "same outputs in the same order");
    assert!(
        a.len() >= 301 && b.len() >= 301,
        "rows: fmusyn {}, FMPy {}",
        a.len(),
        b.len()
    );
    let mut worst = 0.0f64;
    for i in 0..a.len().min(b.len()) {
        assert!(
            (a.time[i] - b.time[i]).abs() < 1e-9,
            "time {} vs {}",
            a.time[i],
            b.time[i]
        );
        for (j, name) in a.names.iter().enumerate() {
            let (x, y) = (a.row(i)[j], b.row(i)[j]);
            let rel = if x == y {
                0.0
            } else {
                (x - y).abs() / x.abs().max(y.abs())
            };
            worst = worst.max(rel);
            assert!(rel <= 1e-12, "{name} at t = {}: fmusyn {x}, FMPy {y}", a.time[i]);
        }
    }
    // The responses are not trivial: the attitude moved.
    let theta = a.index("theta").unwrap();
    assert!(a.column(theta).map(f64::abs).fold(0.0, f64::max) > 0.05);
    eprintln!("largest relative difference fmusyn vs FMPy: {worst:e}");
}

#[test]
fn fmpy_runs_the_model_exchange_interface() {
    let dir = tempfile::tempdir().unwrap();
    let launcher = fmu("Launcher");
    let me = dir.path().join("me.csv");
    fmpy_simulate(
        &launcher,
        2.0,
        0.01,
        &me,
        &["--fmi-type", "ModelExchange", "theta0=0.05", "q0=0.01"],
    );
    let cs = dir.path().join("cs.csv");
    fmpy_simulate(&launcher, 2.0, 0.01, &cs, &["theta0=0.05", "q0=0.01"]);
    let (me, cs) = (
        Trajectory::read_csv(&me).unwrap(),
        Trajectory::read_csv(&cs).unwrap(),
    );
    let j = me.index("theta").unwrap();
    let (end_me, end_cs) = (me.column(j).last().unwrap(), cs.column(j).last().unwrap());
    // CVode (ME) against our fixed-step RK4 (CS): same trajectory within solver tolerance.
    assert!(
        (end_me - end_cs).abs() < 1e-4 * end_cs.abs().max(1.0),
        "theta(2): ME {end_me}, CS {end_cs}"
    );
    assert!((end_cs - 0.05).abs() > 1e-3, "theta moved");
}
