//! A time-varying lattice of counter-rotating cells, like the tank's 4×4 lattice of
//! rotating disks (paper Fig. 8).
//!
//! Stream function ψ = (U L/π) sin(π(x' + b sin ωt)/L) sin(π y'/L), with
//! x' = x − x₀, y' = y − y₀, b = modulation · L and ω = 2π/period. The velocity
//! (∂ψ/∂y, −∂ψ/∂x) is divergence-free, so a dye patch keeps its area while the
//! lateral oscillation of the cells stretches and folds it.

use std::f64::consts::{PI, TAU};

use crate::geometry::DVec2;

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
        let l = self.cell_size;
        let shift = self.modulation * l * (TAU * t / self.period).sin();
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

    /// One classical Runge–Kutta step of a particle.
    pub fn rk4(&self, p: DVec2, t: f64, h: f64) -> DVec2 {
        let k1 = self.velocity(p, t);
        let k2 = self.velocity(p + k1 * (0.5 * h), t + 0.5 * h);
        let k3 = self.velocity(p + k2 * (0.5 * h), t + 0.5 * h);
        let k4 = self.velocity(p + k3 * h, t + h);
        p + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
