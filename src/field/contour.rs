//! A closed contour with fast inside and signed-distance queries.
//!
//! Queries go through a parry2d `Polyline` (a BVH over the segments), so a
//! boat can ask "am I inside?" every physics step at O(log n) cost.

use parry2d::math::Vector as PVec;
use parry2d::shape::Polyline;

use crate::geometry::{DVec2, make_ccw};

#[derive(Clone)]
pub struct Contour {
    vertices: Vec<DVec2>,
    shape: Polyline,
}

impl std::fmt::Debug for Contour {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Contour").field("vertices", &self.vertices.len()).finish()
    }
}

impl Contour {
    /// Build from vertices in either orientation; a repeated closing vertex is dropped.
    pub fn new(vertices: Vec<DVec2>) -> Self {
        Self::from_prepared(prepared(vertices))
    }

    fn from_prepared(vertices: Vec<DVec2>) -> Self {
        let n = vertices.len() as u32;
        let idx: Vec<[u32; 2]> = (0..n).map(|i| [i, (i + 1) % n]).collect();
        let shape = Polyline::new(parry_points(&vertices), Some(idx));
        Self { vertices, shape }
    }

    /// The same contour with its vertices moved (a field advancing in time). With as
    /// many vertices as before, the BVH is refitted to them rather than rebuilt:
    /// an advected contour moves a little each step, and rebuilding was a tenth of
    /// its run's time.
    pub fn move_to(&mut self, vertices: Vec<DVec2>) {
        let vertices = prepared(vertices);
        if vertices.len() != self.vertices.len() {
            *self = Self::from_prepared(vertices);
            return;
        }
        self.shape.set_vertices(&parry_points(&vertices));
        self.vertices = vertices;
    }

    pub fn vertices(&self) -> &[DVec2] {
        &self.vertices
    }

    /// Signed distance (negative inside) and the closest boundary point.
    pub fn signed_distance(&self, p: DVec2) -> (f64, DVec2) {
        let (proj, _) =
            self.shape.project_local_point_assuming_solid_interior_ccw(PVec::new(p.x as f32, p.y as f32));
        let closest = DVec2::new(proj.point.x as f64, proj.point.y as f64);
        let d = p.distance(closest);
        (if proj.is_inside { -d } else { d }, closest)
    }

    pub fn inside(&self, p: DVec2) -> bool {
        self.signed_distance(p).0 < 0.0
    }

    /// Outward unit normal of the boundary nearest to `p`.
    pub fn outward_normal(&self, p: DVec2) -> DVec2 {
        let (d, c) = self.signed_distance(p);
        if d.abs() > 1e-9 {
            return ((p - c) * d.signum()).normalize_or_zero();
        }
        // On the boundary: use the nearest segment's normal (right of a CCW edge).
        let (i, _) = self.nearest_segment(p);
        let n = self.vertices.len();
        let e = self.vertices[(i + 1) % n] - self.vertices[i];
        DVec2::new(e.y, -e.x).normalize_or_zero()
    }

    /// Index of the nearest segment and the distance to it (brute force, for rare use).
    pub fn nearest_segment(&self, p: DVec2) -> (usize, f64) {
        crate::geometry::nearest_edge(p, &self.vertices)
    }
}

/// The vertices as a contour keeps them: without a repeated closing vertex,
/// counter-clockwise.
fn prepared(mut vertices: Vec<DVec2>) -> Vec<DVec2> {
    if vertices.len() > 1 && vertices[0].distance(vertices[vertices.len() - 1]) < 1e-12 {
        vertices.pop();
    }
    make_ccw(&mut vertices);
    vertices
}

/// The vertices in parry's (f32) points.
fn parry_points(vertices: &[DVec2]) -> Vec<PVec> {
    vertices.iter().map(|v| PVec::new(v.x as f32, v.y as f32)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wobbly(n: usize, phase: f64) -> Vec<DVec2> {
        (0..n)
            .map(|i| {
                let a = i as f64 / n as f64 * std::f64::consts::TAU;
                DVec2::from_angle(a) * (10.0 + 2.0 * (3.0 * a + phase).sin())
            })
            .collect()
    }

    /// A moved contour answers as one built afresh from the same vertices, whether
    /// its BVH was refitted (same count) or rebuilt (another count): to the f32
    /// precision the queries run in (another tree may settle a near tie of two
    /// segments the other way).
    #[test]
    fn moved_contour_answers_as_a_new_one() {
        let mut moved = Contour::new(wobbly(200, 0.0));
        for (n, phase) in [(200, 0.3), (200, 1.1), (230, 1.5), (230, 2.5)] {
            moved.move_to(wobbly(n, phase));
            let fresh = Contour::new(wobbly(n, phase));
            assert_eq!(moved.vertices(), fresh.vertices());
            for k in 0..400 {
                let p = DVec2::new(-15.0 + 0.075 * k as f64, 13.0 * (0.37 * k as f64).sin());
                let ((a, _), (b, _)) = (moved.signed_distance(p), fresh.signed_distance(p));
                assert!((a - b).abs() <= 1e-5, "n = {n}, p = {p}: {a} vs {b}");
                assert_eq!(moved.inside(p), fresh.inside(p), "n = {n}, p = {p}");
            }
        }
    }

    #[test]
    fn square_signed_distance() {
        let c = Contour::new(vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(0.0, 2.0),
            DVec2::new(2.0, 2.0),
            DVec2::new(2.0, 0.0),
        ]);
        let (d, _) = c.signed_distance(DVec2::new(1.0, 1.5));
        assert!((d + 0.5).abs() < 1e-6);
        let (d, _) = c.signed_distance(DVec2::new(3.0, 1.0));
        assert!((d - 1.0).abs() < 1e-6);
        assert!(c.inside(DVec2::new(0.1, 0.1)));
        assert!(!c.inside(DVec2::new(-0.1, 0.1)));
        let n = c.outward_normal(DVec2::new(2.5, 1.0));
        assert!((n - DVec2::X).length() < 1e-6);
    }
}
