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
//! - until its first crossing the boat is *searching* and turns the same way at
//!   `search_rate`, a wide arc, so that a boat starting metres away reaches the edge.

use crate::geometry::wrap_angle;

/// Search arcs turn at this fraction of the tracking rate.
pub const SEARCH_FRACTION: f64 = 0.15;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BangBangTracker {
    /// Turn rate magnitude while tracking, rad/s.
    pub turn_rate: f64,
    /// Turn rate magnitude while searching for the first crossing, rad/s.
    pub search_rate: f64,
    /// Largest heading change inside the region after a crossing, rad.
    pub max_turn: f64,
}

/// Per-boat memory of the tracker.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TrackerState {
    last_inside: Option<bool>,
    /// Compass heading at the last crossing.
    heading_at_crossing: Option<f64>,
}

impl TrackerState {
    pub fn found_boundary(&self) -> bool {
        self.heading_at_crossing.is_some()
    }
}

impl BangBangTracker {
    pub fn new(turn_rate: f64, max_turn: f64) -> Self {
        Self { turn_rate, search_rate: SEARCH_FRACTION * turn_rate, max_turn }
    }

    /// Commanded yaw rate, rad/s (positive = counter-clockwise = left).
    pub fn yaw_rate(&self, state: &mut TrackerState, inside: bool, heading: f64) -> f64 {
        if state.last_inside.is_some_and(|was| was != inside) {
            state.heading_at_crossing = Some(heading);
        }
        state.last_inside = Some(inside);
        let sign = if inside { -1.0 } else { 1.0 };
        match state.heading_at_crossing {
            None => sign * self.search_rate,
            Some(h0) if inside && -wrap_angle(heading - h0) >= self.max_turn => 0.0,
            Some(_) => sign * self.turn_rate,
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
        assert!((t.yaw_rate(&mut s, false, 0.0) - 0.06).abs() < 1e-12);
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
}
