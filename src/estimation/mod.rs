//! The curve estimator of Sec. 5: γ̂(t,s) = Cᵀ h(t,s), h = f(t) ⊗ g(s).
//!
//! - `basis`: h(t,s) of eq. 11, with time centred and scaled internally;
//! - `batch`: the least-squares fit of eq. 13 by SVD (the reference);
//! - `rls`: recursive least squares, eqs. 15–18, with Sherman–Morrison;
//! - `information`: the (P, q) pair of eqs. 15–16, the ring's message;
//! - `window`: a robot's sliding window of its last k samples, with forgetting;
//! - `fusion`: the ring protocol of Sec. 5.4 that sums the windows;
//! - `curve`: a solved fit, evaluated at any t with its predictive σ;
//! - `relabel`: the ring's labels pulled part of the way towards the estimate;
//! - `oscillation`: the frequency of a breathing boundary, learned from the fits,
//!   for the fit's time terms;
//! - `dynamics`: forecasting by the learned motion of the curve's coefficients;
//! - `kalman`: a Kalman filter of the coefficients, a forecast candidate of `dynamics`;
//! - `flow`: the water current along the boundary, and the forecast it carries;
//! - `baseline`: the polygon-through-the-last-lap comparison;
//! - `samples_csv`: reading `t,s,x,y` samples for `boundary-fleet fit`;
//! - `user_fit`: the fit that `boundary-fleet fit` and Python's `fit` make of them.

pub mod baseline;
pub mod basis;
pub mod batch;
pub mod curve;
pub mod dynamics;
pub mod flow;
pub mod fusion;
pub mod gps_bias;
pub mod information;
pub mod kalman;
pub mod oscillation;
pub mod pass;
pub mod relabel;
pub mod rls;
pub mod samples_csv;
pub mod user_fit;
pub mod window;

use crate::geometry::DVec2;

pub use basis::{Basis, TimeScaling};
pub use curve::CurveFit;
pub use information::Information;

/// One boundary sample: time, curve parameter (unwrapped; used mod 1) and position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub s: f64,
    pub p: DVec2,
}

/// Why a fit could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    #[error("too few samples for the model: {got} samples, need at least {need} (D = (N+1)(2M+1))")]
    TooFewSamples { got: usize, need: usize },
    #[error("the design matrix is rank-deficient (samples do not cover enough distinct s and t values)")]
    RankDeficient,
    #[error(
        "the design matrix is rank-deficient to working precision: its smallest singular value is \
         {ratio:.1e} of its largest, under the rank tolerance {tolerance:e} (the samples do not cover \
         enough distinct s and t values for D = {dim} terms; use fewer terms or samples spread over \
         more of s and t)"
    )]
    BelowRankTolerance { ratio: f64, tolerance: f64, dim: usize },
}
