//! Cooperative sampling, Secs. 3 and 4: enclosing the boundary, cutting the
//! robots' paths into a piecewise boundary, and giving every sample a curve
//! parameter s.
//!
//! The logic is the decentralised one of Sec. 3.3, run for all robots in one
//! place; every exchange goes through [`RingNetwork`] and is counted:
//!
//! - each period, robot i sends its sample and ż to its successor (forward);
//! - with it, the successor cuts its own path P_{i+1} where i's ż line crosses it
//!   (after enclosure reaching as far as the boundary has drifted, see [`cut`]);
//! - before enclosure, a flag token (logical AND) goes once round the ring; when
//!   every robot's cut exists, the boundary is enclosed and the leader collects
//!   the cut polylines P'_i and assigns s by eq. 5;
//! - after enclosure, each robot sends (ℓ_i, s at its cut) back to its
//!   predecessor, and a token from the leader carries its s and the running Σℓ
//!   round the ring (see below). The token needs ℓ = Σℓ_i before it sets off; a
//!   real fleet would use the previous period's sum, here the current one is used
//!   (the two differ by one period of motion).
//!
//! On the ideal network every message arrives when it is sent, so every sample
//! offered after enclosure gets its s in the period it is taken, whatever n. On a
//! real one ([`RingNetwork`]'s links) two of the exchanges take the time they
//! take: the enclosing flag must come home before the boundary counts as
//! enclosed, and a sample waits for the label token (and is lost if the token is)
//! before it goes to the estimator: see [`CooperativeSampler::ready_times`]. The
//! sample-and-ż and (ℓ_i, s) exchanges with neighbours are counted but used at
//! once, as the labels they feed are what the token carries.
//!
//! After the initial parameterization, eq. 5 is re-applied every period on the
//! current piecewise boundary, anchored at the leader (see
//! [`CooperativeSampler::label_from_leader`]): the robots agree on s through the
//! geometry and cannot drift apart. Each robot's s is continuous and
//! ever-increasing across laps. The leader's own s advances by arc length and is
//! nudged, with gain [`LEADER_CONSENSUS_GAIN`], towards the label robot 0 gave
//! the place where the leader now is (the s at robot 0's cut), which keeps the
//! common origin attached to the boundary rather than slipping with the breathing
//! of the perimeter.

pub mod cut;

use std::collections::VecDeque;

use crate::comms::RingNetwork;
use crate::estimation::Sample;
use crate::geometry::{DVec2, wrap_unit};
use cut::{PathPoint, apply_cut, find_cut, find_cut_drifting, path_length};

/// Fraction of the leader's label disagreement with robot 0 removed per sample.
pub const LEADER_CONSENSUS_GAIN: f64 = 0.05;
/// Longest step, s, in which [`CooperativeSampler::carry_paths`] carries a point.
pub const CARRY_STEP: f64 = 1.0;
/// Longest path kept when cuts keep failing (e.g. right after a dropout).
pub const MAX_PATH_POINTS: usize = 20_000;

const FORWARD_BYTES: usize = 5 * 8; // t, z, ż
const BACKWARD_BYTES: usize = 2 * 8; // ℓ_i, s at the cut
const FLAG_BYTES: usize = 1;
const SUM_BYTES: usize = 8;
const LABEL_TOKEN_BYTES: usize = 2 * 8; // s of the leader, running Σℓ
const POINT_BYTES: usize = 3 * 8; // t, x, y

/// One robot's observation this sample period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    pub t: f64,
    /// Sensed position.
    pub p: DVec2,
    /// ż: measured boundary velocity, or the perpendicular of the robot's velocity.
    pub zdot: DVec2,
}

#[derive(Debug, Clone, PartialEq)]
pub enum SamplingEvent {
    Enclosed { t: f64 },
}

