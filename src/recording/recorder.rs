//! Logging a run to Rerun. The simulation's recording observer hands over plain data (points, numbers);
//! this module decides how it looks.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use rerun::{Color, Radius, RecordingStream, RecordingStreamBuilder, TextLog};

use super::blueprint::default_layout;
use super::columns::{ColumnBuffer, Drawing, Entity, Strip};
use super::entities as ent;
use super::sender::ColumnSender;
use crate::geometry::DVec2;

/// Where the recording goes: any combination of a file, a viewer to connect to, a spawned viewer.
#[derive(Debug, Clone, Default)]
pub struct Sinks {
    pub rrd: Option<PathBuf>,
    pub connect: Option<String>,
    pub spawn: bool,
}

/// One boat's state for drawing.
#[derive(Debug, Clone)]
pub struct BoatFrame {
    pub position: DVec2,
    pub heading: f64,
    pub length: f64,
    pub width: f64,
    /// Thruster world points and thrust as a fraction of the maximum (port, starboard).
    pub thrusters: [(DVec2, f64); 2],
    pub path: Vec<DVec2>,
    pub piecewise: Vec<DVec2>,
    /// P'_i as the labels measure it, where that is another path (`labels = "carried"`).
    pub piecewise_carried: Option<Vec<DVec2>>,
    pub tracking_error: f64,
    pub distribution_error: Option<f64>,
}

/// An entity's buffered rows are sent once they come to this many bytes: the
/// largest chunk Rerun's viewer keeps whole (its `ChunkStoreConfig` default, 384 KiB);
/// larger ones it splits, smaller ones it compacts.
pub const CHUNK_BYTES: usize = 384 * 1024;
/// …or once the oldest of them is this many simulated seconds old, which bounds the
/// memory the little-drawn entities (scalars, hulls) hold…
pub const MAX_BUFFERED_S: f64 = 120.0;
/// …checked every this many simulated seconds…
pub const CHECK_EVERY_S: f64 = 5.0;
/// …and all of them, when a viewer watches live, at least this often in wall time
/// (and at the end).
pub const LIVE_FLUSH: Duration = Duration::from_millis(100);

pub struct Recorder {
    rec: RecordingStream,
    /// Each tick's drawings, until the next flush.
    columns: ColumnBuffer,
    /// Sends the flushed drawings, off the simulation's thread.
    sender: ColumnSender,
    /// The frame time set last, s.
    time: f64,
    /// When the buffered rows were last checked for any due, s.
    checked_at: f64,
    /// A viewer is connected (or spawned): flush on wall time too.
    live: bool,
    flushed_wall: Instant,
    /// Each boat's entities, as boats are first drawn.
    boat_entities: Vec<BoatEntities>,
}

/// One boat's entities in the buffer.
#[derive(Clone, Copy)]
struct BoatEntities {
    body: Entity,
    path: Entity,
    piecewise: Entity,
    /// Made when first drawn, so that runs without carried labels have no such entity.
    piecewise_carried: Option<Entity>,
    tracking_error: Entity,
    distribution_error: Entity,
}

impl BoatEntities {
    fn new(columns: &mut ColumnBuffer, i: usize) -> Self {
        let paths = ent::BoatEntities::new(i);
        Self {
            body: columns.entity(&paths.body),
            path: columns.entity(&paths.path),
            piecewise: columns.entity(&paths.piecewise),
            piecewise_carried: None,
            tracking_error: columns.entity(&paths.tracking_error),
            distribution_error: columns.entity(&paths.distribution_error),
        }
    }
}

const PALETTE: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

pub fn robot_color(i: usize) -> Color {
    robot_color_alpha(i, 255)
}

pub fn robot_color_alpha(i: usize, alpha: u8) -> Color {
    let (r, g, b) = PALETTE[i % PALETTE.len()];
    Color::from_unmultiplied_rgba(r, g, b, alpha)
}

fn xy(points: &[DVec2]) -> Vec<[f32; 2]> {
    points.iter().map(|p| [p.x as f32, p.y as f32]).collect()
}

pub type RecordResult<T> = Result<T, String>;

/// The inner and outer edges of a ±2σ band along a closed curve, offset along its normals.
fn band_edges(curve: &[(DVec2, f64)]) -> (Vec<DVec2>, Vec<DVec2>) {
    let n = curve.len();
    (0..n)
        .map(|k| {
            let tangent = curve[(k + 1) % n].0 - curve[(k + n - 1) % n].0;
            let normal = DVec2::new(tangent.y, -tangent.x).normalize_or_zero();
            let (p, sigma) = curve[k];
            (p - normal * (2.0 * sigma), p + normal * (2.0 * sigma))
        })
        .unzip()
}

/// Longest wait for the sinks at the end of a run.
pub const FLUSH_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(20);

