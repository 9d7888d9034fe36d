//! Bad input, one case each: a one-line error that names the file and the problem, a
//! non-zero exit, no panic, and results computed before the failure kept.

use fmusyn_tests::{fmu, fmusyn, lag_fmu, workspace, zip_with};
use std::path::{Path, PathBuf};

/// Runs fmusyn and checks the failure contract; returns stderr.
fn fails(dir: &Path, args: &[&str], file: &str, problem: &str) -> String {
    let o = fmusyn(dir, args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "exit code for {args:?}: {err}");
    assert!(!err.contains("panicked"), "panic: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(err.contains(file), "{err:?} should name {file}");
    assert!(err.contains(problem), "{err:?} should say {problem:?}");
    err
}

fn lag_xml() -> String {
    std::fs::read_to_string(workspace().join("tests/c/lag.xml")).unwrap()
}

fn info(dir: &Path, fmu: &Path, problem: &str) {
    let name = fmu.file_name().unwrap().to_str().unwrap();
    fails(dir, &["info", fmu.to_str().unwrap()], name, problem);
}

fn tmp(dir: &Path, name: &str) -> PathBuf {
    dir.join(name)
}

#[test]
fn not_a_zip() {
    let d = tempfile::tempdir().unwrap();
    let f = tmp(d.path(), "text.fmu");
    std::fs::write(&f, "hello").unwrap();
    info(d.path(), &f, "not a valid zip archive");
}

#[test]
fn zip_without_model_description() {
    let d = tempfile::tempdir().unwrap();
    let f = tmp(d.path(), "empty.fmu");
    zip_with(&f, &[("readme.txt", b"no model here")]);
    info(d.path(), &f, "no modelDescription.xml");
}

#[test]
fn a_library_that_needs_libpython_says_what_to_preload() {
    let (dir, fmu) = lag_fmu(&["NEEDS_PYTHON"]);
    let f = fmu.to_str().unwrap();
    let err = fails(
        dir.path(),
        &["simulate", f, "--stop-time", "0.1"],
        "Lag.fmu",
        "undefined symbol: _Py_NoneStruct",
    );
    assert!(err.contains("set FMUSYN_PRELOAD to its path"), "{err}");
    // A stand-in for libpython that defines the symbol, preloaded: the FMU runs.
    let fake = dir.path().join("libfakepython.so");
    std::fs::write(dir.path().join("fake.c"), "int _Py_NoneStruct = 1;\n").unwrap();
    let cc = std::process::Command::new("cc")
        .args(["-shared", "-fPIC", "-o"])
        .arg(&fake)
        .arg(dir.path().join("fake.c"))
        .status()
        .unwrap();
    assert!(cc.success());
    let o = std::process::Command::new(fmusyn_tests::fmusyn_binary())
        .current_dir(dir.path())
        .env("FMUSYN_PRELOAD", &fake)
        .args(["simulate", f, "--stop-time", "0.1"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 12);
    // A preload that does not load is a one-line error that names it.
    let o = std::process::Command::new(fmusyn_tests::fmusyn_binary())
        .current_dir(dir.path())
        .env("FMUSYN_PRELOAD", dir.path().join("missing.so"))
        .args(["simulate", f])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("FMUSYN_PRELOAD: ") && err.contains("missing.so"),
        "{err}"
    );
}

#[test]
fn without_a_default_step_the_step_is_a_round_thousandth() {
    let d = tempfile::tempdir().unwrap();
    let (_keep, built) = lag_fmu(&[]);
    let mut so = Vec::new();
    let mut z = zip::ZipArchive::new(std::fs::File::open(&built).unwrap()).unwrap();
    std::io::Read::read_to_end(&mut z.by_name("binaries/linux64/lag.so").unwrap(), &mut so).unwrap();
    let xml = lag_xml().replace(" stepSize=\"0.01\"", "");
    let f = tmp(d.path(), "NoStep.fmu");
    zip_with(
        &f,
        &[
            ("modelDescription.xml", xml.as_bytes()),
            ("binaries/linux64/lag.so", &so),
        ],
    );
    let o = fmusyn(d.path(), &["simulate", f.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    // stopTime 2 s: 1,000 steps of 2 ms.
    assert_eq!(out.lines().count(), 1002, "header and 1,001 points");
    assert_eq!(out.lines().nth(2).unwrap().split(',').next(), Some("0.002"));
}

#[test]
fn malformed_xml() {
    let d = tempfile::tempdir().unwrap();
    let f = tmp(d.path(), "broken.fmu");
    zip_with(
        &f,
        &[(
            "modelDescription.xml",
            b"<fmiModelDescription fmiVersion=\"2.0\"><ModelVariables></oops>",
        )],
    );
    info(d.path(), &f, "malformed XML");
    // A Latin-1 "é" (one byte, 0xe9) in a description.
    let mut bytes = lag_xml().into_bytes();
    let at = bytes.windows(13).position(|w| w == b"time constant").unwrap();
    bytes.insert(at, 0xe9);
    let f = tmp(d.path(), "latin1.fmu");
    zip_with(&f, &[("modelDescription.xml", &bytes)]);
    info(d.path(), &f, "not UTF-8 text");
}

#[test]
fn fmi_1_is_refused_and_a_3_0_description_in_the_2_0_form_lacks_its_token() {
    let d = tempfile::tempdir().unwrap();
    for (v, reason) in [
        ("1.0", "fmiVersion is \"1.0\"; fmusyn runs FMI 2.0 and 3.0"),
        ("3.0", "the instantiationToken attribute is missing or empty"),
    ] {
        let f = tmp(d.path(), &format!("v{v}.fmu"));
        let xml = lag_xml().replace("fmiVersion=\"2.0\"", &format!("fmiVersion=\"{v}\""));
        zip_with(&f, &[("modelDescription.xml", xml.as_bytes())]);
        info(d.path(), &f, reason);
    }
}

#[test]
fn no_linux64_binary() {
    let d = tempfile::tempdir().unwrap();
    let f = tmp(d.path(), "windows.fmu");
    zip_with(
        &f,
        &[
            ("modelDescription.xml", lag_xml().as_bytes()),
            ("binaries/win64/lag.dll", b"MZ"),
        ],
    );
    // Opening works (info reads only the description); simulating needs the library.
    let name = "windows.fmu";
    fails(
        d.path(),
        &["simulate", f.to_str().unwrap()],
        name,
        "no binaries/linux64/lag.so in the archive (binaries for: win64)",
    );
}

#[test]
fn missing_fmi2_symbol() {
    let (d, f) = lag_fmu(&["OMIT_SYMBOL"]);
    fails(
        d.path(),
        &["simulate", f.to_str().unwrap()],
        "Lag.fmu",
        "does not export fmi2GetRealStatus",
    );
}

#[test]
fn zip_slip_entry() {
    let d = tempfile::tempdir().unwrap();
    let f = tmp(d.path(), "slip.fmu");
    zip_with(
        &f,
        &[
            ("modelDescription.xml", lag_xml().as_bytes()),
            ("../../evil.txt", b"x"),
        ],
    );
    info(d.path(), &f, "escapes the archive with '..'");
    let f = tmp(d.path(), "absolute.fmu");
    zip_with(&f, &[("/tmp/evil.txt", b"x")]);
    info(d.path(), &f, "absolute path");
}

#[test]
fn do_step_error_keeps_the_results_computed_before_it() {
    let (d, f) = lag_fmu(&["FAIL_DOSTEP"]);
    let input = d.path().join("u.csv");
    std::fs::write(&input, "time,u\n0,1\n").unwrap();
    let out = d.path().join("partial.csv");
    let err = fails(
        d.path(),
        &[
            "simulate",
            f.to_str().unwrap(),
            "--input",
            input.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
        ],
        "Lag.fmu",
        "fmi2DoStep returned fmi2Error at t = 0.5",
    );
    assert!(
        err.contains("solver failure at t = 0.5 (step 0.01)"),
        "the FMU's own formatted log line: {err}"
    );
    assert!(err.contains("results up to t = 0.5 written to"), "{err}");
    let kept = orchestrator::trajectory::Trajectory::read_csv(&out).unwrap();
    assert_eq!(kept.len(), 51, "rows for t = 0 .. 0.5");
}

#[test]
fn do_step_discard_and_fatal_end_the_simulation_with_the_fmu_words() {
    for status in ["fmi2Discard", "fmi2Fatal"] {
        let (d, f) = lag_fmu(&[&format!("DOSTEP_STATUS={status}")]);
        let out = d.path().join("partial.csv");
        let err = fails(
            d.path(),
            &["simulate", f.to_str().unwrap(), "--output", out.to_str().unwrap()],
            "Lag.fmu",
            &format!("fmi2DoStep returned {status} at t = 0.5: "),
        );
        assert!(err.contains("step refused at t = 0.5"), "{err}");
        let kept = orchestrator::trajectory::Trajectory::read_csv(&out).unwrap();
        assert_eq!(kept.len(), 51, "{status}: rows for t = 0 .. 0.5");
    }
}

#[test]
fn a_huge_log_message_is_cut_and_the_error_stays_one_short_line() {
    let (d, f) = lag_fmu(&["HUGE_LOG"]);
    let err = fails(
        d.path(),
        &[
            "simulate",
            f.to_str().unwrap(),
            "--stop-time",
            "1",
            "--step",
            "0.1",
        ],
        "Lag.fmu",
        "fmi2DoStep returned fmi2Error at t = 0.5",
    );
    assert!(err.len() < 2000, "an error of {} bytes", err.len());
}

#[test]
fn infinite_output() {
    let (d, f) = lag_fmu(&["INF_OUTPUT"]);
    fails(
        d.path(),
        &["simulate", f.to_str().unwrap()],
        "Lag.fmu",
        "'y' is -inf at t = 0.5",
    );
}

#[test]
fn nan_output() {
    let (d, f) = lag_fmu(&["NAN_OUTPUT"]);
    fails(
        d.path(),
        &["simulate", f.to_str().unwrap()],
        "Lag.fmu",
        "'y' is NaN at t = 0.5",
    );
}

#[test]
fn out_of_range_and_unknown_start_values() {
    let d = tempfile::tempdir().unwrap();
    let launcher = fmu("Launcher");
    let l = launcher.to_str().unwrap();
    fails(
        d.path(),
        &["simulate", l, "--start-values", "internal_step=-1"],
        "Launcher.fmu",
        "'internal_step' is below its min",
    );
    fails(
        d.path(),
        &["simulate", l, "--start-values", "nosuch=1"],
        "Launcher.fmu",
        "no variable named 'nosuch'",
    );
    fails(
        d.path(),
        &["simulate", l, "--start-values", "theta=1"],
        "Launcher.fmu",
        "only parameters, inputs and exact initial values",
    );
    fails(
        d.path(),
        &["simulate", l, "--step", "0"],
        "Launcher.fmu",
        "step size must be positive",
    );
}

#[test]
fn malformed_controller_file_names_line_and_column() {
    let d = tempfile::tempdir().unwrap();
    let ctrl = d.path().join("bad.toml");
    std::fs::write(
        &ctrl,
        "controls = [\"beta_z\"]\nregulated = [\"theta\"]\nmeasured = [\"q\"]\nki = [[1.0]\nkx = [[1.0]]\n",
    )
    .unwrap();
    let launcher = fmu("Launcher");
    fails(
        d.path(),
        &[
            "simulate",
            launcher.to_str().unwrap(),
            "--controller",
            ctrl.to_str().unwrap(),
        ],
        "bad.toml",
        "line 5",
    );
    std::fs::write(&ctrl, "controls = [\"beta_z\"]\nregulated = [\"theta\"]\nmeasured = [\"q\"]\nki = [[1.0, 2.0]]\nkx = [[1.0]]\n").unwrap();
    fails(
        d.path(),
        &[
            "simulate",
            launcher.to_str().unwrap(),
            "--controller",
            ctrl.to_str().unwrap(),
        ],
        "bad.toml",
        "ki must be 1 x 1",
    );
}

#[test]
fn malformed_input_csv() {
    let d = tempfile::tempdir().unwrap();
    let input = d.path().join("in.csv");
    std::fs::write(&input, "time,beta_z\n0,0\n0.5,zero\n").unwrap();
    let launcher = fmu("Launcher");
    fails(
        d.path(),
        &[
            "simulate",
            launcher.to_str().unwrap(),
            "--input",
            input.to_str().unwrap(),
        ],
        "in.csv",
        "line 3",
    );
}
