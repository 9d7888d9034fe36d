//! A slew applied unchanged to a structure (assumption A6): the modal end state, the
//! performance degradation bound (17) and the attitude error simulated after the maneuver.

use crate::slew::Slew;
use crate::structure::Structure;

/// The modal state of eqs. (5) at the end of the maneuver.
#[derive(Clone, Debug)]
pub struct EndState {
    /// Rigid-body mode `x1` (rad) and `x2` (rad/s).
    pub x1: f64,
    pub x2: f64,
    /// Per flexible mode, `(x3, x4) = (eta, eta' / omega)`.
    pub modes: Vec<(f64, f64)>,
}

/// Propagates the state from rest at `x1 = -theta/2` through the bang-bang torque of `slew`
/// (amplitude `torque`) on `structure`, exactly (each interval of constant torque in
/// closed form).
pub fn end_state(structure: &Structure, slew: &Slew, theta: f64, torque: f64) -> EndState {
    let j = structure.inertia;
    let (mut x1, mut x2) = (-0.5 * theta, 0.0);
    let mut modes = vec![(0.0, 0.0); structure.frequencies.len()];
    let points = slew.breakpoints();
    for pair in points.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let dt = b - a;
        let u = torque * slew.sign(0.5 * (a + b));
        x1 += x2 * dt + 0.5 * u / j * dt * dt;
        x2 += u / j * dt;
        for ((x3, x4), (&w, &beta)) in modes
            .iter_mut()
            .zip(structure.frequencies.iter().zip(&structure.influence))
        {
            // x3' = w x4, x4' = -w x3 + beta u: a rotation about (beta u / w, 0).
            let centre = beta * u / w;
            let (c, s) = ((w * dt).cos(), (w * dt).sin());
            let d = *x3 - centre;
            *x3 = centre + d * c + *x4 * s;
            *x4 = -d * s + *x4 * c;
        }
    }
    EndState { x1, x2, modes }
}

/// The performance degradation `theta_e` of eq. (17), rad: the worst attitude error
/// after the maneuver that the end state allows.
pub fn degradation(structure: &Structure, slew: &Slew, theta: f64, torque: f64) -> f64 {
    let t = slew.half_time;
    let s = &slew.switches;
    let mut rigid = t * t;
    for (j, sj) in s.iter().rev().enumerate() {
        rigid += if j % 2 == 0 { -2.0 } else { 2.0 } * sj * sj;
    }
    let x1 = torque / structure.inertia * rigid - 0.5 * theta;
    let flexible: f64 = structure
        .frequencies
        .iter()
        .zip(&structure.influence)
        .map(|(&w, &b)| 2.0 * torque * b * b * slew.c(w).abs())
        .sum();
    (x1 - 0.5 * theta).abs() + flexible
}

/// The attitude error `|theta(t) - theta*|` at `tau` seconds after the end of the
/// maneuver: the rigid offset plus every mode's free vibration (eqs. (6a), (13)).
pub fn attitude_error(structure: &Structure, end: &EndState, theta: f64, tau: f64) -> f64 {
    let mut angle = end.x1 + end.x2 * tau - 0.5 * theta;
    for ((x3, x4), (&w, &b)) in end
        .modes
        .iter()
        .zip(structure.frequencies.iter().zip(&structure.influence))
    {
        let x3t = x3 * (w * tau).cos() + x4 * (w * tau).sin();
        angle += b * w * x3t;
    }
    angle.abs()
}
