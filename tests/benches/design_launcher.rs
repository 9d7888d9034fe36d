//! `cargo bench -p fmusyn-tests --bench design_launcher`: the launcher design of
//! `models/launcher/problems/tracking.toml` timed in one run: the linear stage, the
//! nonlinear stage from its result, and the nonlinear design straight from the documented
//! start, each with 1 and 2 worker threads; wall time, iterations, simulations, and the
//! split between simulation, tangent QP and the rest (best of seven runs each). Then the
//! cost of one evaluation of each frequency-domain and stability constraint kind on the
//! linearized launcher loop, value alone and value with its tangent pieces, beside one
//! closed-loop simulation of a scenario.

use fmusyn_tests::{LAUNCHER_EXTRA_CONSTRAINTS, fmu, workspace};
use orchestrator::design::{Checkpoint, Evaluated, Evaluator, Optimizer, Outcome, Problem, feasible_set};
use orchestrator::fmu::Fmu;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

fn launcher_text() -> String {
    std::fs::read_to_string(workspace().join("models/launcher/problems/tracking.toml"))
        .unwrap()
        .replace(
            "../../../target/fmu/Launcher.fmu",
            fmu("Launcher").to_str().unwrap(),
        )
}

fn load(text: &str) -> Problem {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("problem.toml");
    std::fs::write(&path, text).unwrap();
    Problem::load(&path).unwrap()
}

/// Median wall time of `f` over `n` calls, in microseconds.
fn median_us(n: usize, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..n)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[n / 2]
}

/// One constraint per problem (the launcher's plant and controller, no scenario): the
/// cost of its value and of its value with pieces at the documented start.
fn constraint_costs(fmu: &Fmu) {
    let text = launcher_text();
    let head = &text[..text.find("[[scenario]]").unwrap()];
    let own = &text[text.find("\n[[hinf]]").unwrap()..text.find("\n[options]").unwrap()];
    let tables: Vec<String> = format!("{own}{LAUNCHER_EXTRA_CONSTRAINTS}")
        .split("\n[[")
        .filter(|t| !t.trim().is_empty())
        .map(|t| format!("[[{}", t.trim_start_matches("[[")))
        .collect();
    println!();
    println!("one evaluation per constraint on the linearized launcher loop (median of 200)");
    println!(
        "{:<36} {:>10} {:>14} {:>7}",
        "constraint", "value (us)", "+ pieces (us)", "pieces"
    );
    for table in tables {
        let p = load(&format!("{head}\n{table}"));
        let ev = Evaluator::new(&p, fmu).unwrap();
        let kappa = p.space.get(&p.controller);
        let value = median_us(200, || {
            ev.evaluate(&kappa).unwrap();
        });
        let pieces = median_us(200, || {
            ev.lti_pieces(&kappa).unwrap();
        });
        let k = &p.lti[0];
        println!(
            "{:<36} {:>10.1} {:>14.1} {:>7}",
            format!("{} '{}'", k.kind.label(), k.name),
            value,
            value + pieces,
            ev.lti_pieces(&kappa).unwrap()[0].len()
        );
    }
    let p = load(&launcher_text());
    let ev = Evaluator::new(&p, fmu).unwrap();
    let kappa = p.space.get(&p.controller);
    let sim = median_us(200, || {
        ev.simulate(0, &kappa).unwrap();
    });
    println!("{:<36} {:>10.1}", "for scale: one 5 s nonlinear scenario", sim);
}

fn run(p: &Problem, fmu: &Fmu, linear: bool, from: &[f64], threads: usize) -> (Outcome, usize) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let ev = if linear {
        Evaluator::linear(p, fmu)
    } else {
        Evaluator::new(p, fmu)
    }
    .unwrap();
    let optimizer = Optimizer {
        options: &p.options,
        set: feasible_set(p),
    };
    let start = Checkpoint::start(from.to_vec(), p.options.delta);
    let stop = AtomicBool::new(false);
    let outcome = pool
        .install(|| optimizer.run(&ev, from, start, &stop, |_, _, _| {}))
        .unwrap();
    (outcome, ev.simulations())
}

fn main() {
    let p = load(&launcher_text());
    let fmu = Fmu::open(&p.fmu).unwrap();
    let kappa0 = p.space.get(&p.controller);
    println!(
        "launcher tracking design ({} gains, {} scenarios)",
        kappa0.len(),
        p.scenarios.len()
    );
    println!(
        "{:<34} {:>7} {:>10} {:>6} {:>11} {:>9} {:>9} {:>8} {:>8} {:>13}",
        "stage",
        "threads",
        "wall (s)",
        "iter",
        "simulations",
        "to final",
        "sim (s)",
        "QP (s)",
        "other",
        "max violation"
    );
    let (lin, _) = run(&p, &fmu, true, &kappa0, 1);
    let kappa_lin = lin.best.kappa.clone();
    let cases: [(&str, bool, &[f64]); 3] = [
        ("linear, from the documented start", true, &kappa0),
        ("nonlinear, from the linear result", false, &kappa_lin),
        ("nonlinear, from the documented start", false, &kappa0),
    ];
    for (name, linear, from) in cases {
        let mut walls = Vec::new();
        for threads in [1, 2] {
            // Best of seven: single runs are short and the machine's timing is noisy.
            let (o, sims) = (0..7)
                .map(|_| run(&p, &fmu, linear, from, threads))
                .min_by(|a, b| a.0.timing.total_s.total_cmp(&b.0.timing.total_s))
                .unwrap();
            let t = o.timing;
            walls.push(t.total_s);
            println!(
                "{:<34} {:>7} {:>10.3} {:>6} {:>11} {:>9} {:>9.3} {:>8.4} {:>8.4} {:>13.3e}",
                name,
                threads,
                t.total_s,
                o.iterations,
                sims,
                o.simulations_to(o.best.max_violation()).map_or(0, |(_, n)| n),
                t.simulation_s,
                t.qp_s,
                t.total_s - t.simulation_s - t.qp_s,
                o.best.max_violation()
            );
        }
        println!("{:<34} speed-up 1 -> 2 threads: {:.2}x", "", walls[0] / walls[1]);
    }
    constraint_costs(&fmu);
}
