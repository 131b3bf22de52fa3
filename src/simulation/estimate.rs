//! Stage: estimation. Labelled samples fill each robot's window; at every tick
//! one robot (in turn) asks for the ring-fused fit of Sec. 5.4, which gives the
//! estimate now, its band, and the forecast at the horizon. The last-lap polygon
//! baseline is built from the same windows.
//!
//! The window is the paper's: the latest k samples of the whole fleet, each robot
//! keeping ⌈k / n⌉ of its own. Estimates start as soon as the fused data cover the
//! boundary once. Until every window is full, the time degree is lowered to what
//! the data support: degree N′ needs N′ + 1 laps of the boundary, and for N′ ≥ 1
//! windows N′ / (N + 1) full (a time slope needs time to show). The full model
//! (degree N) takes over once every window is full. The laps still bound it (after
//! dropouts each survivor keeps its ⌈k / n⌉, so the fleet may hold fewer than
//! N + 1 laps), and where its band says the data barely pin it down, the lower
//! degree whose band is narrowest stands in.
//!
//! On a real network ([`crate::comms`]) a fusion pass takes time to come home,
//! and may not. The estimate at a tick is then the fit of the newest pass that has
//! arrived, evaluated at the tick's time, and it carries its age: the time since
//! that pass set off. `[network] fusion_period` starts passes less often than ticks.
//!
//! With `forecast_model = "advect"` the boats' current-meter readings ride the same
//! passes (`estimation::flow`), and the forecast is the estimate carried through
//! the flow they were fitted to.

use crate::comms::RingNetwork;
use crate::estimation::baseline::last_lap_polygon;
use crate::estimation::curve::fourier_curve;
use crate::estimation::dynamics::{CoefficientDynamics, Method};
use crate::estimation::flow::{FlowField, FlowReading, FlowWindow, Frame};
use crate::estimation::fusion::{FleetEstimator, FusedPair};
use crate::estimation::gps_bias::RelativeBias;
use crate::estimation::kalman::{CoefficientFilter, Motion};
use crate::estimation::oscillation::{OscillationLearner, RivalTerms};
use crate::estimation::pass::FusionPass;
use crate::estimation::relabel::Relabel;
use crate::estimation::{CurveFit, Sample};
use crate::geometry::{ArcLengths, DVec2, wrap_loop};
use crate::metrics::delta;
use crate::scenario::{ForecastModel, RelabelTarget, Scenario, TimeBasis, WireFormat};

/// Points at which the band (and the forecast's) is evaluated, drawn and scored.
pub const BAND_POINTS: usize = 160;
/// Least 1 / cond(P) of a pair sent in f32 that is solved (see `solve_pass`).
const F32_MIN_PIVOT_RATIO: f64 = 1e-6;
/// Widest band σ, as a share of the boundary's length, of an estimate that is made.
pub const MAX_BAND_SHARE: f64 = 0.1;
/// Widest band σ, as a share of the boundary's length, at which a full model's fit
/// is kept; above it the narrowest of the lower degrees (healthy runs stay under
/// 0.04; a fit of two robots' 160 samples reached 0.085 at δ 145 %).
const FALLBACK_BAND_SHARE: f64 = 0.04;
/// Points at which a fit's band is probed to choose its degree.
const PROBES: usize = 32;
/// Points of the curves the dynamics model's rolling-origin check compares: it only
/// ranks two methods, so a coarser δ (a third of the cost) does.
const SCORE_POINTS: usize = 64;

/// History the `motion` and `kalman` models learn the motion over, in horizons:
/// ten (300 s at 30 s) take in more than one period of the paper's breathing
/// (209 s); with six, as `dynamics` has, the fit of less than a period wandered.
const MOTION_HISTORY_HORIZONS: usize = 10;
/// Memory of the `kalman` model's constant-velocity filter, in horizons (3 s at
/// 30 s): the fits are smooth from tick to tick, and a longer memory lags the
/// boundary (measured: 0.05–0.1 best, 0.5 worse than persistence).
const FILTER_MEMORY_HORIZONS: f64 = 0.1;

