//! The water current about the boundary, from the boats' current meters, and the
//! forecast it gives (`forecast_model = "advect"`).
//!
//! A dye boundary is carried by the water. So where the boats measure the
//! current, the boundary's next position need not be learned from how the fits
//! have moved: each point of the estimate moves, to first order, by the horizon
//! times the current there.
//!
//! The current is fitted in space, not along the curve's parameter: the boundary
//! moves through the flow (on the advected patch, tens of metres in a few
//! minutes), so the current at a given s changes far faster than the current at a
//! given place. The model is a polynomial of low degree in x and y, about the
//! estimate's centre and scaled by its size, fitted by ridge least squares to the
//! readings of the last `flow_window` seconds. Each robot sums its own readings
//! into a fixed-size pair (Σ φ φᵀ, Σ φ vᵀ), which travels with the fusion pass
//! (`pass`) and is summed as the curve's (P, q) are; the fleet's flow is the solve
//! of the sum.
//!
//! The forecast's Fourier coefficients are B(t) + D, where D is the displacement
//! of the points of γ̂(t, ·) over the horizon through the fitted flow (one midpoint
//! step), projected on the curve's Fourier terms.

use std::collections::VecDeque;

use nalgebra::DMatrix;

use super::basis::Basis;
use crate::geometry::DVec2;
use crate::scenario::WireFormat;

/// Degree of the current's polynomial in x and y: (d + 1)(d + 2) / 2 terms.
pub const DEGREE: usize = 3;
/// Degree in time: the flow changes as the boundary is watched.
pub const TIME_DEGREE: usize = 1;
const SPACE_TERMS: usize = (DEGREE + 1) * (DEGREE + 2) / 2;
/// The terms of degree 0 and 1 in space: 1, x, y.
const LINEAR_TERMS: usize = 3;
/// Ridge on the coefficients of degree 2 and more in space, as a share of the
/// mean diagonal of Σ φ φᵀ: far from the readings the polynomial stays tame.
const RIDGE_SHARE: f64 = 0.2;

/// One current-meter reading: where (the fix) and when, and the water's velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowReading {
    pub t: f64,
    pub p: DVec2,
    pub v: DVec2,
}

/// Where the polynomial is centred and how it is scaled; every robot must use the
/// same frame for the pairs to add up, so the fusion pass carries its requester's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub centre: DVec2,
    pub scale: f64,
    /// Time is measured from `t_ref` in units of `t_scale`.
    pub t_ref: f64,
    pub t_scale: f64,
}

impl Frame {
    /// The terms φ(p, t): the monomials xⁱyʲ, i + j ≤ [`DEGREE`], of the scaled
    /// offset, times τᵏ, k ≤ [`TIME_DEGREE`], of the scaled time.
    fn terms(&self, p: DVec2, t: f64, out: &mut [f64]) {
        let q = (p - self.centre) / self.scale;
        let tau = (t - self.t_ref) / self.t_scale;
        // Powers by repeated products, as `powi` makes them for these degrees.
        let (mut xs, mut ys) = ([1.0; DEGREE + 1], [1.0; DEGREE + 1]);
        for i in 1..=DEGREE {
            xs[i] = xs[i - 1] * q.x;
            ys[i] = ys[i - 1] * q.y;
        }
        let mut k = 0;
        for total in 0..=DEGREE {
            for j in 0..=total {
                out[k] = xs[total - j] * ys[j];
                k += 1;
            }
        }
        let mut w = 1.0;
        for d in 1..=TIME_DEGREE {
            w *= tau;
            for m in 0..SPACE_TERMS {
                out[d * SPACE_TERMS + m] = out[m] * w;
            }
        }
    }

    pub const fn len() -> usize {
        SPACE_TERMS * (TIME_DEGREE + 1)
    }
}

/// One robot's readings of the last `span` seconds.
#[derive(Debug, Clone)]
pub struct FlowWindow {
    span: f64,
    readings: VecDeque<FlowReading>,
}

impl FlowWindow {
    pub fn new(span: f64) -> Self {
        Self { span, readings: VecDeque::new() }
    }

    /// Seconds of readings it keeps.
    pub fn span(&self) -> f64 {
        self.span
    }

    pub fn push(&mut self, reading: FlowReading) {
        self.readings.push_back(reading);
    }

    /// Forget the readings older than the span at `t`.
    pub fn prune(&mut self, t: f64) {
        while self.readings.front().is_some_and(|r| r.t < t - self.span) {
            self.readings.pop_front();
        }
    }

    pub fn len(&self) -> usize {
        self.readings.len()
    }

    pub fn is_empty(&self) -> bool {
        self.readings.is_empty()
    }

