//! Bang-bang boundary tracking in the style of Marthaler & Bertozzi.
//!
//! The boat turns left while its dye sensor reads outside and right while it
//! reads inside, at a fixed rate. With the interior on its left, this zig-zags it
//! along the edge counter-clockwise. It needs only the binary reading and the
//! compass, never a position.
//!
//! Three details make it work with a real boat's inertia:
//! - the dye sensor sits ahead of the hull (`[sensing] bow_offset`), which gives
//!   the loop the phase lead it needs: without it the zig-zag grows on a moving
//!   boundary;
//! - inside, once the boat has turned `max_turn` since the last crossing it goes
//!   straight: a straight line always leaves a bounded region, a small circle may
//!   not (outside, turning left always comes back to a region on the left);
//! - until its first crossing, or once it has circled outside for a full turn
//!   without one (the boundary moved away), the boat is *searching*: it turns the
//!   same way on an expanding spiral, starting at its tracking turn radius r₀ and
//!   widening by r₀ per turn. It finds any patch wider than r₀ near the start,
//!   one smaller than its turning circle included, within a few turns.

use std::f64::consts::TAU;

use crate::geometry::wrap_angle;

/// Heading turned outside without a crossing after which the boundary counts as lost.
pub const LOST_AFTER_TURN: f64 = TAU;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BangBangTracker {
    /// Turn rate magnitude while tracking, rad/s.
    pub turn_rate: f64,
    /// Largest heading change inside the region after a crossing, rad.
    pub max_turn: f64,
}

/// Per-boat memory of the tracker.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TrackerState {
    last_inside: Option<bool>,
    /// Compass heading at the last crossing.
    heading_at_crossing: Option<f64>,
    last_heading: Option<f64>,
    /// Heading turned (absolute) since the last crossing, or since the start.
    turned: f64,
}

impl TrackerState {
    pub fn found_boundary(&self) -> bool {
        self.heading_at_crossing.is_some()
    }

    /// Spiral turns made so far, if searching: from the start before the first
    /// crossing, and from when the boundary was lost after it.
    fn search_turns(&self, inside: bool) -> Option<f64> {
        match self.heading_at_crossing {
            None => Some(self.turned / TAU),
            Some(_) if !inside && self.turned > LOST_AFTER_TURN => {
                Some((self.turned - LOST_AFTER_TURN) / TAU)
            }
            Some(_) => None,
        }
    }
}

impl BangBangTracker {
    pub fn new(turn_rate: f64, max_turn: f64) -> Self {
        Self { turn_rate, max_turn }
    }

    /// Commanded yaw rate, rad/s (positive = counter-clockwise = left).
    pub fn yaw_rate(&self, state: &mut TrackerState, inside: bool, heading: f64) -> f64 {
        if let Some(h) = state.last_heading {
            state.turned += wrap_angle(heading - h).abs();
        }
        state.last_heading = Some(heading);
        if state.last_inside.is_some_and(|was| was != inside) {
            state.heading_at_crossing = Some(heading);
            state.turned = 0.0;
        }
        state.last_inside = Some(inside);
        let sign = if inside { -1.0 } else { 1.0 };
        if let Some(turns) = state.search_turns(inside) {
            // Radius r₀ (1 + turns) at constant speed: the rate falls as 1 / (1 + turns).
            return sign * self.turn_rate / (1.0 + turns);
        }
        match state.heading_at_crossing {
            Some(h0) if inside && -wrap_angle(heading - h0) >= self.max_turn => 0.0,
            _ => sign * self.turn_rate,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn searches_then_turns_left_outside_right_inside_with_bounded_turn_inside() {
        let t = BangBangTracker::new(0.4, 1.0);
        let mut s = TrackerState::default();
        // Searching, no turn made yet: the tracking rate, to the left.
        assert!((t.yaw_rate(&mut s, false, 0.0) - 0.4).abs() < 1e-12);
        assert!(!s.found_boundary());
        // Crossing inwards: turn right until 1 rad is turned, then go straight.
        assert_eq!(t.yaw_rate(&mut s, true, 0.0), -0.4);
        assert!(s.found_boundary());
        assert_eq!(t.yaw_rate(&mut s, true, -0.5), -0.4);
        assert_eq!(t.yaw_rate(&mut s, true, -1.2), 0.0);
        // Crossing outwards: turn left, without a bound.
        assert_eq!(t.yaw_rate(&mut s, false, -1.2), 0.4);
        assert_eq!(t.yaw_rate(&mut s, false, 2.0), 0.4);
    }

    #[test]
    fn the_search_spiral_finds_a_small_patch_anywhere_near() {
        use crate::geometry::DVec2;
        // A point boat at 1 m/s with a 2-m turning radius: the arms are 2 m apart,
        // so a patch 2.4 m across, smaller than the turning circle, anywhere within
        // 8 m and outside the first turning circle is found within six turns.
        let t = BangBangTracker::new(0.5, 1.0);
        for k in 0..24 {
            let angle = k as f64 * TAU / 24.0;
            for dist in [4.5, 6.0, 8.0] {
                let centre = DVec2::new(angle.cos(), angle.sin()) * dist;
                let mut s = TrackerState::default();
                let (dt, mut heading, mut p) = (0.01, 0.0f64, DVec2::ZERO);
                let mut found = None;
                for step in 0..(6.0 * TAU * 2.0 * 7.0 / dt) as usize {
                    let inside = (p - centre).length() < 1.2;
                    if inside {
                        found = Some(step as f64 * dt);
                        break;
                    }
                    heading += t.yaw_rate(&mut s, inside, wrap_angle(heading)) * dt;
                    p += DVec2::new(heading.cos(), heading.sin()) * dt;
                }
                assert!(found.is_some(), "patch at {dist} m, {angle:.2} rad not found");
            }
        }
    }

    #[test]
    fn circling_outside_for_a_full_turn_starts_a_new_search() {
        let t = BangBangTracker::new(0.5, 1.0);
        let mut s = TrackerState::default();
        t.yaw_rate(&mut s, false, 0.0);
        t.yaw_rate(&mut s, true, 0.0);
        assert!(s.found_boundary());
        // Outside again, turning left at the full rate for one turn…
        let mut heading = 0.0;
        while heading < LOST_AFTER_TURN {
            assert_eq!(t.yaw_rate(&mut s, false, wrap_angle(heading)), 0.5);
            heading += 0.01;
        }
        // …then the spiral widens.
        for _ in 0..100 {
            heading += 0.01;
            t.yaw_rate(&mut s, false, wrap_angle(heading));
        }
        let w = t.yaw_rate(&mut s, false, wrap_angle(heading + 0.01));
        assert!(w < 0.5 && w > 0.4, "{w}");
    }
}
