//! Bang-bang boundary tracking in the style of Marthaler & Bertozzi.
//!
//! The boat turns left while outside and right while inside, at a fixed rate. With
//! the interior on its left, this zig-zags it along the edge counter-clockwise. It
//! needs only the binary dye reading, never a position.
//!
//! Until the boat has crossed the boundary once it is *searching*: it turns the
//! same way but at `search_rate`, a wide arc, so that a boat starting metres away
//! reaches the edge instead of circling on the spot.

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BangBangTracker {
    /// Turn rate magnitude while tracking, rad/s.
    pub turn_rate: f64,
    /// Turn rate magnitude while searching for the first crossing, rad/s.
    pub search_rate: f64,
}

/// Search arcs turn at this fraction of the tracking rate.
pub const SEARCH_FRACTION: f64 = 0.15;

impl BangBangTracker {
    pub fn new(turn_rate: f64) -> Self {
        Self {
            turn_rate,
            search_rate: SEARCH_FRACTION * turn_rate,
        }
    }

    /// Commanded yaw rate, rad/s (positive = counter-clockwise = left).
    pub fn yaw_rate(&self, inside: bool, found_boundary: bool) -> f64 {
        let rate = if found_boundary {
            self.turn_rate
        } else {
            self.search_rate
        };
        if inside { -rate } else { rate }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turns_left_outside_right_inside() {
        let t = BangBangTracker::new(0.4);
        assert_eq!(t.yaw_rate(false, true), 0.4);
        assert_eq!(t.yaw_rate(true, true), -0.4);
        assert!((t.yaw_rate(false, false) - 0.06).abs() < 1e-12);
    }
}