    /// This robot's pair in `frame`.
    pub fn pair(&self, frame: Frame) -> FlowPair {
        // The terms of every reading as the columns of one matrix, so that the sums
        // are two matrix products (a rank-one update per reading was a twentieth of
        // an advected run).
        let len = Frame::len();
        let mut phi = DMatrix::<f64>::zeros(len, self.readings.len());
        let mut v = DMatrix::<f64>::zeros(self.readings.len(), 2);
        for (i, r) in self.readings.iter().enumerate() {
            frame.terms(r.p, r.t, phi.column_mut(i).as_mut_slice());
            (v[(i, 0)], v[(i, 1)]) = (r.v.x, r.v.y);
        }
        FlowPair {
            gram: &phi * phi.transpose(),
            moment: &phi * v,
            sum_sq: self.readings.iter().map(|r| r.v.length_squared()).sum(),
            count: self.readings.len(),
        }
    }
}

/// Σ φ φᵀ, Σ φ vᵀ and Σ |v|² over readings: what a robot sends, of fixed size.
#[derive(Debug, Clone, PartialEq)]
pub struct FlowPair {
    gram: DMatrix<f64>,
    moment: DMatrix<f64>,
    sum_sq: f64,
    count: usize,
}

impl Default for FlowPair {
    fn default() -> Self {
        Self::new()
    }
}

impl FlowPair {
    pub fn new() -> Self {
        let len = Frame::len();
        Self { gram: DMatrix::zeros(len, len), moment: DMatrix::zeros(len, 2), sum_sq: 0.0, count: 0 }
    }

    /// Add another robot's pair.
    pub fn merge(&mut self, other: &FlowPair) {
        self.gram += &other.gram;
        self.moment += &other.moment;
        self.sum_sq += other.sum_sq;
        self.count += other.count;
    }

    /// Take back a pair that was added.
    pub fn withdraw(&mut self, other: &FlowPair) {
        self.gram -= &other.gram;
        self.moment -= &other.moment;
        self.sum_sq -= other.sum_sq;
        self.count = self.count.saturating_sub(other.count);
    }

    /// The pair as the next robot receives it: in f32, every number rounded to f32.
    pub fn put_on_wire(&mut self, wire: WireFormat) {
        if wire == WireFormat::F32 {
            let round = |x: &mut f64| *x = *x as f32 as f64;
            self.gram.iter_mut().for_each(round);
            self.moment.iter_mut().for_each(round);
            round(&mut self.sum_sq);
        }
    }

    pub fn count(&self) -> usize {
        self.count
    }

    /// Bytes it adds to a message: Σ φ φᵀ's upper triangle, Σ φ vᵀ, Σ |v|² and the
    /// count, and the frame (centre, scale, reference time and time scale).
    pub fn message_bytes(wire: WireFormat) -> usize {
        let len = Frame::len();
        let size = match wire {
            WireFormat::F64 => 8,
            WireFormat::F32 => 4,
        };
        (len * (len + 1) / 2 + 2 * len + 2 + 5) * size
    }

    /// The ridge solve, in `frame`; `None` without readings.
    pub fn solve(&self, frame: Frame) -> Option<FlowField> {
        let len = Frame::len();
        if self.count == 0 {
            return None;
        }
        // Only the curvature terms are damped: a uniform, sheared or rotating
        // flow is fitted without bias.
        let ridge = RIDGE_SHARE * self.gram.trace() / len as f64;
        let mut regularised = self.gram.clone();
        for k in 0..len {
            // And a trace of one everywhere, for readings that leave a term unseen
            // (all at one instant, say).
            regularised[(k, k)] += if k % SPACE_TERMS >= LINEAR_TERMS { ridge } else { 1e-9 * ridge };
        }
        let a = regularised.cholesky()?.solve(&self.moment);
        // Σ|v − Aᵀφ|² = Σ|v|² − 2 tr(Aᵀ Σ φ vᵀ) + tr(Aᵀ Σ φ φᵀ A).
        let cross = (a.transpose() * &self.moment).trace();
        let quad = (a.transpose() * &self.gram * &a).trace();
        let residual = (self.sum_sq - 2.0 * cross + quad).max(0.0);
        let rms = (residual / (2.0 * self.count as f64)).sqrt();
        Some(FlowField { frame, a, rms, readings: self.count })
    }
}

/// The fitted current v(p) = Aᵀφ(p).
#[derive(Debug, Clone, PartialEq)]
pub struct FlowField {
    frame: Frame,
    a: DMatrix<f64>,
    /// The readings' RMS residual about the fit, per coordinate, m/s.
    pub rms: f64,
    /// How many readings it was fitted to.
    readings: usize,
}

