//! δ of eq. 19: area of the symmetric difference over the true area.
//!
//! An estimated curve can self-intersect (a fold where the fit overshoots). It is
//! made valid by the non-zero winding rule: every point the curve winds around
//! (in either direction) is inside. The XOR with the truth is computed by
//! i_overlay (the clipper behind `geo`'s boolean operations) under that rule in
//! one operation, so no separate repair step is needed; it is called directly
//! because only the result's area is wanted, not `geo` polygons.
//!
//! Where both regions are star-shaped about the truth's centroid, which is the
//! common case, the XOR is summed sector by sector instead ([`super::star`]); where
//! only one of them is star-shaped (about its own centroid), the other is swept
//! against it ([`super::sweep`]).

use std::cell::RefCell;

use i_overlay::core::fill_rule::FillRule;
use i_overlay::core::overlay::{IntOverlayOptions, Overlay, ShapeType};
use i_overlay::core::overlay_rule::OverlayRule;
use i_overlay::core::solver::Solver;
use i_overlay::i_float::adapter::FloatPointAdapter;
use i_overlay::i_float::float::rect::FloatRect;
use i_overlay::i_float::int::point::IntPoint;
use i_overlay::i_shape::flat::buffer::FlatContoursBuffer;

use super::star::{StarOutline, rays_from, xor_area};
use super::sweep::{xor_area_with_polygon, xor_area_with_rays};
use crate::geometry::DVec2;

/// An axis-aligned box around some points, as i_overlay sizes its integer grid.
#[derive(Clone, Copy)]
struct Bounds {
    min: DVec2,
    max: DVec2,
}

impl Bounds {
    fn of(points: &[DVec2]) -> Option<Self> {
        let first = *points.first()?;
        Some(
            points
                .iter()
                .fold(Self { min: first, max: first }, |b, &p| Self { min: b.min.min(p), max: b.max.max(p) }),
        )
    }

    fn union(self, other: Self) -> Self {
        Self { min: self.min.min(other.min), max: self.max.max(other.max) }
    }
}

/// What one thread reuses from one boolean operation to the next: i_overlay's
/// segment and graph buffers, the snapped contours and the result. A run scores
/// four δ a tick, and allocating these each time was a tenth of the cost.
struct Scratch {
    overlay: Overlay,
    subject: Vec<IntPoint>,
    clip: Vec<IntPoint>,
    result: FlatContoursBuffer,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch {
        // Only the result's area is read, so the plain (non-OGC) extraction does.
        overlay: Overlay::new_custom(1024, IntOverlayOptions::default(), Solver::default()),
        subject: Vec::new(),
        clip: Vec::new(),
        result: FlatContoursBuffer::default(),
    });
}

/// Area of what `rule` keeps of `subject` and `clip` under the non-zero rule.
///
/// Both are snapped to i_overlay's integer grid over their joint bounding box (the
/// grid `geo`'s boolean operations use), and the result's area is summed exactly
/// in integers, then scaled back.
fn overlay_area(subject: &[DVec2], clip: &[DVec2], bounds: Bounds, rule: OverlayRule) -> f64 {
    let rect = FloatRect::new(bounds.min.x, bounds.max.x, bounds.min.y, bounds.max.y);
    let adapter = FloatPointAdapter::<[f64; 2], f64>::new(rect);
    SCRATCH.with(|scratch| {
        let Scratch { overlay, subject: subject_int, clip: clip_int, result } = &mut *scratch.borrow_mut();
        let snap = |points: &[DVec2], out: &mut Vec<IntPoint>| {
            out.clear();
            out.extend(points.iter().map(|p| adapter.float_to_int(&[p.x, p.y])));
        };
        snap(subject, subject_int);
        snap(clip, clip_int);
        overlay.clear();
        overlay.add_contour(subject_int, ShapeType::Subject);
        overlay.add_contour(clip_int, ShapeType::Clip);
        result.points.clear();
        result.ranges.clear();
        overlay.overlay_into(rule, FillRule::NonZero, result);
        // Outer contours run counter-clockwise and holes clockwise, so the signed
        // areas sum to the region's.
        let twice: i128 = result.ranges.iter().map(|r| twice_signed_area(&result.points[r.clone()])).sum();
        twice as f64 * 0.5 * adapter.inv_scale * adapter.inv_scale
    })
}

