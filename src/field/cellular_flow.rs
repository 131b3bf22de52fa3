//! A time-varying lattice of counter-rotating cells, like the tank's 4×4 lattice of
//! rotating disks (paper Fig. 8).
//!
//! Stream function ψ = (U L/π) sin(π(x' + b sin ωt)/L) sin(π y'/L), with
//! x' = x − x₀, y' = y − y₀, b = modulation · L and ω = 2π/period. The velocity
//! (∂ψ/∂y, −∂ψ/∂x) is divergence-free, so a dye patch keeps its area while the
//! lateral oscillation of the cells stretches and folds it.

use std::f64::consts::{PI, TAU};

use rayon::prelude::*;

use crate::geometry::DVec2;

/// Points a worker steps at a time: about 15 µs of work, well over a hand-off.
const RK4_CHUNK: usize = 128;

#[derive(Debug, Clone)]
pub struct CellularFlow {
    /// Cell side L, m.
    pub cell_size: f64,
    /// Peak speed U, m/s.
    pub strength: f64,
    /// Oscillation amplitude as a fraction of L.
    pub modulation: f64,
    /// Oscillation period, s.
    pub period: f64,
    /// Lattice origin (x₀, y₀).
    pub origin: DVec2,
}

impl CellularFlow {
    pub fn velocity(&self, p: DVec2, t: f64) -> DVec2 {
        self.velocity_shifted(p, self.shift(t))
    }

    /// The cells' lateral shift b sin ωt at t, m.
    fn shift(&self, t: f64) -> f64 {
        self.modulation * self.cell_size * (TAU * t / self.period).sin()
    }

    /// The velocity at p with the cells shifted by `shift` ([`CellularFlow::shift`]).
    fn velocity_shifted(&self, p: DVec2, shift: f64) -> DVec2 {
        let l = self.cell_size;
        let x = PI * (p.x - self.origin.x + shift) / l;
        let y = PI * (p.y - self.origin.y) / l;
        DVec2::new(self.strength * x.sin() * y.cos(), -self.strength * x.cos() * y.sin())
    }

    /// Stream function ψ, for tests of incompressibility.
    pub fn stream_function(&self, p: DVec2, t: f64) -> f64 {
        let l = self.cell_size;
        let shift = self.modulation * l * (TAU * t / self.period).sin();
        let x = PI * (p.x - self.origin.x + shift) / l;
        let y = PI * (p.y - self.origin.y) / l;
        self.strength * l / PI * x.sin() * y.sin()
    }

    /// One classical Runge–Kutta step of each of `points`: a contour's hundreds of
    /// vertices share the cells' shift at each stage's time, found once. The points
    /// move independently, so they are shared among the workers (the same numbers
    /// however they are split): the step's eight sine-cosine pairs a point were a
    /// fifth of an advected run's main thread.
    pub fn rk4_all(&self, points: &mut [DVec2], t: f64, h: f64) {
        let shifts = self.stage_shifts(t, h);
        points.par_chunks_mut(RK4_CHUNK).for_each(|chunk| {
            for p in chunk {
                *p = self.rk4_shifted(*p, h, shifts);
            }
        });
    }

    /// The shifts at t, t + h/2 and t + h.
    fn stage_shifts(&self, t: f64, h: f64) -> [f64; 3] {
        [self.shift(t), self.shift(t + 0.5 * h), self.shift(t + h)]
    }

    fn rk4_shifted(&self, p: DVec2, h: f64, [s0, s1, s2]: [f64; 3]) -> DVec2 {
        let k1 = self.velocity_shifted(p, s0);
        let k2 = self.velocity_shifted(p + k1 * (0.5 * h), s1);
        let k3 = self.velocity_shifted(p + k2 * (0.5 * h), s1);
        let k4 = self.velocity_shifted(p + k3 * h, s2);
        p + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A step of `rk4_all` against the same motion integrated in a thousand
    /// midpoint steps of `velocity`: fourth order at the contour's step.
    #[test]
    fn rk4_step_follows_the_flow() {
        let f = CellularFlow {
            cell_size: 80.0,
            strength: 0.12,
            modulation: 0.12,
            period: 400.0,
            origin: DVec2::ZERO,
        };
        let (t0, h) = (37.0, 0.25);
        let starts = [DVec2::new(52.0, 46.0), DVec2::new(10.0, 70.0), DVec2::new(79.0, 3.0)];
        let mut stepped = starts;
        f.rk4_all(&mut stepped, t0, h);
        for (&start, &end) in starts.iter().zip(&stepped) {
            let (mut p, n) = (start, 1000);
            let dt = h / n as f64;
            for k in 0..n {
                let t = t0 + k as f64 * dt;
                p += f.velocity(p + f.velocity(p, t) * (0.5 * dt), t + 0.5 * dt) * dt;
            }
            assert!(end.distance(start) > 1e-3, "the particle moved");
            assert!(end.distance(p) < 1e-10, "{end} vs {p}");
        }
    }

    #[test]
    fn velocity_is_curl_of_stream_function_and_divergence_free() {
        let f = CellularFlow {
            cell_size: 3.0,
            strength: 0.7,
            modulation: 0.2,
            period: 17.0,
            origin: DVec2::new(1.0, -2.0),
        };
        let h = 1e-5;
        for &(x, y, t) in &[(0.3, 0.4, 0.0), (2.0, -1.0, 5.0), (7.7, 3.1, 11.0)] {
            let p = DVec2::new(x, y);
            let dpsi_dx =
                (f.stream_function(p + DVec2::X * h, t) - f.stream_function(p - DVec2::X * h, t)) / (2.0 * h);
            let dpsi_dy =
                (f.stream_function(p + DVec2::Y * h, t) - f.stream_function(p - DVec2::Y * h, t)) / (2.0 * h);
            let v = f.velocity(p, t);
            assert!((v.x - dpsi_dy).abs() < 1e-6 && (v.y + dpsi_dx).abs() < 1e-6);
            let div = (f.velocity(p + DVec2::X * h, t).x - f.velocity(p - DVec2::X * h, t).x) / (2.0 * h)
                + (f.velocity(p + DVec2::Y * h, t).y - f.velocity(p - DVec2::Y * h, t).y) / (2.0 * h);
            assert!(div.abs() < 1e-6);
        }
    }
}
