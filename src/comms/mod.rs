//! The ring network of Sec. 2.3: each robot talks only to its predecessor and
//! successor. When a robot drops out its neighbours re-link, and the ring goes on
//! with n − 1 members.
//!
//! Every hop is a radio link ([`LinkModel`]): a message arrives `latency` after
//! its last bit, which leaves `bytes × 8 / bandwidth` after it starts; each copy
//! is lost with probability `loss` (or always, while the link is down) and sent
//! again `resend_timeout` after it ended, up to `max_resends` times; then it is
//! dropped. The default link is today's ideal one: instant and unlimited, a lost
//! copy resent at once. Every copy is counted with its size, per link and per
//! second.

mod link;

use std::collections::BTreeMap;

use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

use crate::scenario::Scenario;
use link::Link;

#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct Traffic {
    /// Messages delivered.
    pub messages: u64,
    /// Bytes sent (resent copies included).
    pub bytes: u64,
    /// Copies lost on the way and sent again.
    pub resent: u64,
    /// Messages given up after `max_resends` lost copies.
    pub dropped: u64,
}

/// What every hop of the ring is like.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkModel {
    /// s after the last bit.
    pub latency: f64,
    /// bit/s; infinite = unlimited.
    pub bandwidth: f64,
    pub loss: f64,
    /// s from the end of a lost copy to its resend.
    pub resend_timeout: f64,
    pub max_resends: u32,
    /// s after which a requester gives up on a pass; `None` = [`Self::pass_timeout`]'s default.
    pub pass_timeout: Option<f64>,
    /// (robot, robot, from, until): both directions of that link are down.
    pub outages: Vec<(usize, usize, f64, f64)>,
}

impl LinkModel {
    /// Instant and unlimited, losing copies with probability `loss` and resending them at once.
    pub fn ideal(loss: f64) -> Self {
        Self {
            latency: 0.0,
            bandwidth: f64::INFINITY,
            loss,
            resend_timeout: 0.0,
            max_resends: 10_000,
            pass_timeout: None,
            outages: Vec::new(),
        }
    }

    /// `[network]`, with `[faults] message_loss` as the older name of its `loss`.
    pub fn from_scenario(s: &Scenario) -> Self {
        let n = &s.network;
        Self {
            latency: n.latency,
            bandwidth: n.bandwidth,
            loss: n.loss_with(s.faults.message_loss),
            resend_timeout: n.resend_timeout,
            max_resends: n.max_resends as u32,
            pass_timeout: n.pass_timeout,
            outages: n
                .outage
                .iter()
                .map(|o| (o.between[0] as usize, o.between[1] as usize, o.at, o.at + o.duration))
                .collect(),
        }
    }

    /// Seconds `bytes` occupy a link.
    pub fn transmit_time(&self, bytes: usize) -> f64 {
        if self.bandwidth.is_finite() { bytes as f64 * 8.0 / self.bandwidth } else { 0.0 }
    }

    /// How long a requester waits for a pass of `bytes` round `hops` links before it
    /// gives up on it: the key, or twice the time the pass takes with one resend per
    /// hop. The requester cannot tell a lost pass from a slow one until then.
    pub fn pass_timeout(&self, hops: usize, bytes: usize) -> f64 {
        self.pass_timeout.unwrap_or_else(|| {
            let hop = 2.0 * self.transmit_time(bytes) + self.resend_timeout + self.latency;
            2.0 * hops as f64 * hop
        })
    }

    /// Whether the link between `a` and `b` is down at `t`.
    pub fn is_down(&self, a: usize, b: usize, t: f64) -> bool {
        self.outages
            .iter()
            .any(|&(p, q, from, until)| ((p, q) == (a, b) || (p, q) == (b, a)) && t >= from && t < until)
    }
}

