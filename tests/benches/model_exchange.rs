//! `cargo bench -p fmusyn-tests --bench model_exchange`: the launcher in closed loop with
//! controller (26), one-degree theta step, 5 s on a 0.01 s grid, simulated through its
//! Co-Simulation interface (RK4 inside the FMU) and through Model Exchange on fmusyn's
//! solvers, sampled loop (the same loop as Co-Simulation) and continuous loop.
//!
//! Each run's error is its largest deviation over the eight states on the grid from a
//! reference of its own loop: for the sampled loop, Co-Simulation with the FMU's RK4 at a
//! tenth of its default internal step (`internal_step = 1e-4`, an error about 1e-4 of
//! the default's); for the continuous loop, BDF at tolerance 1e-13. Times are the best of seven runs, side by side in one process, and the
//! ratio is to the Co-Simulation run.

use fmusyn_tests::{fmu, workspace};
use orchestrator::controller::Controller;
use orchestrator::drive::Drive;
use orchestrator::fmu::Fmu;
use orchestrator::model_exchange::{Method, Options, TimeBase};
use orchestrator::signal::Signal;
use orchestrator::simulate::{Interface, Setup, simulate};
use orchestrator::trajectory::Trajectory;
use orchestrator::variables::StartValue;
use std::time::Instant;

const STATES: [&str; 8] = ["v", "w", "p", "q", "r", "theta", "psi", "phi"];

fn run(fmu: &Fmu, drive: &Drive, interface: &Interface) -> (Trajectory, f64, usize) {
    run_with(fmu, drive, interface, vec![])
}

fn run_with(
    fmu: &Fmu,
    drive: &Drive,
    interface: &Interface,
    start_values: Vec<StartValue>,
) -> (Trajectory, f64, usize) {
    let setup = Setup {
        start_time: 0.0,
        stop_time: 5.0,
        step: 0.01,
        start_values,
    };
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..7 {
        let mut inst = fmu.instantiate(interface.kind(), "bench").unwrap();
        let t = Instant::now();
        let (traj, stats) = simulate(
            &mut inst,
            fmu.description(),
            &setup,
            drive,
            interface,
            true,
            &mut |_, _, _| {},
        )
        .map_err(|f| f.error.to_string())
        .unwrap();
        best = best.min(t.elapsed().as_secs_f64());
        out = Some((traj, stats.map_or(0, |s| s.steps)));
    }
    let (traj, steps) = out.unwrap();
    (traj, best, steps)
}

fn error(a: &Trajectory, b: &Trajectory) -> f64 {
    STATES
        .iter()
        .flat_map(|s| {
            let (i, j) = (a.index(s).unwrap(), b.index(s).unwrap());
            a.column(i)
                .zip(b.column(j))
                .map(|(x, y)| (x - y).abs())
                .collect::<Vec<_>>()
        })
        .fold(0.0, f64::max)
}

fn me(method: Method, tolerance: f64, time_base: TimeBase) -> Interface {
    Interface::ModelExchange(Options {
        method,
        tolerance,
        time_base,
    })
}

fn main() {
    let fmu = Fmu::open(fmu("Launcher")).unwrap();
    let (ctrl, _) =
        Controller::load(&workspace().join("models/launcher/problems/controller26.toml")).unwrap();
    let refs = vec![
        Signal::step(std::f64::consts::PI / 180.0),
        Signal::step(0.0),
        Signal::step(0.0),
    ];
    let drive = Drive {
        controller: Some((&ctrl, refs)),
        ..Drive::default()
    };
    let fine = vec!["internal_step=1e-4".parse().unwrap()];
    let (sampled_ref, _, _) = run_with(&fmu, &drive, &Interface::CoSimulation, fine);
    let (continuous_ref, _, _) = run(&fmu, &drive, &me(Method::Bdf, 1e-13, TimeBase::Continuous));
    let (cs, cs_time, _) = run(&fmu, &drive, &Interface::CoSimulation);
    println!(
        "| interface | solver | tolerance | loop | steps | error (rad, rad/s) | time (ms) | time / Co-Simulation |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    println!(
        "| Co-Simulation | RK4 in the FMU | - | sampled | 500 | {:.1e} | {:.2} | 1.00 |",
        error(&cs, &sampled_ref),
        1e3 * cs_time
    );
    for (method, tolerance, time_base) in [
        (Method::Tsit45, 1e-6, TimeBase::Sampled),
        (Method::Tsit45, 1e-10, TimeBase::Sampled),
        (Method::Bdf, 1e-6, TimeBase::Sampled),
        (Method::Bdf, 1e-9, TimeBase::Sampled),
        (Method::Esdirk34, 1e-9, TimeBase::Sampled),
        (Method::Tsit45, 1e-9, TimeBase::Continuous),
        (Method::Bdf, 1e-9, TimeBase::Continuous),
    ] {
        let (traj, time, steps) = run(&fmu, &drive, &me(method, tolerance, time_base));
        let reference = match time_base {
            TimeBase::Sampled => &sampled_ref,
            TimeBase::Continuous => &continuous_ref,
        };
        println!(
            "| Model Exchange | {method:?} | {tolerance:e} | {time_base:?} | {steps} | {:.1e} | {:.2} | {:.2} |",
            error(&traj, reference),
            1e3 * time,
            time / cs_time
        );
    }
}
