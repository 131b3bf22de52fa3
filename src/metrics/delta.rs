//! δ of eq. 19: area of the symmetric difference over the true area.
//!
//! An estimated curve can self-intersect (a fold where the fit overshoots). It is
//! made valid by the non-zero winding rule: every point the curve winds around
//! (in either direction) is inside. The XOR with the truth is computed by `geo`
//! (i_overlay) under that rule in one boolean operation, so no separate repair
//! step is needed.

use geo::algorithm::bool_ops::{FillRule, OpType};
use geo::{Area, BooleanOps, Polygon};

use crate::geometry::{DVec2, non_zero_region, to_geo};

fn valid_area_of(p: &Polygon<f64>) -> f64 {
    non_zero_region(p).unsigned_area()
}

/// Area of a polygon made valid by the non-zero rule.
pub fn valid_area(poly: &[DVec2]) -> f64 {
    valid_area_of(&to_geo(poly))
}

/// The true region of one instant, converted and measured once for every δ
/// scored against it (a tick scores the estimate, the baseline, the forecast and
/// persistence against the same truth).
pub struct TrueRegion {
    polygon: Polygon<f64>,
    area: f64,
}

impl TrueRegion {
    pub fn new(truth: &[DVec2]) -> Self {
        let polygon = to_geo(truth);
        let area = valid_area_of(&polygon);
        Self { polygon, area }
    }

    /// μ(Ω), made valid by the non-zero rule.
    pub fn area(&self) -> f64 {
        self.area
    }

    /// δ of `estimate` against this region; NaN if the region has no area.
    pub fn delta(&self, estimate: &[DVec2]) -> f64 {
        if self.area <= 0.0 {
            return f64::NAN;
        }
        let xor = self.polygon.boolean_op_with_fill_rule(&to_geo(estimate), OpType::Xor, FillRule::NonZero);
        xor.unsigned_area() / self.area
    }
}

/// δ(Ω, Ω̂) = (μ(Ω∖Ω̂) + μ(Ω̂∖Ω)) / μ(Ω).
pub fn delta(truth: &[DVec2], estimate: &[DVec2]) -> f64 {
    TrueRegion::new(truth).delta(estimate)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(cx: f64, cy: f64, h: f64) -> Vec<DVec2> {
        vec![
            DVec2::new(cx - h, cy - h),
            DVec2::new(cx + h, cy - h),
            DVec2::new(cx + h, cy + h),
            DVec2::new(cx - h, cy + h),
        ]
    }

    #[test]
    fn identical_is_zero_disjoint_is_two() {
        let a = square(0.0, 0.0, 1.0);
        assert!(delta(&a, &a).abs() < 1e-12);
        assert!((delta(&a, &square(10.0, 0.0, 1.0)) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn half_overlap() {
        // Shifted by one half-width: overlap 2 of 4, XOR = 4 → δ = 1.
        let d = delta(&square(0.0, 0.0, 1.0), &square(1.0, 0.0, 1.0));
        assert!((d - 1.0).abs() < 1e-12, "{d}");
    }

    #[test]
    fn orientation_does_not_matter() {
        let a = square(0.0, 0.0, 1.0);
        let mut b = square(0.5, 0.0, 1.0);
        b.reverse();
        assert!((delta(&a, &b) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn self_intersecting_estimate_is_made_valid() {
        // A square with a small twisted loop at one corner: non-zero keeps the loop's area.
        let truth = square(0.0, 0.0, 1.0);
        let est = vec![
            DVec2::new(-1.0, -1.0),
            DVec2::new(1.0, -1.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(1.2, 1.2),
            DVec2::new(1.2, 1.0),
            DVec2::new(1.0, 1.2),
            DVec2::new(1.0, 1.0),
            DVec2::new(-1.0, 1.0),
        ];
        let d = delta(&truth, &est);
        assert!(d.is_finite() && d > 0.0 && d < 0.02, "{d}");
    }
}