#[derive(Debug, Clone)]
struct RobotSampler {
    path: VecDeque<PathPoint>,
    latest: Option<Observation>,
    /// ℓ_i, the length of P'_i.
    length: f64,
    /// ℓ_{i+1}, as last received from the successor.
    successor_length: f64,
    /// s at this robot's cut, sent back to the predecessor.
    cut_s: Option<f64>,
    /// Whether the predecessor's line crosses this robot's path (local enclosure).
    closed: bool,
    /// Out of the piecewise boundary after going quiet (see [`CooperativeSampler::with_max_gap`]),
    /// until its fresh path is cut again.
    away: bool,
    /// Away, but its old path still holds the stretch up to where it was last seen:
    /// its predecessor goes on cutting it, and its last line its successor's path,
    /// until the predecessor passes its end.
    stale_piece: bool,
    /// Whose line cut this path last.
    cut_by: Option<usize>,
}

impl RobotSampler {
    /// Out of the piecewise boundary: no path, no piece.
    fn drop_piece(&mut self) {
        self.stale_piece = false;
        self.path.clear();
        self.length = 0.0;
        self.cut_s = None;
    }
}

#[derive(Debug, Clone)]
pub struct CooperativeSampler {
    robots: Vec<RobotSampler>,
    /// When each sample of the last step's output reaches the estimator (`None`: its token was lost).
    ready: Vec<Option<f64>>,
    /// Enclosing flags on their way round: (all closed when sent, when home).
    flags: Vec<(bool, Option<f64>)>,
    cut_radius: f64,
    /// Whether ż is the boundary's measured velocity (not just a direction), so that
    /// cuts may reach as far as the boundary has drifted ([`cut::find_cut_drifting`]).
    measured_zdot: bool,
    /// After enclosure, a robot quiet for longer than this (a GPS outage) leaves the
    /// piecewise boundary: its successor cuts at the robot before it, so that the
    /// stretch stays covered, and it rejoins once its fresh path is cut again. Kept
    /// in, its stale position would stretch its successor's piece by a lap.
    max_gap: Option<f64>,
    /// The ring's members and those away, as of the last period after enclosure.
    last_layout: Option<(Vec<usize>, Vec<usize>)>,
    /// A predecessor changed and some piece has not been cut since.
    unsettled: bool,
    /// ℓ when the pieces last closed up.
    settled_total: f64,
    enclosed_at: Option<f64>,
    total_length: f64,
}

impl CooperativeSampler {
    pub fn new(robots: usize, cut_radius: f64) -> Self {
        let r = RobotSampler {
            path: VecDeque::new(),
            latest: None,
            length: 0.0,
            successor_length: 0.0,
            cut_s: None,
            closed: false,
            away: false,
            stale_piece: false,
            cut_by: None,
        };
        Self {
            robots: vec![r; robots],
            ready: Vec::new(),
            flags: Vec::new(),
            cut_radius,
            measured_zdot: false,
            max_gap: None,
            last_layout: None,
            unsettled: false,
            settled_total: 0.0,
            enclosed_at: None,
            total_length: 0.0,
        }
    }

    /// Carry every path point with the water to `now`, from the time it was last
    /// carried to, by midpoint steps of at most [`CARRY_STEP`]. A path is swept
    /// over minutes, and a flow that stretches the patch stretches the boundary
    /// behind the robot too: measured along the path as it was laid, ℓ_i and the
    /// labels fall behind the boundary as it is now, and the cuts are made where
    /// the boundary was. The samples stay where they were taken.
    pub fn carry_paths(&mut self, now: f64, current: &dyn Fn(DVec2, f64) -> DVec2) {
        for point in self.robots.iter_mut().flat_map(|r| r.path.iter_mut()) {
            let span = now - point.carried_to;
            if span <= 0.0 {
                continue;
            }
            let steps = (span / CARRY_STEP).ceil();
            let dt = span / steps;
            for k in 0..steps as usize {
                let t = point.carried_to + k as f64 * dt;
                let mid = point.p + current(point.p, t) * (0.5 * dt);
                point.p += current(mid, t + 0.5 * dt) * dt;
            }
            point.carried_to = now;
        }
    }

    /// Let robots that are quiet for more than `gap` s leave and rejoin the piecewise boundary.
    pub fn with_max_gap(mut self, gap: f64) -> Self {
        self.max_gap = Some(gap);
        self
    }

