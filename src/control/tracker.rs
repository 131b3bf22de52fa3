//! Bang-bang boundary tracking in the style of Marthaler & Bertozzi.
//!
//! The boat turns left while its dye sensor reads outside and right while it
//! reads inside, at a fixed rate. With the interior on its left, this zig-zags it
//! along the edge counter-clockwise. Tracking needs only the binary reading and
//! the compass; the GPS fix serves only to find the way back (homing, below).
//!
//! Four details make it work with a real boat's inertia:
//! - the dye sensor sits ahead of the hull (`[sensing] bow_offset`), which gives
//!   the loop the phase lead it needs: without it the zig-zag grows on a moving
//!   boundary;
//! - inside, once the boat has turned `max_turn` since the last crossing it goes
//!   straight: a straight line always leaves a bounded region, a small circle may
//!   not (outside, turning left always comes back to a region on the left);
//! - *homing*: outside, once it has turned half a turn since crossing out, the
//!   boat keeps turning left only until it faces the fix where it crossed, then
//!   steers straight for it. Where the edge folds (a filament of an advected
//!   patch) the left turn's full circle can miss the region, while the crossing
//!   point was on the edge moments ago. A boat without a fix circles, and so
//!   does every boat with `homing` off (`[boat] homing = false`);
//! - until its first crossing, or once it has circled outside for a full turn
//!   without one, or reached its crossing point without finding dye (the
//!   boundary moved away), the boat is *searching*: it turns the same way on an
//!   expanding spiral, starting at its tracking turn radius r₀ and widening by r₀
//!   per turn. It finds any patch wider than r₀ near the start, one smaller than
//!   its turning circle included, within a few turns.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use crate::geometry::{DVec2, wrap_angle};

/// Heading turned outside without a crossing after which the boundary counts as lost.
pub const LOST_AFTER_TURN: f64 = TAU;

/// Heading turned outside after a crossing from which the boat homes on the
/// crossing point. On a circle the command is the plain left turn until about
/// 1.78π at the Heron's rate (the point lies further left than the rate allows),
/// so the start matters little: π and 1.25π gave the same runs.
pub const HOME_AFTER_TURN: f64 = PI;

/// Yaw rate per radian of bearing error while homing, 1/s.
const HOME_GAIN: f64 = 1.0;

/// Homing gives up, and the search spiral starts, once the crossing point is
/// abeam or behind within this distance, m: the boat reached it, or passed it by
/// on a noisy fix, without finding dye. It is larger than the turning circle, so
/// the boat cannot orbit the point.
const HOME_PASSED: f64 = 3.0;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BangBangTracker {
    /// Turn rate magnitude while tracking, rad/s.
    pub turn_rate: f64,
    /// Largest heading change inside the region after a crossing, rad.
    pub max_turn: f64,
    /// Home on the last crossing point (see the module doc); on by default.
    pub homing: bool,
}

/// What the tracker last commanded, for the timeline.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum TrackerMode {
    /// On the search spiral before the first crossing.
    #[default]
    Acquiring,
    /// On the search spiral after losing the boundary.
    Searching,
    /// Zig-zagging on the edge: the bang-bang turn, or straight after `max_turn`.
    Tracking,
    /// Steering for the last crossing point (a command other than the plain left turn).
    Homing,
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
    /// The GPS fix at the last crossing, if there was one.
    fix_at_crossing: Option<DVec2>,
    mode: TrackerMode,
}

impl TrackerState {
    pub fn found_boundary(&self) -> bool {
        self.heading_at_crossing.is_some()
    }

    /// What the last command was.
    pub fn mode(&self) -> TrackerMode {
        self.mode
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
        Self { turn_rate, max_turn, homing: true }
    }

    /// Commanded yaw rate, rad/s (positive = counter-clockwise = left), from the
    /// dye reading, the compass heading and the GPS fix (None without one).
    pub fn yaw_rate(&self, state: &mut TrackerState, inside: bool, heading: f64, fix: Option<DVec2>) -> f64 {
        if let Some(h) = state.last_heading {
            state.turned += wrap_angle(heading - h).abs();
        }
        state.last_heading = Some(heading);
        if state.last_inside.is_some_and(|was| was != inside) {
            state.heading_at_crossing = Some(heading);
            state.turned = 0.0;
            state.fix_at_crossing = fix;
        }
        state.last_inside = Some(inside);
        let sign = if inside { -1.0 } else { 1.0 };
        if self.homing
            && !inside
            && let Some(yaw) = self.home(state, heading, fix)
        {
            state.mode = if yaw < self.turn_rate { TrackerMode::Homing } else { TrackerMode::Tracking };
            return yaw;
        }
        if let Some(turns) = state.search_turns(inside) {
            state.mode = if state.found_boundary() { TrackerMode::Searching } else { TrackerMode::Acquiring };
            // Radius r₀ (1 + turns) at constant speed: the rate falls as 1 / (1 + turns).
            return sign * self.turn_rate / (1.0 + turns);
        }
        state.mode = TrackerMode::Tracking;
        match state.heading_at_crossing {
            Some(h0) if inside && -wrap_angle(heading - h0) >= self.max_turn => 0.0,
            _ => sign * self.turn_rate,
        }
    }

