//! `cargo bench -p fmusyn-tests --bench trust_rules`: every bundled design problem under
//! the trust rules of `[options]`, side by side in one run: `trust = "halve"` (`delta`
//! halved after a full step), `"ratio"`, `initial_step = 0.3`, both, and the default
//! `"auto"` (both for a violation objective, halving for a smooth one). Each row is a
//! `fmusyn design` of the problem as shipped with the options added: its status,
//! iterations, simulations, simulations to the final violation (or to 2e-4 for the
//! launcher's time-domain problem, the level of seed 002), its objective and wall time.
//! The launcher's time-domain problem is `tracking.toml` without its `[[hinf]]` and
//! `[[abscissa]]` tables, on the nonlinear stage only.

use fmusyn_tests::{copy_problems, fmu, fmusyn_binary, json, launcher_time_domain, workspace};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The problems: name, file under the workspace, and the target violation if not the final.
const PROBLEMS: [(&str, &str, Option<f64>); 10] = [
    (
        "launcher, time domain",
        "models/launcher/problems/tracking.toml",
        Some(2e-4),
    ),
    (
        "launcher, tracking",
        "models/launcher/problems/tracking.toml",
        None,
    ),
    ("F-16 design", "models/f16/problems/design.toml", None),
    ("spacecraft case 1", "models/spacecraft/problems/case1.toml", None),
    ("spacecraft case 2", "models/spacecraft/problems/case2.toml", None),
    ("spacecraft case 3", "models/spacecraft/problems/case3.toml", None),
    ("truss gt", "models/truss/problems/gt.toml", None),
    ("truss gt_node1", "models/truss/problems/gt_node1.toml", None),
    ("truss full_state", "models/truss/problems/full_state.toml", None),
    ("tank tutorial", "examples/tank/level.toml", None),
];

const RULES: [(&str, &str); 5] = [
    ("halve", "trust = \"halve\"\n"),
    ("ratio", "trust = \"ratio\"\n"),
    ("initial_step 0.3", "trust = \"halve\"\ninitial_step = 0.3\n"),
    ("both", "trust = \"ratio\"\ninitial_step = 0.3\n"),
    ("default (auto)", ""),
];

/// The problem's text with `options` added to its `[options]` table, written beside the
/// copy of the original under a name of its own.
fn variant(file: &Path, name: &str, rule: &str, options: &str) -> PathBuf {
    let mut text = std::fs::read_to_string(file).unwrap();
    if name.ends_with("time domain") {
        text = launcher_time_domain(&text);
    }
    let text = if text.contains("\n[options]\n") {
        text.replacen("\n[options]\n", &format!("\n[options]\n{options}"), 1)
    } else {
        format!("{text}\n[options]\n{options}")
    };
    let tag: String = format!("{name} {rule}")
        .chars()
        .map(|c| if c.is_alphanumeric() { c } else { '_' })
        .collect();
    let path = file.with_file_name(format!("{tag}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn main() {
    for plant in ["Launcher", "F16", "Spacecraft", "Truss"] {
        fmu(plant);
    }
    // The tutorial's FMU is built from its C source, by its own script.
    let built = Command::new("bash")
        .arg(workspace().join("examples/tank/build.sh"))
        .output()
        .unwrap();
    assert!(
        built.status.success(),
        "{}",
        String::from_utf8_lossy(&built.stderr)
    );
    let tree = tempfile::tempdir().unwrap();
    let files: Vec<&str> = PROBLEMS.iter().map(|(_, file, _)| *file).collect();
    copy_problems(tree.path(), &files, fmu("Launcher").parent().unwrap());
    let out = tempfile::tempdir().unwrap();
    println!(
        "| problem | rule | status | iterations | simulations | to target | objective | max violation | wall (s) |"
    );
    println!("|---|---|---|---:|---:|---:|---:|---:|---:|");
    for (name, file, target) in PROBLEMS {
        for (rule, options) in RULES {
            let target_line = target.map_or(String::new(), |t| format!("target_violation = {t:e}\n"));
            let path = variant(
                &tree.path().join(file),
                name,
                rule,
                &format!("{options}{target_line}"),
            );
            let dir = out.path().join(path.file_stem().unwrap());
            let o = Command::new(fmusyn_binary())
                .args([
                    "design",
                    path.to_str().unwrap(),
                    "--out",
                    dir.to_str().unwrap(),
                    "--quiet",
                ])
                .output()
                .unwrap();
            assert!(
                o.status.success(),
                "{name}, {rule}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            let r = json(&dir.join("result.json"));
            let to = &r["simulations_to_target"]["simulations"];
            // A worst-case design's figure is its best round's E_M, not the last f.
            let objective = match r["worst_case"]["best_e_max"].as_f64() {
                Some(e) => format!("E_M {e:.6}"),
                None => format!("{:.6}", r["f"].as_f64().unwrap()),
            };
            println!(
                "| {name} | {rule} | {} | {} | {} | {} | {objective} | {:.3e} | {:.2} |",
                r["status"].as_str().unwrap(),
                r["iterations"],
                r["simulations"],
                to,
                r["max_violation"].as_f64().unwrap(),
                r["wall_time_s"].as_f64().unwrap()
            );
        }
    }
}
