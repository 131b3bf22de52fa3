//! Stage: estimation. Labelled samples fill each robot's window; at every tick
//! one robot (in turn) asks for the ring-fused fit of Sec. 5.4, which gives the
//! estimate now and the forecast at the horizon. The last-lap polygon baseline is
//! built from the same windows.

use crate::comms::RingNetwork;
use crate::estimation::baseline::last_lap_polygon;
use crate::estimation::fusion::FleetEstimator;
use crate::estimation::{CurveFit, Sample};
use crate::geometry::DVec2;
use crate::scenario::Scenario;

/// The fit made at one tick, with the curves the metrics score.
pub struct Estimate {
    pub t: f64,
    pub fit: CurveFit,
    /// γ̂(t, ·) at `[estimator] points` points.
    pub curve: Vec<DVec2>,
    /// γ̂(t + horizon, ·) at as many points.
    pub forecast: Vec<DVec2>,
}

pub struct EstimationStage {
    estimator: FleetEstimator,
    points: usize,
    horizon: f64,
    current: Option<Estimate>,
    baseline: Option<Vec<DVec2>>,
}

impl EstimationStage {
    /// `horizon`: the forecast horizon in seconds, a whole number of ticks.
    pub fn new(s: &Scenario, horizon: f64) -> Self {
        let e = &s.estimator;
        let window = e.window as usize;
        let estimator = FleetEstimator::new(
            s.robots(),
            e.fourier as usize,
            e.poly as usize,
            window,
            e.forgetting,
            window as f64 * s.sample_period,
        );
        Self { estimator, points: e.points as usize, horizon, current: None, baseline: None }
    }

    pub fn ingest(&mut self, labelled: Vec<(usize, Sample)>) {
        for (robot, sample) in labelled {
            self.estimator.add_sample(robot, sample);
        }
    }

    /// Whether every ring member's window is full (true for an empty ring).
    pub fn windows_full(&self, ring: &RingNetwork) -> bool {
        ring.members().iter().all(|&i| self.estimator.window(i).is_full())
    }

    pub fn samples_in_windows(&self, ring: &RingNetwork) -> usize {
        ring.members().iter().map(|&i| self.estimator.window(i).len()).sum()
    }

    /// The tick's estimate and baseline. They exist once the boundary is enclosed
    /// and every window is full: before that the time polynomial is fitted to too
    /// short a history and extrapolates wildly. Member `tick mod n` asks for the fit.
    pub fn update(&mut self, t: f64, tick: usize, enclosed: bool, ring: &mut RingNetwork) {
        self.current = None;
        self.baseline = None;
        let members = ring.members();
        if !enclosed || members.is_empty() || !self.windows_full(ring) {
            return;
        }
        let requester = members[tick % members.len()];
        if let Ok(fit) = self.estimator.estimate(t, requester, ring) {
            let curve = fit.curve(t, self.points);
            let forecast = fit.curve(t + self.horizon, self.points);
            self.current = Some(Estimate { t, fit, curve, forecast });
        }
        let base = last_lap_polygon(self.estimator.samples(ring));
        if base.len() >= 3 {
            self.baseline = Some(base);
        }
    }

    /// This tick's estimate, if one was made.
    pub fn current(&self) -> Option<&Estimate> {
        self.current.as_ref()
    }

    pub fn baseline(&self) -> Option<&[DVec2]> {
        self.baseline.as_deref()
    }

    pub fn horizon(&self) -> f64 {
        self.horizon
    }

    pub fn estimator(&self) -> &FleetEstimator {
        &self.estimator
    }
}
