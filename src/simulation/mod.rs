//! A run as a stepping [`Simulation`]: the scenario's field, fleet, sensors,
//! sampler, ring and estimator, advanced one physics step at a time by stages
//! that run in the order data flows. Control and physics move the fleet to the
//! next time; then the stages that look at the world run there:
//!
//! ```text
//! control → physics → faults → sensing → sampling (+ ring) → sample truth → estimation → metrics
//! ```
//!
//! Each stage is a type of its own (`faults`, `sensing`, `sampling`,
//! `sample_truth`, `control`, `physics`, `estimate`, `measure`) that mutates only its own state and what is
//! passed to it. Estimation and metrics run at the recording rate ("ticks"); see
//! [`clock`]. What the metrics can score before the tick's estimate exists (the
//! truth, and the forecast made a horizon ago) they score on the other core while
//! the estimate is made. Observers ([`Observer`]) watch events, ticks and steps; the
//! Rerun recording, the per-tick history and the progress bar in `runner` are
//! three of them, and `runner::run` is the short loop the command line uses.
//!
//! After [`Simulation::step`] every view is of one instant, [`Simulation::time`]:
//! the boats have moved there, sensed there, and (on a tick) been scored there.

pub mod clock;
mod control;
mod error;
mod estimate;
mod event;
mod faults;
pub mod fleet;
pub mod health;
mod measure;
mod physics;
mod sample_truth;
mod sampling;
mod sensing;
mod setup;
pub mod summary;
pub mod timing;

use std::time::Instant;

use crate::boats::BoatState;
use crate::boats::hull::BoatParams;
use crate::boats::sensing::Reading;
use crate::comms::{LinkModel, RingNetwork};
use crate::control::avoidance::Avoidance;
use crate::control::spacing::SpacingLaw;
use crate::estimation::Sample;
use crate::field::{self, BoundaryField};
use crate::geometry::{ArcLengths, DVec2};
use crate::metrics::distribution_errors;
use crate::sampling::CooperativeSampler;
use crate::scenario::{LostBoat, Mode, Scenario};
use clock::Clock;
use control::ControlStage;
use estimate::EstimationStage;
use faults::FaultSchedule;
use fleet::Fleet;
use health::{Health, SpacingChange, SpacingWatch};
use measure::{MetricsStage, TickInput};
use sample_truth::SampleTruthStage;
use sampling::SamplingStage;
use sensing::SensingStage;

pub use error::RunError;
pub use estimate::Estimate;
pub use event::Event;
pub use measure::{MetricRow, RunStats, TickState};
pub use summary::Summary;
pub use timing::{Stage, StageTimes};

/// The result of a run.
pub struct RunOutput {
    pub summary: Summary,
    /// Every tick's metrics, with an observer that keeps them (`runner::HistoryObserver`).
    pub history: Vec<MetricRow>,
    pub events: Vec<Event>,
    /// The samples in the ring's windows when the run ended (the final dataset).
    pub final_samples: Vec<Sample>,
    /// Advice about the scenario (e.g. a window too short for its time polynomial),
    /// then the run's own (labelling that stalled, an enclosure with no estimate after).
    pub warnings: Vec<String>,
    /// Wall time per stage, the observers' closing (the recording's last write) included.
    pub stage_times: StageTimes,
}

/// Called by the simulation as it runs. Every method has a default that does nothing.
///
/// Order within one step: `on_event` for each new event, `on_tick` if the step
/// was a tick (estimation and metrics ran), then `on_step`.
pub trait Observer: Send {
    fn on_event(&mut self, _sim: &Simulation, _event: &Event) -> Result<(), RunError> {
        Ok(())
    }

    /// After the metrics of a tick; [`Simulation::last_row`] and
    /// [`Simulation::last_tick`] hold them.
    fn on_tick(&mut self, _sim: &Simulation) -> Result<(), RunError> {
        Ok(())
    }

