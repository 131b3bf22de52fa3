//! Small planar geometry shared by the field, sampling and metrics modules.
//!
//! Polygons are `Vec<DVec2>` without a repeated closing vertex.

pub use glam::DVec2;

/// Signed area (shoelace): positive for counter-clockwise polygons.
pub fn signed_area(poly: &[DVec2]) -> f64 {
    let n = poly.len();
    if n < 3 {
        return 0.0;
    }
    let mut a = 0.0;
    for i in 0..n {
        let p = poly[i];
        let q = poly[(i + 1) % n];
        a += p.x * q.y - q.x * p.y;
    }
    0.5 * a
}

/// Reorder vertices to counter-clockwise, the orientation every field returns.
pub fn make_ccw(poly: &mut [DVec2]) {
    if signed_area(poly) < 0.0 {
        poly.reverse();
    }
}

/// Length of an open polyline.
pub fn polyline_length(points: &[DVec2]) -> f64 {
    points.windows(2).map(|w| w[0].distance(w[1])).sum()
}

/// Perimeter of a closed polygon.
pub fn perimeter(poly: &[DVec2]) -> f64 {
    if poly.len() < 2 {
        return 0.0;
    }
    polyline_length(poly) + poly[poly.len() - 1].distance(poly[0])
}

/// Closest point on segment `a..b` to `p`, with its fraction along the segment.
pub fn closest_on_segment(p: DVec2, a: DVec2, b: DVec2) -> (DVec2, f64) {
    let ab = b - a;
    let len2 = ab.length_squared();
    if len2 <= f64::EPSILON {
        return (a, 0.0);
    }
    let u = ((p - a).dot(ab) / len2).clamp(0.0, 1.0);
    (a + ab * u, u)
}

/// The edge of a closed polygon nearest to `p` (brute force): its index and the distance.
pub fn nearest_edge(p: DVec2, poly: &[DVec2]) -> (usize, f64) {
    let n = poly.len();
    let (i, d2) = (0..n)
        .map(|i| (i, closest_on_segment(p, poly[i], poly[(i + 1) % n]).0.distance_squared(p)))
        .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
    (i, d2.sqrt())
}

/// Where `p` projects onto a closed polygon: (arc length from vertex 0 to the
/// nearest point, as a fraction of the perimeter, and the distance to it).
pub fn arc_fraction(p: DVec2, poly: &[DVec2]) -> (f64, f64) {
    ArcLengths::new(poly).fraction(p)
}

/// A closed polygon with its edges' arc length from vertex 0, measured once for
/// many [`ArcLengths::fraction`] queries (a tick of a large fleet asks hundreds).
pub struct ArcLengths<'a> {
    poly: &'a [DVec2],
    /// Per edge, the arc length at its start and its length.
    edges: Vec<(f64, f64)>,
    /// Per run of [`EDGE_RUN`] edges, the bounding box (min, max) of their ends.
    boxes: Vec<(DVec2, DVec2)>,
    perimeter: f64,
}

/// Edges per bounding box in [`ArcLengths`].
const EDGE_RUN: usize = 16;

