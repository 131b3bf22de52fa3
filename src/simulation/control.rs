//! Stage: control. The equal-spacing law (eq. 6) sets each boat's speed from the
//! arc lengths the sampler measured; the bang-bang tracker steers physics boats
//! by their dye sensor.

use super::event::Event;
use super::fleet::Fleet;
use super::sensing::SensingStage;
use crate::comms::RingNetwork;
use crate::control::avoidance::{Avoidance, Contact, GiveWay};
use crate::control::spacing::SpacingLaw;
use crate::control::tracker::TrackerMode;
use crate::sampling::CooperativeSampler;

pub struct ControlStage {
    law: SpacingLaw,
    avoidance: Avoidance,
    speeds: Vec<f64>,
    /// Per boat, whom it was giving way to at the last step, and since when.
    giving_way: Vec<Option<GiveWay<usize>>>,
}

impl ControlStage {
    pub fn new(law: SpacingLaw, avoidance: Avoidance, robots: usize) -> Self {
        Self { speeds: vec![law.cruise; robots], law, avoidance, giving_way: vec![None; robots] }
    }

    /// After a sample period: u_i = Y + K (ℓ_{i+1} − ℓ_i) for every ring member,
    /// once the boundary is enclosed (before that, everyone cruises). A robot that is
    /// away from the piecewise boundary, and its two neighbours, cruise: the arcs they
    /// would compare are missing or doubled, and cruising keeps their spacing until
    /// it is back.
    pub fn update_speeds(&mut self, sampler: &CooperativeSampler, ring: &RingNetwork) {
        if sampler.enclosed_at().is_some() {
            for &i in ring.members() {
                let near_away =
                    [ring.predecessor(i), i, ring.successor(i)].into_iter().any(|k| sampler.is_away(k));
                self.speeds[i] = if near_away {
                    self.law.cruise
                } else {
                    self.law.speed(sampler.length(i), sampler.successor_length(i))
                };
            }
        }
    }

    /// Steer every active boat from its latest reading, giving way by the others'
    /// broadcast fixes and velocities (a boat without a fix of its own cannot tell
    /// where they are). A boat that starts to give way, to home, or to search again
    /// after losing the boundary, or finds it again, is an event at `t`.
    pub fn command(
        &mut self,
        t: f64,
        fleet: &mut Fleet,
        sensing: &SensingStage,
        active: &[bool],
        events: &mut Vec<Event>,
    ) {
        let n = self.speeds.len();
        let contact = |j: usize| {
            let position = sensing.reading(j)?.fix?;
            Some(Contact { position, velocity: sensing.motion(j).velocity()? })
        };
        for i in (0..n).filter(|&i| active[i]) {
            let Some(r) = sensing.reading(i) else { continue };
            let others = (0..n).filter(|&j| j != i && active[j]).filter_map(|j| Some((j, contact(j)?)));
            let give_way = contact(i)
                .and_then(|own| self.avoidance.give_way(t, own, r.heading, self.giving_way[i], others));
            if let Some(g) = give_way.filter(|g| self.giving_way[i].is_none_or(|h| h.to != g.to)) {
                events.push(Event::info(t, format!("robot {i} gives way to robot {}", g.to)));
            }
            self.giving_way[i] = give_way;
            let before = fleet.tracker_mode(i);
            fleet.command(i, r, self.speeds[i], give_way.is_some(), sensing.motion(i));
            if let Some(text) = before.zip(fleet.tracker_mode(i)).and_then(mode_change) {
                events.push(Event::info(t, format!("robot {i} {text}")));
            }
        }
    }

    /// Commanded speeds, m/s.
    pub fn speeds(&self) -> &[f64] {
        &self.speeds
    }
}

/// What the timeline says of a boat whose tracker went from one mode to the other
/// (its first acquisition is the sensing stage's event).
fn mode_change((before, after): (TrackerMode, TrackerMode)) -> Option<&'static str> {
    use TrackerMode::*;
    match (before, after) {
        (Tracking, Homing) => Some("heads back to where it last crossed the boundary"),
        (Tracking | Homing, Searching) => Some("lost the boundary and searches for it"),
        (Searching, Tracking) => Some("found the boundary again"),
        _ => None,
    }
}