    fn on_step(&mut self, _sim: &Simulation) -> Result<(), RunError> {
        Ok(())
    }

    /// The run is over (finished, stopped, or failed); add to its output if useful.
    fn on_finish(&mut self, _sim: &Simulation, _output: &mut RunOutput) -> Result<(), RunError> {
        Ok(())
    }
}

/// One scenario, run step by step.
///
/// ```no_run
/// use boundary_fleet::scenario::Scenario;
/// use boundary_fleet::simulation::Simulation;
///
/// let scenario = Scenario::load("scenarios/paper-analytic.toml".as_ref())?;
/// let mut sim = Simulation::new(&scenario)?;
/// while !sim.is_finished() {
///     sim.advance(10.0)?;
///     println!("t = {:.0} s, δ = {:?}", sim.time(), sim.last_row().and_then(|r| r.delta));
/// }
/// let out = sim.finish()?;
/// println!("δ mean {:?}", out.summary.delta.mean);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Simulation {
    scenario: Scenario,
    clock: Clock,
    /// The step last observed (sensed, sampled, maybe ticked).
    step: usize,
    started: bool,
    finished: bool,
    stopped_early: bool,
    ticks: usize,
    field: Box<dyn BoundaryField>,
    fleet: Fleet,
    active: Vec<bool>,
    ring: RingNetwork,
    faults: FaultSchedule,
    sensing: SensingStage,
    sampling: SamplingStage,
    sample_truth: SampleTruthStage,
    control: ControlStage,
    estimation: EstimationStage,
    metrics: MetricsStage,
    tick_state: Option<TickState>,
    /// The true boundary at a step, made once for the stages that read it there (the
    /// physics stage builds it for kinematic robots; a recorded field's blend of two
    /// frames costs a millisecond).
    next_boundary: Option<(usize, Vec<DVec2>)>,
    /// Ring messages resent, as far as events have reported them.
    resent_reported: u64,
    /// Whether estimates are being withheld (their band too wide), as events have reported.
    withholding: bool,
    spacing: SpacingWatch,
    events: Vec<Event>,
    warnings: Vec<String>,
    start_poses: Vec<(DVec2, f64)>,
    observers: Vec<Box<dyn Observer>>,
    wall: Instant,
    times: StageTimes,
}

impl Simulation {
    /// Build the run a scenario describes. The scenario is validated again (it may
    /// have been edited since it was loaded), and so is the hull its `[boat]` makes.
    pub fn new(s: &Scenario) -> Result<Self, RunError> {
        let wall = Instant::now();
        s.validate().map_err(|e| e.with_file(&s.source))?;
        let n = s.robots();
        let mut field = field::from_scenario(s)?;
        field.advance_to(0.0);
        let boundary = field.polygon(0.0);
        setup::check_density(s, &boundary)?;
        let warnings = setup::warnings(s, &boundary);
        let poses = setup::start_poses(s, &boundary);
        let hull = match (s.fleet.mode, &s.boat.preset) {
            (Mode::Kinematic, None) => None,
            _ => Some(BoatParams::from_config(&s.boat).map_err(|e| e.within("boat").with_file(&s.source))?),
        };
        let fleet = match (s.fleet.mode, hull) {
            (Mode::Physics, Some(params)) => {
                setup::check_cruise_speed(s, &params)?;
                Fleet::physics(params, &poses, s.dt).map_err(|e| e.within("boat").with_file(&s.source))?
            }
            _ => Fleet::kinematic(&poses.iter().map(|p| p.0).collect::<Vec<_>>(), &boundary),
        };
        let speed = s.fleet.speed;
        let law = SpacingLaw {
            cruise: speed,
            gain: s.fleet.gain,
            min_speed: s.fleet.speed_limits[0] * speed,
            max_speed: match fleet.params() {
                Some(p) => (s.fleet.speed_limits[1] * speed).min(p.top_speed()),
                None => s.fleet.speed_limits[1] * speed,
            },
        };
        let avoidance =
            fleet.params().map_or(Avoidance::OFF, |p| Avoidance::new(p.avoid_distance, p.turn_rate));
        // A physics boat that has not crossed the edge for half a turning circle is off it.
        let max_crossing_gap = fleet.params().map(|p| std::f64::consts::PI / p.turn_rate);
        let clock = Clock::new(s);
        let forecast_ticks = (s.estimator.forecast / clock.tick_period()).round() as usize;
        Ok(Self {
            scenario: s.clone(),
            step: 0,
            started: false,
            finished: false,
            stopped_early: false,
            ticks: 0,
            field,
            fleet,
            active: vec![true; n],
            ring: RingNetwork::new(n, LinkModel::from_scenario(s), s.seed ^ 0x5EED_F0A1),
            faults: FaultSchedule::new(s),
            sensing: SensingStage::new(s, max_crossing_gap),
            sampling: SamplingStage::new(s),
            sample_truth: SampleTruthStage::new(s.sampling.labels, s.sample_period),
            control: ControlStage::new(law, avoidance, n),
            estimation: EstimationStage::new(s, forecast_ticks, clock.tick_period()),
            metrics: MetricsStage::new(forecast_ticks),
            tick_state: None,
            next_boundary: None,
            resent_reported: 0,
            withholding: false,
            spacing: SpacingWatch::default(),
            events: Vec::new(),
            warnings,
            start_poses: poses,
            observers: Vec::new(),
            wall,
            times: StageTimes::default(),
            clock,
        })
    }

