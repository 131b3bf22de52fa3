//! The paper's idealised robots (Sec. 6.1): they move exactly on the true
//! boundary, counter-clockwise, at the commanded speed along the curve.
//!
//! Each step the robot is first carried with the boundary (projected onto the
//! new true polygon) and then advanced by u·dt of arc length.

use super::BoatState;
use crate::geometry::{DVec2, closest_on_segment};

/// Segments searched around the previous one when the polygon keeps its size.
const LOCAL_SEARCH: usize = 48;

#[derive(Debug, Clone)]
pub struct KinematicRobot {
    position: DVec2,
    segment: usize,
    vertex_count: usize,
    velocity: DVec2,
    heading: f64,
}

impl KinematicRobot {
    /// A robot at `position`, snapped onto `poly`.
    pub fn new(position: DVec2, poly: &[DVec2]) -> Self {
        let mut r = Self { position, segment: 0, vertex_count: 0, velocity: DVec2::ZERO, heading: 0.0 };
        let (seg, p) = r.project(poly);
        r.segment = seg;
        r.position = p;
        r.vertex_count = poly.len();
        let n = poly.len();
        let d = poly[(seg + 1) % n] - poly[seg];
        r.heading = d.y.atan2(d.x);
        r
    }

    fn project(&self, poly: &[DVec2]) -> (usize, DVec2) {
        let n = poly.len();
        // Segments start..start + count, wrapping round.
        let (start, count) = if n == self.vertex_count && n > 2 * LOCAL_SEARCH {
            ((self.segment + n - LOCAL_SEARCH) % n, 2 * LOCAL_SEARCH)
        } else {
            (0, n)
        };
        let mut best = (0, self.position, f64::INFINITY);
        let mut i = start;
        for _ in 0..count {
            let next = if i + 1 == n { 0 } else { i + 1 };
            let (c, _) = closest_on_segment(self.position, poly[i], poly[next]);
            let d = c.distance_squared(self.position);
            if d < best.2 {
                best = (i, c, d);
            }
            i = next;
        }
        (best.0, best.1)
    }

    /// Follow the boundary to `poly` (the true polygon at the new time), then move `distance` along it.
    pub fn step(&mut self, poly: &[DVec2], distance: f64, dt: f64) {
        let start = self.position;
        let n = poly.len();
        let (mut seg, mut p) = self.project(poly);
        let mut left = distance;
        // Walk counter-clockwise (increasing vertex index on a CCW polygon).
        for _ in 0..=n {
            let b = poly[(seg + 1) % n];
            let d = p.distance(b);
            if d >= left {
                if d > 0.0 {
                    p += (b - p) * (left / d);
                }
                break;
            }
            left -= d;
            p = b;
            seg = (seg + 1) % n;
        }
        self.position = p;
        self.segment = seg;
        self.vertex_count = n;
        self.velocity = if dt > 0.0 { (p - start) / dt } else { DVec2::ZERO };
        let e = poly[(seg + 1) % n] - poly[seg];
        self.heading = e.y.atan2(e.x);
    }

    pub fn state(&self) -> BoatState {
        BoatState { position: self.position, heading: self.heading, velocity: self.velocity, yaw_rate: 0.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circulates_counter_clockwise_at_commanded_speed() {
        let circle: Vec<DVec2> = (0..2000)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 2000.0;
                DVec2::new(a.cos(), a.sin()) * 10.0
            })
            .collect();
        let mut r = KinematicRobot::new(DVec2::new(10.0, 0.0), &circle);
        let (u, dt) = (2.0, 0.1);
        for _ in 0..50 {
            r.step(&circle, u * dt, dt);
        }
        // 10 m of arc on a radius-10 circle = 1 rad counter-clockwise.
        let a = r.state().position.y.atan2(r.state().position.x);
        assert!((a - 1.0).abs() < 1e-3, "{a}");
        assert!((r.state().velocity.length() - u).abs() < 0.01);
    }
}