/// Longest stretch, as a share of the window's span, that an old fit's time
/// polynomial is carried past the pass it came from (after an outage, a quadratic
/// carried half a window on is far worse than the boundary held where it was seen).
pub const MAX_EXTRAPOLATION_SHARE: f64 = 0.25;

/// The fit made at one tick, with the curves the metrics score.
pub struct Estimate {
    pub t: f64,
    /// When the curve is evaluated: `t`, or for an old fit at most
    /// [`MAX_EXTRAPOLATION_SHARE`] of the window's span after its pass set off.
    pub at: f64,
    pub fit: CurveFit,
    /// Time degree of the fit: N once every window is full, less before.
    pub degree: usize,
    /// Whether this is the full model (every window full, degree N).
    pub full_model: bool,
    /// γ̂(t, ·) at `[estimator] points` points.
    pub curve: Vec<DVec2>,
    /// γ̂(t, ·) with the band's σ, at up to [`BAND_POINTS`] points.
    pub band: Vec<(DVec2, f64)>,
    /// The forecast for t + horizon, at `[estimator] points` points.
    pub forecast: Vec<DVec2>,
    /// The forecast with its σ, at as many points as `band`.
    pub forecast_band: Vec<(DVec2, f64)>,
    /// Which method made the forecast (the polynomial model always extrapolates).
    pub forecast_method: Method,
    /// The samples' scatter across the curve, m (the band's first term).
    pub scatter: f64,
    /// The forecast curve's Fourier coefficients.
    pub forecast_coefficients: Vec<[f64; 2]>,
    /// What the forecast adds to the band: the recent RMS error of its method,
    /// per coordinate (dynamics model); `None`: the fit's own σ at t + horizon.
    pub forecast_spread: Option<f64>,
    /// Seconds since the fusion pass this fit comes from set off (0 on an ideal network).
    pub age: f64,
    horizon: f64,
}

impl Estimate {
    /// γ̂(t, ·) with the band's σ at `points` points.
    pub fn band(&self, points: usize) -> Vec<(DVec2, f64)> {
        self.fit.curve_with_band(self.at, points, self.scatter)
    }

    /// The forecast for t + horizon at `points` points.
    pub fn forecast(&self, points: usize) -> Vec<DVec2> {
        fourier_curve(self.fit.basis(), &self.forecast_coefficients, points)
    }

    /// The forecast with its σ at `points` points.
    pub fn forecast_band(&self, points: usize) -> Vec<(DVec2, f64)> {
        match self.forecast_spread {
            None => self.fit.curve_with_band(self.at + self.horizon, points, self.scatter),
            Some(spread) => self.widened(&self.band(points), spread),
        }
    }

    /// The forecast at the points of `band`, with the band's σ widened by `spread`.
    fn widened(&self, band: &[(DVec2, f64)], spread: f64) -> Vec<(DVec2, f64)> {
        self.forecast(band.len())
            .into_iter()
            .zip(band)
            .map(|(p, (_, sigma))| (p, sigma.hypot(spread)))
            .collect()
    }
}

/// A fusion pass, and what the fleet knew when it set off.
struct Pass {
    fusion: FusionPass,
    /// Whether every window was full.
    full: bool,
    /// ℓ as the sampler measured it.
    perimeter: f64,
    /// When its requester stops waiting for it.
    gives_up_at: f64,
}

/// A pass that has arrived, and its fit once solved: (fit, degree, normal scatter),
/// or `None` if it could not be solved.
struct Arrived {
    pass: Pass,
    fit: Option<Option<(CurveFit, usize, f64)>>,
}