    /// Watch the run from now on.
    pub fn add_observer(&mut self, observer: Box<dyn Observer>) {
        self.observers.push(observer);
    }

    /// Advance one physics step (the first call also observes t = 0).
    pub fn step(&mut self) -> Result<(), RunError> {
        if self.finished {
            return Ok(());
        }
        if !self.started {
            self.started = true;
            self.observe(self.events.len())?;
        }
        if self.step < self.clock.total_steps {
            let t = self.time();
            // The control stage's events (a boat giving way) go out with the next observation's.
            let first_event = self.events.len();
            let start = Instant::now();
            self.control.command(t, &mut self.fleet, &self.sensing, &self.active, &mut self.events);
            let start = self.times.charge(Stage::Control, start);
            let boundary = physics::advance(
                t,
                self.clock.time_of(self.step + 1),
                self.clock.dt,
                &mut self.fleet,
                self.field.as_mut(),
                &self.faults,
                self.control.speeds(),
                &self.active,
            );
            self.times.charge(Stage::Physics, start);
            self.step += 1;
            self.next_boundary = boundary.map(|b| (self.step, b));
            self.observe(first_event)?;
        }
        self.finished = self.step == self.clock.total_steps;
        let start = Instant::now();
        let notified = self.notify(|o, sim| o.on_step(sim));
        self.times.charge(Stage::Observers, start);
        notified
    }

    /// Run whole steps for `seconds` of simulated time, or to the end. They run on
    /// one of rayon's workers, as [`crate::runner::run`]'s do, so that each tick's
    /// join starts on their own thread.
    pub fn advance(&mut self, seconds: f64) -> Result<(), RunError> {
        let steps = (seconds / self.clock.dt).round().max(1.0) as usize;
        rayon::scope(|_| {
            for _ in 0..steps {
                if self.finished {
                    break;
                }
                self.step()?;
            }
            Ok(())
        })
    }

