//! The Spacecraft FMU of seed 000: FMPy runs it like fmusyn, its slew time and fault bound
//! behave as the seed's Fig. 3 describes, Case 1 designs the flange depth through
//! `fmusyn design`, and designs outside the physical range are one-line errors.

use fmusyn_tests::{bundled_problem_text, fmu, fmusyn, fmusyn_binary, json, python, workspace};
use orchestrator::trajectory::Trajectory;
use std::process::Command;

/// `fmusyn simulate` of the FMU for `stop` s with `starts`; the trajectory.
fn simulate(dir: &std::path::Path, stop: &str, starts: &[&str]) -> Trajectory {
    let out = dir.join("out.csv");
    let f = fmu("Spacecraft");
    let mut args = vec![
        "simulate",
        f.to_str().unwrap(),
        "--stop-time",
        stop,
        "--step",
        "0.01",
        "--output",
        out.to_str().unwrap(),
    ];
    if !starts.is_empty() {
        args.push("--start-values");
        args.extend(starts);
    }
    let o = fmusyn(dir, &args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    Trajectory::read_csv(&out).unwrap()
}

/// `name=value` start values from a JSON object of numbers.
fn assignments(map: &serde_json::Value) -> Vec<String> {
    map.as_object()
        .unwrap()
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect()
}

fn at(t: &Trajectory, name: &str, row: usize) -> f64 {
    t.row(row)[t.index(name).unwrap()]
}

#[test]
fn fmpy_gets_fmusyns_numbers_in_both_interfaces() {
    let dir = tempfile::tempdir().unwrap();
    // `section` is an FMI Integer: FMPy sets it through fmi2SetInteger.
    let ours = simulate(dir.path(), "15", &["delta1=-0.002", "section=2"]);
    let script = workspace().join("tests/python/fmpy_simulate.py");
    for kind in ["CoSimulation", "ModelExchange"] {
        let theirs = dir.path().join(format!("{kind}.csv"));
        let o = Command::new(python())
            .arg(&script)
            .arg(fmu("Spacecraft"))
            .args(["15", "0.01"])
            .arg(&theirs)
            .args(["--fmi-type", kind, "delta1=-0.002", "section=2"])
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "FMPy {kind}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let theirs = Trajectory::read_csv(&theirs).unwrap();
        assert_eq!(ours.names, theirs.names);
        // The response is a closed form of time: the same numbers in either interface.
        for name in [
            "theta",
            "theta_rate",
            "attitude_error",
            "degradation",
            "maneuver_time",
        ] {
            let j = ours.index(name).unwrap();
            for i in 0..ours.len().min(theirs.len()) {
                let (a, b) = (ours.row(i)[j], theirs.row(i)[j]);
                assert!(
                    (a - b).abs() <= 1e-12 * a.abs().max(1.0),
                    "{kind} {name} at {}: {a} vs {b}",
                    ours.time[i]
                );
            }
        }
    }
    // The slew ends near theta* and the fault leaves an error below its bound.
    let last = ours.len() - 1;
    let (error, bound) = (at(&ours, "attitude_error", last), at(&ours, "degradation", last));
    assert!(error > 0.0 && error <= bound, "error {error}, bound {bound}");
    let worst = (0..ours.len())
        .map(|i| at(&ours, "attitude_error", i))
        .fold(0.0, f64::max);
    assert!(worst <= bound, "{worst} > {bound}");
}

#[test]
fn deeper_flanges_tolerate_a_fault_much_better_for_a_little_slew_time() {
    // Fig. 3 of the seed: uniform depths 2.5 to 9 cm, a uniform depth error of -0.4 cm.
    // Reading (b) of the cross section behaves as the seed describes; the default (a)
    // changes the maneuver time by 100% over the range (docs/spacecraft.md has both).
    let dir = tempfile::tempdir().unwrap();
    let run = |section: &str, depth_cm: f64| {
        let xi1 = format!("xi1={}", depth_cm / 200.0);
        let t = simulate(dir.path(), "0.01", &[&xi1, "delta1=-0.002", section]);
        (at(&t, "maneuver_time", 0), at(&t, "degradation", 0))
    };
    let change = |(thin, deep): ((f64, f64), (f64, f64))| (thin.0 - deep.0) / deep.0;
    let b = (run("section=2", 2.5), run("section=2", 9.0));
    assert!(b.0.1 > 4.0 * b.1.1, "the degradation falls several-fold: {b:?}");
    assert!(
        (0.05..0.2).contains(&change(b)),
        "the maneuver time changes by about 10%: {b:?}"
    );
    let a = (run("section=1", 2.5), run("section=1", 9.0));
    assert!(change(a) > 0.9, "{a:?}");
}

#[test]
fn case_1_shortens_the_slew_within_the_depth_limits() {
    let dir = tempfile::tempdir().unwrap();
    let text = bundled_problem_text("models/spacecraft/problems/case1.toml", "Spacecraft");
    std::fs::write(dir.path().join("case1.toml"), text).unwrap();
    let o = fmusyn(dir.path(), &["design", "case1.toml", "--out", "out", "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = json(&dir.path().join("out/result.json"));
    assert_eq!(r["feasible"], true, "{r}");
    let (start, end) = (10.074742, r["f"].as_f64().unwrap());
    eprintln!("Case 1: maneuver time {end} s (uniform 10 cm: {start} s; seed 9.91915 s)");
    assert!(end < 9.95 && end > 9.5, "{end}");
    let mut starts = assignments(&r["design"]);
    starts.push("delta1=0".into());
    let refs: Vec<&str> = starts.iter().map(String::as_str).collect();
    let t = simulate(dir.path(), "0.01", &refs);
    assert!(
        (at(&t, "maneuver_time", 0) - end).abs() < 1e-9,
        "the design re-evaluates to its objective"
    );
    assert!(at(&t, "depth_min", 0) >= 0.02 - 1e-9 && at(&t, "depth_max", 0) <= 0.12 + 1e-9);
}

#[test]
fn the_depth_limits_are_the_spline_at_the_nodes() {
    // The [[linear_constraint]] rows of every case are h(x_k) of spline (35) at the 31
    // nodes, as coefficients of xi1..xi6: the basis evaluated by the model itself.
    let length = spacecraft::Data::default().length;
    for case in ["case1", "case2", "case3"] {
        let path = workspace().join(format!("models/spacecraft/problems/{case}.toml"));
        let p = orchestrator::design::Problem::load(&path).unwrap();
        let names: Vec<&str> = p.space.vars.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(names, ["xi1", "xi2", "xi3", "xi4", "xi5", "xi6"]);
        assert_eq!(p.linear_constraints.len(), 31, "{case}");
        for (k, row) in p.linear_constraints.iter().enumerate() {
            let x = length * k as f64 / 30.0;
            for (j, &a) in row.a.iter().enumerate() {
                let mut unit = [0.0; 6];
                unit[j] = 1.0;
                let basis = spacecraft::spline(&unit, x, length);
                assert!(
                    (a - basis).abs() < 1e-14,
                    "{case} {}: xi{} {a} vs {basis}",
                    row.name,
                    j + 1
                );
            }
            assert_eq!((row.lower, row.upper), (0.01, 0.06), "{case} {}", row.name);
        }
    }
}

#[test]
fn the_fault_l1_rows_are_the_fmu_rule_on_the_spline_basis() {
    // Each row of fault_l1.csv is spline (37) at x_k = k L/300 with its trapezoidal
    // weight, so the budget's sum is the FMU output fault_l1 at every fault.
    let length = spacecraft::Data::default().length;
    for case in ["case2", "case3"] {
        let path = workspace().join(format!("models/spacecraft/problems/{case}.toml"));
        let p = orchestrator::design::Problem::load(&path).unwrap();
        assert_eq!(p.fault_budgets.len(), 1, "{case}");
        let b = &p.fault_budgets[0];
        assert_eq!((b.rows.len(), b.upper), (301, 0.045), "{case}");
        for (k, (row, w)) in b.rows.iter().zip(&b.weights).enumerate() {
            let x = length * k as f64 / 300.0;
            let end = k == 0 || k == 300;
            assert_eq!(*w, if end { 0.05 } else { 0.1 }, "{case} row {k}");
            for (j, &a) in row.iter().enumerate() {
                let mut unit = [0.0; 6];
                unit[j] = 1.0;
                let basis = spacecraft::spline(&unit, x, length);
                assert!(
                    (a - basis).abs() < 1e-15,
                    "{case} row {k}: delta{} {a} vs {basis}",
                    j + 1
                );
            }
        }
    }
    let p = orchestrator::design::Problem::load(&workspace().join("models/spacecraft/problems/case2.toml"))
        .unwrap();
    let b = &p.fault_budgets[0];
    let dir = tempfile::tempdir().unwrap();
    let mut rng = fastrand::Rng::with_seed(5);
    for _ in 0..5 {
        let delta: Vec<f64> = [0.002, 0.02, 0.04, 0.04, 0.04, 0.04]
            .iter()
            .map(|w| w * (2.0 * rng.f64() - 1.0))
            .collect();
        let starts: Vec<String> = (delta.iter().enumerate())
            .map(|(j, v)| format!("delta{}={v}", j + 1))
            .collect();
        let refs: Vec<&str> = starts.iter().map(String::as_str).collect();
        let fmu_l1 = at(&simulate(dir.path(), "0.01", &refs), "fault_l1", 0);
        let rows = b.value(&delta);
        assert!((rows - fmu_l1).abs() <= 1e-13 * fmu_l1, "{rows} vs {fmu_l1}");
    }
}

#[test]
fn bad_linear_constraints_are_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let text = bundled_problem_text("models/spacecraft/problems/case1.toml", "Spacecraft");
    let cases = [
        (
            text.replace("\nxi6 = [", "\nxq6 = ["),
            "'xq6' is not a design variable",
        ),
        (
            text.replace("upper = 0.06\n", "upper = 0.005\n"),
            "are not ordered",
        ),
        // Depth 11.8 cm at every node, with xi1 at most 5 cm: nothing is feasible.
        (
            text.replace("lower = 0.01\n", "lower = 0.059\n")
                .replace("xi1 = [0.01, 0.06]", "xi1 = [0.01, 0.05]"),
            "leave no feasible design",
        ),
    ];
    for (k, (bad, message)) in cases.iter().enumerate() {
        assert_ne!(bad, &text, "case {k} changes the file");
        let name = format!("bad{k}.toml");
        std::fs::write(dir.path().join(&name), bad).unwrap();
        let o = fmusyn(dir.path(), &["design", &name, "--out", "out", "--quiet"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            o.status.code() == Some(1)
                && err.contains(&name)
                && err.contains(message)
                && err.trim().lines().count() == 1,
            "{name}: {err}"
        );
    }
}

#[test]
fn unphysical_designs_are_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let f = fmu("Spacecraft");
    for (start, expect) in [
        ("xi1=-0.01", "no physical section"),
        ("section=4", "value 4 for 'section' is above its max 3"),
        (
            "retained_modes=2.5",
            "start value 'retained_modes' = \"2.5\" is not an integer",
        ),
    ] {
        let o = fmusyn(
            dir.path(),
            &[
                "simulate",
                f.to_str().unwrap(),
                "--stop-time",
                "1",
                "--start-values",
                start,
            ],
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{start}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.contains("Spacecraft.fmu") && err.contains(expect),
            "{start}: {err}"
        );
    }
}

/// `case2.toml` cut down to short searches and designs, with `rounds` in place of its
/// round limit.
fn quick_case_2(rounds: &str) -> String {
    let mut text = bundled_problem_text("models/spacecraft/problems/case2.toml", "Spacecraft");
    for (from, to) in [
        ("rounds = 15", rounds),
        ("iterations = 30", "iterations = 8\nstarts = 2\nsamples = 40"),
        ("max_iterations = 40", "max_iterations = 4"),
    ] {
        assert!(text.contains(from), "case2.toml has {from}");
        text = text.replace(from, to);
    }
    text
}

#[test]
fn a_worst_case_run_resumes_after_its_last_round_as_if_never_stopped() {
    let dir = tempfile::tempdir().unwrap();
    let rounds = |out: &str| json(&dir.path().join(out).join("result.json"))["worst_case"]["rounds"].clone();
    let two = quick_case_2("rounds = 2\ntolerance = 0.0");
    std::fs::write(dir.path().join("two.toml"), &two).unwrap();
    let o = fmusyn(dir.path(), &["design", "two.toml", "--out", "whole", "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // One round, then the limit raised to two and the run resumed: round 2 only.
    std::fs::write(
        dir.path().join("two.toml"),
        quick_case_2("rounds = 1\ntolerance = 0.0"),
    )
    .unwrap();
    let o = fmusyn(dir.path(), &["design", "two.toml", "--out", "part", "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::write(dir.path().join("two.toml"), &two).unwrap();
    let o = fmusyn(dir.path(), &["design", "two.toml", "--out", "part", "--resume"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.code() == Some(1) && err.contains("changed since the checkpoint"),
        "{err}"
    );
    let o = fmusyn(
        dir.path(),
        &["design", "two.toml", "--out", "part", "--resume", "--force"],
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout.contains("round 2: ") && !stdout.contains("round 1: "),
        "{stdout}"
    );
    assert_eq!(rounds("part"), rounds("whole"), "bit-identical rounds");
    assert_eq!(rounds("part").as_array().unwrap().len(), 3);
    // Nothing is left to do now.
    let o = fmusyn(dir.path(), &["design", "two.toml", "--out", "part", "--resume"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.code() == Some(1) && err.contains("all 2 rounds are done already"),
        "{err}"
    );
}

#[test]
fn ctrl_c_keeps_the_finished_rounds_and_a_resume_completes_the_run() {
    use std::io::BufRead;
    let dir = tempfile::tempdir().unwrap();
    let rounds = |out: &str| json(&dir.path().join(out).join("result.json"))["worst_case"]["rounds"].clone();
    std::fs::write(
        dir.path().join("three.toml"),
        quick_case_2("rounds = 3\ntolerance = 0.0"),
    )
    .unwrap();
    let o = fmusyn(dir.path(), &["design", "three.toml", "--out", "whole", "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // SIGINT as soon as round 1 is printed: rounds 0 and 1 are kept, round 2 is not.
    let mut run = Command::new(fmusyn_binary())
        .current_dir(dir.path())
        .args(["design", "three.toml", "--out", "part"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Read to the end: the run prints its summary after the signal.
    let mut signalled = false;
    for line in std::io::BufReader::new(run.stdout.take().unwrap()).lines() {
        if !signalled && line.unwrap().starts_with("round 1: ") {
            let pid = run.id().to_string();
            assert!(
                Command::new("kill")
                    .args(["-INT", &pid])
                    .status()
                    .unwrap()
                    .success()
            );
            signalled = true;
        }
    }
    assert!(signalled, "round 1 was printed");
    let o = run.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success() && err.contains("interrupted; 2 finished rounds are in"),
        "{err}"
    );
    let checkpoint = json(&dir.path().join("part/checkpoint.json"));
    assert_eq!(checkpoint["rounds"].as_array().unwrap().len(), 2);
    let o = fmusyn(
        dir.path(),
        &["design", "three.toml", "--out", "part", "--resume", "--quiet"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(rounds("part"), rounds("whole"), "bit-identical rounds");
}

#[test]
fn the_worst_case_search_reports_its_rounds_and_a_fault_within_the_limits() {
    let dir = tempfile::tempdir().unwrap();
    let text = quick_case_2("rounds = 1");
    std::fs::write(dir.path().join("case2.toml"), &text).unwrap();
    let o = fmusyn(dir.path(), &["design", "case2.toml", "--out", "out"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout.contains("round 0: E_m -  E_M ") && stdout.contains("round 1: E_m "),
        "{stdout}"
    );
    let r = json(&dir.path().join("out/result.json"));
    let wc = &r["worst_case"];
    let rounds = wc["rounds"].as_array().unwrap();
    assert_eq!(rounds.len(), 2, "{wc}");
    let (e_min, e_max) = (
        rounds[1]["e_min"].as_f64().unwrap(),
        rounds[1]["e_max"].as_f64().unwrap(),
    );
    // Every search starts from the faults already known, so E_M >= E_m.
    assert!(e_max >= e_min && e_min > 0.0, "{e_min} {e_max}");
    assert_eq!(wc["fault_index"].as_f64().unwrap(), e_max);
    // The worst fault meets the limits and gives E_M as the FMU's degradation bound.
    let mut starts = assignments(&r["design"]);
    starts.extend(assignments(&wc["worst"]));
    let refs: Vec<&str> = starts.iter().map(String::as_str).collect();
    let t = simulate(dir.path(), "0.01", &refs);
    let tol = 1e-9;
    assert!(at(&t, "fault_min", 0) >= -0.002 - tol && at(&t, "fault_max", 0) <= 0.002 + tol);
    assert!(at(&t, "fault_l1", 0) <= 0.045 + tol);
    assert!(
        (at(&t, "degradation", 0) - e_max).abs() <= 1e-12 * e_max,
        "{} vs {e_max}",
        at(&t, "degradation", 0)
    );
    // A worst-case problem designs FMU parameters only.
    let with_gains = text.replace(
        "[objective]",
        "[controller]\ncontrols = [\"u\"]\nmeasured = [\"theta\"]\nkx = [[0.0]]\n\n[objective]",
    );
    std::fs::write(dir.path().join("bad.toml"), with_gains).unwrap();
    let o = fmusyn(dir.path(), &["design", "bad.toml", "--out", "bad"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.code() == Some(1) && err.contains("bad.toml") && err.contains("leave [controller] out"),
        "{err}"
    );
}