pub struct RingNetwork {
    /// Active robot ids in counter-clockwise order.
    members: Vec<usize>,
    model: LinkModel,
    rng: StdRng,
    traffic: Traffic,
    /// Each direction of each link used so far, by (from, to).
    links: BTreeMap<(usize, usize), Link>,
}

impl RingNetwork {
    pub fn new(robots: usize, model: LinkModel, seed: u64) -> Self {
        Self {
            members: (0..robots).collect(),
            model,
            rng: StdRng::seed_from_u64(seed),
            traffic: Traffic::default(),
            links: BTreeMap::new(),
        }
    }

    pub fn members(&self) -> &[usize] {
        &self.members
    }

    pub fn len(&self) -> usize {
        self.members.len()
    }

    pub fn is_empty(&self) -> bool {
        self.members.is_empty()
    }

    pub fn contains(&self, robot: usize) -> bool {
        self.members.contains(&robot)
    }

    fn position(&self, robot: usize) -> usize {
        self.members.iter().position(|&m| m == robot).expect("robot is a ring member")
    }

    /// The robot ahead (i + 1).
    pub fn successor(&self, robot: usize) -> usize {
        let k = self.position(robot);
        self.members[(k + 1) % self.members.len()]
    }

    /// The robot behind (i − 1).
    pub fn predecessor(&self, robot: usize) -> usize {
        let k = self.position(robot);
        self.members[(k + self.members.len() - 1) % self.members.len()]
    }

    /// Hand `bytes` from a robot to one of its neighbours at time `at`. Returns when
    /// the message arrives, or `None` if it was dropped after `max_resends` lost copies.
    pub fn send(&mut self, from: usize, to: usize, bytes: usize, at: f64) -> Option<f64> {
        debug_assert!(
            from == to || self.successor(from) == to || self.predecessor(from) == to,
            "messages pass only between ring neighbours"
        );
        let m = &self.model;
        let duration = m.transmit_time(bytes);
        let link = self.links.entry((from, to)).or_default();
        let mut at = at;
        for copy in 0..=m.max_resends {
            let start = link.reserve(at, duration);
            let end = start + duration;
            link.carry(start, end, bytes as f64);
            self.traffic.bytes += bytes as u64;
            let lost = m.is_down(from, to, start) || (m.loss > 0.0 && self.rng.random_bool(m.loss));
            if !lost {
                self.traffic.messages += 1;
                return Some(end + m.latency);
            }
            if copy == m.max_resends {
                break;
            }
            self.traffic.resent += 1;
            at = end + m.resend_timeout;
        }
        self.traffic.dropped += 1;
        None
    }

    /// Hand a message round `hops` (from, to) in turn, each forwarding it when it
    /// arrives. Returns when it reaches the last, or `None` if a hop dropped it.
    pub fn relay(&mut self, hops: &[(usize, usize)], bytes: usize, at: f64) -> Option<f64> {
        hops.iter().try_fold(at, |t, &(from, to)| self.send(from, to, bytes, t))
    }

    /// No message will be handed over before `now` any more: close the links'
    /// seconds before it and forget their transmissions that ended.
    pub fn settle(&mut self, now: f64) {
        for link in self.links.values_mut() {
            link.settle(now);
        }
    }

    pub fn model(&self) -> &LinkModel {
        &self.model
    }

    /// The most bytes any link carried in one second so far.
    pub fn peak_link_bytes_per_s(&self) -> f64 {
        self.links.values().map(Link::peak).fold(0.0, f64::max)
    }

    /// The most bytes any link carried in the second before `now`.
    pub fn link_bytes_last_second(&self, now: f64) -> f64 {
        self.links.values().map(|l| l.last_second(now)).fold(0.0, f64::max)
    }

    /// Remove a robot; returns its former (predecessor, successor), now neighbours.
    pub fn drop_member(&mut self, robot: usize) -> Option<(usize, usize)> {
        if !self.contains(robot) || self.members.len() < 2 {
            return None;
        }
        let (pred, succ) = (self.predecessor(robot), self.successor(robot));
        let k = self.position(robot);
        self.members.remove(k);
        Some((pred, succ))
    }

