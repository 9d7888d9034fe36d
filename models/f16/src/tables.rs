//! The data of `data/stevens_lewis_f16.json`, parsed once, and the book's table lookups:
//! linear (bilinear in two dimensions) between breakpoints, extrapolated linearly from the
//! last two breakpoints outside the range.

use serde::Deserialize;
use std::sync::OnceLock;

#[derive(Deserialize)]
struct Breakpoints {
    alpha_deg: Vec<f64>,
    elevator_deg: Vec<f64>,
    beta_deg_abs: Vec<f64>,
    beta_deg_signed: Vec<f64>,
    altitude_ft: Vec<f64>,
    mach: Vec<f64>,
}

#[derive(Deserialize)]
struct Table1 {
    values: Vec<f64>,
}

#[derive(Deserialize)]
struct Table2 {
    values: Vec<Vec<f64>>,
}

#[derive(Deserialize)]
struct TableSet {
    cx: Table2,
    cz: Table1,
    cm: Table2,
    cl: Table2,
    cn: Table2,
    dlda: Table2,
    dldr: Table2,
    dnda: Table2,
    dndr: Table2,
    damping: Table2,
    thrust_idle_lbf: Table2,
    thrust_mil_lbf: Table2,
    thrust_max_lbf: Table2,
}

/// Geometry and mass, English units.
#[derive(Clone, Debug, Deserialize)]
pub struct Airframe {
    /// Wing area S, ft^2.
    #[serde(rename = "wing_area_ft2")]
    pub wing_area: f64,
    /// Span b, ft.
    #[serde(rename = "span_ft")]
    pub span: f64,
    /// Mean aerodynamic chord, ft.
    #[serde(rename = "mean_chord_ft")]
    pub chord: f64,
    /// Reference centre of gravity of the moment data, fraction of the chord.
    pub xcg_ref: f64,
    /// Weight, lbf.
    #[serde(rename = "weight_lbf")]
    pub weight: f64,
    /// Gravity, ft/s^2.
    #[serde(rename = "g_ft_s2")]
    pub g: f64,
    #[serde(rename = "Jxx_slug_ft2")]
    pub jxx: f64,
    #[serde(rename = "Jyy_slug_ft2")]
    pub jyy: f64,
    #[serde(rename = "Jzz_slug_ft2")]
    pub jzz: f64,
    #[serde(rename = "Jxz_slug_ft2")]
    pub jxz: f64,
    /// Engine angular momentum along body x, slug ft^2/s.
    #[serde(rename = "engine_angular_momentum_slug_ft2_s")]
    pub engine_momentum: f64,
}

#[derive(Deserialize)]
struct Atmosphere {
    rho0_slug_ft3: f64,
}

#[derive(Deserialize)]
struct File {
    breakpoints: Breakpoints,
    tables: TableSet,
    atmosphere: Atmosphere,
    geometry_and_mass: Airframe,
}

/// A table on one axis.
pub struct Lookup1 {
    x: Vec<f64>,
    v: Vec<f64>,
}

/// A table on two axes, `v[i][j]` at `(x[i], y[j])`.
pub struct Lookup2 {
    x: Vec<f64>,
    y: Vec<f64>,
    v: Vec<Vec<f64>>,
}

/// The segment of `bp` that `x` falls in (the first or last one outside the range) and the
/// fraction of the way along it.
fn segment(bp: &[f64], x: f64) -> (usize, f64) {
    let n = bp.len();
    let i = bp[1..n - 1].iter().take_while(|&&b| b <= x).count();
    (i, (x - bp[i]) / (bp[i + 1] - bp[i]))
}

impl Lookup1 {
    pub fn at(&self, x: f64) -> f64 {
        let (i, f) = segment(&self.x, x);
        self.v[i] + f * (self.v[i + 1] - self.v[i])
    }
}

impl Lookup2 {
    pub fn at(&self, x: f64, y: f64) -> f64 {
        let (i, f) = segment(&self.x, x);
        let (j, g) = segment(&self.y, y);
        let v = &self.v;
        let low = v[i][j] + f * (v[i + 1][j] - v[i][j]);
        let high = v[i][j + 1] + f * (v[i + 1][j + 1] - v[i][j + 1]);
        low + g * (high - low)
    }
}

