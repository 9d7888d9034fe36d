//! Frequency-domain and stability constraints on the linearized launcher loop: analytic
//! gradients against finite differences, a design an H-infinity bound shapes, a pure
//! stability design from an unstable start, and the errors a user can meet.

use fmusyn_tests::{
    LAUNCHER_EXTRA_CONSTRAINTS, fmu, fmusyn, fmusyn_ok as ok, json, launcher_problem, workspace,
};
use orchestrator::design::{Evaluator, Problem, report};
use orchestrator::fmu::Fmu;

#[test]
fn analytic_gradients_on_the_launcher_loop_match_finite_differences() {
    let dir = tempfile::tempdir().unwrap();
    let path = launcher_problem(dir.path());
    let mut text = std::fs::read_to_string(&path).unwrap();
    text = text.replace("[options]", &format!("{LAUNCHER_EXTRA_CONSTRAINTS}\n[options]"));
    std::fs::write(&path, text).unwrap();
    let problem = Problem::load(&path).unwrap();
    let fmu = Fmu::open(&problem.fmu).unwrap();
    let ev = Evaluator::new(&problem, &fmu).unwrap();
    // Controller (26): no two channels alike, so the top singular values are simple.
    let kappa = report::read_design(
        &problem,
        &workspace().join("models/launcher/problems/controller26.json"),
    )
    .unwrap();
    let point = ev.evaluate(&kappa).unwrap();
    let pieces = ev.lti_pieces(&kappa).unwrap();
    assert_eq!(point.lti.len(), 6);
    let mut worst = 0.0f64;
    for (i, value) in point.lti.iter().enumerate() {
        // The first piece is the active one: the leading mode, the peak frequency's top
        // singular value, the norm itself.
        let active = &pieces[i][0];
        assert!(
            (active.value - value.violation).abs() < 1e-9 * (1.0 + value.violation.abs()),
            "{}: piece {} vs value {}",
            value.name,
            active.value,
            value.violation
        );
        let scale = active.grad.iter().fold(0.0f64, |m, g| m.max(g.abs()));
        assert!(scale > 0.0, "{}: the gradient is zero", value.name);
        for (j, &k) in kappa.iter().enumerate() {
            let h = 1e-5 * k.abs().max(1.0);
            let at = |s: f64| {
                let mut moved = kappa.clone();
                moved[j] += s * h;
                ev.evaluate(&moved).unwrap().lti[i].violation
            };
            let fd = (at(1.0) - at(-1.0)) / (2.0 * h);
            // Central differences err by h^2 |f'''| plus the rounding of the measure over
            // 2h: eigenvalues and peaks of a loop with |A_cl| ~ 100 carry about 1e-13, which
            // over 2h = 2e-5 is 5e-9, hence the absolute floor.
            let err = (fd - active.grad[j]).abs() / (scale + 1e-3);
            worst = worst.max(err);
            assert!(
                err < 1e-5,
                "{} / {}: analytic {} vs finite differences {fd}",
                value.name,
                problem.space.vars[j].name,
                active.grad[j]
            );
        }
    }
    eprintln!("largest gradient error relative to the largest entry: {worst:e}");
}

#[test]
fn a_hard_hinf_bound_shapes_the_launcher_design() {
    let dir = tempfile::tempdir().unwrap();
    let path = launcher_problem(dir.path());
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("bound = 0.4\n", "bound = 0.14\nhard = true\n")
        .replace("stages = [\"linear\", \"nonlinear\"]", "stages = [\"linear\"]");
    std::fs::write(&path, text).unwrap();
    let p = path.to_str().unwrap();
    ok(dir.path(), &["design", p, "--out", "out", "--quiet"]);
    let r = json(&dir.path().join("out/result.json"));
    let row = |v: &serde_json::Value| {
        v["constraints"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == "robustness [nominal]")
            .cloned()
            .unwrap()
    };
    // The documented start has sigma_max(T) = 0.17 at 100 rad/s: above the bound.
    let start = serde_json::json!({ "design": r["initial"]["design"] });
    std::fs::write(dir.path().join("start.json"), start.to_string()).unwrap();
    let before: serde_json::Value =
        serde_json::from_str(&ok(dir.path(), &["check", p, "--design", "start.json", "--json"])).unwrap();
    assert!(row(&before)["value"].as_f64().unwrap() > 0.1, "{}", row(&before));
    let after = row(&r);
    assert!(after["value"].as_f64().unwrap() <= 0.0, "{after}");
    assert_eq!(r["status"], "solved");
    assert!(after["measure"].as_f64().unwrap() <= 0.14);
}