impl FlowField {
    /// Where `p` at time `t0` is carried in `horizon` seconds: one midpoint
    /// (second-order Runge–Kutta) step through the fitted flow, its time terms
    /// carried on to the midpoint (the flow changes over a horizon: a field frozen
    /// at t0 forecast the advected patch 0.4 % of δ worse).
    pub fn carried(&self, p: DVec2, t0: f64, horizon: f64) -> DVec2 {
        let mid = p + self.at_time(p, t0) * (0.5 * horizon);
        p + self.at_time(mid, t0 + 0.5 * horizon) * horizon
    }

    /// About how far the fitted velocity may be off where the readings were, m/s:
    /// the readings' scatter over the root of the readings per term.
    pub fn uncertainty(&self) -> f64 {
        self.rms * (Frame::len() as f64 / self.readings.max(1) as f64).sqrt()
    }

    /// v(p) at the frame's reference time.
    pub fn at(&self, p: DVec2) -> DVec2 {
        self.at_time(p, self.frame.t_ref)
    }

    /// v(p, t), the time terms carried to `t`.
    pub fn at_time(&self, p: DVec2, t: f64) -> DVec2 {
        let mut phi = [0.0; Frame::len()];
        self.frame.terms(p, t, &mut phi);
        let (mut x, mut y) = (0.0, 0.0);
        for (k, f) in phi.iter().enumerate() {
            x += f * self.a[(k, 0)];
            y += f * self.a[(k, 1)];
        }
        DVec2::new(x, y)
    }

