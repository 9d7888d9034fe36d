//! FMI 3.0 FMUs written in C (`tests/c/fmi3_model.h`, in another tool's style): Model
//! Exchange with state events, time events on both interfaces, every variable type and
//! arrays, and a design on an FMI 3.0 plant. Each is checked against a closed form, against
//! FMPy, and against the FMI 2.0 form of the same C model where there is one.

use fmusyn_tests::{
    LAG_PI_PROBLEM, assert_analytic_bounces, assert_ball_height_as_fmpy, c_fmu, c_fmu3, column,
    fmpy_simulate, fmusyn, fmusyn_ok, on_grid, read_cells, zip_with,
};
use std::path::Path;

/// The text cells of column `name`.
fn texts(path: &Path, name: &str) -> Vec<String> {
    let (names, rows) = read_cells(path);
    let j = names.iter().position(|n| n == name).expect("the column");
    rows.iter().map(|r| r[j].clone()).collect()
}

#[test]
fn an_fmi3_ball_bounces_at_the_analytic_times_and_as_fmpy_and_its_fmi2_form() {
    let (dir, fmu) = c_fmu3("bouncing", "BouncingBall3.fmu", &[]);
    let info = fmusyn_ok(dir.path(), &["info", fmu.to_str().unwrap()]);
    assert!(
        info.contains("3.0") && info.contains("2 continuous, 1 event indicators"),
        "{info}"
    );
    fmusyn_ok(
        dir.path(),
        &["simulate", fmu.to_str().unwrap(), "--output", "ball.csv"],
    );
    let out = dir.path().join("ball.csv");
    assert_analytic_bounces(&out);
    assert_ball_height_as_fmpy(&fmu, &out);

    let (dir2, fmu2) = c_fmu("bouncing", "BouncingBall.fmu", &[]);
    fmusyn_ok(
        dir2.path(),
        &["simulate", fmu2.to_str().unwrap(), "--output", "ball.csv"],
    );
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        std::fs::read_to_string(dir2.path().join("ball.csv")).unwrap(),
        "the FMI 3.0 and FMI 2.0 forms of one model give the same bits"
    );
}

#[test]
fn fmi3_time_events_step_the_stair_on_both_interfaces_as_fmpy_does() {
    let (dir, fmu) = c_fmu3("stair", "Stair3.fmu", &[]);
    let grid: Vec<f64> = (0..=20).map(|k| k as f64 * 0.5).collect();
    for interface in ["me", "cs"] {
        let name = format!("{interface}.csv");
        fmusyn_ok(
            dir.path(),
            &[
                "simulate",
                fmu.to_str().unwrap(),
                "--interface",
                interface,
                "--output",
                &name,
            ],
        );
        let counter = on_grid(&dir.path().join(&name), "counter", &grid);
        for (t, c) in grid.iter().zip(&counter) {
            assert_eq!(*c, 1.0 + t.floor(), "{interface}: counter at t = {t}");
        }
    }
    let theirs = dir.path().join("fmpy.csv");
    fmpy_simulate(&fmu, 10.0, 0.5, &theirs, &["--fmi-type", "ModelExchange"]);
    assert_eq!(
        on_grid(&theirs, "counter", &grid),
        on_grid(&dir.path().join("me.csv"), "counter", &grid)
    );
    // Step events from fmi3CompletedIntegratorStep, and terminateSimulation.
    let (dir, fmu) = c_fmu3("stair", "Stair3.fmu", &["STEP_EVENTS"]);
    fmusyn_ok(
        dir.path(),
        &[
            "simulate",
            fmu.to_str().unwrap(),
            "--interface",
            "me",
            "--start-values",
            "stop_at=5",
            "--output",
            "short.csv",
        ],
    );
    let (names, rows) = read_cells(&dir.path().join("short.csv"));
    let time = column(&names, &rows, "time");
    let counter = column(&names, &rows, "counter");
    assert_eq!(*counter.last().unwrap(), 5.0);
    let end = *time.last().unwrap();
    assert!(
        (4.0..4.6).contains(&end),
        "the run ends after the step event past x = 4, at {end}"
    );
}

/// Start values for every input of `tests/c/types3.c`, as `name=value`.
const TYPED_INPUTS: [&str; 12] = [
    "u=2",
    "n=5",
    "u32=1.5",
    "i8=-7",
    "u8=254",
    "i16=300",
    "u16=65534",
    "u32i=4000000000",
    "i64=5000000000",
    "u64=12345678901",
    "mode=Double",
    "blob=a1b2c3",
];

