//! The end-of-run summary: JSON for `--summary`, and the same figures on stdout.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::metrics::stats::StatsSummary;

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Summary {
    pub scenario: String,
    pub robots: usize,
    pub seed: u64,
    pub mode: String,
    /// Simulated seconds actually run (less than asked if stopped early).
    pub duration_s: f64,
    pub wall_s: f64,
    pub realtime_factor: f64,
    pub enclosed_at_s: Option<f64>,
    /// Per boat, when its dye sensor first saw both sides of the edge (kinematic
    /// robots start on it: 0).
    pub acquired_at_s: Vec<Option<f64>>,
    /// Samples given a curve parameter and passed to the estimator.
    pub samples: usize,
    pub ring_messages: u64,
    pub ring_bytes: u64,
    pub ring_resent: u64,
    /// Messages given up after `[network] max_resends` lost copies.
    pub ring_dropped: u64,
    /// The most bytes one link (one direction between two neighbours) carried in
    /// one second of simulated time.
    pub ring_bytes_per_s: f64,
    /// Per tick with an estimate, the seconds since the fusion pass behind it set
    /// off (0 on the ideal network).
    pub estimate_age_s: StatsSummary,
    /// Fusion passes that a dropped message stopped, and samples lost with their label token.
    pub fusion_passes_lost: u64,
    pub labels_lost: usize,
    /// δ of the estimate (eq. 19), at the recording rate, from the first tick at which
    /// every robot's window is full (after enclosure): the full model.
    pub delta: StatsSummary,
    /// δ of the estimates before that, made at a lowered time degree.
    pub early_delta: StatsSummary,
    /// δ of the forecast made `forecast_horizon_s` earlier, against the truth now.
    pub forecast_delta: StatsSummary,
    /// δ of the estimate made `forecast_horizon_s` earlier, held: the trivial
    /// forecast, scored at the same ticks as `forecast_delta`.
    pub persistence_delta: StatsSummary,
    /// 1 − forecast δ mean / persistence δ mean (Murphy's skill score; > 0 beats persistence).
    pub forecast_skill: Option<f64>,
    pub baseline_delta: StatsSummary,
    /// Per tick, the share of the estimate's band points within 2σ of the truth.
    pub band_coverage: StatsSummary,
    /// The same for the forecast's band, against the truth at the forecast time.
    pub forecast_band_coverage: StatsSummary,
    /// When the first estimate was made, and when the full model took over.
    pub first_estimate_at_s: Option<f64>,
    pub full_model_at_s: Option<f64>,
    /// The period the fit's time terms oscillate with at the end (`time_basis =
    /// "oscillation"`), s; `None` while they are the polynomial.
    pub oscillation_period_s: Option<f64>,
    /// `[estimator] forecast_model`.
    pub forecast_model: String,
    /// Share of the scored forecasts each method made ("persistence", "motion",
    /// "kalman", "polynomial", "oscillation", "advection"): what the model's check chose, or what it
    /// fell back to.
    pub forecast_methods: BTreeMap<String, f64>,
    /// Per tick, the mean over active boats of |distance to the true boundary|, m.
    pub tracking_error_m: StatsSummary,
    /// Per tick, the mean over robots of |ε_i| (eq. 20), m.
    pub distribution_error: StatsSummary,
    pub forecast_horizon_s: f64,
    pub active_robots: usize,
    pub stopped_early: bool,
    /// Share of the samples offered after enclosure that got a curve parameter s
    /// (null if never enclosed). Near 1 in a healthy run; the run warns below
    /// `simulation::health::MIN_LABELLED_SHARE`.
    pub labelled_share: Option<f64>,
    /// Per tick after enclosure, the latest samples' mean distance to the true
    /// boundary, m (a diagnostic: the fleet cannot see it).
    pub sample_offset_m: StatsSummary,
    /// … and the RMS error of their labels s against their true arc-length
    /// position, as arc length, m (the labels' drifting origin taken out).
    pub label_error_m: StatsSummary,
    /// The warnings the run printed on stderr: advice about the scenario, and
    /// labelling or estimation that stalled.
    pub warnings: Vec<String>,
}

impl Summary {
    /// The JSON that `run --summary` writes (pretty, with a final newline); Python's
    /// `summary` dicts are parsed from it, so both carry the same numbers.
    pub fn to_json(&self) -> serde_json::Result<String> {
        Ok(serde_json::to_string_pretty(self)? + "\n")
    }

