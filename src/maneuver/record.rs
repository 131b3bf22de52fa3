//! A maneuver's Rerun recording (`--rrd`).
//!
//! ```text
//! world/track     the whole track (static line strip), m
//! world/boat      hull outline at its pose, at 10 Hz on the `sim_time` timeline
//! plots/u         surge speed, m/s
//! plots/v         sway speed (to port), m/s
//! plots/r         yaw rate, deg/s (counter-clockwise positive)
//! ```

use std::path::Path;

use rerun::blueprint::{Blueprint, ContainerLike, Horizontal, Spatial2DView, TimeSeriesView, Vertical};
use rerun::{Color, LineStrips2D, Radius, RecordingStreamBuilder, Scalars};

use super::run::Row;
use crate::boats::hull::BoatParams;
use crate::recording::entities::TIMELINE;
use crate::recording::recorder::FLUSH_TIMEOUT;

fn layout() -> Blueprint {
    let plots = Vertical::new([
        ContainerLike::from(TimeSeriesView::new("u, v (m/s)").with_contents(["/plots/u", "/plots/v"])),
        ContainerLike::from(TimeSeriesView::new("r (deg/s)").with_contents(["/plots/r"])),
    ]);
    Blueprint::new(
        Horizontal::new([
            ContainerLike::from(Spatial2DView::new("track").with_origin("/world")),
            ContainerLike::from(plots),
        ])
        .with_column_shares([0.6, 0.4]),
    )
    .with_auto_views(false)
}

/// Write the recording of `rows` to `path`.
pub fn write(path: &Path, name: &str, boat: &BoatParams, rows: &[Row]) -> Result<(), String> {
    use rerun::sink::{FileSink, LogSink};
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let sink: Box<dyn LogSink> = Box::new(FileSink::new(path).map_err(|e| err(&e))?);
    let rec = RecordingStreamBuilder::new("boundary-fleet")
        .recording_id(format!("maneuver-{name}"))
        .with_blueprint(layout())
        .set_sinks(vec![sink])
        .map_err(|e| err(&e))?;
    rec.set_log_time_enabled(false);
    rec.set_log_tick_enabled(false);
    let log = |entity: &str, what: &dyn rerun::AsComponents| rec.log(entity, what).map_err(|e| err(&e));
    let log_static =
        |entity: &str, what: &dyn rerun::AsComponents| rec.log_static(entity, what).map_err(|e| err(&e));
    // Rerun's 2D views are y-down; the simulation is y-up (as in scenario recordings).
    log_static("world", &rerun::Transform3D::from_scale((1.0, -1.0, 1.0)))?;
    let track: Vec<[f32; 2]> = rows.iter().map(|r| [r.x as f32, r.y as f32]).collect();
    log_static(
        "world/track",
        &LineStrips2D::new([track])
            .with_colors([Color::from_rgb(150, 150, 150)])
            .with_radii([Radius::new_ui_points(1.0)]),
    )?;
    for (path, name, (r, g, b)) in [
        ("plots/u", "u (m/s)", (30, 110, 230)),
        ("plots/v", "v (m/s)", (230, 150, 20)),
        ("plots/r", "r (deg/s)", (150, 60, 200)),
    ] {
        log_static(
            path,
            &rerun::SeriesLines::new().with_colors([Color::from_rgb(r, g, b)]).with_names([name]),
        )?;
    }
    let (hl, hw) = (0.5 * boat.length, 0.5 * boat.width);
    for row in rows {
        rec.set_duration_secs(TIMELINE, row.t);
        let (s, c) = row.psi.sin_cos();
        let body = |x: f64, y: f64| [(row.x + c * x - s * y) as f32, (row.y + s * x + c * y) as f32];
        let hull = vec![
            body(-hl, -hw),
            body(0.6 * hl, -hw),
            body(hl, 0.0),
            body(0.6 * hl, hw),
            body(-hl, hw),
            body(-hl, -hw),
        ];
        log(
            "world/boat",
            &LineStrips2D::new([hull])
                .with_colors([Color::from_rgb(31, 119, 180)])
                .with_radii([Radius::new_ui_points(1.5)]),
        )?;
        log("plots/u", &Scalars::single(row.u))?;
        log("plots/v", &Scalars::single(row.v))?;
        log("plots/r", &Scalars::single(row.r.to_degrees()))?;
    }
    let flushed = rec.flush_with_timeout(FLUSH_TIMEOUT);
    rec.disconnect();
    drop(rec);
    flushed.map_err(|e| err(&e))
}
