//! The information pair (P, q) of eqs. 15–16: P = Σ w h hᵀ, q = Σ w h yᵀ.
//!
//! It is additive over samples and over robots, which is what makes the ring
//! fusion of Sec. 5.4 exact: summing each robot's pair gives the pair of the union
//! of their windows. It also carries Σ w |y|² and the sample count, so that the
//! residual variance (and so the predictive σ) can be found without the samples.

use nalgebra::{Cholesky, DMatrix, Dyn};

use super::basis::Basis;
use super::curve::{CurveFit, Spread};
use super::{FitError, Sample};
use crate::geometry::DVec2;
use crate::scenario::WireFormat;

/// Relative ridge added to P when it is numerically singular: 1e-10 · trace(P)/D.
/// Tiny enough not to move a well-posed fit, large enough to keep a degenerate one finite.
pub const RIDGE: f64 = 1e-10;

#[derive(Debug, Clone, PartialEq)]
pub struct Information {
    /// P; only its lower triangle is maintained (it is symmetric).
    pub p: DMatrix<f64>,
    pub q: DMatrix<f64>,
    /// Σ w |y|².
    pub yy: f64,
    /// Number of samples summed (unweighted).
    pub count: usize,
}

impl Information {
    pub fn zeros(dim: usize) -> Self {
        Self { p: DMatrix::zeros(dim, dim), q: DMatrix::zeros(dim, 2), yy: 0.0, count: 0 }
    }

    pub fn dim(&self) -> usize {
        self.p.nrows()
    }

    /// Add w · (h hᵀ, h yᵀ).
    pub fn add_regressor(&mut self, h: &[f64], y: DVec2, w: f64) {
        let d = self.dim();
        // P is column-major: column i's rows i.. are one contiguous run, which the
        // compiler vectorizes.
        let p = self.p.as_mut_slice();
        for i in 0..d {
            let wh = w * h[i];
            if wh == 0.0 {
                continue;
            }
            // Lower triangle only (rows j ≥ i): P is symmetric and the Cholesky
            // factorization reads no more.
            for (pj, hj) in p[i * d + i..(i + 1) * d].iter_mut().zip(&h[i..d]) {
                *pj += wh * hj;
            }
            self.q[(i, 0)] += wh * y.x;
            self.q[(i, 1)] += wh * y.y;
        }
        self.yy += w * y.length_squared();
    }

    pub fn add_sample(&mut self, basis: &Basis, s: &Sample, w: f64, scratch: &mut Vec<f64>) {
        scratch.resize(basis.dim(), 0.0);
        basis.eval(s.t, s.s, scratch);
        self.add_regressor(scratch, s.p, w);
        self.count += 1;
    }

    /// Remove a sample previously added with weight `w` (sliding-window downdate).
    pub fn remove_sample(&mut self, basis: &Basis, s: &Sample, w: f64, scratch: &mut Vec<f64>) {
        scratch.resize(basis.dim(), 0.0);
        basis.eval(s.t, s.s, scratch);
        self.add_regressor(scratch, s.p, -w);
        self.count = self.count.saturating_sub(1);
    }

    /// Multiply every weight by λ (forgetting).
    pub fn scale(&mut self, lambda: f64) {
        if lambda != 1.0 {
            self.p *= lambda;
            self.q *= lambda;
            self.yy *= lambda;
        }
    }

    /// Add another robot's pair (one hop of the ring).
    pub fn accumulate(&mut self, other: &Information) {
        self.p += &other.p;
        self.q += &other.q;
        self.yy += other.yy;
        self.count += other.count;
    }

    /// Take out a pair added before (the requester swapping its own old pair for its new one).
    pub fn withdraw(&mut self, other: &Information) {
        self.p -= &other.p;
        self.q -= &other.q;
        self.yy -= other.yy;
        self.count = self.count.saturating_sub(other.count);
    }

    /// The pair of the model with only the first `dim` regressors. With h ordered
    /// f(t) ⊗ g(s), the first (N'+1)(2M+1) are those of time degree N' ≤ N, so one
    /// fused pair holds the fits of every lower degree.
    pub fn leading(&self, dim: usize) -> Information {
        Information {
            p: self.p.view((0, 0), (dim, dim)).into_owned(),
            q: self.q.view((0, 0), (dim, 2)).into_owned(),
            yy: self.yy,
            count: self.count,
        }
    }

