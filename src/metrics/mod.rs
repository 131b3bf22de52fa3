//! Error measures: δ (eq. 19), the distribution error ε_i (eq. 20) and running
//! statistics for the summary. The total variation e(t) (eq. 21) comes from the
//! field, which knows ∂γ/∂t.

pub mod delta;
pub mod distribution;
mod star;
pub mod stats;
mod sweep;
#[cfg(test)]
mod test_shapes;

pub use delta::{TrueRegion, delta};
pub use distribution::distribution_errors;
pub use stats::RunningStats;
