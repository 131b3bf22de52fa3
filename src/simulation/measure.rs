//! Stage: metrics, against ground truth the boats never see. δ (eq. 19) of the
//! estimate, of the forecast once its time comes, and of the polygon baseline;
//! the boats' distance to the boundary; ε (eq. 20) and e(t) (eq. 21).

use std::collections::{BTreeMap, VecDeque};

use super::estimate::EstimationStage;
use super::fleet::Fleet;
use super::sample_truth::SampleErrors;
use crate::estimation::dynamics::Method;
use crate::geometry::{ArcLengths, DVec2};
use crate::metrics::{RunningStats, TrueRegion};

/// One tick of metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricRow {
    pub t: f64,
    /// δ of the full model's estimate (every window full).
    pub delta: Option<f64>,
    /// δ of an estimate made before that, at a lowered time degree.
    pub early_delta: Option<f64>,
    /// Time degree of this tick's estimate.
    pub degree: Option<usize>,
    /// δ of the forecast made one horizon ago, against the truth now.
    pub forecast_delta: Option<f64>,
    /// δ of the estimate made one horizon ago, held (the trivial forecast).
    pub persistence_delta: Option<f64>,
    pub baseline_delta: Option<f64>,
    /// Share of the estimate's band points within 2σ of the true boundary.
    pub band_coverage: Option<f64>,
    /// The same for the forecast made one horizon ago, against the truth now.
    pub forecast_band_coverage: Option<f64>,
    pub tracking_error: Vec<f64>,
    pub distribution_error: Vec<f64>,
    pub total_variation: Option<f64>,
    /// Samples in the fused windows.
    pub samples_in_windows: usize,
    /// Whether every active robot's window was full.
    pub windows_full: bool,
    /// The latest sample period's samples against the truth: mean distance, m.
    pub sample_offset: Option<f64>,
    /// … and RMS label error, as arc length, m.
    pub label_error: Option<f64>,
    /// Seconds since the fusion pass behind this tick's estimate set off.
    pub estimate_age: Option<f64>,
    /// The most bytes any ring link carried in the last whole second.
    pub ring_bytes_per_s: f64,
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
    /// Per boat, |distance| to the true boundary; `None` for boats out of the water.
    pub distances: &'a [Option<f64>],
    /// ε_i per ring member, once enclosed.
    pub distribution: &'a [f64],
    pub enclosed: bool,
    pub total_variation: Option<f64>,
    pub samples_in_windows: usize,
    pub windows_full: bool,
    /// The latest sample period's samples against the truth.
    pub samples: Option<SampleErrors>,
    /// The most bytes any ring link carried in the last whole second.
    pub ring_bytes_per_s: f64,
}

/// Running statistics of the whole run, as the summary reports them.
#[derive(Debug, Clone, Default)]
pub struct RunStats {
    pub delta: RunningStats,
    pub early_delta: RunningStats,
    pub forecast_delta: RunningStats,
    pub persistence_delta: RunningStats,
    pub baseline_delta: RunningStats,
    pub band_coverage: RunningStats,
    pub forecast_band_coverage: RunningStats,
    pub tracking_error: RunningStats,
    pub distribution_error: RunningStats,
    pub sample_offset: RunningStats,
    pub label_error: RunningStats,
    pub estimate_age: RunningStats,
    /// How many of the scored forecasts each method made, in [`Method::ALL`]'s order.
    pub forecast_methods: [usize; Method::ALL.len()],
}

impl RunStats {
    /// Share of the scored forecasts each method made, for the methods that made any.
    pub fn forecast_method_shares(&self) -> BTreeMap<String, f64> {
        let total: usize = self.forecast_methods.iter().sum();
        Method::ALL
            .iter()
            .zip(self.forecast_methods)
            .filter(|&(_, n)| n > 0)
            .map(|(m, n)| (m.name().to_owned(), n as f64 / total as f64))
            .collect()
    }
}

/// The truth of one tick, ready to score against, the baseline's δ and the scores
/// of the forecast due.
pub struct TruthScores {
    region: TrueRegion,
    baseline: Option<f64>,
    due: Option<DueScores>,
}

/// δ of the forecast and of persistence, and the forecast band's coverage.
#[derive(Debug, Clone, Copy)]
struct DueScores {
    forecast: f64,
    persistence: f64,
    coverage: f64,
}

