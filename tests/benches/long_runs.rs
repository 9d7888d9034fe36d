//! `cargo bench -p fmusyn-tests --bench long_runs [-- BASELINE]`: the long design runs
//! (the F-16 design, spacecraft cases 2 and 3, the truss `gt.toml`, the launcher's
//! time-domain problem) with this fmusyn and, when `BASELINE` names another checkout of
//! fmusyn with its `target/release/fmusyn` and `target/fmu` built, with that one too,
//! alternately, best of two each. Both run the problem files of this checkout, on their
//! own FMUs. Per run: wall time, iterations, simulations (and those to the final
//! violation, or to 2e-4 for the launcher), the time the tangent programs
//! and the simulations took (for the stage runs), the objective and the violation, and
//! the baseline's wall time over this one's.

use fmusyn_tests::{copy_problems, fmu, fmusyn_binary, json, launcher_time_domain};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Name and file under the workspace.
const PROBLEMS: [(&str, &str); 5] = [
    ("F-16 design", "models/f16/problems/design.toml"),
    ("spacecraft case 2", "models/spacecraft/problems/case2.toml"),
    ("spacecraft case 3", "models/spacecraft/problems/case3.toml"),
    ("truss gt", "models/truss/problems/gt.toml"),
    ("launcher, time domain", "models/launcher/problems/tracking.toml"),
];

/// What one run gives.
struct Run {
    wall: f64,
    iterations: String,
    simulations: String,
    /// Simulations to the final violation (the launcher's: to 2e-4, seed 002's level).
    to_target: String,
    /// Seconds in tangent programs and in simulations, summed over the stages (`None`
    /// for a worst-case design, which has no stages).
    split: Option<(f64, f64)>,
    objective: String,
    violation: f64,
}

/// The problem files in a tree of their own, on the FMUs in `fmus`, the launcher's as its
/// time-domain problem.
fn tree(fmus: &Path) -> tempfile::TempDir {
    let tree = tempfile::tempdir().unwrap();
    let files: Vec<&str> = PROBLEMS.iter().map(|(_, f)| *f).collect();
    copy_problems(tree.path(), &files, fmus);
    let launcher = tree.path().join(PROBLEMS[4].1);
    let text = std::fs::read_to_string(&launcher).unwrap();
    let text =
        launcher_time_domain(&text).replacen("\n[options]\n", "\n[options]\ntarget_violation = 2e-4\n", 1);
    std::fs::write(&launcher, text).unwrap();
    tree
}

fn run(binary: &Path, problem: &Path, out: &Path) -> Run {
    let o = Command::new(binary)
        .args([
            "design",
            problem.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{} {}: {}",
        binary.display(),
        problem.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    let r = json(&out.join("result.json"));
    let stages = r["stages"].as_array().cloned().unwrap_or_default();
    let timing = |key: &str| {
        (stages.iter())
            .filter_map(|s| s["timing"][key].as_f64())
            .sum::<f64>()
    };
    let objective = match r["worst_case"]["best_e_max"].as_f64() {
        Some(e) => format!("E_M {e:.6}"),
        None => format!("{:.6}", r["f"].as_f64().unwrap()),
    };
    let iterations = match stages.is_empty() {
        true => r["iterations"].to_string(),
        false => (stages.iter())
            .map(|s| s["iterations"].to_string())
            .collect::<Vec<_>>()
            .join(" + "),
    };
    Run {
        wall: r["wall_time_s"].as_f64().unwrap(),
        iterations,
        simulations: r["simulations"].to_string(),
        to_target: r["simulations_to_target"]["simulations"].to_string(),
        split: (!stages.is_empty()).then(|| (timing("qp_s"), timing("simulation_s"))),
        objective,
        violation: r["max_violation"].as_f64().unwrap(),
    }
}

fn main() {
    let baseline: Option<PathBuf> = std::env::args()
        .nth(1)
        .filter(|a| !a.starts_with('-'))
        .map(PathBuf::from);
    for plant in ["Launcher", "F16", "Spacecraft", "Truss"] {
        fmu(plant);
    }
    let ours = tree(fmu("Launcher").parent().unwrap());
    let theirs = baseline
        .as_ref()
        .map(|b| (b.join("target/release/fmusyn"), tree(&b.join("target/fmu"))));
    let out = tempfile::tempdir().unwrap();
    println!(
        "| problem | fmusyn | wall (s) | iterations | simulations | to target | QP (s) | simulations (s) | objective | max violation | baseline / this |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (k, (name, file)) in PROBLEMS.iter().enumerate() {
        let mut best: Vec<Option<Run>> = vec![None, None];
        for round in 0..2 {
            let mut sides = vec![(0, fmusyn_binary(), ours.path().join(file))];
            if let Some((binary, tree)) = &theirs {
                sides.insert(0, (1, binary.clone(), tree.path().join(file)));
            }
            for (side, binary, problem) in sides {
                let r = run(&binary, &problem, &out.path().join(format!("{k}-{side}-{round}")));
                if best[side].as_ref().is_none_or(|b| r.wall < b.wall) {
                    best[side] = Some(r);
                }
            }
        }
        let this = best[0].as_ref().expect("this fmusyn ran");
        for (side, label) in [(1, "baseline"), (0, "this")] {
            let Some(r) = &best[side] else { continue };
            let ratio = best[1]
                .as_ref()
                .map_or(String::new(), |b| format!("{:.2}", b.wall / this.wall));
            println!(
                "| {name} | {label} | {:.2} | {} | {} | {} | {} | {} | {} | {:.3e} | {} |",
                r.wall,
                r.iterations,
                r.simulations,
                r.to_target,
                r.split.map_or("-".into(), |s| format!("{:.2}", s.0)),
                r.split.map_or("-".into(), |s| format!("{:.2}", s.1)),
                r.objective,
                r.violation,
                if side == 0 { ratio } else { String::new() }
            );
        }
    }
}
