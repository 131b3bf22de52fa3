//! A boundary replayed from recorded contour frames (e.g. segmented tank video).
//!
//! Between two frames the field is the zero level of the blended signed
//! distance φ = (1−w)φₐ + wφ_b, so it moves continuously with no popping. The
//! polygon between frames is frame a, resampled, with each point moved along ∇φ
//! onto that zero level; where two frames differ a lot, corners that only the
//! later frame has are cut until its own time. Its
//! normal velocity follows from ∂φ/∂t = (φ_b − φₐ)/(t_b − tₐ):
//! ż = −(∂φ/∂t) ∇φ / |∇φ|². Before the first frame the first one holds; past the
//! last frame the last one holds.

use std::path::Path;

use rayon::prelude::*;

use super::BoundaryField;
use super::contour::Contour;
use crate::error::{InputError, InputResult, csv_header};
use crate::geometry::{DVec2, is_simple, signed_area};

/// One recorded contour at one time.
#[derive(Debug, Clone)]
pub struct Frame {
    pub t: f64,
    pub vertices: Vec<DVec2>,
}

/// Read `t,x,y` rows grouped by ascending t; each group is one closed polygon.
pub fn read_frames(path: &Path) -> InputResult<Vec<Frame>> {
    let file = std::fs::File::open(path).map_err(|e| InputError::io(path, &e))?;
    parse_frames(file, path)
}

pub fn parse_frames(reader: impl std::io::Read, path: &Path) -> InputResult<Vec<Frame>> {
    let mut rdr = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(reader);
    let headers = csv_header(&mut rdr, path, "a header `t,x,y` and one contour vertex per line")?;
    let names: Vec<&str> = headers.iter().collect();
    if names != ["t", "x", "y"] {
        return Err(InputError::in_file(
            path,
            "line 1",
            format!("the header must be `t,x,y` (got `{}`)", names.join(",")),
        ));
    }
    let mut frames: Vec<Frame> = Vec::new();
    for (k, record) in rdr.records().enumerate() {
        let line = k + 2;
        let record = record.map_err(|e| InputError::in_file(path, format!("line {line}"), e.to_string()))?;
        if record.len() != 3 {
            return Err(InputError::in_file(
                path,
                format!("line {line}"),
                format!("expected 3 columns t,x,y (got {})", record.len()),
            ));
        }
        let mut v = [0.0; 3];
        for (j, name) in ["t", "x", "y"].iter().enumerate() {
            let cell = &record[j];
            let value: f64 = cell.parse().map_err(|_| {
                InputError::in_file(
                    path,
                    format!("line {line}, column {name}"),
                    format!("`{cell}` is not a number"),
                )
            })?;
            if !value.is_finite() {
                return Err(InputError::in_file(
                    path,
                    format!("line {line}, column {name}"),
                    format!("must be a finite number (got {cell})"),
                ));
            }
            v[j] = value;
        }
        let [t, x, y] = v;
        match frames.last_mut() {
            Some(f) if f.t == t => f.vertices.push(DVec2::new(x, y)),
            Some(f) if t < f.t => {
                return Err(InputError::in_file(
                    path,
                    format!("line {line}, column t"),
                    format!("frames must be in ascending time (t = {t} after t = {})", f.t),
                ));
            }
            _ => frames.push(Frame { t, vertices: vec![DVec2::new(x, y)] }),
        }
    }
    if frames.is_empty() {
        return Err(InputError::in_file(path, "rows", "the file has no contour frames"));
    }
    for f in &mut frames {
        if f.vertices.len() > 1 && f.vertices[0].distance(f.vertices[f.vertices.len() - 1]) < 1e-12 {
            f.vertices.pop();
        }
        if f.vertices.len() < 3 {
            return Err(InputError::in_file(
                path,
                format!("frame t = {}", f.t),
                format!("each frame needs at least 3 vertices (got {})", f.vertices.len()),
            ));
        }
        check_outline(&f.vertices)
            .map_err(|why| InputError::in_file(path, format!("frame t = {}", f.t), why))?;
    }
    Ok(frames)
}

