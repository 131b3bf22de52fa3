//! The frequency of a breathing boundary, learned from the fleet's own fits, for
//! the fit's time terms (`[estimator] time_basis = "oscillation"`, see `basis`).
//!
//! A quadratic in time follows a boundary that breathes (a tide, the paper's
//! Sec. 6.1 boundary) over a short part of its period only, and worst at the
//! window's newest end, where the estimate is read. Over a history of fits a few
//! windows long, the curve's Fourier coefficients trace the breathing, and its
//! frequency is found there as the learned motion finds it
//! ([`dynamics::oscillation_frequency`]): a trend and one oscillation that all
//! coefficients share, ω from a grid by the pooled residual, against the trend
//! alone by the final prediction error. Until the history is long enough, or while
//! the trend wins, the time terms stay the paper's polynomial. The caller gives it
//! the full model's fits only, each read at its samples' weighted mean time, where
//! it is surest of the curve: read at the newest end, where it extrapolates, its
//! errors read as motion (on `paper-analytic-boats` the first four periods found
//! were each the grid's longest, twice the history).
//!
//! ω is one number for the whole fleet, like the time scaling, so the windows'
//! pairs still sum; it would ride on the fusion token.
//!
//! A period seen over less than a period of history can be wrong, and a boundary
//! that does not breathe can still show one (a growing or stretching patch). So the
//! oscillation does not replace the polynomial on the search's word alone: the two
//! time terms are both kept, over the same samples ([`RivalTerms`]), and each new
//! sample is first scored against both fits, as they stood before it came. The
//! estimate changes to the rival's terms once the rival has predicted the samples
//! since it started plainly better (a paired test, [`LEAD_Z`]); then the other
//! terms become the rival, and the scoring starts again.
//!
//! On `paper-analytic-boats` (seeds 0–5) δ mean falls by 0.9–1.7 points, 8.05 →
//! 6.91 % on the shipped seed; of the shipped scenarios that do not breathe, two
//! keep the polynomial throughout, and the growing recorded dye takes a slow
//! oscillation that loses it nothing (README, "The time terms").

use std::collections::VecDeque;

use super::dynamics::{self, Coefficients, in_standard_phase};
use super::fusion::FleetEstimator;
use super::{CurveFit, Sample};

/// History of fits searched, in window spans.
pub const HISTORY_SPANS: f64 = 3.0;
/// Least history before the first search, in window spans. On paper-analytic-boats
/// (a 200-s span, a 419-s period), with the oscillation adopted at once (no rival),
/// 0.5 / 0.75 / 1 / 1.25 / 1.5 spans gave δ means of 11.6 / 7.17 / 6.85 / 6.99 /
/// 6.95 %: half a span finds too short a period.
pub const MIN_HISTORY_SPANS: f64 = 1.0;
/// Time between two searches, in window spans.
const SEARCH_EVERY_SPANS: f64 = 0.1;
/// A new ω replaces the one in use only if it differs by more than this share:
/// each change rebuilds every window's pair.
const CHANGE: f64 = 0.05;
/// An oscillation is taken only if it leaves at most this share of the trend's
/// residual: the best of the grid's frequencies always fits a little of the fits'
/// jitter, and a change of the time terms wants a breathing that is plain to see.
const MAX_RESIDUAL_SHARE: f64 = 0.5;
/// The frequency grid's unit, in window spans (shortest period: two units).
const UNIT_SPANS: f64 = 0.1;

/// Samples scored against both fits before the rival may take over.
const MIN_SCORED: usize = 100;
/// How plain the rival's lead must be: its mean lead in squared error over the
/// scored samples, in standard errors of that mean (the Diebold–Mariano test; the
/// two fits' errors on one sample share its noise, so the paired lead is sharp).
/// With time_basis = "oscillation" on every shipped scenario (README, "The time
/// terms"), 3 keeps the polynomial on the three that do not breathe; 2 lets a
/// 281-s oscillation take `recorded-dye`; a running mean-square error without the
/// test let one take `advected-dye` for 50 s (δ 3.97 → 4.26 %).
const LEAD_Z: f64 = 3.0;
/// A new ω from the search keeps the rival's scores while it is within this share
/// of the ω they started at: the search refines ω as the history grows, and on
/// `paper-analytic-boats` ω fixed by hand within 20 % of the truth cost at most
/// 0.6 points of δ. Restarting the scoring at every refinement threw the evidence
/// away: the shipped run's rival was restarted four times, 60 samples in each time
/// (README, "The time terms").
const RETUNE_KEEPS_SCORES: f64 = 0.2;

pub struct OscillationLearner {
    /// Seconds a tick, and ticks of the history, its least, between searches
    /// and in the grid's unit.
    tick_period: f64,
    history_ticks: usize,
    min_ticks: usize,
    search_ticks: usize,
    unit_ticks: usize,
    history: VecDeque<(usize, Coefficients)>,
    last_search: Option<usize>,
    omega: Option<f64>,
}