    pub fn traffic(&self) -> &Traffic {
        &self.traffic
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relinks_after_dropout() {
        let mut r = RingNetwork::new(4, LinkModel::ideal(0.0), 1);
        assert_eq!(r.successor(3), 0);
        assert_eq!(r.predecessor(0), 3);
        assert_eq!(r.drop_member(1), Some((0, 2)));
        assert_eq!(r.successor(0), 2);
        assert_eq!(r.predecessor(2), 0);
        assert_eq!(r.len(), 3);
    }

    #[test]
    fn lost_messages_are_resent_and_counted() {
        let mut r = RingNetwork::new(3, LinkModel::ideal(0.5), 9);
        for _ in 0..10_000 {
            assert_eq!(r.send(0, 1, 10, 0.0), Some(0.0), "ideal: resent at once");
        }
        let t = r.traffic().clone();
        assert_eq!(t.messages, 10_000);
        assert_eq!(t.bytes, 10 * (t.messages + t.resent));
        // Geometric with p = 0.5: two copies per delivery on average.
        let mean = (t.messages + t.resent) as f64 / 10_000.0;
        assert!((mean - 2.0).abs() < 0.05, "{mean}");
    }

    fn radio(loss: f64) -> LinkModel {
        LinkModel {
            latency: 0.2,
            bandwidth: 8000.0,
            loss,
            resend_timeout: 0.5,
            max_resends: 3,
            pass_timeout: None,
            outages: vec![(0, 1, 10.0, 20.0)],
        }
    }

    #[test]
    fn a_requester_waits_twice_a_pass_with_one_resend_per_hop() {
        // 1000 bytes at 8000 bit/s: 1 s a copy; a hop with one resend takes
        // 1 + 0.5 + 1 + 0.2 = 2.7 s; three hops, twice: 16.2 s.
        assert!((radio(0.0).pass_timeout(3, 1000) - 16.2).abs() < 1e-12);
        assert_eq!(LinkModel::ideal(0.3).pass_timeout(9, 17_152), 0.0);
        let set = LinkModel { pass_timeout: Some(4.0), ..radio(0.0) };
        assert_eq!(set.pass_timeout(3, 1000), 4.0);
    }

    #[test]
    fn a_message_takes_its_bits_and_the_latency() {
        let mut r = RingNetwork::new(3, radio(0.0), 1);
        // 1000 bytes at 8000 bit/s: 1 s on the link, then 0.2 s.
        assert_eq!(r.send(0, 1, 1000, 1.0), Some(2.2));
        // The next one waits for the link; the other direction is free.
        assert_eq!(r.send(0, 1, 1000, 1.5), Some(3.2));
        assert_eq!(r.send(1, 0, 1000, 1.5), Some(2.7));
        // Round three hops: 3 × 1.2 s.
        let round = r.relay(&[(1, 2), (2, 0), (0, 1)], 1000, 4.0).unwrap();
        assert!((round - 7.6).abs() < 1e-12, "{round}");
        r.settle(8.0);
        assert_eq!(r.peak_link_bytes_per_s(), 1000.0);
    }

    #[test]
    fn a_down_link_loses_every_copy_until_it_gives_up() {
        let mut r = RingNetwork::new(3, radio(0.0), 1);
        // Copies at 10, 11.5, 13, 14.5 s all fall in the outage: dropped.
        assert_eq!(r.send(1, 0, 1000, 10.0), None);
        assert_eq!(r.traffic().resent, 3);
        assert_eq!(r.traffic().dropped, 1);
        // Handed over at 18.5 s: the copy at 18.5 is lost, the resend at 20 goes through.
        assert_eq!(r.send(0, 1, 1000, 18.5), Some(21.2));
        // Other links are up.
        assert_eq!(r.send(1, 2, 1000, 12.0), Some(13.2));
    }
}
