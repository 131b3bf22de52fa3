//! δ's fast path for star-shaped regions.
//!
//! Most boundaries a run scores are star-shaped about the true region's
//! centroid: every ray from it leaves the region once. Two such regions can be
//! compared ray by ray: sweeping the angle past every vertex of both, each
//! sector holds one edge of each, and the area between two segments in a
//! sector is a difference of two triangles (split where they cross). That is
//! one linear merge instead of a general polygon clipper, which was half of a
//! run's time. Regions that are not star-shaped about the point (a folded
//! estimate, a thin advected patch) are left to the clipper.

use crate::geometry::DVec2;

/// A polygon seen from a centre it is star-shaped about: its vertices relative to
/// the centre, counter-clockwise, starting from the first one at or past the +x
/// direction.
pub struct StarOutline {
    rays: Vec<DVec2>,
    /// [`pseudo_angle`] of each ray, increasing.
    keys: Vec<f64>,
}

impl StarOutline {
    /// `None` unless every edge of `polygon` turns the same way about `centre` by
    /// less than half a turn, and all of them together by one turn: exactly the
    /// polygons whose every ray from `centre` leaves them once. Repeated
    /// consecutive vertices (a closing copy of the first) are dropped.
    pub fn new(polygon: &[DVec2], centre: DVec2) -> Option<Self> {
        Self::from_rays(rays_from(polygon, centre)).ok()
    }

    /// [`StarOutline::new`] from the polygon's [`rays_from`] its centre; where they are
    /// not star-shaped, hands them back as they came, for [`super::sweep`].
    pub(super) fn from_rays(mut rays: Vec<DVec2>) -> Result<Self, Vec<DVec2>> {
        if rays.len() < 3 {
            return Err(rays);
        }
        fn turn(rays: &[DVec2], i: usize) -> f64 {
            rays[i].perp_dot(rays[(i + 1) % rays.len()])
        }
        // Every edge turns the way the first does, checked before anything is reversed.
        let way = if turn(&rays, 0) < 0.0 { -1.0 } else { 1.0 };
        if !(0..rays.len()).all(|i| way * turn(&rays, i) > 0.0) {
            return Err(rays);
        }
        if way < 0.0 {
            rays.reverse();
        }
        let keys: Vec<f64> = rays.iter().map(|&r| pseudo_angle(r)).collect();
        // Every step turns counter-clockwise by less than half a turn, so the key
        // falls only where the boundary passes +x: once per turn about the centre.
        let wraps: Vec<usize> = (0..keys.len()).filter(|&i| keys[(i + 1) % keys.len()] < keys[i]).collect();
        let [last] = wraps[..] else {
            if way < 0.0 {
                rays.reverse();
            }
            return Err(rays);
        };
        let first = (last + 1) % rays.len();
        rays.rotate_left(first);
        let mut keys = keys;
        keys.rotate_left(first);
        Ok(Self { rays, keys })
    }

    /// The area, by the triangle fan from the centre.
    pub fn area(&self) -> f64 {
        let n = self.rays.len();
        0.5 * (0..n).map(|i| self.rays[i].perp_dot(self.rays[(i + 1) % n])).sum::<f64>()
    }

    /// The vertices relative to the centre, counter-clockwise from +x.
    pub(super) fn rays(&self) -> &[DVec2] {
        &self.rays
    }

    /// [`pseudo_angle`] of each ray, increasing.
    pub(super) fn keys(&self) -> &[f64] {
        &self.keys
    }

    /// The edge from vertex `i` to the next.
    fn edge(&self, i: usize) -> (DVec2, DVec2) {
        (self.rays[i], self.rays[(i + 1) % self.rays.len()])
    }
}

/// The vertices of `polygon` relative to `centre`, with repeated consecutive ones
/// (a closing copy of the first among them) dropped.
pub(super) fn rays_from(polygon: &[DVec2], centre: DVec2) -> Vec<DVec2> {
    let mut rays: Vec<DVec2> = Vec::with_capacity(polygon.len());
    for &p in polygon {
        let r = p - centre;
        if rays.last() != Some(&r) {
            rays.push(r);
        }
    }
    while rays.len() > 1 && rays.first() == rays.last() {
        rays.pop();
    }
    rays
}

/// Area of the symmetric difference of two regions star-shaped about the same
/// centre.
pub fn xor_area(a: &StarOutline, b: &StarOutline) -> f64 {
    let (n, m) = (a.rays.len(), b.rays.len());
    // The sweep starts in the sector that wraps past +x: from the last vertex of
    // either outline, with each outline's last edge.
    let (mut edge_a, mut edge_b) = (n - 1, m - 1);
    let mut from = if a.keys[n - 1] >= b.keys[m - 1] { a.rays[n - 1] } else { b.rays[m - 1] };
    let (mut i, mut j) = (0, 0);
    let mut sum = 0.0;
    while i < n || j < m {
        let take_a = j == m || (i < n && a.keys[i] <= b.keys[j]);
        let to = if take_a { a.rays[i] } else { b.rays[j] };
        sum += sector_xor(from, to, a.edge(edge_a), b.edge(edge_b));
        if take_a {
            edge_a = i;
            i += 1;
        } else {
            edge_b = j;
            j += 1;
        }
        from = to;
    }
    sum
}

