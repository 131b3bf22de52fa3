//! A frame's drawings buffered per entity and sent as columns (`send_columns`).
//!
//! Logging a row per entity per tick makes Rerun build, batch and measure each row
//! on its own, about 3 µs a call and some 50 calls a tick. Here each entity keeps
//! its rows (time plus the raw points, colours and radii) until they are due (by
//! size or age, [`ColumnBuffer::take_due`]); each component is then built as one
//! Arrow array and the entity's rows go as one chunk. The rows, and so what the
//! viewer shows, are the same as logging them one by one.

use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;

use rerun::external::arrow::array::{Array, ArrayRef, FixedSizeListArray, Float32Array, ListArray};
use rerun::external::arrow::buffer::{OffsetBuffer, ScalarBuffer};
use rerun::external::arrow::datatypes::{DataType, Field};
use rerun::{
    Arrows2D, Color, ComponentDescriptor, LineStrips2D, Points2D, Radius, RecordingStream, Scalars,
    SerializedComponentBatch, SerializedComponentColumn, TimeColumn,
};

use super::entities::TIMELINE;
use crate::geometry::DVec2;

type Xy = [f32; 2];

/// Values of one component, row after row, with each row's count.
#[derive(Debug)]
struct Ragged<T> {
    values: Vec<T>,
    lengths: Vec<usize>,
}

impl<T> Default for Ragged<T> {
    fn default() -> Self {
        Self { values: Vec::new(), lengths: Vec::new() }
    }
}

impl<T> Ragged<T> {
    fn push_row(&mut self, row: impl IntoIterator<Item = T>) {
        let before = self.values.len();
        self.values.extend(row);
        self.lengths.push(self.values.len() - before);
    }

    /// A row of a component that may be left out: an empty slice leaves it out, as
    /// an archetype logged without it.
    fn push_given(&mut self, row: &[T])
    where
        T: Copy,
    {
        if !row.is_empty() {
            self.push_row(row.iter().copied());
        }
    }

    fn take(&mut self) -> (Vec<T>, Vec<usize>) {
        (std::mem::take(&mut self.values), std::mem::take(&mut self.lengths))
    }

    /// Empty, with room for as many values and rows as this holds.
    fn with_room(&self) -> Self {
        Self {
            values: Vec::with_capacity(self.values.len()),
            lengths: Vec::with_capacity(self.lengths.len()),
        }
    }
}

/// Points as Rerun's `Vec2D` (a fixed-size list of two f32s), built from the flat
/// coordinates at once. Rerun's generic serializer walks every point through
/// nested iterators, which was most of the sending thread's time.
fn vec2d_array(points: Vec<Xy>) -> FixedSizeListArray {
    let coordinates = Float32Array::new(ScalarBuffer::from(points.into_flattened()), None);
    FixedSizeListArray::new(
        Arc::new(Field::new("item", DataType::Float32, false)),
        2,
        Arc::new(coordinates),
        None,
    )
}

/// Strips as Rerun's `LineStrip2D` (a list of `Vec2D`), one per entry of `lengths`.
fn strips_array(points: Vec<Xy>, lengths: &[usize]) -> ListArray {
    let points = vec2d_array(points);
    let item = Arc::new(Field::new("item", points.data_type().clone(), false));
    ListArray::new(item, OffsetBuffer::from_lengths(lengths.iter().copied()), Arc::new(points), None)
}

fn batch(array: impl Array + 'static, descriptor: ComponentDescriptor) -> Option<SerializedComponentBatch> {
    let array: ArrayRef = Arc::new(array);
    Some(SerializedComponentBatch::new(array, descriptor))
}

/// A line strip to draw: its points, and whether it returns to the first.
#[derive(Debug, Clone, Copy)]
pub struct Strip<'a> {
    pub points: &'a [DVec2],
    pub closed: bool,
}

impl<'a> Strip<'a> {
    pub fn open(points: &'a [DVec2]) -> Self {
        Self { points, closed: false }
    }

    pub fn closed(points: &'a [DVec2]) -> Self {
        Self { points, closed: true }
    }

    fn len(&self) -> usize {
        self.points.len() + usize::from(self.closed && !self.points.is_empty())
    }

