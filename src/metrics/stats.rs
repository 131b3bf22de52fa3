//! Mean, max and final of a series, as the summary reports them.

use serde::Serialize;

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct StatsSummary {
    pub mean: Option<f64>,
    pub max: Option<f64>,
    #[serde(rename = "final")]
    pub last: Option<f64>,
}

#[derive(Debug, Clone, Default)]
pub struct RunningStats {
    sum: f64,
    count: usize,
    max: f64,
    last: Option<f64>,
}

impl RunningStats {
    /// Add a value; NaN and infinities are ignored.
    pub fn push(&mut self, x: f64) {
        if !x.is_finite() {
            return;
        }
        self.max = if self.count == 0 { x } else { self.max.max(x) };
        self.sum += x;
        self.count += 1;
        self.last = Some(x);
    }

    pub fn count(&self) -> usize {
        self.count
    }

    pub fn summary(&self) -> StatsSummary {
        if self.count == 0 {
            return StatsSummary::default();
        }
        StatsSummary { mean: Some(self.sum / self.count as f64), max: Some(self.max), last: self.last }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_max_final() {
        let mut s = RunningStats::default();
        for x in [1.0, 3.0, f64::NAN, 2.0] {
            s.push(x);
        }
        assert_eq!(s.summary(), StatsSummary { mean: Some(2.0), max: Some(3.0), last: Some(2.0) });
    }
}