    /// The stages that look at the world at the current step: faults, sensing,
    /// sampling and, on a tick, estimation and metrics; then the observers hear of
    /// the events from `first_event` on.
    fn observe(&mut self, first_event: usize) -> Result<(), RunError> {
        let t = self.time();
        let start = Instant::now();
        self.field.advance_to(t);
        // Fusion hops are handed over up to a sample period or a tick late (see `relay`).
        self.ring.settle(t - self.clock.tick_period().max(self.scenario.sample_period) - 1.0);
        let start = self.times.charge(Stage::Physics, start);
        self.faults.apply(t, &mut self.fleet, &mut self.ring, &mut self.active, &mut self.events);
        let start = self.times.charge(Stage::Faults, start);
        if self.clock.is_sensor_step(self.step) {
            self.sensing.read(t, &self.fleet, self.field.as_ref(), &self.active, &mut self.events);
        }
        let start = self.times.charge(Stage::Sensing, start);
        if self.clock.is_sample_step(self.step) {
            let mut labelled = self.sampling.step(
                t,
                &self.sensing,
                &self.fleet,
                self.field.as_ref(),
                &mut self.ring,
                &self.active,
                &mut self.events,
                self.estimation.fitted_flow(),
            );
            let start = self.times.charge(Stage::Sampling, start);
            if !labelled.is_empty() {
                self.make_boundary_now();
                let (_, truth) = self.next_boundary.as_ref().expect("just made");
                self.sample_truth.inspect(t, truth, &mut labelled);
            }
            let start = self.times.charge(Stage::SampleTruth, start);
            // Fusion hops that arrived since the last sample step see the windows as they were.
            self.estimation.relay(t, false, &mut self.ring);
            self.estimation.ingest(labelled);
            for i in (0..self.robots()).filter(|&i| self.active[i]) {
                if let Some(&Reading { t, fix: Some(p), current: Some(v), .. }) = self.sensing.reading(i) {
                    self.estimation.ingest_flow(i, t, p, v);
                }
            }
            let start = self.times.charge(Stage::Estimation, start);
            self.control.update_speeds(self.sampling.sampler(), &self.ring);
            self.times.charge(Stage::Control, start);
        }
        let ticked = self.clock.is_tick(self.step);
        if ticked {
            self.tick(t)?;
        }
        let start = Instant::now();
        let notified = self.notify_since(first_event, ticked);
        self.times.charge(Stage::Observers, start);
        notified?;
        if ticked {
            self.ticks += 1;
        }
        Ok(())
    }

    /// The observers' share of a step: the events from `first_event` on, then the tick.
    fn notify_since(&mut self, first_event: usize, ticked: bool) -> Result<(), RunError> {
        for k in first_event..self.events.len() {
            self.notify(|o, sim| o.on_event(sim, &sim.events[k]))?;
        }
        if ticked {
            self.notify(|o, sim| o.on_tick(sim))?;
        }
        Ok(())
    }

    /// The true boundary at this step into `next_boundary`, unless it is there.
    fn make_boundary_now(&mut self) {
        if self.next_boundary.as_ref().is_none_or(|(step, _)| *step != self.step) {
            self.next_boundary = Some((self.step, self.field.polygon(self.time())));
        }
    }

