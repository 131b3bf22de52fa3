//! δ's second fast path: any polygon against a star-shaped region.
//!
//! The polygon baseline zig-zags where neighbouring robots' labels disagree, and a
//! fitted curve can fold, so neither need be star-shaped; the truth usually is (and
//! where it is not, a thin patch or a recorded contour, the estimate usually is).
//! Seen from the star-shaped region's centre, every ray leaves it once and crosses
//! the other polygon a few times. Between consecutive vertex directions, split again
//! where two edges cross, the crossings along a ray keep their order, so the
//! symmetric difference in each such sector is a sum of differences of triangles.
//! The polygon's winding number is counted edge by edge along the ray, so its region
//! is the one the non-zero rule gives, as in the clipper this replaces for these
//! pairs (it took a third of a 9-robot run's time on the baseline alone).

use super::star::{StarOutline, pseudo_angle, rays_from, reach, sector_xor};
use crate::geometry::DVec2;

/// A polygon edge seen from the centre: from `lo` counter-clockwise to `hi`, relative
/// to the centre; `winding` is +1 if the polygon runs along it counter-clockwise.
#[derive(Clone, Copy)]
struct Edge {
    lo: DVec2,
    hi: DVec2,
    winding: i32,
}

/// Area of the symmetric difference of `star` (star-shaped about `centre`) and the
/// region `polygon` winds around (non-zero rule). `None` where the view from the
/// centre is degenerate (a vertex on it, an edge through it, fewer than three
/// vertices): the clipper takes those.
pub fn xor_area_with_polygon(star: &StarOutline, polygon: &[DVec2], centre: DVec2) -> Option<f64> {
    xor_area_with_rays(star, &rays_from(polygon, centre))
}

/// [`xor_area_with_polygon`] from the polygon's [`rays_from`] the centre.
pub fn xor_area_with_rays(star: &StarOutline, rays: &[DVec2]) -> Option<f64> {
    if rays.len() < 3 || rays.contains(&DVec2::ZERO) {
        return None;
    }
    // The edges, and where each starts and ends in the sweep (by pseudo-angle, which
    // orders directions as the angle does). An edge spans less than half a turn, so
    // its keys are less than 2 apart, or more than 2 where it wraps past +x.
    let mut edges = Vec::with_capacity(rays.len());
    let mut events: Vec<(f64, Change)> = Vec::with_capacity(2 * rays.len());
    let mut active: Vec<usize> = Vec::new();
    for (k, &a) in rays.iter().enumerate() {
        let b = rays[(k + 1) % rays.len()];
        let turn = a.perp_dot(b);
        if turn == 0.0 {
            if a.dot(b) < 0.0 {
                return None;
            }
            // Along a ray: it bounds no sector.
            continue;
        }
        let edge =
            if turn > 0.0 { Edge { lo: a, hi: b, winding: 1 } } else { Edge { lo: b, hi: a, winding: -1 } };
        let (start, end) = (pseudo_angle(edge.lo), pseudo_angle(edge.hi));
        let id = edges.len();
        let span = end - start;
        if span < -2.0 {
            active.push(id);
        } else if span <= 0.0 {
            // Narrower than rounding: no sector lies inside it.
            continue;
        }
        edges.push(edge);
        events.push((start, Change::Add(id)));
        events.push((end, Change::Remove(id)));
    }
    events.sort_by(|a, b| a.0.total_cmp(&b.0));

    let (star_rays, star_keys) = (star.rays(), star.keys());
    let n = star_rays.len();
    let star_edge = |i: usize| (star_rays[i], star_rays[(i + 1) % n]);
    // The sweep starts at +x, inside the star-shaped region's edge that wraps past it.
    let (mut from, mut from_key) = (DVec2::X, 0.0);
    let mut current = n - 1;
    let (mut i, mut j) = (0, 0);
    let mut sum = 0.0;
    let mut scratch = Scratch::default();
    while i < n || j < events.len() {
        let take_star = j == events.len() || (i < n && star_keys[i] <= events[j].0);
        let (key, to) = if take_star {
            (star_keys[i], star_rays[i])
        } else {
            let (key, change) = events[j];
            let e = edges[change.id()];
            (key, if matches!(change, Change::Add(_)) { e.lo } else { e.hi })
        };
        if key > from_key {
            sum += scratch.sector(from, to, star_edge(current), &active, &edges);
            (from, from_key) = (to, key);
        }
        if take_star {
            current = i;
            i += 1;
        } else {
            match events[j].1 {
                Change::Add(id) => active.push(id),
                Change::Remove(id) => {
                    let at = active.iter().position(|&a| a == id)?;
                    active.swap_remove(at);
                }
            }
            j += 1;
        }
    }
    sum += scratch.sector(from, DVec2::X, star_edge(current), &active, &edges);
    Some(sum)
}

