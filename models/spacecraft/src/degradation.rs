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

impl EndState {
    /// Advances the state by `dt` under the constant torque `u`, exactly: the rigid mode
    /// as a double integrator, each flexible mode (`x3' = w x4`, `x4' = -w x3 + beta u`) as
    /// a rotation about `(beta u / w, 0)`.
    fn advance(&mut self, s: &Structure, u: f64, dt: f64) {
        let j = s.inertia;
        self.x1 += self.x2 * dt + 0.5 * u / j * dt * dt;
        self.x2 += u / j * dt;
        for ((x3, x4), (&w, &beta)) in self.modes.iter_mut().zip(s.frequencies.iter().zip(&s.influence)) {
            let centre = beta * u / w;
            let (c, sn) = ((w * dt).cos(), (w * dt).sin());
            let d = *x3 - centre;
            *x3 = centre + d * c + *x4 * sn;
            *x4 = -d * sn + *x4 * c;
        }
    }

    /// Hub attitude and rate of eq. (6): `x1 + sum beta w x3`, `x2 + sum beta w^2 x4`
    /// (rad from mid-maneuver's `0`, where the slew starts at `-theta/2`).
    pub fn attitude(&self, s: &Structure) -> (f64, f64) {
        let (mut theta, mut rate) = (self.x1, self.x2);
        for ((x3, x4), (&w, &b)) in self.modes.iter().zip(s.frequencies.iter().zip(&s.influence)) {
            theta += b * w * x3;
            rate += b * w * w * x4;
        }
        (theta, rate)
    }
}

/// The states of a slew at its breakpoints (the torque's sign changes), from rest at
/// `x1 = -theta/2` at `-T` through the bang-bang torque of `slew` (amplitude `torque`),
/// so that the state at any time costs one exact advance from the breakpoint before it.
#[derive(Clone, Debug)]
pub struct SlewStates {
    breakpoints: Vec<f64>,
    /// The torque over `[breakpoints[i], breakpoints[i + 1])`.
    torques: Vec<f64>,
    /// The state at each breakpoint.
    states: Vec<EndState>,
}

impl SlewStates {
    /// The states of `slew` on `structure`.
    pub fn new(structure: &Structure, slew: &Slew, theta: f64, torque: f64) -> Self {
        let breakpoints = slew.breakpoints();
        let torques: Vec<f64> = (breakpoints.windows(2))
            .map(|pair| torque * slew.sign(0.5 * (pair[0] + pair[1])))
            .collect();
        let mut x = EndState {
            x1: -0.5 * theta,
            x2: 0.0,
            modes: vec![(0.0, 0.0); structure.frequencies.len()],
        };
        let mut states = vec![x.clone()];
        for (pair, &u) in breakpoints.windows(2).zip(&torques) {
            x.advance(structure, u, pair[1] - pair[0]);
            states.push(x.clone());
        }
        SlewStates {
            breakpoints,
            torques,
            states,
        }
    }

    /// The state at `tau` seconds from mid-maneuver (free motion after `T`), exactly.
    pub fn at(&self, structure: &Structure, tau: f64) -> EndState {
        let b = &self.breakpoints;
        let (mut x, u, dt) = match (0..self.torques.len()).find(|&i| tau <= b[i + 1]) {
            Some(i) => (self.states[i].clone(), self.torques[i], (tau - b[i]).max(0.0)),
            None => (self.states[b.len() - 1].clone(), 0.0, tau - b[b.len() - 1]),
        };
        x.advance(structure, u, dt);
        x
    }
}

/// The state at `tau` seconds from mid-maneuver, from rest at `x1 = -theta/2` at `-T`,
/// through the bang-bang torque of `slew` (amplitude `torque`) on `structure` and free
/// motion after `T`, exactly.
pub fn state_at(structure: &Structure, slew: &Slew, theta: f64, torque: f64, tau: f64) -> EndState {
    SlewStates::new(structure, slew, theta, torque).at(structure, tau)
}

/// The state at the end of the maneuver (see [`state_at`]).
pub fn end_state(structure: &Structure, slew: &Slew, theta: f64, torque: f64) -> EndState {
    state_at(structure, slew, theta, torque, slew.half_time)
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
