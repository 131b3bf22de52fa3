//! Checks on how the run went, so that a run which stalls does not end silently
//! with δ "n/a" and exit 0: one that encloses but never estimates, or gives an s to
//! too few of the samples its robots offer after enclosure, says so. So does one
//! whose robots lose their even spacing for long (a boundary grown too long or too
//! folded for the fleet, or a robot that cannot keep its place), which leaves parts
//! of the boundary unsampled: a sign the fleet itself can see, unlike δ.

use std::path::Path;

/// Below this share of the samples due after enclosure getting an s, the run warns.
/// Every sample offered then should be labelled in its own period, so a healthy run
/// is at 100%; the margin leaves room for a robot that loses and regains its label.
pub const MIN_LABELLED_SHARE: f64 = 0.9;

/// A robot's distribution error |ε| (eq. 20) above this share of the mean spacing
/// ℓ/n counts as the spacing lost.
pub const SPACING_LOST_SHARE: f64 = 1.0;
/// Spacing lost for this long (s) is reported. Healthy shipped runs lose it for at
/// most 11 s, right after enclosure; failing ones (`advected-dye` seeds 2 and 5 run
/// to 900 s) for over 270 s.
pub const SPACING_LOST_S: f64 = 60.0;

/// With carried labels, a run whose fitted current at the boats was within twice its
/// own uncertainty for more than this share of the sample periods warns: its paths
/// were carried by the meters' noise.
pub const WEAK_CURRENT_SHARE: f64 = 0.5;

/// With carried labels: how strong the fitted current was at the boats, period by
/// period, against its own uncertainty.
#[derive(Debug, Default, Clone, Copy)]
pub struct CurrentWatch {
    periods: usize,
    weak: usize,
    speed: f64,
    uncertainty: f64,
}

impl CurrentWatch {
    /// One period's mean fitted speed at the boats and the fit's uncertainty, m/s.
    pub fn observe(&mut self, speed: f64, uncertainty: f64) {
        self.periods += 1;
        self.weak += usize::from(speed < 2.0 * uncertainty);
        self.speed += speed;
        self.uncertainty += uncertainty;
    }

    /// (share of weak periods, mean speed, mean uncertainty), once a period is seen.
    pub fn weak(&self) -> Option<(f64, f64, f64)> {
        let n = self.periods as f64;
        (self.periods > 0).then(|| (self.weak as f64 / n, self.speed / n, self.uncertainty / n))
    }
}

/// A change [`SpacingWatch::observe`] reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpacingChange {
    /// Lost since `since` s, for [`SPACING_LOST_S`] now; the worst |ε| / (ℓ/n) so far.
    Lost { since: f64, worst: f64 },
    /// Kept again, after a reported loss.
    Regained,
}

/// Watches the robots' spacing tick by tick for spells of it lost.
#[derive(Debug, Default, Clone)]
pub struct SpacingWatch {
    since: Option<f64>,
    worst: f64,
    reported: bool,
    /// Start of the first reported spell, and the seconds of all reported spells.
    first: Option<f64>,
    lost_s: f64,
    last_t: Option<f64>,
}

impl SpacingWatch {
    /// Tick `t`'s distribution errors (eq. 20) and the mean spacing ℓ/n, m.
    pub fn observe(&mut self, t: f64, errors: &[f64], mean_spacing: f64) -> Option<SpacingChange> {
        let share = errors.iter().fold(0.0f64, |m, e| m.max(e.abs())) / mean_spacing;
        let step = self.last_t.map_or(0.0, |last| t - last);
        self.last_t = Some(t);
        if share.is_nan() || share <= SPACING_LOST_SHARE {
            self.since = None;
            self.worst = 0.0;
            return std::mem::take(&mut self.reported).then_some(SpacingChange::Regained);
        }
        let since = *self.since.get_or_insert(t);
        self.worst = self.worst.max(share);
        if self.reported {
            self.lost_s += step;
            return None;
        }
        if t - since < SPACING_LOST_S {
            return None;
        }
        self.reported = true;
        self.first.get_or_insert(since);
        self.lost_s += t - since;
        Some(SpacingChange::Lost { since, worst: self.worst })
    }

