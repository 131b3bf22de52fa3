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
//! [`runner`] ties them together for one scenario; [`sweep`] runs many.

pub mod boats;
pub mod comms;
pub mod control;
pub mod error;
pub mod estimation;
pub mod field;
pub mod geometry;
pub mod metrics;
pub mod recording;
pub mod runner;
pub mod sampling;
pub mod scenario;
pub mod sweep;