    /// Whether robot i is out of the piecewise boundary, gone quiet.
    pub fn is_away(&self, robot: usize) -> bool {
        self.robots[robot].away
    }

    /// Observations carry the boundary's measured velocity as ż. After enclosure a cut
    /// then reaches as far as the boundary has moved since the robot passed (before,
    /// the fixed radius keeps the far side of the region from being taken for a crossing).
    pub fn with_measured_zdot(mut self) -> Self {
        self.measured_zdot = true;
        self
    }

    pub fn enclosed_at(&self) -> Option<f64> {
        self.enclosed_at
    }

    /// ℓ_i of a robot (0 before enclosure).
    pub fn length(&self, robot: usize) -> f64 {
        self.robots[robot].length
    }

    /// ℓ_{i+1} as the robot last heard it.
    pub fn successor_length(&self, robot: usize) -> f64 {
        self.robots[robot].successor_length
    }

    /// ℓ = Σ ℓ_i as last summed round the ring.
    pub fn total_length(&self) -> f64 {
        self.total_length
    }

    /// The robot's current path: P_i before enclosure, the cut polyline P'_i after.
    pub fn path(&self, robot: usize) -> impl Iterator<Item = DVec2> + '_ {
        self.robots[robot].path.iter().map(|p| p.p)
    }

    /// When each sample of the last [`CooperativeSampler::step`]'s output has its
    /// label where the estimator is (the requester of the fusion pass uses it only
    /// then); `None` if the label token carrying it was dropped.
    pub fn ready_times(&self) -> &[Option<f64>] {
        &self.ready
    }

    /// One sample period at `now`. Returns the samples that now carry an s, for the
    /// estimator; [`CooperativeSampler::ready_times`] says when each gets there.
    /// With `current`, the water's velocity v(p, t) as the fleet knows it, every
    /// path point is first carried to `now` ([`Self::carry_paths`]).
    pub fn step(
        &mut self,
        now: f64,
        observations: &[Option<Observation>],
        ring: &mut RingNetwork,
        events: &mut Vec<SamplingEvent>,
        current: Option<&dyn Fn(DVec2, f64) -> DVec2>,
    ) -> Vec<(usize, Sample)> {
        self.ready.clear();
        let out = self.step_inner(now, observations, ring, events, current);
        if self.ready.len() != out.len() {
            self.ready.resize(out.len(), Some(now));
        }
        out
    }

    fn step_inner(
        &mut self,
        now: f64,
        observations: &[Option<Observation>],
        ring: &mut RingNetwork,
        events: &mut Vec<SamplingEvent>,
        current: Option<&dyn Fn(DVec2, f64) -> DVec2>,
    ) -> Vec<(usize, Sample)> {
        let members: Vec<usize> = ring.members().to_vec();
        let mut new_points: Vec<usize> = Vec::new();
        let enclosed = self.enclosed_at.is_some();
        let total = if self.unsettled { self.settled_total } else { self.total_length };
        for &i in &members {
            if let Some(obs) = observations[i] {
                let r = &mut self.robots[i];
                if r.stale_piece {
                    // Its fix is back before the old piece ran out: it starts a fresh
                    // path, not a chord from where it was last seen.
                    r.drop_piece();
                }
                // After enclosure the new point gets a provisional s by arc length (last
                // period's ℓ), so that a cut on the newest segment (a predecessor close
                // behind) interpolates a finite s; labelling below replaces it.
                let s = match r.path.back() {
                    Some(prev) if enclosed && total > 0.0 => prev.s + prev.p.distance(obs.p) / total,
                    _ => f64::NAN,
                };
                r.path.push_back(PathPoint::laid(obs.t, obs.p, s, true));
                if r.path.len() > MAX_PATH_POINTS {
                    r.path.pop_front();
                }
                r.latest = Some(obs);
                new_points.push(i);
                ring.send(i, ring.successor(i), FORWARD_BYTES, now);
            }
        }
        if let Some(current) = current {
            self.carry_paths(now, current);
        }
        if members.len() < 2 {
            return self.step_alone(&members, &new_points, events);
        }
        if enclosed {
            self.drop_stale_pieces_on_relink(&members);
            self.mark_quiet_away(now, &members, ring);
        }
        let cuts = self.find_cuts(&members, ring, enclosed);

        if self.enclosed_at.is_none() {
            // The AND token goes once round the ring; the fleet has enclosed the
            // boundary when one that left with every cut made is home, and every cut
            // still is.
            let all_closed = members.iter().all(|&i| self.robots[i].closed);
            let home = circulate(ring, members[0], FLAG_BYTES, now);
            self.flags.push((all_closed, home));
            let came_home = self.flags.iter().any(|&(closed, home)| closed && home.is_some_and(|h| h <= now));
            self.flags.retain(|&(_, home)| home.is_some_and(|h| h > now));
            if !(all_closed && came_home) {
                return Vec::new();
            }
            self.flags.clear();
            let t = members.iter().filter_map(|&i| self.robots[i].latest).map(|o| o.t).fold(0.0, f64::max);
            self.enclosed_at = Some(t);
            events.push(SamplingEvent::Enclosed { t });
            return self.initial_parameterization(now, &members, &cuts, ring);
        }

        // A robot coming back is labelled from the next period on, once the cuts
        // around it (robot 0's, which the leader's label leans on) include it.
        let away_before: Vec<usize> = members.iter().copied().filter(|&i| self.robots[i].away).collect();
        for (i, cut) in &cuts {
            let r = &mut self.robots[*i];
            if r.away && !r.stale_piece {
                // Back once its fresh path reaches its predecessor's line.
                let fresh = r.latest.is_some_and(|o| self.max_gap.is_some_and(|gap| now - o.t <= gap));
                if !(fresh && cut.is_some()) {
                    continue;
                }
                r.away = false;
            }
            if let Some(c) = cut {
                let at = c.interpolate(&r.path);
                r.cut_s = Some(at.s);
                apply_cut(&mut r.path, c);
            } else {
                r.cut_s = None;
            }
            r.length = path_length(&r.path);
        }
        for &i in &members {
            let pred = ring.predecessor(i);
            ring.send(i, pred, BACKWARD_BYTES, now);
            self.robots[pred].successor_length = self.robots[i].length;
        }
        self.total_length = members.iter().map(|&i| self.robots[i].length).sum();
        new_points.retain(|i| !away_before.contains(i));
        // The token starts after the leader.
        let Some(k) = self.leader(&members) else {
            return Vec::new();
        };
        let order: Vec<usize> = members[k + 1..].iter().chain(&members[..=k]).copied().collect();
        if self.max_gap.is_some() && self.unsettled_after_change(&members) {
            // Their provisional s ran on a short ℓ; left on the path, they would hold
            // the next labels up (s never decreases). The leader's ran on the last ℓ
            // before, and carries the origin through.
            for i in new_points.drain(..).filter(|&i| i != members[k]) {
                if let Some(p) = self.robots[i].path.back_mut() {
                    p.s = f64::NAN;
                }
            }
        }
        self.label_from_leader(now, &order, &new_points, ring)
    }

    /// Where in `members` the label token's leader is: the last member that is not
    /// away and whose path carries s, or failing that the last one not away. One
    /// back from away carries none until the token has placed it: made leader, its
    /// s could come only from robot 0's cut, which lies on another returning robot's
    /// unlabelled path, and nothing was labelled again (advected-dye, 4 boats, seed
    /// 8: no estimate from 766 s to the end).
    fn leader(&self, members: &[usize]) -> Option<usize> {
        let last_among = |labelled_only: bool| {
            members.iter().rposition(|&i| {
                let r = &self.robots[i];
                !r.away && (!labelled_only || r.path.back().is_some_and(|p| p.s.is_finite()))
            })
        };
        last_among(true).or_else(|| last_among(false))
    }

    /// After enclosure: members quiet for longer than `max_gap` leave the piecewise
    /// boundary. Their old piece stays in until their predecessor has passed it, so
    /// that the stretch stays covered: dropped at once, it left ℓ a quarter short of
    /// the loop, and no sample was labelled until the predecessor reached the
    /// successor's path (25–40 s of a 3-boat fleet; δ up to 36 %).
    /// The piece is kept only if its successor's path was last cut by its line, so
    /// that the two meet there (after a dropout they need not).
    fn mark_quiet_away(&mut self, now: f64, members: &[usize], ring: &RingNetwork) {
        let Some(gap) = self.max_gap else { return };
        for &i in members {
            let r = &self.robots[i];
            if r.away || r.latest.is_some_and(|o| now - o.t <= gap) {
                continue;
            }
            let keep = self.robots[ring.successor(i)].cut_by == Some(i) && !r.path.is_empty();
            let r = &mut self.robots[i];
            r.away = true;
            r.stale_piece = keep;
            if !keep {
                r.drop_piece();
            }
        }
    }

    /// A stale piece is held between the neighbours the boat had when it went quiet:
    /// once the ring is re-linked (a dropout), its new successor's path never met
    /// its last line, so the pieces are dropped.
    fn drop_stale_pieces_on_relink(&mut self, members: &[usize]) {
        if self.last_layout.as_ref().is_some_and(|(before, _)| before != members) {
            for r in self.robots.iter_mut().filter(|r| r.stale_piece) {
                r.drop_piece();
            }
        }
    }

    /// Each robot's cut of its own path by its predecessor's ż line (the nearest
    /// predecessor that is not away, or away with a stale piece); sets `closed`.
    /// Behind stale pieces, the nearest robot that is not away cuts the path once its
    /// line reaches it: it has passed their ends, and they are dropped.
    fn find_cuts(
        &mut self,
        members: &[usize],
        ring: &RingNetwork,
        enclosed: bool,
    ) -> Vec<(usize, Option<cut::Cut>)> {
        let drifting = self.measured_zdot && enclosed;
        let behind = |robots: &[RobotSampler], i: usize, stop_at_stale: bool| {
            let mut pred = ring.predecessor(i);
            while robots[pred].away && !(stop_at_stale && robots[pred].stale_piece) && pred != i {
                pred = ring.predecessor(pred);
            }
            (pred != i).then_some(pred)
        };
        // Once enclosed, ℓ (the last period's, as the label token carries it) bounds
        // how far a line may reach on a small loop.
        let limit = if enclosed && self.total_length > 0.0 {
            cut::reach_on_a_loop(self.total_length)
        } else {
            f64::INFINITY
        };
        let cut_by_line_of = |robots: &[RobotSampler], i: usize, pred: Option<usize>| {
            pred.and_then(|k| robots[k].latest).and_then(|z| {
                let now = drifting.then_some(z.t);
                find_cut_drifting(&robots[i].path, z.p, z.zdot, self.cut_radius, limit, now)
            })
        };
        let mut cuts = Vec::with_capacity(members.len());
        let mut passed: Vec<usize> = Vec::new();
        for &i in members {
            let pred = behind(&self.robots, i, true);
            let mut cut = cut_by_line_of(&self.robots, i, pred);
            let mut cutter = pred;
            // A stale line stays where it is: the path, cut there once, starts on it.
            let mut closed_by_stale = false;
            if let Some(stale) = pred.filter(|&k| self.robots[k].stale_piece) {
                let live = behind(&self.robots, i, false);
                if let Some(c) = cut_by_line_of(&self.robots, i, live) {
                    cut = Some(c);
                    cutter = live;
                    let mut k = stale;
                    while Some(k) != live {
                        passed.push(k);
                        k = ring.predecessor(k);
                    }
                } else {
                    closed_by_stale = !self.robots[i].path.is_empty();
                }
            }
            self.robots[i].closed = cut.is_some() || closed_by_stale;
            if cut.is_some() {
                self.robots[i].cut_by = cutter;
            }
            cuts.push((i, cut));
        }
        for k in passed {
            self.robots[k].drop_piece();
            if let Some(entry) = cuts.iter_mut().find(|(i, _)| *i == k) {
                entry.1 = None;
            }
        }
        cuts
    }

    /// When a robot's predecessor changes (a dropout, a robot gone quiet or back), its
    /// piece has no cut until the new predecessor reaches it, ℓ falls short of the
    /// loop, and every label after it in the token's order would be off. Whether that
    /// is so now: from such a change until every piece is cut again.
    fn unsettled_after_change(&mut self, members: &[usize]) -> bool {
        let away: Vec<usize> = members.iter().copied().filter(|&i| self.robots[i].away).collect();
        if self.last_layout.as_ref().is_some_and(|(m, a)| m != members || *a != away) {
            self.unsettled = true;
        }
        self.last_layout = Some((members.to_vec(), away));
        if self.unsettled && members.iter().all(|&i| self.robots[i].away || self.robots[i].closed) {
            self.unsettled = false;
        }
        if !self.unsettled {
            self.settled_total = self.total_length;
        }
        self.unsettled
    }

    /// Eq. 5 re-applied every period, anchored at the leader: the last of `members`
    /// (in ring order, the last member that is not away and whose path carries s).
    ///
    /// The leader's own s advances by arc length, Δs = ‖Δz‖/ℓ. A token then goes
    /// round the ring from the leader carrying its s and the running sum of ℓ, so
    /// robot k (k-th after the leader) is placed at s_leader + Σ_{l≤k} ℓ_l / ℓ on the
    /// current piecewise boundary, unwrapped to the lap nearest its own arc-length
    /// prediction. Robots thus agree on s through the geometry of the piecewise
    /// boundary and cannot drift apart; only the common origin moves, slowly.
    fn label_from_leader(
        &mut self,
        now: f64,
        members: &[usize],
        new_points: &[usize],
        ring: &mut RingNetwork,
    ) -> Vec<(usize, Sample)> {
        let total = self.total_length;
        let leader = *members.last().expect("ring has members");
        let mut out = Vec::new();
        if total <= 0.0 {
            return out;
        }
        if new_points.contains(&leader) {
            // Nudge the leader towards the label robot 0 gave the place where the leader now is.
            let gain = LEADER_CONSENSUS_GAIN;
            let first = members[0];
            let place = self.robots[first].cut_s.map(|c| {
                let r = &self.robots[leader].path;
                let n = r.len();
                let predicted = match n {
                    2.. if r[n - 2].s.is_finite() => r[n - 2].s + r[n - 2].p.distance(r[n - 1].p) / total,
                    _ => c,
                };
                predicted + gain * wrap_unit(c - predicted)
            });
            if let Some(sample) = self.advance_by_arc(leader, place) {
                out.push((leader, sample));
                self.ready.push(Some(now));
            }
        }
        let s_leader = self.robots[leader].path.back().map_or(f64::NAN, |p| p.s);
        if !s_leader.is_finite() {
            return out;
        }
        let mut cumulative = 0.0;
        let mut token = Some(now);
        for &i in members.iter().take(members.len() - 1) {
            token = token.and_then(|at| ring.send(ring.predecessor(i), i, LABEL_TOKEN_BYTES, at));
            cumulative += self.robots[i].length;
            if !new_points.contains(&i) {
                continue;
            }
            let place = s_leader + cumulative / total;
            if let Some(sample) = self.advance_by_arc(i, Some(place)) {
                out.push((i, sample));
                self.ready.push(token);
            }
        }
        out
    }

    /// Label the newest path point: by arc length from the previous one, or at `place`
    /// (mod 1) on the lap nearest that arc-length prediction. Never decreasing. A
    /// robot whose previous point has no s takes `place` itself (it is unwrapped);
    /// without one the point stays unlabelled: no sample leaves without a finite s.
    fn advance_by_arc(&mut self, i: usize, place: Option<f64>) -> Option<Sample> {
        let total = self.total_length;
        let r = &mut self.robots[i];
        let n = r.path.len();
        if n == 0 || total <= 0.0 {
            return None;
        }
        let place = place.filter(|p| p.is_finite());
        let s = match (n >= 2).then(|| r.path[n - 2]).filter(|prev| prev.s.is_finite()) {
            Some(prev) => {
                let predicted = prev.s + prev.p.distance(r.path[n - 1].p) / total;
                match place {
                    Some(place) => predicted + wrap_unit(place - predicted),
                    None => predicted,
                }
                .max(prev.s)
            }
            None => place?,
        };
        let last = &mut r.path[n - 1];
        last.s = s;
        Some(Sample { t: last.t, s, p: last.laid })
    }

    /// A lone robot (n = 1, or the last one left) encloses when its path closes on itself.
    fn step_alone(
        &mut self,
        members: &[usize],
        new_points: &[usize],
        events: &mut Vec<SamplingEvent>,
    ) -> Vec<(usize, Sample)> {
        let Some(&i) = members.first() else {
            return Vec::new();
        };
        let r = &mut self.robots[i];
        let Some(z) = r.latest else { return Vec::new() };
        // Look for the crossing only among points at least two cut radii of path
        // behind the robot, so that it does not "cut" its own last steps.
        let mut behind = 0.0;
        let mut keep = r.path.len();
        for k in (1..r.path.len()).rev() {
            behind += r.path[k].p.distance(r.path[k - 1].p);
            if behind > 2.0 * self.cut_radius {
                keep = k;
                break;
            }
        }
        let older: VecDeque<PathPoint> = r.path.iter().take(keep).copied().collect();
        let cut = if keep < r.path.len() && older.len() >= 2 {
            find_cut(&older, z.p, z.zdot, self.cut_radius)
        } else {
            None
        };
        if self.enclosed_at.is_none() {
            let Some(c) = cut else { return Vec::new() };
            self.enclosed_at = Some(z.t);
            events.push(SamplingEvent::Enclosed { t: z.t });
            apply_cut(&mut r.path, &c);
            r.length = path_length(&r.path);
            return self.label_initial(&[i]);
        }
        // The label this place got one lap ago, as the leader's nudge in a fleet.
        let lap_ago = cut.map(|c| c.interpolate(&r.path).s);
        if let Some(c) = cut {
            apply_cut(&mut r.path, &c);
        }
        r.length = path_length(&r.path);
        self.total_length = r.length;
        r.successor_length = r.length;
        if !new_points.contains(&i) {
            return Vec::new();
        }
        let n = r.path.len();
        let place = lap_ago.filter(|_| n >= 2).map(|target| {
            let predicted = r.path[n - 2].s + r.path[n - 2].p.distance(r.path[n - 1].p) / r.length.max(1e-12);
            predicted + LEADER_CONSENSUS_GAIN * wrap_unit(target - predicted)
        });
        self.advance_by_arc(i, place).map(|s| vec![(i, s)]).unwrap_or_default()
    }

    /// Cut every path, collect P'_i at the leader, assign s by eq. 5.
    fn initial_parameterization(
        &mut self,
        now: f64,
        members: &[usize],
        cuts: &[(usize, Option<cut::Cut>)],
        ring: &mut RingNetwork,
    ) -> Vec<(usize, Sample)> {
        for (i, c) in cuts {
            let r = &mut self.robots[*i];
            if let Some(c) = c {
                apply_cut(&mut r.path, c);
            }
            r.length = path_length(&r.path);
        }
        // The leader (last robot) gathers the polylines and shares the offsets.
        let leader = *members.last().expect("ring has members");
        let mut at = leader;
        let mut carried = 0;
        let mut when = Some(now);
        for _ in 0..members.len() {
            let next = ring.predecessor(at);
            carried += self.robots[at].path.len() * POINT_BYTES;
            when = when.and_then(|t| ring.send(at, next, carried, t));
            at = next;
        }
        let shared = when.and_then(|t| circulate(ring, leader, members.len() * SUM_BYTES, t));
        let out = self.label_initial(members);
        self.ready = vec![shared; out.len()];
        out
    }

    /// Eq. 5: s_ij = (Σ_{l<i} ℓ_l + arc length to sample j along P'_i) / ℓ.
    fn label_initial(&mut self, members: &[usize]) -> Vec<(usize, Sample)> {
        let total: f64 = members.iter().map(|&i| self.robots[i].length).sum();
        self.total_length = total;
        let mut offset = 0.0;
        let mut out = Vec::new();
        for (k, &i) in members.iter().enumerate() {
            let succ = members[(k + 1) % members.len()];
            let succ_len = self.robots[succ].length;
            let r = &mut self.robots[i];
            r.successor_length = succ_len;
            let mut arc = 0.0;
            let mut prev: Option<DVec2> = None;
            for pt in r.path.iter_mut() {
                if let Some(q) = prev {
                    arc += q.distance(pt.p);
                }
                prev = Some(pt.p);
                pt.s = if total > 0.0 { (offset + arc) / total } else { 0.0 };
            }
            // Interpolated cut points are not samples.
            for pt in r.path.iter().filter(|pt| pt.observed) {
                out.push((i, Sample { t: pt.t, s: pt.s, p: pt.laid }));
            }
            offset += r.length;
        }
        out.sort_by(|a, b| a.1.t.total_cmp(&b.1.t).then(a.0.cmp(&b.0)));
        out
    }
}