impl<'a> ArcLengths<'a> {
    pub fn new(poly: &'a [DVec2]) -> Self {
        let n = poly.len();
        let mut edges = Vec::with_capacity(n);
        let mut along = 0.0;
        for i in 0..n {
            let len = poly[i].distance(poly[(i + 1) % n]);
            edges.push((along, len));
            along += len;
        }
        let boxes = (0..n)
            .step_by(EDGE_RUN)
            .map(|start| {
                let ends = (start..=(start + EDGE_RUN).min(n)).map(|i| poly[i % n]);
                ends.fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)))
            })
            .collect();
        Self { poly, edges, boxes, perimeter: along }
    }

    /// The perimeter, as [`perimeter`] measures it.
    pub fn perimeter(&self) -> f64 {
        self.perimeter
    }

    /// The arc-length fraction at `u` of the way through the vertices (vertex j at
    /// u = j / n, linear along each edge; u wraps): for a closed curve sampled at
    /// equal steps of its parameter, the map from that parameter to arc length.
    pub fn fraction_at(&self, u: f64) -> f64 {
        let n = self.edges.len();
        if n == 0 || self.perimeter <= 0.0 {
            return 0.0;
        }
        let x = wrap_loop(u) * n as f64;
        let i = (x.floor() as usize).min(n - 1);
        let (along, len) = self.edges[i];
        (along + (x - i as f64) * len) / self.perimeter
    }

    /// [`arc_fraction`] of `p`: the nearest edge, the first one of equals as a scan
    /// would find it. Runs of edges whose box is farther than the nearest edge so
    /// far are skipped, starting from the run of the nearest box.
    pub fn fraction(&self, p: DVec2) -> (f64, f64) {
        if self.poly.is_empty() {
            return (0.0, f64::INFINITY);
        }
        let nearest_box = (0..self.boxes.len())
            .map(|b| (b, self.box_distance_sq(b, p)))
            .fold((0, f64::INFINITY), |best, c| if c.1 < best.1 { c } else { best })
            .0;
        let mut best = (usize::MAX, 0.0, f64::INFINITY);
        let runs = std::iter::once(nearest_box).chain((0..self.boxes.len()).filter(|&b| b != nearest_box));
        for run in runs {
            if self.box_may_be_within(run, p, best.2) {
                self.scan(p, self.run_edges(run), &mut best);
            }
        }
        let (i, u, d2) = best;
        let along = self.edges.get(i).map_or(0.0, |&(along, len)| along + u * len);
        (if self.perimeter > 0.0 { along / self.perimeter } else { 0.0 }, d2.sqrt())
    }

    /// Whether the outline comes within `r` of `p`: exactly `self.fraction(p).1 <= r`,
    /// but it stops at the first edge that does, and skips the runs whose box is
    /// farther (a band coverage asks this of hundreds of points a tick).
    pub fn within(&self, p: DVec2, r: f64) -> bool {
        let (poly, n) = (self.poly, self.poly.len());
        (0..self.boxes.len()).filter(|&b| self.box_may_be_within(b, p, r * r)).any(|run| {
            self.run_edges(run)
                .any(|i| closest_on_segment(p, poly[i], poly[(i + 1) % n]).0.distance_squared(p).sqrt() <= r)
        })
    }

    /// Distance² from `p` to the box of run `run` (0 inside it).
    fn box_distance_sq(&self, run: usize, p: DVec2) -> f64 {
        let (lo, hi) = self.boxes[run];
        (lo - p).max(p - hi).max(DVec2::ZERO).length_squared()
    }

    /// Whether run `run` may hold an edge within distance² `d2` of `p`: its box is
    /// no farther, with a hair of slack (a closest point computed an ulp outside
    /// its box).
    fn box_may_be_within(&self, run: usize, p: DVec2, d2: f64) -> bool {
        self.box_distance_sq(run, p) <= d2 * (1.0 + 1e-9) + 1e-18
    }

    /// The edges of run `run`.
    fn run_edges(&self, run: usize) -> std::ops::Range<usize> {
        run * EDGE_RUN..((run + 1) * EDGE_RUN).min(self.poly.len())
    }

    /// The nearest of `edges` to `p` into `best` (edge, fraction along it, distance²)
    /// if nearer, or as near and earlier.
    fn scan(&self, p: DVec2, edges: std::ops::Range<usize>, best: &mut (usize, f64, f64)) {
        let (poly, n) = (self.poly, self.poly.len());
        for i in edges {
            let (q, u) = closest_on_segment(p, poly[i], poly[(i + 1) % n]);
            let d2 = q.distance_squared(p);
            if d2 < best.2 || (d2 == best.2 && i < best.0) {
                *best = (i, u, d2);
            }
        }
    }
}

