//! The DRAPER I truss FMU against seed 001: the open-loop output response under the
//! unit white-noise disturbances at node 1, through the FMU's linearization and the
//! design loop's variance computation.

use fmusyn_tests::{SMALL_SWEEP, fmu, gt_sweep, truss_problem};
use orchestrator::design::{Evaluator, Problem};
use orchestrator::fmu::Fmu;

/// Open loop (static output feedback with zero gains on the six colocated rate sensors),
/// all areas equal to `area`.
fn open_loop(area: f64) -> String {
    let areas: Vec<String> = (1..=12).map(|i| format!("A{i} = {area}")).collect();
    format!(
        r#"
[plant]
fmu = "{}"
start_values = {{ {} }}

[controller]
controls = ["u7", "u8", "u9", "u10", "u11", "u12"]
measured = ["rate7", "rate8", "rate9", "rate10", "rate11", "rate12"]
kx = {:?}

[[variance]]
name = "line of sight"
from = ["w1", "w2"]
to = ["los_x", "los_y"]
bound = 1e-5
"#,
        fmu("Truss").display(),
        areas.join(", "),
        vec![vec![0.0; 6]; 6]
    )
}

fn response(area: f64) -> f64 {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("open.toml");
    std::fs::write(&path, open_loop(area)).unwrap();
    let problem = Problem::load(&path).unwrap();
    let fmu = Fmu::open(&problem.fmu).unwrap();
    let ev = Evaluator::new(&problem, &fmu).unwrap();
    let point = ev.evaluate(&problem.space.get(&problem.controller)).unwrap();
    point.lti[0].measure
}

#[test]
fn open_loop_output_response_reproduces_the_seed() {
    // Seed 001, section 5.2: E[y_d' y_d] with K = 0 and all areas equal.
    let mut at = Vec::new();
    for (area, seed) in [(120.0, 2.067e-5), (90.0, 3.674e-5), (60.0, 8.266e-5)] {
        let e = response(area);
        eprintln!("A = {area} in^2: E[y_d' y_d] = {e:.5e} (seed {seed:.3e})");
        // The seed prints four digits: agree to half a unit in the last one.
        assert!(
            (e - seed).abs() <= 0.5e-3 * seed * 1.0001,
            "A = {area}: {e:e} vs {seed:e}"
        );
        at.push(e);
    }
    // Mass and stiffness both scale with A (no nonstructural mass), so the response
    // scales with 1/A^2.
    for (e, area) in at.iter().zip([120.0f64, 90.0, 60.0]) {
        let scaled = e * (area / 120.0).powi(2);
        assert!((scaled - at[0]).abs() < 1e-8 * at[0], "{scaled:e} vs {:e}", at[0]);
    }
}

#[test]
fn gradients_with_respect_to_the_areas() {
    let dir = tempfile::tempdir().unwrap();
    let problem = Problem::load(&truss_problem(dir.path(), "gt.toml")).unwrap();
    let fmu = Fmu::open(&problem.fmu).unwrap();
    let ev = Evaluator::new(&problem, &fmu).unwrap();
    let kappa = problem.space.get(&problem.controller);
    let (point, pieces) = ev.linearize(&kappa).unwrap();
    let names = problem.space.names();
    // The weight objective (the last piece): d weight / d A_i = 0.1 lbf/in^3 * L_i, over
    // the objective scale of 1000 lbf; the gains do not change it.
    let objective = pieces.last().unwrap();
    let lengths = truss_lengths();
    for (j, name) in names.iter().enumerate() {
        let expect = match name.strip_prefix('A') {
            Some(i) => 0.1 * lengths[i.parse::<usize>().unwrap() - 1] / 1000.0,
            None => 0.0,
        };
        assert!(
            (objective.grad[j] - expect).abs() < 1e-9,
            "{name}: {} vs {expect}",
            objective.grad[j]
        );
    }
    // The variance constraints' area derivatives against central differences of their
    // values with a step 170 times larger. (Not the abscissa: at the uniform truss its
    // leading modes are a near-double pair, 31.394 and 31.395 rad/s open loop, where it is
    // not smooth.)
    let lti = ev.lti_pieces(&kappa).unwrap();
    for (i, value) in point.lti.iter().enumerate().filter(|(_, v)| v.kind == "variance") {
        for (j, name) in names.iter().enumerate().filter(|(_, n)| n.starts_with('A')) {
            let h = 1e-3 * kappa[j];
            let at = |s: f64| {
                let mut k = kappa.clone();
                k[j] += s * h;
                ev.evaluate(&k).unwrap().lti[i].violation
            };
            let fd = (at(1.0) - at(-1.0)) / (2.0 * h);
            let an = lti[i][0].grad[j];
            assert!(
                (fd - an).abs() < 1e-4 * an.abs().max(1e-6),
                "{} / {name}: {an} vs {fd}",
                value.name
            );
        }
    }
}

