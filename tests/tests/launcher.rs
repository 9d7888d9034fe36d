//! The launcher plant in closed loop with the published controller (26) of seed 002, and
//! the runner's reuse and threading guarantees on it.

use fmusyn_tests::{fmu, workspace};
use orchestrator::controller::Controller;
use orchestrator::drive::Drive;
use orchestrator::fmu::{Fmu, Kind};
use orchestrator::model_exchange::{Method, Options, TimeBase};
use orchestrator::signal::Signal;
use orchestrator::simulate::{Interface, Setup, initialize, run, simulate};
use orchestrator::trajectory::Trajectory;

const DEG: f64 = std::f64::consts::PI / 180.0;
const ANGLES: [&str; 3] = ["theta", "psi", "phi"];

fn setup() -> Setup {
    Setup {
        start_time: 0.0,
        stop_time: 5.0,
        step: 0.01,
        start_values: vec![],
    }
}

fn step_response(
    fmu: &Fmu,
    channel: &str,
    fresh_instance: Option<&mut orchestrator::fmu::Instance>,
) -> Trajectory {
    let (ctrl, _) =
        Controller::load(&workspace().join("models/launcher/problems/controller26.toml")).unwrap();
    let refs = ANGLES
        .iter()
        .map(|z| Signal::step(if *z == channel { DEG } else { 0.0 }))
        .collect();
    let mut own;
    let (inst, fresh) = match fresh_instance {
        Some(i) => (i, false),
        None => {
            own = fmu.instantiate(Kind::CoSimulation, channel).unwrap();
            (&mut own, true)
        }
    };
    initialize(inst, fmu.description(), &setup(), fresh).unwrap();
    run(
        inst,
        fmu.description(),
        &setup(),
        &Drive {
            inputs: vec![],
            controller: Some((&ctrl, refs)),
            ..Drive::default()
        },
    )
    .unwrap()
}

/// Seed 002, section 4.1, checked as the foundation issue states it: each one-degree step
/// settles within 2% before t = 5 s, and the two other angles stay below 2% of the step.
#[test]
fn controller_26_tracks_and_decouples_every_angle() {
    let fmu = Fmu::open(fmu("Launcher")).unwrap();
    for channel in ANGLES {
        let (settled, overshoot, others) = step_figures(&step_response(&fmu, channel, None), channel);
        assert!(
            settled < 5.0 - 0.01,
            "{channel}: outside the 2% band until t = {settled}"
        );
        let mut report = format!(
            "{channel} step: within 2% from t = {settled:.2} s, overshoot {:.1}%",
            100.0 * overshoot
        );
        for (other, peak) in ANGLES.iter().filter(|z| **z != channel).zip(others) {
            assert!(
                peak < 0.02,
                "{channel} step: |{other}| reaches {:.3}% of the step",
                100.0 * peak
            );
            report += &format!(", peak |{other}| {:.2}%", 100.0 * peak);
        }
        eprintln!("{report}");
    }
}

#[test]
fn a_reset_instance_reproduces_a_fresh_one_bit_for_bit() {
    let fmu = Fmu::open(fmu("Launcher")).unwrap();
    let fresh = step_response(&fmu, "psi", None);
    let mut inst = fmu.instantiate(Kind::CoSimulation, "reused").unwrap();
    let _ = step_response(&fmu, "theta", Some(&mut inst));
    let reused = step_response(&fmu, "psi", Some(&mut inst));
    assert_eq!(fresh, reused);
}

