//! Scenario files: `scenarios/*.toml`, read with serde and validated.
//!
//! Parsing rejects unknown keys and wrong types (serde + `deny_unknown_fields`);
//! [`Scenario::validate`] then rejects out-of-range values. Both report the file and
//! the dotted key. Optional sections and keys have documented defaults that
//! `boundary-fleet check` prints, so nothing is defaulted out of sight.
//!
//! One file per section. This module knows only the file's shape and ranges:
//! whether a `[boat]` makes a sound hull is for `boats::hull` to say.

mod boat;
mod boundary;
mod estimator;
mod faults;
mod fleet;
mod network;
pub mod overrides;
mod recording;
mod sampling;
mod sensing;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{InputError, InputResult, check_range};

pub use boat::BoatConfig;
pub use boundary::BoundaryConfig;
pub use estimator::{EstimatorConfig, ForecastModel, RelabelTarget, TimeBasis};
pub use faults::{CurrentFault, DropoutFault, FaultsConfig, GpsOutageFault, Side, ThrusterStuckFault};
pub use fleet::{FleetConfig, LostBoat, Mode, StartConfig, StartKind};
pub use network::{LinkOutage, NetworkConfig, WireFormat};
pub use recording::RecordingConfig;
pub use sampling::{LabelSource, SamplingConfig, SamplingMode};
pub use sensing::{BoundaryVelocity, SensingConfig};

/// Upper bound on fleet size; beyond this the ring protocol is not meaningful here.
pub const MAX_ROBOTS: i64 = 1000;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    /// Simulated time, seconds.
    pub duration: f64,
    /// Physics (and kinematic) step, seconds.
    pub dt: f64,
    /// Time between two position samples of one robot, seconds.
    pub sample_period: f64,
    #[serde(default)]
    pub seed: u64,
    pub boundary: BoundaryConfig,
    pub fleet: FleetConfig,
    #[serde(default)]
    pub boat: BoatConfig,
    #[serde(default)]
    pub sensing: SensingConfig,
    #[serde(default)]
    pub sampling: SamplingConfig,
    #[serde(default)]
    pub estimator: EstimatorConfig,
    #[serde(default)]
    pub faults: FaultsConfig,
    #[serde(default)]
    pub network: NetworkConfig,
    #[serde(default)]
    pub recording: RecordingConfig,
    /// Directory of the scenario file; relative paths inside it resolve against this.
    #[serde(skip)]
    pub base_dir: PathBuf,
    /// The file this scenario came from, for error messages.
    #[serde(skip)]
    pub source: PathBuf,
}

fn one() -> f64 {
    1.0
}
fn default_period() -> f64 {
    60.0
}

impl Scenario {
    /// Read, parse and validate a scenario file.
    pub fn load(path: &Path) -> InputResult<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| InputError::io(path, &e))?;
        Self::from_toml(&text, path)
    }

    /// Parse and validate scenario text; `path` names it in errors and anchors relative paths.
    pub fn from_toml(text: &str, path: &Path) -> InputResult<Self> {
        let scenario: Scenario = toml::from_str(text).map_err(|e| toml_error(path, text, &e))?;
        scenario.placed_and_checked(path)
    }

    /// A parsed scenario anchored at `path` (its relative paths, its errors), validated.
    pub(super) fn placed_and_checked(mut self, path: &Path) -> InputResult<Self> {
        self.base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        self.source = path.to_path_buf();
        self.validate().map_err(|e| e.with_file(path))?;
        Ok(self)
    }

    pub fn robots(&self) -> usize {
        self.fleet.robots as usize
    }

    /// How ż is obtained, after the mode-dependent default.
    pub fn boundary_velocity(&self) -> BoundaryVelocity {
        self.sensing.boundary_velocity.unwrap_or(match self.fleet.mode {
            Mode::Kinematic => BoundaryVelocity::Measured,
            Mode::Physics => BoundaryVelocity::Perpendicular,
        })
    }

    /// Resolve a path written in the scenario relative to the scenario's directory.
    pub fn resolve(&self, p: &Path) -> PathBuf {
        if p.is_absolute() { p.to_path_buf() } else { self.base_dir.join(p) }
    }

    /// Range checks on every numeric field. The hull a `[boat]` section resolves
    /// to is checked where it is built, by `boats::hull::BoatParams::from_config`.
    pub fn validate(&self) -> InputResult<()> {
        check_name(&self.name)?;
        check_range("duration", self.duration, 1e-3, 1e7)?;
        check_range("dt", self.dt, 1e-4, 1.0)?;
        check_range("sample_period", self.sample_period, self.dt, 600.0)
            .map_err(|e| InputError { message: format!("{} (and at least dt)", e.message), ..e })?;
        self.boundary.validate().map_err(|e| e.within("boundary"))?;
        self.fleet.validate().map_err(|e| e.within("fleet"))?;
        self.sensing.validate(self.dt).map_err(|e| e.within("sensing"))?;
        if self.sampling.mode == SamplingMode::Crossings && self.fleet.mode == Mode::Kinematic {
            return Err(InputError::arg(
                "sampling.mode",
                "\"crossings\" needs fleet.mode = \"physics\": kinematic robots ride the edge and never \
                 cross it (allowed with kinematic robots: \"clock\")",
            ));
        }
        self.estimator.validate().map_err(|e| e.within("estimator"))?;
        if self.estimator.forecast_model == ForecastModel::Advect && self.sensing.current_noise.is_none() {
            return Err(InputError::arg(
                "estimator.forecast_model",
                "\"advect\" carries the estimate by the current the boats measure, so it needs a \
                 current meter: set [sensing] current_noise (m/s); without one the allowed models are \
                 \"polynomial\", \"dynamics\", \"motion\" and \"kalman\"",
            ));
        }
        if self.sampling.labels == LabelSource::Carried && self.sensing.current_noise.is_none() {
            return Err(InputError::arg(
                "sampling.labels",
                "\"carried\" carries the paths by the current the fleet fits to its meters' readings, so \
                 it needs a current meter: set [sensing] current_noise (m/s); without one the allowed \
                 sources are \"ring\" and \"truth\"",
            ));
        }
        self.faults.validate(self.fleet.robots).map_err(|e| e.within("faults"))?;
        self.network
            .validate(self.fleet.robots, self.faults.message_loss)
            .map_err(|e| e.within("network"))?;
        self.recording.validate(self.dt, self.duration)
    }
}

