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
//! the full model's fits only: the early fits of lowered degree lag the boundary.
//!
//! On `paper-analytic-boats` (seeds 0–5) δ mean falls by 0.7–1.6 points, 8.05 →
//! 6.85 % on the shipped seed (README, "The time terms").
//!
//! ω is one number for the whole fleet, like the time scaling, so the windows'
//! pairs still sum; it would ride on the fusion token.

use std::collections::VecDeque;

use super::dynamics::{self, Coefficients, in_standard_phase};

/// History of fits searched, in window spans.
pub const HISTORY_SPANS: f64 = 3.0;
/// Least history before the first search, in window spans. On paper-analytic-boats
/// (a 200-s span, a 419-s period) 0.5 / 0.75 / 1 / 1.25 / 1.5 spans gave δ means of
/// 11.6 / 7.17 / 6.85 / 6.99 / 6.95 %: half a span finds too short a period.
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

    /// The ω in use, rad/s (`None`: the polynomial).
    pub fn omega(&self) -> Option<f64> {
        self.omega
    }

    /// Record tick `tick`'s fit, the curve's coefficients `b` at its time, and
    /// search when due. Returns the new ω when the time terms should change to it.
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
}
