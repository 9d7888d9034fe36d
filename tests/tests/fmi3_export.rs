//! Our plants as FMI 3.0 FMUs (`target/fmu3/`, the same library as `target/fmu/`): fmusyn
//! and FMPy give them the same bits as the FMI 2.0 forms, on both interfaces, and a
//! bundled problem that names an FMI 3.0 plant designs as on FMI 2.0.

use fmusyn_tests::{fmpy_simulate, fmu, fmu3, fmusyn_ok, workspace};

/// Start values that move each plant off its rest point, as `name=value`.
fn starts(plant: &str) -> &'static [&'static str] {
    match plant {
        "Launcher" => &["theta0=0.1", "r0=0.2"],
        "F16" => &["d_stab_right=-2", "d_stab_left=-2"],
        "Truss" => &["u7=10"],
        _ => &[],
    }
}

#[test]
fn every_fmi3_plant_gives_the_bits_of_its_fmi2_form_in_fmusyn_and_in_fmpy() {
    let dir = tempfile::tempdir().unwrap();
    for plant in fmu_pack::PLANTS.iter().map(|p| p.identifier) {
        let (two, three) = (fmu(plant), fmu3(plant));
        let info = fmusyn_ok(dir.path(), &["info", three.to_str().unwrap()]);
        assert!(info.contains("FMI         3.0"), "{plant}: {info}");
        let interfaces: &[&str] = if plant == "Spacecraft" {
            &["cs"]
        } else {
            &["cs", "me"]
        };
        for interface in interfaces {
            let run = |path: &std::path::Path, out: &str| {
                let mut args = vec![
                    "simulate",
                    path.to_str().unwrap(),
                    "--stop-time",
                    "1",
                    "--interface",
                    interface,
                    "--output",
                    out,
                ];
                if !starts(plant).is_empty() {
                    args.push("--start-values");
                    args.extend(starts(plant));
                }
                fmusyn_ok(dir.path(), &args);
                std::fs::read(dir.path().join(out)).unwrap()
            };
            let (a, b) = (run(&two, "two.csv"), run(&three, "three.csv"));
            assert!(a.len() > 100, "{plant}: {} bytes", a.len());
            assert_eq!(a, b, "{plant} over {interface}: FMI 3.0 differs from FMI 2.0");
        }
        let fmpy = |path: &std::path::Path, out: &str| {
            let out = dir.path().join(out);
            fmpy_simulate(path, 1.0, 0.01, &out, starts(plant));
            std::fs::read(out).unwrap()
        };
        assert_eq!(
            fmpy(&two, "fmpy2.csv"),
            fmpy(&three, "fmpy3.csv"),
            "{plant}: FMPy runs FMI 3.0 and FMI 2.0 to different numbers"
        );
    }
}

#[test]
fn the_bundled_fmi3_problem_designs_to_the_bits_of_its_fmi2_form() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(workspace().join("models/launcher/problems/pitch_fmi3.toml")).unwrap();
    assert!(text.contains("fmu = \"../../../target/fmu3/Launcher.fmu\""));
    let mut designs = Vec::new();
    for (name, path) in [("three.toml", fmu3("Launcher")), ("two.toml", fmu("Launcher"))] {
        let problem = text.replace("../../../target/fmu3/Launcher.fmu", path.to_str().unwrap());
        std::fs::write(dir.path().join(name), problem).unwrap();
        let out = format!("out-{name}");
        let r: serde_json::Value =
            serde_json::from_str(&fmusyn_ok(dir.path(), &["design", name, "--out", &out, "--json"])).unwrap();
        assert_eq!(r["status"], "solved", "{name}: {r}");
        fmusyn_ok(
            dir.path(),
            &["check", name, "--design", &format!("{out}/result.json")],
        );
        designs.push(r["design"].clone());
    }
    assert_eq!(designs[0], designs[1]);
}