fn twice_signed_area(contour: &[IntPoint]) -> i128 {
    let Some(&last) = contour.last() else { return 0 };
    let mut prev = last;
    let mut sum = 0i128;
    for &p in contour {
        sum += prev.x as i128 * p.y as i128 - p.x as i128 * prev.y as i128;
        prev = p;
    }
    sum
}

/// Area of a polygon made valid by the non-zero rule.
pub fn valid_area(poly: &[DVec2]) -> f64 {
    match Bounds::of(poly) {
        Some(bounds) => overlay_area(poly, &[], bounds, OverlayRule::Subject),
        None => 0.0,
    }
}

/// The true region of one instant, measured once for every δ scored against it
/// (a tick scores the estimate, the baseline, the forecast and persistence
/// against the same truth).
pub struct TrueRegion {
    outline: Vec<DVec2>,
    bounds: Option<Bounds>,
    area: f64,
    /// The outline about its centroid, where it is star-shaped about it.
    star: Option<(DVec2, StarOutline)>,
}

impl TrueRegion {
    pub fn new(truth: &[DVec2]) -> Self {
        let star = centroid(truth).and_then(|c| Some((c, StarOutline::new(truth, c)?)));
        let area = match &star {
            Some((_, outline)) => outline.area(),
            None => valid_area(truth),
        };
        Self { outline: truth.to_vec(), bounds: Bounds::of(truth), area, star }
    }

    /// The true boundary this region was made from.
    pub fn outline(&self) -> &[DVec2] {
        &self.outline
    }

    /// μ(Ω), made valid by the non-zero rule.
    pub fn area(&self) -> f64 {
        self.area
    }

    /// δ of `estimate` against this region; NaN if the region has no area.
    pub fn delta(&self, estimate: &[DVec2]) -> f64 {
        let Some(truth_bounds) = self.bounds.filter(|_| self.area > 0.0) else { return f64::NAN };
        if let Some((centre, truth)) = &self.star {
            // The estimate's rays are collected once: summed by sectors if star-shaped
            // too, swept if not.
            let xor = match StarOutline::from_rays(rays_from(estimate, *centre)) {
                Ok(estimate) => Some(xor_area(truth, &estimate)),
                Err(rays) => xor_area_with_rays(truth, &rays),
            };
            if let Some(xor) = xor {
                return xor / self.area;
            }
        } else if let Some(xor) = centroid(estimate).and_then(|c| {
            // A truth that is not star-shaped (a thin patch, a recorded contour) against
            // an estimate that is, about its own centroid: the symmetric difference is
            // symmetric, so the sweep runs the other way round.
            xor_area_with_polygon(&StarOutline::new(estimate, c)?, &self.outline, c)
        }) {
            return xor / self.area;
        }
        self.clipped_delta(estimate, truth_bounds)
    }

    /// δ by the clipper, whatever the shapes.
    fn clipped_delta(&self, estimate: &[DVec2], truth_bounds: Bounds) -> f64 {
        let bounds = Bounds::of(estimate).map_or(truth_bounds, |b| truth_bounds.union(b));
        overlay_area(&self.outline, estimate, bounds, OverlayRule::Xor) / self.area
    }
}

/// The area centroid of a simple polygon; `None` if it has no area.
fn centroid(polygon: &[DVec2]) -> Option<DVec2> {
    let origin = *polygon.first()?;
    let (mut twice_area, mut moment) = (0.0, DVec2::ZERO);
    for (&p, &q) in polygon.iter().zip(polygon.iter().cycle().skip(1)) {
        let (p, q) = (p - origin, q - origin);
        let w = p.perp_dot(q);
        twice_area += w;
        moment += (p + q) * w;
    }
    (twice_area != 0.0).then(|| origin + moment / (3.0 * twice_area))
}