    /// The points as Rerun draws them, in f32, the first again at the end if closed.
    fn xy(&self) -> impl Iterator<Item = Xy> + 'a {
        let xy = |p: &DVec2| [p.x as f32, p.y as f32];
        let back = if self.closed { self.points.first().map(xy) } else { None };
        self.points.iter().map(xy).chain(back)
    }
}

/// One frame of one entity, as the recorder draws it.
pub enum Drawing<'a> {
    /// Converted as they are buffered, so a frame's strips need no copies of their own.
    Strips {
        strips: &'a [Strip<'a>],
        colors: &'a [Color],
        radii: &'a [Radius],
    },
    Points {
        positions: Vec<Xy>,
        colors: Vec<Color>,
        radii: &'a [Radius],
    },
    Arrows {
        vectors: Vec<Xy>,
        origins: Vec<Xy>,
        colors: &'a [Color],
        radii: &'a [Radius],
    },
    Scalar(f64),
}

impl Drawing<'_> {
    /// About what the row takes as Arrow columns, bytes: values and offsets.
    fn bytes(&self) -> usize {
        let (xy, color, radius, offset) = (8, 4, 4, 4);
        let time = 8;
        time + match self {
            Drawing::Strips { strips, colors, radii } => {
                let points: usize = strips.iter().map(Strip::len).sum();
                points * xy + (strips.len() + 1) * offset + colors.len() * color + radii.len() * radius
            }
            Drawing::Points { positions, colors, radii } => {
                positions.len() * xy + colors.len() * color + radii.len() * radius + 3 * offset
            }
            Drawing::Arrows { vectors, origins, colors, radii } => {
                (vectors.len() + origins.len()) * xy
                    + colors.len() * color
                    + radii.len() * radius
                    + 4 * offset
            }
            Drawing::Scalar(_) => 8 + offset,
        }
    }
}

/// The kind of a [`Drawing`]; an entity holds one buffer per kind it is drawn with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    Strips,
    Points,
    Arrows,
    Scalar,
}

/// The buffered rows of one entity and kind.
#[derive(Debug, Default)]
struct Rows {
    times: Vec<f64>,
    /// About what the rows take as Arrow columns, bytes.
    bytes: usize,
    /// The strips' points, one entry of `lengths` a strip.
    strip_points: Ragged<Xy>,
    /// Strips per row.
    strips: Vec<usize>,
    /// Positions or vectors.
    points: Ragged<Xy>,
    origins: Ragged<Xy>,
    colors: Ragged<Color>,
    radii: Ragged<Radius>,
    scalars: Vec<f64>,
}

impl Rows {
    fn push(&mut self, t: f64, drawing: Drawing) {
        self.times.push(t);
        self.bytes += drawing.bytes();
        match drawing {
            Drawing::Strips { strips, colors, radii } => {
                self.strips.push(strips.len());
                for strip in strips {
                    self.strip_points.push_row(strip.xy());
                }
                self.colors.push_given(colors);
                self.radii.push_given(radii);
            }
            Drawing::Points { positions, colors, radii } => {
                self.points.push_row(positions);
                // One colour per point: given even when there are no points.
                self.colors.push_row(colors);
                self.radii.push_given(radii);
            }
            Drawing::Arrows { vectors, origins, colors, radii } => {
                self.points.push_row(vectors);
                self.origins.push_row(origins);
                self.colors.push_given(colors);
                self.radii.push_given(radii);
            }
            Drawing::Scalar(v) => self.scalars.push(v),
        }
    }

    /// The rows, leaving room for as many again: an entity draws about as much from
    /// one chunk to the next, so its buffers need not grow row by row.
    fn take_keeping_room(&mut self) -> Rows {
        let room = Rows {
            times: Vec::with_capacity(self.times.len()),
            bytes: 0,
            strip_points: self.strip_points.with_room(),
            strips: Vec::with_capacity(self.strips.len()),
            points: self.points.with_room(),
            origins: self.origins.with_room(),
            colors: self.colors.with_room(),
            radii: self.radii.with_room(),
            scalars: Vec::with_capacity(self.scalars.len()),
        };
        std::mem::replace(self, room)
    }