/// Intersection of segment `a..b` with segment `c..d`: fractions `(u along ab, v along cd)`.
pub fn segment_intersection(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> Option<(f64, f64)> {
    let r = b - a;
    let s = d - c;
    let denom = r.perp_dot(s);
    if denom.abs() < 1e-14 * r.length().max(1e-300) * s.length().max(1e-300) {
        return None;
    }
    let qp = c - a;
    let u = qp.perp_dot(s) / denom;
    let v = qp.perp_dot(r) / denom;
    if (0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v) { Some((u, v)) } else { None }
}

/// Resample a closed polygon to `n` points evenly spaced in arc length.
pub fn resample_closed(poly: &[DVec2], n: usize) -> Vec<DVec2> {
    let total = perimeter(poly);
    let m = poly.len();
    if m < 2 || total <= 0.0 || n == 0 {
        return poly.to_vec();
    }
    let mut out = Vec::with_capacity(n);
    let mut seg = 0usize;
    let mut seg_start = 0.0;
    for j in 0..n {
        let target = total * j as f64 / n as f64;
        loop {
            let a = poly[seg % m];
            let b = poly[(seg + 1) % m];
            let len = a.distance(b);
            if seg_start + len >= target || seg >= m - 1 {
                let u = if len > 0.0 { ((target - seg_start) / len).clamp(0.0, 1.0) } else { 0.0 };
                out.push(a.lerp(b, u));
                break;
            }
            seg_start += len;
            seg += 1;
        }
    }
    out
}

/// Above this many vertices, [`is_simple`] sweeps (geo's Bentley–Ottmann style
/// `Intersections`) instead of testing every pair of edges.
const BRUTE_FORCE_VERTICES: usize = 2000;

/// `poly` as a geo polygon (no holes), for its boolean operations.
pub fn to_geo(poly: &[DVec2]) -> geo::Polygon<f64> {
    let ring: Vec<geo::Coord<f64>> = poly.iter().map(|p| geo::Coord { x: p.x, y: p.y }).collect();
    geo::Polygon::new(geo::LineString::new(ring), vec![])
}

/// The region a polygon winds around, by the non-zero rule (in either direction),
/// as valid pieces: a self-crossing outline made valid.
pub fn non_zero_region(poly: &geo::Polygon<f64>) -> geo::MultiPolygon<f64> {
    use geo::BooleanOps;
    use geo::algorithm::bool_ops::{FillRule, OpType};
    let empty = geo::Polygon::new(geo::LineString::new(vec![]), vec![]);
    poly.boolean_op_with_fill_rule(&empty, OpType::Union, FillRule::NonZero)
}

/// The pieces of a self-crossing polygon's region ([`non_zero_region`]), each as
/// its outer ring, counter-clockwise, with its holes filled; largest first, with
/// the whole region's area.
pub fn region_outlines(poly: &[DVec2]) -> (Vec<Vec<DVec2>>, f64) {
    use geo::Area;
    let pieces = non_zero_region(&to_geo(poly));
    let mut outlines: Vec<Vec<DVec2>> = pieces
        .0
        .iter()
        .map(|piece| {
            let mut outline: Vec<DVec2> = piece.exterior().coords().map(|c| DVec2::new(c.x, c.y)).collect();
            if outline.len() > 1 && outline[0] == outline[outline.len() - 1] {
                outline.pop();
            }
            make_ccw(&mut outline);
            outline
        })
        .filter(|o| o.len() >= 3)
        .collect();
    outlines.sort_by(|a, b| signed_area(b).total_cmp(&signed_area(a)));
    (outlines, pieces.unsigned_area())
}

/// One ring through every piece (counter-clockwise, largest first): each piece in
/// turn is joined to the ring so far by a bridge of zero width between their
/// nearest vertices, traversed there and back. The ring touches itself along the
/// bridges but encloses exactly the pieces.
pub fn join_by_bridges(pieces: &[Vec<DVec2>]) -> Vec<DVec2> {
    let Some((first, rest)) = pieces.split_first() else { return Vec::new() };
    let mut ring = first.clone();
    for piece in rest {
        let mut best = (f64::INFINITY, 0, 0);
        for (a, p) in ring.iter().enumerate() {
            for (b, q) in piece.iter().enumerate() {
                let d = p.distance_squared(*q);
                if d < best.0 {
                    best = (d, a, b);
                }
            }
        }
        let (_, a, b) = best;
        let mut joined = Vec::with_capacity(ring.len() + piece.len() + 2);
        joined.extend_from_slice(&ring[..=a]);
        joined.extend_from_slice(&piece[b..]);
        joined.extend_from_slice(&piece[..=b]);
        joined.extend_from_slice(&ring[a..]);
        ring = joined;
    }
    ring
}

/// True if no two non-adjacent edges of the closed polygon cross, and no two
/// adjacent ones overlap.
pub fn is_simple(poly: &[DVec2]) -> bool {
    let n = poly.len();
    if n < 3 {
        return false;
    }
    if n > BRUTE_FORCE_VERTICES {
        return is_simple_by_sweep(poly);
    }
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        for j in (i + 2)..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            let (c, d) = (poly[j], poly[(j + 1) % n]);
            if segment_intersection(a, b, c, d).is_some() {
                return false;
            }
        }
    }
    true
}