/// A token once round the ring from `start` at `t`: n messages. Returns when it is
/// home, or `None` if a hop dropped it.
fn circulate(ring: &mut RingNetwork, start: usize, bytes: usize, t: f64) -> Option<f64> {
    let mut hops = Vec::with_capacity(ring.len());
    let mut at = start;
    for _ in 0..ring.len() {
        let next = ring.successor(at);
        hops.push((at, next));
        at = next;
    }
    ring.relay(&hops, bytes, t)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pure strain, v = (a x, −a y): a point at (x, y) is at (x eᵃᵗ, y e⁻ᵃᵗ) t seconds on.
    const STRAIN: f64 = 0.02;
    fn strain(p: DVec2, _t: f64) -> DVec2 {
        DVec2::new(STRAIN * p.x, -STRAIN * p.y)
    }

    fn sampler_with_path(points: &[(f64, DVec2)]) -> CooperativeSampler {
        let mut s = CooperativeSampler::new(1, 5.0);
        s.robots[0].path = points.iter().map(|&(t, p)| PathPoint::laid(t, p, f64::NAN, true)).collect();
        s
    }

    #[test]
    fn carried_paths_follow_the_flow_and_keep_where_they_were_laid() {
        let laid =
            [(0.0, DVec2::new(10.0, 5.0)), (7.5, DVec2::new(-4.0, 8.0)), (20.0, DVec2::new(3.0, -6.0))];
        let mut s = sampler_with_path(&laid);
        s.carry_paths(30.0, &strain);
        for (point, &(t, p)) in s.robots[0].path.iter().zip(&laid) {
            let age = 30.0 - t;
            let exact = DVec2::new(p.x * (STRAIN * age).exp(), p.y * (-STRAIN * age).exp());
            // Midpoint steps of at most 1 s: an error of about (a·dt)³/6 of a step's travel.
            assert!(point.p.distance(exact) < 1e-4 * exact.length(), "{:?} against {exact:?}", point.p);
            assert_eq!(point.laid, p);
            assert_eq!(point.carried_to, 30.0);
        }
    }

    #[test]
    fn a_path_carried_late_catches_up_in_the_same_steps() {
        let laid = [(0.0, DVec2::new(10.0, 5.0)), (3.0, DVec2::new(-4.0, 8.0))];
        let (mut at_once, mut every_second) = (sampler_with_path(&laid), sampler_with_path(&laid));
        at_once.carry_paths(12.0, &strain);
        for now in 1..=12 {
            every_second.carry_paths(now as f64, &strain);
        }
        let first = |s: &CooperativeSampler| s.robots[0].path.iter().map(|q| q.p).collect::<Vec<_>>();
        assert_eq!(first(&at_once), first(&every_second));
        // Carrying to a time already reached moves nothing.
        let before = first(&at_once);
        at_once.carry_paths(12.0, &strain);
        assert_eq!(first(&at_once), before);
    }
}
