//! Control: from sensor readings and ring messages to thruster commands.
//!
//! `spacing` is the paper's equal-spacing speed law (eq. 6), `tracker` the
//! bang-bang boundary tracker, `motion` a boat's estimate of its own speed and yaw
//! rate, and `mixer` the speed and yaw-rate loops that turn (speed, turn rate) into
//! port and starboard thrust; `avoidance` makes a boat give way to another close
//! ahead.

pub mod avoidance;
pub mod mixer;
pub mod motion;
pub mod spacing;
pub mod tracker;