/// One edge of a polygon, with its index, for the sweep.
#[derive(Clone, Copy)]
struct Edge {
    index: usize,
    line: geo::Line<f64>,
}

impl geo::algorithm::sweep::Cross for Edge {
    type Scalar = f64;

    fn line(&self) -> geo::Line<f64> {
        self.line
    }
}

/// [`is_simple`] for large polygons: only pairs of edges whose x-ranges overlap are
/// tested. Adjacent edges touch at their shared vertex; anything more is a crossing.
fn is_simple_by_sweep(poly: &[DVec2]) -> bool {
    use geo::LineIntersection;
    use geo::algorithm::sweep::Intersections;
    let n = poly.len();
    let coord = |p: DVec2| geo::Coord { x: p.x, y: p.y };
    let edges =
        (0..n).map(|i| Edge { index: i, line: geo::Line::new(coord(poly[i]), coord(poly[(i + 1) % n])) });
    Intersections::from_iter(edges).all(|(a, b, hit)| {
        let adjacent = (a.index + 1) % n == b.index || (b.index + 1) % n == a.index;
        adjacent && matches!(hit, LineIntersection::SinglePoint { is_proper: false, .. })
    })
}

/// Wrap an angle to (-π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let mut x = a % std::f64::consts::TAU;
    if x > std::f64::consts::PI {
        x -= std::f64::consts::TAU;
    } else if x <= -std::f64::consts::PI {
        x += std::f64::consts::TAU;
    }
    x
}

/// A curve parameter wrapped to [0, 1) (to 1 itself where a tiny negative s
/// rounds there): `s.rem_euclid(1.0)` to the last bit but the sign of a zero,
/// without the software `fmod` it calls, which cost more than the sine and cosine
/// of the Fourier terms that follow it.
pub fn wrap_loop(s: f64) -> f64 {
    // s − ⌊s⌋ is exact for s ≥ 0; below, it rounds the same real number as
    // (s − trunc s) + 1 does.
    s - s.floor()
}

