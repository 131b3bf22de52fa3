//! Stage: metrics, against ground truth the boats never see. δ (eq. 19) of the
//! estimate, of the forecast once its time comes, and of the polygon baseline;
//! the boats' distance to the boundary; ε (eq. 20) and e(t) (eq. 21).

use std::collections::VecDeque;

use super::error::RunError;
use super::estimate::EstimationStage;
use super::fleet::Fleet;
use crate::geometry::{DVec2, nearest_edge, perimeter};
use crate::metrics::{RunningStats, delta};

/// One tick of metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricRow {
    pub t: f64,
    pub delta: Option<f64>,
    pub forecast_delta: Option<f64>,
    pub baseline_delta: Option<f64>,
    pub tracking_error: Vec<f64>,
    pub distribution_error: Vec<f64>,
    pub total_variation: Option<f64>,
    /// Samples in the fused windows.
    pub samples_in_windows: usize,
    /// Whether every active robot's window was full.
    pub windows_full: bool,
}

/// What the last tick looked at: the truth and the boats' errors against it.
#[derive(Debug, Clone)]
pub struct TickState {
    pub t: f64,
    pub truth: Vec<DVec2>,
    /// Per boat, |distance| to the true boundary; `None` for boats out of the water.
    pub distances: Vec<Option<f64>>,
    /// The ring's members, in ring order, and their ε_i (eq. 20) once enclosed.
    pub members: Vec<usize>,
    pub distribution: Vec<f64>,
}

/// What the metrics stage reads at a tick, besides the estimation stage.
pub struct TickInput<'a> {
    pub t: f64,
    pub tick: usize,
    pub truth: &'a [DVec2],
    /// Per boat, |distance| to the true boundary; `None` for boats out of the water.
    pub distances: &'a [Option<f64>],
    /// ε_i per ring member, once enclosed.
    pub distribution: &'a [f64],
    pub enclosed: bool,
    pub total_variation: Option<f64>,
    pub samples_in_windows: usize,
    pub windows_full: bool,
}

/// Running statistics of the whole run, as the summary reports them.
#[derive(Debug, Clone, Default)]
pub struct RunStats {
    pub delta: RunningStats,
    pub forecast_delta: RunningStats,
    pub baseline_delta: RunningStats,
    pub tracking_error: RunningStats,
    pub distribution_error: RunningStats,
}

pub struct MetricsStage {
    stats: RunStats,
    /// Forecasts waiting for their time: (tick due, curve).
    pending: VecDeque<(usize, Vec<DVec2>)>,
    forecast_ticks: usize,
    last_row: Option<MetricRow>,
}

impl MetricsStage {
    /// `forecast_ticks`: the forecast horizon in ticks.
    pub fn new(forecast_ticks: usize) -> Self {
        Self { stats: RunStats::default(), pending: VecDeque::new(), forecast_ticks, last_row: None }
    }

    /// Score the tick and keep its row.
    pub fn measure(&mut self, input: TickInput, estimation: &EstimationStage) -> &MetricRow {
        let tracking: Vec<f64> = input.distances.iter().flatten().copied().collect();
        let mut row = MetricRow {
            t: input.t,
            delta: None,
            forecast_delta: None,
            baseline_delta: None,
            tracking_error: tracking,
            distribution_error: input.distribution.to_vec(),
            total_variation: input.total_variation,
            samples_in_windows: input.samples_in_windows,
            windows_full: input.windows_full,
        };
        if let Some(e) = estimation.current() {
            let d = delta(input.truth, &e.curve);
            row.delta = Some(d);
            self.stats.delta.push(d);
            self.pending.push_back((input.tick + self.forecast_ticks, e.forecast.clone()));
        }
        if let Some(b) = estimation.baseline() {
            let d = delta(input.truth, b);
            row.baseline_delta = Some(d);
            self.stats.baseline_delta.push(d);
        }
        if input.enclosed {
            self.stats.tracking_error.push(mean(row.tracking_error.iter().copied()));
            self.stats.distribution_error.push(mean(row.distribution_error.iter().map(|e| e.abs())));
        }
        row.forecast_delta = self.score_due_forecast(input.tick, input.truth);
        self.last_row.insert(row)
    }

    /// δ of the forecast made for this tick, if any.
    fn score_due_forecast(&mut self, tick: usize, truth: &[DVec2]) -> Option<f64> {
        let mut scored = None;
        while self.pending.front().is_some_and(|f| f.0 <= tick) {
            let (due, curve) = self.pending.pop_front().expect("checked non-empty");
            if due == tick {
                let d = delta(truth, &curve);
                self.stats.forecast_delta.push(d);
                scored = Some(d);
            }
        }
        scored
    }

    pub fn last_row(&self) -> Option<&MetricRow> {
        self.last_row.as_ref()
    }

    pub fn stats(&self) -> &RunStats {
        &self.stats
    }
}

/// Mean of the values; 0 for none.
fn mean(values: impl ExactSizeIterator<Item = f64>) -> f64 {
    let n = values.len().max(1);
    values.sum::<f64>() / n as f64
}

/// Per boat, |distance| to the true boundary (`None` for boats out of the water).
/// Brute force: a few boats against one polygon is cheaper than building a BVH.
pub fn boat_distances(fleet: &Fleet, active: &[bool], truth: &[DVec2]) -> Vec<Option<f64>> {
    (0..active.len()).map(|i| active[i].then(|| nearest_edge(fleet.state(i).position, truth).1)).collect()
}

/// A boat more than half the perimeter from the boundary is lost: the run cannot go on.
pub fn check_lost(distances: &[Option<f64>], truth: &[DVec2], t: f64) -> Result<(), RunError> {
    let limit = 0.5 * perimeter(truth);
    match distances.iter().enumerate().find_map(|(i, d)| d.filter(|&d| d > limit).map(|d| (i, d))) {
        Some((robot, distance)) => Err(RunError::BoatLost { robot, t, distance }),
        None => Ok(()),
    }
}
