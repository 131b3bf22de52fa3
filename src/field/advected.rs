//! A dye patch carried by the cellular flow.
//!
//! The contour is a polyline of material points moved with RK4. Where the flow
//! stretches a segment beyond `max_segment`, a midpoint is inserted, so the
//! contour keeps resolving the filaments the flow draws out. Very short segments
//! are merged to bound the vertex count.
//!
//! A chaotic flow draws a material line out exponentially: on `advected-dye` the
//! contour is 3.5 times as long after an hour, 24 times after four. Past
//! `max_vertices` the spacing grows with the length instead, so the vertex count
//! (and memory and time per step) stay bounded: filaments thinner than the spacing
//! are then no longer resolved, much as diffusion would smear real dye. The contour advances in fixed steps of
//! [`CONTOUR_STEP`] seconds; queries in between use the latest contour.

use super::BoundaryField;
use super::cellular_flow::CellularFlow;
use super::contour::Contour;
use crate::geometry::DVec2;

/// Time step of the contour advection, s.
pub const CONTOUR_STEP: f64 = 0.25;
/// Contour steps between two checks that a contour past its budget is still simple.
const CHECK_EVERY_STEPS: usize = 40;
/// Pieces of a redrawn contour under this share of its area are crumbs of the pinch, and dropped.
const CRUMB_SHARE: f64 = 1e-3;

pub fn circle(center: DVec2, radius: f64, n: usize) -> Vec<DVec2> {
    (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            center + DVec2::new(a.cos(), a.sin()) * radius
        })
        .collect()
}

pub struct AdvectedField {
    flow: CellularFlow,
    max_segment: f64,
    max_vertices: usize,
    current_factor: f64,
    t: f64,
    points: Vec<DVec2>,
    contour: Contour,
    /// Whether the last refinement spaced the points wider than `max_segment`.
    over_budget: bool,
    steps_since_check: usize,
    /// Whether the contour has been redrawn as its region's outline (warned once).
    redrawn: bool,
    /// Warnings for the timeline, (t, text), until taken.
    warnings: Vec<(f64, String)>,
    /// Whether a redrawing has found the region in pieces (warned once).
    came_apart: bool,
}

impl AdvectedField {
    pub fn new(
        initial: Vec<DVec2>,
        flow: CellularFlow,
        max_segment: f64,
        max_vertices: usize,
        current_factor: f64,
    ) -> Self {
        let contour = Contour::new(initial);
        let points = contour.vertices().to_vec();
        let mut field = Self {
            flow,
            max_segment,
            max_vertices,
            current_factor,
            t: 0.0,
            points,
            contour,
            over_budget: false,
            steps_since_check: 0,
            redrawn: false,
            warnings: Vec::new(),
            came_apart: false,
        };
        field.refine();
        field.contour = Contour::new(field.points.clone());
        field
    }

    pub fn flow(&self) -> &CellularFlow {
        &self.flow
    }

    /// Time the contour currently represents.
    pub fn contour_time(&self) -> f64 {
        self.t
    }

    /// Past its budget the contour's chords can cut across a neighbouring filament
    /// thinner than the spacing, and a crossing polygon's area (which the flow
    /// conserves) drifts while δ's boolean operations slow down: on `advected-dye`
    /// from about 2.2 h, 1520 → 2058 m² and 2 → 690 ms a region by 6 h. So every
    /// [`CHECK_EVERY_STEPS`] steps past the budget a crossing contour is redrawn as
    /// its region's outline (non-zero rule, holes filled), much as diffusion would
    /// smear filaments that touch. Where a pinch splits the region, its pieces are
    /// joined into one ring by bridges of zero width: the fleet tracks one boundary,
    /// and a boat on any piece still has its dye.
    fn check_simple(&mut self, steps: usize) {
        if !self.over_budget {
            return;
        }
        self.steps_since_check += steps;
        if self.steps_since_check < CHECK_EVERY_STEPS {
            return;
        }
        self.steps_since_check = 0;
        if crate::geometry::is_simple(&self.points) {
            return;
        }
        let (mut pieces, area) = crate::geometry::region_outlines(&self.points);
        // Crumbs of the pinch go; every other piece stays, joined to the rest.
        pieces.retain(|p| crate::geometry::signed_area(p) > CRUMB_SHARE * area);
        if pieces.is_empty() {
            return;
        }
        if !self.redrawn {
            let spacing = crate::geometry::perimeter(&self.points) / self.points.len() as f64;
            self.warnings.push((
                self.t,
                format!(
                    "the advected contour crossed itself at t = {:.0} s: its spacing ({spacing:.2} m, past \
                     boundary.max_vertices = {}) has outgrown its thinnest filaments; wherever it crosses, \
                     it is redrawn as its region's outline from now on",
                    self.t, self.max_vertices
                ),
            ));
        }
        if pieces.len() > 1 && !self.came_apart {
            self.came_apart = true;
            self.warnings.push((
                self.t,
                format!(
                    "the dye patch came apart at t = {:.0} s, into {} pieces: the contour joins them by \
                     bridges of zero width",
                    self.t,
                    pieces.len()
                ),
            ));
        }
        self.points = crate::geometry::join_by_bridges(&pieces);
        self.redrawn = true;
    }

