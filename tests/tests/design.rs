//! The design loop end to end: a PI loop on the C test FMU, the launcher problem of seed
//! 002 from its documented start, finite-difference sensitivities against an accurate
//! reference, determinism across thread counts, and resuming a checkpointed run.

use fmusyn_tests::{
    LAG_PI_PROBLEM as PI, bundled_problem_text, c_fmu, fmusyn, fmusyn_ok as ok, json, lag_fmu,
    launcher_energy_problem, launcher_problem, workspace,
};
use orchestrator::design::{DesignFunction, Evaluator, Problem, SignalRef};
use orchestrator::fmu::Fmu;
use std::path::Path;

#[test]
fn a_pi_loop_on_a_foreign_fmu_meets_its_envelopes() {
    let (dir, _) = lag_fmu(&[]);
    std::fs::write(dir.path().join("pi.toml"), PI).unwrap();
    let summary = ok(dir.path(), &["design", "pi.toml", "--out", "out"]);
    assert!(summary.contains("Solved"), "{summary}");
    let r = json(&dir.path().join("out/result.json"));
    for key in [
        "design",
        "f",
        "g",
        "max_violation",
        "feasible",
        "constraints",
        "iterations",
        "simulations",
        "wall_time_s",
        "problem_sha256",
    ] {
        assert!(r.get(key).is_some(), "result.json lacks {key}");
    }
    assert_eq!(r["max_violation"], 0.0);
    assert_eq!(r["feasible"], true);
    assert!(
        r["initial"]["max_violation"].as_f64().unwrap() > 0.5,
        "the start violates the envelope"
    );
    for f in [
        "history.csv",
        "scenario_step.svg",
        "convergence.svg",
        "checkpoint.json",
    ] {
        assert!(dir.path().join("out").join(f).exists(), "{f} missing");
    }
    let check = ok(
        dir.path(),
        &["check", "pi.toml", "--design", "out/result.json", "--json"],
    );
    let c: serde_json::Value = serde_json::from_str(&check).unwrap();
    assert_eq!(c["max_violation"], 0.0, "an independent re-evaluation agrees");
    assert_eq!(c["constraints"].as_array().unwrap().len(), 2);
}

/// The `simulations` of the first `history.csv` row at or below `target`.
fn simulations_to(history: &Path, target: f64) -> Option<u64> {
    let text = std::fs::read_to_string(history).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (v, n) = (column("max_violation"), column("simulations"));
    lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .find(|row| row[v].parse::<f64>().unwrap() <= target)
        .map(|row| row[n].parse().unwrap())
}

#[test]
fn result_json_counts_the_simulations_to_the_target_violation() {
    let (dir, _) = lag_fmu(&[]);
    std::fs::write(dir.path().join("pi.toml"), PI).unwrap();
    ok(dir.path(), &["design", "pi.toml", "--out", "final", "--quiet"]);
    let r = json(&dir.path().join("final/result.json"));
    let to = &r["simulations_to_target"];
    // By default the target is the final violation, reached at the last row.
    assert_eq!(to["target_violation"], 0.0);
    assert_eq!(to["iteration"], r["iterations"]);
    assert_eq!(to["simulations"], r["simulations"]);
    // A looser target is reached earlier, at the first row at or below it.
    let start = r["initial"]["max_violation"].as_f64().unwrap();
    assert!(!PI.contains("[options]"));
    let loose = format!("{PI}\n[options]\ntarget_violation = {}\n", start / 4.0);
    std::fs::write(dir.path().join("loose.toml"), loose).unwrap();
    ok(dir.path(), &["design", "loose.toml", "--out", "loose", "--quiet"]);
    let r = json(&dir.path().join("loose/result.json"));
    let n = r["simulations_to_target"]["simulations"].as_u64().unwrap();
    assert_eq!(
        Some(n),
        simulations_to(&dir.path().join("loose/history.csv"), start / 4.0)
    );
    assert!(
        n < r["simulations"].as_u64().unwrap(),
        "{n} of {}",
        r["simulations"]
    );
}

