//! Hostile FMUs and inputs, round 2: containment of libraries and output files, one run
//! per output folder, processes that end or are killed, and what the FMU prints.

use fmusyn_tests::{
    LAG_PI_PROBLEM, fmusyn, fmusyn_binary, json, lag_fmu, lag_pi_problem_halving, workspace, zip_with,
};
use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use zip::write::SimpleFileOptions;

fn lag_xml() -> String {
    std::fs::read_to_string(workspace().join("tests/c/lag.xml")).unwrap()
}

/// The Lag FMU's archive with its model description replaced by `xml`.
fn lag_with_xml(dir: &Path, name: &str, xml: &str) -> std::path::PathBuf {
    let (_keep, built) = lag_fmu(&[]);
    let mut so = Vec::new();
    let mut z = zip::ZipArchive::new(std::fs::File::open(&built).unwrap()).unwrap();
    std::io::copy(&mut z.by_name("binaries/linux64/lag.so").unwrap(), &mut so).unwrap();
    let path = dir.join(name);
    zip_with(
        &path,
        &[
            ("modelDescription.xml", xml.as_bytes()),
            ("binaries/linux64/lag.so", &so),
        ],
    );
    path
}

/// `fmusyn design PROBLEM --out OUT --quiet --max-iterations ITERATIONS` in `dir`.
fn quiet_design(dir: &Path, problem: &str, out: &str, iterations: &str) -> std::process::Output {
    let args = [
        "design",
        problem,
        "--out",
        out,
        "--quiet",
        "--max-iterations",
        iterations,
    ];
    fmusyn(dir, &args)
}

/// A design on the PI problem (`out` in the returned folder) whose FMU hangs in its
/// first step, started with `extra` arguments.
fn hanging_design(extra: &[&str]) -> (tempfile::TempDir, std::process::Child) {
    let (dir, _) = lag_fmu(&["HANG_ABOVE=-1.0"]);
    std::fs::write(dir.path().join("pi.toml"), LAG_PI_PROBLEM).unwrap();
    let child = Command::new(fmusyn_binary())
        .current_dir(dir.path())
        .args(["design", "pi.toml", "--out", "out", "--quiet"])
        .args(extra)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    (dir, child)
}

/// Asserts a one-line failure with exit code 1 that says `what`; returns stderr.
fn one_line_failure(o: &std::process::Output, what: &str) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(
        !err.contains("panicked") && err.contains(what),
        "{err:?} should say {what:?}"
    );
    err
}

#[test]
fn a_model_identifier_that_leaves_the_archive_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let xml = lag_xml().replace("modelIdentifier=\"lag\"", "modelIdentifier=\"../../../x/marker\"");
    let f = lag_with_xml(d.path(), "Escape.fmu", &xml);
    let o = fmusyn(d.path(), &["info", f.to_str().unwrap()]);
    one_line_failure(
        &o,
        "modelIdentifier \"../../../x/marker\" is not a plain file name",
    );
}

#[test]
fn duplicate_names_and_a_null_instance_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let xml = lag_xml().replace("name=\"tau\"", "name=\"k\"");
    let f = lag_with_xml(d.path(), "Twice.fmu", &xml);
    one_line_failure(
        &fmusyn(d.path(), &["info", f.to_str().unwrap()]),
        "two ScalarVariables are named 'k'",
    );

    // Two entries of one name: written under two names of one length, then renamed.
    let xml = lag_xml();
    let path = d.path().join("Entries.fmu");
    zip_with(
        &path,
        &[
            ("modelDescription.xml", xml.as_bytes()),
            ("modelDescription.xmX", xml.as_bytes()),
        ],
    );
    let mut patched = std::fs::read(&path).unwrap();
    let from = b"modelDescription.xmX";
    let mut i = 0;
    while let Some(at) = patched[i..].windows(from.len()).position(|w| w == from) {
        patched[i + at + from.len() - 1] = b'l';
        i += at + from.len();
    }
    std::fs::write(&path, &patched).unwrap();
    let info = |path: &Path| fmusyn(d.path(), &["info", path.to_str().unwrap()]);
    one_line_failure(&info(&path), "have the same name");

    // A spelling of the same entry with "./".
    let path = d.path().join("Dots.fmu");
    zip_with(
        &path,
        &[
            ("modelDescription.xml", xml.as_bytes()),
            ("./modelDescription.xml", xml.as_bytes()),
        ],
    );
    one_line_failure(&info(&path), "appears twice");

    // The C FMU returns NULL for a GUID that is not its own.
    let xml = lag_xml().replace(
        "{8c4e810f-3df3-4a00-8276-176fa3c9f000}",
        "{00000000-0000-0000-0000-000000000000}",
    );
    let f = lag_with_xml(d.path(), "Guid.fmu", &xml);
    one_line_failure(
        &fmusyn(d.path(), &["simulate", f.to_str().unwrap()]),
        "fmi2Instantiate returned NULL",
    );
}

