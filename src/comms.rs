//! The ring network of Sec. 2.3: each robot talks only to its predecessor and
//! successor. Every message is counted with its size. A message can be lost
//! with a configured probability; a lost message is sent again until it
//! arrives, and each attempt counts. When a robot drops out its neighbours
//! re-link, and the ring goes on with n − 1 members.

use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

/// Attempts after which a message is declared undeliverable (only reachable
/// with a loss probability very close to 1).
const MAX_ATTEMPTS: u32 = 10_000;

#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct Traffic {
    /// Messages delivered.
    pub messages: u64,
    /// Bytes delivered (resent copies included).
    pub bytes: u64,
    /// Copies lost on the way and sent again.
    pub resent: u64,
}

pub struct RingNetwork {
    /// Active robot ids in counter-clockwise order.
    members: Vec<usize>,
    loss: f64,
    rng: StdRng,
    traffic: Traffic,
}

impl RingNetwork {
    pub fn new(robots: usize, loss: f64, seed: u64) -> Self {
        Self {
            members: (0..robots).collect(),
            loss,
            rng: StdRng::seed_from_u64(seed),
            traffic: Traffic::default(),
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

    /// Send `bytes` from a robot to one of its neighbours. Returns the number of attempts.
    pub fn send(&mut self, from: usize, to: usize, bytes: usize) -> u32 {
        debug_assert!(
            from == to || self.successor(from) == to || self.predecessor(from) == to,
            "messages pass only between ring neighbours"
        );
        let mut attempts = 1;
        while self.loss > 0.0 && attempts < MAX_ATTEMPTS && self.rng.random_bool(self.loss) {
            attempts += 1;
        }
        self.traffic.messages += 1;
        self.traffic.bytes += (attempts as u64) * bytes as u64;
        self.traffic.resent += (attempts - 1) as u64;
        attempts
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
        let mut r = RingNetwork::new(4, 0.0, 1);
        assert_eq!(r.successor(3), 0);
        assert_eq!(r.predecessor(0), 3);
        assert_eq!(r.drop_member(1), Some((0, 2)));
        assert_eq!(r.successor(0), 2);
        assert_eq!(r.predecessor(2), 0);
        assert_eq!(r.len(), 3);
    }

    #[test]
    fn lost_messages_are_resent_and_counted() {
        let mut r = RingNetwork::new(3, 0.5, 9);
        let mut attempts = 0;
        for _ in 0..10_000 {
            attempts += r.send(0, 1, 10);
        }
        assert_eq!(r.traffic().messages, 10_000);
        assert_eq!(r.traffic().bytes, 10 * attempts as u64);
        // Geometric with p = 0.5: two attempts per delivery on average.
        let mean = attempts as f64 / 10_000.0;
        assert!((mean - 2.0).abs() < 0.05, "{mean}");
    }
}
