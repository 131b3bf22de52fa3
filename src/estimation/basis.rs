//! The regressor h(t,s) = f(t) ⊗ g(s) of eq. 11.
//!
//! g(s) = [1, sin 2πs … sin 2πMs, cos 2πs … cos 2πMs] and f(t) = [1, τ, …, τᴺ],
//! where τ = (t − t_ref)/t_scale. Centring and scaling time keeps N = 2 well
//! conditioned with t in the thousands of seconds; because {1, τ, …, τᴺ} spans
//! the same polynomials as {1, t, …, tᴺ}, the fitted curve does not depend on the
//! choice — only the coefficients do. Index order is that of the Kronecker
//! product: h[a(2M+1) + b] = f_a g_b.
//!
//! With an oscillation of frequency ω (`[estimator] time_basis = "oscillation"`,
//! N = 2) the time terms are instead f(t) = [1, sin ωu / ωT, 2(1 − cos ωu) / (ωT)²]
//! with u = t − t_ref and T = t_scale: the same span as [1, sin ωt, cos ωt], and,
//! as ω → 0, exactly [1, τ, τ²]. So the oscillation is the quadratic bent to follow
//! a boundary that breathes, and it is as well conditioned.

use std::collections::HashMap;
use std::f64::consts::TAU;
use std::sync::{Arc, Mutex, OnceLock};

use crate::geometry::wrap_loop;

/// τ = (t − t_ref)/t_scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeScaling {
    pub t_ref: f64,
    pub t_scale: f64,
}

impl TimeScaling {
    pub const IDENTITY: Self = Self { t_ref: 0.0, t_scale: 1.0 };

    /// Centre and scale covering the given times.
    pub fn covering(times: impl IntoIterator<Item = f64>) -> Self {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for t in times {
            lo = lo.min(t);
            hi = hi.max(t);
        }
        if !lo.is_finite() {
            return Self::IDENTITY;
        }
        let half = 0.5 * (hi - lo);
        Self { t_ref: 0.5 * (lo + hi), t_scale: if half > 0.0 { half } else { 1.0 } }
    }

    pub fn tau(&self, t: f64) -> f64 {
        (t - self.t_ref) / self.t_scale
    }
}

/// A grid of [`Basis::fourier_grid`]: (M, K).
type GridKey = (usize, usize);

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Basis {
    /// Fourier order M.
    pub fourier: usize,
    /// Polynomial degree N.
    pub poly: usize,
    pub time: TimeScaling,
    /// ω of the time terms' oscillation, rad/s; `None`: the paper's polynomial.
    pub oscillation: Option<f64>,
}

impl Basis {
    pub fn new(fourier: usize, poly: usize, time: TimeScaling) -> Self {
        Self { fourier, poly, time, oscillation: None }
    }

    /// The same basis with its time terms oscillating at `omega` rad/s
    /// (`None`: the polynomial). Only N = 2 has an oscillation.
    pub fn with_oscillation(self, omega: Option<f64>) -> Self {
        Self { oscillation: omega.filter(|_| self.poly == 2), ..self }
    }

    /// Length of g(s): 2M + 1.
    pub fn fourier_len(&self) -> usize {
        2 * self.fourier + 1
    }

    /// D = (N+1)(2M+1).
    pub fn dim(&self) -> usize {
        (self.poly + 1) * self.fourier_len()
    }

    /// g(s) into `out` (length 2M+1), by the angle-addition recurrence (one sin/cos call).
    pub fn fourier_terms(&self, s: f64, out: &mut [f64]) {
        let m = self.fourier;
        out[0] = 1.0;
        if m == 0 {
            return;
        }
        let (s1, c1) = (TAU * wrap_loop(s)).sin_cos();
        let (mut sk, mut ck) = (s1, c1);
        for k in 1..=m {
            out[k] = sk;
            out[m + k] = ck;
            let next_s = sk * c1 + ck * s1;
            let next_c = ck * c1 - sk * s1;
            sk = next_s;
            ck = next_c;
        }
    }

    /// g(j/K) for j = 0..K, row j at `[j(2M+1)..(j+1)(2M+1)]`, as [`Basis::fourier_terms`]
    /// makes them. A curve is drawn at the same K parameters every tick, several
    /// times (the estimate, its band, the forecast), so each grid is made once per
    /// process and shared.
    pub fn fourier_grid(&self, k: usize) -> Arc<[f64]> {
        static GRIDS: OnceLock<Mutex<HashMap<GridKey, Arc<[f64]>>>> = OnceLock::new();
        // A panic elsewhere while the lock was held leaves the map whole: each entry is
        // inserted complete.
        let mut grids = GRIDS.get_or_init(Default::default).lock().unwrap_or_else(|e| e.into_inner());
        let len = self.fourier_len();
        grids
            .entry((self.fourier, k))
            .or_insert_with(|| {
                let mut grid = vec![0.0; k * len];
                for (j, row) in grid.chunks_exact_mut(len).enumerate() {
                    self.fourier_terms(j as f64 / k as f64, row);
                }
                grid.into()
            })
            .clone()
    }