pub struct EstimationStage {
    estimator: FleetEstimator,
    wire: WireFormat,
    /// s between two fusion passes (0: every tick).
    fusion_period: f64,
    last_pass: Option<f64>,
    in_flight: Vec<Pass>,
    newest: Option<Arrived>,
    /// Passes that a hop dropped.
    lost_passes: u64,
    /// This tick's fit was withheld: the widest σ of its band, m.
    withheld: Option<f64>,
    dynamics: Option<CoefficientDynamics>,
    /// The frequency of the time terms, learned from the fits (`time_basis =
    /// "oscillation"`), and the ω this tick changed them to, if it did.
    oscillation: Option<OscillationLearner>,
    /// The time terms the estimate does not use, once there is an oscillation to try.
    rival: Option<RivalTerms>,
    oscillation_changed: Option<Option<f64>>,
    bias: Option<RelativeBias>,
    /// The ring's labels pulled towards the estimate (`[estimator] relabel`).
    relabel: Option<Relabel>,
    /// Pulled to the full model's arc length while its scatter is at most this, m
    /// (`relabel_to = "arc-length"`); `None`: to its parameter.
    arc_length_below: Option<f64>,
    points: usize,
    horizon: f64,
    /// Samples per lap of the boundary, per metre of it: 1 / (cruise speed × sample period).
    samples_per_metre: f64,
    /// k, the fleet's window.
    window: usize,
    /// The time one robot's window spans, s.
    window_span: f64,
    current: Option<Estimate>,
    baseline: Option<Vec<DVec2>>,
    /// Time degree of the last fit the forecast saw, and whether it was the full model's.
    last_degree: Option<(usize, bool)>,
    /// Whether the learned motion restarts when the fit's degree changes.
    restart_on_degree: bool,
    /// Per robot, its current meter's recent readings (`[sensing] current_noise`),
    /// which the passes fuse into the fitted current.
    flow: Option<Vec<FlowWindow>>,
    /// Whether the forecast carries the estimate through the fitted current (only
    /// with `flow`: the model needs the meters).
    advect: bool,
    /// The last estimate's centre and size, which frame the next pass's flow.
    flow_extent: Option<(DVec2, f64)>,
    /// The current fitted at the last tick to the readings the newest pass brought home.
    fitted_flow: Option<FlowField>,
}

impl EstimationStage {
    /// `horizon_ticks` ticks of `tick_period` seconds make the forecast horizon.
    pub fn new(s: &Scenario, horizon_ticks: usize, tick_period: f64) -> Self {
        let e = &s.estimator;
        let per_robot = (e.window as usize).div_ceil(s.robots());
        let estimator = FleetEstimator::new(
            s.robots(),
            e.fourier as usize,
            e.poly as usize,
            per_robot,
            e.forgetting,
            per_robot as f64 * s.sample_period,
        );
        let dynamics = match e.forecast_model {
            _ if horizon_ticks == 0 => None,
            ForecastModel::Polynomial | ForecastModel::Advect => None,
            ForecastModel::Dynamics => Some(CoefficientDynamics::new(horizon_ticks)),
            ForecastModel::Motion => {
                Some(CoefficientDynamics::new(horizon_ticks).fitted_over(MOTION_HISTORY_HORIZONS, 1))
            }
            ForecastModel::Kalman => {
                let filter =
                    CoefficientFilter::new(Motion::ConstantVelocity, FILTER_MEMORY_HORIZONS, horizon_ticks);
                Some(
                    CoefficientDynamics::with_candidates(horizon_ticks, true, vec![filter])
                        .fitted_over(MOTION_HISTORY_HORIZONS, 1),
                )
            }
        };
        let window_span = per_robot as f64 * s.sample_period;
        let oscillation = (e.time_basis == TimeBasis::Oscillation)
            .then(|| OscillationLearner::new(window_span, tick_period));
        // Oscillating terms extrapolate gracefully, where a quadratic does not: the
        // check may take them (README, "The time terms").
        let dynamics = match dynamics {
            Some(d) if e.time_basis == TimeBasis::Oscillation => Some(d.with_extrapolation()),
            d => d,
        };
        let bias = e.relative_gps_bias.then(|| RelativeBias::new(s.robots(), per_robot));
        let relabel = (e.relabel > 0.0).then(|| Relabel::new(e.relabel));
        Self {
            estimator,
            wire: s.network.wire,
            fusion_period: s.network.fusion_period,
            last_pass: None,
            in_flight: Vec::new(),
            newest: None,
            lost_passes: 0,
            withheld: None,
            dynamics,
            oscillation,
            rival: None,
            oscillation_changed: None,
            bias,
            relabel,
            arc_length_below: e.arc_length_max_scatter.filter(|_| e.relabel_to == RelabelTarget::ArcLength),
            points: e.points as usize,
            horizon: horizon_ticks as f64 * tick_period,
            samples_per_metre: 1.0 / (s.fleet.speed * s.sample_period),
            window_span,
            window: e.window as usize,
            current: None,
            baseline: None,
            last_degree: None,
            restart_on_degree: matches!(e.forecast_model, ForecastModel::Motion | ForecastModel::Kalman),
            advect: e.forecast_model == ForecastModel::Advect,
            flow: s.sensing.current_noise.is_some().then(|| vec![FlowWindow::new(e.flow_window); s.robots()]),
            flow_extent: None,
            fitted_flow: None,
        }
    }