/// Every table of the model.
pub struct Data {
    /// `CX(alpha, elevator)`.
    pub cx: Lookup2,
    /// `CZ(alpha)` at zero sideslip and elevator.
    pub cz: Lookup1,
    /// `Cm(alpha, elevator)`.
    pub cm: Lookup2,
    /// `Cl(alpha, |beta|)`, odd in beta.
    pub cl: Lookup2,
    /// `Cn(alpha, |beta|)`, odd in beta.
    pub cn: Lookup2,
    /// Roll and yaw moment increments per unit `aileron/20` and `rudder/30`, on
    /// `(alpha, beta)`.
    pub dlda: Lookup2,
    pub dldr: Lookup2,
    pub dnda: Lookup2,
    pub dndr: Lookup2,
    /// The nine damping derivatives `CXq, CYr, CYp, CZq, Clr, Clp, Cmq, Cnr, Cnp` on alpha.
    pub damping: Vec<Lookup1>,
    /// Thrust at idle, military and maximum power on `(altitude, Mach)`, lbf.
    pub thrust_idle: Lookup2,
    pub thrust_mil: Lookup2,
    pub thrust_max: Lookup2,
    /// Sea-level density, slug/ft^3.
    pub rho0: f64,
    pub airframe: Airframe,
}

/// The model data, parsed from the embedded file on first use.
pub fn data() -> &'static Data {
    static DATA: OnceLock<Data> = OnceLock::new();
    DATA.get_or_init(|| {
        let f: File = serde_json::from_str(include_str!("../data/stevens_lewis_f16.json"))
            .expect("the embedded F-16 data parses");
        let b = f.breakpoints;
        let t = f.tables;
        let two = |x: &[f64], y: &[f64], table: Table2| Lookup2 {
            x: x.to_vec(),
            y: y.to_vec(),
            v: table.values,
        };
        let alpha = &b.alpha_deg;
        let damping = (0..9)
            .map(|k| Lookup1 {
                x: alpha.clone(),
                v: t.damping.values.iter().map(|row| row[k]).collect(),
            })
            .collect();
        Data {
            cx: two(alpha, &b.elevator_deg, t.cx),
            cz: Lookup1 {
                x: alpha.clone(),
                v: t.cz.values,
            },
            cm: two(alpha, &b.elevator_deg, t.cm),
            cl: two(alpha, &b.beta_deg_abs, t.cl),
            cn: two(alpha, &b.beta_deg_abs, t.cn),
            dlda: two(alpha, &b.beta_deg_signed, t.dlda),
            dldr: two(alpha, &b.beta_deg_signed, t.dldr),
            dnda: two(alpha, &b.beta_deg_signed, t.dnda),
            dndr: two(alpha, &b.beta_deg_signed, t.dndr),
            damping,
            thrust_idle: two(&b.altitude_ft, &b.mach, t.thrust_idle_lbf),
            thrust_mil: two(&b.altitude_ft, &b.mach, t.thrust_mil_lbf),
            thrust_max: two(&b.altitude_ft, &b.mach, t.thrust_max_lbf),
            rho0: f.atmosphere.rho0_slug_ft3,
            airframe: f.geometry_and_mass,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lookups_hit_the_breakpoints_and_extrapolate_linearly() {
        let d = data();
        assert_eq!(d.cz.at(5.0), -0.416);
        assert_eq!(d.cz.at(20.0), -1.366);
        // Halfway between 0 and 5 deg; beyond 45 deg along the last segment.
        assert!((d.cz.at(2.5) - 0.5 * (-0.1 - 0.416)).abs() < 1e-15);
        assert!((d.cz.at(50.0) - (-2.229 + (-2.229 + 2.248))).abs() < 1e-12);
        assert!((d.cz.at(-15.0) - (0.77 + (0.77 - 0.241))).abs() < 1e-12);
        assert_eq!(d.cm.at(0.0, 0.0), -0.009);
        assert_eq!(d.thrust_idle.at(10000.0, 0.6), -710.0);
        assert_eq!(d.dnda.at(35.0, -20.0), 0.015);
        // Bilinear: the centre of a cell is the mean of its corners.
        let c = d.cx.at(2.5, 6.0);
        let corners = (-0.021 - 0.004 - 0.039 - 0.025) / 4.0;
        assert!((c - corners).abs() < 1e-15, "{c} {corners}");
        assert_eq!(d.damping.len(), 9);
        assert_eq!(d.damping[6].at(0.0), -5.23);
    }
}
