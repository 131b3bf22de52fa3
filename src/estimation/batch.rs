//! Batch least squares, eq. 13, solved by SVD of the weighted design matrix.
//!
//! This is the reference the recursive and ring-fused fits are checked against.
//! SVD (rather than the normal equations) keeps it accurate even when P is
//! poorly conditioned.

use nalgebra::{Cholesky, DMatrix};

use super::basis::Basis;
use super::curve::CurveFit;
use super::{FitError, Sample};

/// Singular values below this fraction of the largest count as zero.
const RANK_TOLERANCE: f64 = 1e-11;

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
    if !(smax > 0.0) || smin < RANK_TOLERANCE * smax {
        return Err(FitError::RankDeficient);
    }
    let c = svd.solve(&y, 0.0).map_err(|_| FitError::RankDeficient)?;
    let resid = &y - &x * &c;
    let rss = resid.norm_squared();
    let dof = (2 * k).saturating_sub(2 * d).max(1);
    let factor = Cholesky::new(x.transpose() * &x);
    Ok(CurveFit::new(*basis, c, factor, (rss / dof as f64).sqrt(), k))
}