const UNSTABLE_START: &str = r#"
[plant]
fmu = "FMU"
variants = { damped = { Y_v = -0.5, Z_w = -0.5 } }

[controller]
controls = ["beta_z", "beta_y", "beta_r"]
regulated = ["theta", "psi", "phi"]
measured = ["q", "theta", "r", "psi", "p", "phi"]
ki = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.3]]
kx = [[1.0, -2.0, 0.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, -2.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0, -0.3, -0.6]]

[[abscissa]]
name = "stability"
bound = -0.015
hard = true
variants = ["nominal", "damped"]
"#;

#[test]
fn an_abscissa_constraint_alone_stabilizes_an_unstable_start() {
    let dir = tempfile::tempdir().unwrap();
    let text = UNSTABLE_START.replace("FMU", fmu("Launcher").to_str().unwrap());
    std::fs::write(dir.path().join("stab.toml"), &text).unwrap();
    ok(dir.path(), &["design", "stab.toml", "--out", "out", "--quiet"]);
    let r = json(&dir.path().join("out/result.json"));
    assert_eq!(r["status"], "solved");
    // One row per variant, each stable with the margin, on different linearizations.
    let rows = r["constraints"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(
        (rows[0]["variant"].as_str(), rows[1]["variant"].as_str()),
        (Some("nominal"), Some("damped"))
    );
    for row in rows {
        assert!(row["measure"].as_f64().unwrap() <= -0.015, "{row}");
    }
    assert_ne!(rows[0]["measure"], rows[1]["measure"]);
    assert!(
        r["initial"]["max_violation"].as_f64().unwrap() > 1.0,
        "the start is unstable"
    );

    // With a norm constraint the same start is refused, and the message says why.
    std::fs::write(
        dir.path().join("norm.toml"),
        format!("{text}\n[[h2]]\nfrom = [\"ref(theta)\"]\nto = [\"theta\"]\n"),
    )
    .unwrap();
    let o = fmusyn(dir.path(), &["design", "norm.toml", "--out", "out2"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("norm.toml") && err.contains("h2 'h2 1' (nominal)") && err.contains("unstable"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

#[test]
fn bad_frequency_constraints_get_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let base = UNSTABLE_START.replace("FMU", fmu("Launcher").to_str().unwrap());
    for (extra, expect) in [
        (
            "[[hinf]]\nfrom = [\"gust\"]\nto = [\"theta\"]\n",
            "'gust' is neither an FMU input",
        ),
        (
            "[[hinf]]\nfrom = [\"beta_z\"]\nto = [\"alpha\"]\n",
            "'alpha' is neither an FMU output",
        ),
        ("[[h2]]\nloop = \"sideways\"\ntransfer = \"T\"\n", "sideways"),
        (
            "[[abscissa]]\nbound = -1.0\nvariants = [\"broken\"]\n",
            "no plant variant 'broken'",
        ),
        (
            "[[hinf]]\nfrom = [\"beta_z\"]\nto = [\"theta\"]\nweight = { num = [1.0, 0.0, 0.0], den = [1.0, 1.0] }\n",
            "improper",
        ),
    ] {
        std::fs::write(dir.path().join("p.toml"), format!("{base}\n{extra}")).unwrap();
        let o = fmusyn(
            dir.path(),
            &["design", "p.toml", "--out", "out", "--max-iterations", "0"],
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{extra}");
        assert!(err.contains("p.toml") && err.contains(expect), "{extra}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
}
