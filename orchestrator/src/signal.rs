//! Test signals on references and inputs: step, ramp, sinusoid, pulse, or a CSV column.

use crate::trajectory::Trajectory;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A signal as written in a problem file (`kind = "step"`, ...). Times in s.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum SignalSpec {
    /// `amplitude` from `at` on (0 before).
    Step {
        amplitude: f64,
        #[serde(default)]
        at: f64,
    },
    /// `slope * (t - at)` from `at` on.
    Ramp {
        slope: f64,
        #[serde(default)]
        at: f64,
    },
    /// `amplitude * sin(frequency * (t - at) + phase)` from `at` on; frequency in rad/s.
    Sine {
        amplitude: f64,
        frequency: f64,
        #[serde(default)]
        phase: f64,
        #[serde(default)]
        at: f64,
    },
    /// `amplitude` on `[at, at + width)`.
    Pulse { amplitude: f64, at: f64, width: f64 },
    /// Column `column` of a CSV file (first column `time`), linearly interpolated.
    Csv { file: PathBuf, column: String },
}

/// A signal ready to evaluate.
#[derive(Clone, Debug, PartialEq)]
pub enum Signal {
    Step {
        amplitude: f64,
        at: f64,
    },
    Ramp {
        slope: f64,
        at: f64,
    },
    Sine {
        amplitude: f64,
        frequency: f64,
        phase: f64,
        at: f64,
    },
    Pulse {
        amplitude: f64,
        at: f64,
        width: f64,
    },
    Table {
        data: Arc<Trajectory>,
        column: usize,
    },
}

impl SignalSpec {
    /// Loads CSV data (paths relative to `base`).
    pub fn resolve(&self, base: &Path) -> Result<Signal, String> {
        Ok(match self.clone() {
            SignalSpec::Step { amplitude, at } => Signal::Step { amplitude, at },
            SignalSpec::Ramp { slope, at } => Signal::Ramp { slope, at },
            SignalSpec::Sine {
                amplitude,
                frequency,
                phase,
                at,
            } => Signal::Sine {
                amplitude,
                frequency,
                phase,
                at,
            },
            SignalSpec::Pulse { amplitude, at, width } => Signal::Pulse { amplitude, at, width },
            SignalSpec::Csv { file, column } => {
                let data = Trajectory::read_csv(&base.join(file))?;
                let column = data
                    .index(&column)
                    .ok_or_else(|| format!("no column '{column}' in the CSV file"))?;
                Signal::Table {
                    data: Arc::new(data),
                    column,
                }
            }
        })
    }
}

impl Signal {
    /// A step of `amplitude` at t = 0.
    pub fn step(amplitude: f64) -> Self {
        Signal::Step { amplitude, at: 0.0 }
    }

    /// The value at time `t`.
    pub fn value(&self, t: f64) -> f64 {
        match self {
            Signal::Step { amplitude, at } => {
                if t >= *at {
                    *amplitude
                } else {
                    0.0
                }
            }
            Signal::Ramp { slope, at } => slope * (t - at).max(0.0),
            Signal::Sine {
                amplitude,
                frequency,
                phase,
                at,
            } => {
                if t >= *at {
                    amplitude * (frequency * (t - at) + phase).sin()
                } else {
                    0.0
                }
            }
            Signal::Pulse { amplitude, at, width } => {
                if t >= *at && t < at + width {
                    *amplitude
                } else {
                    0.0
                }
            }
            Signal::Table { data, column } => data.interpolate(*column, t),
        }
    }

    /// The value at time `t` for a discrete variable: a table's last sample at or
    /// before `t` (its first one before it starts); other signals as [`Signal::value`].
    pub fn held(&self, t: f64) -> f64 {
        match self {
            Signal::Table { data, column } => {
                let i = data.time.partition_point(|&s| s <= t).saturating_sub(1);
                data.row(i).get(*column).copied().unwrap_or(f64::NAN)
            }
            other => other.value(t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes() {
        assert_eq!(Signal::step(2.0).value(-1.0), 0.0);
        assert_eq!(Signal::step(2.0).value(0.0), 2.0);
        assert_eq!(Signal::Ramp { slope: 3.0, at: 1.0 }.value(2.0), 3.0);
        assert_eq!(Signal::Ramp { slope: 3.0, at: 1.0 }.value(0.5), 0.0);
        let s = Signal::Sine {
            amplitude: 2.0,
            frequency: 1.0,
            phase: 0.0,
            at: 0.0,
        };
        assert!((s.value(std::f64::consts::FRAC_PI_2) - 2.0).abs() < 1e-15);
        let p = Signal::Pulse {
            amplitude: 1.0,
            at: 1.0,
            width: 0.5,
        };
        assert_eq!(
            (p.value(0.9), p.value(1.0), p.value(1.49), p.value(1.5)),
            (0.0, 1.0, 1.0, 0.0)
        );
    }

    #[test]
    fn specs_parse_from_toml() {
        #[derive(Deserialize)]
        struct W {
            s: SignalSpec,
        }
        let w: W = toml::from_str("s = { kind = \"sine\", amplitude = 1.0, frequency = 2.0 }").unwrap();
        assert_eq!(
            w.s,
            SignalSpec::Sine {
                amplitude: 1.0,
                frequency: 2.0,
                phase: 0.0,
                at: 0.0
            }
        );
        assert!(toml::from_str::<W>("s = { kind = \"step\", amplitud = 1.0 }").is_err());
    }
}
