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

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SamplingConfig {
    #[serde(default)]
    pub mode: SamplingMode,
}
