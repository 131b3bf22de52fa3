//! Scenario files: `scenarios/*.toml`, read with serde and validated.
//!
//! Parsing rejects unknown keys and wrong types (serde + `deny_unknown_fields`);
//! [`Scenario::validate`] then rejects out-of-range values. Both report the file and
//! the dotted key. Optional sections and keys have documented defaults that
//! `boundary-fleet check` prints, so nothing is defaulted out of sight.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{InputError, InputResult, check_count, check_positive, check_range};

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
    pub estimator: EstimatorConfig,
    #[serde(default)]
    pub faults: FaultsConfig,
    #[serde(default)]
    pub recording: RecordingConfig,
    /// Directory of the scenario file; relative paths inside it resolve against this.
    #[serde(skip)]
    pub base_dir: PathBuf,
    /// The file this scenario came from, for error messages.
    #[serde(skip)]
    pub source: PathBuf,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum BoundaryConfig {
    /// The paper's Sec. 6.1 boundary.
    AnalyticPaper {
        #[serde(default = "one")]
        scale: f64,
        #[serde(default)]
        offset: [f64; 2],
        #[serde(default = "one")]
        time_scale: f64,
        /// A uniform water current, m/s.
        #[serde(default)]
        current: [f64; 2],
    },
    /// Contour frames from a CSV file (`t,x,y`).
    Recorded {
        file: PathBuf,
        #[serde(default = "one")]
        scale: f64,
        #[serde(default)]
        offset: [f64; 2],
        #[serde(default = "one")]
        time_scale: f64,
        /// Recorded time (after `time_scale`) that simulation t = 0 maps to.
        #[serde(default)]
        start: f64,
        #[serde(default)]
        current: [f64; 2],
    },
    /// A dye patch carried by a cellular flow.
    Advected {
        /// Circle patch centre (used with `radius`).
        #[serde(default)]
        center: Option<[f64; 2]>,
        #[serde(default)]
        radius: Option<f64>,
        /// Or an explicit polygon patch.
        #[serde(default)]
        polygon: Option<Vec<[f64; 2]>>,
        /// Side of one flow cell, m.
        cell_size: f64,
        /// Peak flow speed, m/s.
        strength: f64,
        /// Lateral oscillation of the cells, as a fraction of `cell_size`.
        #[serde(default)]
        modulation: f64,
        /// Period of the oscillation, s.
        #[serde(default = "default_period")]
        period: f64,
        /// Lower-left corner of the cell lattice.
        #[serde(default)]
        origin: [f64; 2],
        /// Longest contour segment before a point is inserted, m.
        #[serde(default)]
        max_segment: Option<f64>,
        /// Fraction of the flow that acts on the boats as water current (0..=1).
        #[serde(default = "one")]
        current_factor: f64,
    },
}

fn one() -> f64 {
    1.0
}
fn default_period() -> f64 {
    60.0
}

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

#[derive(Debug, Clone, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct BoatConfig {
    /// `"heron"` or `"tank"`; other keys override the preset.
    #[serde(default)]
    pub preset: Option<String>,
    pub mass: Option<f64>,
    pub length: Option<f64>,
    pub width: Option<f64>,
    pub yaw_inertia: Option<f64>,
    /// Added mass in surge, sway, yaw (kg, kg, kg m²).
    pub added_mass: Option<[f64; 3]>,
    pub thruster_x: Option<f64>,
    pub thruster_y: Option<f64>,
    pub thrust_forward: Option<f64>,
    pub thrust_reverse: Option<f64>,
    pub thruster_tau: Option<f64>,
    pub damping_linear: Option<[f64; 3]>,
    pub damping_quadratic: Option<[f64; 3]>,
    /// Bang-bang turn rate, rad/s.
    pub turn_rate: Option<f64>,
    /// Largest heading change inside the region after a crossing, rad.
    pub max_turn: Option<f64>,
    /// Speed-loop proportional gain, N per m/s.
    pub speed_gain: Option<f64>,
    /// Yaw-rate-loop proportional gain, N m per rad/s.
    pub yaw_gain: Option<f64>,
}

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
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstimatorConfig {
    /// Fourier order M.
    #[serde(default = "default_fourier")]
    pub fourier: i64,
    /// Polynomial degree N in time.
    #[serde(default = "default_poly")]
    pub poly: i64,
    /// Samples kept per robot (k).
    #[serde(default = "default_window")]
    pub window: i64,
    /// Forgetting factor λ in (0, 1]; 1 = plain sliding window.
    #[serde(default = "one")]
    pub forgetting: f64,
    /// Forecast horizon, s.
    #[serde(default = "default_forecast")]
    pub forecast: f64,
    /// Points on each drawn/evaluated curve.
    #[serde(default = "default_points")]
    pub points: i64,
}

