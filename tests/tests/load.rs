//! Determinism and memory under load: many closed-loop simulations of the launcher on the
//! thread pool, each instance reset and reused, against the same simulations run serially.

use fmusyn_tests::launcher_problem;
use orchestrator::design::{Evaluator, Problem};
use orchestrator::fmu::Fmu;
use rayon::prelude::*;

/// Resident memory of this process in bytes (Linux).
fn resident_bytes() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    let pages: u64 = statm.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * 4096
}

/// A digest of the bits of every sample of a response (SipHash with fixed keys).
fn digest(values: &[f64]) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::hash::DefaultHasher::new();
    for v in values {
        v.to_bits().hash(&mut h);
    }
    h.finish()
}

#[test]
fn ten_thousand_parallel_simulations_match_the_serial_ones_and_memory_stays_flat() {
    const JOBS: usize = 10_000;
    let dir = tempfile::tempdir().unwrap();
    let problem = Problem::load(&launcher_problem(dir.path())).unwrap();
    let fmu = Fmu::open(&problem.fmu).unwrap();
    let ev = Evaluator::new(&problem, &fmu).unwrap();
    let kappa0 = problem.space.get(&problem.controller);
    let scenarios = problem.scenarios.len();
    // Job i: scenario i mod 3 with every gain moved by up to +-0.05%, differently per job.
    let design = |i: usize| -> Vec<f64> {
        kappa0
            .iter()
            .enumerate()
            .map(|(j, k)| k * (1.0 + 1e-3 * (((i * 31 + j * 17) % 97) as f64 / 97.0 - 0.5)))
            .collect()
    };
    let run = |i: usize| digest(&ev.simulate(i % scenarios, &design(i)).unwrap().values);
    // Warm up the instance pool, then measure.
    let _: Vec<_> = (0..64).into_par_iter().map(run).collect();
    let before = resident_bytes();
    let parallel: Vec<u64> = (0..JOBS).into_par_iter().map(run).collect();
    let after = resident_bytes();
    // The serial reference for every tenth job (the parallel results are all kept).
    for i in (0..JOBS).step_by(10) {
        assert_eq!(parallel[i], run(i), "job {i} differs from its serial run");
    }
    let growth = after.saturating_sub(before);
    eprintln!(
        "{JOBS} simulations on {} threads: resident {:.1} MB before, {:.1} MB after",
        rayon::current_num_threads(),
        before as f64 / 1e6,
        after as f64 / 1e6,
    );
    // Distinct designs give distinct responses: the digests are not all one value.
    assert!(parallel.iter().any(|&d| d != parallel[0]));
    // Flat: less than 400 bytes per simulation on average.
    assert!(
        growth < 4 << 20,
        "memory grew by {growth} bytes over {JOBS} simulations"
    );
}
