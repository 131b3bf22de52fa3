//! Standard open-loop maneuvers (`boundary-fleet maneuver`): a speed step, a
//! turning circle and a zig-zag, in calm water, with no boundary and no
//! controller, only commanded thrust. They check a hull preset against published
//! maneuvering figures (the `otter` preset against Fossen's Otter model).
//!
//! `config` reads and checks the file (its `[boat]` is a scenario's), `run` steps
//! the boat, `zigzag` switches the thrust and measures the zig-zag, `summary` holds
//! the figures, and `record` writes the Rerun recording.

pub mod config;
pub mod record;
pub mod run;
pub mod summary;
pub mod zigzag;

pub use config::{Maneuver, ManeuverKind};
pub use run::{ManeuverRun, Row, csv, run};
pub use summary::ManeuverSummary;
