//! `cargo bench -p fmusyn-tests --bench design_spacecraft`: first the slew solver, the
//! time-optimal slew by duality against the shortest root of the three-switch equations
//! from 4,000 Newton starts (the solver it replaced), side by side on the same designs;
//! then the cases of seed 000's Table 2 on the Spacecraft FMU, each on a fresh copy of
//! the FMU. Case 1
//! (`models/spacecraft/problems/case1.toml`, the flange depth for the shortest slew) one
//! run each on 1 and 2 worker threads: wall time, iterations, simulations and simulation
//! time. Cases 2 and 3 (the worst case over faults) on 2 threads: wall time, rounds, the
//! final `E_M` and the last search's evidence (local searches, and how many of them ended
//! within 0.1% of `E_M`).

use fmusyn_tests::bundled_problem_text;
use orchestrator::design::{Backend, Evaluated, Evaluator, Problem, design_worst_case, optimize_from};
use orchestrator::fmu::Fmu;
use spacecraft::{Data, Section, Structure, solutions, solve};
use std::f64::consts::FRAC_PI_2;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// Mean wall time of `f` over `runs` calls, ms, and its last value.
fn timed<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let t0 = Instant::now();
    let mut last = f();
    for _ in 1..runs {
        last = f();
    }
    (t0.elapsed().as_secs_f64() * 1e3 / runs as f64, last)
}

fn slew_solvers() {
    println!("slew solve, three retained modes, reading (a), uniform flange depth");
    println!(
        "{:<10} {:>14} {:>9} {:>16} {:>9} {:>7}",
        "depth", "dual (ms)", "t_f (s)", "4000 starts (ms)", "t_f (s)", "ratio"
    );
    let d = Data::default();
    for depth_cm in [3.0, 6.0, 9.0, 12.0] {
        let s = Structure::new(&d, Section::Depth, |_| depth_cm / 200.0).unwrap();
        let w = &s.frequencies[..3];
        let (dual_ms, dual) = timed(20, || solve(w, FRAC_PI_2, s.inertia, d.torque).unwrap());
        let (roots_ms, roots) = timed(3, || solutions(w, FRAC_PI_2, s.inertia, d.torque, 4000));
        println!(
            "{:<10} {dual_ms:>14.2} {:>9.5} {roots_ms:>16.2} {:>9.5} {:>6.1}x",
            format!("{depth_cm} cm"),
            dual.time(),
            roots[0].time(),
            roots_ms / dual_ms
        );
    }
    println!();
}

/// The bundled problem `case` with the FMU built for the benches, written into `dir`.
fn case(dir: &std::path::Path, case: &str) -> Problem {
    let text = bundled_problem_text(&format!("models/spacecraft/problems/{case}.toml"), "Spacecraft");
    let path = dir.join(format!("{case}.toml"));
    std::fs::write(&path, text).unwrap();
    Problem::load(&path).unwrap()
}

fn main() {
    slew_solvers();
    let dir = tempfile::tempdir().unwrap();
    let p = case(dir.path(), "case1");
    let kappa0 = p.space.get(&p.controller);
    println!("spacecraft Case 1 ({} flange-depth coefficients)", kappa0.len());
    println!(
        "{:<8} {:>10} {:>6} {:>12} {:>9} {:>9} {:>18}",
        "threads", "wall (s)", "iter", "simulations", "to final", "sim (s)", "maneuver time (s)"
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
        let stop = AtomicBool::new(false);
        let o = pool.install(|| optimize_from(&ev, &kappa0, &stop)).unwrap();
        println!(
            "{:<8} {:>10.3} {:>6} {:>12} {:>9} {:>9.3} {:>18.6}",
            threads,
            o.timing.total_s,
            o.iterations,
            ev.simulations(),
            o.simulations_to(o.best.max_violation()).map_or(0, |(_, n)| n),
            o.timing.simulation_s,
            o.best.f
        );
    }
    println!(
        "{:<8} {:>10} {:>6} {:>8} {:>14} {:>10} {:>14}",
        "case", "wall (s)", "rounds", "gap", "E_M", "converged", "within 0.1%"
    );
    for name in ["case2", "case3"] {
        let p = case(dir.path(), name);
        let copy = Fmu::open(&p.fmu).unwrap();
        let stop = AtomicBool::new(false);
        let t = Instant::now();
        let o = design_worst_case(&p, &copy, &Backend::InProcess, &stop, vec![], |_| {}).unwrap();
        let last = o.rounds.last().unwrap();
        let evidence = last
            .search
            .as_ref()
            .map_or("-".into(), |s| format!("{} of {}", s.within, s.starts));
        println!(
            "{:<8} {:>10.3} {:>6} {:>8.1e} {:>14.6e} {:>10} {:>14}",
            name,
            t.elapsed().as_secs_f64(),
            last.round,
            last.gap.unwrap_or(f64::NAN),
            last.e_max,
            o.converged,
            evidence
        );
    }
}
