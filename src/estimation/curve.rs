//! A solved fit γ̂(t,s) = C̃ᵀ h(t,s), evaluated at any time, future times included.
//!
//! Curves are evaluated by first collapsing the time polynomial,
//! B(t) = Σₐ fₐ(t) Cₐ, so each point costs only 2(2M+1) multiply-adds.
//! The predictive standard deviation at a point is σ √(hᵀ P⁻¹ h).

use std::borrow::Cow;
use std::sync::OnceLock;

use nalgebra::{Cholesky, DMatrix, DMatrixView, DVector, Dyn};
use rayon::prelude::*;

use super::Sample;
use super::basis::Basis;
use crate::geometry::DVec2;

/// Samples per thread's share, at least, in [`CurveFit::normal_scatter`].
const SCATTER_CHUNK: usize = 512;

/// What hᵀP⁻¹h is computed from: the factorisation the fit itself was solved with, so
/// that σ and C̃ always agree on which directions the data determine. (A separate
/// Cholesky of P = XᵀX squares X's condition number and fails exactly when the
/// fit is poorly determined, which is when σ matters most.)
#[derive(Debug, Clone)]
pub enum Spread {
    /// Σ⁻¹Vᵀ from the SVD X = UΣVᵀ of the weighted design matrix: P = VΣ²Vᵀ, so
    /// hᵀP⁻¹h = ‖Σ⁻¹Vᵀh‖².
    Svd(DMatrix<f64>),
    /// From P = LLᵀ of the information form (with its ridge, if one was added):
    /// hᵀP⁻¹h = ‖L⁻¹h‖², one triangular solve.
    Cholesky(Cholesky<f64, Dyn>),
}

#[derive(Debug, Clone)]
pub struct CurveFit {
    basis: Basis,
    c: DMatrix<f64>,
    spread: Spread,
    sigma: f64,
    count: usize,
    /// X = L⁻¹F at the first time the band was asked for: a fit's band is asked
    /// for at the same time twice a tick (the check of its widest σ, then the
    /// band drawn), and X is most of its cost.
    whitened: OnceLock<(f64, DMatrix<f64>)>,
}

impl CurveFit {
    pub fn new(basis: Basis, c: DMatrix<f64>, spread: Spread, sigma: f64, count: usize) -> Self {
        Self { basis, c, spread, sigma, count, whitened: OnceLock::new() }
    }

    pub fn basis(&self) -> &Basis {
        &self.basis
    }

    /// C̃ (D × 2), in the basis' scaled time.
    pub fn coefficients(&self) -> &DMatrix<f64> {
        &self.c
    }