/// A frame must outline a region: some area (not collinear or repeated points), and
/// no edge crossing another (inside and outside would mean nothing there).
fn check_outline(vertices: &[DVec2]) -> Result<(), String> {
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for &v in vertices {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    let extent = (hi - lo).max_element();
    if signed_area(vertices).abs() <= 1e-9 * extent * extent {
        return Err("the contour encloses no area (its vertices are collinear or repeated)".into());
    }
    if !is_simple(vertices) {
        return Err("the contour crosses itself; each frame must be a simple closed polygon".into());
    }
    Ok(())
}

/// Points used for the polygon between frames (frames with few vertices are resampled).
pub const MIN_BLEND_POINTS: usize = 256;

pub struct RecordedField {
    /// Simulation times of the frames.
    times: Vec<f64>,
    contours: Vec<Contour>,
    current: DVec2,
}

impl RecordedField {
    /// Map recorded frames into simulation space and time:
    /// t_sim = t · time_scale − start, p = scale · v + offset.
    pub fn new(
        frames: Vec<Frame>,
        scale: f64,
        offset: DVec2,
        time_scale: f64,
        start: f64,
        current: DVec2,
    ) -> Self {
        let times = frames.iter().map(|f| f.t * time_scale - start).collect();
        let contours = frames
            .into_iter()
            .map(|f| Contour::new(f.vertices.into_iter().map(|v| v * scale + offset).collect()))
            .collect();
        Self { times, contours, current }
    }

    pub fn frame_times(&self) -> &[f64] {
        &self.times
    }

    pub fn frame(&self, i: usize) -> &[DVec2] {
        self.contours[i].vertices()
    }

    /// The two frames around t and the blend weight of the second.
    fn bracket(&self, t: f64) -> (usize, usize, f64) {
        let n = self.times.len();
        if n == 1 || t <= self.times[0] {
            return (0, 0, 0.0);
        }
        if t >= self.times[n - 1] {
            return (n - 1, n - 1, 0.0);
        }
        let b = self.times.partition_point(|&x| x <= t);
        let a = b - 1;
        let w = (t - self.times[a]) / (self.times[b] - self.times[a]);
        (a, b, w)
    }

    fn sdf_and_gradient(&self, i: usize, p: DVec2) -> (f64, DVec2) {
        let c = &self.contours[i];
        let (d, closest) = c.signed_distance(p);
        let g = if d.abs() > 1e-9 { (p - closest) / d } else { c.outward_normal(p) };
        (d, g)
    }

    /// Blended signed distance, its gradient, and its time derivative.
    fn blended(&self, p: DVec2, t: f64) -> (f64, DVec2, f64) {
        let (a, b, w) = self.bracket(t);
        let (da, ga) = self.sdf_and_gradient(a, p);
        if a == b {
            return (da, ga, 0.0);
        }
        let (db, gb) = self.sdf_and_gradient(b, p);
        let phi = (1.0 - w) * da + w * db;
        let grad = ga * (1.0 - w) + gb * w;
        let phi_t = (db - da) / (self.times[b] - self.times[a]);
        (phi, grad, phi_t)
    }
}

impl BoundaryField for RecordedField {
    fn inside(&self, p: DVec2, t: f64) -> bool {
        self.blended(p, t).0 < 0.0
    }

    /// Frame vertices, resampled densely, moved along ∇φ onto the blended zero level
    /// (Newton steps). At a frame's own time the frame itself is returned exactly.
    fn polygon(&self, t: f64) -> Vec<DVec2> {
        let (a, b, w) = self.bracket(t);
        let verts = self.contours[a].vertices();
        if a == b || w == 0.0 {
            return verts.to_vec();
        }
        let dense = crate::geometry::resample_closed(verts, (4 * verts.len()).max(MIN_BLEND_POINTS));
        // Each point is found on its own, a millisecond a polygon in all: spread over
        // the threads (in order, so the polygon is the same whatever the split).
        dense
            .par_iter()
            .map(|&v| {
                // A point of frame a has φₐ = 0, so the blended zero level lies within
                // |φ_b(v)| of it. Newton steps stay inside that disc; if they do not
                // converge (the two gradients nearly cancel), fall back to moving the
                // fraction w of the way to frame b's nearest point.
                let (phi_b, closest_b) = self.contours[b].signed_distance(v);
                let reach = phi_b.abs() * 1.01 + 1e-12;
                let mut p = v;
                for _ in 0..12 {
                    let (phi, g, _) = self.blended(p, t);
                    let g2 = g.length_squared();
                    if g2 < 1e-12 || phi.abs() < 1e-9 * reach.max(1.0) {
                        break;
                    }
                    p -= g * (phi / g2);
                    let off = p - v;
                    if off.length() > reach {
                        p = v + off.normalize() * reach;
                    }
                }
                let converged = self.blended(p, t).0.abs() <= 0.05 * reach;
                if converged { p } else { v.lerp(closest_b, w) }
            })
            .collect()
    }

    fn normal_velocity(&self, p: DVec2, t: f64) -> DVec2 {
        let (_, g, phi_t) = self.blended(p, t);
        let g2 = g.length_squared();
        if g2 < 1e-12 { DVec2::ZERO } else { -g * (phi_t / g2) }
    }

    fn current(&self, _p: DVec2, _t: f64) -> DVec2 {
        self.current
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(t: f64, half: f64, cx: f64) -> String {
        let mut s = String::new();
        for (x, y) in [(-half, -half), (half, -half), (half, half), (-half, half)] {
            s.push_str(&format!("{t},{},{}\n", x + cx, y));
        }
        s
    }

    #[test]
    fn rejects_nan_with_line_and_column() {
        let csv = "t,x,y\n0,0,0\n0,1,NaN\n0,1,1\n";
        let e = parse_frames(csv.as_bytes(), Path::new("c.csv")).unwrap_err().to_string();
        assert_eq!(e, "c.csv: line 3, column y: must be a finite number (got NaN)");
    }

    #[test]
    fn rejects_bad_header_and_small_frames() {
        let e = parse_frames("a,b,c\n".as_bytes(), Path::new("c.csv")).unwrap_err().to_string();
        assert!(e.contains("header must be `t,x,y`"), "{e}");
        let e = parse_frames("t,x,y\n0,0,0\n0,1,0\n".as_bytes(), Path::new("c.csv")).unwrap_err().to_string();
        assert!(e.contains("at least 3 vertices"), "{e}");
    }

    #[test]
    fn rejects_a_repeated_column_and_an_empty_file() {
        for (header, name) in [("t,x,y,x", "x"), ("t,x,x", "x"), ("t,t,x,y", "t")] {
            let csv = format!("{header}\n0,0,0,0\n");
            let e = parse_frames(csv.as_bytes(), Path::new("c.csv")).unwrap_err().to_string();
            assert_eq!(
                e,
                format!("c.csv: line 1: column `{name}` appears twice; each column may appear only once")
            );
        }
        let e = parse_frames("".as_bytes(), Path::new("c.csv")).unwrap_err().to_string();
        assert_eq!(e, "c.csv: the file is empty; expected a header `t,x,y` and one contour vertex per line");
    }

    #[test]
    fn frames_exact_and_continuous() {
        // Consecutive frames of a recording differ a little: grow by 3 %, move by 0.03.
        let csv = format!("t,x,y\n{}{}", square(0.0, 1.0, 0.0), square(10.0, 1.03, 0.03));
        let frames = parse_frames(csv.as_bytes(), Path::new("c.csv")).unwrap();
        let raw: Vec<Vec<DVec2>> = frames.iter().map(|f| f.vertices.clone()).collect();
        let field = RecordedField::new(frames, 1.0, DVec2::ZERO, 1.0, 0.0, DVec2::ZERO);
        // Exact at frame times (up to the CCW reordering the contour applies).
        for (i, &t) in [0.0, 10.0].iter().enumerate() {
            let mut want = raw[i].clone();
            crate::geometry::make_ccw(&mut want);
            assert_eq!(field.polygon(t), want);
        }
        // Continuous: areas between frames change smoothly.
        let area = |t: f64| crate::geometry::signed_area(&field.polygon(t));
        let mut prev = area(0.0);
        for k in 1..100 {
            let a = area(k as f64 * 0.1);
            assert!((a - prev).abs() < 0.005, "jump at step {k}: {prev} -> {a}");
            prev = a;
        }
        // At the switch to the next frame, only the corners the new frame adds pop in:
        // under 0.5 % of the area for frames this close.
        assert!((area(9.9999) - area(10.0)).abs() < 0.005 * area(10.0));
        // The field itself is exactly the blend: halfway, the right edge is at x = (1 + 1.06)/2 = 1.03.
        assert!(field.inside(DVec2::new(1.025, 0.0), 5.0));
        assert!(!field.inside(DVec2::new(1.035, 0.0), 5.0));
    }
}

/// The synthetic recording shipped as `assets/recorded-dye.csv`.
///
/// It stands in for contours segmented from a tank video (paper Sec. 6.2): a dye
/// blob in a 0.1 m tank whose radius follows
/// r(θ,t) = R(t)(1 + 0.22 cos(2θ − 0.021t) + 0.12 sin(3θ + 0.013t)),
/// with R(t) = 0.016(1 + 0.12 sin(0.009t)) m, drifting on a slow Lissajous path.
/// Frames every 4 s for 600 s, 48 vertices each, counter-clockwise. Regenerate it
/// with `cargo run --release --example make_recorded_dye`; a test checks that the
/// shipped file matches this function.
pub mod synthetic {
    use std::f64::consts::TAU;

    pub const FRAME_STEP: f64 = 4.0;
    pub const FRAMES: usize = 151;
    pub const VERTICES: usize = 48;

    pub fn vertex(t: f64, k: usize) -> (f64, f64) {
        let th = TAU * k as f64 / VERTICES as f64;
        let big_r = 0.016 * (1.0 + 0.12 * (0.009 * t).sin());
        let r = big_r * (1.0 + 0.22 * (2.0 * th - 0.021 * t).cos() + 0.12 * (3.0 * th + 0.013 * t).sin());
        let cx = 0.05 + 0.008 * (0.010 * t).sin();
        let cy = 0.05 + 0.006 * (0.0075 * t).cos();
        (cx + r * th.cos(), cy + r * th.sin())
    }

    /// The CSV text, `t,x,y`.
    pub fn csv() -> String {
        let mut out = String::from("t,x,y\n");
        for f in 0..FRAMES {
            let t = f as f64 * FRAME_STEP;
            for k in 0..VERTICES {
                let (x, y) = vertex(t, k);
                out.push_str(&format!("{t},{x:.6},{y:.6}\n"));
            }
        }
        out
    }
}
