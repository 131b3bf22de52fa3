//! Keeping clear of the other boats, in the spirit of the collision regulations
//! (COLREGs rules 13 and 14): a boat that will pass too close to another one ahead
//! of it gives way by turning to starboard. Two boats meeting head-on then pass port
//! to port, and one catching up with another keeps clear of it.
//!
//! Why it is needed: the bang-bang tracker steers by the dye alone, so nothing else
//! stops two boats from meeting. On a patch stretched into a thin filament, two boats
//! met nose to nose on its two banks and pushed against each other, with the current
//! pressing them together, for the rest of the run (`advected-dye`, seed 5: from
//! 650 s to the end of a 900-s run).
//!
//! The test is the closest point of approach (CPA) of the two boats on their present
//! courses, within a short horizon: boats that keep their distance never trigger it,
//! however close they are. A boat knows the others from their broadcast fixes and
//! velocities over ground (as AIS gives them), never from their true states. The
//! distance kept is the hull preset's (`[boat] avoid_distance`): the field boats keep
//! 1.2 hull lengths, the tank's boats none.

use crate::geometry::{DVec2, wrap_angle};

/// Half-width of the sector ahead, about the bow, rad: the other boat's bearing
/// within ±60° of the heading. Boats abeam or astern are for them to avoid.
pub const BOW_SECTOR: f64 = std::f64::consts::FRAC_PI_3;

/// How far ahead a close approach counts, as the heading the boat turns in that time
/// at its turn rate, rad. The courses are extrapolated straight, which a zig-zagging
/// boat keeps to for about this much of a turn; for a Heron (0.35 rad/s) it is
/// 4 s, in which two closing head-on at cruise speed, each turning to starboard,
/// open about 5 m between them.
pub const LOOKAHEAD_TURN: f64 = 1.4;

/// A boat giving way keeps on until its closest approach to the other boat is this
/// many times the allowed distance: without the margin it would stop as soon as the
/// turn had just cleared it, turn back, and give way again a step later.
pub const CLEAR_FACTOR: f64 = 1.5;

/// The least a boat turns once it gives way, rad: an alteration large enough to be
/// seen (COLREGs rule 8), and one that the noise of the fixes, which moves a
/// predicted closest approach 10 m off by a metre or more, cannot call off at once.
pub const LEAST_TURN: f64 = std::f64::consts::FRAC_PI_3;

/// What a boat broadcasts of itself: its fix and its velocity over ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    pub position: DVec2,
    pub velocity: DVec2,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Avoidance {
    /// The closest approach allowed, centre to centre, m; 0 turns avoidance off.
    pub distance: f64,
    /// How long a boat gives way at least, s: [`LEAST_TURN`] at its turn rate.
    pub hold: f64,
    /// How far ahead a close approach counts, s: [`LOOKAHEAD_TURN`] at its turn rate.
    pub horizon: f64,
}

/// A boat giving way: to whom, and since when.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GiveWay<K> {
    pub to: K,
    pub since: f64,
}

impl Avoidance {
    /// No avoidance (kinematic robots, which never meet).
    pub const OFF: Self = Self { distance: 0.0, hold: 0.0, horizon: 0.0 };

    /// Avoidance that turns at `turn_rate`, rad/s.
    pub fn new(distance: f64, turn_rate: f64) -> Self {
        Self { distance, hold: LEAST_TURN / turn_rate, horizon: LOOKAHEAD_TURN / turn_rate }
    }

