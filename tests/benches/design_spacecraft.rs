//! `cargo bench -p fmusyn-tests --bench design_spacecraft`: the cases of seed 000's Table 2
//! on the Spacecraft FMU, each on a fresh copy of the FMU. Case 1
//! (`models/spacecraft/problems/case1.toml`, the flange depth for the shortest slew) one
//! run each on 1 and 2 worker threads: wall time, iterations, simulations and simulation
//! time. Cases 2 and 3 (the worst case over faults) on 2 threads: wall time, rounds and
//! the final `E_M`.

use fmusyn_tests::{fmu, workspace};
use orchestrator::design::{Checkpoint, Evaluator, Problem, design_worst_case, optimize};
use orchestrator::fmu::Fmu;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// The bundled problem `case` with the FMU built for the benches, written into `dir`.
fn case(dir: &std::path::Path, case: &str) -> Problem {
    let text = std::fs::read_to_string(workspace().join(format!("models/spacecraft/problems/{case}.toml")))
        .unwrap()
        .replace(
            "../../../target/fmu/Spacecraft.fmu",
            fmu("Spacecraft").to_str().unwrap(),
        );
    let path = dir.join(format!("{case}.toml"));
    std::fs::write(&path, text).unwrap();
    Problem::load(&path).unwrap()
}

fn main() {
    let dir = tempfile::tempdir().unwrap();
    let p = case(dir.path(), "case1");
    let lower: Vec<f64> = p.space.vars.iter().map(|v| v.lower).collect();
    let upper: Vec<f64> = p.space.vars.iter().map(|v| v.upper).collect();
    let kappa0 = p.space.get(&p.controller);
    println!("spacecraft Case 1 ({} flange-depth coefficients)", kappa0.len());
    println!(
        "{:<8} {:>10} {:>6} {:>12} {:>9} {:>18}",
        "threads", "wall (s)", "iter", "simulations", "sim (s)", "maneuver time (s)"
    );
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        // A fresh unpacked copy of the FMU per run: its library, and so its cache of
        // solved slews, starts empty.
        let copy = Fmu::open(&p.fmu).unwrap();
        let ev = Evaluator::new(&p, &copy).unwrap();
        let from = Checkpoint::start(kappa0.clone(), p.options.delta);
        let stop = AtomicBool::new(false);
        let o = pool
            .install(|| {
                optimize(
                    &ev,
                    &kappa0,
                    from,
                    &lower,
                    &upper,
                    &p.options,
                    &stop,
                    |_, _, _| {},
                )
            })
            .unwrap();
        println!(
            "{:<8} {:>10.3} {:>6} {:>12} {:>9.3} {:>18.6}",
            threads,
            o.timing.total_s,
            o.iterations,
            ev.simulations(),
            o.timing.simulation_s,
            o.best.f
        );
    }
    println!(
        "{:<8} {:>10} {:>6} {:>6} {:>14} {:>10}",
        "case", "wall (s)", "rounds", "gap", "E_M", "converged"
    );
    for name in ["case2", "case3"] {
        let p = case(dir.path(), name);
        let copy = Fmu::open(&p.fmu).unwrap();
        let stop = AtomicBool::new(false);
        let t = Instant::now();
        let o = design_worst_case(&p, &copy, None, &stop, |_| {}).unwrap();
        let last = o.rounds.last().unwrap();
        println!(
            "{:<8} {:>10.3} {:>6} {:>6.0e} {:>14.6e} {:>10}",
            name,
            t.elapsed().as_secs_f64(),
            last.round,
            last.gap.unwrap_or(f64::NAN),
            last.e_max,
            o.converged
        );
    }
}
