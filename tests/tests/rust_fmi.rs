//! Our FMUs in an independent importer: the `fmi` crate (rust-fmi) loads, initializes and
//! steps the launcher and F-16 FMUs, FMI 2.0 and FMI 3.0, and gets the same numbers as
//! fmusyn.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::{CoSimulation as CoSimulation3, Common as Common3, Fmi3Model, GetSet};
use fmi::traits::FmiImport;
use fmusyn_tests::{fmu, fmu3};
use orchestrator::drive::Drive;
use orchestrator::fmu::{Fmu, Kind};
use orchestrator::simulate::{Setup, initialize, run};
use orchestrator::variables::StartValue;

/// Steps `name` for 2 s from `starts` in rust-fmi and in fmusyn; `watched` must agree to
/// the bit and its first entry must have moved from `moved_from`.
fn rust_fmi_steps_like_fmusyn(name: &str, starts: &[(&str, f64)], watched: [&str; 2], moved_from: f64) {
    let path = fmu(name);
    let import: Fmi2Import = fmi::import::from_path(&path).expect("rust-fmi loads the FMU");
    assert_eq!(import.model_description().fmi_version, "2.0");
    let md = Fmu::open(&path).unwrap();
    let vr = |name: &str| md.description().variable(name).unwrap().value_reference;

    let mut cs = import
        .instantiate_cs("rust-fmi", false, true)
        .expect("instantiate");
    assert_eq!(Common::get_version(&cs), "2.0");
    let (names, values): (Vec<u32>, Vec<f64>) = starts.iter().map(|(n, v)| (vr(n), *v)).unzip();
    cs.set_real(&names, &values).unwrap();
    cs.setup_experiment(None, 0.0, None).unwrap();
    Common::enter_initialization_mode(&mut cs).unwrap();
    Common::exit_initialization_mode(&mut cs).unwrap();
    let h = 0.01;
    // The communication points of fmusyn and FMPy: t_k = k h, steps t_k+1 - t_k.
    for k in 0..200 {
        let (t, next) = (k as f64 * h, (k + 1) as f64 * h);
        cs.do_step(t, next - t, true).unwrap();
    }
    let mut theirs = [0.0; 2];
    cs.get_real(&[vr(watched[0]), vr(watched[1])], &mut theirs)
        .unwrap();

    // The FMI 3.0 form of the same FMU, through rust-fmi's FMI 3.0 importer.
    let import3: Fmi3Import = fmi::import::from_path(fmu3(name)).expect("rust-fmi loads the FMI 3.0 FMU");
    let mut cs3 = import3
        .instantiate_cs("rust-fmi", false, true, false, false, &[])
        .expect("instantiate FMI 3.0");
    assert_eq!(Common3::get_version(&cs3), "3.0");
    cs3.set_float64(&names, &values).unwrap();
    Common3::enter_initialization_mode(&mut cs3, None, 0.0, None).unwrap();
    Common3::exit_initialization_mode(&mut cs3).unwrap();
    let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
    for k in 0..200 {
        let (t, next) = (k as f64 * h, (k + 1) as f64 * h);
        CoSimulation3::do_step(
            &mut cs3,
            t,
            next - t,
            true,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        )
        .unwrap();
    }
    let mut theirs3 = [0.0; 2];
    cs3.get_float64(&[vr(watched[0]), vr(watched[1])], &mut theirs3)
        .unwrap();
    assert_eq!(
        theirs3, theirs,
        "rust-fmi steps the FMI 3.0 form to the bits of the FMI 2.0 one"
    );

    let setup = Setup {
        start_time: 0.0,
        stop_time: 2.0,
        step: h,
        start_values: starts
            .iter()
            .map(|(n, v)| format!("{n}={v}").parse::<StartValue>().unwrap())
            .collect(),
    };
    let mut inst = md.instantiate(Kind::CoSimulation, "fmusyn").unwrap();
    initialize(&mut inst, md.description(), &setup, true).unwrap();
    let traj = run(&mut inst, md.description(), &setup, &Drive::default()).unwrap();
    let last = traj.len() - 1;
    let ours = [
        traj.row(last)[traj.index(watched[0]).unwrap()],
        traj.row(last)[traj.index(watched[1]).unwrap()],
    ];
    assert_eq!(
        theirs, ours,
        "rust-fmi and fmusyn step the same FMU to the same bits"
    );
    assert!((ours[0] - moved_from).abs() > 1e-3, "{name}: the state moved");
}

#[test]
fn rust_fmi_steps_the_launcher_like_fmusyn() {
    rust_fmi_steps_like_fmusyn(
        "Launcher",
        &[("theta0", 0.05), ("q0", 0.01)],
        ["theta", "w"],
        0.05,
    );
}

#[test]
fn rust_fmi_steps_the_f16_like_fmusyn() {
    // A failed right stabilator and one degree on the left one: the nose goes down.
    let starts = [("eff_stab_right", 0.0), ("d_stab_left", 1.0)];
    rust_fmi_steps_like_fmusyn("F16", &starts, ["alpha", "vt"], 0.29767671106830595);
}