    /// Estimation and metrics at a tick.
    fn tick(&mut self, t: f64) -> Result<(), RunError> {
        let start = Instant::now();
        self.make_boundary_now();
        let (_, truth) = self.next_boundary.take().expect("just made");
        let outline = ArcLengths::new(&truth);
        let mut distances = measure::boat_distances(&self.fleet, &self.active, &outline);
        for (robot, distance) in measure::lost_boats(&distances, outline.perimeter()) {
            let others = self.active.iter().filter(|&&a| a).count() - 1;
            if self.scenario.fleet.lost_boat == LostBoat::EndRun || others == 0 {
                return Err(RunError::BoatLost { robot, t, distance });
            }
            let relinked = faults::drop_out(robot, &mut self.fleet, &mut self.ring, &mut self.active);
            let text = format!(
                "robot {robot} lost the boundary ({distance:.0} m from it, over half its length) and leaves \
                 the fleet (fleet.lost_boat = \"drop-out\"){relinked}"
            );
            self.events.push(Event::warning(t, text));
            distances[robot] = None;
        }
        let sampler = self.sampling.sampler();
        let enclosed = sampler.enclosed_at().is_some();
        let members = self.ring.members().to_vec();
        let distribution = if enclosed {
            distribution_errors(&members.iter().map(|&i| sampler.length(i)).collect::<Vec<_>>())
        } else {
            vec![]
        };
        let perimeter = enclosed.then(|| sampler.total_length());
        if let (Some(perimeter), false) = (perimeter, members.is_empty()) {
            let mean_spacing = perimeter / members.len() as f64;
            match self.spacing.observe(t, &distribution, mean_spacing) {
                Some(SpacingChange::Lost { since, worst }) => {
                    let text = format!(
                        "the robots' spacing is lost: a distribution error ε has been over the mean spacing \
                         ℓ/n ({mean_spacing:.0} m) since t = {since:.1} s, up to {worst:.1} ℓ/n; parts of the \
                         boundary go unsampled"
                    );
                    self.events.push(Event::warning(t, text));
                }
                Some(SpacingChange::Regained) => {
                    self.events.push(Event::info(t, "the robots' spacing is even again".into()))
                }
                None => {}
            }
        }
        let samples_in_windows = self.estimation.samples_in_windows(&self.ring);
        let windows_full = self.estimation.windows_full(&self.ring);
        let start = self.times.charge(Stage::Metrics, start);
        // The truth, and the baseline against it, are scored on the other core while
        // the estimate is made.
        self.estimation.update_baseline(enclosed && windows_full, &self.ring);
        let baseline = self.estimation.baseline().map(<[DVec2]>::to_vec);
        let (tick, metrics, estimation, ring) =
            (self.ticks, &self.metrics, &mut self.estimation, &mut self.ring);
        // The estimate, the longer of the two, starts at once on this thread; the
        // truth is scored by the other worker as soon as it wakes.
        let ((), truth_scores) = rayon::join(
            || estimation.update(t, tick, perimeter, windows_full, ring),
            || metrics.score_truth(tick, &truth, baseline.as_deref()),
        );
        let start = self.times.charge(Stage::Estimation, start);
        let input = TickInput {
            t,
            tick: self.ticks,
            distances: &distances,
            distribution: &distribution,
            enclosed,
            total_variation: self.field.total_variation(t),
            samples_in_windows,
            windows_full,
            samples: self.sample_truth.last(),
            ring_bytes_per_s: self.ring.link_bytes_last_second(t),
        };
        let (first, full) = (self.metrics.first_estimate_at(), self.metrics.full_model_at());
        self.metrics.measure(input, &self.estimation, truth_scores);
        self.times.charge(Stage::Metrics, start);
        for (at, text) in self.field.take_warnings() {
            self.events.push(Event::warning(at, text));
        }
        self.estimation_events(t, first, full);
        self.tick_state = Some(TickState { t, truth, distances, members, distribution });
        let resent = self.ring.traffic().resent;
        if resent > self.resent_reported {
            let lost = resent - self.resent_reported;
            self.events.push(Event::info(t, format!("{lost} ring messages lost and sent again")));
            self.resent_reported = resent;
        }
        Ok(())
    }

    /// The tick's events of the estimate: withheld and resumed, the first one, a
    /// change of its time terms, the full model taking over (`first` and `full`:
    /// when the first estimate and the full model came, as before this tick).
    fn estimation_events(&mut self, t: f64, first: Option<f64>, full: Option<f64>) {
        match (self.estimation.withheld(), self.withholding) {
            (Some(sigma), false) => {
                let text = format!(
                    "estimate withheld: its band's widest σ is {sigma:.1} m, over a tenth of the boundary's \
                     length (the data leave part of the curve undetermined)"
                );
                self.events.push(Event::warning(t, text));
                self.withholding = true;
            }
            (None, true) if self.estimation.current().is_some() => {
                self.events.push(Event::info(t, "estimates resume".into()));
                self.withholding = false;
            }
            _ => {}
        }
        if let (None, Some(e)) = (first, self.estimation.current()) {
            let text = format!("first estimate at t = {t:.1} s (time degree {})", e.degree);
            self.events.push(Event::info(t, text));
        }
        match self.estimation.oscillation_changed() {
            Some(Some(omega)) => {
                let text = format!(
                    "time terms oscillate with a period of {:.0} s, learned from the fits",
                    std::f64::consts::TAU / omega
                );
                self.events.push(Event::info(t, text));
            }
            Some(None) => self.events.push(Event::info(
                t,
                "time terms back to the polynomial: it predicts the new samples better".into(),
            )),
            None => {}
        }
        if let (None, Some(_)) = (full, self.metrics.full_model_at()) {
            let n = self.scenario.estimator.poly;
            self.events
                .push(Event::info(t, format!("full model (time degree {n}) takes over: every window full")));
        }
    }