    /// Outside, between half a turn and a full turn since crossing out: steer for
    /// the crossing point, never faster than the tracking rate. Once it is reached
    /// or passed the boundary counts as lost (a full turn made), and the spiral
    /// starts there.
    fn home(&self, state: &mut TrackerState, heading: f64, fix: Option<DVec2>) -> Option<f64> {
        let (home, here) = (state.fix_at_crossing?, fix?);
        if state.turned <= HOME_AFTER_TURN || state.turned >= LOST_AFTER_TURN {
            return None;
        }
        let to_home = home - here;
        let bearing_error = wrap_angle(to_home.y.atan2(to_home.x) - heading);
        if to_home.length() < HOME_PASSED && bearing_error.abs() > FRAC_PI_2 {
            state.turned = state.turned.max(LOST_AFTER_TURN);
            return None;
        }
        Some((HOME_GAIN * bearing_error).clamp(-self.turn_rate, self.turn_rate))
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
        assert!((t.yaw_rate(&mut s, false, 0.0, None) - 0.4).abs() < 1e-12);
        assert!(!s.found_boundary());
        // Crossing inwards: turn right until 1 rad is turned, then go straight.
        assert_eq!(t.yaw_rate(&mut s, true, 0.0, None), -0.4);
        assert!(s.found_boundary());
        assert_eq!(t.yaw_rate(&mut s, true, -0.5, None), -0.4);
        assert_eq!(t.yaw_rate(&mut s, true, -1.2, None), 0.0);
        // Crossing outwards: turn left, without a bound.
        assert_eq!(t.yaw_rate(&mut s, false, -1.2, None), 0.4);
        assert_eq!(t.yaw_rate(&mut s, false, 2.0, None), 0.4);
    }