    /// Whom of `others` (with their ids) the boat `own`, on compass `heading`, gives
    /// way to at `t`, if anyone. One it gives way to already (`current`) it keeps
    /// giving way to for [`Avoidance::hold`], and after that while the two would not
    /// pass clear by [`CLEAR_FACTOR`] times the allowed distance. Otherwise, the
    /// first that is within the bow sector and that the two will come closer to than
    /// the allowed distance within the horizon (or already are).
    pub fn give_way<K: PartialEq + Copy, I: IntoIterator<Item = (K, Contact)> + Clone>(
        &self,
        t: f64,
        own: Contact,
        heading: f64,
        current: Option<GiveWay<K>>,
        others: I,
    ) -> Option<GiveWay<K>> {
        if self.distance <= 0.0 {
            return None;
        }
        let ahead = |o: &Contact| {
            let d = o.position - own.position;
            d != DVec2::ZERO && wrap_angle(d.y.atan2(d.x) - heading).abs() < BOW_SECTOR
        };
        // The closest the two come on their present courses within `horizon`.
        let closest_approach = |o: &Contact, horizon: f64| {
            let (d, w) = (o.position - own.position, o.velocity - own.velocity);
            let w2 = w.length_squared();
            let t = if w2 > 0.0 { (-d.dot(w) / w2).clamp(0.0, horizon) } else { 0.0 };
            (d + w * t).length()
        };
        if let Some(g) = current {
            // Turning away moves the other boat off the bow and the approach past the
            // horizon: it is kept until the two would pass clear, whenever that is.
            let keep = |o: &Contact| {
                t - g.since < self.hold || closest_approach(o, f64::INFINITY) < CLEAR_FACTOR * self.distance
            };
            if others.clone().into_iter().any(|(j, o)| j == g.to && keep(&o)) {
                return Some(g);
            }
        }
        let starts = |o: &Contact| ahead(o) && closest_approach(o, self.horizon) < self.distance;
        others.into_iter().find(|(_, o)| starts(o)).map(|(to, _)| GiveWay { to, since: t })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn boat(x: f64, y: f64, vx: f64, vy: f64) -> Contact {
        Contact { position: DVec2::new(x, y), velocity: DVec2::new(vx, vy) }
    }

    impl Avoidance {
        /// Whether a boat not yet giving way must give way to any of `others`.
        fn must_give_way<const N: usize>(&self, own: Contact, heading: f64, others: [Contact; N]) -> bool {
            self.give_way(0.0, own, heading, None, others.map(|o| ((), o))).is_some()
        }
    }

    #[test]
    fn head_on_both_give_way_crossing_ahead_only_the_one_that_sees_it_ahead() {
        let a = Avoidance::new(2.7, 0.35);
        // Head-on at 1 m/s each, 7 m apart, 1 m off the line: CPA 1 m in 3.5 s.
        let (p, q) = (boat(0.0, 0.0, 1.0, 0.0), boat(7.0, 1.0, -1.0, 0.0));
        assert!((a.horizon - 4.0).abs() < 1e-12);
        assert!(a.must_give_way(p, 0.0, [q]));
        assert!(a.must_give_way(q, std::f64::consts::PI, [p]));
        // The same, 12 m apart: the CPA is 6 s away; 4 s on, 4.1 m apart.
        assert!(!a.must_give_way(p, 0.0, [boat(12.0, 1.0, -1.0, 0.0)]));
        // Passing 3 m apart: clear.
        assert!(!a.must_give_way(p, 0.0, [boat(7.0, 3.0, -1.0, 0.0)]));
        // Overtaking a slower boat 4 m ahead: the faster one gives way, the slower
        // one (which has it astern) does not.
        let slow = boat(4.0, 0.0, 0.3, 0.0);
        assert!(a.must_give_way(p, 0.0, [slow]));
        assert!(!a.must_give_way(slow, 0.0, [p]));
    }

    #[test]
    fn boats_that_keep_their_distance_are_left_alone() {
        let a = Avoidance::new(2.7, 0.35);
        // Close ahead, but at the same velocity (a fleet spaced along the edge).
        assert!(!a.must_give_way(boat(0.0, 0.0, 1.0, 0.0), 0.0, [boat(3.0, 0.0, 1.0, 0.0)]));
        // Already too close and ahead: give way even so.
        assert!(a.must_give_way(boat(0.0, 0.0, 1.0, 0.0), 0.0, [boat(2.0, 0.5, 1.0, 0.0)]));
        // The bearing is taken against the heading, across ±π.
        assert!(a.must_give_way(boat(0.0, 0.0, -1.0, 0.0), 3.1, [boat(-2.0, -0.1, 0.0, 0.0)]));
        // Off, or with nobody else about.
        assert!(!Avoidance::new(0.0, 0.35).must_give_way(
            boat(0.0, 0.0, 1.0, 0.0),
            0.0,
            [boat(1.0, 0.0, 0.0, 0.0)]
        ));
        assert!(!a.must_give_way(boat(0.0, 0.0, 1.0, 0.0), 0.0, []));
        // The first of several that it must give way to.
        let own = boat(0.0, 0.0, 1.0, 0.0);
        let others =
            [(3, boat(-5.0, 0.0, 1.0, 0.0)), (7, boat(2.0, 0.5, 1.0, 0.0)), (9, boat(2.0, 0.4, 1.0, 0.0))];
        assert_eq!(a.give_way(10.0, own, 0.0, None, others), Some(GiveWay { to: 7, since: 10.0 }));
        // Giving way to 9 already: still to 9, since then.
        let to_9 = Some(GiveWay { to: 9, since: 8.0 });
        assert_eq!(a.give_way(10.0, own, 0.0, to_9, others), to_9);
        // Giving way to 3, which is clear: to 7 at once.
        let to_3 = Some(GiveWay { to: 3, since: 0.0 });
        assert_eq!(a.give_way(10.0, own, 0.0, to_3, others), Some(GiveWay { to: 7, since: 10.0 }));
    }

    #[test]
    fn a_boat_giving_way_holds_its_turn_then_keeps_on_until_clear_by_the_margin() {
        let a = Avoidance::new(2.7, 0.35);
        assert!((a.hold - LEAST_TURN / 0.35).abs() < 1e-12);
        let own = boat(0.0, 0.0, 1.0, 0.0);
        let since = Some(GiveWay { to: 4, since: 0.0 });
        // 3.5 m off and keeping station: clear of the allowed 2.7 m, so no new
        // give-way, but not of 1.5 times it, so one under way goes on.
        let passing = [(4, boat(3.5, 0.0, 1.0, 0.0))];
        assert_eq!(a.give_way(10.0, own, 0.0, None, passing), None);
        assert_eq!(a.give_way(10.0, own, 0.0, since, passing), since);
        // 5 m off (clear by the margin): kept only within the hold.
        let clear = [(4, boat(0.0, 5.0, 1.0, 0.0))];
        assert_eq!(a.give_way(0.5 * a.hold, own, 0.0, since, clear), since);
        assert_eq!(a.give_way(1.5 * a.hold, own, 0.0, since, clear), None);
        // Off the bow, with the approach beyond the horizon: kept while it would
        // still come within the margin, whenever that is.
        let abeam_closing = [(4, boat(0.0, 20.0, 1.0, -1.0))];
        assert_eq!(a.give_way(10.0, own, 0.0, None, abeam_closing), None);
        assert_eq!(a.give_way(10.0, own, 0.0, since, abeam_closing), since);
    }
}