impl TruthScores {
    fn score_due(&self, p: &Pending) -> DueScores {
        let ((forecast, persistence), coverage) = rayon::join(
            || rayon::join(|| self.region.delta(&p.forecast), || self.region.delta(&p.persistence)),
            || band_coverage(&p.band, self.region.outline()),
        );
        DueScores { forecast, persistence, coverage }
    }
}

/// A forecast waiting for its time, and the estimate it was made from.
struct Pending {
    due: usize,
    method: Method,
    forecast: Vec<DVec2>,
    band: Vec<(DVec2, f64)>,
    persistence: Vec<DVec2>,
}

pub struct MetricsStage {
    stats: RunStats,
    pending: VecDeque<Pending>,
    forecast_ticks: usize,
    last_row: Option<MetricRow>,
    first_estimate_at: Option<f64>,
    full_model_at: Option<f64>,
    /// δ of the full model and of the baseline, at the ticks both were scored.
    paired: (RunningStats, RunningStats),
}

impl MetricsStage {
    /// `forecast_ticks`: the forecast horizon in ticks.
    pub fn new(forecast_ticks: usize) -> Self {
        Self {
            stats: RunStats::default(),
            pending: VecDeque::new(),
            forecast_ticks,
            last_row: None,
            first_estimate_at: None,
            full_model_at: None,
            paired: Default::default(),
        }
    }

    /// What can be scored before the tick's estimate is made: the truth, the tick's
    /// `baseline` and the forecast and persistence made a horizon ago against it.
    /// The simulation runs this beside the estimation stage, which keeps the second
    /// core busy.
    pub fn score_truth(&self, tick: usize, truth: &[DVec2], baseline: Option<&[DVec2]>) -> TruthScores {
        let region = TrueRegion::new(truth);
        let mut scores = TruthScores { region, baseline: None, due: None };
        let due = self.pending.iter().find(|p| p.due == tick);
        let (baseline, due) =
            rayon::join(|| baseline.map(|b| scores.region.delta(b)), || due.map(|p| scores.score_due(p)));
        (scores.baseline, scores.due) = (baseline, due);
        scores
    }

    /// Score the tick and keep its row; `truth` from [`MetricsStage::score_truth`]
    /// of the same tick.
    pub fn measure(
        &mut self,
        input: TickInput,
        estimation: &EstimationStage,
        truth: TruthScores,
    ) -> &MetricRow {
        let tracking: Vec<f64> = input.distances.iter().flatten().copied().collect();
        let mut row = MetricRow {
            t: input.t,
            delta: None,
            early_delta: None,
            degree: None,
            forecast_delta: None,
            persistence_delta: None,
            baseline_delta: None,
            band_coverage: None,
            forecast_band_coverage: None,
            tracking_error: tracking,
            distribution_error: input.distribution.to_vec(),
            total_variation: input.total_variation,
            samples_in_windows: input.samples_in_windows,
            windows_full: input.windows_full,
            sample_offset: input.samples.map(|e| e.offset_m),
            label_error: input.samples.map(|e| e.label_error_m),
            estimate_age: None,
            ring_bytes_per_s: input.ring_bytes_per_s,
        };
        if let Some(e) = input.samples.filter(|_| input.enclosed) {
            self.stats.sample_offset.push(e.offset_m);
            self.stats.label_error.push(e.label_error_m);
        }
        let estimate = estimation.current();
        // Forecasts are scored from the full model on, like δ.
        if let Some(e) = estimate.filter(|e| e.full_model) {
            self.pending.push_back(Pending {
                due: input.tick + self.forecast_ticks,
                method: e.forecast_method,
                forecast: e.forecast.clone(),
                band: e.forecast_band.clone(),
                persistence: e.curve.clone(),
            });
        }
        let due = self.take_due_forecast(input.tick);
        // The forecast made a horizon ago was scored with the truth (`score_truth`),
        // unless it was made this tick (a horizon of no ticks).
        let due_scores = match (&due, truth.due) {
            (Some(_), Some(scores)) => Some(scores),
            (Some(p), None) => Some(truth.score_due(p)),
            (None, _) => None,
        };
        // The estimate's δ and its band's coverage, against the same truth, in parallel.
        let band = estimate.filter(|e| e.full_model).map(|e| e.band.as_slice());
        let (delta, coverage) = rayon::join(
            || estimate.map(|e| truth.region.delta(&e.curve)),
            || band.map(|b| band_coverage(b, truth.region.outline())),
        );
        if let (Some(e), Some(d)) = (estimate, delta) {
            self.first_estimate_at.get_or_insert(input.t);
            row.degree = Some(e.degree);
            row.estimate_age = Some(e.age);
            self.stats.estimate_age.push(e.age);
            if e.full_model {
                self.full_model_at.get_or_insert(input.t);
                row.delta = Some(d);
                self.stats.delta.push(d);
                if let Some(b) = truth.baseline.filter(|b| b.is_finite() && d.is_finite()) {
                    self.paired.0.push(d);
                    self.paired.1.push(b);
                }
                let coverage = coverage.expect("a band for the full model");
                row.band_coverage = Some(coverage);
                self.stats.band_coverage.push(coverage);
            } else {
                row.early_delta = Some(d);
                self.stats.early_delta.push(d);
            }
        }
        if let Some(d) = truth.baseline {
            row.baseline_delta = Some(d);
            self.stats.baseline_delta.push(d);
        }
        if input.enclosed {
            self.stats.tracking_error.push(mean(row.tracking_error.iter().copied()));
            self.stats.distribution_error.push(mean(row.distribution_error.iter().map(|e| e.abs())));
        }
        if let (Some(DueScores { forecast: f, persistence: h, coverage: c }), Some(p)) = (due_scores, &due) {
            let k = Method::ALL.iter().position(|&m| m == p.method).expect("every method is in ALL");
            self.stats.forecast_methods[k] += 1;
            self.stats.forecast_delta.push(f);
            self.stats.persistence_delta.push(h);
            self.stats.forecast_band_coverage.push(c);
            (row.forecast_delta, row.persistence_delta, row.forecast_band_coverage) =
                (Some(f), Some(h), Some(c));
        }
        self.last_row.insert(row)
    }