    #[test]
    fn the_search_spiral_finds_a_small_patch_anywhere_near() {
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
                    heading += t.yaw_rate(&mut s, inside, wrap_angle(heading), None) * dt;
                    p += DVec2::new(heading.cos(), heading.sin()) * dt;
                }
                assert!(found.is_some(), "patch at {dist} m, {angle:.2} rad not found");
            }
        }
    }

    /// A point boat at 1 m/s and 0.5 rad/s (r₀ = 2 m) in a current `drift`, from
    /// just inside `region` heading east (+x) across its edge at the origin, for at
    /// most `seconds`. Returns when it re-entered after its first exit (None if it
    /// did not), and its track of (time, position, commanded yaw rate) after the exit.
    fn cross_out_and_back(
        region: impl Fn(DVec2, bool) -> bool,
        drift: DVec2,
        with_fix: bool,
        seconds: f64,
    ) -> (Option<f64>, Vec<(f64, DVec2, f64)>) {
        let t = BangBangTracker::new(0.5, 1.0);
        let mut s = TrackerState::default();
        let (dt, mut heading, mut p) = (0.01, 0.0f64, DVec2::new(-0.05, 0.0));
        let (mut exited, mut track) = (false, Vec::new());
        // Inside at the start, as if it had just crossed in.
        t.yaw_rate(&mut s, false, 0.0, with_fix.then_some(p));
        for step in 0..(seconds / dt) as usize {
            let inside = region(p, exited);
            if exited && inside {
                return (Some(step as f64 * dt), track);
            }
            exited |= !inside;
            let yaw = t.yaw_rate(&mut s, inside, wrap_angle(heading), with_fix.then_some(p));
            if exited {
                track.push((step as f64 * dt, p, yaw));
            }
            heading += yaw * dt;
            p += (DVec2::new(heading.cos(), heading.sin()) + drift) * dt;
        }
        (None, track)
    }

    #[test]
    fn homing_finds_the_edge_that_a_current_carries_the_circle_past() {
        // The edge x = 0, a current of 0.3 m/s away from it. Circling left, the boat
        // comes closest to the edge at x = 2 sin θ + 0.6 θ > 0.7 m (θ the heading
        // turned): a full circle misses, and the spiral drifts off with the water.
        let half_plane = |p: DVec2, _| p.x < 0.0;
        let drift = DVec2::new(0.3, 0.0);
        let (circling, _) = cross_out_and_back(half_plane, drift, false, 120.0);
        assert_eq!(circling, None);
        // Steering for the crossing point after half a turn brings it back.
        let (homing, track) = cross_out_and_back(half_plane, drift, true, 120.0);
        let back = homing.expect("homing re-crosses");
        // Half a left turn at 0.5 rad/s takes 2π s; the way back about as long again.
        assert!(back > 10.0 && back < 15.0, "{back}");
        // Until half a turn is made the command is the plain left turn.
        assert!(track.iter().take_while(|(t, ..)| *t < 6.0).all(|&(.., yaw)| yaw == 0.5));
        // The steering that differs from it is what the timeline reports as homing.
        let homing: Vec<&(f64, DVec2, f64)> = track.iter().filter(|(.., yaw)| *yaw < 0.5).collect();
        assert!(!homing.is_empty() && homing[0].0 > 2.0 * PI, "{:?}", homing.first());
    }

    #[test]
    fn the_mode_follows_the_command() {
        let t = BangBangTracker::new(0.5, 1.0);
        let mut s = TrackerState::default();
        let fix = Some(DVec2::ZERO);
        t.yaw_rate(&mut s, false, 0.0, fix);
        assert_eq!(s.mode(), TrackerMode::Acquiring);
        t.yaw_rate(&mut s, true, 0.0, fix);
        assert_eq!(s.mode(), TrackerMode::Tracking);
        // Out at the origin heading east, then 1.8π turned left on a 2-m circle:
        // the crossing point is 0.3 rad to the left, inside the turn rate.
        t.yaw_rate(&mut s, false, 0.0, fix);
        let mut heading = 0.0;
        while heading < 1.8 * PI {
            heading += 0.01;
            let here = DVec2::new(2.0 * heading.sin(), 2.0 - 2.0 * heading.cos());
            t.yaw_rate(&mut s, false, wrap_angle(heading), Some(here));
        }
        assert_eq!(s.mode(), TrackerMode::Homing);
        // Without a fix it circles on, and then searches.
        let mut circling = s;
        while heading < 2.2 * PI {
            heading += 0.01;
            t.yaw_rate(&mut circling, false, wrap_angle(heading), None);
        }
        assert_eq!(circling.mode(), TrackerMode::Searching);
    }

    #[test]
    fn homing_that_reaches_the_crossing_point_without_dye_starts_the_search_spiral() {
        // The patch is gone once the boat has left it.
        let vanishing = |p: DVec2, exited: bool| !exited && p.x < 0.0;
        let (found, track) = cross_out_and_back(vanishing, DVec2::ZERO, true, 60.0);
        assert_eq!(found, None);
        // It went back to the crossing point…
        let nearest = track.iter().map(|(_, p, _)| p.length()).fold(f64::INFINITY, f64::min);
        assert!(nearest < 0.5, "{nearest}");
        // …and then spiralled out: the rate falls below the tracking rate, turn by turn.
        let (.., last) = track.last().copied().unwrap();
        assert!(last > 0.0 && last < 0.45, "{last}");
        let farthest_late = track.iter().rev().take(1000).map(|(_, p, _)| p.length()).fold(0.0, f64::max);
        assert!(farthest_late > 4.0, "{farthest_late}");
    }

    #[test]
    fn circling_outside_for_a_full_turn_starts_a_new_search() {
        let t = BangBangTracker::new(0.5, 1.0);
        let mut s = TrackerState::default();
        t.yaw_rate(&mut s, false, 0.0, None);
        t.yaw_rate(&mut s, true, 0.0, None);
        assert!(s.found_boundary());
        // Outside again, turning left at the full rate for one turn…
        let mut heading = 0.0;
        while heading < LOST_AFTER_TURN {
            assert_eq!(t.yaw_rate(&mut s, false, wrap_angle(heading), None), 0.5);
            heading += 0.01;
        }
        // …then the spiral widens.
        for _ in 0..100 {
            heading += 0.01;
            t.yaw_rate(&mut s, false, wrap_angle(heading), None);
        }
        let w = t.yaw_rate(&mut s, false, wrap_angle(heading + 0.01), None);
        assert!(w < 0.5 && w > 0.4, "{w}");
    }
}
