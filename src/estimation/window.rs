//! One robot's sliding window: its last k samples with weights λ^age.
//!
//! The window keeps its information pair up to date incrementally: on each new
//! sample P ← λP + hhᵀ, and the sample that leaves is removed with its weight
//! λᵏ. [`RobotWindow::rebase`] rebuilds the pair from the samples for a new time
//! scaling, which also clears any rounding drift of the up/down-dates.
//!
//! It also keeps each sample's Fourier terms g(s): the fit's scatter about the
//! samples is measured every tick over the whole window, and a sample's s does
//! not change once it is in.

use std::collections::VecDeque;

use super::Sample;
use super::basis::Basis;
use super::information::Information;

#[derive(Clone)]
pub struct RobotWindow {
    capacity: usize,
    lambda: f64,
    basis: Basis,
    samples: VecDeque<Sample>,
    /// g(s) of each sample, in the same order.
    terms: VecDeque<Box<[f64]>>,
    info: Information,
    scratch: Vec<f64>,
}

impl RobotWindow {
    pub fn new(capacity: usize, lambda: f64, basis: Basis) -> Self {
        Self {
            capacity,
            lambda,
            basis,
            samples: VecDeque::with_capacity(capacity + 1),
            terms: VecDeque::with_capacity(capacity + 1),
            info: Information::zeros(basis.dim()),
            scratch: vec![0.0; basis.dim()],
        }
    }

    pub fn push(&mut self, s: Sample) {
        self.info.scale(self.lambda);
        self.info.add_sample(&self.basis, &s, 1.0, &mut self.scratch);
        self.samples.push_back(s);
        let mut g = vec![0.0; self.basis.fourier_len()];
        self.basis.fourier_terms(s.s, &mut g);
        self.terms.push_back(g.into());
        if self.samples.len() > self.capacity {
            self.terms.pop_front();
            let old = self.samples.pop_front().expect("window is not empty");
            let w = self.lambda.powi(self.capacity as i32);
            self.info.remove_sample(&self.basis, &old, w, &mut self.scratch);
        }
    }

    /// Recompute the pair from the samples in a new basis (new time scaling).
    pub fn rebase(&mut self, basis: Basis) {
        self.basis = basis;
        self.info = self.information_in(&basis);
    }

    /// The window's pair in another basis, built from its samples.
    pub fn information_in(&self, basis: &Basis) -> Information {
        let mut info = Information::zeros(basis.dim());
        let mut scratch = vec![0.0; basis.dim()];
        let n = self.samples.len();
        for (i, s) in self.samples.iter().enumerate() {
            let w = self.lambda.powi((n - 1 - i) as i32);
            info.add_sample(basis, s, w, &mut scratch);
        }
        info
    }

    pub fn information(&self) -> &Information {
        &self.info
    }

    pub fn basis(&self) -> &Basis {
        &self.basis
    }

    pub fn samples(&self) -> impl DoubleEndedIterator<Item = &Sample> + ExactSizeIterator {
        self.samples.iter()
    }

    /// Each sample with its Fourier terms g(s).
    pub fn samples_with_terms(&self) -> impl Iterator<Item = (&Sample, &[f64])> {
        self.samples.iter().zip(self.terms.iter().map(|g| &g[..]))
    }

    pub fn len(&self) -> usize {
        self.samples.len()
    }

    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    pub fn is_full(&self) -> bool {
        self.samples.len() >= self.capacity
    }

    /// Σ λ^age t and Σ λ^age over the samples: where in time the fit leans. The
    /// weights are those of [`Self::weights`], built newest first as `push` scales
    /// the pair, with no vector allocated each tick.
    pub fn weighted_time(&self) -> (f64, f64) {
        let (mut wt, mut w, mut weight) = (0.0, 0.0, 1.0);
        for s in self.samples.iter().rev() {
            wt += weight * s.t;
            w += weight;
            weight *= self.lambda;
        }
        (wt, w)
    }

    /// Weight of each sample, oldest first (λ^age).
    pub fn weights(&self) -> Vec<f64> {
        let n = self.samples.len();
        (0..n).map(|i| self.lambda.powi((n - 1 - i) as i32)).collect()
    }
}
