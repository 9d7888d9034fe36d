//! FMU `Spacecraft`: the flexible spacecraft of the `spacecraft` crate behind the FMI 2.0
//! interface. At initialization it builds the nominal design (half flange depth `h(x)`
//! from `xi1..xi6`, no fault) and solves its time-optimal slew on the control-design model
//! (the first `retained_modes` flexible modes), then builds the faulty structure
//! (`h + delta`, `delta(x)` from `delta1..delta6`) on which the slew runs unchanged
//! (assumption A6 of seed 000). The response is evaluated in closed form at every
//! communication point (every mode of the finite-element model, no integration error):
//! the FMU has no continuous states. Time 0 is the start of the maneuver.

use fmusyn_export::{Model, ModelInfo, ModelTable, TableBuilder, Variable, export_fmu};
use spacecraft::{Data, Section, Slew, SlewStates, Structure, degradation, solve, spline};
use std::collections::HashMap;
use std::f64::consts::FRAC_PI_2;
use std::sync::{Mutex, OnceLock};

/// Parameters in table order after the spline coefficients.
const SCALARS: [(&str, f64, &str, &str); 14] = [
    ("theta_star", FRAC_PI_2, "rad", "Slew angle"),
    ("torque_limit", 6.0e4, "N.m", "Torque limit U0"),
    (
        "retained_modes",
        3.0,
        "1",
        "Flexible modes of the control-design model whose vibration the slew cancels",
    ),
    (
        "section",
        1.0,
        "1",
        "Cross-section reading: 1 (default) flanges 5 cm wide on a web of depth 2h, strong axis; 2 flanges 2h wide on a 5 cm web, strong axis; 3 as 2 about the weak axis",
    ),
    ("density", 1880.0, "kg/m3", "Appendage material density"),
    ("modulus", 2.76e11, "N/m2", "Appendage Young's modulus"),
    ("hub_radius", 12.0, "m", "Hub radius R"),
    ("hub_mass", 4500.0, "kg", "Hub mass (solid cylinder)"),
    ("length", 30.0, "m", "Appendage length L"),
    ("web_width", 0.05, "m", "Web width b"),
    ("web_thickness", 0.0175, "m", "Web thickness t1"),
    ("flange_thickness", 0.0075, "m", "Flange thickness t2"),
    ("payload", 9.0, "kg/m", "Distributed payload"),
    ("elements_per_half", 15.0, "1", "Beam elements per half span"),
];

/// Outputs, after the parameters.
const OUTPUTS: [(&str, &str, &str); 19] = [
    (
        "theta",
        "rad",
        "Hub attitude, 0 at the start, theta_star at rest after a faultless slew",
    ),
    ("theta_rate", "rad/s", "Hub angular rate"),
    ("torque", "N.m", "Bang-bang torque of the slew"),
    (
        "maneuver_time",
        "s",
        "Time-optimal maneuver time t_f* of the nominal design",
    ),
    (
        "attitude_error",
        "rad",
        "|theta - theta_star| after the maneuver, 0 during it",
    ),
    (
        "degradation",
        "rad",
        "Performance degradation bound (17) of the faulty structure",
    ),
    (
        "appendage_mass",
        "kg",
        "Material mass of all appendages (payload excluded), nominal design",
    ),
    ("depth_root", "m", "Flange depth 2 h at the hub, nominal design"),
    ("depth_mid", "m", "Flange depth 2 h at L/2, nominal design"),
    ("depth_tip", "m", "Flange depth 2 h at the tip, nominal design"),
    (
        "depth_min",
        "m",
        "Smallest flange depth 2 h at the 31 nodes, nominal design",
    ),
    (
        "depth_max",
        "m",
        "Largest flange depth 2 h at the 31 nodes, nominal design",
    ),
    ("omega1", "rad/s", "First natural frequency, nominal design"),
    ("omega2", "rad/s", "Second natural frequency, nominal design"),
    ("omega3", "rad/s", "Third natural frequency, nominal design"),
    ("fault_min", "m", "Smallest depth error delta at the 31 nodes"),
    ("fault_max", "m", "Largest depth error delta at the 31 nodes"),
    (
        "fault_l1",
        "m2",
        "Integral of |delta| over the span (301-point trapezoidal rule)",
    ),
    (
        "switches",
        "1",
        "Torque switches of the time-optimal slew in each half of the maneuver, mid-maneuver's not counted",
    ),
];

const SCALAR_VR: usize = 12;
const OUTPUT_VR: usize = SCALAR_VR + SCALARS.len();

/// A slew on a faulty structure.
#[derive(Clone, Debug)]
pub struct Spacecraft {
    faulty: Structure,
    slew: Slew,
    /// The faulty structure's states at the slew's breakpoints.
    states: SlewStates,
    theta: f64,
    torque: f64,
    /// The time-independent outputs, from `maneuver_time` on.
    constant: [f64; 16],
}