    pub fn ingest(&mut self, labelled: Vec<(usize, Sample)>) {
        // The last tick's estimate, the newest the fleet has, and its arc lengths
        // if the labels go there (`arc_length_below` is set only with `relabel`).
        let estimate = self.current.as_ref();
        let arcs = estimate
            .filter(|e| e.full_model && self.arc_length_below.is_some_and(|most| e.scatter <= most))
            .map(|e| ArcLengths::new(&e.curve));
        let mut prepared = Vec::with_capacity(labelled.len());
        for (robot, sample) in labelled {
            let sample = match &mut self.bias {
                Some(b) => b.correct(robot, sample),
                None => sample,
            };
            let sample = match (&self.relabel, estimate) {
                (Some(r), Some(e)) => r.apply(&e.fit, arcs.as_ref(), sample),
                _ => sample,
            };
            prepared.push((robot, sample));
        }
        if let Some(rival) = &mut self.rival {
            rival.ingest(estimate.map(|e| &e.fit), &prepared);
        }
        for (robot, sample) in prepared {
            self.estimator.add_sample(robot, sample);
        }
    }

    /// A current-meter reading of `robot`'s at `t`, where its fix was `p`; kept
    /// only for the `advect` forecast.
    pub fn ingest_flow(&mut self, robot: usize, t: f64, p: DVec2, v: DVec2) {
        if let Some(windows) = &mut self.flow {
            windows[robot].push(FlowReading { t, p, v });
            windows[robot].prune(t);
        }
    }

    /// Whether every ring member's window is full (true for an empty ring).
    pub fn windows_full(&self, ring: &RingNetwork) -> bool {
        ring.members().iter().all(|&i| self.estimator.window(i).is_full())
    }

    pub fn samples_in_windows(&self, ring: &RingNetwork) -> usize {
        ring.members().iter().map(|&i| self.estimator.window(i).len()).sum()
    }

    /// The tick's polygon baseline, if `due`: once the boundary is enclosed and, like
    /// the paper's comparison, the windows are full (as the tick found them). It reads
    /// only the samples, so it is made before [`Self::update`] and scored while the
    /// estimate is made.
    pub fn update_baseline(&mut self, due: bool, ring: &RingNetwork) {
        self.baseline = None;
        if due && !ring.members().is_empty() {
            let base = last_lap_polygon(self.estimator.samples(ring));
            self.baseline = (base.len() >= 3).then_some(base);
        }
    }

