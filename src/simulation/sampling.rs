//! Stage: samples and the ring protocol. Every `sample_period`, each boat on the
//! edge offers its fix and ż; the cooperative sampler (Secs. 3 and 4) cuts the
//! paths, encloses the boundary and labels samples with s over the ring.

use std::collections::VecDeque;

use super::event::Event;
use super::fleet::Fleet;
use super::health::CurrentWatch;
use super::sensing::SensingStage;
use crate::comms::RingNetwork;
use crate::estimation::Sample;
use crate::estimation::flow::FlowField;
use crate::field::BoundaryField;
use crate::geometry::DVec2;
use crate::sampling::{CooperativeSampler, Observation, SamplingEvent};
use crate::scenario::{BoundaryVelocity, LabelSource, SamplingMode, Scenario};

/// Sample periods a robot may miss before it leaves the piecewise boundary (see
/// `CooperativeSampler::with_max_gap`).
const MAX_MISSED_PERIODS: f64 = 4.0;
/// The same for crossing samples, which come as the zig-zag brings them: every
/// 1.15 s at the median on the shipped physics scenarios, 99 % within 1.3 s, the
/// longest 9.9 s (advected-dye). A boat quiet for longer has lost its fix.
const MAX_MISSED_CROSSING_PERIODS: f64 = 15.0;

pub struct SamplingStage {
    /// The ring's protocol on the paths as laid: enclosure, cuts, ℓ_i (which the
    /// spacing law and its metrics read) and, unless `labeller` is set, the labels.
    sampler: CooperativeSampler,
    /// With `[sampling] labels = "carried"`, the same protocol run on the paths as
    /// the fitted current carries them: the samples take its labels. It starts as
    /// a copy of `sampler` once the fleet has fitted a current. The spacing
    /// stays on the laid paths: steered by the carried ℓ_i, which grow as the patch
    /// stretches, the boats lost their spacing on the long runs (advected-dye to
    /// 900 s with a 600-sample window, seeds 0–4: δ mean 11.7 %, against 6.2 %).
    labeller: Option<CooperativeSampler>,
    carried_labels: bool,
    /// How strong the current carrying the labeller's paths was.
    current_watch: CurrentWatch,
    zdot_mode: BoundaryVelocity,
    mode: SamplingMode,
    last_fix: Vec<Option<(f64, DVec2)>>,
    /// Each boat's true position at its recent samples, for drawing.
    trails: Vec<VecDeque<DVec2>>,
    trail_len: usize,
    /// Samples labelled so far.
    labelled: usize,
    /// Samples offered in the periods after the enclosure, and how many of them got an s.
    due_after_enclosure: usize,
    labelled_after_enclosure: usize,
    /// Labelled samples whose label token is still on its way: (ready at, robot, sample).
    in_transit: VecDeque<(f64, usize, Sample)>,
    /// Samples lost with their label token.
    lost_labels: usize,
}

impl SamplingStage {
    pub fn new(s: &Scenario) -> Self {
        let n = s.robots();
        let cut_radius =
            4.0 * s.fleet.speed * s.sample_period + 3.0 * (s.sensing.gps_noise + s.sensing.gps_bias);
        let sampler = match s.boundary_velocity() {
            BoundaryVelocity::Measured => CooperativeSampler::new(n, cut_radius).with_measured_zdot(),
            BoundaryVelocity::Perpendicular => CooperativeSampler::new(n, cut_radius),
        };
        // On the clock a robot misses periods only when its fix is gone; crossings come
        // as the zig-zag brings them, so only a longer silence is a lost fix. A quiet
        // boat left in, its stale path joined to its next fix by a chord across the
        // boundary, threw the labels off (δ up to 163 % after a 60-s outage).
        let missed = match s.sampling.mode {
            SamplingMode::Clock => MAX_MISSED_PERIODS,
            SamplingMode::Crossings => MAX_MISSED_CROSSING_PERIODS,
        };
        let sampler = sampler.with_max_gap(missed * s.sample_period);
        Self {
            labeller: None,
            carried_labels: s.sampling.labels == LabelSource::Carried,
            current_watch: CurrentWatch::default(),
            sampler,
            zdot_mode: s.boundary_velocity(),
            mode: s.sampling.mode,
            last_fix: vec![None; n],
            trails: vec![VecDeque::new(); n],
            trail_len: ((s.recording.trail / s.sample_period).ceil() as usize).max(2),
            labelled: 0,
            due_after_enclosure: 0,
            labelled_after_enclosure: 0,
            in_transit: VecDeque::new(),
            lost_labels: 0,
        }
    }

