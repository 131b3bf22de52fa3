//! One direction of a radio link between two ring neighbours: when it is busy
//! sending, and how many bytes it carried in each second.
//!
//! A message occupies the link for bytes × 8 / bandwidth seconds. Messages are
//! sent in the order they are handed over, but one handed over for later (the
//! next hop of a fusion pass, scheduled when the pass starts) does not hold up
//! one sent now: each takes the earliest free gap from its own start time.

use std::collections::BTreeMap;

#[derive(Debug, Clone, Default)]
pub(super) struct Link {
    /// Reserved transmissions (start, end), sorted and disjoint; those over are pruned.
    busy: Vec<(f64, f64)>,
    /// Bytes carried per whole second of simulated time, for the seconds not yet over.
    seconds: BTreeMap<i64, f64>,
    /// The most bytes carried in one second that is over.
    peak: f64,
    /// The last second closed, and its bytes.
    closed: (i64, f64),
}

impl Link {
    /// Reserve the link for `duration` s from the earliest time ≥ `at` it is free; returns the start.
    pub fn reserve(&mut self, at: f64, duration: f64) -> f64 {
        if duration <= 0.0 {
            return at;
        }
        let mut start = at;
        let mut slot = self.busy.len();
        for (k, &(s, e)) in self.busy.iter().enumerate() {
            if e <= start {
                continue;
            }
            if s >= start + duration {
                slot = k;
                break;
            }
            start = e;
        }
        self.busy.insert(slot, (start, start + duration));
        start
    }

    /// Count `bytes` sent over [start, end], shared among the seconds it spans.
    pub fn carry(&mut self, start: f64, end: f64, bytes: f64) {
        let first = start.floor() as i64;
        let last = (end.ceil() as i64 - 1).max(first);
        if first == last || end <= start {
            *self.seconds.entry(first).or_default() += bytes;
            return;
        }
        for k in first..=last {
            let overlap = (end.min((k + 1) as f64) - start.max(k as f64)).max(0.0);
            *self.seconds.entry(k).or_default() += bytes * overlap / (end - start);
        }
    }

    /// Time has reached `now`: close the seconds before it and forget finished transmissions.
    pub fn settle(&mut self, now: f64) {
        let current = now.floor() as i64;
        while let Some(entry) = self.seconds.first_entry() {
            if *entry.key() >= current {
                break;
            }
            let (k, bytes) = entry.remove_entry();
            self.peak = self.peak.max(bytes);
            self.closed = (k, bytes);
        }
        self.busy.retain(|&(_, e)| e > now);
    }

    /// The most bytes in one second, the seconds still open included.
    pub fn peak(&self) -> f64 {
        self.seconds.values().copied().fold(self.peak, f64::max)
    }

    /// Bytes in the second before the one holding `now` (0 if none were sent then).
    pub fn last_second(&self, now: f64) -> f64 {
        let k = now.floor() as i64 - 1;
        match self.seconds.get(&k) {
            Some(&bytes) => bytes,
            None if self.closed.0 == k => self.closed.1,
            None => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_queue_behind_each_other_and_fill_gaps() {
        let mut l = Link::default();
        assert_eq!(l.reserve(0.0, 1.0), 0.0);
        assert_eq!(l.reserve(0.5, 1.0), 1.0, "waits for the first");
        // One handed over for t = 5 leaves the gap before it free.
        assert_eq!(l.reserve(5.0, 1.0), 5.0);
        assert_eq!(l.reserve(2.0, 1.0), 2.0);
        assert_eq!(l.reserve(2.5, 3.0), 6.0, "3 s do not fit between 3 and 5");
        assert_eq!(l.reserve(3.0, 2.0), 3.0, "2 s do");
    }

    #[test]
    fn bytes_are_shared_among_the_seconds_they_span() {
        let mut l = Link::default();
        l.carry(0.5, 2.5, 200.0);
        l.carry(3.0, 3.0, 10.0);
        l.settle(2.0);
        assert_eq!(l.last_second(2.0), 100.0, "second 1");
        assert_eq!(l.last_second(3.9), 50.0, "second 2, still open");
        assert_eq!(l.peak(), 100.0);
        l.settle(10.0);
        assert_eq!(l.peak(), 100.0);
        assert_eq!(l.last_second(10.0), 0.0, "nothing was sent in second 9");
    }
}