/// Area between two edges within the sector from ray `d0` to ray `d1`, each
/// edge spanning the whole sector.
pub(super) fn sector_xor(d0: DVec2, d1: DVec2, a: (DVec2, DVec2), b: (DVec2, DVec2)) -> f64 {
    let (ta0, ta1, tb0, tb1) = (reach(d0, a), reach(d1, a), reach(d0, b), reach(d1, b));
    let (a0, a1, b0, b1) = (d0 * ta0, d1 * ta1, d0 * tb0, d1 * tb1);
    if (ta0 - tb0) * (ta1 - tb1) >= 0.0 {
        // One triangle holds the other.
        return 0.5 * (a0.perp_dot(a1) - b0.perp_dot(b1)).abs();
    }
    // The edges cross at x: two thin triangles meeting there.
    let (ea, eb) = (a1 - a0, b1 - b0);
    let x = a0 + ea * ((b0 - a0).perp_dot(eb) / ea.perp_dot(eb));
    0.5 * ((a0 - b0).perp_dot(x).abs() + (a1 - b1).perp_dot(x).abs())
}

/// Where the ray along `d` meets the line through the edge `(p, q)`, as a multiple
/// of `d`.
pub(super) fn reach(d: DVec2, (p, q): (DVec2, DVec2)) -> f64 {
    let e = q - p;
    p.perp_dot(e) / d.perp_dot(e)
}

/// A number that grows with the angle of `v` from +x over one turn, in [0, 4):
/// it orders directions as the angle does, without trigonometry.
pub(super) fn pseudo_angle(v: DVec2) -> f64 {
    let p = v.x / (v.x.abs() + v.y.abs());
    if v.y < 0.0 { 3.0 + p } else { 1.0 - p }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::test_shapes::square;

    fn blob(n: usize, r: f64, centre: DVec2, lobes: f64, wobble: f64, phase: f64) -> Vec<DVec2> {
        (0..n)
            .map(|i| {
                let a = i as f64 / n as f64 * std::f64::consts::TAU + phase;
                centre + DVec2::from_angle(a) * r * (1.0 + wobble * (lobes * a).sin())
            })
            .collect()
    }

    fn shoelace(p: &[DVec2]) -> f64 {
        0.5 * (0..p.len()).map(|i| p[i].perp_dot(p[(i + 1) % p.len()])).sum::<f64>()
    }

    #[test]
    fn pseudo_angle_orders_like_the_angle() {
        let keys: Vec<f64> = (0..720)
            .map(|k| pseudo_angle(DVec2::from_angle(k as f64 / 720.0 * std::f64::consts::TAU)))
            .collect();
        assert!(keys.windows(2).all(|w| w[0] < w[1]), "{keys:?}");
        assert!(keys[0] == 0.0 && keys[719] < 4.0);
    }

    #[test]
    fn star_shaped_outlines_are_recognised() {
        let c = DVec2::new(3.0, -2.0);
        let b = blob(300, 20.0, c, 3.0, 0.2, 0.3);
        let s = StarOutline::new(&b, c).expect("a wobbly circle about its centre");
        assert!((s.area() - shoelace(&b)).abs() < 1e-9 * s.area());
        // Clockwise, and with a closing copy of the first vertex: the same region.
        let mut cw = b.clone();
        cw.push(b[0]);
        cw.reverse();
        assert!((StarOutline::new(&cw, c).unwrap().area() - s.area()).abs() < 1e-9 * s.area());
    }

    #[test]
    fn other_outlines_are_refused() {
        let c = DVec2::ZERO;
        // Centre outside the region.
        assert!(StarOutline::new(&blob(100, 1.0, DVec2::new(5.0, 0.0), 0.0, 0.0, 0.0), c).is_none());
        // Deep lobes fold back past the centre's rays.
        assert!(StarOutline::new(&blob(400, 10.0, c, 5.0, 1.4, 0.0), c).is_none());
        // A curve that winds twice.
        let twice: Vec<DVec2> =
            (0..200).map(|i| DVec2::from_angle(i as f64 / 100.0 * std::f64::consts::TAU)).collect();
        assert!(StarOutline::new(&twice, c).is_none());
        // A bow tie.
        let bow =
            [DVec2::new(-1.0, -1.0), DVec2::new(1.0, 1.0), DVec2::new(1.0, -1.0), DVec2::new(-1.0, 1.0)];
        assert!(StarOutline::new(&bow, c).is_none());
        // Too few distinct vertices.
        assert!(StarOutline::new(&[DVec2::X, DVec2::Y, DVec2::X], c).is_none());
    }

    /// Two squares, offset: the XOR is known in closed form.
    #[test]
    fn xor_of_offset_squares() {
        let c = DVec2::new(0.1, 0.05);
        let a = StarOutline::new(&square(0.0, 0.0, 1.0), c).unwrap();
        let b = StarOutline::new(&square(0.5, 0.25, 1.0), c).unwrap();
        // Overlap 1.5 × 1.75; XOR = 4 + 4 − 2 × 2.625.
        assert!((xor_area(&a, &b) - 2.75).abs() < 1e-12, "{}", xor_area(&a, &b));
        assert!((xor_area(&b, &a) - 2.75).abs() < 1e-12);
        assert!(xor_area(&a, &a).abs() < 1e-12);
        // One inside the other: the difference of the areas.
        let small = StarOutline::new(&square(0.0, 0.0, 0.5), c).unwrap();
        assert!((xor_area(&a, &small) - 3.0).abs() < 1e-12);
    }
}
