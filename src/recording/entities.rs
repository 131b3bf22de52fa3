//! The entity-path tree of a recording (also documented in README.md).
//!
//! ```text
//! world/                        2D map, metres
//!   boundary/true               the true boundary (closed line strip)
//!   boundary/estimate           the fitted curve γ̂(t,·), with ±2σ band strips
//!   boundary/forecast           the forecast for t + horizon, with its ±2σ band strips
//!   boundary/carried            with the `advect` forecast: where the fitted flow carries the estimate
//!   boundary/baseline_polygon   the last-lap polygon baseline
//!   boats/<i>                   hull outline at its pose; arrows: heading, port and starboard thrust
//!   boats/<i>/path              the boat's recent path
//!   samples                     the estimator's window samples, coloured by robot
//!   piecewise/<i>               the cut polyline P'_i
//!   piecewise_carried/<i>       with `labels = "carried"`: P'_i on the path as the fitted
//!                               current carried it, which the labels measure
//!   flow                        current arrows on a grid (advected kind)
//! metrics/
//!   delta                       δ, eq. 19, of the full model
//!   early_delta                 δ of the estimates before it, at a lowered time degree
//!   forecast_delta              δ of the forecast, against the truth at t + horizon
//!   persistence_delta           δ of the estimate held for the horizon (the trivial forecast)
//!   baseline_delta              δ of the polygon baseline
//!   band_coverage               share of the estimate's band points within 2σ of the truth
//!   forecast_band_coverage      the same for the forecast, at its time
//!   tracking_error/<i>          boat i's distance to the true boundary, m
//!   distribution_error/<i>      ε_i, eq. 20, m
//!   total_variation             e(t), eq. 21, m/s
//!   sample_offset               the latest samples' mean distance to the true boundary, m
//!   label_error                 RMS error of their labels s against the true arc length, m
//!   estimate_age                seconds since the fusion pass behind the estimate set off
//!   ring_bytes_per_s            bytes the busiest ring link carried in the last second
//! events                        text log: enclosed, robot dropped, messages resent, faults
//! ```

pub const TIMELINE: &str = "sim_time";

pub const TRUE_BOUNDARY: &str = "world/boundary/true";
pub const ESTIMATE: &str = "world/boundary/estimate";
pub const FORECAST: &str = "world/boundary/forecast";
pub const CARRIED: &str = "world/boundary/carried";
pub const BASELINE: &str = "world/boundary/baseline_polygon";
pub const SAMPLES: &str = "world/samples";
pub const FLOW: &str = "world/flow";
pub const DELTA: &str = "metrics/delta";
pub const EARLY_DELTA: &str = "metrics/early_delta";
pub const FORECAST_DELTA: &str = "metrics/forecast_delta";
pub const PERSISTENCE_DELTA: &str = "metrics/persistence_delta";
pub const BAND_COVERAGE: &str = "metrics/band_coverage";
pub const FORECAST_BAND_COVERAGE: &str = "metrics/forecast_band_coverage";
pub const BASELINE_DELTA: &str = "metrics/baseline_delta";
pub const TOTAL_VARIATION: &str = "metrics/total_variation";
pub const SAMPLE_OFFSET: &str = "metrics/sample_offset";
pub const LABEL_ERROR: &str = "metrics/label_error";
pub const ESTIMATE_AGE: &str = "metrics/estimate_age";
pub const RING_BYTES_PER_S: &str = "metrics/ring_bytes_per_s";
pub const EVENTS: &str = "events";

pub fn boat(i: usize) -> String {
    format!("world/boats/{i}")
}
pub fn boat_path(i: usize) -> String {
    format!("world/boats/{i}/path")
}
pub fn piecewise(i: usize) -> String {
    format!("world/piecewise/{i}")
}
pub fn piecewise_carried(i: usize) -> String {
    format!("world/piecewise_carried/{i}")
}
pub fn tracking_error(i: usize) -> String {
    format!("metrics/tracking_error/{i}")
}
pub fn distribution_error(i: usize) -> String {
    format!("metrics/distribution_error/{i}")
}

/// One boat's entity paths, made once per run rather than per tick.
pub struct BoatEntities {
    pub body: String,
    pub path: String,
    pub piecewise: String,
    pub tracking_error: String,
    pub distribution_error: String,
}

impl BoatEntities {
    pub fn new(i: usize) -> Self {
        Self {
            body: boat(i),
            path: boat_path(i),
            piecewise: piecewise(i),
            tracking_error: tracking_error(i),
            distribution_error: distribution_error(i),
        }
    }
}

/// Every entity a run with `robots` boats logs (the flow only for the advected kind,
/// the carried estimate only with the `advect` forecast, the carried polylines only
/// with carried labels).
pub fn expected(
    robots: usize,
    with_flow: bool,
    with_carried: bool,
    with_carried_labels: bool,
) -> Vec<String> {
    let mut v: Vec<String> = [
        TRUE_BOUNDARY,
        ESTIMATE,
        FORECAST,
        BASELINE,
        SAMPLES,
        DELTA,
        EARLY_DELTA,
        FORECAST_DELTA,
        PERSISTENCE_DELTA,
        BASELINE_DELTA,
        BAND_COVERAGE,
        FORECAST_BAND_COVERAGE,
        EVENTS,
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for i in 0..robots {
        v.extend([boat(i), boat_path(i), piecewise(i), tracking_error(i), distribution_error(i)]);
    }
    if with_flow {
        v.push(FLOW.to_string());
    }
    if with_carried {
        v.push(CARRIED.to_string());
    }
    if with_carried_labels {
        v.extend((0..robots).map(piecewise_carried));
    }
    v
}