    /// Call `f` on every observer, with the simulation to look at.
    fn notify(
        &mut self,
        mut f: impl FnMut(&mut dyn Observer, &Simulation) -> Result<(), RunError>,
    ) -> Result<(), RunError> {
        let mut observers = std::mem::take(&mut self.observers);
        let result = observers.iter_mut().try_for_each(|o| f(o.as_mut(), self));
        self.observers = observers;
        result
    }

    /// End the run here (e.g. on Ctrl-C); [`Simulation::finish`] still works.
    pub fn stop_early(&mut self) -> Result<(), RunError> {
        if self.finished {
            return Ok(());
        }
        self.finished = true;
        self.stopped_early = true;
        self.events.push(Event::warning(self.time(), "run stopped early".into()));
        let k = self.events.len() - 1;
        self.notify(|o, sim| o.on_event(sim, &sim.events[k]))
    }

    /// Close the observers (the recording is written out) and return the results.
    pub fn finish(mut self) -> Result<RunOutput, RunError> {
        let mut out = self.take_output();
        let start = Instant::now();
        self.close_observers(&mut out)?;
        self.times.charge(Stage::Observers, start);
        out.summary = self.summary();
        out.stage_times = self.times.clone();
        Ok(out)
    }

    /// Close the observers now, the run left as it is: the recording so far is
    /// written out and readable, and later steps are not observed. For a run stepped
    /// by hand that stops before its end (Python's `Simulation.close`).
    pub fn close_observers_now(&mut self) -> Result<(), RunError> {
        let mut out = self.take_output();
        let closed = self.close_observers(&mut out);
        // The run goes on: its events are still its own.
        self.events = out.events;
        closed
    }

    /// Close the observers after an error, so that the recording so far is readable.
    pub fn abandon(mut self) {
        let mut out = self.take_output();
        // The run has already failed; a second failure here would hide the first.
        let _ = self.close_observers(&mut out);
    }

    fn take_output(&mut self) -> RunOutput {
        RunOutput {
            summary: self.summary(),
            history: Vec::new(),
            events: std::mem::take(&mut self.events),
            final_samples: self.estimation.estimator().samples(&self.ring).copied().collect(),
            warnings: self.all_warnings(),
            stage_times: self.times.clone(),
        }
    }

    /// Every observer's `on_finish`, all of them even if one fails; the first error is returned.
    fn close_observers(&mut self, out: &mut RunOutput) -> Result<(), RunError> {
        let mut first_error = None;
        for mut o in std::mem::take(&mut self.observers) {
            if let Err(e) = o.on_finish(self, out) {
                first_error.get_or_insert(e);
            }
        }
        first_error.map_or(Ok(()), Err)
    }
}

/// Read-only views of the current state.
impl Simulation {
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Wall time spent so far in each stage (see [`timing`]).
    pub fn stage_times(&self) -> &StageTimes {
        &self.times
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.clock.time_of(self.step)
    }

    /// Index of the current physics step.
    pub fn step_index(&self) -> usize {
        self.step
    }

    pub fn clock(&self) -> &Clock {
        &self.clock
    }

    pub fn is_finished(&self) -> bool {
        self.finished
    }

    pub fn robots(&self) -> usize {
        self.active.len()
    }

