//! Boats and what they sense.
//!
//! `hull` holds the physical parameters and presets, `maneuvering` the 3-DOF
//! equations of motion they feed, `physics` the Rapier world with thrusters and
//! currents that those equations drive, `kinematic` the paper's idealised robots
//! that slide along the true boundary, and `sensing` what a boat reports:
//! inside/outside, a noisy position fix and its heading.

pub mod hull;
pub mod kinematic;
pub mod maneuvering;
pub mod physics;
pub mod sensing;

use crate::geometry::DVec2;

/// Ground-truth motion state of one boat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoatState {
    pub position: DVec2,
    /// Heading, rad, counter-clockwise from +x.
    pub heading: f64,
    pub velocity: DVec2,
    pub yaw_rate: f64,
}

/// Port and starboard thrust, N (positive pushes the boat forward).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Thrust {
    pub port: f64,
    pub starboard: f64,
}
