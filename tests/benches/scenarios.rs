//! `cargo bench -p fmusyn-tests --bench scenarios`: how a design's cost grows with its
//! scenario count. The C lag FMU's PI problem with N copies of a short step scenario
//! (0.2 s, 20 steps), for N = 1,000, 10,000 and 100,000: validating the problem file,
//! one design iteration (the start's responses, its sensitivities, the tangent program
//! and the line search), and writing the report. Each phase is given per scenario and as
//! a ratio to the smallest N; a ratio near 1 is linear growth. The `toml` crate's parse
//! of the same text into a plain table is timed on its own, for comparison.

use fmusyn_tests::{LAG_PI_PROBLEM, lag_fmu};
use orchestrator::design::report::{result_json, write_all};
use orchestrator::design::{Evaluator, Problem, Stage, optimize_from};
use orchestrator::fmu::Fmu;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// The PI problem with `n` short step scenarios.
fn problem_text(n: usize) -> String {
    let at = LAG_PI_PROBLEM.find("[[scenario]]").expect("a scenario");
    let (head, one) = LAG_PI_PROBLEM.split_at(at);
    let one = one
        .replace("stop_time = 4.0", "stop_time = 0.2")
        .replace("lower = [[1.0, 0.9], [2.0, 0.98]]", "lower = [[0.1, 0.1]]");
    let mut text = head.replace("[controller]", "[options]\nmax_iterations = 1\n\n[controller]");
    for k in 0..n {
        text.push_str(&one.replace("name = \"step\"", &format!("name = \"step{k}\"")));
    }
    text
}

/// Seconds of: validation, one iteration, the report, and the TOML parse alone.
fn phases(dir: &std::path::Path, n: usize) -> [f64; 4] {
    let text = problem_text(n);
    let path = dir.join(format!("n{n}.toml"));
    let t = Instant::now();
    let table: toml::Table = toml::from_str(&text).unwrap();
    let toml_s = t.elapsed().as_secs_f64();
    drop(table);
    let t = Instant::now();
    let p = Problem::from_text(&path, &text).unwrap();
    let parse = t.elapsed().as_secs_f64();
    let fmu = Fmu::open(dir.join("Lag.fmu")).unwrap();
    let t = Instant::now();
    let ev = Evaluator::new(&p, &fmu).unwrap();
    let kappa0 = p.space.get(&p.controller);
    let o = optimize_from(&ev, &kappa0, &AtomicBool::new(false)).unwrap();
    let iterate = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let history: Vec<_> = o.history.iter().cloned().map(|r| (Stage::Nonlinear, r)).collect();
    let result = result_json(&p, &o, ev.simulations(), iterate);
    write_all(&dir.join(format!("out{n}")), &p, &o, &history, &result, &[]).unwrap();
    [parse, iterate, t.elapsed().as_secs_f64(), toml_s]
}

fn main() {
    let (dir, _) = lag_fmu(&[]);
    let sizes = [1_000, 10_000, 100_000];
    let runs: Vec<[f64; 4]> = sizes.iter().map(|&n| phases(dir.path(), n)).collect();
    println!(
        "| scenarios | validate (us/scenario) | TOML parse to a table (us/scenario) | one iteration (us/scenario) | report (us/scenario) | total (s) |"
    );
    println!("|---|---|---|---|---|---|");
    for (n, r) in sizes.iter().zip(&runs) {
        let per = |s: f64| s / *n as f64 * 1e6;
        println!(
            "| {n} | {:.1} | {:.1} | {:.1} | {:.1} | {:.2} |",
            per(r[0]),
            per(r[3]),
            per(r[1]),
            per(r[2]),
            r[..3].iter().sum::<f64>()
        );
    }
    let base = &runs[0];
    for (n, r) in sizes.iter().zip(&runs).skip(1) {
        let scale = *n as f64 / sizes[0] as f64;
        println!(
            "per-scenario cost at {n} against {}: validate {:.2}x (TOML parse alone {:.2}x), iteration {:.2}x, report {:.2}x",
            sizes[0],
            r[0] / base[0] / scale,
            r[3] / base[3] / scale,
            r[1] / base[1] / scale,
            r[2] / base[2] / scale
        );
    }
}