fn truss_lengths() -> Vec<f64> {
    // Member lengths from the data's coordinates, independently of the model crate.
    let text =
        std::fs::read_to_string(fmusyn_tests::workspace().join("models/truss/data/draper_i_truss.json"))
            .unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    (1..=12)
        .map(|e| {
            let ends = &v["elements"][e.to_string()];
            let node = |k: usize| {
                let id = ends[k].as_u64().unwrap().to_string();
                let p: Vec<f64> = v["nodes"][&id]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|c| c.as_f64().unwrap())
                    .collect();
                p
            };
            let (a, b) = (node(0), node(1));
            a.iter().zip(&b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt()
        })
        .collect()
}

#[test]
fn a_short_structural_design_run_lowers_the_weight_and_meets_every_constraint() {
    let dir = tempfile::tempdir().unwrap();
    let p = truss_problem(dir.path(), "gt.toml");
    fmusyn_tests::fmusyn_ok(
        dir.path(),
        &[
            "design",
            p.to_str().unwrap(),
            "--out",
            "out",
            "--max-iterations",
            "60",
            "--quiet",
        ],
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("out/result.json")).unwrap()).unwrap();
    assert_eq!(r["feasible"], true);
    assert_eq!(r["max_violation"], 0.0);
    let weight = r["f"].as_f64().unwrap() * 1000.0;
    assert!(weight < 0.7 * 11084.0, "weight {weight} lbf after 60 iterations");
    for c in r["constraints"].as_array().unwrap() {
        assert!(c["value"].as_f64().unwrap() <= 0.0, "{c}");
    }
    // The designed areas respect their lower bound.
    for (name, v) in r["design"].as_object().unwrap() {
        if name.starts_with('A') {
            assert!(v.as_f64().unwrap() >= 0.1, "{name} = {v}");
        }
    }
}

