//! Boundary fields: where the dye is, how its edge moves, and the water current.
//!
//! A field answers, at time `t`: is a point inside; what is the true boundary
//! polygon (for δ and drawing); what is the boundary's normal velocity near a
//! point (ż of Sec. 2.3); and what is the water current (for the boats' drag).
//! Three kinds exist, chosen by `[boundary] kind`.

pub mod advected;
pub mod analytic;
pub mod cellular_flow;
pub mod contour;
pub mod recorded;

use crate::error::InputResult;
use crate::geometry::DVec2;
use crate::scenario::{BoundaryConfig, Scenario};

pub use advected::AdvectedField;
pub use analytic::AnalyticPaperField;
pub use recorded::RecordedField;

/// The questions every boundary kind answers.
pub trait BoundaryField: Send {
    /// Move any internal state (an advected contour) forward to time `t`.
    /// Queries at `t` are valid after this; fields without state ignore it.
    fn advance_to(&mut self, _t: f64) {}

    /// Is `p` inside the region at time `t`?
    fn inside(&self, p: DVec2, t: f64) -> bool;

    /// The true boundary at `t`: a simple counter-clockwise polygon.
    fn polygon(&self, t: f64) -> Vec<DVec2>;

    /// Velocity of the boundary's normal motion near `p` (ż of Sec. 2.3).
    fn normal_velocity(&self, p: DVec2, t: f64) -> DVec2;

    /// Water current at `p`, m/s.
    fn current(&self, p: DVec2, t: f64) -> DVec2;

    /// Warnings for the timeline since the last call, (t, text): what the field
    /// had to change about itself (an advected contour redrawn where it crossed).
    fn take_warnings(&mut self) -> Vec<(f64, String)> {
        Vec::new()
    }

    /// Total variation e(t) of eq. 21, where the field exposes ∂γ/∂t.
    fn total_variation(&self, _t: f64) -> Option<f64> {
        None
    }
}

/// Build the field a scenario names.
pub fn from_scenario(scenario: &Scenario) -> InputResult<Box<dyn BoundaryField>> {
    Ok(match &scenario.boundary {
        BoundaryConfig::AnalyticPaper { scale, offset, time_scale, current } => {
            Box::new(AnalyticPaperField {
                scale: *scale,
                offset: DVec2::from(*offset),
                time_scale: *time_scale,
                current: DVec2::from(*current),
            })
        }
        BoundaryConfig::Recorded { file, scale, offset, time_scale, start, current } => {
            let path = scenario.resolve(file);
            let frames = recorded::read_frames(&path)?;
            Box::new(RecordedField::new(
                frames,
                *scale,
                DVec2::from(*offset),
                *time_scale,
                *start,
                DVec2::from(*current),
            ))
        }
        BoundaryConfig::Advected {
            center,
            radius,
            polygon,
            cell_size,
            strength,
            modulation,
            period,
            origin,
            max_segment,
            max_vertices,
            current_factor,
        } => {
            let flow = cellular_flow::CellularFlow {
                cell_size: *cell_size,
                strength: *strength,
                modulation: *modulation,
                period: *period,
                origin: DVec2::from(*origin),
            };
            let initial: Vec<DVec2> = match (center, radius, polygon) {
                (Some(c), Some(r), _) => advected::circle(DVec2::from(*c), *r, 256),
                (_, _, Some(p)) => p.iter().map(|v| DVec2::from(*v)).collect(),
                _ => {
                    return Err(crate::error::InputError::new(
                        Some(&scenario.source),
                        Some("boundary.center"),
                        "give either `center` and `radius` (a circle patch) or `polygon`",
                    ));
                }
            };
            let max_seg = max_segment.unwrap_or(crate::geometry::perimeter(&initial) / 256.0);
            Box::new(AdvectedField::new(initial, flow, max_seg, *max_vertices as usize, *current_factor))
        }
    })
}