    /// Bytes of one ring message carrying a pair of dimension `dim`: the upper
    /// triangle of the symmetric P (all a solve needs), q, Σ|y|² and the count, each
    /// a number of the wire's size. D = 63: 17 152 bytes in f64, 8 576 in f32.
    pub fn message_bytes(dim: usize, wire: WireFormat) -> usize {
        let size = match wire {
            WireFormat::F64 => 8,
            WireFormat::F32 => 4,
        };
        (dim * (dim + 1) / 2 + 2 * dim + 2) * size
    }

    /// The pair as the next robot receives it: in f32, every number rounded to f32.
    pub fn put_on_wire(&mut self, wire: WireFormat) {
        if wire == WireFormat::F32 {
            let round = |x: &mut f64| *x = *x as f32 as f64;
            self.p.iter_mut().for_each(round);
            self.q.iter_mut().for_each(round);
            round(&mut self.yy);
        }
    }

    /// (smallest / largest pivot of P's Cholesky factor)², about 1 / cond(P); 0 if P
    /// has no factor.
    pub fn pivot_ratio(&self) -> f64 {
        let Some(ch) = Cholesky::new(self.p.clone()) else { return 0.0 };
        let l = ch.l_dirty();
        let pivots = (0..l.nrows()).map(|i| l[(i, i)].abs());
        let (lo, hi) = pivots.fold((f64::INFINITY, 0.0f64), |(lo, hi), x| (lo.min(x), hi.max(x)));
        if hi > 0.0 { (lo / hi).powi(2) } else { 0.0 }
    }

    /// Factor P, adding the documented tiny ridge if it is numerically singular.
    pub fn factor(&self) -> Result<(Cholesky<f64, Dyn>, f64), FitError> {
        let d = self.dim();
        if self.count < d {
            return Err(FitError::TooFewSamples { got: self.count, need: d });
        }
        if let Some(ch) = Cholesky::new(self.p.clone()) {
            if well_conditioned(&ch) {
                return Ok((ch, 0.0));
            }
        }
        let ridge = RIDGE * self.p.trace() / d as f64;
        if !(ridge > 0.0 && ridge.is_finite()) {
            return Err(FitError::RankDeficient);
        }
        let mut p = self.p.clone();
        for i in 0..d {
            p[(i, i)] += ridge;
        }
        Cholesky::new(p).map(|ch| (ch, ridge)).ok_or(FitError::RankDeficient)
    }

    /// C̃ = P⁻¹ q (eq. 17), with σ from the residuals and the spread from the same factor.
    pub fn solve(&self, basis: &Basis) -> Result<CurveFit, FitError> {
        let (ch, _ridge) = self.factor()?;
        Ok(self.solve_with(basis, ch))
    }

    /// Like [`Information::solve`], but refuses a pair that needs the ridge: for
    /// fits from few data, where a ridged curve is finite but means nothing.
    pub fn solve_well_posed(&self, basis: &Basis) -> Result<CurveFit, FitError> {
        match self.factor()? {
            (ch, 0.0) => Ok(self.solve_with(basis, ch)),
            _ => Err(FitError::RankDeficient),
        }
    }

    fn solve_with(&self, basis: &Basis, ch: Cholesky<f64, Dyn>) -> CurveFit {
        let c = ch.solve(&self.q);
        // RSS = Σ|y|² − tr(Cᵀq) when P C = q.
        let rss = (self.yy - (c.transpose() * &self.q).trace()).max(0.0);
        let dof = (2 * self.count).saturating_sub(2 * self.dim()).max(1);
        let sigma = (rss / dof as f64).sqrt();
        CurveFit::new(*basis, c, Spread::Cholesky(ch), sigma, self.count)
    }
}

/// Reject factors whose pivots span more than ~13 orders of magnitude in P. The pivots
/// of L lie between X's smallest and largest singular values, so this is the
/// information form's counterpart of [`super::batch::RANK_TOLERANCE`]: pivots under
/// about 3e-7 of the largest. Below it the ridge keeps C̃ finite, and σ comes from the
/// same ridged factor: the ridge's posterior, wide along the directions the samples
/// leave to the ridge.
fn well_conditioned(ch: &Cholesky<f64, Dyn>) -> bool {
    let l = ch.l_dirty();
    let d = l.nrows();
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for i in 0..d {
        let x = l[(i, i)].abs();
        lo = lo.min(x);
        hi = hi.max(x);
    }
    lo.is_finite() && hi > 0.0 && (lo / hi).powi(2) > 1e-13
}
