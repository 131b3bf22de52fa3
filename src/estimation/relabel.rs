//! Labels pulled towards the estimate.
//!
//! The ring's labels measure arc length along the piecewise boundary, which is
//! made of paths swept at different times while the boundary moves, so the s a
//! stretch of boundary gets jitters by a metre or two from one pass to the next
//! (`metrics/label_error`). A fit of jittered labels blurs the curve along itself,
//! which costs most where the boundary is folded. The estimate already holds
//! every earlier pass's labels, averaged: the parameter of its nearest point to a
//! new sample is the label that sample would get if it agreed with them. Moving
//! the ring's label part of the way there (never all of it, so the arc-length
//! labels still anchor the parameterization and it cannot drift) damps the
//! jitter. The search reaches [`REACH`] of a lap either side of the ring's label,
//! so a sample cannot jump to a neighbouring fold.
//!
//! The estimate's parameter is the earlier passes' labels averaged, and those
//! were arc length along the boundary as it was then; where the patch stretches,
//! the parameter lags its arc length now. With an arc-length map of the estimate
//! ([`ArcLengths`] of its curve at equal parameter steps), the pull goes instead to
//! the nearest point's arc-length position along the estimate now, which is what
//! the ring's labels measure, without their jitter. Only a good estimate has an
//! arc length worth that: the caller passes the map only then.

use super::Sample;
use super::curve::CurveFit;
use crate::geometry::ArcLengths;

/// Furthest the nearest point is looked for from the ring's label, in laps.
pub const REACH: f64 = 0.05;

#[derive(Debug, Clone, Copy)]
pub struct Relabel {
    /// Share of the way to the estimate's parameter, in (0, 1].
    weight: f64,
}

impl Relabel {
    pub fn new(weight: f64) -> Self {
        Self { weight }
    }

    /// `sample` with its s moved towards the parameter of `fit`'s nearest point or,
    /// given `along` (the arc lengths of `fit`'s curve at equal parameter steps),
    /// towards that point's arc-length position.
    pub fn apply(&self, fit: &CurveFit, along: Option<&ArcLengths>, sample: Sample) -> Sample {
        let nearest = fit.nearest_parameter(sample.t, sample.p, sample.s, REACH);
        let target = match along {
            // s is unwrapped: the lap is kept, the position within it mapped.
            Some(arcs) => nearest.floor() + arcs.fraction_at(nearest),
            None => nearest,
        };
        Sample { s: sample.s + self.weight * (target - sample.s), ..sample }
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::TAU;

    use super::*;
    use crate::estimation::basis::{Basis, TimeScaling};
    use crate::estimation::batch;
    use crate::geometry::DVec2;

    /// A fit of an ellipse whose samples carry their exact parameter.
    fn ellipse_fit() -> CurveFit {
        let samples: Vec<Sample> = (0..200)
            .map(|k| {
                let (t, s) = (k as f64, k as f64 / 50.0);
                Sample { t, s, p: DVec2::new(10.0 * (TAU * s).cos(), 4.0 * (TAU * s).sin()) }
            })
            .collect();
        let basis = Basis::new(3, 0, TimeScaling::covering(samples.iter().map(|s| s.t)));
        batch::fit(&basis, &samples, None).unwrap()
    }

    #[test]
    fn a_label_is_pulled_to_the_nearest_point_by_its_share() {
        let fit = ellipse_fit();
        // The point at s = 1.1 (a lap on: s is unwrapped), labelled 1.13.
        let s_true: f64 = 1.1;
        let p = DVec2::new(10.0 * (TAU * s_true).cos(), 4.0 * (TAU * s_true).sin());
        let nearest = fit.nearest_parameter(50.0, p, 1.13, REACH);
        assert!((nearest - s_true).abs() < 1e-9, "{nearest}");
        let moved = Relabel::new(0.5).apply(&fit, None, Sample { t: 50.0, s: 1.13, p });
        assert!((moved.s - 1.115).abs() < 1e-9, "{}", moved.s);
        assert_eq!((moved.t, moved.p), (50.0, p));
    }

    #[test]
    fn off_the_curve_the_nearest_point_is_the_foot_of_the_normal() {
        let fit = ellipse_fit();
        // 1 m outside the ellipse along its normal at s = 0.3.
        let s_true: f64 = 0.3;
        let (c, sn) = ((TAU * s_true).cos(), (TAU * s_true).sin());
        let on = DVec2::new(10.0 * c, 4.0 * sn);
        let normal = DVec2::new(4.0 * c, 10.0 * sn).normalize();
        let nearest = fit.nearest_parameter(10.0, on + normal, 0.32, REACH);
        assert!((nearest - s_true).abs() < 1e-7, "{nearest}");
    }

    #[test]
    fn with_an_arc_length_map_the_pull_goes_to_arc_length() {
        // The ellipse's parameter is its angle, not its arc length: the arc-length
        // position of the point at angle 2π·0.1 (a lap on) is integrated here.
        let fit = ellipse_fit();
        let point = |s: f64| DVec2::new(10.0 * (TAU * s).cos(), 4.0 * (TAU * s).sin());
        let steps = 100_000;
        let arc_to = |s: f64| {
            (0..steps)
                .map(|k| {
                    point(s * (k + 1) as f64 / steps as f64).distance(point(s * k as f64 / steps as f64))
                })
                .sum::<f64>()
        };
        let want = 1.0 + arc_to(0.1) / arc_to(1.0);
        let curve = fit.curve(50.0, 4000);
        let arcs = ArcLengths::new(&curve);
        let moved = Relabel::new(1.0).apply(&fit, Some(&arcs), Sample { t: 50.0, s: 1.12, p: point(0.1) });
        assert!((moved.s - want).abs() < 1e-5, "{} vs {want}", moved.s);
        // Near its tip (s = 0) the parameter moves slowest, so arc length lags it there.
        assert!(1.1 - want > 0.02, "{want}");
        let half = Relabel::new(0.5).apply(&fit, Some(&arcs), Sample { t: 50.0, s: 1.12, p: point(0.1) });
        assert!((half.s - (1.12 + 0.5 * (want - 1.12))).abs() < 1e-5, "{}", half.s);
    }

    #[test]
    fn the_search_stops_at_its_reach() {
        let fit = ellipse_fit();
        let p = DVec2::new(10.0 * (TAU * 0.5).cos(), 4.0 * (TAU * 0.5).sin());
        let nearest = fit.nearest_parameter(10.0, p, 0.3, REACH);
        assert!((nearest - (0.3 + REACH)).abs() < 1e-12, "{nearest}");
    }
}
