//! The equations of motion of the book's `F16` routine: six degrees of freedom over a flat
//! earth, the aerodynamic build-up with damping derivatives, the standard atmosphere below
//! 35,000 ft and the isothermal layer above it, and the engine power lag.
//!
//! A vertical wind `w_g` (along body z) makes the air-relative velocity
//! `(u, v, w - w_g)`: the aerodynamic angles, dynamic pressure and Mach number come from
//! it, the kinematics from the inertial velocity the states describe.

use crate::tables::{Data, data};

/// Number of states.
pub const NX: usize = 13;

/// State names in state order, with units: true airspeed (ft/s), angle of attack and
/// sideslip (rad), Euler angles (rad), body rates (rad/s), north and east position and
/// altitude (ft), engine power (percent).
pub const STATE_NAMES: [&str; NX] = [
    "vt", "alpha", "beta", "phi", "theta", "psi", "p", "q", "r", "north", "east", "altitude", "power",
];

/// Surface deflections (deg) and throttle (0 to 1) as the aerodynamic model sees them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Controls {
    pub throttle: f64,
    pub elevator: f64,
    pub aileron: f64,
    pub rudder: f64,
}

/// Density (slug/ft^3) and speed of sound (ft/s) at `altitude` (ft).
pub fn atmosphere(altitude: f64) -> (f64, f64) {
    let factor = 1.0 - 0.703e-5 * altitude;
    let temperature = if altitude >= 35000.0 {
        390.0
    } else {
        519.0 * factor
    };
    let rho = data().rho0 * factor.powf(4.14);
    (rho, (1.4 * 1716.3 * temperature).sqrt())
}

/// Commanded power (percent) of a throttle setting.
pub fn throttle_gearing(throttle: f64) -> f64 {
    if throttle <= 0.77 {
        64.94 * throttle
    } else {
        217.38 * throttle - 117.38
    }
}

/// The reciprocal time constant of the power lag for a power difference `dp` (percent).
fn rtau(dp: f64) -> f64 {
    if dp <= 25.0 {
        1.0
    } else if dp >= 50.0 {
        0.1
    } else {
        1.9 - 0.036 * dp
    }
}

/// Rate of change of engine power (percent/s) from `power` towards `commanded`, with the
/// book's afterburner crossover at 50 percent.
pub fn power_rate(power: f64, commanded: f64) -> f64 {
    let (target, rate) = match (commanded >= 50.0, power >= 50.0) {
        (true, true) => (commanded, 5.0),
        (true, false) => (60.0, rtau(60.0 - power)),
        (false, true) => (40.0, 5.0),
        (false, false) => (commanded, rtau(commanded - power)),
    };
    rate * (target - power)
}

/// Thrust (lbf) at `power` (percent), `altitude` (ft) and `mach`.
pub fn thrust(power: f64, altitude: f64, mach: f64) -> f64 {
    let d = data();
    let mil = d.thrust_mil.at(altitude, mach);
    if power < 50.0 {
        let idle = d.thrust_idle.at(altitude, mach);
        idle + (mil - idle) * power * 0.02
    } else {
        let max = d.thrust_max.at(altitude, mach);
        mil + (max - mil) * (power - 50.0) * 0.02
    }
}

/// The aerodynamic force and moment coefficients `[CX, CY, CZ, Cl, Cm, Cn]` at air-relative
/// speed `vt` (ft/s), angles `alpha`, `beta` (deg), body rates (rad/s) and `controls`,
/// about the centre of gravity `xcg` (fraction of the chord).
pub fn coefficients(
    d: &Data,
    vt: f64,
    alpha: f64,
    beta: f64,
    rates: [f64; 3],
    c: &Controls,
    xcg: f64,
) -> [f64; 6] {
    let a = &d.airframe;
    let [p, q, r] = rates;
    let (ail, rdr) = (c.aileron / 20.0, c.rudder / 30.0);
    let sign = beta.signum();
    let damp: Vec<f64> = d.damping.iter().map(|t| t.at(alpha)).collect();
    let (b2v, cq) = (a.span / (2.0 * vt), a.chord * q / (2.0 * vt));
    let cx = d.cx.at(alpha, c.elevator) + cq * damp[0];
    let cy = -0.02 * beta + 0.021 * ail + 0.086 * rdr + b2v * (damp[1] * r + damp[2] * p);
    let cz = d.cz.at(alpha) * (1.0 - (beta / 57.3).powi(2)) - 0.19 * (c.elevator / 25.0) + cq * damp[3];
    let cl = sign * d.cl.at(alpha, beta.abs())
        + d.dlda.at(alpha, beta) * ail
        + d.dldr.at(alpha, beta) * rdr
        + b2v * (damp[4] * r + damp[5] * p);
    let cm = d.cm.at(alpha, c.elevator) + cq * damp[6] + cz * (a.xcg_ref - xcg);
    let cn = sign * d.cn.at(alpha, beta.abs())
        + d.dnda.at(alpha, beta) * ail
        + d.dndr.at(alpha, beta) * rdr
        + b2v * (damp[7] * r + damp[8] * p)
        - cy * (a.xcg_ref - xcg) * a.chord / a.span;
    [cx, cy, cz, cl, cm, cn]
}

