//! A frame's drawings buffered per entity and sent as columns (`send_columns`).
//!
//! Logging a row per entity per tick makes Rerun build, batch and measure each row
//! on its own, about 3 µs a call and some 50 calls a tick. Here each entity keeps
//! its rows (time plus the raw points, colours and radii) until a flush, which
//! serializes each component once and sends one chunk per entity. The rows, and
//! so what the viewer shows, are the same as logging them one by one.

use std::collections::BTreeMap;

use rerun::{
    Arrows2D, Color, LineStrips2D, Points2D, Radius, RecordingStream, Scalars, SerializedComponentBatch,
    SerializedComponentColumn, TimeColumn,
};

use super::entities::TIMELINE;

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
}

/// One frame of one entity, as the recorder draws it.
pub enum Drawing<'a> {
    Strips { strips: Vec<Vec<Xy>>, colors: &'a [Color], radii: &'a [Radius] },
    Points { positions: Vec<Xy>, colors: Vec<Color>, radii: &'a [Radius] },
    Arrows { vectors: Vec<Xy>, origins: Vec<Xy>, colors: &'a [Color], radii: &'a [Radius] },
    Scalar(f64),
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
    /// Strips, positions or vectors.
    geometry: Ragged<Vec<Xy>>,
    points: Ragged<Xy>,
    origins: Ragged<Xy>,
    colors: Ragged<Color>,
    radii: Ragged<Radius>,
    scalars: Vec<f64>,
}

impl Rows {
    fn push(&mut self, t: f64, drawing: Drawing) {
        self.times.push(t);
        match drawing {
            Drawing::Strips { strips, colors, radii } => {
                self.geometry.push_row(strips);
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

    /// The rows as component columns, each partitioned by its own row lengths (a
    /// strip's three colours, a point cloud's one radius).
    fn columns(&mut self, kind: Kind) -> Result<Vec<SerializedComponentColumn>, String> {
        let rows = self.times.len();
        let (colors, color_lengths) = self.colors.take();
        let (radii, radii_lengths) = self.radii.take();
        let parts: Vec<(Option<SerializedComponentBatch>, Vec<usize>)> = match kind {
            Kind::Strips => {
                let (strips, lengths) = self.geometry.take();
                let a =
                    LineStrips2D::update_fields().with_strips(strips).with_colors(colors).with_radii(radii);
                vec![(a.strips, lengths), (a.colors, color_lengths), (a.radii, radii_lengths)]
            }
            Kind::Points => {
                let (positions, lengths) = self.points.take();
                let a =
                    Points2D::update_fields().with_positions(positions).with_colors(colors).with_radii(radii);
                vec![(a.positions, lengths), (a.colors, color_lengths), (a.radii, radii_lengths)]
            }
            Kind::Arrows => {
                let (vectors, lengths) = self.points.take();
                let (origins, origin_lengths) = self.origins.take();
                let a = Arrows2D::update_fields()
                    .with_vectors(vectors)
                    .with_origins(origins)
                    .with_colors(colors)
                    .with_radii(radii);
                vec![
                    (a.vectors, lengths),
                    (a.origins, origin_lengths),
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

/// Every entity's rows since the last flush, by entity path, then kind.
#[derive(Default)]
pub struct ColumnBuffer {
    rows: BTreeMap<String, BTreeMap<Kind, Rows>>,
    /// Rows buffered, over all entities.
    pending: usize,
}

impl ColumnBuffer {
    pub fn push(&mut self, path: &str, t: f64, drawing: Drawing) {
        let kind = match drawing {
            Drawing::Strips { .. } => Kind::Strips,
            Drawing::Points { .. } => Kind::Points,
            Drawing::Arrows { .. } => Kind::Arrows,
            Drawing::Scalar(_) => Kind::Scalar,
        };
        // Looked up by &str: the path is copied only the first time it is drawn.
        let entity = match self.rows.get_mut(path) {
            Some(entity) => entity,
            None => self.rows.entry(path.to_string()).or_default(),
        };
        entity.entry(kind).or_default().push(t, drawing);
        self.pending += 1;
    }

    pub fn is_empty(&self) -> bool {
        self.pending == 0
    }

    /// Send every entity's rows as one chunk per kind, in entity order.
    pub fn flush(&mut self, rec: &RecordingStream) -> Result<(), String> {
        for (path, kinds) in self.rows.iter_mut() {
            for (kind, rows) in kinds.iter_mut().filter(|(_, rows)| !rows.times.is_empty()) {
                let columns = rows.columns(*kind)?;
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
            let strips = vec![vec![[a, 0.0], [1.0, a]], vec![[2.0, 2.0]; k]];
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
            buffer.push("s", t, Drawing::Strips { strips, colors: &colors, radii: &radii });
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
}