fn read_json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn a_sweep_designs_every_cell_from_every_start_and_rechecks_the_best() {
    let dir = tempfile::tempdir().unwrap();
    let p = gt_sweep(dir.path(), SMALL_SWEEP);
    let p = p.to_str().unwrap();
    let sweep = |out: &str, extra: &[&str]| {
        let mut args = vec!["sweep", p, "--out", out, "--max-iterations", "40", "--quiet"];
        args.extend(extra);
        fmusyn_tests::fmusyn_ok(dir.path(), &args);
        read_json(&dir.path().join(out).join("sweep.json"))
    };
    let s = sweep("out", &[]);
    let cells = s["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 2);
    let mut best = Vec::new();
    for c in cells {
        let runs = c["runs"].as_array().unwrap();
        assert_eq!(runs.len(), 2, "{c}");
        let lightest = runs
            .iter()
            .filter(|r| r["feasible"] == true)
            .map(|r| r["objective"].as_f64().unwrap())
            .fold(f64::INFINITY, f64::min);
        let b = &c["best"];
        assert_eq!(b["objective"].as_f64().unwrap(), lightest, "{c}");
        assert!(b["checked_max_violation"].as_f64().unwrap() <= 0.0, "{c}");
        best.push(lightest);
    }
    // A looser line-of-sight bound gives a lighter truss.
    assert!(best[1] < best[0], "{best:?}");
    // Start 1 scales every start value by a factor within the spread, not all by one.
    let design = |k: usize| {
        read_json(&dir.path().join(format!("out/cell-01/start-{k}.json")))["initial"]["design"].clone()
    };
    let (d0, d1) = (design(0), design(1));
    let mut moved = 0;
    for (name, v0) in d0.as_object().unwrap() {
        let (v0, v1) = (v0.as_f64().unwrap(), d1[name].as_f64().unwrap());
        if v0 != 0.0 {
            let ratio = v1 / v0;
            assert!((0.75..=1.25).contains(&ratio), "{name}: {v1} from {v0}");
            moved += usize::from(ratio != 1.0);
        }
    }
    assert!(moved > 10, "only {moved} start values moved");
    // `fmusyn check` with the cell's bounds passes; with the file's own 1e-5 it fails.
    let best_file = dir.path().join("out/cell-02/best.json");
    let check = |bounds: &[&str]| {
        let mut args = vec!["check", p, "--design", best_file.to_str().unwrap(), "--json"];
        for b in bounds {
            args.extend(["--bound", b]);
        }
        let v: serde_json::Value = serde_json::from_str(&fmusyn_tests::fmusyn_ok(dir.path(), &args)).unwrap();
        v["max_violation"].as_f64().unwrap()
    };
    assert!(check(&["line of sight=4e-5", "control effort=50"]) <= 0.0);
    assert!(check(&[]) > 0.5);
    // The report: the table beside the reference, the plot, one CSV row per design.
    let md = std::fs::read_to_string(dir.path().join("out/sweep.md")).unwrap();
    assert!(md.contains("3553.6") && md.contains("2393.5"), "{md}");
    let svg = std::fs::read_to_string(dir.path().join("out/sweep.svg")).unwrap();
    assert!(svg.contains("seed"));
    let csv = std::fs::read_to_string(dir.path().join("out/sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 4);
    // One thread with the FMU in worker processes gives the same designs bit for bit;
    // --resume keeps the finished ones.
    let serial = sweep("serial", &["--threads", "1", "--isolated"]);
    let objectives = |s: &serde_json::Value| -> Vec<f64> {
        s["cells"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|c| {
                c["runs"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|r| r["objective"].as_f64().unwrap())
            })
            .collect()
    };
    assert_eq!(objectives(&serial), objectives(&s));
    let resumed = sweep("out", &["--resume"]);
    assert_eq!(objectives(&resumed), objectives(&s));
    let wall = |s: &serde_json::Value| s["cells"][0]["runs"][0]["wall_time_s"].as_f64().unwrap();
    assert_eq!(wall(&resumed), wall(&s), "the resumed sweep ran start 0 again");
}

#[test]
fn bad_sweeps_get_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    for (sweep, expect) in [
        (
            SMALL_SWEEP.replace("\"line of sight\"", "\"sight\""),
            "sweep.x.constraint: no [[abscissa]], [[hinf]], [[h2]] or [[variance]] named 'sight'",
        ),
        (
            SMALL_SWEEP.replace("[[3553.6, 2393.5]]", "[[3553.6]]"),
            "sweep.reference.values: want 1 row(s) of 2 values",
        ),
        (
            SMALL_SWEEP.replace("starts = 2", "starts = 0"),
            "sweep.starts must be at least 1",
        ),
        (
            SMALL_SWEEP.replace("[50.0]", "[-50.0]"),
            "a norm bound must be positive",
        ),
        (String::new(), "no [sweep] section"),
    ] {
        let p = gt_sweep(dir.path(), &sweep);
        let o = fmusyn_tests::fmusyn(dir.path(), &["sweep", p.to_str().unwrap(), "--out", "out"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{sweep}");
        assert!(err.contains("gt.toml") && err.contains(expect), "{expect}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
    let p = gt_sweep(dir.path(), SMALL_SWEEP);
    let o = fmusyn_tests::fmusyn(
        dir.path(),
        &[
            "check",
            p.to_str().unwrap(),
            "--design",
            "none.json",
            "--bound",
            "sight=1",
        ],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("gt.toml: --bound: no") && err.contains("'sight'"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

#[test]
fn a_run_killed_mid_iteration_resumes_to_the_uninterrupted_design() {
    let dir = tempfile::tempdir().unwrap();
    let p = truss_problem(dir.path(), "gt.toml");
    let p = p.to_str().unwrap();
    let run = |out: &str, extra: &[&str]| {
        let mut args = vec!["design", p, "--out", out, "--max-iterations", "150", "--quiet"];
        args.extend(extra);
        fmusyn_tests::fmusyn_ok(dir.path(), &args);
        read_json(&dir.path().join(out).join("result.json"))
    };
    let full = run("full", &[]);
    let mut child = std::process::Command::new(fmusyn_tests::fmusyn_binary())
        .current_dir(dir.path())
        .args(["design", p, "--out", "part", "--max-iterations", "150", "--quiet"])
        .spawn()
        .unwrap();
    // The checkpoint is replaced atomically, at most ten times a second: kill -9 once it
    // holds the 20th iteration or a later one.
    let checkpoint = dir.path().join("part/checkpoint.json");
    let t0 = std::time::Instant::now();
    loop {
        assert!(t0.elapsed().as_secs() < 60, "no checkpoint past iteration 20");
        let it = std::fs::read_to_string(&checkpoint)
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v["state"]["iteration"].as_u64());
        if it.is_some_and(|i| i >= 20) {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert!(!status.success(), "the run ended before it was killed");
    assert!(!dir.path().join("part/result.json").exists());
    let resumed = run("part", &["--resume"]);
    assert_eq!(resumed["design"], full["design"], "bit-identical design");
    assert_eq!(
        (&resumed["f"], &resumed["iterations"], &resumed["status"]),
        (&full["f"], &full["iterations"], &full["status"])
    );
}

#[test]
fn a_stopped_sweep_starts_no_more_designs_and_resumes_to_the_whole_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let p = gt_sweep(dir.path(), SMALL_SWEEP);
    let p = p.to_str().unwrap();
    let args = |out: &'static str| {
        [
            "sweep",
            p,
            "--out",
            out,
            "--threads",
            "1",
            "--max-iterations",
            "100",
            "--quiet",
        ]
    };
    fmusyn_tests::fmusyn_ok(dir.path(), &args("whole"));
    // One design at a time: stop the sweep when its first design is written.
    let child = std::process::Command::new(fmusyn_tests::fmusyn_binary())
        .current_dir(dir.path())
        .args(args("stopped"))
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let first = dir.path().join("stopped/cell-01/start-0.json");
    fmusyn_tests::signal_when(&child, &first, "-INT", 120);
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("interrupted; finished designs are in"), "{err}");
    assert!(
        !err.contains("warning"),
        "a design that did not start is no failure: {err}"
    );
    let stopped = read_json(&dir.path().join("stopped/sweep.json"));
    let statuses: Vec<&str> = (stopped["cells"].as_array().unwrap().iter())
        .flat_map(|c| c["runs"].as_array().unwrap())
        .map(|r| r["status"].as_str().unwrap())
        .collect();
    assert_eq!(statuses.len(), 4);
    assert_ne!(statuses[0], "interrupted", "the first design was finished");
    assert_eq!(statuses[3], "not_started", "{statuses:?}");
    assert!(
        !dir.path().join("stopped/cell-02/start-1.json").exists(),
        "a design that did not start writes no file"
    );
    // Resumed, the sweep runs what is missing and gives the whole sweep's designs.
    let mut resume = args("stopped").to_vec();
    resume.push("--resume");
    fmusyn_tests::fmusyn_ok(dir.path(), &resume);
    let runs = |out: &str| {
        let s = read_json(&dir.path().join(out).join("sweep.json"));
        let runs: Vec<_> = (s["cells"].as_array().unwrap().iter())
            .flat_map(|c| c["runs"].as_array().unwrap().clone())
            .map(|mut r| {
                r.as_object_mut().unwrap().remove("wall_time_s");
                r
            })
            .collect();
        runs
    };
    assert_eq!(runs("stopped"), runs("whole"));
}
