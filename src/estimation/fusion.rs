//! Ring fusion (Sec. 5.4) over the robots' sliding windows.
//!
//! A request starts at any robot. Its own pair (P, q) travels to its
//! predecessor, which adds its own and passes it on, until the sum returns to the
//! requester: n messages of a size fixed by D alone (not by k or n). The
//! requester then solves C̃ = P⁻¹q. Because the pairs are additive, the result is
//! the centralised batch fit over the union of the windows.
//!
//! All robots share one time scaling so that their pairs can be summed. It is
//! re-centred on a fixed schedule (every half window span), which every robot
//! can follow from the clock alone, without messages.

use super::basis::{Basis, TimeScaling};
use super::curve::CurveFit;
use super::information::Information;
use super::window::RobotWindow;
use super::{FitError, Sample};
use crate::comms::RingNetwork;
use crate::scenario::WireFormat;

#[derive(Clone)]
pub struct FleetEstimator {
    windows: Vec<RobotWindow>,
    basis: Basis,
    /// Time span the window covers; used as the time scale.
    span: f64,
}

impl FleetEstimator {
    /// `span` is the expected time one window covers (k × sample period).
    pub fn new(robots: usize, fourier: usize, poly: usize, window: usize, lambda: f64, span: f64) -> Self {
        let span = span.max(1e-3);
        let basis = Basis::new(fourier, poly, TimeScaling { t_ref: 0.0, t_scale: span });
        let windows = (0..robots).map(|_| RobotWindow::new(window, lambda, basis)).collect();
        Self { windows, basis, span }
    }

    pub fn basis(&self) -> &Basis {
        &self.basis
    }

    pub fn window(&self, robot: usize) -> &RobotWindow {
        &self.windows[robot]
    }

    /// The weighted mean time of `members`' samples, where a fit of them is
    /// surest of the curve (`None` without samples).
    pub fn weighted_sample_time(&self, members: &[usize]) -> Option<f64> {
        let (wt, w) = members
            .iter()
            .map(|&r| self.windows[r].weighted_time())
            .fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
        (w > 0.0).then(|| wt / w)
    }

    pub fn add_sample(&mut self, robot: usize, s: Sample) {
        self.windows[robot].push(s);
    }

    /// Oscillate the time terms at `omega` rad/s (`None`: the polynomial), every
    /// window's pair rebuilt from its samples in the new basis. The fleet learns ω
    /// from its fits (`estimation::oscillation`); one number, it rides on the token.
    pub fn set_oscillation(&mut self, omega: Option<f64>) {
        let basis = self.basis.with_oscillation(omega);
        if basis != self.basis {
            self.basis = basis;
            for w in &mut self.windows {
                w.rebase(self.basis);
            }
        }
    }

    /// The full model's fit at `t` from `members`' windows summed directly (an
    /// ideal pass: the rival time terms' pairs would ride on the fusion token).
    pub fn pooled_fit(&mut self, t: f64, members: &[usize]) -> Result<CurveFit, FitError> {
        self.follow_clock(t);
        let mut info = Information::zeros(self.basis.dim());
        for &r in members {
            info.accumulate(self.windows[r].information());
        }
        info.solve(&self.basis)
    }

    /// Re-centre time at the epoch containing `t`, if it changed.
    fn follow_clock(&mut self, t: f64) {
        let epoch = 0.5 * self.span;
        let t_ref = (t / epoch).floor() * epoch;
        if t_ref != self.basis.time.t_ref {
            self.basis.time.t_ref = t_ref;
            for w in &mut self.windows {
                w.rebase(self.basis);
            }
        }
    }

    /// Fuse around the ring starting at `requester` at `t`: the pair of the union of
    /// the windows, in the basis it was summed in, and when it is back at the
    /// requester (`None`: a hop dropped it).
    pub fn fused(
        &mut self,
        t: f64,
        requester: usize,
        ring: &mut RingNetwork,
        wire: WireFormat,
    ) -> (FusedPair, Option<f64>) {
        self.follow_clock(t);
        let (info, back) =
            fuse(requester, ring, |r| self.windows[r].information(), self.basis.dim(), t, wire);
        (FusedPair { info, basis: self.basis }, back)
    }