    /// The rows as component columns, each partitioned by its own row lengths (a
    /// strip's three colours, a point cloud's one radius).
    fn columns(&mut self, kind: Kind) -> Result<Vec<SerializedComponentColumn>, String> {
        let rows = self.times.len();
        let (colors, color_lengths) = self.colors.take();
        let (radii, radii_lengths) = self.radii.take();
        let parts: Vec<(Option<SerializedComponentBatch>, Vec<usize>)> = match kind {
            Kind::Strips => {
                let (points, point_lengths) = self.strip_points.take();
                let strips = batch(strips_array(points, &point_lengths), LineStrips2D::descriptor_strips());
                let a = LineStrips2D::update_fields().with_colors(colors).with_radii(radii);
                vec![
                    (strips, std::mem::take(&mut self.strips)),
                    (a.colors, color_lengths),
                    (a.radii, radii_lengths),
                ]
            }
            Kind::Points => {
                let (positions, lengths) = self.points.take();
                let positions = batch(vec2d_array(positions), Points2D::descriptor_positions());
                let a = Points2D::update_fields().with_colors(colors).with_radii(radii);
                vec![(positions, lengths), (a.colors, color_lengths), (a.radii, radii_lengths)]
            }
            Kind::Arrows => {
                let (vectors, lengths) = self.points.take();
                let (origins, origin_lengths) = self.origins.take();
                let vectors = batch(vec2d_array(vectors), Arrows2D::descriptor_vectors());
                let origins = batch(vec2d_array(origins), Arrows2D::descriptor_origins());
                let a = Arrows2D::update_fields().with_colors(colors).with_radii(radii);
                vec![
                    (vectors, lengths),
                    (origins, origin_lengths),
                    (a.colors, color_lengths),
                    (a.radii, radii_lengths),
                ]
            }
            Kind::Scalar => {
                let values = std::mem::take(&mut self.scalars);
                let lengths = vec![1; values.len()];
                vec![(Scalars::update_fields().with_scalars(values).scalars, lengths)]
            }
        };
        let mut columns = Vec::with_capacity(parts.len());
        for (batch, lengths) in parts {
            // A component no row gave (no radii for the boats' arrows) is left out.
            match (batch, lengths.len()) {
                (_, 0) => {}
                (Some(batch), n) if n == rows => {
                    columns.push(batch.partitioned(lengths).map_err(|e| format!("recording: {e}"))?)
                }
                (_, n) => return Err(format!("recording: a component given in {n} of {rows} rows")),
            }
        }
        Ok(columns)
    }
}

/// An entity of a [`ColumnBuffer`], to draw to without looking its path up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Entity(usize);

/// Every entity's rows since they were last sent, by kind.
#[derive(Default)]
pub struct ColumnBuffer {
    /// Each entity's path and rows, in the order first drawn.
    entities: Vec<(String, BTreeMap<Kind, Rows>)>,
    index: HashMap<String, Entity>,
    /// Rows buffered, over all entities.
    pending: usize,
}

impl ColumnBuffer {
    /// The entity at `path`, added the first time. A hundred boats draw five entities
    /// each a frame, and looking their paths up was most of the drawing's time.
    pub fn entity(&mut self, path: &str) -> Entity {
        if let Some(&entity) = self.index.get(path) {
            return entity;
        }
        let entity = Entity(self.entities.len());
        self.entities.push((path.to_string(), BTreeMap::new()));
        self.index.insert(path.to_string(), entity);
        entity
    }

    pub fn push(&mut self, path: &str, t: f64, drawing: Drawing) {
        let entity = self.entity(path);
        self.push_to(entity, t, drawing);
    }

    pub fn push_to(&mut self, entity: Entity, t: f64, drawing: Drawing) {
        let kind = match drawing {
            Drawing::Strips { .. } => Kind::Strips,
            Drawing::Points { .. } => Kind::Points,
            Drawing::Arrows { .. } => Kind::Arrows,
            Drawing::Scalar(_) => Kind::Scalar,
        };
        self.entities[entity.0].1.entry(kind).or_default().push(t, drawing);
        self.pending += 1;
    }

    pub fn is_empty(&self) -> bool {
        self.pending == 0
    }

