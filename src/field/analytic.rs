//! The paper's Sec. 6.1 boundary:
//! γ(t,s) = [50(2 + d sin 0.03t) cos 2πs, 50 sin 2πs], d = 0 on s ∈ [1/4, 3/4], else 1.
//!
//! The left half is a static half-ellipse (semi-axes 100 and 50); the right half
//! stretches along x with semi-axis a(t) = 50(2 + sin 0.03t). Keys `scale`,
//! `offset` and `time_scale` map it to other sizes and speeds:
//! world = offset + scale · γ(time_scale · t, s).

use std::f64::consts::{PI, TAU};
use std::sync::OnceLock;

use super::BoundaryField;
use crate::geometry::{DVec2, wrap_loop};

/// Vertices used for `polygon(t)`; exact γ is available through [`Self::gamma`].
pub const POLYGON_POINTS: usize = 512;

#[derive(Debug, Clone)]
pub struct AnalyticPaperField {
    pub scale: f64,
    pub offset: DVec2,
    pub time_scale: f64,
    pub current: DVec2,
}

impl Default for AnalyticPaperField {
    fn default() -> Self {
        Self { scale: 1.0, offset: DVec2::ZERO, time_scale: 1.0, current: DVec2::ZERO }
    }
}

impl AnalyticPaperField {
    fn d(s: f64) -> f64 {
        let s = wrap_loop(s);
        if (0.25..=0.75).contains(&s) { 0.0 } else { 1.0 }
    }

    /// Semi-axis along x of the half at parameter s, in paper units.
    fn semi_axis(&self, s: f64, t: f64) -> f64 {
        50.0 * (2.0 + Self::d(s) * (0.03 * self.time_scale * t).sin())
    }

    /// γ(t, s) in world coordinates.
    pub fn gamma(&self, t: f64, s: f64) -> DVec2 {
        let a = self.semi_axis(s, t);
        let local = DVec2::new(a * (TAU * s).cos(), 50.0 * (TAU * s).sin());
        self.offset + self.scale * local
    }

    /// ∂γ/∂t in world coordinates.
    pub fn dgamma_dt(&self, t: f64, s: f64) -> DVec2 {
        let w = 0.03 * self.time_scale;
        let dx = 50.0 * Self::d(s) * w * (w * t).cos() * (TAU * s).cos();
        self.scale * DVec2::new(dx, 0.0)
    }

    /// Exact area of the region: half-ellipses of semi-axes 100 and a(t), height 50.
    pub fn area(&self, t: f64) -> f64 {
        let a = 50.0 * (2.0 + (0.03 * self.time_scale * t).sin());
        self.scale * self.scale * 0.5 * PI * 50.0 * (100.0 + a)
    }

    fn to_local(&self, p: DVec2) -> DVec2 {
        (p - self.offset) / self.scale
    }

    /// The curve parameter s of the boundary point "above" local point q (same angle on the ellipse).
    fn parameter_of(&self, q: DVec2, t: f64) -> f64 {
        let a = if q.x >= 0.0 { self.semi_axis(0.0, t) } else { 100.0 };
        (q.y / 50.0).atan2(q.x / a).rem_euclid(TAU) / TAU
    }
}

/// Per vertex of `polygon`: d(s), cos 2πs and sin 2πs.
fn unit_circle() -> &'static [(f64, f64, f64)] {
    static CIRCLE: OnceLock<Vec<(f64, f64, f64)>> = OnceLock::new();
    CIRCLE.get_or_init(|| {
        (0..POLYGON_POINTS)
            .map(|k| {
                let s = k as f64 / POLYGON_POINTS as f64;
                (AnalyticPaperField::d(s), (TAU * s).cos(), (TAU * s).sin())
            })
            .collect()
    })
}

impl BoundaryField for AnalyticPaperField {
    fn inside(&self, p: DVec2, t: f64) -> bool {
        let q = self.to_local(p);
        let a = if q.x >= 0.0 { self.semi_axis(0.0, t) } else { 100.0 };
        (q.x / a).powi(2) + (q.y / 50.0).powi(2) < 1.0
    }