impl OscillationLearner {
    /// For fits over windows of `span` seconds, made every `tick_period` seconds.
    pub fn new(span: f64, tick_period: f64) -> Self {
        let ticks = |spans: f64| ((spans * span / tick_period).round() as usize).max(1);
        Self {
            tick_period,
            history_ticks: ticks(HISTORY_SPANS),
            min_ticks: ticks(MIN_HISTORY_SPANS),
            search_ticks: ticks(SEARCH_EVERY_SPANS),
            unit_ticks: ticks(UNIT_SPANS),
            history: VecDeque::new(),
            last_search: None,
            omega: None,
        }
    }

    /// The ω the last search found, rad/s (`None`: no breathing seen). Whether the
    /// estimate uses it is for [`RivalTerms`] to show.
    pub fn omega(&self) -> Option<f64> {
        self.omega
    }

    /// Record tick `tick`'s fit, the curve's coefficients `b` at its time, and
    /// search when due. Returns the ω found when it differs from the last one
    /// (`Some(None)`: the breathing is no longer seen).
    pub fn observe(&mut self, tick: usize, b: &[[f64; 2]]) -> Option<Option<f64>> {
        self.history.push_back((tick, in_standard_phase(b)));
        let oldest = tick.saturating_sub(self.history_ticks);
        while self.history.front().is_some_and(|h| h.0 < oldest) {
            self.history.pop_front();
        }
        let first = self.history.front().map_or(tick, |h| h.0);
        let due = self.last_search.is_none_or(|last| tick >= last + self.search_ticks);
        if tick - first < self.min_ticks || !due {
            return None;
        }
        self.last_search = Some(tick);
        let found = dynamics::oscillation_frequency(&self.history, tick, self.unit_ticks)
            .filter(|(_, share)| *share <= MAX_RESIDUAL_SHARE)
            .map(|(w, _)| w / (self.unit_ticks as f64 * self.tick_period));
        let changed = match (self.omega, found) {
            (Some(old), Some(new)) => (new - old).abs() > CHANGE * old,
            (old, new) => old.is_some() != new.is_some(),
        };
        changed.then(|| {
            self.omega = found;
            found
        })
    }
}

/// The time terms the estimate does not use, kept over the same samples, and how
/// both have predicted the samples they had not yet seen.
pub struct RivalTerms {
    windows: FleetEstimator,
    fit: Option<CurveFit>,
    /// Over the samples scored since the rival started: Σ e², Σ r² and Σ (e² − r²)²
    /// of the estimate's and the rival's normal residuals.
    sums: [f64; 3],
    scored: usize,
    /// The ω the rival had when its scoring started.
    scored_from: Option<f64>,
}

impl RivalTerms {
    /// The rival of `estimate`'s time terms, oscillating at `omega` (`None`: the
    /// polynomial), with the samples its windows hold now (their pairs rebuilt in
    /// the rival's terms).
    pub fn new(estimate: &FleetEstimator, omega: Option<f64>) -> Self {
        let mut windows = estimate.clone();
        windows.set_oscillation(omega);
        Self { windows, fit: None, sums: [0.0; 3], scored: 0, scored_from: omega }
    }

    /// The ω the rival's terms oscillate at.
    pub fn omega(&self) -> Option<f64> {
        self.windows.basis().oscillation
    }

    /// Score `samples`, not yet added, against the estimate's fit and the rival's
    /// (the last tick's), then add them to the rival's windows.
    pub fn ingest(&mut self, estimate: Option<&CurveFit>, samples: &[(usize, Sample)]) {
        if let (Some(e), Some(r)) = (estimate, &self.fit) {
            let points = samples.iter().map(|(_, s)| s);
            for ((_, a), (_, b)) in
                e.normal_residuals(points.clone()).into_iter().zip(r.normal_residuals(points))
            {
                let (ea, rb) = (a * a, b * b);
                self.sums[0] += ea;
                self.sums[1] += rb;
                self.sums[2] += (ea - rb) * (ea - rb);
                self.scored += 1;
            }
        }
        for (robot, s) in samples {
            self.windows.add_sample(*robot, *s);
        }
    }

    /// The rival's fit at `t` over `members`' windows (`None` if it cannot be made).
    pub fn refit(&mut self, t: f64, members: &[usize]) {
        self.fit = self.windows.pooled_fit(t, members).ok();
    }

    /// Whether the rival has predicted the new samples plainly better.
    pub fn wins(&self) -> bool {
        let n = self.scored as f64;
        if self.scored < MIN_SCORED {
            return false;
        }
        let [e, r, dd] = self.sums;
        let lead = (e - r) / n;
        let spread = (dd / n - lead * lead).max(0.0).sqrt();
        lead > LEAD_Z * spread / n.sqrt()
    }