    /// Move out the rows due to be sent: those of every entity and kind whose rows
    /// reach `max_bytes`, or whose oldest row is at least `max_age` s older than `t`.
    /// An entity drawn with little (a scalar, a hull) so waits to make a chunk worth
    /// its fixed cost (Rerun writes a schema with every chunk), and one drawn with
    /// much (a curve and its band) goes in chunks of about `max_bytes`. The entities
    /// stay, so [`Entity`] handles stay good.
    pub fn take_due(&mut self, t: f64, max_age: f64, max_bytes: usize) -> ColumnBuffer {
        let mut due = ColumnBuffer::default();
        for (path, kinds) in self.entities.iter_mut() {
            for (kind, rows) in kinds.iter_mut() {
                let oldest = rows.times.first().copied();
                if oldest.is_some_and(|oldest| rows.bytes >= max_bytes || t - oldest >= max_age) {
                    let rows = rows.take_keeping_room();
                    self.pending -= rows.times.len();
                    due.pending += rows.times.len();
                    let entity = due.entity(path);
                    due.entities[entity.0].1.insert(*kind, rows);
                }
            }
        }
        due
    }

    /// Move out every buffered row (the entities stay).
    pub fn take_all(&mut self) -> ColumnBuffer {
        self.take_due(f64::INFINITY, 0.0, 0)
    }