    fn step(&mut self, h: f64) {
        self.flow.rk4_all(&mut self.points, self.t, h);
        self.t += h;
        self.refine();
    }

    fn refine(&mut self) {
        // Segments average about half the longest; past the budget they lengthen.
        let budget = 2.0 * crate::geometry::perimeter(&self.points) / self.max_vertices as f64;
        let max = self.max_segment.max(budget);
        self.over_budget = budget > self.max_segment;
        let min = 0.2 * max;
        let n = self.points.len();
        let mut out = Vec::with_capacity(n + n / 8);
        for i in 0..n {
            let a = self.points[i];
            let b = self.points[(i + 1) % n];
            out.push(a);
            let d = a.distance(b);
            if d > max {
                let pieces = (d / max).ceil() as usize;
                for k in 1..pieces {
                    // Interpolate on a Catmull-Rom spline so inserted points follow the curve.
                    let u = k as f64 / pieces as f64;
                    let p0 = self.points[(i + n - 1) % n];
                    let p3 = self.points[(i + 2) % n];
                    out.push(catmull_rom(p0, a, b, p3, u));
                }
            }
        }
        // Merge runs of very short segments (keeps every other point of the run).
        let mut merged = Vec::with_capacity(out.len());
        for (i, &p) in out.iter().enumerate() {
            match merged.last() {
                Some(&last) if i + 1 < out.len() && p.distance(last) < min => {}
                _ => merged.push(p),
            }
        }
        if merged.len() >= 3 {
            self.points = merged;
        } else {
            self.points = out;
        }
    }
}

fn catmull_rom(p0: DVec2, p1: DVec2, p2: DVec2, p3: DVec2, u: f64) -> DVec2 {
    let u2 = u * u;
    let u3 = u2 * u;
    (p1 * 2.0
        + (p2 - p0) * u
        + (p0 * 2.0 - p1 * 5.0 + p2 * 4.0 - p3) * u2
        + (p1 * 3.0 - p0 - p2 * 3.0 + p3) * u3)
        * 0.5
}

impl BoundaryField for AdvectedField {
    fn advance_to(&mut self, t: f64) {
        let mut steps = 0;
        while self.t + CONTOUR_STEP <= t + 1e-9 {
            self.step(CONTOUR_STEP);
            steps += 1;
        }
        if steps > 0 {
            self.check_simple(steps);
            self.contour.move_to(self.points.clone());
        }
    }

    fn take_warnings(&mut self) -> Vec<(f64, String)> {
        std::mem::take(&mut self.warnings)
    }

    fn inside(&self, p: DVec2, _t: f64) -> bool {
        self.contour.inside(p)
    }

    fn polygon(&self, _t: f64) -> Vec<DVec2> {
        self.contour.vertices().to_vec()
    }

    /// The boundary is a material line: its normal velocity is the flow's normal component.
    fn normal_velocity(&self, p: DVec2, t: f64) -> DVec2 {
        let (_, closest) = self.contour.signed_distance(p);
        let n = self.contour.outward_normal(p);
        n * self.flow.velocity(closest, t).dot(n)
    }

    fn current(&self, p: DVec2, t: f64) -> DVec2 {
        self.flow.velocity(p, t) * self.current_factor
    }
}
