//! Cutting a robot's path where its predecessor's ż line crosses it (Sec. 3.2).
//!
//! The line through the predecessor's latest sample z_{i−1}, along ż_{i−1}, is
//! intersected with the robot's own path P_i. Only the part of the line within
//! `radius` of z_{i−1} counts, so that the far side of the region is never taken
//! for the near one. Of several crossings the most recent is used (the paper's
//! first special case), among those near z_{i−1}: within [`NEAR_BAND`]·`radius` of
//! the nearest. On a boundary hardly wider than the radius the line reaches the
//! far side, whose stretch of path is the newer one; once the loop's length is
//! known, nothing further than [`reach_on_a_loop`] of it counts. Where ż = 0, or
//! the line misses the path (a static boundary, a tangential ż), the nearest point
//! of the path to z_{i−1} is used if it lies within `radius`/2 and is not the
//! path's oldest end (the paper's second special case, p_i = z_{i−1}).
//!
//! A fast boundary moves further than the fixed radius between two neighbours'
//! passes. After enclosure, where ż is the measured boundary velocity and the fixed
//! radius finds nothing, [`find_cut_drifting`] lets the line reach as far as the
//! boundary has moved since the robot laid each segment.

use std::collections::VecDeque;

use crate::geometry::{DVec2, closest_on_segment, segment_intersection};

/// Allowance on the boundary's drift since a segment was laid: ż changes along the
/// way and the track is not exactly where the boundary was.
pub const DRIFT_MARGIN: f64 = 1.5;

/// How much further from z than the nearest crossing, as a share of the radius, a
/// crossing may lie and still count as the same pass of the boundary: a zig-zag's
/// crossings spread over its tracking band, the far side lies a region's width away.
pub const NEAR_BAND: f64 = 0.5;

/// One point of a robot's path, with its curve parameter once one is assigned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    pub t: f64,
    /// Where it is: where it was laid, or where the water has carried it since
    /// (see [`super::CooperativeSampler::carry_paths`]). Cuts and labels use it.
    pub p: DVec2,
    /// Where it was laid, at `t`: where the sample is.
    pub laid: DVec2,
    /// The time `p` is for.
    pub carried_to: f64,
    /// Unwrapped curve parameter; NaN before the initial parameterization.
    pub s: f64,
    /// A real sample (true) or a point interpolated at a cut (false).
    pub observed: bool,
}

impl PathPoint {
    /// A point laid at `p` at time `t`, not yet carried.
    pub fn laid(t: f64, p: DVec2, s: f64, observed: bool) -> Self {
        PathPoint { t, p, laid: p, carried_to: t, s, observed }
    }
}

/// Where a path is cut: segment `index` (from point index to index+1), fraction `u`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cut {
    pub index: usize,
    pub u: f64,
    pub point: DVec2,
}

impl Cut {
    /// The path point at the cut, with t and s interpolated.
    pub fn interpolate(&self, path: &VecDeque<PathPoint>) -> PathPoint {
        let a = path[self.index];
        let b = path[(self.index + 1).min(path.len() - 1)];
        PathPoint {
            t: a.t + (b.t - a.t) * self.u,
            p: self.point,
            // Where the cut point was laid: moved back as far as its neighbours were
            // carried (exactly itself while the path is not carried).
            laid: self.point + (a.laid - a.p) * (1.0 - self.u) + (b.laid - b.p) * self.u,
            carried_to: a.carried_to.max(b.carried_to),
            s: a.s + (b.s - a.s) * self.u,
            observed: self.u == 0.0 && a.observed,
        }
    }
}

/// Find the cut of `path` (oldest first) by the line through `z` along `zdot`.
pub fn find_cut(path: &VecDeque<PathPoint>, z: DVec2, zdot: DVec2, radius: f64) -> Option<Cut> {
    find_cut_within(path, z, zdot, radius, f64::INFINITY)
}

/// [`find_cut`], counting only what lies within `limit` of `z` (crossings, and the
/// nearest point): on a loop hardly wider than the radius, the line would reach its
/// far side (see [`reach_on_a_loop`]).
pub fn find_cut_within(
    path: &VecDeque<PathPoint>,
    z: DVec2,
    zdot: DVec2,
    radius: f64,
    limit: f64,
) -> Option<Cut> {
    if path.len() < 2 {
        return None;
    }
    crossing(path, z, zdot, radius, |_| radius, limit).or_else(|| nearest(path, z, radius.min(limit)))
}

