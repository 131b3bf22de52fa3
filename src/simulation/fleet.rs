//! How the robots move: Rapier boats or the paper's kinematic robots, behind one
//! interface so the sampling, spacing and estimation code is shared.

use crate::boats::hull::BoatParams;
use crate::boats::kinematic::KinematicRobot;
use crate::boats::physics::BoatWorld;
use crate::boats::sensing::Reading;
use crate::boats::{BoatState, Thrust};
use crate::control::mixer::mix;
use crate::control::motion::MotionEstimate;
use crate::control::tracker::{BangBangTracker, TrackerMode, TrackerState};
use crate::error::InputResult;
use crate::geometry::DVec2;

// One per simulation, so the physics variant's size costs nothing.
#[allow(clippy::large_enum_variant)]
pub enum Fleet {
    Physics { world: BoatWorld, tracker: BangBangTracker, states: Vec<TrackerState> },
    Kinematic { robots: Vec<KinematicRobot> },
}

impl Fleet {
    pub fn physics(params: BoatParams, poses: &[(DVec2, f64)], dt: f64) -> InputResult<Self> {
        let tracker = BangBangTracker {
            homing: params.homing,
            ..BangBangTracker::new(params.turn_rate, params.max_turn)
        };
        Ok(Fleet::Physics {
            world: BoatWorld::new(params, poses, dt)?,
            tracker,
            states: vec![TrackerState::default(); poses.len()],
        })
    }

    pub fn kinematic(starts: &[DVec2], boundary: &[DVec2]) -> Self {
        Fleet::Kinematic { robots: starts.iter().map(|&p| KinematicRobot::new(p, boundary)).collect() }
    }

    pub fn state(&self, i: usize) -> BoatState {
        match self {
            Fleet::Physics { world, .. } => world.state(i),
            Fleet::Kinematic { robots } => robots[i].state(),
        }
    }

    pub fn params(&self) -> Option<&BoatParams> {
        match self {
            Fleet::Physics { world, .. } => Some(world.params()),
            Fleet::Kinematic { .. } => None,
        }
    }

    pub fn thrust(&self, i: usize) -> Thrust {
        match self {
            Fleet::Physics { world, .. } => world.thrust(i),
            Fleet::Kinematic { .. } => Thrust::default(),
        }
    }

    pub fn thruster_points(&self, i: usize) -> (DVec2, DVec2) {
        match self {
            Fleet::Physics { world, .. } => world.thruster_points(i),
            Fleet::Kinematic { robots } => {
                let p = robots[i].state().position;
                (p, p)
            }
        }
    }

    pub fn remove(&mut self, i: usize) {
        if let Fleet::Physics { world, .. } = self {
            world.remove(i);
        }
    }

    pub fn set_stuck(&mut self, i: usize, port: bool, starboard: bool) {
        if let Fleet::Physics { world, .. } = self {
            world.set_stuck(i, port, starboard);
        }
    }

    pub fn is_kinematic(&self) -> bool {
        matches!(self, Fleet::Kinematic { .. })
    }

    /// Physics: what boat i's tracker last commanded (None for kinematic robots).
    pub fn tracker_mode(&self, i: usize) -> Option<TrackerMode> {
        match self {
            Fleet::Physics { states, .. } => Some(states[i].mode()),
            Fleet::Kinematic { .. } => None,
        }
    }

    /// Physics: steer boat i from its `reading` by the bang-bang tracker at commanded speed `speed`,
    /// or, when it must `turn_away` (giving way), to starboard at the tracking rate
    /// and the same speed (slowing down would turn it tighter, clear less, and leave
    /// it to the current); closing the loops on the boat's own `motion` estimate.
    pub fn command(
        &mut self,
        i: usize,
        reading: &Reading,
        speed: f64,
        turn_away: bool,
        motion: &MotionEstimate,
    ) {
        if let Fleet::Physics { world, tracker, states } = self {
            // The tracker is asked either way, so that it keeps count of its crossings.
            let yaw = tracker.yaw_rate(&mut states[i], reading.inside, reading.heading, reading.fix);
            let yaw = if turn_away { -tracker.turn_rate } else { yaw };
            let thrust = mix(world.params(), motion, speed, yaw);
            world.set_command(i, thrust);
        }
    }

    /// Advance one step. Kinematic robots get `boundary` (the truth at the new time) and their speeds.
    pub fn step(
        &mut self,
        dt: f64,
        current: impl Fn(DVec2) -> DVec2,
        boundary: Option<&[DVec2]>,
        speeds: &[f64],
        active: &[bool],
    ) {
        match self {
            Fleet::Physics { world, .. } => world.step(current),
            Fleet::Kinematic { robots } => {
                if let Some(poly) = boundary {
                    for (i, r) in robots.iter_mut().enumerate() {
                        if active[i] {
                            r.step(poly, speeds[i] * dt, dt);
                        }
                    }
                }
            }
        }
    }
}
