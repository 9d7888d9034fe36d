//! The Stevens & Lewis nonlinear F-16 (*Aircraft Control and Simulation*, Appendix A):
//! thirteen states (airspeed, aerodynamic angles, Euler angles, body rates, position,
//! altitude, engine power), the NASA TP-1538 aerodynamic tables with damping derivatives,
//! the atmosphere, the thrust tables and the engine power lag, and trim to wings-level
//! flight. English units (ft, lbf, slug), angles in radians in the state and in degrees in
//! the tables and controls. No FMI, no I/O.

#![forbid(unsafe_code)]

mod dynamics;
mod tables;
mod trim;

pub use dynamics::{
    Controls, NX, STATE_NAMES, atmosphere, coefficients, derivatives, power_rate, throttle_gearing, thrust,
};
pub use tables::{Airframe, Data, data};
pub use trim::{Trim, trim};