fn default_fourier() -> i64 {
    10
}
fn default_poly() -> i64 {
    2
}
fn default_window() -> i64 {
    133
}
fn default_forecast() -> f64 {
    30.0
}
fn default_points() -> i64 {
    400
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        Self {
            fourier: default_fourier(),
            poly: default_poly(),
            window: default_window(),
            forgetting: 1.0,
            forecast: default_forecast(),
            points: default_points(),
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct FaultsConfig {
    /// Probability that one ring message is lost (and sent again).
    #[serde(default)]
    pub message_loss: f64,
    #[serde(default)]
    pub dropout: Vec<DropoutFault>,
    #[serde(default)]
    pub gps_outage: Vec<GpsOutageFault>,
    #[serde(default)]
    pub thruster_stuck: Vec<ThrusterStuckFault>,
    #[serde(default)]
    pub current: Vec<CurrentFault>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DropoutFault {
    /// Robot index, 0-based.
    pub robot: i64,
    pub at: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GpsOutageFault {
    pub robot: i64,
    pub at: f64,
    pub duration: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Side {
    Port,
    Starboard,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrusterStuckFault {
    pub robot: i64,
    pub side: Side,
    pub at: f64,
    /// Seconds; omitted = for the rest of the run.
    #[serde(default)]
    pub duration: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurrentFault {
    pub at: f64,
    pub duration: f64,
    /// Extra uniform current, m/s.
    pub velocity: [f64; 2],
}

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
}

fn default_record_rate() -> f64 {
    2.0
}
fn default_trail() -> f64 {
    120.0
}

impl Default for RecordingConfig {
    fn default() -> Self {
        Self { rate: default_record_rate(), trail: default_trail(), start: 0.0 }
    }
}

impl Scenario {
    /// Read, parse and validate a scenario file.
    pub fn load(path: &Path) -> InputResult<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| InputError::io(path, &e))?;
        Self::from_toml(&text, path)
    }

    /// Parse and validate scenario text; `path` names it in errors and anchors relative paths.
    pub fn from_toml(text: &str, path: &Path) -> InputResult<Self> {
        let mut scenario: Scenario = toml::from_str(text).map_err(|e| toml_error(path, text, &e))?;
        scenario.base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        scenario.source = path.to_path_buf();
        scenario.validate().map_err(|e| e.with_file(path))?;
        Ok(scenario)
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

    /// Range checks on every numeric field.
    pub fn validate(&self) -> InputResult<()> {
        if self.name.trim().is_empty()
            || !self.name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
        {
            return Err(InputError::new(
                None,
                Some("name"),
                format!(
                    "must be non-empty and use only letters, digits, '-', '_' or '.' (got {:?})",
                    self.name
                ),
            ));
        }
        check_range("duration", self.duration, 1e-3, 1e7)?;
        check_range("dt", self.dt, 1e-4, 1.0)?;
        check_range("sample_period", self.sample_period, self.dt, 600.0)
            .map_err(|e| InputError { message: format!("{} (and at least dt)", e.message), ..e })?;
        self.validate_boundary().map_err(|e| e.within("boundary"))?;
        self.validate_fleet().map_err(|e| e.within("fleet"))?;
        crate::boats::hull::BoatParams::from_config(&self.boat, self.fleet.mode)
            .map_err(|e| e.within("boat"))?;
        self.validate_sensing().map_err(|e| e.within("sensing"))?;
        self.validate_estimator().map_err(|e| e.within("estimator"))?;
        self.validate_faults().map_err(|e| e.within("faults"))?;
        check_range("recording.rate", self.recording.rate, 1e-3, 1.0 / self.dt)?;
        check_range("recording.trail", self.recording.trail, 0.0, 1e6)?;
        check_range("recording.start", self.recording.start, 0.0, self.duration)?;
        Ok(())
    }

    fn validate_boundary(&self) -> InputResult<()> {
        match &self.boundary {
            BoundaryConfig::AnalyticPaper { scale, offset, time_scale, current } => {
                check_positive("scale", *scale)?;
                check_finite2("offset", offset)?;
                check_positive("time_scale", *time_scale)?;
                check_finite2("current", current)?;
            }
            BoundaryConfig::Recorded { file, scale, offset, time_scale, start, current } => {
                if file.as_os_str().is_empty() {
                    return Err(InputError::arg("file", "must name a CSV file of contour frames"));
                }
                check_positive("scale", *scale)?;
                check_finite2("offset", offset)?;
                check_positive("time_scale", *time_scale)?;
                check_range("start", *start, -1e9, 1e9)?;
                check_finite2("current", current)?;
            }
            BoundaryConfig::Advected {
                center,
                radius,
                polygon,
                cell_size,
                strength,
                modulation,
                period,
                origin,
                max_segment,
                current_factor,
            } => {
                match (center, radius, polygon) {
                    (Some(c), Some(r), None) => {
                        check_finite2("center", c)?;
                        check_positive("radius", *r)?;
                    }
                    (None, None, Some(p)) => {
                        if p.len() < 3 {
                            return Err(InputError::arg("polygon", "needs at least 3 vertices"));
                        }
                        for v in p {
                            check_finite2("polygon", v)?;
                        }
                    }
                    _ => {
                        return Err(InputError::arg(
                            "center",
                            "give either `center` and `radius` (a circle patch) or `polygon`, not both",
                        ));
                    }
                }
                check_positive("cell_size", *cell_size)?;
                check_range("strength", *strength, 0.0, 100.0)?;
                check_range("modulation", *modulation, 0.0, 1.0)?;
                check_positive("period", *period)?;
                check_finite2("origin", origin)?;
                if let Some(m) = max_segment {
                    check_positive("max_segment", *m)?;
                }
                check_range("current_factor", *current_factor, 0.0, 1.0)?;
            }
        }
        Ok(())
    }

    fn validate_fleet(&self) -> InputResult<()> {
        let f = &self.fleet;
        let n = check_count("robots", f.robots, 1, MAX_ROBOTS)?;
        check_positive("speed", f.speed)?;
        check_range("gain", f.gain, 0.0, 1e3)?;
        check_range("start_outside", f.start_outside, -1e4, 1e4)?;
        check_range("spread_fraction", f.spread_fraction, 1e-3, 1.0)?;
        let [lo, hi] = f.speed_limits;
        check_range("speed_limits", lo, 0.0, 1.0)?;
        check_range("speed_limits", hi, 1.0, 100.0)?;
        if let StartConfig::Positions(p) = &f.start {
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

    fn validate_sensing(&self) -> InputResult<()> {
        let s = &self.sensing;
        if let Some(rate) = s.rate {
            check_range("rate", rate, 1e-3, 1.0 / self.dt)?;
        }
        check_range("gps_noise", s.gps_noise, 0.0, 1e3)?;
        check_range("gps_bias", s.gps_bias, 0.0, 1e3)?;
        check_positive("gps_bias_tau", s.gps_bias_tau)?;
        check_range("heading_noise", s.heading_noise, 0.0, 3.2)?;
        check_range("bow_offset", s.bow_offset, 0.0, 100.0)?;
        Ok(())
    }

    fn validate_estimator(&self) -> InputResult<()> {
        let e = &self.estimator;
        check_count("fourier", e.fourier, 0, 64)?;
        check_count("poly", e.poly, 0, 6)?;
        check_count("window", e.window, 1, 100_000)?;
        if !(e.forgetting > 0.0 && e.forgetting <= 1.0) {
            return Err(InputError::arg("forgetting", format!("must be in (0, 1] (got {})", e.forgetting)));
        }
        check_range("forecast", e.forecast, 0.0, 1e6)?;
        check_count("points", e.points, 8, 100_000)?;
        Ok(())
    }

    fn validate_faults(&self) -> InputResult<()> {
        let f = &self.faults;
        let n = self.fleet.robots;
        if !(0.0..1.0).contains(&f.message_loss) {
            return Err(InputError::arg(
                "message_loss",
                format!("must be a probability in [0, 1) (got {})", f.message_loss),
            ));
        }
        let robot_ok = |field: &str, r: i64| check_count(field, r, 0, n - 1).map(|_| ());
        for d in &f.dropout {
            robot_ok("dropout.robot", d.robot)?;
            check_range("dropout.at", d.at, 0.0, 1e9)?;
        }
        if f.dropout.len() as i64 >= n {
            return Err(InputError::arg("dropout", "at least one robot must stay in the ring"));
        }
        for g in &f.gps_outage {
            robot_ok("gps_outage.robot", g.robot)?;
            check_range("gps_outage.at", g.at, 0.0, 1e9)?;
            check_positive("gps_outage.duration", g.duration)?;
        }
        for t in &f.thruster_stuck {
            robot_ok("thruster_stuck.robot", t.robot)?;
            check_range("thruster_stuck.at", t.at, 0.0, 1e9)?;
            if let Some(d) = t.duration {
                check_positive("thruster_stuck.duration", d)?;
            }
        }
        for c in &f.current {
            check_range("current.at", c.at, 0.0, 1e9)?;
            check_positive("current.duration", c.duration)?;
            check_finite2("current.velocity", &c.velocity)?;
        }
        Ok(())
    }
}

fn check_finite2(field: &str, v: &[f64; 2]) -> InputResult<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(InputError::arg(field, format!("must be two finite numbers [x, y] (got {v:?})")))
    }
}

/// Turn a toml/serde error into one line naming the dotted key where it happened.
fn toml_error(path: &Path, text: &str, err: &toml::de::Error) -> InputError {
    let message = err.message().to_string();
    let Some(span) = err.span() else {
        return InputError::new(Some(path), None, format!("not a valid scenario: {message}"));
    };
    let line_no = text[..span.start.min(text.len())].matches('\n').count() + 1;
    let field = key_at(text, span.start);
    let location = match field {
        Some(f) => format!("{f} (line {line_no})"),
        None => format!("line {line_no}"),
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
mod tests {
    use super::*;

    const MINIMAL: &str = r#"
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
