//! Maneuver files: `maneuvers/*.toml`, read with serde and validated like scenarios.
//!
//! ```toml
//! name = "otter-turning"
//! duration = 120.0          # s, 30 to 3600 (the steady figures are the last 30 s)
//! dt = 0.01                 # optional; must divide the CSV's 0.1 s
//! [boat]                    # as in scenarios: a preset, then any override
//! preset = "otter"
//! [maneuver]
//! kind = "turning"          # "speed-step" | "turning" | "zigzag"
//! thrust = [119.68, 59.84]  # port, starboard commanded thrust, N
//! ```
//!
//! A zig-zag has `approach = [p, s]` for `approach_time` s, then `turn = [high, low]`
//! toward starboard first, the sides swapped whenever the heading has changed by
//! ±`angle` degrees from the approach heading.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::boats::hull::BoatParams;
use crate::error::{InputError, InputResult, check_range};
use crate::scenario::{BoatConfig, check_name, toml_error_in};

/// Time between two CSV rows, s (10 Hz).
pub const CSV_PERIOD: f64 = 0.1;
/// The steady figures are means over this last stretch of the run, s.
pub const STEADY_WINDOW: f64 = 30.0;
/// Most physics steps in one maneuver.
pub const MAX_STEPS: usize = 2_000_000;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ManeuverFile {
    name: String,
    duration: f64,
    #[serde(default = "default_dt")]
    dt: f64,
    #[serde(default)]
    boat: BoatConfig,
    maneuver: ManeuverKind,
}

fn default_dt() -> f64 {
    0.01
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ManeuverKind {
    /// Constant thrust from rest.
    SpeedStep { thrust: [f64; 2] },
    /// Constant, unequal thrust from rest.
    Turning { thrust: [f64; 2] },
    /// The zig-zag test, to starboard first.
    Zigzag { approach: [f64; 2], approach_time: f64, turn: [f64; 2], angle: f64 },
}

impl ManeuverKind {
    pub fn name(&self) -> &'static str {
        match self {
            ManeuverKind::SpeedStep { .. } => "speed-step",
            ManeuverKind::Turning { .. } => "turning",
            ManeuverKind::Zigzag { .. } => "zigzag",
        }
    }
}

/// A validated maneuver, its `[boat]` resolved to a hull.
#[derive(Debug, Clone)]
pub struct Maneuver {
    pub name: String,
    pub duration: f64,
    pub dt: f64,
    pub boat: BoatParams,
    pub kind: ManeuverKind,
    /// The file it came from, for error messages.
    pub source: PathBuf,
}

