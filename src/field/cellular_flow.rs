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
    /// fifth of an advected run's main thread, and are two now.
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

    /// One step from p. The stages' points lie within U h of p and their shifts
    /// within b ω h of its own, so each stage's phases are p's turned by small
    /// angles: one sine-cosine pair per coordinate at p, and the angle-addition
    /// formulas with short series for the rest (a quarter of the library calls).
    fn rk4_shifted(&self, p: DVec2, h: f64, [s0, s1, s2]: [f64; 3]) -> DVec2 {
        let scale = PI / self.cell_size;
        let (sx, cx) = (scale * (p.x - self.origin.x + s0)).sin_cos();
        let (sy, cy) = (scale * (p.y - self.origin.y)).sin_cos();
        // The velocity where p's phases are turned by (a, b).
        let turned = |a: f64, b: f64| {
            let ((sa, ca), (sb, cb)) = (small_sin_cos(a), small_sin_cos(b));
            let (sin_x, cos_x) = (sx * ca + cx * sa, cx * ca - sx * sa);
            let (sin_y, cos_y) = (sy * cb + cy * sb, cy * cb - sy * sb);
            DVec2::new(self.strength * sin_x * cos_y, -self.strength * cos_x * sin_y)
        };
        let k1 = DVec2::new(self.strength * sx * cy, -self.strength * cx * sy);
        let at = |d: DVec2, shift: f64| turned(scale * (d.x + shift - s0), scale * d.y);
        let k2 = at(k1 * (0.5 * h), s1);
        let k3 = at(k2 * (0.5 * h), s1);
        let k4 = at(k3 * h, s2);
        p + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
    }
}

/// Below this angle the series of [`small_sin_cos`] are exact to rounding: their
/// first omitted terms, a⁹/9! and a¹⁰/10!, are under 1e-17.
const SMALL_ANGLE: f64 = 0.05;

/// sin a and cos a: by their Taylor series through a⁷ and a⁸ for |a| below
/// [`SMALL_ANGLE`] (the stages of a contour step turn by about 1e-3), by the
/// library otherwise.
fn small_sin_cos(a: f64) -> (f64, f64) {
    if a.abs() >= SMALL_ANGLE {
        return a.sin_cos();
    }
    // Horner's rule on the series' coefficients (products, not divisions, which
    // cost several times as much).
    const SIN: [f64; 3] = [-1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0];
    const COS: [f64; 4] = [-0.5, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40320.0];
    let a2 = a * a;
    let sin = a + a * a2 * (SIN[0] + a2 * (SIN[1] + a2 * SIN[2]));
    let cos = 1.0 + a2 * (COS[0] + a2 * (COS[1] + a2 * (COS[2] + a2 * COS[3])));
    (sin, cos)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cells of `scenarios/advected-dye.toml`.
    fn shipped_cells() -> CellularFlow {
        CellularFlow { cell_size: 80.0, strength: 0.12, modulation: 0.12, period: 400.0, origin: DVec2::ZERO }
    }

    /// A step of `rk4_all` against the same motion integrated in a thousand
    /// midpoint steps of `velocity`: fourth order at the contour's step.
    #[test]
    fn rk4_step_follows_the_flow() {
        let f = shipped_cells();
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

    /// The step by turned phases against the same classical step made with the
    /// velocity's own sines and cosines at every stage, on the shipped cells and on
    /// cells so small and fast that the stages turn past [`SMALL_ANGLE`].
    #[test]
    fn rk4_by_turned_phases_matches_the_direct_step() {
        let shipped = shipped_cells();
        let fast = CellularFlow {
            cell_size: 2.0,
            strength: 3.0,
            modulation: 0.3,
            period: 5.0,
            origin: DVec2::new(0.4, -0.7),
        };
        for (f, h) in [(&shipped, 0.25), (&fast, 0.25), (&fast, 0.01)] {
            for i in 0..200 {
                let p = DVec2::new(i as f64 * 0.731 - 40.0, ((i * i) % 97) as f64 * 0.83 - 40.0);
                let t = i as f64 * 3.7;
                let [s0, s1, s2] = f.stage_shifts(t, h);
                let k1 = f.velocity_shifted(p, s0);
                let k2 = f.velocity_shifted(p + k1 * (0.5 * h), s1);
                let k3 = f.velocity_shifted(p + k2 * (0.5 * h), s1);
                let k4 = f.velocity_shifted(p + k3 * h, s2);
                let direct = p + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
                let turned = f.rk4_shifted(p, h, [s0, s1, s2]);
                // Both end in p + Δ, which rounds to p's last bits.
                let tolerance = 8.0 * f64::EPSILON * p.length().max(1.0);
                assert!(turned.distance(direct) < tolerance, "{turned} vs {direct} at {p}, h {h}");
            }
        }
    }

    /// The short series against the library across their range, and the fallback.
    #[test]
    fn small_sin_cos_is_exact_to_rounding() {
        for i in -1000..=1000 {
            let a = i as f64 * 1e-4;
            let ((s, c), (ls, lc)) = (small_sin_cos(a), a.sin_cos());
            assert!((s - ls).abs() <= 2.0 * f64::EPSILON * ls.abs().max(1e-300), "sin {a}: {s} vs {ls}");
            assert!((c - lc).abs() <= 2.0 * f64::EPSILON, "cos {a}: {c} vs {lc}");
        }
        assert_eq!(small_sin_cos(0.7), 0.7f64.sin_cos());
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
