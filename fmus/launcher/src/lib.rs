//! FMU `Launcher`: the VLS launcher attitude model of the `launcher` crate behind the FMI
//! 2.0 interface. Every coefficient and every initial state is a parameter; every state is
//! an output.

use fmusyn_export::{Model, ModelInfo, ModelTable, TableBuilder, Variable, export_fmu};
use launcher::{INPUT_NAMES, NU, NX, PARAM_INFO, Params, STATE_NAMES};
use std::sync::OnceLock;

/// Units and meanings of the states, in state order.
const STATE_INFO: [(&str, &str); NX] = [
    ("m/s", "Sideslip velocity (body y)"),
    ("m/s", "Normal velocity (body z)"),
    ("rad/s", "Roll rate"),
    ("rad/s", "Pitch rate"),
    ("rad/s", "Yaw rate"),
    ("rad", "Pitch attitude angle"),
    ("rad", "Yaw attitude angle"),
    ("rad", "Roll attitude angle"),
];

const INPUT_INFO: [&str; NU] = [
    "Pitch nozzle deflection",
    "Yaw nozzle deflection",
    "Roll nozzle deflection",
];

/// The launcher with its parameters read from the FMU variables.
#[derive(Clone, Debug)]
pub struct Launcher {
    params: Params,
    x0: [f64; NX],
}

/// Value references: the coefficients first, then the initial states, the inputs and the
/// states (so that `table()` and `new()` agree by construction).
const X0_VR: usize = PARAM_INFO.len();

impl Model for Launcher {
    fn table() -> &'static ModelTable {
        static TABLE: OnceLock<ModelTable> = OnceLock::new();
        TABLE.get_or_init(|| {
            let mut t = TableBuilder::new(ModelInfo {
                name: "Launcher",
                description: "VLS satellite launcher, nonlinear 8-state attitude dynamics in the \
                              atmospheric phase (Simoes, Apkarian and Noll, section 4.1)",
                author: "fmusyn",
                version: env!("CARGO_PKG_VERSION"),
                default_stop_time: 5.0,
                default_step: 0.01,
                internal_step: 1e-3,
            });
            let defaults = Params::default().to_array();
            for ((name, unit, text), value) in PARAM_INFO.iter().zip(defaults) {
                t.add(Variable::parameter(name, value).unit(unit).describe(text));
            }
            for (name, (unit, text)) in STATE_NAMES.iter().zip(STATE_INFO) {
                t.add(
                    Variable::parameter(&format!("{name}0"), 0.0)
                        .unit(unit)
                        .describe(&format!("Initial value of {name}: {text}")),
                );
            }
            for (name, text) in INPUT_NAMES.iter().zip(INPUT_INFO) {
                t.add(Variable::input(name, 0.0).unit("rad").describe(text));
            }
            for (name, (unit, text)) in STATE_NAMES.iter().zip(STATE_INFO) {
                t.state(Variable::output(name).unit(unit).describe(text));
            }
            t.directional();
            t.build()
        })
    }

    fn new(values: &[f64]) -> Result<Self, String> {
        let params: &[f64; PARAM_INFO.len()] = values[..X0_VR].try_into().expect("table layout");
        let x0: [f64; NX] = values[X0_VR..X0_VR + NX].try_into().expect("table layout");
        if x0[6].cos().abs() < 1e-6 {
            return Err(format!(
                "initial yaw angle psi0 = {} rad is at the +-90 deg singularity of the attitude kinematics",
                x0[6]
            ));
        }
        Ok(Launcher {
            params: Params::from_array(params),
            x0,
        })
    }

    fn initial_state(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x0);
    }

    fn derivatives(&self, _t: f64, x: &[f64], u: &[f64], dx: &mut [f64]) {
        let x: &[f64; NX] = x.try_into().expect("NX states");
        let u: &[f64; NU] = u.try_into().expect("NU inputs");
        let dx: &mut [f64; NX] = dx.try_into().expect("NX derivatives");
        launcher::derivatives(&self.params, x, u, dx);
    }

    /// From the model's analytic Jacobians; every output is a state.
    fn directional(
        &self,
        _t: f64,
        x: &[f64],
        u: &[f64],
        dx: &[f64],
        du: &[f64],
        ddx: &mut [f64],
        _values: &mut [f64],
    ) {
        let x: &[f64; NX] = x.try_into().expect("NX states");
        let u: &[f64; NU] = u.try_into().expect("NU inputs");
        let (a, b) = launcher::jacobian(&self.params, x, u);
        for (i, d) in ddx.iter_mut().enumerate() {
            *d = (a[i].iter().zip(dx)).map(|(a, v)| a * v).sum::<f64>()
                + (b[i].iter().zip(du)).map(|(b, v)| b * v).sum::<f64>();
        }
    }
}

export_fmu!(Launcher);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_layout_matches_new() {
        let t = Launcher::table();
        assert_eq!(t.vr("g"), Some(0));
        assert_eq!(t.vr("v0"), Some(X0_VR));
        assert_eq!(t.inputs.len(), NU);
        assert_eq!(t.states.len(), NX);
        let mut values = t.start_values();
        values[t.vr("theta0").unwrap()] = 0.1;
        let m = Launcher::new(&values).unwrap();
        assert_eq!(m.params, Params::default());
        assert_eq!(m.x0[5], 0.1);
    }
}
