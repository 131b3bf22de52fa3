//! `[sampling]`: where a boat's samples of the edge come from.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SamplingMode {
    /// The paper's: every `sample_period`, the boat's position fix (default).
    #[default]
    Clock,
    /// Where the dye sensor toggled: the sensor's position, interpolated between
    /// the two readings, at the middle of their times. At most one per
    /// `sample_period` (the newest), which bounds the ring's traffic.
    Crossings,
}

/// Where the samples' curve parameter s comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LabelSource {
    /// The ring's parameterization by arc length (Sec. 3, eq. 5; default).
    #[default]
    Ring,
    /// The ring's, measured along the paths as the water has carried them since
    /// they were laid, by the current the fleet fits to its meters' readings
    /// (needs `[sensing] current_noise`).
    Carried,
    /// The true arc-length position on the boundary: a diagnostic that switches
    /// label errors off (the error breakdown in README).
    Truth,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SamplingConfig {
    #[serde(default)]
    pub mode: SamplingMode,
    #[serde(default)]
    pub labels: LabelSource,
}