/// How far from z a cut may lie on a loop of length `length`: half the radius of a
/// circle that long, `length` / 4π. A line through a point of a circle, along its
/// normal, then stops halfway to the centre. Paths hug the edge far closer than that
/// (the tank's by 2–5 cm, against 0.12 m on the recorded dye at half its size).
pub fn reach_on_a_loop(length: f64) -> f64 {
    length / (4.0 * std::f64::consts::PI)
}

/// [`find_cut`], and where it finds nothing and `now` (the time of `z`) is given, the
/// line again with `zdot` taken as the boundary's measured velocity: a segment laid
/// at t may then cross it up to [`DRIFT_MARGIN`]·|ż|·(now − t) further from `z`,
/// since the boundary has moved about |ż|·(now − t) since. Without this a fast
/// boundary outruns the fixed radius when neighbours are seconds apart, and each
/// uncut path makes its ℓ_i, and so every s after it, too large.
///
/// The fixed radius counts only what lies within `limit` of `z` ([`find_cut_within`]).
pub fn find_cut_drifting(
    path: &VecDeque<PathPoint>,
    z: DVec2,
    zdot: DVec2,
    radius: f64,
    limit: f64,
    now: Option<f64>,
) -> Option<Cut> {
    find_cut_within(path, z, zdot, radius, limit).or_else(|| {
        let now = now.filter(|_| path.len() >= 2)?;
        let speed = DRIFT_MARGIN * zdot.length();
        crossing(path, z, zdot, radius, |t| radius + speed * (now - t).max(0.0), f64::INFINITY)
    })
}

/// The most recent crossing of the line through `z` along `zdot` that lies within
/// [`NEAR_BAND`]·`radius` of the nearest one, where the line reaches `reach(t)`
/// either side of `z` for a segment whose older end was laid at t, and no further
/// than `limit`.
fn crossing(
    path: &VecDeque<PathPoint>,
    z: DVec2,
    zdot: DVec2,
    radius: f64,
    reach: impl Fn(f64) -> f64,
    limit: f64,
) -> Option<Cut> {
    let dir = zdot.normalize_or_zero();
    if dir == DVec2::ZERO {
        return None;
    }
    // Newest first, each with its distance from z.
    let crossings: Vec<(Cut, f64)> = (0..path.len() - 1)
        .rev()
        .filter_map(|i| {
            let (p, q) = (path[i].p, path[i + 1].p);
            let r = reach(path[i].t);
            segment_intersection(z - dir * r, z + dir * r, p, q)
                .map(|(u, v)| (Cut { index: i, u: v, point: p.lerp(q, v) }, ((2.0 * u - 1.0) * r).abs()))
        })
        .filter(|(_, d)| *d <= limit)
        .collect();
    // A path cut by this line before starts on it, though rounding may put the start
    // just outside its first segment: that is the near pass, found or not. Missed, a
    // line repeated (no new crossing from the predecessor) cut at its far reach.
    let start = starts_on_line(path, z, dir, reach(path[0].t).min(limit)).unwrap_or(f64::INFINITY);
    let nearest = crossings.iter().map(|(_, d)| *d).fold(start, f64::min);
    crossings.into_iter().find(|(_, d)| *d <= nearest + NEAR_BAND * radius).map(|(c, _)| c)
}

/// The distance from `z` along the line of the path's first point, if that point lies
/// on the line (to rounding) within `reach` of `z`.
fn starts_on_line(path: &VecDeque<PathPoint>, z: DVec2, dir: DVec2, reach: f64) -> Option<f64> {
    let w = path[0].p - z;
    let (along, off) = (w.dot(dir), w.perp_dot(dir));
    let scale = reach.max(path[0].p.distance(path[1].p));
    (off.abs() <= 1e-9 * scale && along.abs() <= reach).then_some(along.abs())
}