#[test]
fn every_fmi3_type_and_array_element_reads_and_writes_as_fmpy_does() {
    let (dir, fmu) = c_fmu3("types3", "Types3.fmu", &[]);
    let info = fmusyn_ok(dir.path(), &["info", fmu.to_str().unwrap()]);
    for shown in [
        "Float32",
        "UInt64",
        "Int8",
        "Binary",
        "gains[3]",
        "steps[2]",
        "enum Mode",
    ] {
        assert!(info.contains(shown), "info lacks {shown}: {info}");
    }
    let mut args = vec![
        "simulate",
        fmu.to_str().unwrap(),
        "--stop-time",
        "1",
        "--output",
        "ours.csv",
        "--start-values",
    ];
    args.extend(TYPED_INPUTS);
    fmusyn_ok(dir.path(), &args);
    let ours = dir.path().join("ours.csv");
    let expected = [
        ("y", 12.0),
        ("positive", 1.0),
        ("y32", 3.0),
        ("i8_out", 7.0),
        ("u8_out", 255.0),
        ("i16_out", 600.0),
        ("u16_out", 65535.0),
        ("u32i_out", 4_000_000_001.0),
        ("i64_out", 5_000_000_000_000.0),
        ("u64_out", 12_345_678_902.0),
        ("mode_out", 2.0),
        ("scaled[1]", 2.0),
        ("scaled[2]", 4.0),
        ("scaled[3]", 6.0),
    ];
    for (name, value) in expected {
        assert_eq!(on_grid(&ours, name, &[1.0]), [value], "{name}");
    }
    assert_eq!(on_grid(&ours, "count", &[0.0, 1.0]), [5.0, 15.0]);
    assert_eq!(on_grid(&ours, "steps[1]", &[1.0]), [10.0]);
    assert_eq!(on_grid(&ours, "steps[2]", &[1.0]), [-10.0]);
    assert!(texts(&ours, "tag").iter().all(|t| t == "t:a"));
    assert!(
        texts(&ours, "blob_out").iter().all(|t| t == "c3b2a1"),
        "Binary as hexadecimal"
    );

    // FMPy with the same start values (the enumeration by its value) on the same grid.
    let theirs = dir.path().join("fmpy.csv");
    let fmpy_inputs: Vec<&str> = TYPED_INPUTS
        .iter()
        .map(|s| if *s == "mode=Double" { "mode=2" } else { s })
        .filter(|s| !s.starts_with("blob"))
        .collect();
    fmpy_simulate(&fmu, 1.0, 0.1, &theirs, &fmpy_inputs);
    let grid: Vec<f64> = (0..=10).map(|k| k as f64 * 0.1).collect();
    let (fmpy_names, _) = read_cells(&theirs);
    let compared: Vec<&String> = fmpy_names.iter().filter(|n| *n != "time").collect();
    assert!(compared.len() >= 16, "FMPy recorded {fmpy_names:?}");
    for name in compared {
        assert_eq!(
            on_grid(&ours, name, &grid),
            on_grid(&theirs, name, &grid),
            "{name}"
        );
    }

    // Array elements written alone keep the others, though before initialization the
    // frame refuses every getter, as FMI 3.0 does: the rest comes from the start values.
    fmusyn_ok(
        dir.path(),
        &[
            "simulate",
            fmu.to_str().unwrap(),
            "--stop-time",
            "0.1",
            "--output",
            "gain.csv",
            "--start-values",
            "u=1",
            "gains[2]=10",
            "gains[3]=-4",
        ],
    );
    let gain = dir.path().join("gain.csv");
    assert_eq!(on_grid(&gain, "y", &[0.1]), [7.0]);
    assert_eq!(on_grid(&gain, "scaled[1]", &[0.1]), [1.0]);
    assert_eq!(on_grid(&gain, "scaled[3]", &[0.1]), [-4.0]);
}