    /// Residual standard deviation per coordinate, m.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    pub fn sample_count(&self) -> usize {
        self.count
    }

    /// γ̂(t, s).
    pub fn point(&self, t: f64, s: f64) -> DVec2 {
        let h = self.basis.eval_vec(t, s);
        let mut p = DVec2::ZERO;
        for (i, hi) in h.iter().enumerate() {
            p.x += hi * self.c[(i, 0)];
            p.y += hi * self.c[(i, 1)];
        }
        p
    }

    /// Fourier coefficients at time t: B(t) = Σₐ fₐ(t) Cₐ, as (2M+1) rows of (x, y).
    /// They describe the curve at t whatever the time scaling of the basis.
    pub fn coefficients_at(&self, t: f64) -> Vec<[f64; 2]> {
        let mut b = vec![[0.0; 2]; self.basis.fourier_len()];
        self.coefficients_into(t, &mut b);
        b
    }

    /// [`CurveFit::coefficients_at`] into `b` (length 2M + 1), for hot loops.
    fn coefficients_into(&self, t: f64, b: &mut [[f64; 2]]) {
        let g_len = self.basis.fourier_len();
        let mut f = [0.0; 8];
        self.basis.poly_terms(t, &mut f[..self.basis.poly + 1]);
        // C is column-major: x's coefficients, then y's.
        let (cx, cy) = self.c.as_slice().split_at(self.c.nrows());
        b.fill([0.0; 2]);
        for (a, fa) in f.iter().enumerate().take(self.basis.poly + 1) {
            let rows = a * g_len..(a + 1) * g_len;
            for ((bj, x), y) in b.iter_mut().zip(&cx[rows.clone()]).zip(&cy[rows]) {
                bj[0] += fa * x;
                bj[1] += fa * y;
            }
        }
    }

    /// K points γ̂(t, j/K), j = 0..K−1.
    pub fn curve(&self, t: f64, k: usize) -> Vec<DVec2> {
        fourier_curve(&self.basis, &self.coefficients_at(t), k)
    }

    /// σ √(hᵀP⁻¹h) at (t, s).
    pub fn predictive_sigma(&self, t: f64, s: f64) -> f64 {
        let mut h = DVector::from_vec(self.basis.eval_vec(t, s));
        let norm = match &self.spread {
            Spread::Svd(whiten) => (whiten * h).norm(),
            Spread::Cholesky(ch) => {
                ch.l_dirty().solve_lower_triangular_mut(&mut h);
                h.norm()
            }
        };
        self.sigma * norm
    }

    /// σ √(hᵀP⁻¹h) at the K points s = j/K of the curve at t. With h = F g(s) for
    /// F = f(t) ⊗ I, ‖L⁻¹h‖ = ‖X g(s)‖ for X = L⁻¹F: one solve with 2M + 1
    /// right-hand sides for the whole curve, then one D × (2M + 1) by (2M + 1) × K
    /// product for all the points, where each point on its own costs a D × D
    /// triangular solve. (The norm of Xg,
    /// not gᵀXᵀXg, keeps the accuracy where the band is narrow beside wide parts.)
    pub fn predictive_sigmas(&self, t: f64, k: usize) -> Vec<f64> {
        let g_len = self.basis.fourier_len();
        let whitened = self.whitened_at(t);
        // The grid's rows are the points' g(s): as a column-major (2M + 1) × K
        // matrix, one product gives Xg for every point at once.
        let grid = self.basis.fourier_grid(k);
        let points = DMatrixView::from_slice(&grid, g_len, k);
        let projected = whitened.as_ref() * points;
        projected.column_iter().map(|v| self.sigma * v.norm()).collect()
    }

    /// X = L⁻¹F(t) (see [`CurveFit::predictive_sigmas`]), kept for the first t.
    fn whitened_at(&self, t: f64) -> Cow<'_, DMatrix<f64>> {
        match self.whitened.get() {
            Some((at, x)) if *at == t => Cow::Borrowed(x),
            Some(_) => Cow::Owned(self.whiten(t)),
            None => Cow::Borrowed(&self.whitened.get_or_init(|| (t, self.whiten(t))).1),
        }
    }

    fn whiten(&self, t: f64) -> DMatrix<f64> {
        let g_len = self.basis.fourier_len();
        let mut f = [0.0; 8];
        self.basis.poly_terms(t, &mut f[..self.basis.poly + 1]);
        let mut lift = DMatrix::<f64>::zeros(self.basis.dim(), g_len);
        for (a, fa) in f.iter().enumerate().take(self.basis.poly + 1) {
            for j in 0..g_len {
                lift[(a * g_len + j, j)] = *fa;
            }
        }
        match &self.spread {
            Spread::Svd(whiten) => whiten * lift,
            Spread::Cholesky(ch) => {
                ch.l_dirty().solve_lower_triangular_mut(&mut lift);
                lift
            }
        }
    }

    /// The band's σ at the K points s = j/K of the curve at t: where the boundary
    /// itself may be, not only the fitted mean. `scatter` is the samples' spread
    /// about the curve, across it (the part the model cannot represent); the band
    /// adds the fit's own uncertainty, σ √(hᵀP⁻¹h).
    pub fn band_sigmas(&self, t: f64, k: usize, scatter: f64) -> Vec<f64> {
        self.predictive_sigmas(t, k).into_iter().map(|sigma| scatter.hypot(sigma)).collect()
    }

    /// K points with the band's σ (see [`CurveFit::band_sigmas`]).
    pub fn curve_with_band(&self, t: f64, k: usize, scatter: f64) -> Vec<(DVec2, f64)> {
        self.curve(t, k).into_iter().zip(self.band_sigmas(t, k, scatter)).collect()
    }

    /// RMS distance of the samples from the curve, across it: each residual's
    /// component along the curve's normal at the sample's s. Errors along the curve
    /// (in the labels s) do not move the boundary, so they are left out.
    pub fn normal_scatter<'a>(&self, samples: impl IntoIterator<Item = &'a Sample>) -> f64 {
        self.scatter_of(samples.into_iter().map(|smp| (smp, None)).collect())
    }

    /// [`CurveFit::normal_scatter`] of samples whose Fourier terms g(s) are known
    /// (a window keeps them), which is most of the work saved.
    pub fn normal_scatter_with_terms<'a>(
        &self,
        samples: impl IntoIterator<Item = (&'a Sample, &'a [f64])>,
    ) -> f64 {
        self.scatter_of(samples.into_iter().map(|(smp, g)| (smp, Some(g))).collect())
    }

    fn scatter_of(&self, samples: Vec<(&Sample, Option<&[f64]>)>) -> f64 {
        // A large fleet's window holds thousands of samples, scored every tick, so
        // they are spread over the threads; the squares are summed in order, as one
        // thread would, so the result does not depend on how they were split.
        let m = self.basis.fourier;
        let squares: Vec<f64> = samples
            .par_iter()
            .with_min_len(SCATTER_CHUNK)
            .map_init(
                || self.scratch(),
                |(g, b), (smp, known)| {
                    let g = match known {
                        Some(known) => &known[..],
                        None => {
                            self.basis.fourier_terms(smp.s, g);
                            &g[..]
                        }
                    };
                    debug_assert_eq!(g.len(), 2 * m + 1, "terms of this basis");
                    self.normal_residual_from(smp, g, b).1.powi(2)
                },
            )
            .collect();
        let sum = squares.iter().fold(0.0, |sum, sq| sum + sq);
        let dof = squares.len().saturating_sub(self.basis.dim()).max(1);
        (sum / dof as f64).sqrt()
    }

    /// Per sample, the curve's unit normal at (t, s) (zero where the curve has no
    /// tangent) and the residual p − γ̂(t, s) along it.
    pub fn normal_residuals<'a>(&self, samples: impl IntoIterator<Item = &'a Sample>) -> Vec<(DVec2, f64)> {
        let (mut g, mut b) = self.scratch();
        samples.into_iter().map(|smp| self.normal_residual(smp, &mut g, &mut b)).collect()
    }

    /// Buffers for [`CurveFit::normal_residual`]: g(s), and B(t).
    fn scratch(&self) -> (Vec<f64>, Vec<[f64; 2]>) {
        (vec![0.0; self.basis.fourier_len()], vec![[0.0; 2]; self.basis.fourier_len()])
    }

    /// One sample's unit normal and residual along it, with buffers from [`CurveFit::scratch`].
    fn normal_residual(&self, smp: &Sample, g: &mut [f64], b: &mut [[f64; 2]]) -> (DVec2, f64) {
        self.basis.fourier_terms(smp.s, g);
        self.normal_residual_from(smp, g, b)
    }

    /// The same, from the sample's Fourier terms `g` = g(s).
    fn normal_residual_from(&self, smp: &Sample, g: &[f64], b: &mut [[f64; 2]]) -> (DVec2, f64) {
        self.coefficients_into(smp.t, b);
        let (point, tangent) = point_and_tangent_from(self.basis.fourier, b, g);
        let normal = DVec2::new(tangent.y, -tangent.x).normalize_or_zero();
        (normal, (smp.p - point).dot(normal))
    }

    /// The curve parameter near `s0`, within `max_shift` of it, whose point γ̂(t, s)
    /// is nearest `p`: Gauss–Newton on s, from `s0`.
    pub fn nearest_parameter(&self, t: f64, p: DVec2, s0: f64, max_shift: f64) -> f64 {
        let (mut g, mut b) = self.scratch();
        self.coefficients_into(t, &mut b);
        let mut s = s0;
        for _ in 0..NEAREST_ITERATIONS {
            let (point, tangent) = point_and_tangent(&self.basis, &b, s, &mut g);
            let speed_sq = tangent.length_squared();
            if speed_sq <= f64::MIN_POSITIVE {
                break;
            }
            let step = (p - point).dot(tangent) / speed_sq;
            s = (s + step).clamp(s0 - max_shift, s0 + max_shift);
            if step.abs() < 1e-9 {
                break;
            }
        }
        s
    }

    /// K points with their predictive σ.
    pub fn curve_with_sigma(&self, t: f64, k: usize) -> Vec<(DVec2, f64)> {
        self.curve(t, k).into_iter().zip(self.predictive_sigmas(t, k)).collect()
    }
}