/// The nearest point counts only if the predecessor has reached the path: not its
/// oldest end, and within half the radius (a boat's tracking band, not a gap).
fn nearest(path: &VecDeque<PathPoint>, z: DVec2, radius: f64) -> Option<Cut> {
    let mut best: Option<(Cut, f64)> = None;
    for i in (0..path.len() - 1).rev() {
        let (c, u) = closest_on_segment(z, path[i].p, path[i + 1].p);
        let d = c.distance(z);
        if best.is_none_or(|(_, bd)| d < bd) {
            best = Some((Cut { index: i, u, point: c }, d));
        }
    }
    best.filter(|(c, d)| *d <= 0.5 * radius && (c.index > 0 || c.u > 0.0)).map(|(c, _)| c)
}

/// Drop everything older than the cut and start the path at the cut point.
pub fn apply_cut(path: &mut VecDeque<PathPoint>, cut: &Cut) {
    let start = cut.interpolate(path);
    path.drain(..=cut.index);
    if path.front().is_none_or(|f| f.p.distance(start.p) > 1e-12) {
        path.push_front(start);
    }
}

pub fn path_length(path: &VecDeque<PathPoint>) -> f64 {
    path.iter().zip(path.iter().skip(1)).map(|(a, b)| a.p.distance(b.p)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line_path(n: usize) -> VecDeque<PathPoint> {
        (0..n).map(|k| PathPoint::laid(k as f64, DVec2::new(k as f64, 0.0), k as f64 * 0.1, true)).collect()
    }

    #[test]
    fn cuts_at_line_crossing_and_interpolates() {
        let mut path = line_path(10);
        let cut = find_cut(&path, DVec2::new(3.5, 1.0), DVec2::new(0.0, -1.0), 5.0).unwrap();
        assert_eq!(cut.index, 3);
        assert!((cut.u - 0.5).abs() < 1e-12);
        apply_cut(&mut path, &cut);
        assert!((path[0].p.x - 3.5).abs() < 1e-12);
        assert!((path[0].s - 0.35).abs() < 1e-12);
        assert!((path_length(&path) - 5.5).abs() < 1e-12);
    }

    #[test]
    fn most_recent_of_several_crossings() {
        // A path that crosses x = 2 three times.
        let pts = [(0.0, 0.0), (3.0, 0.0), (3.0, 1.0), (1.0, 1.0), (1.0, 2.0), (3.0, 2.0)];
        let path: VecDeque<PathPoint> = pts
            .iter()
            .enumerate()
            .map(|(k, &(x, y))| PathPoint::laid(k as f64, DVec2::new(x, y), 0.0, true))
            .collect();
        let cut = find_cut(&path, DVec2::new(2.0, 1.0), DVec2::new(0.0, 1.0), 5.0).unwrap();
        assert_eq!(cut.index, 4);
    }

    #[test]
    fn a_newer_pass_on_the_far_side_is_not_taken_for_the_near_one() {
        // A small loop: the path passes x = 2 at y = 0 (older), then at y = 0.9 (newer),
        // and the predecessor at (2, 0.05) has a line that reaches both.
        let pts = [(1.0, 0.0), (3.0, 0.0), (3.0, 0.9), (1.0, 0.9)];
        let path: VecDeque<PathPoint> = pts
            .iter()
            .enumerate()
            .map(|(k, &(x, y))| PathPoint::laid(k as f64, DVec2::new(x, y), 0.0, true))
            .collect();
        let z = DVec2::new(2.0, 0.05);
        let cut = find_cut(&path, z, DVec2::new(0.0, 1.0), 1.0).unwrap();
        assert_eq!(cut.index, 0);
        assert!((cut.point - DVec2::new(2.0, 0.0)).length() < 1e-12);
        // Cut there, the path starts on the line, and the same line cuts it there again.
        let mut cut_path = path.clone();
        apply_cut(&mut cut_path, &find_cut(&path, z, DVec2::new(0.0, 1.0), 1.0).unwrap());
        let again = find_cut(&cut_path, z, DVec2::new(0.0, 1.0), 1.0).unwrap();
        assert_eq!((again.index, again.u), (0, 0.0));
        // Rounding put the start just off the line, outside its first segment: still
        // the near pass, and the far one is not taken (nor is the path's oldest end).
        cut_path[0].p.x += 1e-13;
        assert_eq!(find_cut(&cut_path, z, DVec2::new(0.0, 1.0), 1.0), None);
        // Both passes near z (within half the radius of each other): the newer one.
        let cut = find_cut(&path, DVec2::new(2.0, 0.45), DVec2::new(0.0, 1.0), 1.0).unwrap();
        assert_eq!(cut.index, 2);
    }

    #[test]
    fn on_a_small_loop_the_line_stops_short_of_the_far_side() {
        // Most of a circle of radius 1, from just past (1, 0) round to (0, −1): the
        // predecessor at (1.02, 0) has not been passed yet, and its normal line,
        // reaching 2.5, crosses only the far side at (−1, 0).
        let path: VecDeque<PathPoint> = (0..=40)
            .map(|k| {
                let a = 0.05 + (1.5 * std::f64::consts::PI - 0.05) * k as f64 / 40.0;
                PathPoint::laid(k as f64, DVec2::new(a.cos(), a.sin()), 0.0, true)
            })
            .collect();
        let limit = reach_on_a_loop(std::f64::consts::TAU);
        assert!((limit - 0.5).abs() < 1e-12, "half the radius: {limit}");
        let (z, zdot) = (DVec2::new(1.02, 0.0), DVec2::new(1.0, 0.0));
        let far = find_cut(&path, z, zdot, 2.5).unwrap();
        assert!((far.point - DVec2::new(-1.0, 0.0)).length() < 1e-2, "{:?}", far.point);
        assert_eq!(find_cut_within(&path, z, zdot, 2.5, limit), None);
        // Once the path reaches past the line, its near crossing.
        let mut reached = path.clone();
        reached.push_front(PathPoint::laid(-1.0, DVec2::new(1.0, -0.05), 0.0, true));
        let near = find_cut_within(&reached, z, zdot, 2.5, limit).unwrap();
        assert!(near.index == 0 && (near.point.x - 1.0).abs() < 2e-3, "{:?}", near.point);
    }

    #[test]
    fn a_measured_zdot_reaches_as_far_as_the_boundary_drifted() {
        // Laid at t = 0; at t = 10 the boundary, moving at 5 m/s, is 50 m further on.
        let path: VecDeque<PathPoint> =
            line_path(10).into_iter().map(|p| PathPoint { t: 0.0, ..p }).collect();
        let (z, zdot) = (DVec2::new(3.5, 50.0), DVec2::new(0.0, 5.0));
        assert!(find_cut(&path, z, zdot, 5.0).is_none());
        assert!(
            find_cut_drifting(&path, z, zdot, 5.0, f64::INFINITY, None).is_none(),
            "no time: the fixed radius"
        );
        // 5 + 1.5 · 5 m/s · 10 s = 80 m of reach.
        let cut = find_cut_drifting(&path, z, zdot, 5.0, f64::INFINITY, Some(10.0)).unwrap();
        assert_eq!(cut.index, 3);
        assert!((cut.point - DVec2::new(3.5, 0.0)).length() < 1e-12);
        assert!(
            find_cut_drifting(&path, DVec2::new(3.5, 90.0), zdot, 5.0, f64::INFINITY, Some(10.0)).is_none()
        );
        // Within the fixed radius the drift changes nothing.
        let near = DVec2::new(3.5, 1.0);
        assert_eq!(
            find_cut_drifting(&path, near, zdot, 5.0, f64::INFINITY, Some(10.0)),
            find_cut(&path, near, zdot, 5.0)
        );
    }

    #[test]
    fn zero_zdot_uses_nearest_point_and_radius_limits() {
        let path = line_path(10);
        let cut = find_cut(&path, DVec2::new(4.2, 0.3), DVec2::ZERO, 1.0).unwrap();
        // Behind the path's start: the predecessor has not reached it yet.
        assert!(find_cut(&path, DVec2::new(-0.2, 0.0), DVec2::ZERO, 1.0).is_none());
        assert!((cut.point - DVec2::new(4.2, 0.0)).length() < 1e-12);
        assert!(find_cut(&path, DVec2::new(4.2, 3.0), DVec2::ZERO, 1.0).is_none());
        assert!(find_cut(&path, DVec2::new(4.2, 3.0), DVec2::new(0.0, 1.0), 1.0).is_none());
    }
}
