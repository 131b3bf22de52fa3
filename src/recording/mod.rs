//! Rerun recordings: what a run looks like in the viewer.
//!
//! `entities` documents the entity-path tree, `recorder` draws one frame of the
//! run on the `sim_time` timeline (no wall-clock timeline, so the same run gives
//! the same data), `columns` buffers the frames and sends them as columns (from
//! a thread of its own: `sender`),
//! `blueprint` sends the default layout, and `inspect` reads an .rrd file back
//! with Rerun's own decoder.

pub mod blueprint;
mod columns;
pub mod entities;
pub mod inspect;
pub mod recorder;
mod sender;

pub use recorder::{BoatFrame, Recorder, Sinks};
