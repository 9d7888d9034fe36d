//! `cargo bench -p fmusyn-tests --bench fmi_overhead`: communication steps per second of
//! the launcher, side by side in one run: the model called in-process with the same RK4,
//! the FMU through fmusyn's FMI binding, and the FMU stepped by FMPy's `FMU2Slave`.
//!
//! Every variant runs the same experiment: 200 s of open-loop flight from the same initial
//! state, communication step 0.01 s, and reads every output after every step; once with
//! the default internal step 1e-3 s (10 RK4 substeps per step) and once with 1e-2 s (one
//! substep, so that the per-call costs of FMI and FMPy weigh most). The best of three
//! repetitions counts.

use fmusyn_export::integrator::{Rk4, substeps};
use fmusyn_tests::{fmu, python, workspace};
use launcher::{NU, NX, Params};
use orchestrator::fmu::{Fmu, Kind};
use orchestrator::simulate::{Setup, initialize, output_names};
use orchestrator::variables::{StartValue, real_vrs};
use std::hint::black_box;
use std::process::Command;
use std::time::Instant;

const H: f64 = 0.01;
const STEPS: usize = 20_000;
const START: [(&str, f64); 2] = [("theta0", 0.05), ("q0", 0.01)];

fn best_of_three(mut f: impl FnMut() -> f64) -> f64 {
    (0..3).map(|_| f()).fold(0.0, f64::max)
}

fn in_process(internal: f64) -> f64 {
    let p = Params::default();
    let u = [0.0; NU];
    let mut rk4 = Rk4::new(NX);
    best_of_three(|| {
        let mut x = [0.0; NX];
        x[5] = START[0].1;
        x[3] = START[1].1;
        let mut out = [0.0; NX];
        let start = Instant::now();
        let mut t = 0.0;
        for k in 0..STEPS {
            let next = (k + 1) as f64 * H;
            let xs: &mut [f64] = &mut x;
            rk4.integrate(
                |_, x, dx| {
                    let (x, dx): (&[f64; NX], &mut [f64; NX]) =
                        (x.try_into().unwrap(), dx.try_into().unwrap());
                    launcher::derivatives(&p, x, &u, dx)
                },
                t,
                xs,
                next - t,
                substeps(next - t, internal),
            );
            out.copy_from_slice(&x);
            black_box(&out);
            t = next;
        }
        STEPS as f64 / start.elapsed().as_secs_f64()
    })
}

fn through_fmi(fmu: &Fmu, internal: f64) -> f64 {
    let md = fmu.description();
    let outputs = output_names(md);
    let vrs = real_vrs(md, "Launcher", &outputs).unwrap();
    let setup = Setup {
        start_time: 0.0,
        stop_time: STEPS as f64 * H,
        step: H,
        start_values: start_values(internal)
            .iter()
            .map(|(n, v)| StartValue {
                name: n.clone(),
                value: v.to_string(),
            })
            .collect(),
    };
    let mut inst = fmu.instantiate(Kind::CoSimulation, "bench").unwrap();
    let mut fresh = true;
    let mut y = vec![0.0; vrs.len()];
    best_of_three(|| {
        initialize(&mut inst, md, &setup, fresh).unwrap();
        fresh = false;
        let start = Instant::now();
        let mut t = 0.0;
        for k in 0..STEPS {
            let next = (k + 1) as f64 * H;
            inst.set_communication_point(t);
            inst.do_step(next - t).unwrap();
            inst.get_real(&vrs, &mut y).unwrap();
            black_box(&y);
            t = next;
        }
        STEPS as f64 / start.elapsed().as_secs_f64()
    })
}

fn start_values(internal: f64) -> Vec<(String, f64)> {
    let mut v: Vec<(String, f64)> = START.iter().map(|(n, v)| (n.to_string(), *v)).collect();
    v.push(("internal_step".into(), internal));
    v
}

fn fmpy(path: &std::path::Path, internal: f64) -> Option<f64> {
    let script = workspace().join("tests/python/fmpy_step_loop.py");
    let py = std::panic::catch_unwind(python).ok()?;
    let mut cmd = Command::new(py);
    cmd.arg(script)
        .arg(path)
        .arg(STEPS.to_string())
        .arg(H.to_string());
    cmd.args(start_values(internal).iter().map(|(n, v)| format!("{n}={v}")));
    let out = cmd.output().ok()?;
    String::from_utf8_lossy(&out.stdout).trim().parse().ok()
}

fn main() {
    let path = fmu("Launcher");
    let fmu = Fmu::open(&path).unwrap();
    println!("launcher: {STEPS} communication steps of {H} s, doStep + getReal of the 8 outputs each step");
    println!(
        "{:<16} {:<30} {:>12} {:>12} {:>14}",
        "internal step", "variant", "steps/s", "us/step", "vs in-process"
    );
    for internal in [1e-3, 1e-2] {
        let native = in_process(internal);
        let fmi = through_fmi(&fmu, internal);
        let py = fmpy(&path, internal);
        let row = |name: &str, rate: f64| {
            println!(
                "{:<16} {:<30} {:>12.0} {:>12.3} {:>13.2}x",
                format!("{internal} s"),
                name,
                rate,
                1e6 / rate,
                native / rate
            );
        };
        row("in-process model (same RK4)", native);
        row("fmusyn through FMI 2.0", fmi);
        match py {
            Some(py) => {
                row("FMPy FMU2Slave", py);
                println!(
                    "{:<16} FMI cost {:.2}x in-process; fmusyn {:.1}x faster than FMPy, which adds {:.2} us per step",
                    "",
                    native / fmi,
                    fmi / py,
                    1e6 / py - 1e6 / fmi
                );
            }
            None => println!("FMPy not available: create .venv with fmpy (scripts/test.sh does)"),
        }
    }
}
