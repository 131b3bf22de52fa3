//! Each boat's GPS bias relative to the fleet, learned from the fused curve.
//!
//! A GPS bias shifts all of one boat's samples by the same slowly drifting
//! vector. Boats pass over the same stretches of boundary, so against the curve
//! fitted from everyone's samples, a biased boat's samples sit off to one side.
//! Its offset along the curve's normals over a lap, b_i = argmin Σ (n·(p − γ̂ − b))²,
//! measures its bias minus the fleet's (tangential offsets are label errors, not
//! bias, and are left out). Each boat's samples are corrected by its offset minus
//! the fleet's mean offset, so the corrections sum to zero: the fleet's common bias
//! cannot be seen from inside the fleet and stays in the estimate.
//!
//! The offsets are computed from the raw samples against the latest fused curve,
//! a direct estimate with no feedback loop through the window. Each boat keeps its
//! own raw samples; the mean offset (two numbers) would ride on the fusion token.

use std::collections::VecDeque;

use super::Sample;
use super::curve::CurveFit;
use crate::geometry::DVec2;

/// A boat's offset is used once its samples' normals span the plane this well
/// (smallest eigenvalue of Σ n nᵀ over the count): a quarter of a lap's worth.
const MIN_SPREAD: f64 = 0.1;

pub struct RelativeBias {
    raw: Vec<VecDeque<Sample>>,
    capacity: usize,
    /// Offsets of the last update; `None` where they were not measurable.
    offsets: Vec<Option<DVec2>>,
    correction: Vec<DVec2>,
}

impl RelativeBias {
    /// `capacity`: raw samples each boat keeps (about its window).
    pub fn new(robots: usize, capacity: usize) -> Self {
        Self {
            raw: vec![VecDeque::new(); robots],
            capacity: capacity.max(1),
            offsets: vec![None; robots],
            correction: vec![DVec2::ZERO; robots],
        }
    }

    /// A new raw sample of `robot`, returned corrected.
    pub fn correct(&mut self, robot: usize, s: Sample) -> Sample {
        let q = &mut self.raw[robot];
        q.push_back(s);
        if q.len() > self.capacity {
            q.pop_front();
        }
        Sample { p: s.p - self.correction[robot], ..s }
    }

    /// Re-measure the offsets of the boats in `members` against `fit`.
    pub fn update(&mut self, fit: &CurveFit, members: &[usize]) {
        for &i in members {
            self.offsets[i] = normal_offset(fit, &self.raw[i]);
        }
        let measured: Vec<DVec2> = members.iter().filter_map(|&i| self.offsets[i]).collect();
        // Until every boat's offset is known, the fleet's mean is not.
        if measured.len() < members.len() || measured.len() < 2 {
            return;
        }
        let mean = measured.iter().fold(DVec2::ZERO, |a, &b| a + b) / measured.len() as f64;
        for &i in members {
            self.correction[i] = self.offsets[i].expect("checked above") - mean;
        }
    }

    /// The correction subtracted from each boat's fixes, m.
    pub fn corrections(&self) -> &[DVec2] {
        &self.correction
    }
}

/// argmin_b Σ (n_j·(p_j − γ̂(t_j, s_j) − b))², or `None` if the normals do not span the plane.
fn normal_offset<'a>(fit: &CurveFit, samples: impl IntoIterator<Item = &'a Sample>) -> Option<DVec2> {
    let (mut a, mut c, mut count) = ([0.0f64; 3], DVec2::ZERO, 0usize);
    for (n, along) in fit.normal_residuals(samples) {
        if n == DVec2::ZERO {
            continue;
        }
        a[0] += n.x * n.x;
        a[1] += n.x * n.y;
        a[2] += n.y * n.y;
        c += n * along;
        count += 1;
    }
    if count == 0 {
        return None;
    }
    let det = a[0] * a[2] - a[1] * a[1];
    let trace = a[0] + a[2];
    let smallest = 0.5 * (trace - (trace * trace - 4.0 * det).max(0.0).sqrt());
    if smallest < MIN_SPREAD * count as f64 {
        return None;
    }
    Some(DVec2::new(a[2] * c.x - a[1] * c.y, a[0] * c.y - a[1] * c.x) / det)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimation::basis::{Basis, TimeScaling};
    use crate::estimation::batch;

    /// Samples of a static circle of radius 10, s uniform over `laps`, shifted by `bias`.
    fn circle_samples(bias: DVec2, n: usize, phase: f64) -> Vec<Sample> {
        (0..n)
            .map(|k| {
                let s = phase + k as f64 / n as f64;
                let a = std::f64::consts::TAU * s;
                Sample { t: k as f64, s, p: DVec2::new(10.0 * a.cos(), 10.0 * a.sin()) + bias }
            })
            .collect()
    }

    #[test]
    fn relative_biases_are_found_and_sum_to_zero() {
        let biases = [DVec2::new(0.6, -0.2), DVec2::new(-0.3, 0.5), DVec2::new(0.0, 0.3)];
        let basis = Basis::new(3, 0, TimeScaling::IDENTITY);
        let mut all = Vec::new();
        let mut rb = RelativeBias::new(3, 200);
        for (i, b) in biases.iter().enumerate() {
            for s in circle_samples(*b, 200, i as f64 / 3.0) {
                rb.correct(i, s);
                all.push(s);
            }
        }
        // The fused curve: the batch fit of everyone's raw samples.
        let fit = batch::fit(&basis, &all, None).unwrap();
        rb.update(&fit, &[0, 1, 2]);
        let mean = (biases[0] + biases[1] + biases[2]) / 3.0;
        for (i, b) in biases.iter().enumerate() {
            let want = *b - mean;
            assert!(
                (rb.corrections()[i] - want).length() < 1e-3,
                "{i}: {:?} vs {want:?}",
                rb.corrections()[i]
            );
        }
        let sum = rb.corrections().iter().fold(DVec2::ZERO, |a, &b| a + b);
        assert!(sum.length() < 1e-12);
    }

    #[test]
    fn a_short_arc_does_not_give_an_offset() {
        let basis = Basis::new(3, 0, TimeScaling::IDENTITY);
        let full = circle_samples(DVec2::ZERO, 200, 0.0);
        let fit = batch::fit(&basis, &full, None).unwrap();
        // A twentieth of the loop: the normals barely turn.
        let arc: Vec<Sample> = full.iter().take(10).copied().collect();
        assert!(normal_offset(&fit, &arc).is_none());
        assert!(normal_offset(&fit, &full).is_some_and(|b| b.length() < 1e-9));
    }
}