    /// A pass's first pair at `t`: the requester's own, in the basis of `t`.
    pub fn own_pair(&mut self, t: f64, requester: usize) -> FusedPair {
        self.follow_clock(t);
        FusedPair { info: self.windows[requester].information().clone(), basis: self.basis }
    }

    /// Add `robot`'s pair as its window holds it now to a pass's sum, in the sum's basis.
    pub fn add_pair(&self, sum: &mut FusedPair, robot: usize) {
        let w = &self.windows[robot];
        if *w.basis() == sum.basis {
            sum.info.accumulate(w.information());
        } else {
            sum.info.accumulate(&w.information_in(&sum.basis));
        }
    }

    /// Solve a fused pair with time degree `degree` ≤ N, from its leading block.
    /// A lowered degree is for early data: it is refused if it would need the ridge.
    pub fn solve(&self, pair: &FusedPair, degree: usize) -> Result<CurveFit, FitError> {
        let basis = Basis { poly: degree.min(pair.basis.poly), ..pair.basis };
        if basis.poly == pair.basis.poly {
            pair.info.solve(&basis)
        } else {
            pair.info.leading(basis.dim()).solve_well_posed(&basis)
        }
    }

    /// Fuse and solve the full model, on an ideal network.
    pub fn estimate(
        &mut self,
        t: f64,
        requester: usize,
        ring: &mut RingNetwork,
    ) -> Result<CurveFit, FitError> {
        let (pair, _) = self.fused(t, requester, ring, WireFormat::F64);
        self.solve(&pair, self.basis.poly)
    }

    /// Samples of the robots still in the ring.
    pub fn samples<'a>(&'a self, ring: &'a RingNetwork) -> impl Iterator<Item = &'a Sample> + 'a {
        ring.members().iter().flat_map(move |&r| self.windows[r].samples())
    }

    /// The same samples, each with its Fourier terms g(s) as its window keeps them.
    pub fn samples_with_terms<'a>(
        &'a self,
        ring: &'a RingNetwork,
    ) -> impl Iterator<Item = (&'a Sample, &'a [f64])> + 'a {
        ring.members().iter().flat_map(move |&r| self.windows[r].samples_with_terms())
    }
}

/// A fused pair and the time basis its robots summed it in (the basis moves on
/// while a pass is on its way; a fit from it must use the one it was made in).
#[derive(Debug, Clone)]
pub struct FusedPair {
    pub info: Information,
    pub basis: Basis,
}

/// Pass the running sum from `requester` backwards around the ring and home again,
/// starting at `t`. Returns the sum and when it is home (`None`: a hop dropped it).
///
/// Each robot adds the pair it has when the pass starts: a real one would add the
/// pair it has when the sum reaches it, a little newer. In f32 the sum is rounded
/// as it goes on the wire, at every hop.
pub fn fuse<'a>(
    requester: usize,
    ring: &mut RingNetwork,
    info_of: impl Fn(usize) -> &'a Information,
    dim: usize,
    t: f64,
    wire: WireFormat,
) -> (Information, Option<f64>) {
    let bytes = Information::message_bytes(dim, wire);
    let mut sum = info_of(requester).clone();
    let mut at = requester;
    let mut arrives = Some(t);
    let mut hop = |ring: &mut RingNetwork, from: usize, to: usize, sum: &mut Information| {
        sum.put_on_wire(wire);
        arrives = arrives.and_then(|when| ring.send(from, to, bytes, when));
    };
    for _ in 1..ring.len() {
        let next = ring.predecessor(at);
        hop(ring, at, next, &mut sum);
        sum.accumulate(info_of(next));
        at = next;
    }
    if ring.len() > 1 {
        hop(ring, at, requester, &mut sum);
    }
    (sum, arrives)
}