    fn polygon(&self, t: f64) -> Vec<DVec2> {
        // γ at the vertices, with what does not depend on t computed once: the same
        // operations as `gamma`, so the same numbers (several polygons a step).
        let stretch = (0.03 * self.time_scale * t).sin();
        unit_circle()
            .iter()
            .map(|&(d, cos, sin)| {
                let a = 50.0 * (2.0 + d * stretch);
                self.offset + self.scale * DVec2::new(a * cos, 50.0 * sin)
            })
            .collect()
    }

    fn normal_velocity(&self, p: DVec2, t: f64) -> DVec2 {
        let s = self.parameter_of(self.to_local(p), t);
        let v = self.dgamma_dt(t, s);
        // Outward normal of the ellipse at s: (b cos, a sin) in local coordinates.
        let a = self.semi_axis(s, t);
        let n = DVec2::new(50.0 * (TAU * s).cos(), a * (TAU * s).sin()).normalize_or_zero();
        n * v.dot(n)
    }

    fn current(&self, _p: DVec2, _t: f64) -> DVec2 {
        self.current
    }

    /// e(t) = ∫₀¹ ‖∂γ/∂t‖ ds = scale · 1.5 · time_scale · |cos(0.03 time_scale t)| / π.
    fn total_variation(&self, t: f64) -> Option<f64> {
        let w = 0.03 * self.time_scale;
        Some(self.scale * 50.0 * w * (w * t).cos().abs() / PI)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::signed_area;

    #[test]
    fn matches_formula() {
        let f = AnalyticPaperField::default();
        let t = 37.0_f64;
        for k in 0..100 {
            let s = k as f64 / 100.0;
            let d = if (0.25..=0.75).contains(&s) { 0.0 } else { 1.0 };
            let want = DVec2::new(
                50.0 * (2.0 + d * (0.03 * t).sin()) * (2.0 * PI * s).cos(),
                50.0 * (2.0 * PI * s).sin(),
            );
            assert!((f.gamma(t, s) - want).length() < 1e-12);
        }
    }

    #[test]
    fn polygon_is_gamma_at_its_vertices_bit_for_bit() {
        let f = AnalyticPaperField {
            scale: 3.0,
            offset: DVec2::new(-2.0, 5.0),
            time_scale: 0.7,
            current: DVec2::ZERO,
        };
        for t in [0.0, 13.7, 400.0] {
            let poly = f.polygon(t);
            assert_eq!(poly.len(), POLYGON_POINTS);
            for (k, p) in poly.iter().enumerate() {
                assert_eq!(*p, f.gamma(t, k as f64 / POLYGON_POINTS as f64), "vertex {k} at t = {t}");
            }
        }
    }

    #[test]
    fn derivative_matches_finite_difference() {
        let f = AnalyticPaperField {
            scale: 2.0,
            offset: DVec2::new(3.0, 4.0),
            time_scale: 1.5,
            current: DVec2::ZERO,
        };
        for &s in &[0.05, 0.2, 0.5, 0.9] {
            let t = 11.0;
            let h = 1e-5;
            let fd = (f.gamma(t + h, s) - f.gamma(t - h, s)) / (2.0 * h);
            assert!((fd - f.dgamma_dt(t, s)).length() < 1e-6, "s={s}");
        }
    }

    #[test]
    fn polygon_area_matches_exact_area() {
        let f = AnalyticPaperField::default();
        for &t in &[0.0, 20.0, 52.0, 150.0] {
            let a = signed_area(&f.polygon(t));
            assert!((a - f.area(t)).abs() / f.area(t) < 1e-4, "t={t}");
        }
    }

    #[test]
    fn total_variation_matches_quadrature() {
        let f = AnalyticPaperField::default();
        let t = 13.0;
        let n = 200_000;
        let q: f64 =
            (0..n).map(|k| f.dgamma_dt(t, (k as f64 + 0.5) / n as f64).length()).sum::<f64>() / n as f64;
        assert!((q - f.total_variation(t).unwrap()).abs() < 1e-6);
    }

    #[test]
    fn inside_agrees_with_polygon() {
        let f = AnalyticPaperField::default();
        let t = 40.0;
        assert!(f.inside(DVec2::new(140.0, 0.0), t));
        assert!(!f.inside(DVec2::new(-101.0, 0.0), t));
        assert!(f.inside(DVec2::new(-99.0, 0.0), t));
        assert!(!f.inside(DVec2::new(0.0, 51.0), t));
    }
}