#[test]
fn instances_on_other_threads_give_the_same_bits() {
    let fmu = Fmu::open(fmu("Launcher")).unwrap();
    let serial: Vec<Trajectory> = ANGLES.iter().map(|c| step_response(&fmu, c, None)).collect();
    let parallel: Vec<Trajectory> = std::thread::scope(|s| {
        let handles: Vec<_> = ANGLES
            .iter()
            .map(|c| s.spawn(|| step_response(&fmu, c, None)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(serial, parallel);
}

#[test]
fn instances_move_between_threads() {
    let fmu = Fmu::open(fmu("Launcher")).unwrap();
    let mut inst = fmu.instantiate(Kind::CoSimulation, "mover").unwrap();
    let a = step_response(&fmu, "phi", Some(&mut inst));
    let (b, _inst) = std::thread::scope(|s| {
        s.spawn(move || {
            let b = step_response(&fmu, "phi", Some(&mut inst));
            (b, inst)
        })
        .join()
        .unwrap()
    });
    assert_eq!(a, b);
}

/// The step responses of controller (26) on the Model Exchange interface: `(time, theta,
/// psi, phi)` columns of a `channel` step with the given time base and step.
fn me_step_response(fmu: &Fmu, channel: &str, time_base: TimeBase, step: f64) -> Trajectory {
    let (ctrl, _) =
        Controller::load(&workspace().join("models/launcher/problems/controller26.toml")).unwrap();
    let refs = ANGLES
        .iter()
        .map(|z| Signal::step(if *z == channel { DEG } else { 0.0 }))
        .collect();
    let drive = Drive {
        controller: Some((&ctrl, refs)),
        ..Drive::default()
    };
    let interface = Interface::ModelExchange(Options {
        method: Method::Tsit45,
        tolerance: 1e-10,
        time_base,
    });
    let setup = Setup { step, ..setup() };
    let mut inst = fmu.instantiate(Kind::ModelExchange, channel).unwrap();
    simulate(
        &mut inst,
        fmu.description(),
        &setup,
        &drive,
        &interface,
        true,
        &mut |_, _, _| {},
    )
    .map_err(|f| f.error.to_string())
    .unwrap()
    .0
}

#[test]
fn model_exchange_runs_on_other_threads_give_the_same_bits() {
    let fmu = Fmu::open(fmu("Launcher")).unwrap();
    let run = |c: &str| me_step_response(&fmu, c, TimeBase::Continuous, 0.01);
    let serial: Vec<Trajectory> = ANGLES.iter().map(|c| run(c)).collect();
    let parallel: Vec<Trajectory> = std::thread::scope(|s| {
        let handles: Vec<_> = ANGLES.iter().map(|c| s.spawn(move || run(c))).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(serial, parallel);
}

/// Within 2% of the step from this time on, the overshoot, and the peak of the other two
/// angles, as fractions of the step.
fn step_figures(t: &Trajectory, channel: &str) -> (f64, f64, Vec<f64>) {
    let j = t.index(channel).unwrap();
    let settled = t
        .time
        .iter()
        .zip(t.column(j))
        .filter(|(_, z)| (z - DEG).abs() > 0.02 * DEG)
        .map(|(t, _)| *t)
        .fold(0.0, f64::max);
    let overshoot = t.column(j).fold(f64::MIN, f64::max) / DEG - 1.0;
    let others = ANGLES
        .iter()
        .filter(|z| **z != channel)
        .map(|z| t.column(t.index(z).unwrap()).map(f64::abs).fold(0.0, f64::max) / DEG)
        .collect();
    (settled, overshoot, others)
}

/// As the communication step shrinks, the sampled loop (sample and hold, forward-Euler
/// integral) converges to the continuous one at first order; and the continuous loop
/// settles faster, with less overshoot, as the seed's continuous-time design intends.
#[test]
fn the_sampled_loop_converges_to_the_continuous_one_as_the_step_shrinks() {
    let fmu = Fmu::open(fmu("Launcher")).unwrap();
    let continuous = me_step_response(&fmu, "theta", TimeBase::Continuous, 0.0025);
    let j = continuous.index("theta").unwrap();
    let mut errors = Vec::new();
    for (step, stride) in [(0.01, 4), (0.005, 2), (0.0025, 1)] {
        let sampled = me_step_response(&fmu, "theta", TimeBase::Sampled, step);
        let err = (0..continuous.len())
            .step_by(4)
            .map(|i| (continuous.row(i)[j] - sampled.row(i / stride)[j]).abs())
            .fold(0.0, f64::max);
        errors.push(err / DEG);
    }
    eprintln!("sampled vs continuous, largest theta difference / step: {errors:?}");
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!(
            (1.7..2.4).contains(&ratio),
            "halving the step divides the error by {ratio}"
        );
    }
    for channel in ANGLES {
        let cont = step_figures(
            &me_step_response(&fmu, channel, TimeBase::Continuous, 0.01),
            channel,
        );
        let samp = step_figures(&me_step_response(&fmu, channel, TimeBase::Sampled, 0.01), channel);
        let cs = step_figures(&step_response(&fmu, channel, None), channel);
        eprintln!("{channel}: continuous {cont:.4?}, sampled {samp:.4?}");
        assert!(
            (samp.0 - cs.0).abs() < 1e-9,
            "sampled Model Exchange settles as Co-Simulation"
        );
        assert!(cont.0 < samp.0, "{channel}: the continuous loop settles first");
        assert!(cont.1 < samp.1, "{channel}: with less overshoot");
        for other in cont.2.iter().chain(&samp.2) {
            assert!(*other < 0.02, "{channel}: couplings stay below 2%");
        }
    }
}
