//! FMU `F16`: the Stevens & Lewis F-16 of the `f16` crate behind the FMI 2.0 interface,
//! trimmed at initialization to wings-level flight at the flight condition of its
//! parameters, with five surfaces whose effectiveness parameters realize the failure
//! modes of seed 002 (Table 1).
//!
//! Surface mapping: the model's symmetric elevator is the mean of the two stabilators,
//! `elevator = trim + (e_sr d_sr + e_sl d_sl) / 2`, its aileron the half difference of the
//! two ailerons, `aileron = (e_ar d_ar - e_al d_al) / 2` (each aileron positive trailing
//! edge down), and `rudder = e_r d_r`; `e` are the effectiveness parameters in [0, 1] and
//! `d` the input increments from trim (deg), so a failed surface (`e = 0`) stays at its
//! trim deflection. The model has no rolling moment from differential stabilator: the
//! book's tables give only the symmetric elevator. Deflections are limited to the book's
//! ranges (elevator +-25 deg, aileron +-21.5 deg, rudder +-30 deg).

use f16::{Controls, NX, STATE_NAMES, Trim, trim};
use fmusyn_export::{Model, ModelInfo, ModelTable, TableBuilder, Variable, export_fmu};
use std::sync::OnceLock;

/// The effectiveness parameters and the matching inputs, in table order.
const SURFACES: [(&str, &str); 5] = [
    ("stab_right", "right stabilator"),
    ("stab_left", "left stabilator"),
    ("ail_right", "right aileron"),
    ("ail_left", "left aileron"),
    ("rudder", "rudder"),
];

/// Units and meanings of the states, in state order.
const STATE_INFO: [(&str, &str); NX] = [
    ("ft/s", "True airspeed"),
    ("rad", "Angle of attack"),
    ("rad", "Sideslip angle"),
    ("rad", "Roll angle"),
    ("rad", "Pitch angle"),
    ("rad", "Yaw angle"),
    ("rad/s", "Roll rate (body x)"),
    ("rad/s", "Pitch rate (body y)"),
    ("rad/s", "Yaw rate (body z)"),
    ("ft", "North position"),
    ("ft", "East position"),
    ("ft", "Altitude"),
    ("%", "Engine power"),
];

/// The outputs computed from the state, after the states.
const DERIVED: [(&str, &str, &str); 12] = [
    ("du", "ft/s", "Body x velocity, perturbation from trim"),
    ("dw", "ft/s", "Body z velocity, perturbation from trim"),
    ("dq", "deg/s", "Pitch rate, perturbation from trim"),
    ("dv", "ft/s", "Body y velocity, perturbation from trim"),
    ("dp", "deg/s", "Roll rate, perturbation from trim"),
    ("dr", "deg/s", "Yaw rate, perturbation from trim"),
    (
        "mu_dot",
        "deg/s",
        "Stability-axis roll rate p cos(alpha) + r sin(alpha)",
    ),
    ("dalpha", "deg", "Angle of attack, perturbation from trim"),
    ("dbeta", "deg", "Sideslip angle, perturbation from trim"),
    ("alpha_trim", "deg", "Angle of attack at trim"),
    ("elevator_trim", "deg", "Elevator (both stabilators) at trim"),
    ("throttle_trim", "1", "Throttle at trim"),
];

/// Value references, in table order: flight condition, effectiveness, inputs, states,
/// derived outputs.
const EFFECT_VR: usize = 3;
const STATE_VR: usize = EFFECT_VR + 5 + 6;
const DERIVED_VR: usize = STATE_VR + NX;

/// The trimmed aircraft and its surface effectiveness.
#[derive(Clone, Debug)]
pub struct F16 {
    trim: Trim,
    xcg: f64,
    effect: [f64; 5],
}

impl F16 {
    /// The aerodynamic controls for input increments `d` (five surfaces, deg).
    fn controls(&self, d: &[f64]) -> Controls {
        let e = &self.effect;
        let t = &self.trim.controls;
        Controls {
            throttle: t.throttle,
            elevator: (t.elevator + (e[0] * d[0] + e[1] * d[1]) / 2.0).clamp(-25.0, 25.0),
            aileron: ((e[2] * d[2] - e[3] * d[3]) / 2.0).clamp(-21.5, 21.5),
            rudder: (t.rudder + e[4] * d[4]).clamp(-30.0, 30.0),
        }
    }
}

/// Body velocities `(u, v, w)` of a state.
fn body_velocity(x: &[f64]) -> [f64; 3] {
    let (vt, alpha, beta) = (x[0], x[1], x[2]);
    [
        vt * alpha.cos() * beta.cos(),
        vt * beta.sin(),
        vt * alpha.sin() * beta.cos(),
    ]
}

