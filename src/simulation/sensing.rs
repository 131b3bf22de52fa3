//! Stage: sensor readings. Each active boat reads its dye sensor, position fix
//! and heading; from those alone it estimates its own speed and yaw rate, finds
//! the boundary, and knows when its sensor last crossed the edge.

use super::event::Event;
use super::fleet::Fleet;
use crate::boats::sensing::{Reading, Sensor};
use crate::control::mixer::MotionEstimate;
use crate::field::BoundaryField;
use crate::scenario::{Mode, Scenario};

pub struct SensingStage {
    sensors: Vec<Sensor>,
    readings: Vec<Option<Reading>>,
    /// Speed and yaw rate from the readings (physics boats' control loops).
    motion: Vec<MotionEstimate>,
    track_motion: bool,
    first_inside: Vec<Option<bool>>,
    /// Whether the boat has seen both sides of the edge (kinematic robots start on it).
    found: Vec<bool>,
    last_crossing: Vec<Option<f64>>,
    /// Physics: a boat whose sensor has not crossed for this long is off the boundary.
    max_crossing_gap: Option<f64>,
    in_outage: Vec<bool>,
}

impl SensingStage {
    /// `max_crossing_gap`: how long without a crossing still counts as on the edge.
    pub fn new(s: &Scenario, max_crossing_gap: Option<f64>) -> Self {
        let n = s.robots();
        let sensors = (0..n)
            .map(|i| {
                let outages = s
                    .faults
                    .gps_outage
                    .iter()
                    .filter(|g| g.robot as usize == i)
                    .map(|g| (g.at, g.at + g.duration))
                    .collect();
                Sensor::new(
                    s.sensing.clone(),
                    s.seed.wrapping_mul(1_000_003).wrapping_add(i as u64 + 1),
                    outages,
                )
            })
            .collect();
        Self {
            sensors,
            readings: vec![None; n],
            motion: vec![MotionEstimate::default(); n],
            track_motion: s.fleet.mode == Mode::Physics,
            first_inside: vec![None; n],
            found: vec![s.fleet.mode == Mode::Kinematic; n],
            last_crossing: vec![None; n],
            max_crossing_gap,
            in_outage: vec![false; n],
        }
    }

    /// Read every active boat's sensors at `t`.
    pub fn read(
        &mut self,
        t: f64,
        fleet: &Fleet,
        field: &dyn BoundaryField,
        active: &[bool],
        events: &mut Vec<Event>,
    ) {
        for i in (0..self.sensors.len()).filter(|&i| active[i]) {
            let r = self.sensors[i].read(&fleet.state(i), field, t);
            let outage = r.fix.is_none();
            if outage != self.in_outage[i] {
                self.in_outage[i] = outage;
                events.push(if outage {
                    Event::warning(t, format!("robot {i}: GPS outage begins"))
                } else {
                    Event::info(t, format!("robot {i}: GPS fix regained"))
                });
            }
            if self.track_motion {
                self.motion[i].update(&r);
            }
            match self.first_inside[i] {
                None => self.first_inside[i] = Some(r.inside),
                Some(first) if first != r.inside => self.found[i] = true,
                _ => {}
            }
            if self.readings[i].is_some_and(|prev| prev.inside != r.inside) {
                self.last_crossing[i] = Some(t);
            }
            self.readings[i] = Some(r);
        }
    }

    /// Robot i's latest reading.
    pub fn reading(&self, i: usize) -> Option<&Reading> {
        self.readings[i].as_ref()
    }

    pub fn motion(&self, i: usize) -> &MotionEstimate {
        &self.motion[i]
    }

    /// Whether robot i has found the boundary and, for physics boats, crossed it
    /// recently enough for its fix to be a sample of the edge.
    pub fn on_edge(&self, i: usize, t: f64) -> bool {
        self.found[i]
            && self.max_crossing_gap.is_none_or(|gap| self.last_crossing[i].is_some_and(|tc| t - tc <= gap))
    }
}