    /// The tick's estimate, once the boundary is enclosed (with length `perimeter`
    /// as the sampler measured it), with `windows_full` as the tick found it. Member
    /// `tick mod n` asks for the fit.
    pub fn update(
        &mut self,
        t: f64,
        tick: usize,
        perimeter: Option<f64>,
        windows_full: bool,
        ring: &mut RingNetwork,
    ) {
        self.current = None;
        self.withheld = None;
        self.oscillation_changed = None;
        let members = ring.members();
        if let (Some(perimeter), false) = (perimeter, members.is_empty()) {
            let requester = members[tick % members.len()];
            if self.pass_due(t) {
                self.start_pass(t, requester, windows_full, perimeter, ring);
            }
            self.current = self.fit(t, ring);
            if let (Some(b), Some(e)) = (&mut self.bias, &self.current) {
                b.update(&e.fit, ring.members());
            }
            // Not the early fits of lowered degree: read at their newest end their
            // motion read as a 230-s period on paper-analytic-boats (419 s), and read
            // where their samples weigh, they let the stretching advected-dye take
            // an oscillation (README, "The time terms").
            let full = self.current.as_ref().filter(|e| e.full_model);
            if let (Some(learner), Some(e)) = (&mut self.oscillation, full) {
                // Read where the samples weigh most, not at the newest end: there
                // the fit extrapolates, and its errors read as motion.
                let leans = self.estimator.weighted_sample_time(ring.members()).unwrap_or(e.at);
                if let Some(proposed) = learner.observe(tick, &e.fit.coefficients_at(leans)) {
                    self.try_oscillation(proposed);
                }
            }
            self.follow_rival(t, ring.members());
        }
        // The flow the newest pass brought home, fitted whether or not this tick's
        // estimate is withheld: the paths are carried by it all the same.
        self.fitted_flow = self.flow.as_ref().and_then(|_| {
            let fused = self.newest.as_ref().and_then(|a| a.pass.fusion.flow.as_ref())?;
            fused.pair.solve(fused.frame)
        });
        if let (Some(_), Some(e)) = (&self.flow, &mut self.current) {
            let b = e.fit.coefficients_at(e.at);
            let centre = DVec2::from(b[0]);
            let scale = e.curve.iter().map(|p| p.distance(centre)).fold(0.0, f64::max).max(1e-6);
            self.flow_extent = Some((centre, scale));
            // The "advect" forecast (which needs the meters); without a fitted flow,
            // the estimate held.
            if self.advect {
                let (coefficients, spread, method) = match &self.fitted_flow {
                    // The readings' scatter about v(p), carried over the horizon.
                    Some(flow) => (
                        flow.carry(e.fit.basis(), &b, e.at, self.horizon),
                        flow.rms * self.horizon,
                        Method::Advection,
                    ),
                    None => (b, 0.0, Method::Persistence),
                };
                e.forecast_coefficients = coefficients;
                e.forecast_spread = Some(spread);
                e.forecast_method = method;
                e.forecast = e.forecast(self.points);
                e.forecast_band = e.widened(&e.band, spread);
            }
        }
        if let Some(d) = &mut self.dynamics {
            // The early fits of lowered degree jump when the degree changes. A full
            // model's brief fallback (see `solve_pass`) fits the same data, and a
            // restart would leave the motion a short history for the next horizons.
            if let Some(e) = &self.current {
                let fallback = self.last_degree.is_some_and(|(_, full)| full) && e.full_model;
                if self.restart_on_degree && !fallback && self.last_degree.is_some_and(|(g, _)| g != e.degree)
                {
                    d.restart();
                }
                self.last_degree = Some((e.degree, e.full_model));
            }
            let b = self.current.as_ref().map(|e| e.fit.coefficients_at(e.at));
            // Forecasts are judged as curves, by δ against the fit at their time.
            let basis = self.estimator.basis();
            let curve = |c: &[[f64; 2]]| fourier_curve(basis, c, SCORE_POINTS);
            let score = |forecast: &[[f64; 2]], fit: &[[f64; 2]]| delta(&curve(fit), &curve(forecast));
            // The fit's own terms carried ahead are tried while they oscillate.
            let horizon = self.horizon;
            let ahead = self
                .current
                .as_ref()
                .filter(|e| e.fit.basis().oscillation.is_some())
                .map(|e| move |u: f64| e.fit.coefficients_at(e.at + u * horizon));
            let forecast = d.observe_with(tick, b.as_deref(), ahead, score);
            if let (Some(e), Some(f)) = (&mut self.current, forecast) {
                e.forecast_coefficients = f.b;
                // Before any score, the band alone.
                let spread = f.spread.unwrap_or(0.0);
                e.forecast_spread = Some(spread);
                e.forecast_method = f.method;
                e.forecast = e.forecast(self.points);
                e.forecast_band = e.widened(&e.band, spread);
            }
        }
    }