impl Model for F16 {
    fn table() -> &'static ModelTable {
        static TABLE: OnceLock<ModelTable> = OnceLock::new();
        TABLE.get_or_init(|| {
            let mut t = TableBuilder::new(ModelInfo {
                name: "F16",
                description: "Stevens & Lewis nonlinear F-16, 13 states, trimmed to wings-level flight at \
                              initialization, five surfaces with effectiveness parameters (seed 002, \
                              section 4.2)",
                author: "fmusyn",
                version: env!("CARGO_PKG_VERSION"),
                default_stop_time: 10.0,
                default_step: 0.01,
                internal_step: 5e-3,
            });
            t.add(
                Variable::parameter("vt_trim", 250.0)
                    .unit("ft/s")
                    .min(1.0)
                    .describe("True airspeed of the trim condition"),
            );
            t.add(
                Variable::parameter("altitude_trim", 10000.0)
                    .unit("ft")
                    .min(0.0)
                    .max(60000.0)
                    .describe("Altitude of the trim condition"),
            );
            t.add(
                Variable::parameter("xcg", 0.35)
                    .unit("1")
                    .min(0.0)
                    .max(1.0)
                    .describe("Centre of gravity, fraction of the mean aerodynamic chord"),
            );
            for (name, what) in SURFACES {
                t.add(
                    Variable::parameter(&format!("eff_{name}"), 1.0)
                        .unit("1")
                        .min(0.0)
                        .max(1.0)
                        .describe(&format!(
                            "Effectiveness of the {what} (1 healthy, 0 failed at trim)"
                        )),
                );
            }
            for (name, what) in SURFACES {
                t.add(
                    Variable::input(&format!("d_{name}"), 0.0)
                        .unit("deg")
                        .describe(&format!("Deflection of the {what} from trim")),
                );
            }
            t.add(
                Variable::input("w_gust", 0.0)
                    .unit("ft/s")
                    .describe("Vertical wind along body z: the air-relative velocity is (u, v, w - w_gust)"),
            );
            for (name, (unit, text)) in STATE_NAMES.iter().zip(STATE_INFO) {
                t.state(Variable::output(name).unit(unit).describe(text));
            }
            for (name, unit, text) in DERIVED {
                t.add(Variable::output(name).unit(unit).describe(text));
            }
            t.build()
        })
    }

    fn new(values: &[f64]) -> Result<Self, String> {
        let (vt, altitude, xcg) = (values[0], values[1], values[2]);
        let effect: [f64; 5] = values[EFFECT_VR..EFFECT_VR + 5].try_into().expect("table layout");
        Ok(F16 {
            trim: trim(vt, altitude, xcg)?,
            xcg,
            effect,
        })
    }

    fn initial_state(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.trim.state);
    }

    fn derivatives(&self, _t: f64, x: &[f64], u: &[f64], dx: &mut [f64]) {
        let x: &[f64; NX] = x.try_into().expect("NX states");
        dx.copy_from_slice(&f16::derivatives(x, &self.controls(&u[..5]), self.xcg, u[5]));
    }

    fn outputs(&self, _t: f64, x: &[f64], _u: &[f64], values: &mut [f64]) {
        let [u, v, w] = body_velocity(x);
        let [u0, _, w0] = body_velocity(&self.trim.state);
        let x0 = &self.trim.state;
        let (alpha, p, q, r) = (x[1], x[6], x[7], x[8]);
        let derived = [
            u - u0,
            w - w0,
            (q - x0[7]).to_degrees(),
            v,
            (p - x0[6]).to_degrees(),
            (r - x0[8]).to_degrees(),
            (p * alpha.cos() + r * alpha.sin()).to_degrees(),
            (alpha - x0[1]).to_degrees(),
            (x[2] - x0[2]).to_degrees(),
            x0[1].to_degrees(),
            self.trim.controls.elevator,
            self.trim.controls.throttle,
        ];
        values[DERIVED_VR..DERIVED_VR + DERIVED.len()].copy_from_slice(&derived);
    }
}

export_fmu!(F16);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_layout_matches_the_value_references() {
        let t = F16::table();
        assert_eq!(t.vr("vt_trim"), Some(0));
        assert_eq!(t.vr("eff_stab_right"), Some(EFFECT_VR));
        assert_eq!(t.vr("vt"), Some(STATE_VR));
        assert_eq!(t.vr("du"), Some(DERIVED_VR));
        assert_eq!(t.vr("throttle_trim"), Some(DERIVED_VR + DERIVED.len() - 1));
        assert_eq!((t.inputs.len(), t.states.len()), (6, NX));
    }

    #[test]
    fn the_default_condition_trims_at_high_angle_of_attack_and_stays_there() {
        let values = F16::table().start_values();
        let m = F16::new(&values).unwrap();
        let alpha = m.trim.state[1].to_degrees();
        assert!((16.0..18.0).contains(&alpha), "alpha {alpha} deg");
        let mut dx = [0.0; NX];
        m.derivatives(0.0, &m.trim.state, &[0.0; 6], &mut dx);
        for (i, d) in dx.iter().enumerate().filter(|(i, _)| *i != 9) {
            assert!(d.abs() <= 1e-8, "{}' = {d}", STATE_NAMES[i]);
        }
    }

    #[test]
    fn surfaces_map_to_elevator_aileron_rudder_with_their_effectiveness() {
        let mut values = F16::table().start_values();
        values[EFFECT_VR] = 0.0; // right stabilator failed
        values[EFFECT_VR + 3] = 0.5; // left aileron half effective
        let m = F16::new(&values).unwrap();
        let el0 = m.trim.controls.elevator;
        let c = m.controls(&[2.0, 2.0, 4.0, -4.0, 3.0]);
        assert!((c.elevator - (el0 + 1.0)).abs() < 1e-12);
        assert!((c.aileron - (4.0 + 2.0) / 2.0).abs() < 1e-12);
        assert_eq!(c.rudder, 3.0);
        assert_eq!(m.controls(&[0.0, 0.0, 100.0, 0.0, -100.0]).aileron, 21.5);
        values[0] = 3000.0;
        assert!(F16::new(&values).unwrap_err().contains("no trim"));
    }
}
