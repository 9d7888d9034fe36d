//! The worst-case search on a fault set whose worst fault is known in closed form
//! (`tests/c/fault_trap.c`): a convex degradation over a box, a linear row and an L1
//! budget, with a second local maximum where the slope at the fault-free point leads.

use fmusyn_tests::{FAULT_TRAP as TRAP, c_fmu, fmusyn_ok, json};

/// The rounds of a run of `text` (in the FMU's folder).
fn rounds(dir: &std::path::Path, text: &str, out: &str) -> serde_json::Value {
    std::fs::write(dir.join(format!("{out}.toml")), text).unwrap();
    fmusyn_ok(dir, &["design", &format!("{out}.toml"), "--out", out, "--quiet"]);
    json(&dir.join(out).join("result.json"))["worst_case"].clone()
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn the_search_finds_the_worst_fault_of_a_closed_form_fault_set() {
    let (dir, _fmu) = c_fmu("fault_trap", "FaultTrap.fmu", &[]);
    let wc = rounds(dir.path(), TRAP, "out");
    let rounds = wc["rounds"].as_array().unwrap();
    // Round 0 at xi = 2: 3.7^2 + 1. The design then moves xi to 1 and the worst fault
    // stays (-1, 0.5, 0): E_M = 13.69, and the run converges.
    let e0 = rounds[0]["e_max"].as_f64().unwrap();
    assert!((e0 - 14.69).abs() < 1e-9, "{e0}");
    let last = rounds.last().unwrap();
    let e_max = last["e_max"].as_f64().unwrap();
    assert!((e_max - 13.69).abs() < 1e-6, "{e_max}");
    assert_eq!(wc["converged"], true, "{wc}");
    // The report shows the rounds, one table row each after the header.
    let html = std::fs::read_to_string(dir.path().join("out/report.html")).unwrap();
    let section = html
        .split("<h2>Worst case over faults</h2>")
        .nth(1)
        .expect("a worst-case section");
    let table = section.split("</table>").next().unwrap();
    assert_eq!(table.matches("<tr>").count(), rounds.len() + 1, "{table}");
    // The last design is the best one here: the lowest E_M of every round.
    assert_eq!(wc["best_round"], last["round"], "{wc}");
    assert_eq!(wc["best_e_max"].as_f64().unwrap(), e_max);
    for r in rounds {
        let f = numbers(&r["worst"]);
        let expected = [-1.0, 0.5, 0.0];
        assert!(
            f.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-6),
            "round {}: {f:?}",
            r["round"]
        );
        // Exactly in the set: the budget and the row hold to the last bits.
        assert!(f.iter().map(|v| v.abs()).sum::<f64>() <= 1.5 + 1e-15, "{f:?}");
        assert!(f[0] - f[1] <= 0.9 + 1e-15, "{f:?}");
        // The evidence: 3 x 30 hit-and-run points, 8 corners, the fault-free point and
        // the faults known before the round; every local search of the 5 ran.
        let s = &r["search"];
        let known = r["round"].as_u64().unwrap();
        assert_eq!(s["candidates"].as_u64().unwrap(), 90 + 8 + 1 + known, "{s}");
        assert_eq!(s["starts"].as_u64().unwrap(), 5, "{s}");
        assert!(s["within"].as_u64().unwrap() >= 1, "{s}");
    }
}

#[test]
fn one_local_search_from_the_best_corner_lands_on_the_trap() {
    // The same set searched from one start and no samples: the best boundary point of the
    // box corners is on the side of the lesser maximum, 12.96 + 1 at xi = 2. This is what
    // the spread of starts is for.
    let (dir, _fmu) = c_fmu("fault_trap", "FaultTrap.fmu", &[]);
    let narrow = TRAP.replace(
        "[worst_case]\n",
        "[worst_case]\nsamples = 0\nstarts = 1\nrounds = 1\n",
    );
    let wc = rounds(dir.path(), &narrow, "narrow");
    let r0 = &wc["rounds"][0];
    let e0 = r0["e_max"].as_f64().unwrap();
    assert!((e0 - 13.96).abs() < 1e-6, "{e0}");
    let f = numbers(&r0["worst"]);
    assert!((f[0] - 0.9).abs() < 1e-6 && (f[2] - 0.6).abs() < 1e-6, "{f:?}");
}

#[test]
fn a_bad_budget_table_is_a_one_line_error_naming_the_files() {
    let (dir, _fmu) = c_fmu("fault_trap", "FaultTrap.fmu", &[]);
    let text = TRAP.replace(
        "terms = { d1 = [1.0, 0.0, 0.0], d2 = [0.0, 1.0, 0.0], d3 = [0.0, 0.0, 1.0] }",
        "table = \"budget.csv\"",
    );
    std::fs::write(dir.path().join("bad.toml"), text).unwrap();
    for (table, message) in [
        ("d1,d2,d3\n1,0,0\n", "budget.csv: no 'weight' column"),
        (
            "weight,d1,d2,d3\n1,x,0,0\n",
            "row 2: 'x' in column 'd1' is not a number",
        ),
        ("weight,d1,d4\n1,1,0\n", "is not a design variable"),
    ] {
        std::fs::write(dir.path().join("budget.csv"), table).unwrap();
        let o = fmusyn_tests::fmusyn(dir.path(), &["design", "bad.toml", "--out", "out"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            o.status.code() == Some(1)
                && err.contains("bad.toml")
                && err.contains("'budget'")
                && err.contains(message)
                && err.trim().lines().count() == 1,
            "{err}"
        );
    }
}

#[test]
fn the_search_gives_the_same_bits_serial_parallel_and_isolated() {
    let (dir, _fmu) = c_fmu("fault_trap", "FaultTrap.fmu", &[]);
    std::fs::write(dir.path().join("trap.toml"), TRAP).unwrap();
    let run = |out: &str, extra: &[&str]| {
        let mut args = vec!["design", "trap.toml", "--out", out, "--quiet"];
        args.extend(extra);
        fmusyn_ok(dir.path(), &args);
        json(&dir.path().join(out).join("result.json"))["worst_case"]["rounds"].clone()
    };
    let parallel = run("parallel", &[]);
    assert_eq!(run("serial", &["--threads", "1"]), parallel);
    assert_eq!(run("isolated", &["--isolated"]), parallel);
}