    /// The learner's new ω (`None`: it sees no breathing now). An estimate that
    /// oscillates follows it; otherwise the oscillation is the rival's to try.
    fn try_oscillation(&mut self, proposed: Option<f64>) {
        match (self.estimator.basis().oscillation, proposed) {
            (Some(_), Some(omega)) => self.change_time_terms(Some(omega)),
            // The polynomial rival goes on competing with it.
            (Some(_), None) => {}
            (None, Some(_)) => match &mut self.rival {
                Some(rival) => rival.retune(proposed),
                None => self.rival = Some(RivalTerms::new(&self.estimator, proposed)),
            },
            (None, None) => self.rival = None,
        }
    }

    /// Swap the estimate's time terms and the rival's once the rival has predicted
    /// the new samples better, and fit the rival for the next samples.
    fn follow_rival(&mut self, t: f64, members: &[usize]) {
        let Some(rival) = &mut self.rival else { return };
        if rival.wins() {
            let (theirs, ours) = (rival.omega(), self.estimator.basis().oscillation);
            rival.restart(ours);
            self.change_time_terms(theirs);
        }
        if let Some(rival) = &mut self.rival {
            rival.refit(t, members);
        }
    }

    /// The estimate's time terms become `omega`'s: the windows' pairs are rebuilt.
    /// The learned motion goes on: both terms fit the same samples, and the fits
    /// hardly jump (restarting it took `large-fleet`'s forecast from 0.57 to 0.74
    /// of persistence, `paper-analytic`'s from 0.46 to 0.87).
    fn change_time_terms(&mut self, omega: Option<f64>) {
        self.estimator.set_oscillation(omega);
        self.oscillation_changed = Some(omega);
    }

    /// Whether a fusion pass sets off at this tick.
    fn pass_due(&self, t: f64) -> bool {
        // A hair of slack, so that a period of whole ticks survives rounding.
        self.last_pass.is_none_or(|last| t - last >= self.fusion_period - 1e-9)
    }

    /// Set off a fusion pass from `requester`, if the samples cover the loop (a
    /// curve fitted where no sample lies is a guess); otherwise forget older fits too.
    fn start_pass(&mut self, t: f64, requester: usize, full: bool, perimeter: f64, ring: &mut RingNetwork) {
        if !covers_the_loop(self.estimator.samples(ring)) {
            self.newest = None;
            return;
        }
        // One pass per requester at a time, until it gives up on it: behind a dead
        // link, passes would queue up faster than they drain, and the backlog would
        // outlast the outage.
        if self.in_flight.iter().any(|p| p.fusion.requester == requester && t < p.gives_up_at) {
            return;
        }
        self.last_pass = Some(t);
        // The current meters' pairs, in a frame from the last estimate.
        let flow = match (&self.flow, self.flow_extent) {
            (Some(windows), Some((centre, scale))) => {
                let t_scale = windows[requester].span();
                Some((Frame { centre, scale, t_ref: t, t_scale }, windows.as_slice()))
            }
            _ => None,
        };
        let pass = FusionPass::start_with_flow(&mut self.estimator, flow, t, requester, ring, self.wire);
        let gives_up_at = t + ring.model().pass_timeout(ring.len(), pass.message_bytes());
        self.in_flight.push(Pass { fusion: pass, full, perimeter, gives_up_at });
    }

    /// Move the passes on their way up to `t` (and those due at `t`, if `inclusive`),
    /// and keep the newest that has come home.
    pub fn relay(&mut self, t: f64, inclusive: bool, ring: &mut RingNetwork) {
        let flow = self.flow.as_deref().unwrap_or(&[]);
        for p in &mut self.in_flight {
            p.fusion.advance_with_flow(&self.estimator, flow, t, inclusive, ring);
        }
        let mut k = 0;
        while k < self.in_flight.len() {
            let p = &self.in_flight[k];
            if let Some(at) = p.fusion.lost_at() {
                // Only the timeout tells the requester.
                if t >= at.max(p.gives_up_at) {
                    self.lost_passes += 1;
                    self.in_flight.remove(k);
                } else {
                    k += 1;
                }
            } else if p.fusion.home_at().is_some_and(|at| at <= t) {
                let p = self.in_flight.remove(k);
                if self.newest.as_ref().is_none_or(|a| a.pass.fusion.started < p.fusion.started) {
                    self.newest = Some(Arrived { pass: p, fit: None });
                }
            } else {
                k += 1;
            }
        }
    }

