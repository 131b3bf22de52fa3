//! Batch least squares, eq. 13, solved by SVD of the weighted design matrix.
//!
//! This is the reference the recursive and ring-fused fits are checked against.
//! SVD (rather than the normal equations) keeps it accurate even when P is
//! poorly conditioned, and the same SVD gives the predictive σ.

use nalgebra::DMatrix;

use super::basis::Basis;
use super::curve::{CurveFit, Spread};
use super::{FitError, Sample};

/// The rank rule: a fit is refused when the smallest singular value of the design
/// matrix X is below this fraction of the largest. Relative, so units and sample
/// counts do not move it. It sits at about √ε: beyond it P = XᵀX, which the online
/// estimator and the ring's messages carry, is singular to working precision
/// (κ(P) = κ(X)² > 1/ε), and noise along the weakest direction is amplified more than
/// 10⁸-fold, so the samples do not determine the curve there.
pub const RANK_TOLERANCE: f64 = 1e-8;

/// Fit C̃ to `samples` with optional per-sample weights.
pub fn fit(basis: &Basis, samples: &[Sample], weights: Option<&[f64]>) -> Result<CurveFit, FitError> {
    let d = basis.dim();
    let k = samples.len();
    if k < d {
        return Err(FitError::TooFewSamples { got: k, need: d });
    }
    let mut x = DMatrix::zeros(k, d);
    let mut y = DMatrix::zeros(k, 2);
    let mut h = vec![0.0; d];
    for (i, s) in samples.iter().enumerate() {
        let w = weights.map_or(1.0, |w| w[i]).sqrt();
        basis.eval(s.t, s.s, &mut h);
        for j in 0..d {
            x[(i, j)] = w * h[j];
        }
        y[(i, 0)] = w * s.p.x;
        y[(i, 1)] = w * s.p.y;
    }
    let svd = x.clone().svd(true, true);
    let smax = svd.singular_values.max();
    let smin = svd.singular_values.min();
    let ratio = if smax > 0.0 { smin / smax } else { 0.0 };
    if ratio.is_nan() || ratio < RANK_TOLERANCE {
        return Err(FitError::BelowRankTolerance { ratio, tolerance: RANK_TOLERANCE, dim: d });
    }
    let c = svd.solve(&y, 0.0).map_err(|_| FitError::RankDeficient)?;
    let resid = &y - &x * &c;
    let rss = resid.norm_squared();
    let dof = (2 * k).saturating_sub(2 * d).max(1);
    // Σ⁻¹Vᵀ: row i of Vᵀ divided by σᵢ.
    let mut whiten = svd.v_t.ok_or(FitError::RankDeficient)?;
    for (mut row, s) in whiten.row_iter_mut().zip(svd.singular_values.iter()) {
        row /= *s;
    }
    Ok(CurveFit::new(*basis, c, Spread::Svd(whiten), (rss / dof as f64).sqrt(), k))
}
