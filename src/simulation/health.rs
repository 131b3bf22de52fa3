//! Checks on how the run went, so that a run which stalls does not end silently
//! with δ "n/a" and exit 0: one that encloses but never estimates, or gives an s to
//! too few of the samples its robots offer after enclosure, says so.

use std::path::Path;

/// Below this share of the samples due after enclosure getting an s, the run warns.
/// Every sample offered then should be labelled in its own period, so a healthy run
/// is at 100%; the margin leaves room for a robot that loses and regains its label.
pub const MIN_LABELLED_SHARE: f64 = 0.9;

/// What the checks look at, at the end of the run (or so far).
pub struct Health<'a> {
    pub source: &'a Path,
    /// Simulated time now, s.
    pub t: f64,
    pub enclosed_at: Option<f64>,
    /// Samples offered by ring members in the periods after enclosure, and labelled.
    pub due: usize,
    pub labelled: usize,
    /// Ticks at which an estimate (early or full model) was made and scored.
    pub estimates: usize,
    /// `[estimator] window` (the fleet's k samples) and the time its share of
    /// samples takes each robot, s.
    pub window: usize,
    pub window_s: f64,
}

impl Health<'_> {
    /// Share of the samples due after enclosure that got an s (None before any is due).
    pub fn labelled_share(&self) -> Option<f64> {
        (self.due > 0).then(|| self.labelled as f64 / self.due as f64)
    }

    /// One line per problem, naming the scenario file.
    pub fn warnings(&self) -> Vec<String> {
        let Some(enclosed) = self.enclosed_at else { return Vec::new() };
        let file = self.source.display();
        let mut out = Vec::new();
        if let Some(share) = self.labelled_share().filter(|&s| s < MIN_LABELLED_SHARE) {
            out.push(format!(
                "{file}: only {:.1}% of the {} samples due after enclosure (at {enclosed:.1} s) got a curve \
                 parameter s; at least {:.0}% should (labelled_share in the summary)",
                100.0 * share,
                self.due,
                100.0 * MIN_LABELLED_SHARE
            ));
        }
        if self.estimates == 0 {
            out.push(format!(
                "{file}: the boundary was enclosed at {enclosed:.1} s but no estimate was made in the {:.1} s \
                 after (estimator.window = {} samples, {:.1} s of sampling)",
                self.t - enclosed,
                self.window,
                self.window_s
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn health(due: usize, labelled: usize, estimates: usize) -> Health<'static> {
        Health {
            source: Path::new("s.toml"),
            t: 400.0,
            enclosed_at: Some(154.0),
            due,
            labelled,
            estimates,
            window: 399,
            window_s: 66.5,
        }
    }

    #[test]
    fn a_healthy_run_has_no_warnings() {
        assert!(health(1000, 1000, 10).warnings().is_empty());
        assert!(health(1000, 900, 10).warnings().is_empty());
        let never = Health { enclosed_at: None, ..health(0, 0, 0) };
        assert!(never.warnings().is_empty(), "not enclosed: nothing was due");
    }

    #[test]
    fn a_stalled_run_says_so() {
        let h = health(49_200, 946, 0);
        assert_eq!(h.labelled_share(), Some(946.0 / 49_200.0));
        let w = h.warnings();
        assert_eq!(w.len(), 2, "{w:?}");
        assert_eq!(
            w[0],
            "s.toml: only 1.9% of the 49200 samples due after enclosure (at 154.0 s) got a curve parameter s; \
             at least 90% should (labelled_share in the summary)"
        );
        assert_eq!(
            w[1],
            "s.toml: the boundary was enclosed at 154.0 s but no estimate was made in the 246.0 s after \
             (estimator.window = 399 samples, 66.5 s of sampling)"
        );
    }
}