    /// The newest pass home by `t`, solved (once) at the degree its data support,
    /// as the estimate at `t`; `None` if there is none or it is not well posed.
    fn fit(&mut self, t: f64, ring: &mut RingNetwork) -> Option<Estimate> {
        self.relay(t, true, ring);
        let arrived = self.newest.as_ref()?;
        let solved = match &arrived.fit {
            Some(solved) => solved.clone(),
            None => self.solve_pass(&arrived.pass, ring),
        };
        let arrived = self.newest.as_mut().expect("checked above");
        arrived.fit = Some(solved.clone());
        let (fit, degree, scatter) = solved?;
        let (full, age) = (arrived.pass.full, t - arrived.pass.fusion.started);
        let perimeter = arrived.pass.perimeter;
        let at = t.min(arrived.pass.fusion.started + MAX_EXTRAPOLATION_SHARE * self.window_span);
        let mut e = Estimate {
            t,
            at,
            degree,
            full_model: full,
            curve: fit.curve(at, self.points),
            band: Vec::new(),
            forecast: Vec::new(),
            forecast_band: Vec::new(),
            forecast_method: Method::Polynomial,
            scatter,
            forecast_coefficients: fit.coefficients_at(at + self.horizon),
            forecast_spread: None,
            age,
            horizon: self.horizon,
            fit,
        };
        // The dynamics model, when it runs (a horizon of a tick or more), replaces
        // the forecast in `update`.
        let band_points = BAND_POINTS.min(self.points);
        e.band = e.band(band_points);
        // A band wider than a tenth of the boundary's length says the data leave the
        // curve undetermined somewhere (after faults, few robots, lost labels): no
        // estimate, rather than a wild one. Healthy runs stay under 0.04.
        let widest = e.band.iter().map(|b| b.1).fold(0.0, f64::max);
        if widest > MAX_BAND_SHARE * perimeter {
            self.withheld = Some(widest);
            return None;
        }
        if self.dynamics.is_none() {
            e.forecast = e.forecast(self.points);
            e.forecast_band = e.forecast_band(band_points);
        }
        Some(e)
    }

    /// A pass's fit at the degree its data support: (fit, degree, normal scatter).
    fn solve_pass(&self, pass: &Pass, ring: &RingNetwork) -> Option<(CurveFit, usize, f64)> {
        let pair = &pass.fusion.sum;
        let n = pair.basis.poly;
        // Rounded to f32 on the way, P carries about 6e-8 of relative error, which a
        // condition number of 1e6 turns into a curve that is anything (δ of 10⁴ % was
        // seen with two robots left); and the residual, Σ|y|² − tr(Cᵀq), loses all its
        // digits, so the band would not show it.
        if self.wire == WireFormat::F32 && pair.info.pivot_ratio() < F32_MIN_PIVOT_RATIO {
            return None;
        }
        // Laps of the boundary the fused samples cover: degree N′ needs N′ + 1 of them,
        // full windows or not (two robots left with their share of the window can hold
        // fewer than N + 1).
        let count = pair.info.count as f64;
        let laps = count / (self.samples_per_metre * pass.perimeter);
        let measured = pass.perimeter > 0.0;
        if pass.full && !(measured && laps < (n + 1) as f64) {
            let fit = self.estimator.solve(pair, n).ok()?;
            let scatter = fit.normal_scatter_with_terms(self.estimator.samples_with_terms(ring));
            // Enough laps can still leave degree N barely pinned down (few robots, each
            // on its own stretch of time): then the degree whose band is narrowest.
            let widest =
                fit.band_sigmas(pass.fusion.started, PROBES, scatter).into_iter().fold(0.0, f64::max);
            if widest > FALLBACK_BAND_SHARE * pass.perimeter {
                return self.narrowest_fit(pass.fusion.started, pair, n, ring, Some((fit, scatter)));
            }
            return Some((fit, n, scatter));
        }
        if !measured {
            return None;
        }
        // Before the windows are full, also the share of the window they fill.
        let by_time =
            if pass.full { n } else { ((n + 1) as f64 * count / self.window as f64).floor() as usize };
        let highest = (laps.floor() as usize).checked_sub(1)?.min(by_time).min(n);
        self.narrowest_fit(pass.fusion.started, pair, highest, ring, None)
    }

