//! `[sensing]`: what each boat reads, how often, and how noisily.

use serde::{Deserialize, Serialize};

use crate::error::{InputResult, check_positive, check_range};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BoundaryVelocity {
    /// The boundary's own velocity ż is measured (paper's assumption).
    Measured,
    /// ż is not measurable; use the perpendicular of the robot's velocity (Sec. 2.3).
    Perpendicular,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensingConfig {
    /// Rate of the inside/outside reading and the position fix, Hz;
    /// omitted = every physics step.
    #[serde(default)]
    pub rate: Option<f64>,
    /// White GPS noise, standard deviation per axis, m.
    #[serde(default)]
    pub gps_noise: f64,
    /// Drifting GPS bias: stationary standard deviation per axis, m.
    #[serde(default)]
    pub gps_bias: f64,
    /// Correlation time of the bias (first-order Gauss-Markov), s.
    #[serde(default = "default_bias_tau")]
    pub gps_bias_tau: f64,
    /// Heading noise, standard deviation, rad.
    #[serde(default)]
    pub heading_noise: f64,
    /// Inside/outside sensor placed this far ahead of the hull centre, m.
    #[serde(default)]
    pub bow_offset: f64,
    #[serde(default)]
    pub boundary_velocity: Option<BoundaryVelocity>,
    /// A current meter on every boat (an ADCP, or a log against the fix), with
    /// white noise of this standard deviation per axis, m/s; omitted = no meter.
    #[serde(default)]
    pub current_noise: Option<f64>,
}

fn default_bias_tau() -> f64 {
    300.0
}

impl Default for SensingConfig {
    fn default() -> Self {
        Self {
            rate: None,
            gps_noise: 0.0,
            gps_bias: 0.0,
            gps_bias_tau: default_bias_tau(),
            heading_noise: 0.0,
            bow_offset: 0.0,
            boundary_velocity: None,
            current_noise: None,
        }
    }
}

impl SensingConfig {
    /// Range checks; field names are relative to `[sensing]`. The rate may not
    /// exceed one reading per physics step `dt`.
    pub(super) fn validate(&self, dt: f64) -> InputResult<()> {
        if let Some(rate) = self.rate {
            check_range("rate", rate, 1e-3, 1.0 / dt)?;
        }
        check_range("gps_noise", self.gps_noise, 0.0, 1e3)?;
        check_range("gps_bias", self.gps_bias, 0.0, 1e3)?;
        check_positive("gps_bias_tau", self.gps_bias_tau)?;
        check_range("heading_noise", self.heading_noise, 0.0, 3.2)?;
        check_range("bow_offset", self.bow_offset, 0.0, 100.0)?;
        if let Some(noise) = self.current_noise {
            check_range("current_noise", noise, 0.0, 10.0)?;
        }
        Ok(())
    }
}
