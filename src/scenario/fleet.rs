//! `[fleet]`: how many boats, how they move, and where they start.

use serde::{Deserialize, Serialize};

use super::{MAX_ROBOTS, check_finite2, one};
use crate::error::{InputError, InputResult, check_count, check_positive, check_range};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Rapier boats with thrusters, drag and inertia.
    Physics,
    /// Robots slide exactly along the true boundary (paper Sec. 6.1).
    Kinematic,
}

impl Mode {
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Physics => "physics",
            Mode::Kinematic => "kinematic",
        }
    }
}

/// What a boat farther than half the boundary's length from it does to the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum LostBoat {
    /// The run fails (the default: a regression run should not hide a lost boat).
    #[default]
    EndRun,
    /// The boat leaves the fleet like a dropout, and the others go on; the run
    /// fails only when none is left (long missions, soaks).
    DropOut,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FleetConfig {
    pub robots: i64,
    pub mode: Mode,
    /// Cruise speed Y of eq. 6, m/s.
    pub speed: f64,
    /// Spacing gain K of eq. 6, 1/s.
    pub gain: f64,
    /// `"spread"` (evenly along the initial boundary) or explicit `[[x, y], ...]`.
    #[serde(default = "default_start")]
    pub start: StartConfig,
    /// With `spread`: metres outside the boundary to start (physics only).
    #[serde(default)]
    pub start_outside: f64,
    /// With `spread`: fraction of the fleet's initial arc to use (1 = whole loop).
    #[serde(default = "one")]
    pub spread_fraction: f64,
    /// Minimum and maximum commanded speed, as fractions of `speed`.
    #[serde(default = "default_speed_limits")]
    pub speed_limits: [f64; 2],
    /// `"end-run"` (default) or `"drop-out"`.
    #[serde(default)]
    pub lost_boat: LostBoat,
}

fn default_start() -> StartConfig {
    StartConfig::Named(StartKind::Spread)
}
fn default_speed_limits() -> [f64; 2] {
    [0.2, 2.0]
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(untagged)]
pub enum StartConfig {
    Named(StartKind),
    Positions(Vec<[f64; 2]>),
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StartKind {
    Spread,
}

impl FleetConfig {
    /// Range checks; field names are relative to `[fleet]`.
    pub(super) fn validate(&self) -> InputResult<()> {
        let n = check_count("robots", self.robots, 1, MAX_ROBOTS)?;
        check_positive("speed", self.speed)?;
        check_range("gain", self.gain, 0.0, 1e3)?;
        check_range("start_outside", self.start_outside, -1e4, 1e4)?;
        check_range("spread_fraction", self.spread_fraction, 1e-3, 1.0)?;
        let [lo, hi] = self.speed_limits;
        check_range("speed_limits", lo, 0.0, 1.0)?;
        check_range("speed_limits", hi, 1.0, 100.0)?;
        if let StartConfig::Positions(p) = &self.start {
            if p.len() != n {
                return Err(InputError::arg(
                    "start",
                    format!(
                        "lists {} positions but robots = {n}; give one [x, y] per robot or \"spread\"",
                        p.len()
                    ),
                ));
            }
            for v in p {
                check_finite2("start", v)?;
            }
        }
        Ok(())
    }
}
