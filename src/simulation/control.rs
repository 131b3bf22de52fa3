//! Stage: control. The equal-spacing law (eq. 6) sets each boat's speed from the
//! arc lengths the sampler measured; the bang-bang tracker steers physics boats
//! by their dye sensor.

use super::fleet::Fleet;
use super::sensing::SensingStage;
use crate::comms::RingNetwork;
use crate::control::spacing::SpacingLaw;
use crate::sampling::CooperativeSampler;

pub struct ControlStage {
    law: SpacingLaw,
    speeds: Vec<f64>,
}

impl ControlStage {
    pub fn new(law: SpacingLaw, robots: usize) -> Self {
        Self { speeds: vec![law.cruise; robots], law }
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

    /// Steer every active boat from its latest reading.
    pub fn command(&self, fleet: &mut Fleet, sensing: &SensingStage, active: &[bool]) {
        for i in (0..self.speeds.len()).filter(|&i| active[i]) {
            if let Some(r) = sensing.reading(i) {
                fleet.command(i, r.inside, r.heading, self.speeds[i], sensing.motion(i));
            }
        }
    }

    /// Commanded speeds, m/s.
    pub fn speeds(&self) -> &[f64] {
        &self.speeds
    }
}