/// Gauss–Newton steps of [`CurveFit::nearest_parameter`].
const NEAREST_ITERATIONS: usize = 6;

/// K points of the curve whose Fourier coefficients (x, y) are `b`: Σ_b g_b(j/K) B_b.
pub fn fourier_curve(basis: &Basis, b: &[[f64; 2]], k: usize) -> Vec<DVec2> {
    basis
        .fourier_grid(k)
        .chunks_exact(basis.fourier_len())
        .map(|g| {
            let mut p = DVec2::ZERO;
            for (gj, bj) in g.iter().zip(b) {
                p.x += gj * bj[0];
                p.y += gj * bj[1];
            }
            p
        })
        .collect()
}

/// The point and ∂/∂s of the curve with coefficients `b` at s, from one evaluation of
/// g(s): the derivative of the k-th sine is 2πk times the k-th cosine, and of the
/// cosine −2πk times the sine.
fn point_and_tangent(basis: &Basis, b: &[[f64; 2]], s: f64, g: &mut [f64]) -> (DVec2, DVec2) {
    basis.fourier_terms(s, g);
    point_and_tangent_from(basis.fourier, b, g)
}

/// [`point_and_tangent`] from g(s) already evaluated (M = `m` harmonics).
fn point_and_tangent_from(m: usize, b: &[[f64; 2]], g: &[f64]) -> (DVec2, DVec2) {
    let mut p = DVec2::from(b[0]);
    let mut d = DVec2::ZERO;
    for k in 1..=m {
        let w = std::f64::consts::TAU * k as f64;
        let (sk, ck) = (g[k], g[m + k]);
        let (bs, bc) = (DVec2::from(b[k]), DVec2::from(b[m + k]));
        p += bs * sk + bc * ck;
        d += (bs * ck - bc * sk) * w;
    }
    (p, d)
}
