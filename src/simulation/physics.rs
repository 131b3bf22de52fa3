//! Stage: physics. Moves the fleet one step, in the field's current plus any
//! gusts. Kinematic robots slide along the true boundary at the new time, so this
//! stage advances the field first and hands back that polygon for reuse.

use super::faults::FaultSchedule;
use super::fleet::Fleet;
use crate::field::BoundaryField;
use crate::geometry::DVec2;

/// Advance from `t` to `t_next`, one step `dt` later (both taken from the clock,
/// so that the new time is exactly the one the next step observes). Returns the
/// true boundary at `t_next` when it had to be built (kinematic robots).
// The stage reads the simulation's parts it needs, each passed as itself.
#[allow(clippy::too_many_arguments)]
pub fn advance(
    t: f64,
    t_next: f64,
    dt: f64,
    fleet: &mut Fleet,
    field: &mut dyn BoundaryField,
    faults: &FaultSchedule,
    speeds: &[f64],
    active: &[bool],
) -> Option<Vec<DVec2>> {
    let boundary = if fleet.is_kinematic() {
        field.advance_to(t_next);
        Some(field.polygon(t_next))
    } else {
        None
    };
    let extra = faults.extra_current(t);
    let f = &*field;
    fleet.step(dt, |p| f.current(p, t) + extra, boundary.as_deref(), speeds, active);
    boundary
}
