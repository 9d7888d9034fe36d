//! Isolated mode (`--isolated`): FMU calls in worker processes give the in-process results
//! bit for bit, and an FMU that crashes with a signal or never returns from a step costs
//! failed line-search trials, logged and reported, not the run.

use fmusyn_tests::{
    LAG_PI_PROBLEM, fmusyn, fmusyn_binary, json, lag_fmu, lag_pi_problem_halving, launcher_problem,
    truss_problem,
};
use std::os::unix::process::ExitStatusExt;
use std::process::{Command, Stdio};

/// The fields of a result that must not depend on where the FMU ran.
fn outcome(r: &serde_json::Value) -> serde_json::Value {
    serde_json::json!([
        r["design"],
        r["f"],
        r["g"],
        r["status"],
        r["iterations"],
        r["simulations"],
        r["constraints"]
    ])
}

#[test]
fn isolated_runs_give_the_in_process_results_bit_for_bit() {
    let (lag, _) = lag_fmu(&[]);
    std::fs::write(lag.path().join("pi.toml"), LAG_PI_PROBLEM).unwrap();
    let dir = tempfile::tempdir().unwrap();
    // The launcher runs a linear stage (linearized in the workers) and a nonlinear one;
    // the truss designs FMU parameters (one linearization per parameter value).
    let problems = [
        lag.path().join("pi.toml"),
        launcher_problem(dir.path()),
        truss_problem(dir.path(), "gt.toml"),
    ];
    for p in &problems {
        let run = |out: &str, isolated: bool| {
            let mut args = vec![
                "design",
                p.to_str().unwrap(),
                "--out",
                out,
                "--quiet",
                "--max-iterations",
                "6",
            ];
            if isolated {
                args.push("--isolated");
            }
            let o = fmusyn(dir.path(), &args);
            assert!(
                o.status.success(),
                "{args:?}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            json(&dir.path().join(out).join("result.json"))
        };
        let (inside, isolated) = (run("inside", false), run("isolated", true));
        assert_eq!(outcome(&inside), outcome(&isolated), "{}", p.display());
        let workers = &isolated["stages"].as_array().unwrap().last().unwrap()["workers"];
        assert!(workers["started"].as_u64().unwrap() >= 1, "{workers}");
        assert_eq!(workers["lost"], 0);
        assert!(inside["stages"][0].get("workers").is_none());
    }
}

#[test]
fn a_crashing_fmu_kills_a_worker_not_the_run() {
    // The step segfaults once the control exceeds 1.2, which the unconstrained design
    // needs briefly.
    let (dir, _) = lag_fmu(&["CRASH_ABOVE=1.2"]);
    std::fs::write(dir.path().join("pi.toml"), lag_pi_problem_halving()).unwrap();
    let inside = fmusyn(dir.path(), &["design", "pi.toml", "--out", "inside", "--quiet"]);
    assert_eq!(
        inside.status.signal(),
        Some(11),
        "in-process, the crash ends the run"
    );

    let o = fmusyn(dir.path(), &["design", "pi.toml", "--out", "out", "--isolated"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains(
            "failed, backtracking: scenario 'step': the FMU's worker process died from signal 11 (SIGSEGV)"
        ),
        "the log says so: {err}"
    );
    let r = json(&dir.path().join("out/result.json"));
    let failed = r["failed_trials"].as_array().unwrap();
    assert!(!failed.is_empty());
    for f in failed {
        assert!(f["error"].as_str().unwrap().contains("SIGSEGV"), "{f}");
        assert!(f["iteration"].as_u64().unwrap() >= 1 && f["xi"].as_f64().unwrap() <= 1.0);
    }
    // A failed trial may lose more than one worker (sensitivities run in parallel).
    assert!(r["stages"][0]["workers"]["lost"].as_u64().unwrap() as usize >= failed.len());
    assert_eq!(r["stages"][0]["failed_trials"], failed.len());
    let (start, end) = (
        r["initial"]["max_violation"].as_f64().unwrap(),
        r["max_violation"].as_f64().unwrap(),
    );
    assert!(
        end < 0.5 * start,
        "the run went on and made progress: {start} -> {end}"
    );
}

#[test]
fn a_hanging_fmu_is_killed_after_the_timeout() {
    let (dir, _) = lag_fmu(&["HANG_ABOVE=1.2"]);
    std::fs::write(dir.path().join("pi.toml"), lag_pi_problem_halving()).unwrap();
    let args = [
        "design",
        "pi.toml",
        "--out",
        "out",
        "--quiet",
        "--isolated",
        "--timeout",
        "0.3",
        "--max-iterations",
        "3",
    ];
    let o = fmusyn(dir.path(), &args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("no answer from the FMU within 0.3 s"), "{err}");
    let r = json(&dir.path().join("out/result.json"));
    let failed = r["failed_trials"].as_array().unwrap();
    assert!(!failed.is_empty(), "{r}");
    assert!(r["stages"][0]["workers"]["lost"].as_u64().unwrap() as usize >= failed.len());
    assert_eq!(r["iterations"], 3);
}

#[test]
fn check_reports_a_crash_in_one_line() {
    let (dir, _) = lag_fmu(&["CRASH_ABOVE=1.2"]);
    std::fs::write(dir.path().join("pi.toml"), LAG_PI_PROBLEM).unwrap();
    std::fs::write(
        dir.path().join("hot.json"),
        r#"{"design": {"ki[1,1]": 20.0, "kx[1,1]": 0.0}}"#,
    )
    .unwrap();
    let o = fmusyn(
        dir.path(),
        &["check", "pi.toml", "--design", "hot.json", "--isolated"],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("pi.toml")
            && err.contains("scenario 'step': the FMU's worker process died from signal 11"),
        "{err}"
    );
    for bad in ["0", "-1", "inf", "nan"] {
        let o = fmusyn(
            dir.path(),
            &[
                "check",
                "pi.toml",
                "--design",
                "hot.json",
                "--isolated",
                "--timeout",
                bad,
            ],
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            o.status.code() == Some(1) && err.contains("--timeout must be a positive"),
            "{bad}: {err}"
        );
    }
    let o = fmusyn(
        dir.path(),
        &["check", "pi.toml", "--design", "hot.json", "--timeout", "5"],
    );
    assert_eq!(o.status.code(), Some(2), "--timeout needs --isolated");
}

#[test]
fn a_worker_refuses_a_broken_conversation_without_panicking() {
    for input in [&b""[..], b"\x05\x00\x00\x00garbage", b"\xff\xff\xff\xff"] {
        let mut child = Command::new(fmusyn_binary())
            .arg("worker")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        use std::io::Write;
        child.stdin.take().unwrap().write_all(input).unwrap();
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{input:?}: {err}");
        assert!(
            err.starts_with("fmusyn: error: worker: ") && !err.contains("panicked"),
            "{input:?}: {err}"
        );
    }
}
