//! An FMU exported from Python by pythonfmu (built here from `tests/python/pylag.py`):
//! its library embeds CPython and expects libpython to be loaded already, which
//! `FMUSYN_PRELOAD` does. It simulates as FMPy runs it, and a PI design on it solves.

use fmusyn_tests::{fmpy_simulate, fmusyn_binary, python, read_cells, workspace};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Builds `PyLag.fmu` into `dir`.
fn build(dir: &Path) -> PathBuf {
    let o = Command::new(python().with_file_name("pythonfmu"))
        .args(["build", "-f"])
        .arg(workspace().join("tests/python/pylag.py"))
        .arg("--dest")
        .arg(dir)
        .output()
        .expect("pythonfmu runs (scripts/test.sh installs it in .venv)");
    assert!(
        o.status.success(),
        "pythonfmu build: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    dir.join("PyLag.fmu")
}

/// The shared libpython of the test venv's interpreter.
fn libpython() -> PathBuf {
    let o = Command::new(python())
        .args([
            "-c",
            "import os, sysconfig; print(os.path.join(sysconfig.get_config_var('LIBDIR'), sysconfig.get_config_var('INSTSONAME')))",
        ])
        .output()
        .expect("python runs");
    let path = PathBuf::from(String::from_utf8_lossy(&o.stdout).trim());
    assert!(path.exists(), "no shared libpython at {}", path.display());
    path
}

fn fmusyn(dir: &Path, preload: bool, args: &[&str]) -> Output {
    let mut c = Command::new(fmusyn_binary());
    c.current_dir(dir).args(args);
    if preload {
        c.env("FMUSYN_PRELOAD", libpython());
    }
    c.output().expect("fmusyn runs")
}

#[test]
fn a_pythonfmu_fmu_simulates_as_in_fmpy_once_libpython_is_preloaded() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build(dir.path());
    let f = fmu.to_str().unwrap();
    let without = fmusyn(dir.path(), false, &["simulate", f, "--stop-time", "2"]);
    let e = String::from_utf8_lossy(&without.stderr);
    assert!(!without.status.success());
    assert!(e.contains("_Py") && e.contains("FMUSYN_PRELOAD"), "{e}");

    std::fs::write(dir.path().join("in.csv"), "time,u\n0,1\n2,1\n").unwrap();
    let args = [
        "simulate",
        f,
        "--stop-time",
        "2",
        "--step",
        "0.1",
        "--input",
        "in.csv",
        "--output",
        "ours.csv",
    ];
    let o = fmusyn(dir.path(), true, &args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let theirs = dir.path().join("fmpy.csv");
    fmpy_simulate(
        &fmu,
        2.0,
        0.1,
        &theirs,
        &["--input", dir.path().join("in.csv").to_str().unwrap()],
    );
    let (names, ours) = read_cells(&dir.path().join("ours.csv"));
    let (their_names, fmpy) = read_cells(&theirs);
    let y = names.iter().position(|n| n == "y").unwrap();
    let their_y = their_names.iter().position(|n| n == "y").unwrap();
    assert_eq!(ours.len(), fmpy.len());
    for (a, b) in ours.iter().zip(&fmpy) {
        let (t, ya, yb): (f64, f64, f64) = (
            a[0].parse().unwrap(),
            a[y].parse().unwrap(),
            b[their_y].parse().unwrap(),
        );
        assert_eq!(ya, yb, "y at t = {t}: fmusyn {ya}, FMPy {yb}");
        // Stepped exactly: y = 1 - exp(-t / 0.5) for u = 1 from rest.
        assert!((ya - (1.0 - (-t / 0.5).exp())).abs() < 1e-12, "y({t}) = {ya}");
    }
}

#[test]
fn a_pi_design_on_a_pythonfmu_fmu_solves() {
    let dir = tempfile::tempdir().unwrap();
    build(dir.path());
    let problem = fmusyn_tests::LAG_PI_PROBLEM.replace("Lag.fmu", "PyLag.fmu");
    std::fs::write(dir.path().join("pi.toml"), problem).unwrap();
    let o = fmusyn(dir.path(), true, &["design", "pi.toml", "--out", "out", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["status"], "solved", "{v}");
    assert!(v["max_violation"].as_f64().unwrap() <= 0.0);
    // The same lag written in C, stepped by the same formula, gives the same design.
    let (c_dir, _) = fmusyn_tests::lag_fmu(&[]);
    std::fs::write(c_dir.path().join("pi.toml"), fmusyn_tests::LAG_PI_PROBLEM).unwrap();
    let c = fmusyn(
        c_dir.path(),
        false,
        &["design", "pi.toml", "--out", "out", "--json"],
    );
    assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stderr));
    let c: serde_json::Value = serde_json::from_slice(&c.stdout).unwrap();
    for gain in ["ki[1,1]", "kx[1,1]"] {
        let (py, c) = (
            v["design"][gain].as_f64().unwrap(),
            c["design"][gain].as_f64().unwrap(),
        );
        assert!(
            (py - c).abs() < 1e-9 * c.abs().max(1.0),
            "{gain}: Python {py}, C {c}"
        );
    }
}
