//! Stage: what ground truth says of the samples, for diagnosis. Each labelled
//! sample's distance to the true boundary, and how far its label s is from its
//! true arc-length position (measured from the true polygon's first vertex; the
//! fleet's own origin differs by an offset that drifts, which is tracked and taken
//! out). With `[sampling] labels = "truth"` the label is replaced by the true one:
//! a diagnostic that switches label errors off, which no real fleet could do.

use crate::estimation::Sample;
use crate::geometry::{ArcLengths, DVec2, wrap_unit};
use crate::scenario::LabelSource;

/// Weight of each sample in the running origin offset between the labels and the truth.
const ORIGIN_WEIGHT: f64 = 0.02;

/// The last sample period's figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleErrors {
    /// Mean distance of the period's samples to the true boundary, m.
    pub offset_m: f64,
    /// RMS of their label error, as arc length, m.
    pub label_error_m: f64,
}

pub struct SampleTruthStage {
    labels: LabelSource,
    /// Only samples taken in the period are scored, against the boundary at its end;
    /// older ones (the path before the enclosure, labelled all at once, or a label
    /// that waited a period) were taken where the truth is not at hand.
    period: f64,
    /// Running circular mean of (label − true s).
    origin: Option<f64>,
    last: Option<SampleErrors>,
}

impl SampleTruthStage {
    pub fn new(labels: LabelSource, sample_period: f64) -> Self {
        Self { labels, period: sample_period, origin: None, last: None }
    }

    /// Score this period's labelled samples against `truth`, the boundary at `t`
    /// (and, with true labels, relabel them).
    pub fn inspect(&mut self, t: f64, truth: &[DVec2], labelled: &mut [(usize, Sample)]) {
        if labelled.is_empty() {
            return;
        }
        let arcs = ArcLengths::new(truth);
        let length = arcs.perimeter();
        let (mut offset, mut label_sq, mut n) = (0.0, 0.0, 0usize);
        for (_, s) in labelled.iter_mut() {
            let (true_s, distance) = arcs.fraction(s.p);
            if self.labels == LabelSource::Truth {
                // Keep the lap count, so that s still increases across laps.
                s.s += wrap_unit(true_s - s.s);
            }
            if s.t <= t - self.period + 1e-9 {
                continue;
            }
            n += 1;
            offset += distance;
            let e = wrap_unit(s.s - true_s);
            let origin = *self.origin.get_or_insert(e);
            let err = wrap_unit(e - origin);
            self.origin = Some(origin + ORIGIN_WEIGHT * err);
            label_sq += (err * length).powi(2);
        }
        if n > 0 {
            let n = n as f64;
            self.last = Some(SampleErrors { offset_m: offset / n, label_error_m: (label_sq / n).sqrt() });
        }
    }

    pub fn last(&self) -> Option<SampleErrors> {
        self.last
    }
}