fn err(e: impl std::fmt::Display) -> String {
    format!("recording: {e}")
}

/// Fail unless something accepts TCP connections at the URL's host and port.
fn check_reachable(url: &str) -> RecordResult<()> {
    use std::net::{TcpStream, ToSocketAddrs};
    let rest = url.split_once("://").map_or(url, |(_, r)| r);
    let authority = rest.split('/').next().unwrap_or(rest);
    let addrs: Vec<_> = authority
        .to_socket_addrs()
        .map_err(|e| format!("--connect: cannot resolve `{authority}` in `{url}`: {e}"))?
        .collect();
    let reachable =
        addrs.iter().any(|a| TcpStream::connect_timeout(a, std::time::Duration::from_secs(2)).is_ok());
    if reachable {
        Ok(())
    } else {
        Err(format!(
            "--connect: no Rerun viewer is listening at {authority}; start one with `rerun`, or use --spawn"
        ))
    }
}

impl Recorder {
    /// Open the sinks. `recording_id` is derived from the scenario and seed so the same run
    /// gets the same id. Without a `footer` the .rrd has no chunk manifest: Rerun keeps
    /// the manifest in memory until the file closes, which grows without bound on a
    /// long run (`rerun rrd optimize` adds one afterwards).
    pub fn open(
        application: &'static str,
        recording_id: &str,
        sinks: &Sinks,
        footer: bool,
    ) -> RecordResult<Self> {
        use rerun::sink::{FileSink, FileSinkOptions, GrpcSink, LogSink};
        let mut list: Vec<Box<dyn LogSink>> = Vec::new();
        if let Some(path) = &sinks.rrd {
            let options = FileSinkOptions { write_footer: footer };
            let sink = FileSink::with_options(path.clone(), options)
                .map_err(|e| format!("{}: {e}", path.display()))?;
            list.push(Box::new(sink));
        }
        if sinks.spawn {
            rerun::spawn(&rerun::SpawnOptions::default())
                .map_err(|e| format!("--spawn: cannot start the rerun viewer: {e}"))?;
            let uri = rerun::DEFAULT_CONNECT_URL.parse().map_err(err)?;
            list.push(Box::new(GrpcSink::new(uri)));
        }
        if let Some(url) = &sinks.connect {
            let uri = url.parse().map_err(|e| format!("--connect: `{url}` is not a Rerun gRPC URL: {e}"))?;
            // A gRPC sink with nobody listening blocks the run once its queue fills, so
            // check that a viewer is there first.
            check_reachable(url)?;
            list.push(Box::new(GrpcSink::new(uri)));
        }
        let rec = RecordingStreamBuilder::new(application)
            .recording_id(recording_id)
            .with_blueprint(default_layout())
            .set_sinks(list)
            .map_err(err)?;
        rec.set_log_time_enabled(false);
        rec.set_log_tick_enabled(false);
        // The simulation is y-up; Rerun's 2D views are y-down. Mirror the world once, so
        // the map looks as plotted and counter-clockwise stays counter-clockwise, while
        // hovered coordinates stay the simulation's own.
        rec.log_static("world", &rerun::Transform3D::from_scale((1.0, -1.0, 1.0))).map_err(err)?;
        // Plot colours match the map: estimate blue, forecast purple, baseline orange;
        // persistence (the held estimate) grey-blue, early estimates light blue.
        for (path, name, (r, g, b)) in [
            (ent::DELTA, "δ estimate", (30, 110, 230)),
            (ent::EARLY_DELTA, "δ early estimate (lowered degree)", (120, 180, 250)),
            (ent::FORECAST_DELTA, "δ forecast", (150, 60, 200)),
            (ent::PERSISTENCE_DELTA, "δ persistence", (120, 130, 150)),
            (ent::BASELINE_DELTA, "δ polygon baseline", (230, 150, 20)),
            (ent::BAND_COVERAGE, "band coverage (share within 2σ)", (30, 110, 230)),
            (ent::FORECAST_BAND_COVERAGE, "forecast band coverage", (150, 60, 200)),
            (ent::TOTAL_VARIATION, "total variation e(t)", (200, 200, 200)),
        ] {
            let style = rerun::SeriesLines::new().with_colors([Color::from_rgb(r, g, b)]).with_names([name]);
            rec.log_static(path, &style).map_err(err)?;
        }
        let live = sinks.spawn || sinks.connect.is_some();
        let sender = ColumnSender::new(&rec)?;
        Ok(Self {
            rec,
            columns: ColumnBuffer::default(),
            sender,
            time: 0.0,
            checked_at: 0.0,
            live,
            flushed_wall: Instant::now(),
            boat_entities: Vec::new(),
        })
    }