/// Wrap a curve-parameter difference to (-0.5, 0.5].
pub fn wrap_unit(d: f64) -> f64 {
    let x = d - d.round();
    if x <= -0.5 { x + 1.0 } else { x }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `wrap_loop` against `rem_euclid`, bit for bit, on parameters of both signs,
    /// whole numbers, the neighbours of 1 and values far from the loop.
    #[test]
    fn wrap_loop_is_rem_euclid_to_the_bit() {
        let mut values = vec![0.0, 1.0, -1.0, 3.0, -7.0, 0.999_999_999_999, -1e-20, 1e-300, 2.5e6 + 0.3];
        values.extend([1.0f64, -1.0, 0.5].iter().flat_map(|&v| [v.next_up(), v.next_down()]));
        values.extend((0..2000).map(|i| (i as f64 - 1000.0) * 0.013_7 + 1e-3 * (i as f64).sin()));
        for s in values {
            let (got, want) = (wrap_loop(s), s.rem_euclid(1.0));
            assert!(got == want && (0.0..=1.0).contains(&got), "{s}: {got} vs {want}");
        }
        assert!(wrap_loop(f64::NAN).is_nan() && wrap_loop(f64::INFINITY).is_nan());
    }

    #[test]
    fn a_crossing_polygon_s_region_comes_apart_into_simple_pieces() {
        let p = |x: f64, y: f64| DVec2::new(x, y);
        // A bowtie: two triangles meeting where the edges cross.
        let bowtie = [p(0.0, 0.0), p(3.0, 2.0), p(3.0, 0.0), p(0.0, 2.0)];
        assert!(!is_simple(&bowtie));
        let (pieces, area) = region_outlines(&bowtie);
        // The edges cross at (1.5, 1): two triangles of 1.5 m².
        assert!((area - 3.0).abs() < 1e-9, "{area}");
        assert_eq!(pieces.len(), 2);
        for piece in &pieces {
            assert!(is_simple(piece) && (signed_area(piece) - 1.5).abs() < 1e-9);
        }
        // Joined again by a bridge: one ring, the same area, no crossing but the bridge.
        let joined = join_by_bridges(&pieces);
        assert_eq!(joined.len(), 8);
        assert!((signed_area(&joined) - 3.0).abs() < 1e-9);
        // A 4 × 4 square traced twice: wound twice, counted once.
        let twice = [p(0.0, 0.0), p(4.0, 0.0), p(4.0, 4.0), p(0.0, 4.0)].repeat(2);
        assert!(!is_simple(&twice));
        let (pieces, area) = region_outlines(&twice);
        assert!((area - 16.0).abs() < 1e-9, "{area}");
        assert_eq!(pieces.len(), 1);
        assert!(is_simple(&pieces[0]) && (signed_area(&pieces[0]) - 16.0).abs() < 1e-9);
    }

    #[test]
    fn arc_fraction_of_points_near_a_square() {
        let sq = [DVec2::new(0.0, 0.0), DVec2::new(1.0, 0.0), DVec2::new(1.0, 1.0), DVec2::new(0.0, 1.0)];
        let (f, d) = arc_fraction(DVec2::new(0.5, -0.2), &sq);
        assert!((f - 0.125).abs() < 1e-12 && (d - 0.2).abs() < 1e-12);
        let (f, d) = arc_fraction(DVec2::new(0.3, 1.1), &sq);
        assert!((f - (2.7 / 4.0)).abs() < 1e-12 && (d - 0.1).abs() < 1e-12);
    }

    #[test]
    fn arc_lengths_find_what_a_full_scan_finds() {
        // A wobbly star of 300 vertices (several edges near many points), against
        // the nearest edge of a plain scan: the same edge, to the bit.
        let poly: Vec<DVec2> = (0..300)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 300.0;
                DVec2::new(a.cos(), a.sin()) * (20.0 + 6.0 * (7.0 * a).sin())
            })
            .collect();
        let arcs = ArcLengths::new(&poly);
        let scan = |p: DVec2| {
            let n = poly.len();
            let (mut along, mut best) = (0.0, (0.0, f64::INFINITY));
            for i in 0..n {
                let (q, u) = closest_on_segment(p, poly[i], poly[(i + 1) % n]);
                let len = poly[i].distance(poly[(i + 1) % n]);
                let d2 = q.distance_squared(p);
                if d2 < best.1 {
                    best = (along + u * len, d2);
                }
                along += len;
            }
            (best.0 / along, best.1.sqrt())
        };
        let mut points: Vec<DVec2> = (0..2000)
            .map(|k| {
                let a = k as f64 * 2.399963;
                DVec2::new(a.cos(), a.sin()) * (30.0 * ((k as f64 * 0.618034) % 1.0))
            })
            .collect();
        points.extend(poly.iter().step_by(7).copied());
        for &p in &points {
            assert_eq!(arcs.fraction(p), scan(p), "{p}");
        }
        assert_eq!(ArcLengths::new(&[]).fraction(DVec2::ZERO), (0.0, f64::INFINITY));
        // `within` says what the scan's distance says, at radii about the distance
        // itself (the same value too) as well as far off.
        let (mut near, mut far) = (0, 0);
        for (k, &p) in points.iter().enumerate() {
            let d = scan(p).1;
            for r in [d, d * (1.0 - 1e-12), d * 1.01, d * 0.99, 0.5 * (k % 9) as f64] {
                assert_eq!(arcs.within(p, r), d <= r, "{p} at {r}");
                if d <= r { near += 1 } else { far += 1 }
            }
        }
        assert!(near > 1000 && far > 1000, "{near} {far}");
        assert!(!ArcLengths::new(&[]).within(DVec2::ZERO, 1.0));
    }

    #[test]
    fn fraction_at_maps_vertex_position_to_arc_length() {
        // A 4 x 1 rectangle from (0, 0), counter-clockwise: edges of 4, 1, 4, 1.
        let rect = [DVec2::new(0.0, 0.0), DVec2::new(4.0, 0.0), DVec2::new(4.0, 1.0), DVec2::new(0.0, 1.0)];
        let arcs = ArcLengths::new(&rect);
        for (u, want) in
            [(0.0, 0.0), (0.125, 0.2), (0.25, 0.4), (0.375, 0.45), (0.5, 0.5), (0.875, 0.95), (1.25, 0.4)]
        {
            assert!((arcs.fraction_at(u) - want).abs() < 1e-12, "u = {u}: {}", arcs.fraction_at(u));
        }
        // It agrees with the nearest-point fraction of the same point.
        let p = DVec2::new(4.0, 0.5);
        assert!((arcs.fraction(p).0 - arcs.fraction_at(0.375)).abs() < 1e-12);
        assert_eq!(ArcLengths::new(&[]).fraction_at(0.3), 0.0);
    }

    #[test]
    fn square_area_and_orientation() {
        let mut sq =
            vec![DVec2::new(0.0, 0.0), DVec2::new(0.0, 2.0), DVec2::new(2.0, 2.0), DVec2::new(2.0, 0.0)];
        assert_eq!(signed_area(&sq), -4.0);
        make_ccw(&mut sq);
        assert_eq!(signed_area(&sq), 4.0);
        assert_eq!(perimeter(&sq), 8.0);
        assert!(is_simple(&sq));
    }

    #[test]
    fn bow_tie_is_not_simple() {
        let bow = [DVec2::new(0.0, 0.0), DVec2::new(1.0, 1.0), DVec2::new(1.0, 0.0), DVec2::new(0.0, 1.0)];
        assert!(!is_simple(&bow));
    }

    #[test]
    fn the_sweep_agrees_with_every_pair_of_edges() {
        // A wavy star: simple; then with one vertex pulled across the far side.
        let star = |n: usize| -> Vec<DVec2> {
            (0..n)
                .map(|k| {
                    let a = k as f64 / n as f64 * std::f64::consts::TAU;
                    let r = 1.0 + 0.3 * (7.0 * a).sin() + 0.05 * (91.0 * a).cos();
                    DVec2::new(r * a.cos(), r * a.sin())
                })
                .collect()
        };
        for n in [40, 300, 2500] {
            let simple = star(n);
            assert!(is_simple_by_sweep(&simple), "n = {n}");
            let mut crossed = simple.clone();
            crossed[n / 3] = DVec2::new(-1.5, 0.1);
            assert!(!is_simple_by_sweep(&crossed), "n = {n}");
            if n <= BRUTE_FORCE_VERTICES {
                assert!(is_simple(&simple) && !is_simple(&crossed), "n = {n}: every pair of edges");
            }
        }
        // A million vertices (a contour CSV of a million rows): every pair would take hours.
        assert!(is_simple(&star(1_000_000)));
    }

    #[test]
    fn resample_keeps_perimeter_of_circle() {
        let circle: Vec<DVec2> = (0..1000)
            .map(|k| {
                let a = k as f64 / 1000.0 * std::f64::consts::TAU;
                DVec2::new(a.cos(), a.sin())
            })
            .collect();
        let r = resample_closed(&circle, 100);
        assert_eq!(r.len(), 100);
        let spacing: Vec<f64> = (0..100).map(|i| r[i].distance(r[(i + 1) % 100])).collect();
        let mean = spacing.iter().sum::<f64>() / 100.0;
        assert!(spacing.iter().all(|s| (s - mean).abs() < 1e-3 * mean));
    }

    #[test]
    fn wraps() {
        assert!((wrap_unit(0.9) - -0.1).abs() < 1e-12);
        assert!((wrap_unit(-0.7) - 0.3).abs() < 1e-12);
        assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
    }
}
