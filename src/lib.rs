//! boundary-fleet: teams of robotic boats that track a moving environmental
//! boundary and predict how it will move (Saldaña et al., "Estimating boundary
//! dynamics using robotic sensor networks with pointwise measurements").
//!
//! Modules follow the flow of data:
//!
//! ```text
//! field → boats (+ sensing) → control → sampling → estimation → metrics → recording
//!                         \________ comms (the ring network) ________/
//! ```
//!
//! [`simulation`] ties them together for one scenario, as a [`Simulation`] you
//! can step; [`runner`] runs one to the end with its recording, and [`sweep`]
//! runs many.
//!
//! ```
//! use boundary_fleet::scenario::Scenario;
//! use boundary_fleet::simulation::Simulation;
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper-analytic.toml");
//! let mut scenario = Scenario::load(path.as_ref()).unwrap();
//! scenario.duration = 60.0;
//! let mut sim = Simulation::new(&scenario).unwrap();
//! while !sim.is_finished() {
//!     sim.advance(10.0).unwrap();
//!     let boat = sim.true_state(0).position;
//!     println!("t = {:5.1} s  boat 0 at ({:.1}, {:.1})", sim.time(), boat.x, boat.y);
//! }
//! assert_eq!(sim.time(), 60.0);
//! let out = sim.finish().unwrap();
//! assert!(out.summary.enclosed_at_s.is_some());
//! ```

pub mod boats;
pub mod comms;
pub mod control;
pub mod error;
pub mod estimation;
pub mod field;
pub mod geometry;
pub mod maneuver;
pub mod metrics;
pub mod recording;
pub mod runner;
pub mod sampling;
pub mod scenario;
pub mod simulation;
pub mod sweep;

pub use simulation::Simulation;