    /// Set the time of what follows; sends the buffered rows that are due.
    pub fn set_time(&mut self, t: f64) -> RecordResult<()> {
        self.time = t;
        self.rec.set_duration_secs(ent::TIMELINE, t);
        if self.live && self.flushed_wall.elapsed() >= LIVE_FLUSH {
            return self.flush();
        }
        if t - self.checked_at < CHECK_EVERY_S {
            return Ok(());
        }
        self.checked_at = t;
        let due = self.columns.take_due(t, MAX_BUFFERED_S, CHUNK_BYTES);
        if due.is_empty() { Ok(()) } else { self.sender.send(due) }
    }

    /// Send every buffered row (queued to the sending thread).
    pub fn flush(&mut self) -> RecordResult<()> {
        self.checked_at = self.time;
        self.flushed_wall = Instant::now();
        if self.columns.is_empty() {
            return Ok(());
        }
        self.sender.send(self.columns.take_all())
    }

    fn draw(&mut self, path: &str, drawing: Drawing) {
        self.columns.push(path, self.time, drawing);
    }

    fn draw_to(&mut self, entity: Entity, drawing: Drawing) {
        self.columns.push_to(entity, self.time, drawing);
    }

    fn log(&self, path: &str, what: &impl rerun::AsComponents) -> RecordResult<()> {
        self.rec.log(path, what).map_err(err)
    }

    pub fn true_boundary(&mut self, poly: &[DVec2]) {
        let (colors, radii) = ([Color::from_rgb(235, 235, 235)], [Radius::new_ui_points(1.5)]);
        self.draw(
            ent::TRUE_BOUNDARY,
            Drawing::Strips { strips: &[Strip::closed(poly)], colors: &colors, radii: &radii },
        );
    }

    /// The fitted curve and its ±2σ band (two thin strips).
    pub fn estimate(&mut self, curve: &[(DVec2, f64)]) {
        let pts: Vec<DVec2> = curve.iter().map(|c| c.0).collect();
        let (inner, outer) = band_edges(curve);
        let blue = Color::from_rgb(30, 110, 230);
        let band = Color::from_unmultiplied_rgba(30, 110, 230, 110);
        let radii = [Radius::new_ui_points(2.0), Radius::new_ui_points(0.75), Radius::new_ui_points(0.75)];
        let strips = [Strip::closed(&pts), Strip::closed(&inner), Strip::closed(&outer)];
        self.draw(
            ent::ESTIMATE,
            Drawing::Strips { strips: &strips, colors: &[blue, band, band], radii: &radii },
        );
    }

    /// The forecast curve and, from `band`, its ±2σ band.
    pub fn forecast(&mut self, pts: &[DVec2], band: &[(DVec2, f64)]) {
        let (inner, outer) = band_edges(band);
        let purple = Color::from_rgb(150, 60, 200);
        let faint = Color::from_unmultiplied_rgba(150, 60, 200, 90);
        let radii = [Radius::new_ui_points(1.0), Radius::new_ui_points(0.5), Radius::new_ui_points(0.5)];
        let strips = [Strip::closed(pts), Strip::closed(&inner), Strip::closed(&outer)];
        self.draw(
            ent::FORECAST,
            Drawing::Strips { strips: &strips, colors: &[purple, faint, faint], radii: &radii },
        );
    }

    pub fn baseline(&mut self, pts: &[DVec2]) {
        let (colors, radii) = ([Color::from_rgb(230, 150, 20)], [Radius::new_ui_points(1.0)]);
        self.draw(
            ent::BASELINE,
            Drawing::Strips { strips: &[Strip::closed(pts)], colors: &colors, radii: &radii },
        );
    }

    pub fn samples(&mut self, samples: &[(usize, DVec2)]) {
        let positions: Vec<[f32; 2]> = samples.iter().map(|s| [s.1.x as f32, s.1.y as f32]).collect();
        let colors: Vec<Color> = samples.iter().map(|s| robot_color(s.0)).collect();
        self.draw(ent::SAMPLES, Drawing::Points { positions, colors, radii: &[Radius::new_ui_points(2.0)] });
    }