fn whole(name: &str, v: f64, min: f64) -> Result<usize, String> {
    if v.fract() != 0.0 || v < min || v > 1e4 {
        return Err(format!(
            "{name} must be a whole number of at least {min}, not {v}"
        ));
    }
    Ok(v as usize)
}

impl Spacecraft {
    /// Hub attitude (rad, from the start) and rate at time `t` (s from the start).
    fn attitude(&self, t: f64) -> (f64, f64) {
        let tau = t - self.slew.half_time;
        let state = self.states.at(&self.faulty, tau);
        let (theta, rate) = state.attitude(&self.faulty);
        (theta + 0.5 * self.theta, rate)
    }
}

/// A nominal design (no fault) and its time-optimal slew.
#[derive(Clone)]
struct Nominal {
    structure: Structure,
    slew: Slew,
}

/// The nominal design of `key` (the bits of its parameters), from the cache or from
/// `build`.
fn nominal_of(key: Vec<u64>, build: impl FnOnce() -> Result<Nominal, String>) -> Result<Nominal, String> {
    static CACHE: OnceLock<Mutex<HashMap<Vec<u64>, Nominal>>> = OnceLock::new();
    let cache = CACHE.get_or_init(Default::default);
    if let Some(n) = cache.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
        return Ok(n.clone());
    }
    let nominal = build()?;
    let mut c = cache.lock().unwrap_or_else(|e| e.into_inner());
    if c.len() >= 1024 {
        c.clear();
    }
    c.insert(key, nominal.clone());
    Ok(nominal)
}

impl Model for Spacecraft {
    fn table() -> &'static ModelTable {
        static TABLE: OnceLock<ModelTable> = OnceLock::new();
        TABLE.get_or_init(|| {
            let mut t = TableBuilder::new(ModelInfo {
                name: "Spacecraft",
                description: "Flexible spacecraft with two I-beam appendages (seed 000): time-optimal \
                              rest-to-rest slew of the nominal design applied to a structure with a flange \
                              depth error, evaluated in closed form",
                author: "fmusyn",
                version: env!("CARGO_PKG_VERSION"),
                default_stop_time: 20.0,
                default_step: 0.01,
                internal_step: 1.0,
            });
            for i in 1..=6 {
                let start = if i == 1 { 0.04 } else { 0.0 };
                t.add(
                    Variable::parameter(&format!("xi{i}"), start)
                        .unit("m")
                        .describe(&format!("Coefficient {i} of the half flange depth spline (35)")),
                );
            }
            for i in 1..=6 {
                t.add(
                    Variable::parameter(&format!("delta{i}"), 0.0)
                        .unit("m")
                        .describe(&format!("Coefficient {i} of the flange depth error spline (37)")),
                );
            }
            for (name, start, unit, text) in SCALARS {
                let v = Variable::parameter(name, start).min(0.0).describe(text);
                // Counts and choices are FMI Integers.
                t.add(match name {
                    "retained_modes" => v.integer(),
                    "section" => v.integer().min(1.0).max(3.0),
                    "elements_per_half" => v.integer().min(1.0).max(1e4),
                    _ => v.unit(unit),
                });
            }
            for (name, unit, text) in OUTPUTS {
                t.add(Variable::output(name).unit(unit).describe(text));
            }
            t.build()
        })
    }

    fn new(values: &[f64]) -> Result<Self, String> {
        let xi: [f64; 6] = values[..6].try_into().expect("table layout");
        let delta: [f64; 6] = values[6..12].try_into().expect("table layout");
        let p = &values[SCALAR_VR..OUTPUT_VR];
        let (theta, torque) = (p[0], p[1]);
        let retained = whole("retained_modes", p[2], 0.0)?;
        let section = match whole("section", p[3], 1.0)? {
            1 => Section::Depth,
            2 => Section::Width,
            3 => Section::WidthWeak,
            n => return Err(format!("section must be 1, 2 or 3, not {n}")),
        };
        let d = Data {
            density: p[4],
            modulus: p[5],
            hub_radius: p[6],
            hub_mass: p[7],
            length: p[8],
            web_width: p[9],
            web_thickness: p[10],
            flange_thickness: p[11],
            payload: p[12],
            elements_per_half: whole("elements_per_half", p[13], 1.0)?,
            ..Data::default()
        };
        if !(theta > 0.0 && torque > 0.0 && d.length > 0.0 && d.modulus > 0.0) {
            return Err("theta_star, torque_limit, length and modulus must be positive".into());
        }
        let l = d.length;
        let h = |x: f64| spline(&xi, x, l);
        // Every instance of a search over faults shares the nominal design: build it and
        // solve its slew once per process (both are deterministic, so the cache changes no
        // result).
        let key: Vec<u64> = values[..6].iter().chain(p).map(|v| v.to_bits()).collect();
        let Nominal {
            structure: nominal,
            slew,
        } = nominal_of(key, || {
            let structure = Structure::new(&d, section, h).map_err(|e| format!("nominal design: {e}"))?;
            if retained > structure.frequencies.len() {
                return Err(format!(
                    "retained_modes {retained} exceeds the {} modes of the model",
                    structure.frequencies.len()
                ));
            }
            let slew = solve(
                &structure.frequencies[..retained],
                theta,
                structure.inertia,
                torque,
            )?;
            Ok(Nominal { structure, slew })
        })?;
        let faulty = Structure::new(&d, section, |x| h(x) + spline(&delta, x, l))
            .map_err(|e| format!("faulty structure: {e}"))?;
        let nodes: Vec<f64> = (0..=30).map(|k| 2.0 * h(l * k as f64 / 30.0)).collect();
        let fault: Vec<f64> = (0..=300)
            .map(|k| spline(&delta, l * k as f64 / 300.0, l))
            .collect();
        let omega = |i: usize| nominal.frequencies.get(i).copied().unwrap_or(f64::NAN);
        let constant = [
            slew.time(),
            0.0,
            degradation(&faulty, &slew, theta, torque),
            nominal.appendage_mass,
            2.0 * h(0.0),
            2.0 * h(0.5 * l),
            2.0 * h(l),
            nodes.iter().copied().fold(f64::INFINITY, f64::min),
            nodes.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            omega(0),
            omega(1),
            omega(2),
            fault.iter().step_by(10).copied().fold(f64::INFINITY, f64::min),
            fault
                .iter()
                .step_by(10)
                .copied()
                .fold(f64::NEG_INFINITY, f64::max),
            fault
                .windows(2)
                .map(|p| 0.5 * (p[0].abs() + p[1].abs()))
                .sum::<f64>()
                * l
                / 300.0,
            slew.switches.len() as f64,
        ];
        Ok(Spacecraft {
            states: SlewStates::new(&faulty, &slew, theta, torque),
            faulty,
            slew,
            theta,
            torque,
            constant,
        })
    }

    fn initial_state(&self, _x: &mut [f64]) {}

    fn derivatives(&self, _t: f64, _x: &[f64], _u: &[f64], _dx: &mut [f64]) {}

    fn outputs(&self, t: f64, _x: &[f64], _u: &[f64], values: &mut [f64]) {
        let (theta, rate) = self.attitude(t);
        let tau = t - self.slew.half_time;
        let torque = if tau.abs() < self.slew.half_time {
            self.torque * self.slew.sign(tau)
        } else {
            0.0
        };
        let mut constant = self.constant;
        if t >= self.slew.time() {
            constant[1] = (theta - self.theta).abs();
        }
        values[OUTPUT_VR] = theta;
        values[OUTPUT_VR + 1] = rate;
        values[OUTPUT_VR + 2] = torque;
        values[OUTPUT_VR + 3..OUTPUT_VR + OUTPUTS.len()].copy_from_slice(&constant);
    }
}