    /// Whether robot i is still in the water (not dropped out).
    pub fn is_active(&self, i: usize) -> bool {
        self.active[i]
    }

    /// Robot i's true pose and velocity.
    pub fn true_state(&self, i: usize) -> BoatState {
        self.fleet.state(i)
    }

    /// What robot i last sensed: its fix (None in a GPS outage), heading and dye reading.
    pub fn sensed(&self, i: usize) -> Option<&Reading> {
        self.sensing.reading(i)
    }

    /// Robot i's GPS bias now: ground truth, which the fleet never sees.
    pub fn gps_bias(&self, i: usize) -> DVec2 {
        self.sensing.gps_bias(i)
    }

    pub fn fleet(&self) -> &Fleet {
        &self.fleet
    }

    pub fn ring(&self) -> &RingNetwork {
        &self.ring
    }

    pub fn sampler(&self) -> &CooperativeSampler {
        self.sampling.sampler()
    }

    /// The sampler whose labels the samples take, where it is not [`Self::sampler`]
    /// (`labels = "carried"`, once a current has been fitted).
    pub fn label_sampler(&self) -> Option<&CooperativeSampler> {
        self.sampling.labeller()
    }

    /// Robot i's true positions at its recent samples (`[recording] trail` seconds).
    pub fn trail(&self, i: usize) -> impl Iterator<Item = DVec2> + '_ {
        self.sampling.trail(i)
    }

    /// The true boundary now.
    pub fn truth(&self) -> Vec<DVec2> {
        match &self.tick_state {
            Some(tick) if tick.t == self.time() => tick.truth.clone(),
            _ => self.field.polygon(self.time()),
        }
    }

    /// The water current at `p` now (without gusts).
    pub fn current(&self, p: DVec2) -> DVec2 {
        self.field.current(p, self.time())
    }

    /// The last tick's fit, if one was made then.
    pub fn last_estimate(&self) -> Option<&Estimate> {
        self.estimation.current()
    }

    /// γ̂ at the last tick's time, at `points` points.
    pub fn estimate(&self, points: usize) -> Option<Vec<DVec2>> {
        self.last_estimate().map(|e| e.fit.curve(e.at, points))
    }

    /// γ̂ at the last tick's time with the band's σ at each point (where the
    /// boundary may be: the scatter across the curve and the fit's own σ).
    pub fn estimate_band(&self, points: usize) -> Option<Vec<(DVec2, f64)>> {
        self.last_estimate().map(|e| e.band(points))
    }

    /// The forecast made at the last tick, for its time + [`Simulation::forecast_horizon`].
    pub fn forecast(&self, points: usize) -> Option<Vec<DVec2>> {
        self.last_estimate().map(|e| e.forecast(points))
    }

    /// The same with the forecast band's σ at each point.
    pub fn forecast_band(&self, points: usize) -> Option<Vec<(DVec2, f64)>> {
        self.last_estimate().map(|e| e.forecast_band(points))
    }

    /// The forecast horizon, s (a whole number of ticks).
    pub fn forecast_horizon(&self) -> f64 {
        self.estimation.horizon()
    }

    /// The last-lap polygon baseline of the last tick.
    pub fn baseline(&self) -> Option<&[DVec2]> {
        self.estimation.baseline()
    }

    /// The samples in the ring members' windows, with their robot.
    pub fn window_samples(&self) -> impl Iterator<Item = (usize, &Sample)> + '_ {
        let est = self.estimation.estimator();
        self.ring.members().iter().flat_map(move |&i| est.window(i).samples().map(move |s| (i, s)))
    }

    /// The last tick's truth and errors.
    pub fn last_tick(&self) -> Option<&TickState> {
        self.tick_state.as_ref()
    }

    /// The metric row of the last tick.
    pub fn last_row(&self) -> Option<&MetricRow> {
        self.metrics.last_row()
    }

    /// Events so far.
    pub fn events(&self) -> &[Event] {
        &self.events
    }

    /// Where the boats started: (position, heading).
    pub fn start_poses(&self) -> &[(DVec2, f64)] {
        &self.start_poses
    }

    /// Advice about the scenario, found when the run was built.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// How labelling and estimation have gone so far (see [`health`]).
    fn health(&self) -> Health<'_> {
        let (due, labelled) = self.sampling.after_enclosure();
        Health {
            source: &self.scenario.source,
            t: self.time(),
            enclosed_at: self.sampler().enclosed_at(),
            due,
            labelled,
            estimates: self.metrics.stats().delta.count() + self.metrics.stats().early_delta.count(),
            window: self.scenario.estimator.window as usize,
            window_s: (self.scenario.estimator.window as usize).div_ceil(self.robots()) as f64
                * self.scenario.sample_period,
            spacing_lost: self.spacing.lost(),
            robots: self.ring.len(),
            weak_current: self.sampling.weak_current(),
            against_baseline: self.metrics.against_baseline(),
        }
    }

    /// The scenario's advice and the run's own warnings so far (a stalled labelling,
    /// no estimate after enclosure).
    pub fn all_warnings(&self) -> Vec<String> {
        let mut out = self.warnings.clone();
        out.extend(self.health().warnings());
        out
    }

    /// The summary so far.
    pub fn summary(&self) -> Summary {
        let s = &self.scenario;
        let wall_s = self.wall.elapsed().as_secs_f64();
        let t = self.time();
        let traffic = self.ring.traffic();
        let stats = self.metrics.stats();
        Summary {
            scenario: s.name.clone(),
            robots: self.robots(),
            seed: s.seed,
            mode: s.fleet.mode.as_str().to_string(),
            duration_s: t,
            wall_s,
            realtime_factor: if wall_s > 0.0 { t / wall_s } else { f64::INFINITY },
            enclosed_at_s: self.sampler().enclosed_at(),
            acquired_at_s: self.sensing.acquired_at().to_vec(),
            samples: self.sampling.labelled(),
            ring_messages: traffic.messages,
            ring_bytes: traffic.bytes,
            ring_resent: traffic.resent,
            ring_dropped: traffic.dropped,
            ring_bytes_per_s: self.ring.peak_link_bytes_per_s(),
            estimate_age_s: stats.estimate_age.summary(),
            fusion_passes_lost: self.estimation.lost_passes(),
            labels_lost: self.sampling.lost_labels(),
            delta: stats.delta.summary(),
            early_delta: stats.early_delta.summary(),
            forecast_delta: stats.forecast_delta.summary(),
            persistence_delta: stats.persistence_delta.summary(),
            forecast_skill: stats
                .forecast_delta
                .summary()
                .mean
                .zip(stats.persistence_delta.summary().mean)
                .filter(|(_, p)| *p > 0.0)
                .map(|(f, p)| 1.0 - f / p),
            baseline_delta: stats.baseline_delta.summary(),
            band_coverage: stats.band_coverage.summary(),
            forecast_band_coverage: stats.forecast_band_coverage.summary(),
            first_estimate_at_s: self.metrics.first_estimate_at(),
            full_model_at_s: self.metrics.full_model_at(),
            oscillation_period_s: self.estimation.oscillation().map(|w| std::f64::consts::TAU / w),
            forecast_model: format!("{:?}", s.estimator.forecast_model).to_lowercase(),
            forecast_methods: stats.forecast_method_shares(),
            tracking_error_m: stats.tracking_error.summary(),
            distribution_error: stats.distribution_error.summary(),
            forecast_horizon_s: self.estimation.horizon(),
            active_robots: self.active.iter().filter(|a| **a).count(),
            stopped_early: self.stopped_early,
            sample_offset_m: stats.sample_offset.summary(),
            label_error_m: stats.label_error.summary(),
            labelled_share: self.health().labelled_share(),
            warnings: self.all_warnings(),
        }
    }
}