/// δ(Ω, Ω̂) = (μ(Ω∖Ω̂) + μ(Ω̂∖Ω)) / μ(Ω).
pub fn delta(truth: &[DVec2], estimate: &[DVec2]) -> f64 {
    TrueRegion::new(truth).delta(estimate)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::test_shapes::square;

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

    /// A wobbly closed curve: `lobes` bumps of relative size `wobble`.
    fn blob(n: usize, r: f64, centre: DVec2, lobes: f64, wobble: f64, phase: f64) -> Vec<DVec2> {
        (0..n)
            .map(|i| {
                let a = i as f64 / n as f64 * std::f64::consts::TAU;
                centre + DVec2::from_angle(a) * r * (1.0 + wobble * (lobes * a + phase).sin())
            })
            .collect()
    }

    /// The reference: `geo`'s own boolean operation (the same clipper, with its OGC
    /// extraction, then `geo`'s area). The direct call may differ from it only by
    /// the rounding of the area's sum.
    fn geo_delta(truth: &[DVec2], estimate: &[DVec2]) -> f64 {
        use crate::geometry::{non_zero_region, to_geo};
        use geo::algorithm::bool_ops::{FillRule, OpType};
        use geo::{Area, BooleanOps};
        let t = to_geo(truth);
        let xor = t.boolean_op_with_fill_rule(&to_geo(estimate), OpType::Xor, FillRule::NonZero);
        xor.unsigned_area() / non_zero_region(&t).unsigned_area()
    }

    #[test]
    fn agrees_with_geo_to_rounding() {
        let truth = blob(512, 20.0, DVec2::new(3.0, -2.0), 3.0, 0.2, 0.0);
        // Near misses, a shifted copy, a folded (self-crossing) curve and a disjoint one.
        let estimates = [
            blob(400, 19.6, DVec2::new(3.2, -2.1), 3.0, 0.21, 0.05),
            blob(400, 20.0, DVec2::new(9.0, 4.0), 2.0, 0.1, 1.0),
            blob(400, 15.0, DVec2::new(3.0, -2.0), 5.0, 1.4, 0.3),
            blob(64, 2.0, DVec2::new(100.0, 0.0), 0.0, 0.0, 0.0),
        ];
        for (k, e) in estimates.iter().enumerate() {
            let bounds = Bounds::of(&truth).unwrap().union(Bounds::of(e).unwrap());
            let ours = overlay_area(&truth, e, bounds, OverlayRule::Xor) / valid_area(&truth);
            let reference = geo_delta(&truth, e);
            assert!(reference > 1e-3, "case {k}: {reference}");
            assert!((ours - reference).abs() <= 1e-12 * reference, "case {k}: {ours} vs {reference}");
        }
        let reference = {
            use crate::geometry::{non_zero_region, to_geo};
            use geo::Area;
            non_zero_region(&to_geo(&truth)).unsigned_area()
        };
        assert!((valid_area(&truth) - reference).abs() <= 1e-12 * reference);
    }

    /// How far the clipper's grid may move δ of `estimate` against `region` (made
    /// of `truth`): each boundary by up to a step of 2⁻²⁹ of the scene's half-extent,
    /// so by the band (P + P̂) × step over μ(Ω), with a factor of 2 for the crossings.
    fn grid_bound(region: &TrueRegion, truth: &[DVec2], estimate: &[DVec2]) -> f64 {
        let perimeter = |p: &[DVec2]| (0..p.len()).map(|i| p[i].distance(p[(i + 1) % p.len()])).sum::<f64>();
        let bounds = region.bounds.unwrap().union(Bounds::of(estimate).unwrap());
        let half_extent = ((bounds.max - bounds.min) * 0.5).max_element();
        let step = ((half_extent.log2() as i32 - 29) as f64).exp2();
        2.0 * (perimeter(truth) + perimeter(estimate)) * step / region.area()
    }

    /// The sector sum against the clipper on the same pairs: near misses at the
    /// sizes runs score (δ of 0.1 % to 30 %), both orientations, few and many
    /// vertices. The clipper snaps every vertex and crossing to its integer grid,
    /// so the two may differ by [`grid_bound`]. The sum itself is exact on offset
    /// squares (`star`'s own tests).
    #[test]
    fn star_sum_agrees_with_the_clipper_to_its_grid() {
        let mut worst_of_bound: f64 = 0.0;
        for k in 0..200 {
            let f = k as f64;
            let truth =
                blob(300 + k, 20.0 + f * 0.3, DVec2::new(f, -2.0 * f), 2.0 + (k % 5) as f64, 0.15, 0.1 * f);
            let mut estimate = blob(
                40 + 3 * k,
                (20.0 + f * 0.3) * (1.0 + 0.002 * (k % 17) as f64),
                DVec2::new(f + 0.01 * (k % 13) as f64, -2.0 * f + 0.2 * (k % 7) as f64 - 0.6),
                2.0 + (k % 5) as f64,
                0.15 + 0.01 * (k % 11) as f64,
                0.1 * f + 0.03 * (k % 3) as f64,
            );
            if k % 2 == 1 {
                estimate.reverse();
            }
            let region = TrueRegion::new(&truth);
            let centre = region.star.as_ref().expect("a wobbly circle is star-shaped").0;
            assert!(StarOutline::new(&estimate, centre).is_some(), "case {k} takes the sector sum");
            let (ours, clipped) =
                (region.delta(&estimate), region.clipped_delta(&estimate, region.bounds.unwrap()));
            assert!(clipped > 1e-3 && clipped < 0.5, "case {k}: {clipped}");
            let bound = grid_bound(&region, &truth, &estimate);
            assert!((ours - clipped).abs() <= bound, "case {k}: {ours} vs {clipped}, bound {bound:e}");
            worst_of_bound = worst_of_bound.max((ours - clipped).abs() / bound);
        }
        eprintln!("largest difference: {worst_of_bound:.3} of the grid's bound");
    }

    /// The pairs the sweep is for, against the clipper: the truth star-shaped, the
    /// other not. Zig-zags like the polygon baseline's (neighbouring vertices swapped
    /// and pushed in and out), curves folded by deep lobes, and bow ties (a lobe of
    /// each winding).
    #[test]
    fn swept_pairs_agree_with_the_clipper_to_its_grid() {
        let mut worst_of_bound: f64 = 0.0;
        for k in 0..150 {
            let f = k as f64;
            let centre = DVec2::new(f * 0.7, 3.0 - f);
            let truth = blob(256 + 2 * k, 20.0 + f * 0.2, centre, 2.0 + (k % 4) as f64, 0.2, 0.05 * f);
            let mut other = match k % 3 {
                0 => {
                    let mut z = blob(
                        60 + k,
                        20.0 + f * 0.2,
                        centre + DVec2::new(0.3, -0.2),
                        2.0 + (k % 4) as f64,
                        0.2,
                        0.05 * f,
                    );
                    for i in (1..z.len() - 1).step_by(3 + k % 4) {
                        z.swap(i, i + 1);
                        let out = z[i] - centre;
                        z[i] = centre + out * (1.0 + 0.03 * ((i % 5) as f64 - 2.0));
                    }
                    z
                }
                1 => blob(
                    300 + k,
                    15.0 + 0.1 * f,
                    centre + DVec2::new(0.5, 0.1),
                    3.0 + (k % 3) as f64,
                    1.3 + 0.01 * f,
                    0.3,
                ),
                _ => {
                    let h = 8.0 + (k % 7) as f64;
                    let o = centre + DVec2::new(0.4, 0.9);
                    vec![
                        o + DVec2::new(-2.0 * h, -h),
                        o + DVec2::new(2.0 * h, h),
                        o + DVec2::new(2.0 * h, -h),
                        o + DVec2::new(-2.0 * h, h),
                    ]
                }
            };
            if k % 2 == 1 {
                other.reverse();
            }
            let region = TrueRegion::new(&truth);
            let (c, outline) = region.star.as_ref().expect("a wobbly circle is star-shaped");
            assert!(StarOutline::new(&other, *c).is_none(), "case {k} is not star-shaped");
            assert!(xor_area_with_polygon(outline, &other, *c).is_some(), "case {k} is swept");
            let (ours, clipped) =
                (region.delta(&other), region.clipped_delta(&other, region.bounds.unwrap()));
            assert!(clipped > 1e-3, "case {k}: {clipped}");
            let bound = grid_bound(&region, &truth, &other);
            assert!((ours - clipped).abs() <= bound, "case {k}: {ours} vs {clipped}, bound {bound:e}");
            worst_of_bound = worst_of_bound.max((ours - clipped).abs() / bound);
            // The other way round: a truth that is not star-shaped, scored against one
            // that is (about its own centroid), is swept too.
            let swapped = TrueRegion::new(&other);
            assert!(swapped.star.is_none(), "case {k}");
            let (ours, clipped) =
                (swapped.delta(&truth), swapped.clipped_delta(&truth, swapped.bounds.unwrap()));
            let bound = grid_bound(&swapped, &other, &truth);
            assert!(
                (ours - clipped).abs() <= bound,
                "case {k} swapped: {ours} vs {clipped}, bound {bound:e}"
            );
            assert!(ours.to_bits() != clipped.to_bits(), "case {k} swapped is swept, not clipped");
            worst_of_bound = worst_of_bound.max((ours - clipped).abs() / bound);
        }
        eprintln!("largest difference: {worst_of_bound:.3} of the grid's bound");
    }

    /// A random polygon about `centre`: `n` vertices at sorted random angles, its
    /// radius a random sum of harmonics (which may fold it, or leave `centre`
    /// outside), from the generator state `x`.
    fn random_polygon(x: &mut u64, centre: DVec2) -> Vec<DVec2> {
        let mut next = || {
            *x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (*x >> 11) as f64 / (1u64 << 53) as f64
        };
        let n = 3 + (next() * 200.0) as usize;
        let r0 = 1.0 + 100.0 * next();
        let harmonics: Vec<(f64, f64, f64)> =
            (0..3).map(|_| ((1.0 + (next() * 6.0).floor()), 0.5 * next() * next(), 6.3 * next())).collect();
        let mut angles: Vec<f64> = (0..n).map(|_| std::f64::consts::TAU * next()).collect();
        angles.sort_by(f64::total_cmp);
        angles
            .into_iter()
            .map(|a| {
                let r = r0 * (1.0 + harmonics.iter().map(|(k, w, ph)| w * (k * a + ph).sin()).sum::<f64>());
                centre + DVec2::from_angle(a) * r
            })
            .collect()
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(400))]
        /// Whatever the shapes (few vertices or many, either orientation, centres
        /// apart, folds), δ is the clipper's to its grid.
        #[test]
        fn delta_is_the_clippers_whatever_the_shapes(seed in 0u64..u64::MAX, reversed: bool) {
            let mut x = seed;
            let truth = random_polygon(&mut x, DVec2::new(-3.0, 7.0));
            let shift = DVec2::new((x % 97) as f64 * 0.05, (x % 89) as f64 * 0.05);
            let mut estimate = random_polygon(&mut x, DVec2::new(-3.0, 7.0) + shift);
            if reversed {
                estimate.reverse();
            }
            let region = TrueRegion::new(&truth);
            proptest::prop_assume!(region.area() > 0.0);
            let (ours, clipped) = (region.delta(&estimate), region.clipped_delta(&estimate, region.bounds.unwrap()));
            // Summed by sectors, swept, or clipped (then the same bits).
            let bound = grid_bound(&region, &truth, &estimate);
            proptest::prop_assert!((ours - clipped).abs() <= bound, "{} vs {}, bound {:e}", ours, clipped, bound);
        }
    }

    #[test]
    fn empty_estimate_misses_everything() {
        let truth = square(0.0, 0.0, 1.0);
        assert!((delta(&truth, &[]) - 1.0).abs() < 1e-12);
        assert!(TrueRegion::new(&[]).delta(&truth).is_nan());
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
