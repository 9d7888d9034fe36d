//! `cargo bench -p fmusyn-tests --bench design_f16`: the reliable F-16 design of
//! `models/f16/problems/design.toml` (18 scenarios on six linearized modes, six abscissas,
//! the gust H2 norm) with 1 and 2 worker threads, best of three each, and the nonlinear
//! verification of its result (`verify.toml`: 24 scenarios on the FMU in eight modes and
//! eight abscissas), median of 20 evaluations.

use fmusyn_tests::{fmu, workspace};
use orchestrator::design::{Evaluated, Evaluator, Problem, optimize_from};
use orchestrator::fmu::Fmu;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

fn load(dir: &Path, name: &str) -> Problem {
    let text = std::fs::read_to_string(workspace().join("models/f16/problems").join(name))
        .unwrap()
        .replace("../../../target/fmu/F16.fmu", fmu("F16").to_str().unwrap());
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    Problem::load(&path).unwrap()
}

fn main() {
    let dir = tempfile::tempdir().unwrap();
    let design = load(dir.path(), "design.toml");
    let verify = load(dir.path(), "verify.toml");
    let fmu = Fmu::open(&design.fmu).unwrap();
    let kappa0 = design.space.get(&design.controller);
    println!(
        "reliable F-16 design: {} gains, {} scenarios",
        kappa0.len(),
        design.scenarios.len()
    );
    println!(
        "{:<8} {:>10} {:>6} {:>12} {:>9} {:>9} {:>8} {:>14}",
        "threads", "wall (s)", "iter", "simulations", "to final", "sim (s)", "QP (s)", "max violation"
    );
    let mut result = None;
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let best = (0..3)
            .map(|_| {
                let ev = Evaluator::linear(&design, &fmu).unwrap();
                let stop = AtomicBool::new(false);
                let o = pool.install(|| optimize_from(&ev, &kappa0, &stop)).unwrap();
                (o, ev.simulations())
            })
            .min_by(|a, b| a.0.timing.total_s.total_cmp(&b.0.timing.total_s))
            .unwrap();
        let (o, sims) = &best;
        println!(
            "{:<8} {:>10.3} {:>6} {:>12} {:>9} {:>9.3} {:>8.3} {:>14.3e}",
            threads,
            o.timing.total_s,
            o.iterations,
            sims,
            o.simulations_to(o.best.max_violation()).map_or(0, |(_, n)| n),
            o.timing.simulation_s,
            o.timing.qp_s,
            o.best.max_violation()
        );
        result = Some(best.0.best.kappa);
    }
    let kappa = result.expect("a design");
    let ev = Evaluator::new(&verify, &fmu).unwrap();
    let mut t: Vec<f64> = (0..20)
        .map(|_| {
            let s = Instant::now();
            ev.evaluate(&kappa).unwrap();
            s.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    println!(
        "nonlinear verification ({} scenarios on the FMU, the abscissas of eight modes, the gust norm), 2 threads: {:.3} s (median of 20)",
        verify.scenarios.len(),
        t[10]
    );
}