    /// The rival's terms oscillate at `omega` from now on, a new ω from the search.
    /// The rival is the learned oscillation, its ω refined as it goes, so its scores
    /// stand while ω stays within [`RETUNE_KEEPS_SCORES`] of where they started.
    pub fn retune(&mut self, omega: Option<f64>) {
        let refined = matches!((omega, self.scored_from),
            (Some(new), Some(from)) if (new / from - 1.0).abs() <= RETUNE_KEEPS_SCORES);
        if refined { self.set_terms(omega) } else { self.restart(omega) }
    }

    /// The rival's terms are `omega`'s (`None`: the polynomial) from now on, and
    /// the scoring starts again: the estimate's terms, when the two change places.
    pub fn restart(&mut self, omega: Option<f64>) {
        self.set_terms(omega);
        self.sums = [0.0; 3];
        self.scored = 0;
        self.scored_from = omega;
    }

    /// The windows' pairs rebuilt in `omega`'s terms; the fit waits for the next tick.
    fn set_terms(&mut self, omega: Option<f64>) {
        self.windows.set_oscillation(omega);
        self.fit = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A few centimetres of the fits' jitter, the same every run (splitmix64).
    fn jitter(tick: usize) -> f64 {
        let mut x = (tick as u64).wrapping_add(0x9e37_79b9_7f4a_7c15);
        x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        x ^= x >> 31;
        0.05 * ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
    }

    /// Coefficients of an ellipse whose x semi-axis breathes as 20 + 5 sin ωt,
    /// plus a slow drift of its centre and the fits' jitter.
    fn breathing(tick: usize, t: f64, omega: f64) -> Coefficients {
        let mut b = vec![[0.0; 2]; 5];
        b[0] = [0.01 * t + jitter(tick), jitter(tick + 7919)];
        // g = [1, sin, sin 2, cos, cos 2]: x = a cos 2πs, y = 10 sin 2πs.
        b[3][0] = 20.0 + 5.0 * (omega * t).sin();
        b[1][1] = 10.0;
        b
    }

    #[test]
    fn finds_the_breathing_and_not_a_drift() {
        // Windows of 200 s, fits every 0.5 s, a period of 419 s.
        let omega = 0.015;
        let mut learner = OscillationLearner::new(200.0, 0.5);
        let mut changes = Vec::new();
        for tick in 0..1800 {
            let t = tick as f64 * 0.5;
            if let Some(w) = learner.observe(tick, &breathing(tick, t, omega)) {
                changes.push((t, w));
            }
        }
        let (at, first) = changes[0];
        assert!((200.0..250.0).contains(&at), "first change at {at} s");
        let found = learner.omega().expect("an oscillation");
        assert!((found - omega).abs() < 0.05 * omega, "ω = {found}, first {first:?}");

        // A boundary that only drifts and grows keeps the polynomial.
        let mut still = OscillationLearner::new(200.0, 0.5);
        for tick in 0..1800 {
            let t = tick as f64 * 0.5;
            let mut b = breathing(tick, 0.0, omega);
            b[0][0] += 0.02 * t;
            b[3][0] += 0.01 * t;
            assert_eq!(still.observe(tick, &b), None, "t = {t}");
        }
        assert_eq!(still.omega(), None);
    }

    #[test]
    fn a_refined_omega_keeps_the_scores_and_a_new_one_or_a_swap_restarts_them() {
        let estimate = FleetEstimator::new(3, 4, 2, 300, 1.0, 200.0);
        let mut rival = RivalTerms::new(&estimate, Some(0.015));
        let scored = |r: &RivalTerms| (r.scored, r.sums);
        let evidence = (40, [4.0, 2.0, 9.0]);
        (rival.scored, rival.sums) = evidence;
        // 0.0131 is 12.7 % below where the scoring started, 0.0121 19.3 %.
        for omega in [0.0131, 0.0121, 0.0178] {
            rival.retune(Some(omega));
            assert_eq!(rival.omega(), Some(omega));
            assert_eq!(scored(&rival), evidence, "ω = {omega}");
        }
        // 0.0115 is 23 % below 0.015: another oscillation, scored afresh from there.
        rival.retune(Some(0.0115));
        assert_eq!(scored(&rival), (0, [0.0; 3]));
        assert_eq!(rival.scored_from, Some(0.0115));
        (rival.scored, rival.sums) = evidence;
        rival.retune(Some(0.0135));
        assert_eq!(scored(&rival), evidence, "within 20 % of 0.0115");
        // Changing places with the estimate starts the scoring again.
        rival.restart(None);
        assert_eq!((rival.omega(), scored(&rival)), (None, (0, [0.0; 3])));
    }
}
