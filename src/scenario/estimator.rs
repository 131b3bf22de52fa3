//! `[estimator]`: the curve model of Sec. 5 and its window.

use serde::{Deserialize, Serialize};

use super::one;
use crate::error::{InputError, InputResult, check_count, check_range};

/// How the estimate is carried to the forecast horizon.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ForecastModel {
    /// The paper's: the fitted time polynomial, evaluated at t + horizon.
    Polynomial,
    /// Whichever of persistence, the learned motion of the curve's Fourier
    /// coefficients and the polynomial has forecast best lately (`estimation::dynamics`).
    Dynamics,
    /// As `dynamics`, the motion learned over ten horizons, from at least one,
    /// and learned anew when the fit's time degree changes.
    Motion,
    /// As `motion`, with a constant-velocity Kalman filter of the coefficients
    /// (`estimation::kalman`) as a third candidate.
    Kalman,
    /// The estimate carried one horizon by the water current the boats' meters
    /// measured along it (`estimation::flow`; needs `[sensing] current_noise`).
    Advect,
}

/// The fit's time terms f(t) (`estimation::basis`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TimeBasis {
    /// The paper's polynomial of degree N.
    Polynomial,
    /// N = 2 bent into an oscillation whose frequency the fleet learns from its
    /// fits (`estimation::oscillation`); the polynomial until it has one.
    Oscillation,
}

/// Where `relabel` pulls each new sample's s (`estimation::relabel`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RelabelTarget {
    /// The parameter of the estimate's nearest point.
    Parameter,
    /// The arc-length position of that point along the estimate, while the
    /// estimate is of the full model and its samples' scatter about it is at most
    /// `arc_length_max_scatter`; the parameter when it is not.
    ArcLength,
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
    /// k: the latest samples the fit uses, all robots together (the paper's window;
    /// each robot keeps ⌈k / robots⌉ of its own).
    #[serde(default = "default_window")]
    pub window: i64,
    /// The time terms: the paper's polynomial unless set.
    #[serde(default = "default_time_basis")]
    pub time_basis: TimeBasis,
    /// Forgetting factor λ in (0, 1]; 1 = plain sliding window.
    #[serde(default = "one")]
    pub forgetting: f64,
    /// Forecast horizon, s.
    #[serde(default = "default_forecast")]
    pub forecast: f64,
    /// How the forecast is made; the paper's polynomial unless set.
    #[serde(default = "default_forecast_model")]
    pub forecast_model: ForecastModel,
    /// Correct each boat's samples by its GPS bias relative to the fleet, measured
    /// against the fused curve (`estimation::gps_bias`).
    #[serde(default)]
    pub relative_gps_bias: bool,
    /// Share of the way each new sample's s is moved towards the parameter of the
    /// nearest point on the current estimate (`estimation::relabel`); 0 (default)
    /// keeps the ring's labels as they come.
    #[serde(default)]
    pub relabel: f64,
    /// Where `relabel` pulls the labels; the estimate's parameter unless set.
    #[serde(default = "default_relabel_to")]
    pub relabel_to: RelabelTarget,
    /// With `relabel_to = "arc-length"`, the largest scatter of the samples about
    /// the estimate, m, at which its arc length is trusted (required there).
    #[serde(default)]
    pub arc_length_max_scatter: Option<f64>,
    /// Seconds of current-meter readings the `advect` forecast fits the current
    /// from, in space and time.
    #[serde(default = "default_flow_window")]
    pub flow_window: f64,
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
    399
}
fn default_time_basis() -> TimeBasis {
    TimeBasis::Polynomial
}
fn default_forecast_model() -> ForecastModel {
    ForecastModel::Polynomial
}
fn default_relabel_to() -> RelabelTarget {
    RelabelTarget::Parameter
}
fn default_forecast() -> f64 {
    30.0
}
fn default_points() -> i64 {
    400
}
fn default_flow_window() -> f64 {
    90.0
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        Self {
            fourier: default_fourier(),
            poly: default_poly(),
            window: default_window(),
            time_basis: default_time_basis(),
            forgetting: 1.0,
            forecast: default_forecast(),
            forecast_model: default_forecast_model(),
            relative_gps_bias: false,
            relabel: 0.0,
            relabel_to: default_relabel_to(),
            arc_length_max_scatter: None,
            flow_window: default_flow_window(),
            points: default_points(),
        }
    }
}

impl EstimatorConfig {
    /// Range checks; field names are relative to `[estimator]`.
    pub(super) fn validate(&self) -> InputResult<()> {
        check_count("fourier", self.fourier, 0, 64)?;
        check_count("poly", self.poly, 0, 6)?;
        check_count("window", self.window, 1, 100_000)?;
        if self.time_basis == TimeBasis::Oscillation && self.poly != 2 {
            return Err(InputError::arg(
                "time_basis",
                format!(
                    "\"oscillation\" bends the quadratic in time, so it needs poly = 2 (got poly = {}; \
                     allowed with other degrees: \"polynomial\")",
                    self.poly
                ),
            ));
        }
        if !(self.forgetting > 0.0 && self.forgetting <= 1.0) {
            return Err(InputError::arg(
                "forgetting",
                format!("must be in (0, 1] (got {})", self.forgetting),
            ));
        }
        check_range("forecast", self.forecast, 0.0, 1e6)?;
        check_range("relabel", self.relabel, 0.0, 1.0)?;
        match (self.relabel_to, self.arc_length_max_scatter) {
            (RelabelTarget::ArcLength, _) if self.relabel == 0.0 => {
                return Err(InputError::arg(
                    "relabel_to",
                    "\"arc-length\" says where the labels are pulled, so it needs relabel in (0, 1]; \
                     with relabel = 0 leave relabel_to out (allowed: \"parameter\", \"arc-length\")",
                ));
            }
            (RelabelTarget::ArcLength, None) => {
                return Err(InputError::arg(
                    "arc_length_max_scatter",
                    "relabel_to = \"arc-length\" needs the largest scatter of the samples about the \
                     estimate (m, > 0) at which the estimate's arc length is trusted, e.g. twice the \
                     fixes' noise",
                ));
            }
            (RelabelTarget::ArcLength, Some(m)) => check_range("arc_length_max_scatter", m, 1e-9, 1e3)?,
            // Kept with "parameter", so that a sweep can switch relabel_to alone.
            (RelabelTarget::Parameter, _) => {}
        }
        check_range("flow_window", self.flow_window, 1e-3, 1e6)?;
        check_count("points", self.points, 8, 100_000)?;
        Ok(())
    }
}