    /// The first reported spell's start and the seconds of all of them, if any.
    pub fn lost(&self) -> Option<(f64, f64)> {
        self.first.map(|first| (first, self.lost_s))
    }
}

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
    /// From [`SpacingWatch::lost`], and the robots left.
    pub spacing_lost: Option<(f64, f64)>,
    pub robots: usize,
    /// From [`CurrentWatch::weak`], with carried labels.
    pub weak_current: Option<(f64, f64, f64)>,
    /// δ means of the full model's estimate and of the polygon baseline, over the
    /// ticks where both were scored.
    pub against_baseline: Option<(f64, f64)>,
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
        if let Some((from, seconds)) = self.spacing_lost {
            out.push(format!(
                "{file}: the robots lost their even spacing (a distribution error ε over the mean spacing \
                 ℓ/n) for {seconds:.0} s from {from:.1} s, so parts of the boundary went unsampled and the \
                 estimate there rests on old samples (a boundary too long or too folded for {} robots, or a \
                 robot that cannot keep its place; more robots or a higher fleet.speed help)",
                self.robots
            ));
        }
        if let Some((estimate, baseline)) = self.against_baseline.filter(|(e, b)| e > b) {
            out.push(format!(
                "{file}: the estimate's δ mean ({:.2}%) is above the polygon baseline's ({:.2}%) on the same \
                 ticks: the curve model does worse here than joining the newest samples; a window that spans \
                 less time (estimator.window = {} samples, {:.1} s of each robot's sampling) or fewer terms \
                 (estimator.fourier, estimator.poly) may fit better",
                100.0 * estimate,
                100.0 * baseline,
                self.window,
                self.window_s
            ));
        }
        if let Some((share, speed, uncertainty)) = self.weak_current.filter(|w| w.0 > WEAK_CURRENT_SHARE) {
            out.push(format!(
                "{file}: sampling.labels: in {:.0}% of the sample periods the fitted current at the boats \
                 ({speed:.3} m/s on average) was within twice its own uncertainty ({uncertainty:.3} m/s), so the \
                 paths were carried mostly by the current meters' noise; where the water barely moves, the \
                 ring's labels (\"ring\") do better",
                100.0 * share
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
            spacing_lost: None,
            robots: 3,
            weak_current: None,
            against_baseline: Some((0.013, 0.073)),
        }
    }

    #[test]
    fn an_estimate_worse_than_the_baseline_is_reported() {
        let worse = Health { against_baseline: Some((0.0237, 0.0213)), ..health(1000, 1000, 10) };
        let w = worse.warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].contains("δ mean (2.37%) is above the polygon baseline's (2.13%)"), "{w:?}");
        assert!(w[0].contains("estimator.window = 399 samples, 66.5 s"), "{w:?}");
    }

    #[test]
    fn a_healthy_run_has_no_warnings() {
        assert!(health(1000, 1000, 10).warnings().is_empty());
        assert!(health(1000, 900, 10).warnings().is_empty());
        let never = Health { enclosed_at: None, ..health(0, 0, 0) };
        assert!(never.warnings().is_empty(), "not enclosed: nothing was due");
    }

    #[test]
    fn spacing_lost_for_long_is_reported_once_and_its_end_too() {
        let mut watch = SpacingWatch::default();
        let tick = |w: &mut SpacingWatch, t: f64, share: f64| w.observe(t, &[share * 10.0, -1.0, 0.5], 10.0);
        // Lost for 20 s after enclosure: too short to report.
        for k in 0..=40 {
            assert_eq!(tick(&mut watch, 10.0 + 0.5 * k as f64, 3.0), None);
        }
        assert_eq!(tick(&mut watch, 30.5, 0.2), None);
        assert_eq!(watch.lost(), None);
        // Lost from 100 s: reported at 160 s, once, with the worst share.
        let mut changes = Vec::new();
        for k in 0..=200 {
            let t = 100.0 + 0.5 * k as f64;
            let share = if t < 150.0 { 1.5 } else { 2.5 };
            changes.extend(tick(&mut watch, t, share).map(|c| (t, c)));
        }
        assert_eq!(changes, vec![(160.0, SpacingChange::Lost { since: 100.0, worst: 2.5 })]);
        assert_eq!(tick(&mut watch, 200.5, 0.9), Some(SpacingChange::Regained));
        assert_eq!(watch.lost(), Some((100.0, 100.0)));
        // At the share itself it is kept.
        assert_eq!(tick(&mut watch, 201.0, 1.0), None);
        let h = Health { spacing_lost: watch.lost(), ..health(1000, 1000, 10) };
        assert_eq!(
            h.warnings(),
            vec![
                "s.toml: the robots lost their even spacing (a distribution error ε over the mean spacing ℓ/n) \
                 for 100 s from 100.0 s, so parts of the boundary went unsampled and the estimate there rests \
                 on old samples (a boundary too long or too folded for 3 robots, or a robot that cannot keep \
                 its place; more robots or a higher fleet.speed help)"
            ]
        );
    }

    #[test]
    fn a_current_within_its_own_noise_is_warned_of() {
        let mut watch = CurrentWatch::default();
        assert_eq!(watch.weak(), None);
        // Two periods of 0.010 m/s against 0.008 (weak), one of 0.1 against 0.01.
        watch.observe(0.010, 0.008);
        watch.observe(0.010, 0.008);
        watch.observe(0.1, 0.01);
        let (share, speed, uncertainty) = watch.weak().unwrap();
        assert!((share - 2.0 / 3.0).abs() < 1e-12 && (speed - 0.04).abs() < 1e-12);
        assert!((uncertainty - 0.026 / 3.0).abs() < 1e-12);
        let h = Health { weak_current: watch.weak(), ..health(1000, 1000, 10) };
        assert_eq!(
            h.warnings(),
            vec![
                "s.toml: sampling.labels: in 67% of the sample periods the fitted current at the boats (0.040 m/s \
                 on average) was within twice its own uncertainty (0.009 m/s), so the paths were carried mostly by \
                 the current meters' noise; where the water barely moves, the ring's labels (\"ring\") do better"
            ]
        );
        // A strong current, most of the time: no warning.
        watch.observe(0.1, 0.01);
        watch.observe(0.1, 0.01);
        assert!(Health { weak_current: watch.weak(), ..health(1000, 1000, 10) }.warnings().is_empty());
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