#[test]
fn a_first_order_state_space_controller_is_designed_too() {
    let (dir, _) = lag_fmu(&[]);
    // x' = ak x + bk [r - y; y], u = ck x + dk [r - y; y]: every entry free, bounded.
    let ss = PI.replace(
        "ki = [[0.5]]\nkx = [[0.0]]\nbounds = { \"ki[1,1]\" = [0.0, 20.0], \"kx[1,1]\" = [-5.0, 5.0] }",
        "ak = [[-0.1]]\nbk = [[1.0, 0.0]]\nck = [[0.5]]\ndk = [[0.0, 0.0]]\nbounds = { \"ak[1,1]\" = [-10.0, 0.0], \"ck[1,1]\" = [-20.0, 20.0] }",
    );
    assert_ne!(ss, PI);
    std::fs::write(dir.path().join("ss.toml"), ss).unwrap();
    ok(dir.path(), &["design", "ss.toml", "--out", "out", "--quiet"]);
    let r = json(&dir.path().join("out/result.json"));
    let names: Vec<&String> = r["design"].as_object().unwrap().keys().collect();
    assert_eq!(
        names,
        ["ak[1,1]", "bk[1,1]", "bk[1,2]", "ck[1,1]", "dk[1,1]", "dk[1,2]"]
    );
    assert_eq!(r["status"], "solved", "{r}");
    assert_eq!(r["max_violation"], 0.0);
}

#[test]
fn a_smooth_objective_is_minimized_with_every_envelope_as_a_constraint() {
    let (dir, _) = lag_fmu(&[]);
    std::fs::write(dir.path().join("pi.toml"), PI).unwrap();
    let energy =
        format!("{PI}\n[objective]\nscenario = \"step\"\nsignal = \"u\"\nkind = \"integral_square\"\n");
    std::fs::write(dir.path().join("energy.toml"), energy).unwrap();
    ok(dir.path(), &["design", "pi.toml", "--out", "feasible", "--quiet"]);
    ok(
        dir.path(),
        &["design", "energy.toml", "--out", "energy", "--quiet"],
    );
    let r = json(&dir.path().join("energy/result.json"));
    // The optimum lies on the envelope (an active constraint): phase I approaches it from
    // outside, so what is left is rounding-level.
    let v = r["max_violation"].as_f64().unwrap();
    assert!(v <= 1e-9, "every envelope holds: {v}");
    assert_eq!(r["status"], "stationary", "{r}");
    // The control energy of the merely feasible design, evaluated on the energy problem.
    let c: serde_json::Value = serde_json::from_str(&ok(
        dir.path(),
        &[
            "check",
            "energy.toml",
            "--design",
            "feasible/result.json",
            "--json",
        ],
    ))
    .unwrap();
    let (optimal, feasible) = (r["f"].as_f64().unwrap(), c["f"].as_f64().unwrap());
    assert!(
        optimal < 0.99 * feasible,
        "energy {optimal} should be below the feasible design's {feasible}"
    );
}