    /// The curve with Fourier coefficients `b` (in `basis`), each point carried
    /// `horizon` seconds through the fitted flow ([`FlowField::carried`]): B + D,
    /// where D is the displacement along the curve projected on the Fourier terms
    /// (exactly, on a uniform grid of s).
    pub fn carry(&self, basis: &Basis, b: &[[f64; 2]], t0: f64, horizon: f64) -> Vec<[f64; 2]> {
        let len = basis.fourier_len();
        // More points than twice the highest harmonic: the terms are orthogonal there.
        let k = 4 * (basis.fourier + 1);
        let mut g = vec![0.0; len];
        let mut d = vec![[0.0; 2]; len];
        for j in 0..k {
            basis.fourier_terms(j as f64 / k as f64, &mut g);
            let point = g.iter().zip(b).fold(DVec2::ZERO, |acc, (g, b)| acc + DVec2::from(*b) * *g);
            let moved = self.carried(point, t0, horizon) - point;
            for (m, (c, g)) in d.iter_mut().zip(&g).enumerate() {
                // ⟨1, 1⟩ = 1 and ⟨sin, sin⟩ = ⟨cos, cos⟩ = 1/2 over the grid.
                let w = if m == 0 { 1.0 } else { 2.0 } / k as f64;
                c[0] += w * g * moved.x;
                c[1] += w * g * moved.y;
            }
        }
        b.iter().zip(&d).map(|(b, d)| [b[0] + d[0], b[1] + d[1]]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimation::basis::TimeScaling;

    /// A solid-body rotation about `c` at ω rad/s, plus a uniform drift.
    fn rotation(c: DVec2, omega: f64, drift: DVec2) -> impl Fn(DVec2) -> DVec2 {
        move |p| {
            let r = p - c;
            DVec2::new(-r.y, r.x) * omega + drift
        }
    }

    /// The pair's sums against each reading's terms, written out as monomials
    /// x^a y^b τ^c, summed one reading at a time.
    #[test]
    fn the_pair_sums_every_readings_outer_products() {
        let frame = Frame { centre: DVec2::new(4.0, -1.0), scale: 15.0, t_ref: 30.0, t_scale: 45.0 };
        let mut w = FlowWindow::new(100.0);
        for k in 0..60 {
            let a = k as f64 * 0.61;
            let p = DVec2::new(18.0 * a.cos() + 3.0, 9.0 * a.sin() - 2.0);
            w.push(FlowReading { t: 10.0 + k as f64, p, v: DVec2::new(0.1 * a.sin(), -0.05 * a.cos()) });
        }
        let pair = w.pair(frame);
        let len = Frame::len();
        let (mut gram, mut moment, mut sum_sq) =
            (DMatrix::<f64>::zeros(len, len), DMatrix::<f64>::zeros(len, 2), 0.0);
        for r in &w.readings {
            let q = (r.p - frame.centre) / frame.scale;
            let tau = (r.t - frame.t_ref) / frame.t_scale;
            let mut phi = Vec::new();
            for c in 0..=TIME_DEGREE {
                for total in 0..=DEGREE {
                    for b in 0..=total {
                        phi.push(q.x.powi((total - b) as i32) * q.y.powi(b as i32) * tau.powi(c as i32));
                    }
                }
            }
            for i in 0..len {
                for j in 0..len {
                    gram[(i, j)] += phi[i] * phi[j];
                }
                moment[(i, 0)] += phi[i] * r.v.x;
                moment[(i, 1)] += phi[i] * r.v.y;
            }
            sum_sq += r.v.length_squared();
        }
        assert!((&pair.gram - &gram).amax() < 1e-12 * gram.amax(), "{}", (&pair.gram - &gram).amax());
        assert!((&pair.moment - &moment).amax() < 1e-12 * moment.amax());
        assert!((pair.sum_sq - sum_sq).abs() < 1e-12 * sum_sq);
        assert_eq!(pair.count, 60);
    }

    #[test]
    fn a_flow_within_the_polynomial_is_recovered_exactly() {
        let flow = rotation(DVec2::new(3.0, -2.0), 0.01, DVec2::new(0.05, 0.02));
        let frame = Frame { centre: DVec2::new(0.0, 0.0), scale: 20.0, t_ref: 20.0, t_scale: 20.0 };
        let mut w = FlowWindow::new(100.0);
        for k in 0..200 {
            let a = k as f64 * 0.37;
            let p = DVec2::new(20.0 * a.cos(), 12.0 * a.sin()) * (1.0 + 0.1 * (k % 3) as f64);
            w.push(FlowReading { t: k as f64 * 0.1, p, v: flow(p) });
        }
        let fit = w.pair(frame).solve(frame).expect("readings");
        for p in [DVec2::new(5.0, 5.0), DVec2::new(-15.0, 3.0), DVec2::new(0.0, -10.0)] {
            // The ridge shrinks a little; well within a millimetre per second.
            assert!((fit.at(p) - flow(p)).length() < 1e-3, "{p}: {} vs {}", fit.at(p), flow(p));
        }
        assert!(fit.rms < 1e-3, "{}", fit.rms);
    }

    #[test]
    fn pairs_summed_equal_the_pair_of_all_readings() {
        let frame = Frame { centre: DVec2::new(1.0, 2.0), scale: 10.0, t_ref: 40.0, t_scale: 50.0 };
        let (mut a, mut b, mut all) = (FlowWindow::new(50.0), FlowWindow::new(50.0), FlowWindow::new(50.0));
        for k in 0..40 {
            let p = DVec2::new(k as f64, (k * k % 17) as f64);
            let r = FlowReading { t: k as f64, p, v: DVec2::new(0.1 * p.y, -0.05 * p.x) };
            if k % 2 == 0 {
                a.push(r)
            } else {
                b.push(r)
            }
            all.push(r);
        }
        let mut sum = a.pair(frame);
        sum.merge(&b.pair(frame));
        let whole = all.pair(frame);
        assert!((sum.gram - &whole.gram).amax() < 1e-9 && (sum.moment - &whole.moment).amax() < 1e-9);
        assert_eq!(sum.count, 40);
    }

    #[test]
    fn old_readings_are_forgotten() {
        let mut w = FlowWindow::new(10.0);
        for k in 0..30 {
            w.push(FlowReading { t: k as f64, p: DVec2::ZERO, v: DVec2::ZERO });
        }
        w.prune(29.0);
        assert_eq!(w.len(), 11);
    }

    #[test]
    fn carrying_a_circle_in_a_uniform_drift_translates_it() {
        // Without time terms, the basis only needs its Fourier part here.
        let basis = Basis::new(4, 0, TimeScaling::IDENTITY);
        let mut b = vec![[0.0; 2]; basis.fourier_len()];
        b[0] = [10.0, 5.0];
        // x = 10 + 8 cos 2πs, y = 5 + 8 sin 2πs.
        b[basis.fourier + 1] = [8.0, 0.0];
        b[1] = [0.0, 8.0];
        let drift = DVec2::new(0.2, -0.1);
        let frame = Frame { centre: DVec2::new(10.0, 5.0), scale: 8.0, t_ref: 0.0, t_scale: 100.0 };
        let mut w = FlowWindow::new(100.0);
        for k in 0..50 {
            let p = DVec2::new(10.0, 5.0) + DVec2::from_angle(k as f64 * 0.3) * 8.0;
            w.push(FlowReading { t: 0.0, p, v: drift });
        }
        let fit = w.pair(frame).solve(frame).expect("readings");
        let carried = fit.carry(&basis, &b, 0.0, 30.0);
        assert!(
            (carried[0][0] - 16.0).abs() < 1e-3 && (carried[0][1] - 2.0).abs() < 1e-3,
            "{:?}",
            carried[0]
        );
        for (c, o) in carried.iter().zip(&b).skip(1) {
            assert!((c[0] - o[0]).abs() < 1e-3 && (c[1] - o[1]).abs() < 1e-3, "{c:?} vs {o:?}");
        }
    }
}
