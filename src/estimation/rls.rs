//! Recursive least squares, eqs. 15–18, with an optional forgetting factor λ.
//!
//! Until P has full rank the pairs (P, q) are simply accumulated; then P is
//! inverted once and every further sample updates P⁻¹ by Sherman–Morrison (eq. 18)
//! and C̃ by the usual gain form, so C̃ = P⁻¹q holds after every update. With
//! λ < 1 old samples are down-weighted by λ per update:
//! P⁻¹ ← (P⁻¹ − (P⁻¹h)(P⁻¹h)ᵀ/(λ + hᵀP⁻¹h)) / λ.

use nalgebra::{DMatrix, DVector};

use super::basis::Basis;
use super::information::Information;
use super::{FitError, Sample};
use crate::geometry::DVec2;

pub struct Rls {
    basis: Basis,
    lambda: f64,
    /// Accumulated pair while P is still singular.
    warmup: Option<Information>,
    p_inv: DMatrix<f64>,
    c: DMatrix<f64>,
    h: DVector<f64>,
    ph: DVector<f64>,
    updates: usize,
}

impl Rls {
    pub fn new(basis: Basis, lambda: f64) -> Self {
        let d = basis.dim();
        Self {
            basis,
            lambda,
            warmup: Some(Information::zeros(d)),
            p_inv: DMatrix::zeros(d, d),
            c: DMatrix::zeros(d, 2),
            h: DVector::zeros(d),
            ph: DVector::zeros(d),
            updates: 0,
        }
    }

    pub fn basis(&self) -> &Basis {
        &self.basis
    }

    pub fn updates(&self) -> usize {
        self.updates
    }

    /// True once P has been inverted and C̃ is defined.
    pub fn is_ready(&self) -> bool {
        self.warmup.is_none()
    }

    pub fn update(&mut self, s: &Sample) {
        self.basis.eval(s.t, s.s, self.h.as_mut_slice());
        self.updates += 1;
        if let Some(info) = &mut self.warmup {
            info.scale(self.lambda);
            info.add_regressor(self.h.as_slice(), s.p, 1.0);
            info.count += 1;
            if info.count >= self.basis.dim() {
                if let Ok((ch, ridge)) = info.factor() {
                    if ridge == 0.0 {
                        self.p_inv = ch.inverse();
                        self.c = ch.solve(&info.q);
                        self.warmup = None;
                    }
                }
            }
            return;
        }
        sherman_morrison_step(&mut self.p_inv, &mut self.c, &self.h, &mut self.ph, s.p, self.lambda);
    }

    /// C̃, or why it is not yet defined.
    pub fn coefficients(&self) -> Result<&DMatrix<f64>, FitError> {
        match &self.warmup {
            None => Ok(&self.c),
            Some(info) if info.count < self.basis.dim() => {
                Err(FitError::TooFewSamples { got: info.count, need: self.basis.dim() })
            }
            Some(_) => Err(FitError::RankDeficient),
        }
    }

    pub fn point(&self, t: f64, s: f64) -> Result<DVec2, FitError> {
        let c = self.coefficients()?;
        let h = self.basis.eval_vec(t, s);
        let mut p = DVec2::ZERO;
        for (i, hi) in h.iter().enumerate() {
            p.x += hi * c[(i, 0)];
            p.y += hi * c[(i, 1)];
        }
        Ok(p)
    }
}

/// One update of eq. 18 and the matching coefficient update.
fn sherman_morrison_step(
    p_inv: &mut DMatrix<f64>,
    c: &mut DMatrix<f64>,
    h: &DVector<f64>,
    ph: &mut DVector<f64>,
    y: DVec2,
    lambda: f64,
) {
    // ph = P⁻¹ h (P⁻¹ is symmetric).
    ph.gemv(1.0, p_inv, h, 0.0);
    let denom = lambda + h.dot(ph);
    // Prediction error e = y − Cᵀh, then C += (P⁻¹h / denom) eᵀ.
    let pred_x = c.column(0).dot(h);
    let pred_y = c.column(1).dot(h);
    let (ex, ey) = ((y.x - pred_x) / denom, (y.y - pred_y) / denom);
    c.column_mut(0).axpy(ex, ph, 1.0);
    c.column_mut(1).axpy(ey, ph, 1.0);
    p_inv.ger(-1.0 / denom, ph, ph, 1.0);
    if lambda != 1.0 {
        *p_inv /= lambda;
    }
}
