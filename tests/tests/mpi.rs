//! `--mpi` end to end under `mpirun --oversubscribe`: a design on 1 to 4 ranks is the
//! design of one process bit for bit, so are a sweep and a worst-case search (whose cell
//! designs and local searches run whole on the ranks), a run killed with `kill -9`
//! resumes on another rank count to the same design, and a build without the feature
//! says so.

use fmusyn_tests::{
    FAULT_TRAP, SMALL_SWEEP, c_fmu, fmusyn, fmusyn_ok, gt_sweep, json, launcher_energy_problem,
    launcher_problem, mpirun,
};
use serde_json::Value;
use std::path::Path;
use std::process::Output;

fn succeeded(o: &Output, what: &str) {
    assert!(
        o.status.success(),
        "{what} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// `result.json` without what depends on the clock.
fn timeless(mut r: Value) -> Value {
    fn strip(v: &mut Value) {
        match v {
            Value::Object(map) => {
                map.retain(|k, _| !(k.ends_with("_s") || k == "timing"));
                map.values_mut().for_each(strip);
            }
            Value::Array(items) => items.iter_mut().for_each(strip),
            _ => {}
        }
    }
    strip(&mut r);
    r
}

/// A history file (`history.csv`, a sweep's `start-K.csv`) without its time column.
fn timeless_rows(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').map_or(l, |(head, _)| head).to_owned())
        .collect()
}

#[test]
fn a_design_on_any_number_of_ranks_is_the_design_of_one_process() {
    let dir = tempfile::tempdir().unwrap();
    let problem = launcher_problem(dir.path());
    let p = problem.to_str().unwrap();
    fmusyn_ok(dir.path(), &["design", p, "--out", "one", "--quiet"]);
    let one = json(&dir.path().join("one/result.json"));
    assert!(
        timeless_rows(&dir.path().join("one/history.csv")).len() > 5,
        "a run of a few iterations"
    );
    // Each rank may also run the FMU in isolated workers of its own.
    let runs = [(1, false), (2, false), (3, false), (3, true), (4, false)];
    for (ranks, isolated) in runs {
        let out = format!("ranks-{ranks}-{isolated}");
        let mut args = vec!["design", p, "--out", &out, "--quiet", "--mpi"];
        if isolated {
            args.push("--isolated");
        }
        let o = mpirun(ranks, dir.path(), &args);
        succeeded(&o, &format!("the design on {ranks} ranks"));
        let r = json(&dir.path().join(&out).join("result.json"));
        assert_eq!(r["design"], one["design"], "{ranks} ranks: another design");
        assert_eq!(timeless(r), timeless(one.clone()), "{ranks} ranks");
        assert_eq!(
            timeless_rows(&dir.path().join(&out).join("history.csv")),
            timeless_rows(&dir.path().join("one/history.csv")),
            "{ranks} ranks"
        );
    }
}

#[test]
fn a_sweep_on_ranks_is_the_sweep_of_one_process() {
    let dir = tempfile::tempdir().unwrap();
    let problem = gt_sweep(dir.path(), SMALL_SWEEP);
    let p = problem.to_str().unwrap();
    let args = |out: &'static str| ["sweep", p, "--out", out, "--max-iterations", "40", "--quiet"];
    fmusyn_ok(dir.path(), &args("one"));
    let mut on_ranks = args("ranks").to_vec();
    on_ranks.push("--mpi");
    succeeded(&mpirun(3, dir.path(), &on_ranks), "the sweep on 3 ranks");
    // Each cell's `check` command names the output folder; the rest is the same.
    let sweep = |out: &str| {
        let mut s = timeless(json(&dir.path().join(out).join("sweep.json")));
        for c in s["cells"].as_array_mut().unwrap() {
            c.as_object_mut().unwrap().remove("check");
        }
        s
    };
    let one = sweep("one");
    assert_eq!(one["cells"].as_array().unwrap().len(), 2);
    assert_eq!(sweep("ranks"), one);
    // Each cell design ran whole on a rank: its file and history are the same too.
    for cell in ["cell-01", "cell-02"] {
        for file in ["start-0.json", "start-1.json"] {
            let start = |out: &str| timeless(json(&dir.path().join(out).join(cell).join(file)));
            assert_eq!(start("ranks"), start("one"), "{cell}/{file}");
        }
        let csv = |out: &str| timeless_rows(&dir.path().join(out).join(cell).join("start-0.csv"));
        assert_eq!(csv("ranks"), csv("one"), "{cell}/start-0.csv");
    }
}

#[test]
fn a_worst_case_search_on_ranks_is_the_search_of_one_process() {
    let (dir, _fmu) = c_fmu("fault_trap", "FaultTrap.fmu", &[]);
    std::fs::write(dir.path().join("trap.toml"), FAULT_TRAP).unwrap();
    fmusyn_ok(dir.path(), &["design", "trap.toml", "--out", "one", "--quiet"]);
    let one = timeless(json(&dir.path().join("one/result.json")));
    assert!(
        one["worst_case"]["rounds"][0]["search"]["starts"]
            .as_u64()
            .unwrap()
            > 1,
        "local searches to send to the ranks"
    );
    for ranks in [2, 4] {
        let out = format!("ranks-{ranks}");
        let args = ["design", "trap.toml", "--out", &out, "--quiet", "--mpi"];
        succeeded(
            &mpirun(ranks, dir.path(), &args),
            &format!("the search on {ranks} ranks"),
        );
        let r = timeless(json(&dir.path().join(&out).join("result.json")));
        assert_eq!(r, one, "{ranks} ranks");
    }
}

#[test]
fn a_run_killed_on_two_ranks_resumes_on_three_to_the_same_design() {
    let dir = tempfile::tempdir().unwrap();
    let problem = launcher_energy_problem(dir.path());
    let p = problem.to_str().unwrap();
    fmusyn_ok(dir.path(), &["design", p, "--out", "one", "--quiet"]);
    assert!(
        json(&dir.path().join("one/result.json"))["iterations"]
            .as_u64()
            .unwrap()
            > 10
    );
    // A run stopped by kill -9 on mpirun after a few iterations (no signal reaches
    // fmusyn first) leaves its checkpoint.
    let mut child = std::process::Command::new("mpirun")
        .current_dir(dir.path())
        .args(["--oversubscribe", "-n", "2"])
        .arg(fmusyn_tests::fmusyn_mpi_binary())
        .args(["design", p, "--out", "killed", "--quiet", "--mpi"])
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let checkpoint = dir.path().join("killed/checkpoint.json");
    let t0 = std::time::Instant::now();
    let iteration = || -> u64 {
        std::fs::read_to_string(&checkpoint)
            .ok()
            .and_then(|t| serde_json::from_str::<Value>(&t).ok())
            .and_then(|c| c["state"]["iteration"].as_u64())
            .unwrap_or(0)
    };
    while iteration() < 2 {
        assert!(t0.elapsed().as_secs() < 120, "no checkpoint of iteration 2");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    // The ranks mpirun started notice that it is gone and end.
    let alive = || {
        std::process::Command::new("pgrep")
            .args(["-f", p])
            .output()
            .unwrap()
            .status
            .success()
    };
    while alive() {
        assert!(t0.elapsed().as_secs() < 120, "the ranks outlived mpirun");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert!(
        !dir.path().join("killed/result.json").exists(),
        "the run ended before it was killed"
    );
    let o = mpirun(
        3,
        dir.path(),
        &["design", p, "--out", "killed", "--quiet", "--mpi", "--resume"],
    );
    succeeded(&o, "the resumed run on 3 ranks");
    let (a, b) = (
        json(&dir.path().join("one/result.json")),
        json(&dir.path().join("killed/result.json")),
    );
    assert_eq!(a["design"], b["design"], "bit-identical design");
    assert_eq!(a["iterations"], b["iterations"]);
}

#[test]
fn a_build_without_mpi_refuses_the_flag_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let problem = launcher_problem(dir.path());
    let o = fmusyn(
        dir.path(),
        &["design", problem.to_str().unwrap(), "--out", "out", "--mpi"],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains("built without MPI"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}