    pub fn boats(&mut self, boats: &[Option<BoatFrame>]) {
        while self.boat_entities.len() < boats.len() {
            let entities = BoatEntities::new(&mut self.columns, self.boat_entities.len());
            self.boat_entities.push(entities);
        }
        for (i, boat) in boats.iter().enumerate() {
            let Some(b) = boat else { continue };
            if b.piecewise_carried.is_some() && self.boat_entities[i].piecewise_carried.is_none() {
                let path = ent::piecewise_carried(i);
                self.boat_entities[i].piecewise_carried = Some(self.columns.entity(&path));
            }
            let entities = self.boat_entities[i];
            let color = robot_color(i);
            let (s, c) = b.heading.sin_cos();
            let body = |x: f64, y: f64| b.position + DVec2::new(c * x - s * y, s * x + c * y);
            let (hl, hw) = (0.5 * b.length, 0.5 * b.width);
            let hull =
                [body(-hl, -hw), body(0.6 * hl, -hw), body(hl, 0.0), body(0.6 * hl, hw), body(-hl, hw)];
            let outline = [Radius::new_ui_points(1.5)];
            self.draw_to(
                entities.body,
                Drawing::Strips { strips: &[Strip::closed(&hull)], colors: &[color], radii: &outline },
            );
            // Heading arrow (hull length ahead) and thrust arrows (length ∝ thrust),
            // in the same rows as the outline.
            let fwd = DVec2::new(c, s);
            let mut origins = vec![b.position];
            let mut vectors = vec![fwd * (2.0 * b.length)];
            for (p, frac) in b.thrusters {
                origins.push(p);
                vectors.push(fwd * (frac * 1.5 * b.length));
            }
            let colors = [color, Color::from_rgb(220, 60, 60), Color::from_rgb(60, 180, 60)];
            self.draw_to(
                entities.body,
                Drawing::Arrows { vectors: xy(&vectors), origins: xy(&origins), colors: &colors, radii: &[] },
            );
            let (faded, thin) = (robot_color_alpha(i, 120), [Radius::new_ui_points(0.75)]);
            let strips = [Strip::open(&b.path)];
            self.draw_to(entities.path, Drawing::Strips { strips: &strips, colors: &[faded], radii: &thin });
            let strips = [Strip::open(&b.piecewise)];
            let radii = [Radius::new_ui_points(3.0)];
            self.draw_to(
                entities.piecewise,
                Drawing::Strips { strips: &strips, colors: &[color], radii: &radii },
            );
            if let (Some(entity), Some(carried)) = (entities.piecewise_carried, &b.piecewise_carried) {
                let strips = [Strip::open(carried)];
                let radii = [Radius::new_ui_points(1.5)];
                let colors = [robot_color_alpha(i, 170)];
                self.draw_to(entity, Drawing::Strips { strips: &strips, colors: &colors, radii: &radii });
            }
            if b.tracking_error.is_finite() {
                self.draw_to(entities.tracking_error, Drawing::Scalar(b.tracking_error));
            }
            if let Some(e) = b.distribution_error.filter(|e| e.is_finite()) {
                self.draw_to(entities.distribution_error, Drawing::Scalar(e));
            }
        }
    }

    /// Arrows from points of the estimate to where the measured flow carries them
    /// in one horizon (every `step`-th of the curves' points).
    pub fn carried(&mut self, from: &[DVec2], to: &[DVec2], step: usize) {
        let origins: Vec<DVec2> = from.iter().step_by(step.max(1)).copied().collect();
        let vectors: Vec<DVec2> = from.iter().zip(to).step_by(step.max(1)).map(|(a, b)| *b - *a).collect();
        let (colors, radii) = ([Color::from_rgb(150, 60, 200)], [Radius::new_ui_points(0.75)]);
        self.draw(
            ent::CARRIED,
            Drawing::Arrows { vectors: xy(&vectors), origins: xy(&origins), colors: &colors, radii: &radii },
        );
    }

    pub fn flow(&mut self, arrows: &[(DVec2, DVec2)]) {
        let origins: Vec<DVec2> = arrows.iter().map(|a| a.0).collect();
        let vectors: Vec<DVec2> = arrows.iter().map(|a| a.1).collect();
        let (colors, radii) =
            ([Color::from_unmultiplied_rgba(90, 160, 220, 70)], [Radius::new_ui_points(0.5)]);
        self.draw(
            ent::FLOW,
            Drawing::Arrows { vectors: xy(&vectors), origins: xy(&origins), colors: &colors, radii: &radii },
        );
    }

    /// A point of a time series; not-a-number values are left out, as gaps.
    pub fn scalar(&mut self, path: &str, value: f64) {
        if value.is_finite() {
            self.draw(path, Drawing::Scalar(value));
        }
    }

    pub fn event(&self, text: &str, warn: bool) -> RecordResult<()> {
        let level = if warn { rerun::TextLogLevel::WARN } else { rerun::TextLogLevel::INFO };
        self.log(ent::EVENTS, &TextLog::new(text).with_level(level))
    }

    /// Flush everything; the file sink writes its footer when the stream closes.
    /// A viewer that cannot be reached fails the flush after at most [`FLUSH_TIMEOUT`].
    pub fn finish(mut self) -> RecordResult<()> {
        let buffered = self.flush().and(self.sender.finish());
        let flushed = self.rec.flush_with_timeout(FLUSH_TIMEOUT);
        self.rec.disconnect();
        drop(self.rec);
        buffered?;
        flushed.map_err(|e| format!("recording: could not deliver everything (is the viewer running?): {e}"))
    }
}