    /// Send every entity's rows as one chunk per kind, in the order first drawn.
    pub fn flush(&mut self, rec: &RecordingStream) -> Result<(), String> {
        for (path, kinds) in self.entities.iter_mut() {
            for (kind, rows) in kinds.iter_mut().filter(|(_, rows)| !rows.times.is_empty()) {
                let columns = rows.columns(*kind)?;
                rows.bytes = 0;
                let times = TimeColumn::new_duration_secs(TIMELINE, std::mem::take(&mut rows.times));
                rec.send_columns(path.as_str(), [times], columns).map_err(|e| format!("recording: {e}"))?;
            }
        }
        self.pending = 0;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::inspect::read_rrd;
    use rerun::RecordingStreamBuilder;

    impl ColumnBuffer {
        fn rows(&self, path: &str, kind: Kind) -> &Rows {
            &self.entities[self.index[path].0].1[&kind]
        }
    }

    fn stream(path: &std::path::Path) -> RecordingStream {
        RecordingStreamBuilder::new("columns-test").recording_id("same").save(path).expect("file sink")
    }

    /// Every kind of drawing, sent as columns, gives the rows that logging each
    /// archetype on its own gives.
    #[test]
    fn columns_hold_the_rows_that_logging_them_one_by_one_gives() {
        let dir = std::env::temp_dir().join(format!("boundary-fleet-columns-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (by_row, by_column) = (dir.join("rows.rrd"), dir.join("columns.rrd"));
        let (rows, columns) = (stream(&by_row), stream(&by_column));
        let mut buffer = ColumnBuffer::default();
        let colors = [Color::from_rgb(1, 2, 3), Color::from_rgb(4, 5, 6)];
        let radii = [Radius::new_ui_points(1.5)];
        for k in 0..5 {
            let t = 0.5 * k as f64;
            let a = k as f32;
            let strips =
                vec![vec![[a, 0.0], [1.0, a]], vec![[2.0, 2.0]; k], vec![[a, 1.0], [0.0, 0.0], [a, 1.0]]];
            let d = |p: &[f32; 2]| DVec2::new(p[0] as f64, p[1] as f64);
            let (first, second) =
                (strips[0].iter().map(d).collect::<Vec<_>>(), strips[1].iter().map(d).collect::<Vec<_>>());
            // The third, closed: its first point again at the end.
            let third: Vec<DVec2> = strips[2][..2].iter().map(d).collect();
            let points: Vec<[f32; 2]> = (0..k).map(|j| [j as f32, a]).collect();
            let point_colors: Vec<Color> = (0..k).map(|j| colors[j % 2]).collect();
            let (vectors, origins) = (vec![[a, 1.0], [0.0, a]], vec![[0.0, 0.0], [a, a]]);
            rows.set_duration_secs(TIMELINE, t);
            rows.log("s", &LineStrips2D::new(strips.clone()).with_colors(colors).with_radii(radii)).unwrap();
            rows.log("p", &Points2D::new(points.clone()).with_colors(point_colors.clone()).with_radii(radii))
                .unwrap();
            rows.log(
                "a",
                &Arrows2D::from_vectors(vectors.clone()).with_origins(origins.clone()).with_colors(colors),
            )
            .unwrap();
            rows.log("x", &Scalars::single(0.25 * k as f64)).unwrap();
            let drawn = [Strip::open(&first), Strip::open(&second), Strip::closed(&third)];
            buffer.push("s", t, Drawing::Strips { strips: &drawn, colors: &colors, radii: &radii });
            buffer.push("p", t, Drawing::Points { positions: points, colors: point_colors, radii: &radii });
            buffer.push("a", t, Drawing::Arrows { vectors, origins, colors: &colors, radii: &[] });
            buffer.push("x", t, Drawing::Scalar(0.25 * k as f64));
            if k == 2 {
                // Two flushes: the rows come back in one series all the same.
                buffer.flush(&columns).unwrap();
            }
        }
        buffer.flush(&columns).unwrap();
        assert!(buffer.is_empty());
        drop((rows, columns));
        let (a, b) = (read_rrd(&by_row).unwrap(), read_rrd(&by_column).unwrap());
        assert_eq!(a.rows.len(), 10, "every component of the four kinds: {:?}", a.rows.keys());
        assert_eq!(a.rows, b.rows);
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Rows are due by size or by age, entity by entity, and each row is taken once.
    #[test]
    fn rows_are_due_when_large_enough_or_old_enough() {
        let mut buffer = ColumnBuffer::default();
        let (colors, radii) = ([Color::from_rgb(1, 2, 3)], [Radius::new_ui_points(1.0)]);
        for k in 0..10 {
            let t = k as f64;
            // 100 points a row: 8 + 4 · 2 offsets + 800 + 4 + 4 = 824 bytes.
            let points = vec![DVec2::new(t, 0.0); 100];
            let strips = [Strip::open(&points)];
            buffer.push("curve", t, Drawing::Strips { strips: &strips, colors: &colors, radii: &radii });
            buffer.push("x", t, Drawing::Scalar(t));
            if k == 2 {
                // 3 × 824 bytes: not yet 3000; the scalars are 2 s old.
                assert!(buffer.take_due(t, 5.0, 3000).is_empty());
            }
            if k == 3 {
                let due = buffer.take_due(t, 5.0, 3000);
                assert_eq!(due.pending, 4, "the curve's four rows, 3296 bytes");
                assert_eq!(due.entities.iter().map(|e| e.0.as_str()).collect::<Vec<_>>(), ["curve"]);
                assert_eq!(buffer.pending, 4, "the scalars' four");
            }
            if k == 5 {
                let due = buffer.take_due(t, 5.0, 3000);
                assert_eq!(due.pending, 6, "the scalars, the oldest 5 s old");
                assert_eq!(due.rows("x", Kind::Scalar).times, [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
            }
        }
        assert_eq!(buffer.pending, 10, "the curve's rows from 4 s and the scalars' from 6 s");
        assert_eq!(buffer.rows("curve", Kind::Strips).times[0], 4.0);
        assert_eq!(buffer.rows("x", Kind::Scalar).times[0], 6.0);
        let (curve, x) = (buffer.entity("curve"), buffer.entity("x"));
        assert_eq!((curve, x), (Entity(0), Entity(1)), "the entities stay where they were");
        let all = buffer.take_all();
        assert_eq!((all.pending, buffer.pending), (10, 0));
        assert!(buffer.take_all().is_empty());
    }

    /// The strips and points built here have the Arrow types Rerun's own
    /// serializer gives them.
    #[test]
    fn direct_arrays_have_rerun_types() {
        use rerun::Loggable;
        let points = vec![[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]];
        assert_eq!(vec2d_array(points.clone()).data_type(), &rerun::datatypes::Vec2D::arrow_datatype());
        let strips = strips_array(points, &[2, 1]);
        assert_eq!(strips.data_type(), &rerun::components::LineStrip2D::arrow_datatype());
        assert_eq!(strips.value_length(1), 1);
    }
}