/// A run's name, which names its files: letters, digits, '-', '_' or '.'.
pub(crate) fn check_name(name: &str) -> InputResult<()> {
    if name.trim().is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c)) {
        return Err(InputError::new(
            None,
            Some("name"),
            format!("must be non-empty and use only letters, digits, '-', '_' or '.' (got {name:?})"),
        ));
    }
    Ok(())
}

fn check_finite2(field: &str, v: &[f64; 2]) -> InputResult<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(InputError::arg(field, format!("must be two finite numbers [x, y] (got {v:?})")))
    }
}

pub(crate) fn toml_error(path: &Path, text: &str, err: &toml::de::Error) -> InputError {
    toml_error_in(path, text, err, "scenario")
}

/// Turn a toml/serde error into one line naming the dotted key where it happened;
/// `what` names the kind of file when no key can be found.
pub(crate) fn toml_error_in(path: &Path, text: &str, err: &toml::de::Error, what: &str) -> InputError {
    located_toml_error(path, text, err, what, true)
}

/// As [`toml_error_in`], for text the user did not write (the file with `--set`
/// values written in): the key, but not a line number of that text.
pub(crate) fn toml_error_unlined(path: &Path, text: &str, err: &toml::de::Error) -> InputError {
    located_toml_error(path, text, err, "scenario", false)
}

fn located_toml_error(path: &Path, text: &str, err: &toml::de::Error, what: &str, lines: bool) -> InputError {
    let message = err.message().to_string();
    let Some(span) = err.span() else {
        return InputError::new(Some(path), None, format!("not a valid {what}: {message}"));
    };
    let line_no = text[..span.start.min(text.len())].matches('\n').count() + 1;
    let field = key_at(text, span.start);
    let location = match (field, lines) {
        (Some(f), true) => format!("{f} (line {line_no})"),
        (Some(f), false) => f,
        (None, true) => format!("line {line_no}"),
        (None, false) => return InputError::new(Some(path), None, format!("not a valid {what}: {message}")),
    };
    InputError::new(Some(path), Some(&location), message)
}

/// The dotted key of the `key = value` line containing byte `offset`, using the
/// nearest `[section]` header above it.
fn key_at(text: &str, offset: usize) -> Option<String> {
    let offset = offset.min(text.len());
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[offset..].find('\n').map_or(text.len(), |i| offset + i);
    let line = text[line_start..line_end].trim();
    let section = text[..line_start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    if line.starts_with('[') {
        return Some(line.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    }
    let key = line.split('=').next()?.trim().trim_matches('"');
    if key.is_empty() {
        return section;
    }
    Some(match section {
        Some(s) => format!("{s}.{key}"),
        None => key.to_string(),
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The least a scenario file must say; other sections' tests start from it too.
    pub(crate) const MINIMAL: &str = r#"
name = "t"
duration = 10.0
dt = 0.1
sample_period = 1.0
[boundary]
kind = "analytic-paper"
[fleet]
robots = 3
mode = "kinematic"
speed = 5.0
gain = 0.1
"#;

    #[test]
    fn minimal_parses_with_defaults() {
        let s = Scenario::from_toml(MINIMAL, Path::new("m.toml")).unwrap();
        assert_eq!(s.robots(), 3);
        assert_eq!(s.estimator.fourier, 10);
        assert_eq!(s.boundary_velocity(), BoundaryVelocity::Measured);
    }

    #[test]
    fn unknown_key_names_key_and_file() {
        let text = MINIMAL.replace("gain = 0.1", "gain = 0.1\nrobts = 4");
        let e = Scenario::from_toml(&text, Path::new("m.toml")).unwrap_err().to_string();
        assert!(e.starts_with("m.toml: fleet.robts"), "{e}");
        assert!(e.contains("unknown field `robts`"), "{e}");
    }

    #[test]
    fn wrong_type_names_key() {
        let text = MINIMAL.replace("robots = 3", "robots = \"three\"");
        let e = Scenario::from_toml(&text, Path::new("m.toml")).unwrap_err().to_string();
        assert!(e.contains("fleet.robots"), "{e}");
    }

    #[test]
    fn negative_robots_is_out_of_range() {
        let text = MINIMAL.replace("robots = 3", "robots = -2");
        let e = Scenario::from_toml(&text, Path::new("m.toml")).unwrap_err().to_string();
        assert_eq!(e, "m.toml: fleet.robots: must be an integer between 1 and 1000 (got -2)");
    }
}