    /// One sample period at `t`. Returns (robot, sample) for every sample that now
    /// carries an s and whose label has reached the estimator (at once on the ideal
    /// network; a robot's samples arrive in the order they were taken). `current`
    /// is the fleet's latest fit of the water's flow, which carries the labeller's
    /// paths.
    // The stage reads the simulation's parts it needs, each passed as itself.
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        t: f64,
        sensing: &SensingStage,
        fleet: &Fleet,
        field: &dyn BoundaryField,
        ring: &mut RingNetwork,
        active: &[bool],
        events: &mut Vec<Event>,
        current: Option<&FlowField>,
    ) -> Vec<(usize, Sample)> {
        let n = self.last_fix.len();
        let mut obs: Vec<Option<Observation>> = vec![None; n];
        for i in (0..n).filter(|&i| active[i] && sensing.on_edge(i, t)) {
            let Some((ts, p)) = self.offered(i, t, sensing) else {
                continue;
            };
            let zdot = self.zdot(i, ts, p, fleet, field);
            self.last_fix[i] = Some((ts, p));
            obs[i] = Some(Observation { t: ts, p, zdot });
            self.trails[i].push_back(fleet.state(i).position);
            if self.trails[i].len() > self.trail_len {
                self.trails[i].pop_front();
            }
        }
        let mut sampling_events = Vec::new();
        let was_enclosed = self.sampler.enclosed_at().is_some();
        if self.carried_labels && self.labeller.is_none() && current.is_some() {
            self.labeller = Some(self.sampler.clone());
        }
        let mut labelled = self.sampler.step(t, &obs, ring, &mut sampling_events, None);
        if let Some(labeller) = &mut self.labeller {
            // Its exchanges go over the ring too: the sampling protocol's messages
            // counted twice, a few hundred bytes a second against the fusion's tens
            // of kilobytes.
            labelled = match current {
                Some(f) => {
                    let (sum, fixes) = obs
                        .iter()
                        .flatten()
                        .fold((0.0, 0), |(sum, k), o| (sum + f.at_time(o.p, t).length(), k + 1));
                    if fixes > 0 {
                        self.current_watch.observe(sum / fixes as f64, f.uncertainty());
                    }
                    labeller.step(t, &obs, ring, &mut Vec::new(), Some(&|p, t| f.at_time(p, t)))
                }
                None => labeller.step(t, &obs, ring, &mut Vec::new(), None),
            };
        }
        if was_enclosed {
            // Counted when they get their s, not when the token delivers it: the share
            // is of this period's samples.
            self.due_after_enclosure += ring.members().iter().filter(|&&i| obs[i].is_some()).count();
            self.labelled_after_enclosure += labelled.len();
        }
        let labelled = self.deliver(t, labelled);
        self.labelled += labelled.len();
        for e in sampling_events {
            let SamplingEvent::Enclosed { t: te } = e;
            events.push(Event::info(
                t,
                format!("boundary enclosed at t = {te:.1} s; curve parameterized (eq. 5)"),
            ));
        }
        labelled
    }

    /// Of the samples labelled now and those still in transit, the ones whose
    /// label has arrived by `t`, each robot's in order.
    fn deliver(&mut self, t: f64, labelled: Vec<(usize, Sample)>) -> Vec<(usize, Sample)> {
        let ready = self.labeller.as_ref().unwrap_or(&self.sampler).ready_times();
        if self.in_transit.is_empty() && ready.iter().all(|r| *r == Some(t)) {
            return labelled;
        }
        for ((robot, sample), at) in labelled.into_iter().zip(ready) {
            match at {
                Some(at) => self.in_transit.push_back((*at, robot, sample)),
                None => self.lost_labels += 1,
            }
        }
        let mut waiting = vec![false; self.last_fix.len()];
        let mut out = Vec::new();
        self.in_transit.retain(|&(at, robot, sample)| {
            if at <= t && !waiting[robot] {
                out.push((robot, sample));
                false
            } else {
                waiting[robot] = true;
                true
            }
        });
        out
    }

    /// Samples lost so far with their label token.
    pub fn lost_labels(&self) -> usize {
        self.lost_labels
    }

    /// What robot i offers this period, (time, position): its fix on the clock, or
    /// its newest crossing if that is newer than the last one offered.
    fn offered(&self, i: usize, t: f64, sensing: &SensingStage) -> Option<(f64, DVec2)> {
        match self.mode {
            SamplingMode::Clock => sensing.reading(i)?.fix.map(|f| (t, f)),
            SamplingMode::Crossings => {
                let c = sensing.crossing(i)?;
                let fresh = self.last_fix[i].is_none_or(|(t0, _)| c.t > t0);
                fresh.then_some((c.t, c.p))
            }
        }
    }

    /// ż at a fix: the field's, or the perpendicular of the boat's own track (Sec. 2.3).
    fn zdot(&self, i: usize, t: f64, fix: DVec2, fleet: &Fleet, field: &dyn BoundaryField) -> DVec2 {
        match self.zdot_mode {
            BoundaryVelocity::Measured => field.normal_velocity(fix, t),
            BoundaryVelocity::Perpendicular => {
                let v = match self.last_fix[i] {
                    Some((t0, p0)) if t > t0 => (fix - p0) / (t - t0),
                    _ => {
                        let h = fleet.state(i).heading;
                        DVec2::new(h.cos(), h.sin())
                    }
                };
                DVec2::new(v.y, -v.x)
            }
        }
    }

    pub fn sampler(&self) -> &CooperativeSampler {
        &self.sampler
    }

    pub fn labeller(&self) -> Option<&CooperativeSampler> {
        self.labeller.as_ref()
    }

    /// With carried labels: (share of periods the current was weak, its mean speed
    /// and uncertainty), see [`CurrentWatch`].
    pub fn weak_current(&self) -> Option<(f64, f64, f64)> {
        self.current_watch.weak()
    }

    pub fn trail(&self, i: usize) -> impl Iterator<Item = DVec2> + '_ {
        self.trails[i].iter().copied()
    }

    pub fn labelled(&self) -> usize {
        self.labelled
    }

    /// (samples due, samples labelled) in the periods after the enclosure: every
    /// observation a ring member offers then should get its s in the same period.
    pub fn after_enclosure(&self) -> (usize, usize) {
        (self.due_after_enclosure, self.labelled_after_enclosure)
    }
}
