//! Stage: scheduled faults. Robots drop out of the fleet and the ring, thrusters
//! stick at zero, and gusts of current add to the water's. Link outages act in
//! the ring network itself (`comms`); here they are only announced.

use super::event::Event;
use super::fleet::Fleet;
use crate::comms::RingNetwork;
use crate::geometry::DVec2;
use crate::scenario::{Scenario, Side};

struct Stuck {
    at: f64,
    duration: Option<f64>,
    robot: usize,
    side: Side,
}

struct Gust {
    at: f64,
    duration: f64,
    velocity: DVec2,
}

pub struct FaultSchedule {
    dropouts: Vec<(f64, usize)>,
    stuck: Vec<Stuck>,
    gusts: Vec<Gust>,
    /// (port, starboard) stuck, per robot, as last applied.
    stuck_now: Vec<(bool, bool)>,
    /// Scheduled link outages (robot, robot, from, until), and whether each is announced as down.
    link_outages: Vec<(usize, usize, f64, f64)>,
    links_down: Vec<bool>,
}

impl FaultSchedule {
    pub fn new(s: &Scenario) -> Self {
        let f = &s.faults;
        Self {
            dropouts: f.dropout.iter().map(|d| (d.at, d.robot as usize)).collect(),
            stuck: f
                .thruster_stuck
                .iter()
                .map(|x| Stuck { at: x.at, duration: x.duration, robot: x.robot as usize, side: x.side })
                .collect(),
            gusts: f
                .current
                .iter()
                .map(|c| Gust { at: c.at, duration: c.duration, velocity: DVec2::from(c.velocity) })
                .collect(),
            stuck_now: vec![(false, false); s.robots()],
            link_outages: s
                .network
                .outage
                .iter()
                .map(|o| (o.between[0] as usize, o.between[1] as usize, o.at, o.at + o.duration))
                .collect(),
            links_down: vec![false; s.network.outage.len()],
        }
    }

    /// Apply what is due at `t`: remove dropped robots from `fleet`, `ring` and
    /// `active`, and set or clear stuck thrusters.
    pub fn apply(
        &mut self,
        t: f64,
        fleet: &mut Fleet,
        ring: &mut RingNetwork,
        active: &mut [bool],
        events: &mut Vec<Event>,
    ) {
        for &(at, robot) in &self.dropouts {
            if active[robot] && t >= at {
                let text = drop_out(robot, fleet, ring, active);
                events.push(Event::warning(t, format!("robot {robot} dropped out{text}")));
            }
        }
        for (k, &(a, b, from, until)) in self.link_outages.iter().enumerate() {
            let down = t >= from && t < until;
            if down != self.links_down[k] {
                self.links_down[k] = down;
                let text = if down {
                    format!("ring link {a} <-> {b} down until t = {until:.1} s (scheduled outage)")
                } else {
                    format!("ring link {a} <-> {b} up again")
                };
                events.push(Event::warning(t, text));
            }
        }
        for i in 0..self.stuck_now.len() {
            let now = self.stuck_at(i, t);
            if now != self.stuck_now[i] {
                self.stuck_now[i] = now;
                fleet.set_stuck(i, now.0, now.1);
                let text = format!("robot {i}: thrusters stuck at zero: port {}, starboard {}", now.0, now.1);
                events.push(Event::warning(t, text));
            }
        }
    }

    /// (port, starboard): which of robot i's thrusters are stuck at `t`.
    fn stuck_at(&self, i: usize, t: f64) -> (bool, bool) {
        let mut out = (false, false);
        for f in self.stuck.iter().filter(|f| f.robot == i) {
            if t >= f.at && f.duration.is_none_or(|d| t < f.at + d) {
                match f.side {
                    Side::Port => out.0 = true,
                    Side::Starboard => out.1 = true,
                }
            }
        }
        out
    }

    /// The gusts' current at `t`, on top of the field's own.
    pub fn extra_current(&self, t: f64) -> DVec2 {
        self.gusts.iter().filter(|g| t >= g.at && t < g.at + g.duration).map(|g| g.velocity).sum()
    }
}

/// Take `robot` out of the fleet, the ring and the active set, as a dropout does.
/// Returns how the ring re-linked, as the end of an event's text.
pub fn drop_out(robot: usize, fleet: &mut Fleet, ring: &mut RingNetwork, active: &mut [bool]) -> String {
    active[robot] = false;
    fleet.remove(robot);
    match ring.drop_member(robot) {
        Some((p, q)) => format!("; ring re-linked {p} -> {q}"),
        None => String::new(),
    }
}
