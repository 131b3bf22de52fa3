//! Stage: sensor readings. Each active boat reads its dye sensor, position fix
//! and heading; from those alone it estimates its own speed and yaw rate, finds
//! the boundary, and knows when its sensor last crossed the edge.

use super::event::Event;
use super::fleet::Fleet;
use crate::boats::sensing::{Reading, Sensor, bow_point};
use crate::control::motion::MotionEstimate;
use crate::field::BoundaryField;
use crate::geometry::DVec2;
use crate::scenario::{Mode, Scenario};

/// Where and when a boat's dye sensor last toggled, as the boat itself knows it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    pub t: f64,
    /// The sensor's position (fix plus the bow offset along the compass heading),
    /// halfway between the readings on either side of the toggle.
    pub p: DVec2,
}

pub struct SensingStage {
    sensors: Vec<Sensor>,
    readings: Vec<Option<Reading>>,
    /// Speed and yaw rate from the readings (physics boats' control loops).
    motion: Vec<MotionEstimate>,
    track_motion: bool,
    first_inside: Vec<Option<bool>>,
    /// Whether the boat has seen both sides of the edge (kinematic robots start on it).
    found: Vec<bool>,
    acquired_at: Vec<Option<f64>>,
    last_crossing: Vec<Option<f64>>,
    /// The newest crossing with a fix on both sides.
    crossing: Vec<Option<Crossing>>,
    bow_offset: f64,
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
            motion: vec![MotionEstimate::new(s.sensing.gps_noise); n],
            track_motion: s.fleet.mode == Mode::Physics,
            first_inside: vec![None; n],
            found: vec![s.fleet.mode == Mode::Kinematic; n],
            acquired_at: vec![(s.fleet.mode == Mode::Kinematic).then_some(0.0); n],
            last_crossing: vec![None; n],
            crossing: vec![None; n],
            bow_offset: s.sensing.bow_offset,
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
                Some(first) if first != r.inside && !self.found[i] => {
                    self.found[i] = true;
                    self.acquired_at[i] = Some(t);
                    events.push(Event::info(t, format!("robot {i}: boundary acquired")));
                }
                _ => {}
            }
            if let Some(prev) = self.readings[i].filter(|prev| prev.inside != r.inside) {
                self.last_crossing[i] = Some(t);
                if let (Some(a), Some(b)) = (self.sensor_fix(&prev), self.sensor_fix(&r)) {
                    self.crossing[i] = Some(Crossing { t: 0.5 * (prev.t + r.t), p: 0.5 * (a + b) });
                }
            }
            self.readings[i] = Some(r);
        }
    }

    /// Where the boat believes its dye sensor is: its fix, plus the bow offset
    /// along its compass heading.
    fn sensor_fix(&self, r: &Reading) -> Option<DVec2> {
        r.fix.map(|f| bow_point(f, r.heading, self.bow_offset))
    }

    /// Per boat, when it first saw both sides of the edge.
    pub fn acquired_at(&self) -> &[Option<f64>] {
        &self.acquired_at
    }

    /// Robot i's newest edge crossing.
    pub fn crossing(&self, i: usize) -> Option<Crossing> {
        self.crossing[i]
    }

    /// Robot i's latest reading.
    pub fn reading(&self, i: usize) -> Option<&Reading> {
        self.readings[i].as_ref()
    }

    /// Robot i's receiver bias (ground truth, for diagnostics).
    pub fn gps_bias(&self, i: usize) -> DVec2 {
        self.sensors[i].bias()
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