#[test]
fn a_model_description_that_inflates_past_the_cap_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let path = d.path().join("Bomb.fmu");
    let mut w = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    w.start_file("modelDescription.xml", SimpleFileOptions::default())
        .unwrap();
    let spaces = vec![b' '; 1 << 20];
    for _ in 0..300 {
        w.write_all(&spaces).unwrap();
    }
    w.finish().unwrap();
    assert!(
        std::fs::metadata(&path).unwrap().len() < 2 << 20,
        "a small archive"
    );
    let o = fmusyn(d.path(), &["info", path.to_str().unwrap()]);
    one_line_failure(&o, "modelDescription.xml inflates to more than 268435456 bytes");
}

#[test]
fn named_pipes_are_refused_without_blocking() {
    let d = tempfile::tempdir().unwrap();
    let pipe = d.path().join("pipe.fmu");
    assert!(Command::new("mkfifo").arg(&pipe).status().unwrap().success());
    for args in [
        vec!["info", "pipe.fmu"],
        vec!["design", "pipe.fmu", "--out", "out"],
        vec!["simulate", "pipe.fmu"],
    ] {
        let mut child = Command::new(fmusyn_binary())
            .current_dir(d.path())
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let start = Instant::now();
        while child.try_wait().unwrap().is_none() {
            if start.elapsed() > Duration::from_secs(10) {
                child.kill().unwrap();
                panic!("fmusyn {args:?} blocks on a named pipe");
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        one_line_failure(
            &child.wait_with_output().unwrap(),
            "a named pipe, not a regular file",
        );
    }
}

#[test]
fn file_names_from_problem_names_stay_in_the_output_folder() {
    let (dir, _) = lag_fmu(&[]);
    let target = tempfile::tempdir().unwrap();
    let evil = format!("/../../../../../../../..{}/evil", target.path().display());
    let problem = LAG_PI_PROBLEM.replace("name = \"step\"", &format!("name = {evil:?}"));
    std::fs::write(dir.path().join("pi.toml"), &problem).unwrap();
    let o = quiet_design(dir.path(), "pi.toml", "out", "1");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!target.path().join("evil.svg").exists(), "a file outside --out");
    let plots: Vec<String> = std::fs::read_dir(dir.path().join("out"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.starts_with("scenario_") && n.ends_with("evil.svg"))
        .collect();
    assert_eq!(plots.len(), 1, "the plot is in --out under a safe name");

    let long = "s".repeat(100_000);
    let problem = LAG_PI_PROBLEM.replace("name = \"step\"", &format!("name = \"{long}\""));
    std::fs::write(dir.path().join("long.toml"), &problem).unwrap();
    let o = fmusyn(dir.path(), &["design", "long.toml", "--out", "long"]);
    let err = one_line_failure(&o, "is 100000 bytes long; names have at most 200");
    assert!(err.len() < 400, "the message does not repeat the name: {err}");
}

#[test]
fn a_second_run_on_one_output_folder_is_refused_and_names_the_holder() {
    // The first run hangs in its first step, in process, holding the lock.
    let (dir, mut first) = hanging_design(&[]);
    let lock = dir.path().join("out/fmusyn.lock");
    let start = Instant::now();
    while !std::fs::read_to_string(&lock).is_ok_and(|s| s.contains("pid")) {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "the first run took no lock"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = fmusyn(dir.path(), &["design", "pi.toml", "--out", "out"]);
    let err = one_line_failure(&o, "another run uses this output folder");
    assert!(
        err.contains(&format!("pid {}: fmusyn design pi.toml", first.id())),
        "{err}"
    );
    first.kill().unwrap();
    first.wait().unwrap();
    // The kernel dropped the lock with the process: a new run goes ahead.
    let o = fmusyn(dir.path(), &["design", "pi.toml", "--out", "out", "--resume"]);
    assert!(
        !String::from_utf8_lossy(&o.stderr).contains("another run"),
        "a killed run leaves no stale lock"
    );
}

#[test]
fn an_fmu_that_calls_exit_fails_the_run_and_keeps_what_was_computed() {
    let (dir, _) = lag_fmu(&["EXIT_ABOVE=1.2"]);
    std::fs::write(dir.path().join("pi.toml"), lag_pi_problem_halving()).unwrap();
    let o = fmusyn(dir.path(), &["design", "pi.toml", "--out", "out", "--quiet"]);
    one_line_failure(&o, "the FMU ended the process (exit) inside fmi2DoStep");
    let r = json(&dir.path().join("out/result.json"));
    assert_eq!(r["status"], "Failed");
    assert!(r["design"]["ki[1,1]"].is_number(), "{r}");

    // simulate: the rows before the exit are on stdout.
    let csv = "time,u\n0,0\n0.5,0\n0.5,2\n2,2\n";
    std::fs::write(dir.path().join("u.csv"), csv).unwrap();
    let o = fmusyn(dir.path(), &["simulate", "Lag.fmu", "--input", "u.csv"]);
    one_line_failure(&o, "inside fmi2DoStep");
    let out = String::from_utf8_lossy(&o.stdout);
    let rows: Vec<&str> = out.lines().collect();
    assert_eq!(rows[0], "\"time\",\"y\"");
    assert!(rows.len() > 40, "the rows up to t = 0.5 are kept: {}", rows.len());
}

#[test]
fn what_the_fmu_prints_stays_out_of_our_stdout() {
    let (dir, _) = lag_fmu(&["PRINT_STDOUT"]);
    let o = fmusyn(dir.path(), &["simulate", "Lag.fmu", "--stop-time", "0.1"]);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(out.lines().next(), Some("\"time\",\"y\""));
    assert_eq!(out.lines().count(), 12, "{out}");
    assert!(
        out.lines()
            .skip(1)
            .all(|l| l.split(',').all(|v| v.parse::<f64>().is_ok())),
        "{out}"
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("lag: stepping from t = 0"));
}

#[test]
fn terminate_is_called_and_a_crash_when_freeing_loses_no_result() {
    let (dir, _) = lag_fmu(&["CRASH_IN_FREE"]);
    let log = dir.path().join("terminate.log");
    std::fs::write(dir.path().join("pi.toml"), LAG_PI_PROBLEM).unwrap();
    let o = Command::new(fmusyn_binary())
        .current_dir(dir.path())
        .env("LAG_TERMINATE_LOG", &log)
        .args([
            "design",
            "pi.toml",
            "--out",
            "out",
            "--quiet",
            "--max-iterations",
            "2",
        ])
        .output()
        .unwrap();
    use std::os::unix::process::ExitStatusExt;
    assert_eq!(o.status.signal(), Some(11), "fmi2FreeInstance crashes at the end");
    let r = json(&dir.path().join("out/result.json"));
    assert_eq!(
        r["iterations"], 2,
        "the results were written before the instances were freed"
    );
    let terminated = std::fs::read_to_string(&log).unwrap().lines().count();
    assert_eq!(
        terminated as u64,
        r["simulations"].as_u64().unwrap(),
        "fmi2Terminate ends every simulation"
    );
}

#[test]
fn sigterm_saves_the_rows_and_removes_the_unpack_folder() {
    let (dir, _) = lag_fmu(&["HANG_ABOVE=1.5"]);
    let temp = tempfile::tempdir().unwrap();
    // A stale folder of a process that is gone is removed by the next run.
    let stale = temp.path().join("fmusyn-99999999-old");
    std::fs::create_dir(&stale).unwrap();
    std::fs::write(dir.path().join("u.csv"), "time,u\n0,0\n0.5,0\n0.5,2\n2,2\n").unwrap();
    let child = Command::new(fmusyn_binary())
        .current_dir(dir.path())
        .env("TMPDIR", temp.path())
        .args(["simulate", "Lag.fmu", "--input", "u.csv", "--output", "y.csv"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(800));
    assert!(!stale.exists(), "the stale folder is removed");
    let own: Vec<_> = std::fs::read_dir(temp.path()).unwrap().collect();
    assert_eq!(own.len(), 1, "the run's own unpack folder");
    assert!(
        Command::new("kill")
            .args(["-TERM", &child.id().to_string()])
            .status()
            .unwrap()
            .success()
    );
    let o = child.wait_with_output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("interrupted"));
    assert_eq!(std::fs::read_dir(temp.path()).unwrap().count(), 0, "no debris");
    let rows = std::fs::read_to_string(dir.path().join("y.csv")).unwrap();
    assert!(rows.lines().count() > 40, "the rows up to the hang are kept");
}

#[test]
fn workers_die_with_their_parent() {
    let (_dir, mut parent) = hanging_design(&["--isolated", "--timeout", "1000"]);
    let children = |pid: u32| -> Vec<u32> {
        let mut found = Vec::new();
        for e in std::fs::read_dir("/proc").unwrap().flatten() {
            let Ok(stat) = std::fs::read_to_string(e.path().join("stat")) else {
                continue;
            };
            let fields: Vec<&str> = stat
                .rsplit_once(')')
                .map_or("", |s| s.1)
                .split_whitespace()
                .collect();
            if fields.get(1) == Some(&pid.to_string().as_str()) {
                found.push(e.file_name().to_string_lossy().parse().unwrap());
            }
        }
        found
    };
    let start = Instant::now();
    let workers = loop {
        let w = children(parent.id());
        if !w.is_empty() {
            break w;
        }
        assert!(start.elapsed() < Duration::from_secs(20), "no worker started");
        std::thread::sleep(Duration::from_millis(20));
    };
    std::thread::sleep(Duration::from_millis(500));
    parent.kill().unwrap();
    parent.wait().unwrap();
    let start = Instant::now();
    while workers.iter().any(|w| Path::new(&format!("/proc/{w}")).exists()) {
        let zombie = workers
            .iter()
            .all(|w| std::fs::read_to_string(format!("/proc/{w}/stat")).map_or(true, |s| s.contains(") Z ")));
        if zombie {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(3),
            "a worker outlived its parent"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    eprintln!(
        "{} workers ended {:.0} ms after their parent was killed",
        workers.len(),
        start.elapsed().as_secs_f64() * 1e3
    );
}

#[test]
fn a_checkpoint_that_does_not_fit_the_problem_is_refused() {
    let (dir, _) = lag_fmu(&[]);
    std::fs::write(dir.path().join("pi.toml"), LAG_PI_PROBLEM).unwrap();
    let o = quiet_design(dir.path(), "pi.toml", "out", "1");
    assert!(o.status.success());
    let path = dir.path().join("out/checkpoint.json");
    let mut c = json(&path);
    c["stage"] = 0.into();
    c["stages"] = serde_json::json!([]);
    c["state"]["kappa"].as_array_mut().unwrap().pop();
    std::fs::write(&path, c.to_string()).unwrap();
    let o = fmusyn(dir.path(), &["design", "pi.toml", "--out", "out", "--resume"]);
    one_line_failure(&o, "the design has 1 values; the problem has 2 design variables");
    c["state"]["kappa"] = serde_json::json!([0.5, 0.25]);
    c["state"]["metric"] = serde_json::json!([1.0]);
    std::fs::write(&path, c.to_string()).unwrap();
    let o = fmusyn(dir.path(), &["design", "pi.toml", "--out", "out", "--resume"]);
    one_line_failure(&o, "the metric has 1 entries, not 4");
}

#[test]
fn many_scenarios_are_plotted_as_a_summary() {
    let (dir, _) = lag_fmu(&[]);
    let one = &LAG_PI_PROBLEM[LAG_PI_PROBLEM.find("[[scenario]]").unwrap()..];
    let mut problem = LAG_PI_PROBLEM[..LAG_PI_PROBLEM.find("[[scenario]]").unwrap()].to_owned();
    for k in 0..60 {
        problem.push_str(
            &one.replace("name = \"step\"", &format!("name = \"step{k}\""))
                .replace("stop_time = 4.0", "stop_time = 1.0"),
        );
    }
    std::fs::write(dir.path().join("many.toml"), &problem).unwrap();
    let o = quiet_design(dir.path(), "many.toml", "out", "0");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let names: Vec<String> = std::fs::read_dir(dir.path().join("out"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names.iter().filter(|n| n.starts_with("scenario_")).count(), 50);
    assert!(names.iter().any(|n| n == "scenarios.svg"), "{names:?}");
}