    /// f(t) into `out` (length N+1).
    pub fn poly_terms(&self, t: f64, out: &mut [f64]) {
        if let Some(omega) = self.oscillation {
            let u = t - self.time.t_ref;
            let wt = omega * self.time.t_scale;
            let half = (0.5 * omega * u).sin();
            let terms = [1.0, (omega * u).sin() / wt, 4.0 * half * half / (wt * wt)];
            // A lowered degree (early fits) keeps the leading terms.
            for (o, v) in out.iter_mut().take(self.poly + 1).zip(terms) {
                *o = v;
            }
            return;
        }
        let tau = self.time.tau(t);
        let mut x = 1.0;
        for o in out.iter_mut().take(self.poly + 1) {
            *o = x;
            x *= tau;
        }
    }

    /// h(t,s) into `out` (length D).
    pub fn eval(&self, t: f64, s: f64, out: &mut [f64]) {
        let g_len = self.fourier_len();
        let mut g = [0.0; 2 * 64 + 1];
        let mut f = [0.0; 8];
        self.fourier_terms(s, &mut g[..g_len]);
        self.poly_terms(t, &mut f[..self.poly + 1]);
        for a in 0..=self.poly {
            let row = &mut out[a * g_len..(a + 1) * g_len];
            for (o, gb) in row.iter_mut().zip(&g[..g_len]) {
                *o = f[a] * gb;
            }
        }
    }

    pub fn eval_vec(&self, t: f64, s: f64) -> Vec<f64> {
        let mut h = vec![0.0; self.dim()];
        self.eval(t, s, &mut h);
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fourier_grid_is_the_terms_bit_for_bit() {
        for (m, k) in [(10, 400), (6, 401), (0, 5), (3, 0)] {
            let basis = Basis::new(m, 2, TimeScaling::IDENTITY);
            let grid = basis.fourier_grid(k);
            assert_eq!(grid.len(), k * basis.fourier_len());
            let mut g = vec![0.0; basis.fourier_len()];
            for j in 0..k {
                basis.fourier_terms(j as f64 / k as f64, &mut g);
                assert_eq!(&grid[j * g.len()..(j + 1) * g.len()], g.as_slice(), "M = {m}, K = {k}, j = {j}");
            }
            // Shared, not remade.
            assert!(Arc::ptr_eq(&grid, &basis.fourier_grid(k)));
        }
    }

    #[test]
    fn matches_eq_11_definition() {
        let b = Basis::new(3, 2, TimeScaling::IDENTITY);
        let (t, s) = (1.7, 0.137);
        let g: Vec<f64> = std::iter::once(1.0)
            .chain((1..=3).map(|k| (TAU * k as f64 * s).sin()))
            .chain((1..=3).map(|k| (TAU * k as f64 * s).cos()))
            .collect();
        let f = [1.0, t, t * t];
        let want: Vec<f64> = f.iter().flat_map(|fa| g.iter().map(move |gb| fa * gb)).collect();
        let got = b.eval_vec(t, s);
        assert_eq!(got.len(), 21);
        for (a, b) in got.iter().zip(&want) {
            assert!((a - b).abs() < 1e-12);
        }
    }

    #[test]
    fn the_oscillation_spans_sin_and_cos_and_tends_to_the_quadratic() {
        let time = TimeScaling { t_ref: 400.0, t_scale: 100.0 };
        let (m, omega) = (2, 0.015);
        let b = Basis::new(m, 2, time).with_oscillation(Some(omega));
        // γ = a + c sin ωt + d cos ωt is in the span: solve for the three weights at
        // three times, then check a fourth.
        let target = |t: f64| 3.0 + 2.0 * (omega * t).sin() - 1.5 * (omega * t).cos();
        let f = |t: f64| {
            let mut f = [0.0; 3];
            b.poly_terms(t, &mut f);
            nalgebra::Vector3::from(f)
        };
        let ts = [310.0, 420.0, 505.0];
        let a =
            nalgebra::Matrix3::from_rows(&[f(ts[0]).transpose(), f(ts[1]).transpose(), f(ts[2]).transpose()]);
        let w = a.lu().solve(&nalgebra::Vector3::new(target(ts[0]), target(ts[1]), target(ts[2]))).unwrap();
        for t in [350.0, 480.0, 560.0] {
            assert!((f(t).dot(&w) - target(t)).abs() < 1e-9, "t = {t}");
        }
        // As ω → 0 the terms are [1, τ, τ²].
        let slow = Basis::new(m, 2, time).with_oscillation(Some(1e-7));
        let (mut got, mut want) = ([0.0; 3], [0.0; 3]);
        slow.poly_terms(470.0, &mut got);
        Basis::new(m, 2, time).poly_terms(470.0, &mut want);
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-9, "{got:?} against {want:?}");
        }
        // Other degrees have no oscillation.
        assert_eq!(Basis::new(m, 1, time).with_oscillation(Some(omega)).oscillation, None);
    }

    #[test]
    fn periodic_in_s() {
        let b = Basis::new(10, 1, TimeScaling { t_ref: 100.0, t_scale: 50.0 });
        let h1 = b.eval_vec(120.0, 0.3);
        let h2 = b.eval_vec(120.0, 3.3);
        for (x, y) in h1.iter().zip(&h2) {
            assert!((x - y).abs() < 1e-9);
        }
    }
}