/// The state derivatives at state `x` with `controls`, centre of gravity `xcg` and vertical
/// wind `w_gust` (ft/s along body z).
pub fn derivatives(x: &[f64; NX], controls: &Controls, xcg: f64, w_gust: f64) -> [f64; NX] {
    let d = data();
    let a = &d.airframe;
    let [vt, alpha, beta, phi, theta, psi, p, q, r, _, _, altitude, power] = *x;
    let (u, v, w) = (
        vt * alpha.cos() * beta.cos(),
        vt * beta.sin(),
        vt * alpha.sin() * beta.cos(),
    );
    // Air-relative velocity and what the aerodynamics sees.
    let wa = w - w_gust;
    let vta = (u * u + v * v + wa * wa).sqrt();
    let (alpha_a, beta_a) = (wa.atan2(u), (v / vta).asin());
    let (rho, sound) = atmosphere(altitude);
    let (mach, qbar) = (vta / sound, 0.5 * rho * vta * vta);
    let c = coefficients(
        d,
        vta,
        alpha_a.to_degrees(),
        beta_a.to_degrees(),
        [p, q, r],
        controls,
        xcg,
    );
    let thrust = thrust(power, altitude, mach);
    let mass = a.weight / a.g;
    let qs = qbar * a.wing_area;
    let (sth, cth, sph, cph, sps, cps) = (
        theta.sin(),
        theta.cos(),
        phi.sin(),
        phi.cos(),
        psi.sin(),
        psi.cos(),
    );
    let g = a.g;
    let udot = r * v - q * w - g * sth + (qs * c[0] + thrust) / mass;
    let vdot = p * w - r * u + g * cth * sph + qs * c[1] / mass;
    let wdot = q * u - p * v + g * cth * cph + qs * c[2] / mass;
    let uw = u * u + w * w;
    let vtdot = (u * udot + v * vdot + w * wdot) / vt;
    let mut dx = [0.0; NX];
    dx[0] = vtdot;
    dx[1] = (u * wdot - w * udot) / uw;
    dx[2] = (vt * vdot - v * vtdot) * beta.cos() / uw;
    dx[3] = p + (sth / cth) * (q * sph + r * cph);
    dx[4] = q * cph - r * sph;
    dx[5] = (q * sph + r * cph) / cth;
    // Moments: inertia combinations of the book's code.
    let (jxx, jyy, jzz, jxz, hx) = (a.jxx, a.jyy, a.jzz, a.jxz, a.engine_momentum);
    let gam = jxx * jzz - jxz * jxz;
    let xpq = jxz * (jxx - jyy + jzz);
    let xqr = jzz * (jzz - jyy) + jxz * jxz;
    let zpq = (jxx - jyy) * jxx + jxz * jxz;
    let (roll, pitch, yaw) = (qs * a.span * c[3], qs * a.chord * c[4], qs * a.span * c[5]);
    dx[6] = (xpq * p * q - xqr * q * r + jzz * roll + jxz * (yaw + q * hx)) / gam;
    dx[7] = ((jzz - jxx) * p * r - jxz * (p * p - r * r) + pitch - r * hx) / jyy;
    dx[8] = (zpq * p * q - xpq * q * r + jxz * roll + jxx * (yaw + q * hx)) / gam;
    dx[9] = u * cth * cps + v * (sph * cps * sth - cph * sps) + w * (cph * sth * cps + sph * sps);
    dx[10] = u * cth * sps + v * (sph * sps * sth + cph * cps) + w * (cph * sth * sps - sph * cps);
    dx[11] = u * sth - v * sph * cth - w * cph * cth;
    dx[12] = power_rate(power, throttle_gearing(controls.throttle));
    dx
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atmosphere_and_engine_follow_the_book() {
        let (rho, a) = atmosphere(0.0);
        assert_eq!(rho, 0.002377);
        assert!((a - (1.4f64 * 1716.3 * 519.0).sqrt()).abs() < 1e-12);
        assert!((atmosphere(40000.0).1 - (1.4f64 * 1716.3 * 390.0).sqrt()).abs() < 1e-12);
        assert!((throttle_gearing(0.77) - 50.0).abs() < 0.01);
        assert!((throttle_gearing(1.0) - 100.0).abs() < 1e-9);
        // Below 50 percent the lag has a unit rate for small differences.
        assert!((power_rate(10.0, 20.0) - 10.0).abs() < 1e-12);
        // Crossing into afterburner aims at 60 percent first.
        assert!((power_rate(40.0, 90.0) - rtau(20.0) * 20.0).abs() < 1e-12);
        assert_eq!(thrust(50.0, 0.0, 0.0), 12680.0);
        assert_eq!(thrust(100.0, 0.0, 0.0), 20000.0);
    }
}