#[test]
fn resuming_a_checkpoint_reaches_the_uninterrupted_result() {
    let (dir, _) = lag_fmu(&[]);
    std::fs::write(dir.path().join("pi.toml"), PI).unwrap();
    ok(dir.path(), &["design", "pi.toml", "--out", "full", "--quiet"]);
    ok(
        dir.path(),
        &[
            "design",
            "pi.toml",
            "--out",
            "part",
            "--quiet",
            "--max-iterations",
            "3",
        ],
    );
    let part = json(&dir.path().join("part/result.json"));
    assert_eq!(part["status"], "max_iterations");
    ok(
        dir.path(),
        &["design", "pi.toml", "--out", "part", "--quiet", "--resume"],
    );
    let (a, b) = (
        json(&dir.path().join("full/result.json")),
        json(&dir.path().join("part/result.json")),
    );
    assert_eq!(a["design"], b["design"], "bit-identical design");
    assert_eq!(
        (a["iterations"].clone(), a["f"].clone()),
        (b["iterations"].clone(), b["f"].clone())
    );
    // A changed problem file or FMU is refused, unless --force.
    let refused = |what: &str| {
        let o = fmusyn(dir.path(), &["design", "pi.toml", "--out", "part", "--resume"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{what}");
        assert!(
            err.contains("part/checkpoint.json")
                && err.contains(&format!(
                    "{what} changed since the checkpoint was written (--force resumes anyway)"
                )),
            "{err}"
        );
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    };
    std::fs::write(dir.path().join("pi.toml"), PI.replace("1.05", "1.06")).unwrap();
    refused("pi.toml");
    let forced = fmusyn(
        dir.path(),
        &[
            "design", "pi.toml", "--out", "part", "--quiet", "--resume", "--force",
        ],
    );
    assert!(
        forced.status.success(),
        "{}",
        String::from_utf8_lossy(&forced.stderr)
    );
    assert!(String::from_utf8_lossy(&forced.stderr).contains("resuming anyway (--force)"));
    // The forced run's checkpoint is that of the changed file: the original is now the
    // change.
    std::fs::write(dir.path().join("pi.toml"), PI).unwrap();
    refused("pi.toml");
    std::fs::write(dir.path().join("pi.toml"), PI.replace("1.05", "1.06")).unwrap();
    let (_other_dir, other) = lag_fmu(&["NAN_OUTPUT"]);
    std::fs::copy(other, dir.path().join("Lag.fmu")).unwrap();
    refused("Lag.fmu");
}

#[test]
fn the_launcher_design_reaches_the_seed_violation_from_the_documented_start() {
    let dir = tempfile::tempdir().unwrap();
    let problem = launcher_problem(dir.path());
    let p = problem.to_str().unwrap();
    // Controller (26) meets the envelopes.
    let c26 = workspace().join("models/launcher/problems/controller26.json");
    let check: serde_json::Value = serde_json::from_str(&ok(
        dir.path(),
        &["check", p, "--design", c26.to_str().unwrap(), "--json"],
    ))
    .unwrap();
    assert_eq!(
        check["max_violation"], 0.0,
        "controller (26) against the bundled envelopes"
    );
    ok(dir.path(), &["design", p, "--out", "out", "--quiet"]);
    let r = json(&dir.path().join("out/result.json"));
    let stages = r["stages"].as_array().unwrap();
    assert_eq!(stages.len(), 2);
    assert_eq!(
        (stages[0]["stage"].as_str(), stages[1]["stage"].as_str()),
        (Some("linear"), Some("nonlinear"))
    );
    assert!(
        r["initial"]["max_violation"].as_f64().unwrap() > 1e-3,
        "the documented start violates the envelopes"
    );
    let v = r["max_violation"].as_f64().unwrap();
    assert!(v <= 2e-4, "max violation {v} (seed 002: below 2e-4)");
    // The frequency-domain and stability specifications hold together with the envelopes.
    let rows = r["constraints"].as_array().unwrap();
    for (name, kind) in [
        ("robustness [nominal]", "hinf"),
        ("stability [nominal]", "abscissa"),
    ] {
        let row = rows
            .iter()
            .find(|c| c["name"] == name)
            .unwrap_or_else(|| panic!("no row {name}"));
        assert_eq!(row["kind"], kind);
        assert!(row["value"].as_f64().unwrap() <= 0.0, "{row}");
    }
    for f in ["sigma_robustness_nominal.svg", "poles_stability_nominal.svg"] {
        assert!(dir.path().join("out").join(f).is_file(), "no {f}");
    }
    eprintln!(
        "launcher: max violation {v:e} after {} linear + {} nonlinear iterations",
        stages[0]["iterations"], stages[1]["iterations"]
    );
}

#[test]
fn ctrl_c_ends_the_run_with_the_best_design_written() {
    a_signal_ends_the_run_with_the_best_design_written("-INT");
}

#[test]
fn sigterm_ends_the_run_like_ctrl_c_and_leaves_no_unpack_folder() {
    a_signal_ends_the_run_with_the_best_design_written("-TERM");
}

/// Sends `signal` (a `kill` option) to a design run after its first checkpoint.
fn a_signal_ends_the_run_with_the_best_design_written(signal: &str) {
    let dir = tempfile::tempdir().unwrap();
    let temp = tempfile::tempdir().unwrap();
    launcher_energy_problem(dir.path());
    let child = std::process::Command::new(fmusyn_tests::fmusyn_binary())
        .current_dir(dir.path())
        .args(["design", "energy.toml", "--out", "out", "--quiet"])
        .env("TMPDIR", temp.path())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The first checkpoint is written after the start is evaluated; interrupt then.
    fmusyn_tests::signal_when(&child, &dir.path().join("out/checkpoint.json"), signal, 60);
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("interrupted; the best design so far is in"), "{err}");
    let r = json(&dir.path().join("out/result.json"));
    assert_eq!(r["status"], "interrupted");
    assert!(
        r["iterations"].as_u64().unwrap() < 20,
        "stopped early: {}",
        r["iterations"]
    );
    assert!(r["design"].as_object().unwrap().len() == 27);
    assert_eq!(
        std::fs::read_dir(temp.path()).unwrap().count(),
        0,
        "no unpack folder left"
    );
}

#[test]
fn a_variant_can_run_on_the_linearization() {
    let dir = tempfile::tempdir().unwrap();
    let problem = launcher_problem(dir.path());
    let text = std::fs::read_to_string(&problem).unwrap();
    let linear = dir.path().join("linear.toml");
    std::fs::write(
        &linear,
        text.replace("[plant]\n", "[plant]\nlinearized = [\"nominal\"]\n"),
    )
    .unwrap();
    let c26 = workspace().join("models/launcher/problems/controller26.json");
    let check = |p: &Path| -> Vec<f64> {
        let out = ok(
            dir.path(),
            &[
                "check",
                p.to_str().unwrap(),
                "--design",
                c26.to_str().unwrap(),
                "--json",
            ],
        );
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        v["constraints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["value"].as_f64().unwrap())
            .collect()
    };
    let (fmu_values, lti_values) = (check(&problem), check(&linear));
    assert_ne!(fmu_values, lti_values, "the linearized variant is not the FMU");
    for (a, b) in fmu_values.iter().zip(&lti_values) {
        assert!(
            (a - b).abs() < 2e-5,
            "one-degree steps stay close to linear: {a} vs {b}"
        );
    }
}

#[test]
fn forward_differences_match_richardson_extrapolated_central_differences() {
    let dir = tempfile::tempdir().unwrap();
    let worst = richardson_check(&launcher_problem(dir.path()));
    eprintln!("largest relative error of the forward-difference sensitivities: {worst:e}");
}

/// The same accuracy check with the launcher integrated by fmusyn (Model Exchange,
/// the design default Tsit45, sampled loop) instead of the FMU's own RK4.
#[test]
fn forward_differences_stay_accurate_on_a_model_exchange_plant() {
    let dir = tempfile::tempdir().unwrap();
    let path = launcher_problem(dir.path());
    let text = std::fs::read_to_string(&path).unwrap();
    let me = text.replace("[plant]\n", "[plant]\ninterface = \"me\"\n");
    assert_ne!(me, text);
    std::fs::write(&path, me).unwrap();
    let worst = richardson_check(&path);
    eprintln!("Model Exchange: largest relative error of the forward-difference sensitivities: {worst:e}");
}

/// The largest relative error of the forward-difference sensitivities of a launcher
/// problem against Richardson-extrapolated central differences (each below 1e-6).
fn richardson_check(path: &Path) -> f64 {
    let problem = Problem::load(path).unwrap();
    let fmu = Fmu::open(&problem.fmu).unwrap();
    let ev = Evaluator::new(&problem, &fmu).unwrap();
    let kappa = problem.space.get(&problem.controller);
    let sens = ev.sensitivities(&kappa).unwrap();
    let mut worst = 0.0f64;
    for (s, signal) in [(0, "theta"), (0, "beta_z"), (2, "phi"), (1, "psi")] {
        let sig = SignalRef {
            column: signal.into(),
            rate: false,
        };
        let j_of = |z: &str| problem.space.names().iter().position(|n| *n == z).unwrap();
        for name in ["ki[1,1]", "kx[1,2]", "ki[2,2]", "kx[2,3]", "kx[3,6]", "ki[3,3]"] {
            let j = j_of(name);
            let fd = sens.derivative(s, &sig, j).unwrap();
            let central = |h: f64| -> Vec<f64> {
                let (mut kp, mut km) = (kappa.clone(), kappa.clone());
                kp[j] += h;
                km[j] -= h;
                let col = |t: &orchestrator::trajectory::Trajectory| -> Vec<f64> {
                    t.column(t.index(signal).unwrap()).collect()
                };
                let (zp, zm) = (
                    col(&ev.simulate(s, &kp).unwrap()),
                    col(&ev.simulate(s, &km).unwrap()),
                );
                zp.iter().zip(&zm).map(|(p, m)| (p - m) / (2.0 * h)).collect()
            };
            let h = 1e-3 * kappa[j].abs().max(1.0);
            let (d1, d2) = (central(h), central(h / 2.0));
            let reference: Vec<f64> = d1.iter().zip(&d2).map(|(a, b)| (4.0 * b - a) / 3.0).collect();
            let scale = reference.iter().map(|v| v.abs()).fold(0.0, f64::max);
            if scale == 0.0 {
                assert!(
                    fd.iter().all(|v| v.abs() < 1e-9),
                    "{signal} / {name}: decoupled, so zero"
                );
                continue;
            }
            let err = fd
                .iter()
                .zip(&reference)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
                / scale;
            worst = worst.max(err);
            // Error model of forward differences with h = 1e-7: truncation h |z''| / 2 plus
            // rounding 2 * noise / h with noise near 1e-14 |z|; both stay below 1e-6 of
            // the largest sensitivity (about 3e-7 measured).
            assert!(err < 1e-6, "d {signal} / d {name}: relative error {err:e}");
        }
    }
    worst
}

/// A second-order state-space controller sampled every other step on the linearized
/// Model Exchange lag, whose time constant is designed too: an envelope on `y`, one on
/// `rate(u)` and the control energy as the objective.
const LINEAR_LOOP: &str = r#"
[plant]
fmu = "Lag.fmu"
start_values = { tau = 0.5 }
design = { tau = [0.1, 10.0] }

[controller]
controls = ["u"]
regulated = ["y"]
measured = ["y"]
ak = [[-0.5, 0.2], [0.1, -1.0]]
bk = [[1.0, -0.3], [0.2, 0.5]]
ck = [[0.8, -0.4]]
dk = [[0.3, -0.2]]
sample_period = 0.02

[[scenario]]
name = "step"
stop_time = 3.0
step = 0.01
references = { y = { kind = "step", amplitude = 1.0 } }

[[scenario.envelope]]
signal = "y"
upper = [[0.0, 1.05]]
lower = [[1.0, 0.9]]

[[scenario.envelope]]
signal = "rate(u)"
upper = [[0.0, 50.0]]
lower = [[0.0, -50.0]]

[objective]
scenario = "step"
signal = "u"
kind = "integral_square"

[options]
stages = ["linear"]
"#;

/// The largest relative error of the exact gain sensitivities of a problem's
/// linearized scenarios against Richardson-extrapolated central differences of
/// simulations on the same linearization, over `signals` and the gains `gains`.
fn exact_against_richardson(path: &Path, signals: &[(usize, &str, bool)], gains: &[&str]) -> f64 {
    let problem = Problem::load(path).unwrap();
    let fmu = Fmu::open(&problem.fmu).unwrap();
    let ev = Evaluator::linear(&problem, &fmu).unwrap();
    let kappa = problem.space.get(&problem.controller);
    let sens = ev.sensitivities(&kappa).unwrap();
    let names = problem.space.names();
    let mut worst = 0.0f64;
    for &(s, signal, rate) in signals {
        assert!(sens.exact[s].is_some(), "scenario {s} has exact sensitivities");
        let sig = SignalRef {
            column: signal.into(),
            rate,
        };
        for name in gains {
            let j = names.iter().position(|n| n == name).unwrap();
            assert!(sens.perturbed[s][j].is_empty(), "{name}: no perturbed simulation");
            let exact = sens.derivative(s, &sig, j).unwrap();
            let values = |k: &[f64]| -> Vec<f64> {
                let t = ev.simulate(s, k).unwrap();
                let z: Vec<f64> = t.column(t.index(signal).unwrap()).collect();
                match rate {
                    false => z,
                    true => (0..z.len() - 1)
                        .map(|i| (z[i + 1] - z[i]) / (t.time[i + 1] - t.time[i]))
                        .collect(),
                }
            };
            let central = |h: f64| -> Vec<f64> {
                let (mut kp, mut km) = (kappa.clone(), kappa.clone());
                kp[j] += h;
                km[j] -= h;
                let (zp, zm) = (values(&kp), values(&km));
                zp.iter().zip(&zm).map(|(p, m)| (p - m) / (2.0 * h)).collect()
            };
            let h = 1e-3 * kappa[j].abs().max(1.0);
            let (d1, d2) = (central(h), central(h / 2.0));
            let reference: Vec<f64> = d1.iter().zip(&d2).map(|(a, b)| (4.0 * b - a) / 3.0).collect();
            assert_eq!(exact.len(), reference.len());
            let largest = |v: &[f64]| v.iter().map(|v| v.abs()).fold(0.0, f64::max);
            let scale = largest(&reference);
            let err = largest(
                &exact
                    .iter()
                    .zip(&reference)
                    .map(|(a, b)| a - b)
                    .collect::<Vec<_>>(),
            );
            // The reference's rounding: up to an epsilon of the signal per step, over the
            // steps, divided by h (about 7e-11 of the signal here). Richardson's O(h^4)
            // truncation stays near 1e-11 of the largest sensitivity. A wrong term in the
            // recursion (a missing feedthrough, a sample off by one) is of order 1.
            let noise = exact.len() as f64 * f64::EPSILON * largest(&values(&kappa)) / h;
            if scale > 1e6 * noise {
                worst = worst.max(err / scale);
            }
            assert!(
                err < 1e-7 * scale + noise,
                "d {signal} / d {name}: error {err:e} against a largest sensitivity of {scale:e}"
            );
        }
    }
    worst
}

#[test]
fn exact_gain_sensitivities_of_a_sampled_state_space_loop_match_differences() {
    let (dir, _) = c_fmu("lag_me", "Lag.fmu", &[]);
    let path = dir.path().join("linear.toml");
    std::fs::write(&path, LINEAR_LOOP).unwrap();
    let gains = [
        "ak[1,2]", "ak[2,1]", "bk[1,1]", "bk[2,2]", "ck[1,1]", "ck[1,2]", "dk[1,1]", "dk[1,2]",
    ];
    let worst = exact_against_richardson(&path, &[(0, "y", false), (0, "u", false), (0, "u", true)], &gains);
    eprintln!("largest relative error of the exact sensitivities: {worst:e}");
    // The designed time constant changes the linearization: it keeps finite differences,
    // and the objective's gradient uses both kinds.
    let problem = Problem::load(&path).unwrap();
    let fmu = Fmu::open(&problem.fmu).unwrap();
    let ev = Evaluator::linear(&problem, &fmu).unwrap();
    let kappa = problem.space.get(&problem.controller);
    let sens = ev.sensitivities(&kappa).unwrap();
    let tau = problem.space.names().iter().position(|n| *n == "tau").unwrap();
    assert_eq!(sens.perturbed[0][tau].len(), 1, "tau is differenced");
    let objective = problem.objective.as_ref().unwrap();
    for j in 0..kappa.len() {
        let d = sens.objective_derivative(0, j, objective).unwrap();
        let energy = |k: &[f64]| {
            let t = ev.simulate(0, k).unwrap();
            let u: Vec<f64> = t.column(t.index("u").unwrap()).collect();
            (0..u.len() - 1)
                .map(|i| 0.5 * (t.time[i + 1] - t.time[i]) * (u[i] * u[i] + u[i + 1] * u[i + 1]))
                .sum::<f64>()
        };
        let h = 1e-4 * kappa[j].abs().max(1.0);
        let (mut kp, mut km) = (kappa.clone(), kappa.clone());
        kp[j] += h;
        km[j] -= h;
        let central = (energy(&kp) - energy(&km)) / (2.0 * h);
        assert!(
            (d - central).abs() <= 1e-5 * central.abs().max(1e-3),
            "{}: {d} against {central}",
            problem.space.names()[j]
        );
    }
}

#[test]
fn exact_gain_sensitivities_of_the_f16_modes_match_differences() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("design.toml");
    std::fs::write(
        &path,
        bundled_problem_text("models/f16/problems/design.toml", "F16"),
    )
    .unwrap();
    // Nominal roll, a failed right stabilator's alpha step, the impaired beta step.
    let signals = [
        (0, "mu_dot", false),
        (0, "dbeta", false),
        (4, "dalpha", false),
        (17, "dbeta", false),
    ];
    let gains = [
        "ki[1,2]", "ki[3,1]", "ki[5,3]", "kx[1,3]", "kx[3,5]", "kx[4,2]", "kx[5,6]",
    ];
    let worst = exact_against_richardson(&path, &signals, &gains);
    eprintln!("largest relative error of the exact sensitivities: {worst:e}");
}

/// The line search's accepted trial is linearized from its evaluated point: the same
/// point and pieces as a linearization from scratch, without simulating the responses
/// again.
#[test]
fn a_linearization_at_an_evaluated_point_reuses_its_responses() {
    let dir = tempfile::tempdir().unwrap();
    let problem = Problem::load(&launcher_problem(dir.path())).unwrap();
    let fmu = Fmu::open(&problem.fmu).unwrap();
    let kappa: Vec<f64> = problem
        .space
        .get(&problem.controller)
        .iter()
        .map(|k| 1.01 * k)
        .collect();
    let fresh = Evaluator::new(&problem, &fmu).unwrap();
    let (point, pieces) = fresh.linearize(&kappa).unwrap();
    let reuse = Evaluator::new(&problem, &fmu).unwrap();
    let evaluated = reuse.evaluate(&kappa).unwrap();
    let (again, again_pieces) = reuse.linearize_at(evaluated).unwrap();
    assert_eq!(again_pieces, pieces);
    assert_eq!(
        serde_json::to_string(&again).unwrap(),
        serde_json::to_string(&point).unwrap()
    );
    let ns = problem.scenarios.len();
    // The evaluation's responses, then only the perturbed ones: no response twice.
    assert_eq!(fresh.simulations(), ns * (1 + kappa.len()));
    assert_eq!(reuse.simulations(), fresh.simulations());
}

#[test]
fn sensitivities_are_bit_identical_serial_and_parallel() {
    let dir = tempfile::tempdir().unwrap();
    let problem = Problem::load(&launcher_problem(dir.path())).unwrap();
    let fmu = Fmu::open(&problem.fmu).unwrap();
    let kappa = problem.space.get(&problem.controller);
    let run = |threads: usize| {
        let ev = Evaluator::new(&problem, &fmu).unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| ev.sensitivities(&kappa)).unwrap()
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn problem_file_errors_name_file_key_and_line() {
    let (dir, _) = lag_fmu(&[]);
    std::fs::write(
        dir.path().join("bad.toml"),
        PI.replace("signal = \"u\"", "signal = \"rate(y)\""),
    )
    .unwrap();
    let o = fmusyn(dir.path(), &["design", "bad.toml"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        err.contains("bad.toml: line 25") && err.contains("rate() applies to controls"),
        "{err}"
    );
    assert_eq!(err.trim_end().lines().count(), 1);
    std::fs::write(
        dir.path().join("bad.toml"),
        PI.replace("signal = \"u\"", "signal = \"nosuch\""),
    )
    .unwrap();
    let err = String::from_utf8_lossy(&fmusyn(dir.path(), &["design", "bad.toml"]).stderr).into_owned();
    assert!(
        err.contains("bad.toml") && err.contains("'nosuch' is neither an output"),
        "{err}"
    );
}
