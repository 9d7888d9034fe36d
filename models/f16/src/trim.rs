//! Trim to steady wings-level flight: zero sideslip, rates, bank and flight-path angle
//! (`theta = alpha`), the engine at the power its throttle commands; Newton's method on
//! throttle, elevator and angle of attack for `VT' = alpha' = q' = 0`.

use crate::dynamics::{Controls, NX, derivatives, throttle_gearing};
use crate::tables::data;
use nalgebra::{Matrix3, Vector3};

/// A trimmed flight condition.
#[derive(Clone, Debug, PartialEq)]
pub struct Trim {
    /// The state (north, east at zero).
    pub state: [f64; NX],
    pub controls: Controls,
    /// The largest derivative magnitude other than the north velocity.
    pub residual: f64,
}

/// The state of the trim unknowns `z = (throttle, elevator deg, alpha rad)`.
fn state(vt: f64, altitude: f64, z: &Vector3<f64>) -> [f64; NX] {
    let mut x = [0.0; NX];
    x[0] = vt;
    x[1] = z[2];
    x[4] = z[2];
    x[11] = altitude;
    x[12] = throttle_gearing(z[0]);
    x
}

fn controls(z: &Vector3<f64>) -> Controls {
    Controls {
        throttle: z[0],
        elevator: z[1],
        ..Controls::default()
    }
}

fn residual(vt: f64, altitude: f64, xcg: f64, z: &Vector3<f64>) -> Vector3<f64> {
    let dx = derivatives(&state(vt, altitude, z), &controls(z), xcg, 0.0);
    Vector3::new(dx[0], dx[1], dx[7])
}

/// The angle of attack (rad) whose table lift `-CZ(alpha)` carries the weight at `qbar`.
fn lift_guess(qbar: f64) -> f64 {
    let d = data();
    let needed = d.airframe.weight / (qbar * d.airframe.wing_area);
    (-50..=450)
        .map(|k| k as f64 * 0.1)
        .min_by(|a, b| {
            (-d.cz.at(*a) - needed)
                .abs()
                .total_cmp(&(-d.cz.at(*b) - needed).abs())
        })
        .expect("a range of angles")
        .to_radians()
}

/// Trims at true airspeed `vt` (ft/s), `altitude` (ft) and centre of gravity `xcg`
/// (fraction of the chord). Fails if Newton's method does not converge or the result
/// needs a throttle outside [0, 1] or an elevator beyond +-25 deg.
pub fn trim(vt: f64, altitude: f64, xcg: f64) -> Result<Trim, String> {
    if !(vt > 0.0 && vt.is_finite() && altitude.is_finite() && xcg.is_finite()) {
        return Err(format!(
            "no trim at airspeed {vt} ft/s, altitude {altitude} ft, xcg {xcg}"
        ));
    }
    let (rho, _) = crate::dynamics::atmosphere(altitude);
    let mut z = Vector3::new(0.3, 0.0, lift_guess(0.5 * rho * vt * vt));
    let mut r = residual(vt, altitude, xcg, &z);
    for _ in 0..100 {
        if r.amax() < 1e-12 {
            break;
        }
        let mut jac = Matrix3::zeros();
        for k in 0..3 {
            let h = 1e-7;
            let (mut plus, mut minus) = (z, z);
            plus[k] += h;
            minus[k] -= h;
            jac.set_column(
                k,
                &((residual(vt, altitude, xcg, &plus) - residual(vt, altitude, xcg, &minus)) / (2.0 * h)),
            );
        }
        let step = jac
            .lu()
            .solve(&(-r))
            .ok_or_else(|| format!("no trim at {vt} ft/s, {altitude} ft: singular trim Jacobian"))?;
        // Backtrack until the residual decreases.
        let mut t = 1.0;
        loop {
            let next = z + step * t;
            let rn = residual(vt, altitude, xcg, &next);
            if rn.norm() < r.norm() || t < 1e-4 {
                z = next;
                r = rn;
                break;
            }
            t *= 0.5;
        }
    }
    let x = state(vt, altitude, &z);
    let c = controls(&z);
    let dx = derivatives(&x, &c, xcg, 0.0);
    let residual = dx
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != 9)
        .map(|(_, v)| v.abs())
        .fold(0.0, f64::max);
    if residual.is_nan() || residual >= 1e-8 {
        return Err(format!(
            "no trim at {vt} ft/s, {altitude} ft, xcg {xcg}: Newton's method stopped at residual {residual:.3e}"
        ));
    }
    if !(0.0..=1.0).contains(&c.throttle) || c.elevator.abs() > 25.0 {
        return Err(format!(
            "no trim at {vt} ft/s, {altitude} ft, xcg {xcg}: it needs throttle {:.4} and elevator {:.3} deg, beyond their limits",
            c.throttle, c.elevator
        ));
    }
    Ok(Trim {
        state: x,
        controls: c,
        residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The book's classic trims (Stevens & Lewis, section 3.6): 502 ft/s at sea level.
    #[test]
    fn the_book_trims_are_reproduced() {
        for (xcg, alpha, elevator, throttle) in
            [(0.35, 0.03691, -0.7588, 0.1385), (0.30, 0.03936, -1.931, 0.1485)]
        {
            let t = trim(502.0, 0.0, xcg).unwrap();
            assert!(t.residual <= 1e-8, "{t:?}");
            assert!(
                (t.state[1] - alpha).abs() < 5e-6,
                "xcg {xcg}: alpha {}",
                t.state[1]
            );
            assert!(
                (t.controls.elevator - elevator).abs() < 5e-4,
                "xcg {xcg}: elevator {}",
                t.controls.elevator
            );
            assert!(
                (t.controls.throttle - throttle).abs() < 5e-5,
                "xcg {xcg}: throttle {}",
                t.controls.throttle
            );
        }
    }

    #[test]
    fn impossible_conditions_are_errors() {
        assert!(trim(0.0, 0.0, 0.35).is_err());
        assert!(trim(f64::NAN, 0.0, 0.35).is_err());
        let e = trim(2500.0, 0.0, 0.35).unwrap_err();
        assert!(e.contains("no trim"), "{e}");
    }
}
