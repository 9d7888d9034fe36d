//! `cargo bench -p fmusyn-tests --bench design_spacecraft`: Case 1 of seed 000
//! (`models/spacecraft/problems/case1.toml`, the flange depth for the shortest slew) on
//! the Spacecraft FMU, one run each on 1 and 2 worker threads: wall time, iterations,
//! simulations and simulation time, each on a fresh copy of the FMU.

use fmusyn_tests::{fmu, workspace};
use orchestrator::design::{Checkpoint, Evaluator, Problem, optimize};
use orchestrator::fmu::Fmu;
use std::sync::atomic::AtomicBool;

fn main() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(workspace().join("models/spacecraft/problems/case1.toml"))
        .unwrap()
        .replace(
            "../../../target/fmu/Spacecraft.fmu",
            fmu("Spacecraft").to_str().unwrap(),
        );
    let path = dir.path().join("case1.toml");
    std::fs::write(&path, text).unwrap();
    let p = Problem::load(&path).unwrap();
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
}