    /// Passes dropped on the way.
    pub fn lost_passes(&self) -> u64 {
        self.lost_passes
    }

    /// If this tick's fit was withheld for its band, the band's widest σ, m.
    pub fn withheld(&self) -> Option<f64> {
        self.withheld
    }

    /// The ω, rad/s, this tick oscillated the time terms at (`Some(None)`: back to
    /// the polynomial), if it changed them.
    pub fn oscillation_changed(&self) -> Option<Option<f64>> {
        self.oscillation_changed
    }

    /// The ω the time terms oscillate at now, rad/s.
    pub fn oscillation(&self) -> Option<f64> {
        self.estimator.basis().oscillation
    }

    /// Of the degrees 0..=`highest`, the fit whose band at t is narrowest on average:
    /// a lower degree leaves more scatter, a higher one a slope the few data cannot
    /// pin down. `known` is the fit of degree `highest` and its scatter, where the
    /// caller has made them. Returns (fit, degree, normal scatter).
    fn narrowest_fit(
        &self,
        t: f64,
        pair: &FusedPair,
        highest: usize,
        ring: &RingNetwork,
        mut known: Option<(CurveFit, f64)>,
    ) -> Option<(CurveFit, usize, f64)> {
        let mut narrowest: Option<(f64, CurveFit, usize, f64)> = None;
        for d in 0..=highest {
            let made = if d == highest { known.take() } else { None };
            let (fit, scatter) = match made {
                Some(made) => made,
                None => {
                    let Ok(fit) = self.estimator.solve(pair, d) else { continue };
                    let scatter = fit.normal_scatter_with_terms(self.estimator.samples_with_terms(ring));
                    (fit, scatter)
                }
            };
            let width: f64 = fit.band_sigmas(t, PROBES, scatter).into_iter().sum();
            // The first of equal widths, as `min_by` would keep.
            if narrowest.as_ref().is_none_or(|n| width.total_cmp(&n.0).is_lt()) {
                narrowest = Some((width, fit, d, scatter));
            }
        }
        narrowest.map(|(_, fit, d, scatter)| (fit, d, scatter))
    }

    /// This tick's estimate, if one was made.
    pub fn current(&self) -> Option<&Estimate> {
        self.current.as_ref()
    }

    /// The water's flow as the fleet last fitted it (where the boats have current meters).
    pub fn fitted_flow(&self) -> Option<&FlowField> {
        self.fitted_flow.as_ref()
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

/// Parts of the loop, in s, each of which must hold a sample before a fit is made.
const COVERAGE_BINS: usize = 32;

/// Whether the samples' s (mod 1) fall in every one of [`COVERAGE_BINS`] equal parts
/// of the loop. A fleet that has enclosed the boundary but still bunches on part of
/// it (started on half the loop, with short windows) leaves gaps the Fourier series
/// would fill with anything.
fn covers_the_loop<'a>(samples: impl IntoIterator<Item = &'a Sample>) -> bool {
    let mut seen = [false; COVERAGE_BINS];
    for s in samples {
        let bin = (wrap_loop(s.s) * COVERAGE_BINS as f64) as usize;
        seen[bin.min(COVERAGE_BINS - 1)] = true;
    }
    seen.iter().all(|&b| b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coverage_needs_every_part_of_the_loop() {
        let at = |s: f64| Sample { t: 0.0, s, p: DVec2::ZERO };
        let all: Vec<Sample> = (0..64).map(|k| at(3.0 + k as f64 / 64.0)).collect();
        assert!(covers_the_loop(&all));
        let half: Vec<Sample> = (0..64).map(|k| at(k as f64 / 128.0)).collect();
        assert!(!covers_the_loop(&half));
        let one_gap: Vec<Sample> =
            all.iter().filter(|s| !(0.5..0.53).contains(&s.s.rem_euclid(1.0))).copied().collect();
        assert!(!covers_the_loop(&one_gap));
    }
}
