//! One fusion pass (Sec. 5.4) on a ring whose messages take time.
//!
//! The requester sends its pair to its predecessor. Each robot, when the running
//! sum reaches it, adds the pair its window holds *then* and sends the sum on;
//! the last hop brings it home, where the requester swaps the pair it set off
//! with for the one it holds by then. On the ideal network all of this happens
//! at one instant, and the sum is the one [`super::fusion::fuse`] makes.
//!
//! With the `advect` forecast, the current meters' pair travels with it
//! ([`FlowSum`]), in the frame its requester chose, and is summed the same way.
//!
//! The time basis moves on every half window span. A robot that has moved on
//! when the sum reaches it adds its pair in the pass's basis, rebuilt from its
//! samples: a sum must be in one basis to mean anything.

use super::flow::{FlowPair, FlowWindow, Frame};
use super::fusion::{FleetEstimator, FusedPair};
use super::information::Information;
use crate::comms::RingNetwork;
use crate::scenario::WireFormat;

/// Where a pass is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PassState {
    /// On its way to `to`, arriving at `arrives`.
    Travelling { to: usize, arrives: f64 },
    /// Back at the requester at `arrives`, with every member's pair.
    Home { arrives: f64 },
    /// A hop dropped it, or a robot it needed left the ring, at `at` (which the
    /// requester does not see: it gives up on the pass after a timeout).
    Lost { at: f64 },
}

/// The current meters' running sum, in the requester's frame.
#[derive(Debug, Clone)]
pub struct FlowSum {
    pub frame: Frame,
    pub pair: FlowPair,
    /// The requester's pair when it set off.
    own: FlowPair,
}

pub struct FusionPass {
    pub started: f64,
    pub requester: usize,
    pub sum: FusedPair,
    /// The current meters' sum, when the fleet forecasts by the current.
    pub flow: Option<FlowSum>,
    pub state: PassState,
    /// The requester's pair when it set off.
    own: Information,
    wire: WireFormat,
    bytes: usize,
}

impl FusionPass {
    /// Set off from `requester` at `t` with its own pair.
    pub fn start(
        estimator: &mut FleetEstimator,
        t: f64,
        requester: usize,
        ring: &mut RingNetwork,
        wire: WireFormat,
    ) -> Self {
        Self::start_with_flow(estimator, None, t, requester, ring, wire)
    }

    /// As [`FusionPass::start`], with the current meters' pairs in `frame` from
    /// `flow` (each robot's readings), when given.
    pub fn start_with_flow(
        estimator: &mut FleetEstimator,
        flow: Option<(Frame, &[FlowWindow])>,
        t: f64,
        requester: usize,
        ring: &mut RingNetwork,
        wire: WireFormat,
    ) -> Self {
        let sum = estimator.own_pair(t, requester);
        let mut bytes = Information::message_bytes(sum.basis.dim(), wire);
        let flow = flow.map(|(frame, windows)| {
            bytes += FlowPair::message_bytes(wire);
            let own = windows[requester].pair(frame);
            FlowSum { frame, pair: own.clone(), own }
        });
        let own = sum.info.clone();
        let state = PassState::Home { arrives: t };
        let mut pass = Self { started: t, requester, sum, flow, state, own, wire, bytes };
        if ring.len() > 1 {
            pass.send(requester, ring.predecessor(requester), t, ring);
        }
        pass
    }

    /// Make the hops that arrive before `t` (or at it, if `inclusive`): each robot
    /// reached adds its pair as it is now and sends the sum on.
    pub fn advance(&mut self, estimator: &FleetEstimator, t: f64, inclusive: bool, ring: &mut RingNetwork) {
        self.advance_with_flow(estimator, &[], t, inclusive, ring);
    }

    /// As [`FusionPass::advance`]; each robot reached adds its current meter's
    /// pair from `flow` (every robot's readings) too, if the pass carries one.
    pub fn advance_with_flow(
        &mut self,
        estimator: &FleetEstimator,
        flow: &[FlowWindow],
        t: f64,
        inclusive: bool,
        ring: &mut RingNetwork,
    ) {
        while let PassState::Travelling { to, arrives } = self.state {
            if arrives > t || (!inclusive && arrives == t) {
                return;
            }
            if !ring.contains(self.requester) || !ring.contains(to) {
                self.state = PassState::Lost { at: arrives };
                return;
            }
            if to == self.requester {
                if arrives > self.started {
                    self.sum.info.withdraw(&self.own);
                    estimator.add_pair(&mut self.sum, to);
                    if let Some(f) = &mut self.flow {
                        f.pair.withdraw(&f.own);
                        f.pair.merge(&flow[to].pair(f.frame));
                    }
                }
                self.state = PassState::Home { arrives };
                return;
            }
            estimator.add_pair(&mut self.sum, to);
            if let Some(f) = &mut self.flow {
                f.pair.merge(&flow[to].pair(f.frame));
            }
            self.send(to, ring.predecessor(to), arrives, ring);
        }
    }

    fn send(&mut self, from: usize, to: usize, at: f64, ring: &mut RingNetwork) {
        self.sum.info.put_on_wire(self.wire);
        if let Some(f) = &mut self.flow {
            f.pair.put_on_wire(self.wire);
        }
        self.state = match ring.send(from, to, self.bytes, at) {
            Some(arrives) => PassState::Travelling { to, arrives },
            None => PassState::Lost { at },
        };
    }

    /// When it came home, if it has.
    pub fn home_at(&self) -> Option<f64> {
        match self.state {
            PassState::Home { arrives } => Some(arrives),
            _ => None,
        }
    }

    /// When it was lost, if it was.
    pub fn lost_at(&self) -> Option<f64> {
        match self.state {
            PassState::Lost { at } => Some(at),
            _ => None,
        }
    }

    /// Bytes of one of its messages.
    pub fn message_bytes(&self) -> usize {
        self.bytes
    }
}
