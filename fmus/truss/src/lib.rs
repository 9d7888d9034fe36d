//! FMU `Truss`: the DRAPER I truss of the `truss` crate behind the FMI 2.0 interface.
//! Parameters: the 12 member areas, E, weight density, g and the damping coefficients.
//! Inputs: the six actuator forces (members 7 to 12) and the two disturbance forces at
//! node 1. Outputs: every nodal displacement and velocity (the states), the line of sight
//! (x, y of node 1), the six elongation rates of the actuator members (colocated rate
//! sensors) and the structural weight.

use fmusyn_export::{Model, ModelInfo, ModelTable, TableBuilder, Variable, export_fmu};
use std::sync::OnceLock;
use truss::{Material, NDOF, NE, NU, NW, NX, Truss};

/// The truss with its parameters read from the FMU variables.
#[derive(Clone, Debug)]
pub struct TrussModel {
    truss: Truss,
}

/// Value references, in table order: the areas, the five material parameters, the
/// actuator and disturbance inputs, the states, then the derived outputs.
const MATERIAL_VR: usize = NE;
const STATE_VR: usize = NE + 5 + NU + NW;
const LOS_VR: usize = STATE_VR + NX;
const RATE_VR: usize = LOS_VR + 2;
const WEIGHT_VR: usize = RATE_VR + NU;

const AXES: [&str; 3] = ["x", "y", "z"];

impl Model for TrussModel {
    fn table() -> &'static ModelTable {
        static TABLE: OnceLock<ModelTable> = OnceLock::new();
        TABLE.get_or_init(|| {
            let mut t = TableBuilder::new(ModelInfo {
                name: "Truss",
                description: "DRAPER I tetrahedral truss: 12 pinned bar elements, 12 degrees of freedom, \
                              consistent mass, damping C = a M + b Ks, force actuators in the six bipod legs \
                              (seed 001, section 5)",
                author: "fmusyn",
                version: env!("CARGO_PKG_VERSION"),
                default_stop_time: 2.0,
                default_step: 0.005,
                internal_step: 5e-4,
            });
            for i in 1..=NE {
                t.add(
                    Variable::parameter(&format!("A{i}"), 120.0)
                        .unit("in2")
                        .min(0.1)
                        .describe(&format!("Cross-section area of member {i}")),
                );
            }
            let m = Material::default();
            t.add(
                Variable::parameter("E", m.e)
                    .unit("psi")
                    .min(1e-9)
                    .describe("Young's modulus"),
            );
            t.add(
                Variable::parameter("weight_density", m.weight_density)
                    .unit("lbf/in3")
                    .min(1e-12)
                    .describe("Weight per unit volume (mass density = weight density / g)"),
            );
            t.add(
                Variable::parameter("g", m.g)
                    .unit("in/s2")
                    .min(1e-9)
                    .describe("Gravity"),
            );
            t.add(
                Variable::parameter("damping_mass", m.damping_mass)
                    .unit("1/s")
                    .min(0.0)
                    .describe("a of the damping C = a M + b Ks"),
            );
            t.add(
                Variable::parameter("damping_stiffness", m.damping_stiffness)
                    .unit("s")
                    .min(0.0)
                    .describe("b of the damping C = a M + b Ks"),
            );
            for j in 7..7 + NU {
                t.add(
                    Variable::input(&format!("u{j}"), 0.0)
                        .unit("lbf")
                        .describe(&format!(
                            "Actuator force in member {j}, positive pushing its nodes apart"
                        )),
                );
            }
            for (i, axis) in ["x", "y"].iter().enumerate() {
                t.add(
                    Variable::input(&format!("w{}", i + 1), 0.0)
                        .unit("lbf")
                        .describe(&format!("Disturbance force at node 1 along {axis}")),
                );
            }
            for (prefix, unit, what) in [("", "in", "Displacement"), ("v", "in/s", "Velocity")] {
                for k in 0..NDOF {
                    let (node, axis) = (k / 3 + 1, AXES[k % 3]);
                    t.state(
                        Variable::output(&format!("{prefix}{axis}{node}"))
                            .unit(unit)
                            .describe(&format!("{what} of node {node} along {axis}")),
                    );
                }
            }
            for axis in ["x", "y"] {
                t.add(
                    Variable::output(&format!("los_{axis}"))
                        .unit("in")
                        .describe(&format!(
                            "Line-of-sight error: displacement of node 1 along {axis}"
                        )),
                );
            }
            for j in 7..7 + NU {
                t.add(
                    Variable::output(&format!("rate{j}"))
                        .unit("in/s")
                        .describe(&format!("Elongation rate of member {j} (colocated rate sensor)")),
                );
            }
            t.add(
                Variable::output("weight")
                    .unit("lbf")
                    .describe("Structural weight, weight density times sum of A_i L_i"),
            );
            t.directional();
            t.build()
        })
    }

    fn new(values: &[f64]) -> Result<Self, String> {
        let areas: [f64; NE] = values[..NE].try_into().expect("table layout");
        let p = &values[MATERIAL_VR..MATERIAL_VR + 5];
        let material = Material {
            e: p[0],
            weight_density: p[1],
            g: p[2],
            damping_mass: p[3],
            damping_stiffness: p[4],
        };
        Ok(TrussModel {
            truss: Truss::new(areas, material)?,
        })
    }

    fn initial_state(&self, x: &mut [f64]) {
        x.fill(0.0);
    }

    fn derivatives(&self, _t: f64, x: &[f64], u: &[f64], dx: &mut [f64]) {
        let x: &[f64; NX] = x.try_into().expect("NX states");
        let (f, w) = u.split_at(NU);
        let dx: &mut [f64; NX] = dx.try_into().expect("NX derivatives");
        self.truss.derivatives(
            x,
            f.try_into().expect("NU actuators"),
            w.try_into().expect("NW disturbances"),
            dx,
        );
    }

    fn outputs(&self, _t: f64, x: &[f64], _u: &[f64], values: &mut [f64]) {
        let x: &[f64; NX] = x.try_into().expect("NX states");
        values[LOS_VR] = x[0];
        values[LOS_VR + 1] = x[1];
        values[RATE_VR..RATE_VR + NU].copy_from_slice(&self.truss.elongation_rates(x));
        values[WEIGHT_VR] = self.truss.weight();
    }

    /// The dynamics and the outputs are linear in the state and the inputs (the weight
    /// is a constant): their derivative along a direction is their value at it.
    fn directional(
        &self,
        t: f64,
        _x: &[f64],
        _u: &[f64],
        dx: &[f64],
        du: &[f64],
        ddx: &mut [f64],
        values: &mut [f64],
    ) {
        self.derivatives(t, dx, du, ddx);
        self.outputs(t, dx, du, values);
        values[WEIGHT_VR] = 0.0;
    }
}

export_fmu!(TrussModel);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_layout_matches_the_value_references() {
        let t = TrussModel::table();
        assert_eq!(t.vr("A1"), Some(0));
        assert_eq!(t.vr("E"), Some(MATERIAL_VR));
        assert_eq!(t.vr("x1"), Some(STATE_VR));
        assert_eq!(t.vr("vz4"), Some(STATE_VR + NX - 1));
        assert_eq!(t.vr("los_x"), Some(LOS_VR));
        assert_eq!(t.vr("rate7"), Some(RATE_VR));
        assert_eq!(t.vr("weight"), Some(WEIGHT_VR));
        assert_eq!((t.inputs.len(), t.states.len()), (NU + NW, NX));
        let m = TrussModel::new(&t.start_values()).unwrap();
        assert!((m.truss.weight() - 11084.0).abs() < 1.0);
    }
}