#[derive(Clone, Copy)]
enum Change {
    Add(usize),
    Remove(usize),
}

impl Change {
    fn id(self) -> usize {
        match self {
            Change::Add(id) | Change::Remove(id) => id,
        }
    }
}

/// One crossing of a sector's rays: the edge (the star-shaped region's, or a polygon edge with
/// its winding) and its reach along each bounding ray.
#[derive(Clone, Copy)]
struct Crossing {
    edge: (DVec2, DVec2),
    winding: Option<i32>,
    near: f64,
    far: f64,
}

/// Buffers reused from sector to sector.
#[derive(Default)]
struct Scratch {
    crossings: Vec<Crossing>,
    splits: Vec<DVec2>,
}

impl Scratch {
    /// The symmetric difference within the sector from ray `d0` to ray `d1`, which
    /// the star-shaped region's edge `star` and the polygon's `active` edges all span.
    fn sector(
        &mut self,
        d0: DVec2,
        d1: DVec2,
        star: (DVec2, DVec2),
        active: &[usize],
        edges: &[Edge],
    ) -> f64 {
        // The common sectors first. Outside the polygon, the star-shaped region's
        // triangle; across one of the polygon's edges, whichever its winding, the
        // polygon holds the points short of it, as a star-shaped region would.
        match active {
            [] => return 0.5 * (d0 * reach(d0, star)).perp_dot(d1 * reach(d1, star)),
            &[a] => return sector_xor(d0, d1, star, (edges[a].lo, edges[a].hi)),
            _ => {}
        }
        self.crossings.clear();
        self.crossings.push(Crossing { edge: star, winding: None, near: 0.0, far: 0.0 });
        self.crossings.extend(active.iter().map(|&a| Crossing {
            edge: (edges[a].lo, edges[a].hi),
            winding: Some(edges[a].winding),
            near: 0.0,
            far: 0.0,
        }));
        for c in &mut self.crossings {
            (c.near, c.far) = (reach(d0, c.edge), reach(d1, c.edge));
        }
        // Where two edges swap order across the sector, they cross inside it: split there.
        self.splits.clear();
        for (k, a) in self.crossings.iter().enumerate() {
            for b in &self.crossings[k + 1..] {
                if (a.near - b.near) * (a.far - b.far) < 0.0 {
                    let (a0, a1) = (d0 * a.near, d1 * a.far);
                    let (b0, b1) = (d0 * b.near, d1 * b.far);
                    let (ea, eb) = (a1 - a0, b1 - b0);
                    self.splits.push(a0 + ea * ((b0 - a0).perp_dot(eb) / ea.perp_dot(eb)));
                }
            }
        }
        if self.splits.is_empty() {
            return bands(&mut self.crossings, d0, d1);
        }
        self.splits.sort_by(|a, b| 0.0_f64.total_cmp(&a.perp_dot(*b)));
        let mut sum = 0.0;
        let mut from = d0;
        for k in 0..=self.splits.len() {
            let to = self.splits.get(k).copied().unwrap_or(d1);
            for c in &mut self.crossings {
                (c.near, c.far) = (reach(from, c.edge), reach(to, c.edge));
            }
            sum += bands(&mut self.crossings, from, to);
            from = to;
        }
        sum
    }
}