    /// Human-readable lines for stdout.
    pub fn to_text(&self) -> String {
        let f = |s: &StatsSummary, scale: f64, unit: &str| match (s.mean, s.max, s.last) {
            (Some(m), Some(x), Some(l)) => {
                format!(
                    "mean {:.3}{unit}  max {:.3}{unit}  final {:.3}{unit}",
                    m * scale,
                    x * scale,
                    l * scale
                )
            }
            _ => "n/a".to_string(),
        };
        let mut out = String::new();
        out.push_str(&format!(
            "{}: {} robots ({}), seed {}, {:.1} s simulated in {:.2} s ({:.0}x real time){}\n",
            self.scenario,
            self.robots,
            self.mode,
            self.seed,
            self.duration_s,
            self.wall_s,
            self.realtime_factor,
            if self.stopped_early { ", stopped early" } else { "" }
        ));
        out.push_str(&format!(
            "  enclosed at      {}\n",
            self.enclosed_at_s.map_or("never".to_string(), |t| format!("{t:.1} s"))
        ));
        let acquired: Vec<String> =
            self.acquired_at_s.iter().map(|t| t.map_or("never".to_string(), |t| format!("{t:.1}"))).collect();
        out.push_str(&format!("  acquired at      {} s\n", acquired.join(", ")));
        out.push_str(&format!(
            "  samples          {}   ring: {} messages, {} bytes, {} resent\n",
            self.samples, self.ring_messages, self.ring_bytes, self.ring_resent
        ));
        out.push_str(&format!(
            "  ring links       peak {:.0} bytes/s on one link, {} dropped, {} fusion passes and {} labels lost\n",
            self.ring_bytes_per_s, self.ring_dropped, self.fusion_passes_lost, self.labels_lost
        ));
        out.push_str(&format!("  estimate age     {}\n", f(&self.estimate_age_s, 1.0, " s")));
        let at = |t: Option<f64>| t.map_or("never".to_string(), |t| format!("{t:.1} s"));
        out.push_str(&format!(
            "  first estimate   {}   full model from {}\n",
            at(self.first_estimate_at_s),
            at(self.full_model_at_s)
        ));
        if let Some(period) = self.oscillation_period_s {
            out.push_str(&format!("  time terms       oscillate, period {period:.0} s (learned)\n"));
        }
        out.push_str(&format!("  delta            {}\n", f(&self.delta, 100.0, "%")));
        out.push_str(&format!("  early delta      {}\n", f(&self.early_delta, 100.0, "%")));
        out.push_str(&format!(
            "  forecast delta   {}   (horizon {:.0} s, {})\n",
            f(&self.forecast_delta, 100.0, "%"),
            self.forecast_horizon_s,
            self.forecast_model
        ));
        if !self.forecast_methods.is_empty() {
            let mut shares: Vec<(&String, &f64)> = self.forecast_methods.iter().collect();
            shares.sort_by(|a, b| b.1.total_cmp(a.1).then(a.0.cmp(b.0)));
            let by: Vec<String> = shares.iter().map(|(m, x)| format!("{m} {:.1}%", 100.0 * **x)).collect();
            out.push_str(&format!("  forecast by      {}\n", by.join(", ")));
        }
        out.push_str(&format!("  persistence      {}\n", f(&self.persistence_delta, 100.0, "%")));
        if let Some(skill) = self.forecast_skill {
            out.push_str(&format!("  forecast skill   {skill:.3}   (1 - forecast / persistence)\n"));
        }
        out.push_str(&format!("  baseline delta   {}\n", f(&self.baseline_delta, 100.0, "%")));
        out.push_str(&format!("  band coverage    {}\n", f(&self.band_coverage, 100.0, "%")));
        out.push_str(&format!("  forecast band    {}\n", f(&self.forecast_band_coverage, 100.0, "%")));
        out.push_str(&format!("  tracking error   {}\n", f(&self.tracking_error_m, 1.0, " m")));
        out.push_str(&format!("  distribution err {}\n", f(&self.distribution_error, 1.0, " m")));
        out.push_str(&format!("  sample offset    {}\n", f(&self.sample_offset_m, 1.0, " m")));
        out.push_str(&format!("  label error      {}\n", f(&self.label_error_m, 1.0, " m")));
        if let Some(share) = self.labelled_share {
            out.push_str(&format!(
                "  labelled         {:.1}% of the samples due after enclosure\n",
                100.0 * share
            ));
        }
        out
    }
}
