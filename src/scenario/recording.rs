//! `[recording]`: how often frames go to the recording, and from when.

use serde::{Deserialize, Serialize};

use crate::error::{InputResult, check_range};

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordingConfig {
    /// Estimates, metrics and poses are logged at this rate, Hz.
    #[serde(default = "default_record_rate")]
    pub rate: f64,
    /// Seconds of boat path to draw.
    #[serde(default = "default_trail")]
    pub trail: f64,
    /// Simulated time from which frames and events are recorded, s.
    #[serde(default)]
    pub start: f64,
    /// Whether the .rrd ends with Rerun's chunk manifest (its footer). Rerun holds
    /// the manifest in memory for the whole run; turn it off for runs of many hours.
    #[serde(default = "yes")]
    pub footer: bool,
}

fn yes() -> bool {
    true
}

fn default_record_rate() -> f64 {
    2.0
}
fn default_trail() -> f64 {
    120.0
}

impl Default for RecordingConfig {
    fn default() -> Self {
        Self { rate: default_record_rate(), trail: default_trail(), start: 0.0, footer: true }
    }
}

impl RecordingConfig {
    /// Range checks, against the physics step and the run's duration. Field names
    /// are dotted from the top, as the top-level keys' are.
    pub(super) fn validate(&self, dt: f64, duration: f64) -> InputResult<()> {
        check_range("recording.rate", self.rate, 1e-3, 1.0 / dt)?;
        check_range("recording.trail", self.trail, 0.0, 1e6)?;
        check_range("recording.start", self.start, 0.0, duration)?;
        Ok(())
    }
}