/// The symmetric difference in a sector whose crossings keep their order along
/// every ray: walking out from the centre, between consecutive crossings a point is
/// in the star-shaped region until its edge, and in the polygon while the windings of
/// the edges still ahead of it do not cancel.
fn bands(crossings: &mut [Crossing], d0: DVec2, d1: DVec2) -> f64 {
    crossings.sort_by(|a, b| (a.near + a.far).total_cmp(&(b.near + b.far)));
    let wedge = 0.5 * d0.perp_dot(d1);
    let mut winding: i32 = crossings.iter().filter_map(|c| c.winding).sum();
    let mut in_star = true;
    let (mut inner, mut sum) = (0.0, 0.0);
    for c in crossings.iter() {
        // The triangle from the centre to this crossing's stretch of edge.
        let outer = wedge * c.near * c.far;
        if (winding != 0) != in_star {
            sum += outer - inner;
        }
        match c.winding {
            Some(w) => winding -= w,
            None => in_star = false,
        }
        inner = outer;
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::test_shapes::square;

    fn xor(truth: &[DVec2], polygon: &[DVec2], centre: DVec2) -> f64 {
        xor_area_with_polygon(&StarOutline::new(truth, centre).unwrap(), polygon, centre).unwrap()
    }

    #[test]
    fn offset_squares_in_closed_form() {
        let c = DVec2::new(0.1, 0.05);
        // Overlap 1.5 × 1.75; XOR = 4 + 4 − 2 × 2.625, either orientation.
        let mut b = square(0.5, 0.25, 1.0);
        assert!((xor(&square(0.0, 0.0, 1.0), &b, c) - 2.75).abs() < 1e-12);
        b.reverse();
        assert!((xor(&square(0.0, 0.0, 1.0), &b, c) - 2.75).abs() < 1e-12);
        // Disjoint, and not around the centre: the two areas.
        assert!((xor(&square(0.0, 0.0, 1.0), &square(5.0, 0.0, 0.5), c) - 5.0).abs() < 1e-12);
    }

    /// A bow tie winds +1 round one lobe and −1 round the other: both are inside by
    /// the non-zero rule.
    #[test]
    fn both_lobes_of_a_bow_tie_count() {
        // Triangles (0,0)-(2,1)-(2,-1) and (0,0)-(-2,1)-(-2,-1), each of area 2.
        let bow =
            [DVec2::new(-2.0, -1.0), DVec2::new(2.0, 1.0), DVec2::new(2.0, -1.0), DVec2::new(-2.0, 1.0)];
        let truth = square(0.0, 0.0, 3.0);
        let c = DVec2::new(0.0, 0.5);
        assert!((xor(&truth, &bow, c) - (36.0 - 4.0)).abs() < 1e-12, "{}", xor(&truth, &bow, c));
    }

    /// A loop run twice winds 2 round its inside: still inside once.
    #[test]
    fn a_doubled_loop_counts_once() {
        let mut twice = square(0.2, 0.0, 1.0);
        twice.extend(square(0.2, 0.0, 1.0));
        let truth = square(0.0, 0.0, 1.0);
        let c = DVec2::new(0.0, 0.1);
        assert!((xor(&truth, &twice, c) - 2.0 * 0.2 * 2.0).abs() < 1e-12);
    }

    #[test]
    fn degenerate_views_are_left_to_the_clipper() {
        let truth = StarOutline::new(&square(0.0, 0.0, 1.0), DVec2::ZERO).unwrap();
        // A vertex on the centre; an edge through it; too few vertices.
        assert!(xor_area_with_polygon(&truth, &square(1.0, 1.0, 1.0), DVec2::ZERO).is_none());
        let through = [DVec2::new(-1.0, 0.0), DVec2::new(1.0, 0.0), DVec2::new(0.0, 1.0)];
        assert!(xor_area_with_polygon(&truth, &through, DVec2::ZERO).is_none());
        assert!(xor_area_with_polygon(&truth, &[DVec2::X, DVec2::Y], DVec2::ZERO).is_none());
    }
}
