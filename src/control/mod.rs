//! Control: from sensor readings and ring messages to thruster commands.
//!
//! `spacing` is the paper's equal-spacing speed law (eq. 6), `tracker` the
//! bang-bang boundary tracker, and `mixer` the speed and yaw-rate loops that turn
//! (speed, turn rate) into port and starboard thrust.

pub mod mixer;
pub mod spacing;
pub mod tracker;
