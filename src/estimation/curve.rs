//! A solved fit γ̂(t,s) = C̃ᵀ h(t,s), evaluated at any time, future times included.
//!
//! Curves are evaluated by first collapsing the time polynomial,
//! B(t) = Σₐ fₐ(t) Cₐ, so each point costs only 2(2M+1) multiply-adds.
//! The predictive standard deviation at a point is σ √(hᵀ P⁻¹ h).

use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

use super::basis::Basis;
use crate::geometry::DVec2;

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
}

impl CurveFit {
    pub fn new(basis: Basis, c: DMatrix<f64>, spread: Spread, sigma: f64, count: usize) -> Self {
        Self { basis, c, spread, sigma, count }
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
    fn collapse(&self, t: f64) -> Vec<[f64; 2]> {
        let g_len = self.basis.fourier_len();
        let mut f = [0.0; 8];
        self.basis.poly_terms(t, &mut f[..self.basis.poly + 1]);
        let mut b = vec![[0.0; 2]; g_len];
        for (a, fa) in f.iter().enumerate().take(self.basis.poly + 1) {
            for (j, bj) in b.iter_mut().enumerate() {
                bj[0] += fa * self.c[(a * g_len + j, 0)];
                bj[1] += fa * self.c[(a * g_len + j, 1)];
            }
        }
        b
    }

    /// K points γ̂(t, j/K), j = 0..K−1.
    pub fn curve(&self, t: f64, k: usize) -> Vec<DVec2> {
        let b = self.collapse(t);
        let mut g = vec![0.0; self.basis.fourier_len()];
        (0..k)
            .map(|j| {
                self.basis.fourier_terms(j as f64 / k as f64, &mut g);
                let mut p = DVec2::ZERO;
                for (gj, bj) in g.iter().zip(&b) {
                    p.x += gj * bj[0];
                    p.y += gj * bj[1];
                }
                p
            })
            .collect()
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

    /// K points with their predictive σ.
    pub fn curve_with_sigma(&self, t: f64, k: usize) -> Vec<(DVec2, f64)> {
        let pts = self.curve(t, k);
        pts.into_iter().enumerate().map(|(j, p)| (p, self.predictive_sigma(t, j as f64 / k as f64))).collect()
    }
}