export_fmu!(Spacecraft);

#[cfg(test)]
mod tests {
    use super::*;

    fn model(delta1: f64) -> Spacecraft {
        let mut v = Spacecraft::table().start_values();
        v[6] = delta1;
        Spacecraft::new(&v).unwrap()
    }

    #[test]
    fn the_faultless_slew_ends_at_rest_at_theta_star() {
        let m = model(0.0);
        let tf = m.slew.time();
        let (theta, rate) = m.attitude(tf);
        assert!(
            (theta - FRAC_PI_2).abs() < 1e-3,
            "the retained modes end at rest, the others nearly: {theta}"
        );
        assert!(rate.abs() < 1e-2, "{rate}");
        assert_eq!(m.attitude(0.0), (0.0, 0.0));
        assert_eq!(m.constant[15], m.slew.switches.len() as f64);
        // Without a fault the bound is the spillover of the modes the slew does not
        // cancel (the seed's Remark 2.1 counts the retained modes only, where it is 0).
        assert!(
            m.constant[2] > 0.0 && m.constant[2] < 1e-3,
            "spillover {}",
            m.constant[2]
        );
    }

    #[test]
    fn the_simulated_error_never_exceeds_the_bound() {
        let m = model(-0.002);
        let tf = m.slew.time();
        let bound = m.constant[2];
        let worst = (0..20000)
            .map(|k| (m.attitude(tf + 0.01 * k as f64).0 - FRAC_PI_2).abs())
            .fold(0.0, f64::max);
        assert!(
            worst <= bound && worst > 0.5 * bound,
            "simulated {worst}, bound {bound}"
        );
        let mut v = Spacecraft::table().start_values();
        v[0] = -0.01;
        assert!(Spacecraft::new(&v).unwrap_err().contains("no physical section"));
    }
}