impl Maneuver {
    /// Read, parse and validate a maneuver file.
    pub fn load(path: &Path) -> InputResult<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| InputError::io(path, &e))?;
        Self::from_toml(&text, path)
    }

    /// Parse and validate maneuver text; `path` names it in errors.
    pub fn from_toml(text: &str, path: &Path) -> InputResult<Self> {
        let file: ManeuverFile =
            toml::from_str(text).map_err(|e| toml_error_in(path, text, &e, "maneuver file"))?;
        let boat = BoatParams::from_config(&file.boat).map_err(|e| e.within("boat").with_file(path))?;
        let m = Self {
            name: file.name,
            duration: file.duration,
            dt: file.dt,
            boat,
            kind: file.maneuver,
            source: path.to_path_buf(),
        };
        m.validate().map_err(|e| e.with_file(path))?;
        Ok(m)
    }

    fn validate(&self) -> InputResult<()> {
        check_name(&self.name)?;
        check_range("duration", self.duration, STEADY_WINDOW, 3600.0)?;
        check_range("dt", self.dt, 1e-4, CSV_PERIOD)?;
        let per_row = CSV_PERIOD / self.dt;
        if (per_row - per_row.round()).abs() > 1e-9 * per_row {
            return Err(InputError::arg(
                "dt",
                format!(
                    "must divide the CSV's {CSV_PERIOD} s row period, e.g. 0.01 or 0.005 (got {})",
                    self.dt
                ),
            ));
        }
        // Every step's motion is kept for the figures.
        if self.steps() > MAX_STEPS {
            return Err(InputError::arg(
                "dt",
                format!(
                    "{} s at dt = {} s is {} steps; at most {MAX_STEPS} (raise dt or shorten the run)",
                    self.duration,
                    self.dt,
                    self.steps()
                ),
            ));
        }
        self.validate_maneuver().map_err(|e| e.within("maneuver"))
    }

    /// Field names relative to `[maneuver]`.
    fn validate_maneuver(&self) -> InputResult<()> {
        let thrust = |field: &str, t: &[f64; 2]| -> InputResult<()> {
            for (i, x) in t.iter().enumerate() {
                let (lo, hi) = (-self.boat.thrust_reverse, self.boat.thrust_forward);
                check_range(&format!("{field}[{i}]"), *x, lo, hi).map_err(|e| InputError {
                    message: format!("{}, the `{}` boat's thrust range in N", e.message, self.boat.preset),
                    ..e
                })?;
            }
            Ok(())
        };
        match &self.kind {
            ManeuverKind::SpeedStep { thrust: t } | ManeuverKind::Turning { thrust: t } => {
                thrust("thrust", t)
            }
            ManeuverKind::Zigzag { approach, approach_time, turn, angle } => {
                thrust("approach", approach)?;
                thrust("turn", turn)?;
                check_range("approach_time", *approach_time, 0.0, self.duration - STEADY_WINDOW)
                    .map_err(|e| InputError { message: format!("{} (duration − 30 s)", e.message), ..e })?;
                if turn[0] <= turn[1] {
                    return Err(InputError::arg(
                        "turn",
                        format!(
                            "must be [high, low]: the port thrust above the starboard one, so that the \
                             boat turns to starboard first (got {turn:?})"
                        ),
                    ));
                }
                check_range("angle", *angle, 1.0, 90.0)
                    .map_err(|e| InputError { message: format!("{} degrees", e.message), ..e })
            }
        }
    }

    pub fn steps(&self) -> usize {
        (self.duration / self.dt).round() as usize
    }

    /// Physics steps per CSV row.
    pub fn steps_per_row(&self) -> usize {
        (CSV_PERIOD / self.dt).round() as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TURNING: &str = r#"
name = "t"
duration = 60.0
[boat]
preset = "otter"
[maneuver]
kind = "turning"
thrust = [119.68, 59.84]
"#;

    fn error(text: &str) -> String {
        Maneuver::from_toml(text, Path::new("m.toml")).unwrap_err().to_string()
    }

    #[test]
    fn turning_parses_with_the_default_step() {
        let m = Maneuver::from_toml(TURNING, Path::new("m.toml")).unwrap();
        assert_eq!(m.dt, 0.01);
        assert_eq!(m.steps(), 6000);
        assert_eq!(m.steps_per_row(), 10);
        assert_eq!(m.boat.preset, "otter");
        assert_eq!(m.kind, ManeuverKind::Turning { thrust: [119.68, 59.84] });
    }

    #[test]
    fn thrust_beyond_the_boat_names_field_and_range() {
        let e = error(&TURNING.replace("119.68, 59.84", "119.68, 200.0"));
        assert!(e.starts_with("m.toml: maneuver.thrust[1]: must be a number between -66.708"), "{e}");
        assert!(e.contains("`otter` boat's thrust range"), "{e}");
    }

    #[test]
    fn unknown_kind_and_key_are_named() {
        let e = error(&TURNING.replace("\"turning\"", "\"spiral\""));
        assert!(e.contains("m.toml: maneuver.kind") && e.contains("spiral"), "{e}");
        // As in a scenario's tagged sections, serde places this error at the section.
        let e = error(&TURNING.replace("thrust = ", "thrusts = "));
        assert!(e.starts_with("m.toml: maneuver") && e.contains("unknown field `thrusts`"), "{e}");
    }

    #[test]
    fn zigzag_needs_high_then_low_and_a_sane_angle() {
        let zz = TURNING.replace(
            "kind = \"turning\"\nthrust = [119.68, 59.84]",
            "kind = \"zigzag\"\napproach = [119.68, 119.68]\napproach_time = 10.0\nturn = [119.68, 59.84]\nangle = 20.0",
        );
        Maneuver::from_toml(&zz, Path::new("m.toml")).unwrap();
        let e = error(&zz.replace("turn = [119.68, 59.84]", "turn = [59.84, 119.68]"));
        assert!(e.starts_with("m.toml: maneuver.turn: must be [high, low]"), "{e}");
        let e = error(&zz.replace("angle = 20.0", "angle = 120.0"));
        assert_eq!(e, "m.toml: maneuver.angle: must be a number between 1 and 90 (got 120) degrees");
    }

    #[test]
    fn a_step_that_does_not_divide_the_csv_period_is_rejected() {
        let e = error(&TURNING.replace("duration = 60.0", "duration = 60.0\ndt = 0.03"));
        assert!(e.starts_with("m.toml: dt: must divide the CSV's 0.1 s"), "{e}");
    }

    #[test]
    fn too_many_steps_are_refused() {
        let e = error(&TURNING.replace("duration = 60.0", "duration = 3000.0\ndt = 0.001"));
        assert_eq!(
            e,
            "m.toml: dt: 3000 s at dt = 0.001 s is 3000000 steps; at most 2000000 (raise dt or shorten the run)"
        );
    }

    #[test]
    fn a_bad_boat_is_reported_within_boat() {
        let e = error(&TURNING.replace("preset = \"otter\"", "preset = \"otter\"\nmass = -3.0"));
        assert_eq!(e, "m.toml: boat.mass: must be a positive number (got -3)");
    }
}