    /// The forecast (and persistence) made for this tick, if any; older ones, whose
    /// tick had no truth to score them against, are dropped.
    fn take_due_forecast(&mut self, tick: usize) -> Option<Pending> {
        let mut due = None;
        while self.pending.front().is_some_and(|f| f.due <= tick) {
            let p = self.pending.pop_front().expect("checked non-empty");
            if p.due == tick {
                due = Some(p);
            }
        }
        due
    }

    /// When the first estimate was made, and when the full model took over.
    pub fn first_estimate_at(&self) -> Option<f64> {
        self.first_estimate_at
    }

    pub fn full_model_at(&self) -> Option<f64> {
        self.full_model_at
    }

    pub fn last_row(&self) -> Option<&MetricRow> {
        self.last_row.as_ref()
    }

    pub fn stats(&self) -> &RunStats {
        &self.stats
    }

    /// δ means of the full model and of the baseline over the same ticks, once any.
    pub fn against_baseline(&self) -> Option<(f64, f64)> {
        Some((self.paired.0.summary().mean?, self.paired.1.summary().mean?))
    }
}

/// Share of the band's points (p, σ) within 2σ of the true boundary. Hundreds of
/// points a tick against hundreds of edges: [`ArcLengths`] boxes runs of edges,
/// which is cheaper to build than a BVH and measures in f64.
fn band_coverage(band: &[(DVec2, f64)], truth: &[DVec2]) -> f64 {
    let edges = ArcLengths::new(truth);
    let inside = band.iter().filter(|(p, sigma)| edges.within(*p, 2.0 * sigma)).count();
    inside as f64 / band.len().max(1) as f64
}

/// Mean of the values; 0 for none.
fn mean(values: impl ExactSizeIterator<Item = f64>) -> f64 {
    let n = values.len().max(1);
    values.sum::<f64>() / n as f64
}

/// Per boat, |distance| to the true boundary's `outline` (`None` for boats out of
/// the water): its nearest edge found by runs of edges, skipping the runs whose
/// box is farther, the same distance as a scan of every edge (which was a
/// twentieth of a 9-robot run).
pub fn boat_distances(fleet: &Fleet, active: &[bool], outline: &ArcLengths) -> Vec<Option<f64>> {
    (0..active.len()).map(|i| active[i].then(|| outline.fraction(fleet.state(i).position).1)).collect()
}

/// The boats more than half the boundary's `perimeter` from it, with their
/// distances: they have lost it.
pub fn lost_boats(distances: &[Option<f64>], perimeter: f64) -> Vec<(usize, f64)> {
    let limit = 0.5 * perimeter;
    distances.iter().enumerate().filter_map(|(i, d)| d.filter(|&d| d > limit).map(|d| (i, d))).collect()
}
