//! `cargo bench -p fmusyn-tests --bench isolation`: what `--isolated` costs against
//! in-process evaluation, side by side in one run. Per simulation (median of 200, one
//! thread, the worker reused): a scenario of the launcher loop and of the C lag FMU (a
//! few hundred steps, where the fixed cost of a round trip shows). Per design (best of
//! five, two threads): the launcher's nonlinear stage from the documented start, and the
//! truss design `gt.toml` (parameter linearizations in the workers).

use fmusyn_tests::{LAG_PI_PROBLEM, fmu, fmusyn_binary, lag_fmu, launcher_problem, truss_problem};
use orchestrator::design::{Backend, Evaluator, Isolation, Problem, optimize_from};
use orchestrator::fmu::Fmu;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

fn isolation() -> Isolation {
    Isolation {
        program: fmusyn_binary(),
        args: vec!["worker".into()],
        timeout: Some(Duration::from_secs(60)),
    }
}

fn evaluator<'a>(p: &'a Problem, fmu: &'a Fmu, isolated: bool) -> Evaluator<'a> {
    Backend::of(isolated.then(isolation))
        .evaluator(p, fmu, false)
        .unwrap()
}

/// Median wall time of one simulation of scenario 0, in microseconds.
fn simulation_us(p: &Problem, fmu: &Fmu, isolated: bool) -> f64 {
    let ev = evaluator(p, fmu, isolated);
    let kappa = p.space.get(&p.controller);
    ev.simulate(0, &kappa).unwrap(); // start the worker, warm the caches
    let mut t: Vec<f64> = (0..200)
        .map(|_| {
            let s = Instant::now();
            ev.simulate(0, &kappa).unwrap();
            s.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[100]
}

/// Best wall time of five designs from the problem's start on two threads, in seconds,
/// and the iterations of the last.
fn design_s(p: &Problem, fmu: &Fmu, isolated: bool) -> (f64, usize) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let kappa0 = p.space.get(&p.controller);
    let mut best = (f64::INFINITY, 0);
    for _ in 0..5 {
        let start = Instant::now();
        let ev = evaluator(p, fmu, isolated);
        let o = pool
            .install(|| optimize_from(&ev, &kappa0, &AtomicBool::new(false)))
            .unwrap();
        let wall = start.elapsed().as_secs_f64();
        if wall < best.0 {
            best = (wall, o.iterations);
        }
    }
    best
}

fn problem(path: &Path) -> (Problem, Fmu) {
    let p = Problem::load(path).unwrap();
    let fmu = Fmu::open(&p.fmu).unwrap();
    (p, fmu)
}

fn main() {
    let dir = tempfile::tempdir().unwrap();
    let (lag_dir, _) = lag_fmu(&[]);
    std::fs::write(lag_dir.path().join("pi.toml"), LAG_PI_PROBLEM).unwrap();
    let _ = fmu("Launcher");
    let launcher = problem(&launcher_problem(dir.path()));
    let lag = problem(&lag_dir.path().join("pi.toml"));
    let truss = problem(&truss_problem(dir.path(), "gt.toml"));

    println!("isolated (worker processes) against in-process evaluation");
    println!(
        "{:<44} {:>14} {:>14} {:>8}",
        "one simulation, median of 200", "in-process", "isolated", "ratio"
    );
    for (name, (p, fmu)) in [
        ("launcher loop, tracking scenario", &launcher),
        ("C lag FMU, PI loop", &lag),
    ] {
        let steps = p.scenarios[0].setup.grid().unwrap().len() - 1;
        let (a, b) = (simulation_us(p, fmu, false), simulation_us(p, fmu, true));
        println!(
            "{:<44} {:>11.1} us {:>11.1} us {:>7.2}x",
            format!("{name} ({steps} steps)"),
            a,
            b,
            b / a
        );
    }
    println!();
    println!(
        "{:<44} {:>14} {:>14} {:>8}",
        "one design, best of 5, 2 threads", "in-process", "isolated", "ratio"
    );
    for (name, p, fmu) in [
        ("launcher, nonlinear stage", &launcher.0, &launcher.1),
        ("truss gt.toml (areas and gains)", &truss.0, &truss.1),
    ] {
        let ((a, it), (b, it_b)) = (design_s(p, fmu, false), design_s(p, fmu, true));
        assert_eq!(it, it_b, "the same run either way");
        println!(
            "{:<44} {:>12.3} s {:>12.3} s {:>7.2}x",
            format!("{name} ({it} iterations)"),
            a,
            b,
            b / a
        );
    }
}