#[test]
fn fmi3_values_that_do_not_fit_their_type_are_refused_in_one_line() {
    let (dir, fmu) = c_fmu3("types3", "Types3.fmu", &[]);
    for (start, reason) in [
        ("u8=256", "256 is outside the range of the UInt8 variable 'u8'"),
        ("i8=-129", "-129 is outside the range of the Int8 variable 'i8'"),
        ("u64=-1", "-1 is outside the range of the UInt64 variable 'u64'"),
        (
            "blob=abc",
            "for the Binary variable 'blob' is not hexadecimal bytes",
        ),
    ] {
        let o = fmusyn(
            dir.path(),
            &[
                "simulate",
                fmu.to_str().unwrap(),
                "--stop-time",
                "0.1",
                "--start-values",
                start,
            ],
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{start} was accepted");
        assert!(
            err.contains(reason) && err.contains("Types3.fmu"),
            "{start}: {err}"
        );
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
}

#[test]
fn fmi3_fmus_with_clocks_or_only_scheduled_execution_are_refused_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let xml = std::fs::read_to_string(fmusyn_tests::workspace().join("tests/c/stair3.xml")).unwrap();
    let cases = [
        (
            xml.replace(
                "<Float64 name=\"y\"",
                "<Clock name=\"tick\" valueReference=\"5000\" causality=\"input\" intervalVariability=\"constant\" intervalDecimal=\"1\"/><Float64 name=\"y\"",
            ),
            "variable 'tick' is a Clock: FMUs with clocks are not supported",
        ),
        (
            xml.replace(
                "<Float64 name=\"y\" valueReference=\"0\"",
                "<Float64 name=\"y\" clocks=\"5000\" valueReference=\"0\"",
            ),
            "variable 'y' is clocked",
        ),
        (
            xml.replace("<ModelExchange modelIdentifier=\"stair\" needsCompletedIntegratorStep=\"true\"/>", "<ScheduledExecution modelIdentifier=\"stair\"/>")
                .replace("<CoSimulation modelIdentifier=\"stair\" canHandleVariableCommunicationStepSize=\"true\"/>", ""),
            "only ScheduledExecution is declared",
        ),
        (
            xml.replace("fmiVersion=\"3.0\"", "fmiVersion=\"4.0\""),
            "fmiVersion is \"4.0\"; fmusyn runs FMI 2.0 and 3.0",
        ),
    ];
    for (k, (xml, reason)) in cases.iter().enumerate() {
        let fmu = dir.path().join(format!("case{k}.fmu"));
        zip_with(&fmu, &[("modelDescription.xml", xml.as_bytes())]);
        let o = fmusyn(dir.path(), &["info", fmu.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(reason), "case {k}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
}

/// The PI design on the FMI 3.0 lag (Model Exchange) lands on the same bits as on the
/// FMI 2.0 form of the same C model, in process and isolated, and `check` confirms it.
#[test]
fn a_design_on_an_fmi3_plant_gives_the_bits_of_its_fmi2_form() {
    let (dir3, _) = c_fmu3("lag_me", "Lag.fmu", &[]);
    let (dir2, _) = c_fmu("lag_me", "Lag.fmu", &[]);
    let mut designs = Vec::new();
    for (dir, isolated) in [(&dir3, false), (&dir3, true), (&dir2, false)] {
        std::fs::write(dir.path().join("pi.toml"), LAG_PI_PROBLEM).unwrap();
        let mut args = vec!["design", "pi.toml", "--out", "out", "--json"];
        if isolated {
            args[3] = "isolated";
            args.push("--isolated");
        }
        let r: serde_json::Value = serde_json::from_str(&fmusyn_ok(dir.path(), &args)).unwrap();
        assert_eq!(r["status"], "solved", "{r}");
        designs.push(r["design"].clone());
    }
    assert_eq!(designs[0], designs[1], "isolated workers give the same bits");
    assert_eq!(designs[0], designs[2], "FMI 3.0 and FMI 2.0 give the same bits");
    let check = fmusyn(dir3.path(), &["check", "pi.toml", "--design", "out/result.json"]);
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );

    let lin = fmusyn_ok(dir3.path(), &["linearize", "Lag.fmu", "--json"]);
    let lin: serde_json::Value = serde_json::from_str(&lin).unwrap();
    let entry = |m: &str| lin[m][0][0].as_f64().unwrap();
    // x' = (k u - x) / tau with k = 1, tau = 0.5.
    for (m, value) in [("A", -2.0), ("B", 2.0), ("C", 1.0), ("D", 0.0)] {
        assert!((entry(m) - value).abs() < 1e-6, "{m} = {} in {lin}", entry(m));
    }
}
