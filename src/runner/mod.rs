//! The scenario runner: field → boats and sensing → control → estimation →
//! metrics → recording, one physics step at a time.
//!
//! Clocks, all multiples of the physics step `dt`: sensors read at
//! `[sensing] rate`, samples are taken every `sample_period`, and estimates,
//! metrics and recording frames happen at `[recording] rate`.

pub mod fleet;
pub mod summary;

use std::collections::VecDeque;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::boats::sensing::{Reading, Sensor};
use crate::comms::RingNetwork;
use crate::control::spacing::SpacingLaw;
use crate::error::{InputError, InputResult};
use crate::estimation::baseline::last_lap_polygon;
use crate::estimation::fusion::FleetEstimator;
use crate::field::contour::Contour;
use crate::field::{self, BoundaryField};
use crate::geometry::{DVec2, nearest_edge, perimeter};
use crate::metrics::{RunningStats, delta, distribution_errors};
use crate::recording::{BoatFrame, Recorder, Sinks};
use crate::sampling::{CooperativeSampler, Observation, SamplingEvent};
use crate::scenario::{BoundaryConfig, BoundaryVelocity, Mode, Scenario, Side, StartConfig};
use fleet::Fleet;
pub use summary::Summary;

/// Points of the estimate (and its σ band) drawn in the recording.
pub const DRAWN_CURVE_POINTS: usize = 160;

/// Options that do not belong in the scenario file.
#[derive(Clone, Default)]
pub struct RunOptions {
    pub sinks: Sinks,
    pub progress: bool,
    /// Keep a per-tick history of the metrics and the events (for sweeps and tests).
    pub keep_history: bool,
    /// Set to stop the run early (Ctrl-C); the recording is still finished.
    pub stop: Option<Arc<AtomicBool>>,
}

/// One recording tick of metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricRow {
    pub t: f64,
    pub delta: Option<f64>,
    pub forecast_delta: Option<f64>,
    pub baseline_delta: Option<f64>,
    pub tracking_error: Vec<f64>,
    pub distribution_error: Vec<f64>,
    pub total_variation: Option<f64>,
    /// Samples in the fused windows.
    pub samples_in_windows: usize,
    /// Whether every active robot's window was full.
    pub windows_full: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{0}")]
    Input(#[from] InputError),
    #[error("{0}")]
    Recording(String),
    #[error("boat {robot} was lost at t = {t:.1} s: {distance:.1} m from the boundary")]
    BoatLost { robot: usize, t: f64, distance: f64 },
}

/// The result of a run.
pub struct RunOutput {
    pub summary: Summary,
    pub history: Vec<MetricRow>,
    pub events: Vec<(f64, String)>,
    /// The samples in the ring's windows when the run ended (the final dataset).
    pub final_samples: Vec<crate::estimation::Sample>,
    /// Advice about the scenario (e.g. a window too short for its time polynomial).
    pub warnings: Vec<String>,
}

/// Apply command-line overrides and re-validate.
pub fn apply_overrides(
    mut s: Scenario,
    seed: Option<u64>,
    robots: Option<i64>,
    duration: Option<f64>,
) -> InputResult<Scenario> {
    if let Some(seed) = seed {
        s.seed = seed;
    }
    if let Some(n) = robots {
        if matches!(s.fleet.start, StartConfig::Positions(_)) {
            return Err(InputError::arg(
                "--robots",
                "this scenario lists explicit start positions; use a scenario with start = \"spread\"",
            ));
        }
        s.fleet.robots = n;
    }
    if let Some(d) = duration {
        s.duration = d;
    }
    let source = s.source.clone();
    s.validate().map_err(|e| e.with_file(&source))?;
    Ok(s)
}

fn steps_of(period: f64, dt: f64) -> usize {
    ((period / dt).round() as usize).max(1)
}

/// Starting poses: evenly along the initial boundary (optionally outside it), or explicit.
fn start_poses(s: &Scenario, poly: &[DVec2], contour: &Contour) -> Vec<(DVec2, f64)> {
    let n = s.robots();
    match &s.fleet.start {
        StartConfig::Positions(p) => p
            .iter()
            .map(|&[x, y]| {
                let p = DVec2::new(x, y);
                let (_, c) = contour.signed_distance(p);
                let nrm = contour.outward_normal(c);
                let tangent = DVec2::new(-nrm.y, nrm.x);
                (p, tangent.y.atan2(tangent.x))
            })
            .collect(),
        StartConfig::Named(_) => {
            let dense = crate::geometry::resample_closed(poly, 4096);
            (0..n)
                .map(|i| {
                    let frac = s.fleet.spread_fraction * i as f64 / n as f64;
                    let k = ((frac * dense.len() as f64) as usize).min(dense.len() - 1);
                    let p = dense[k];
                    let tangent = (dense[(k + 1) % dense.len()] - dense[(k + dense.len() - 1) % dense.len()])
                        .normalize_or_zero();
                    let outward = DVec2::new(tangent.y, -tangent.x);
                    (p + outward * s.fleet.start_outside, tangent.y.atan2(tangent.x))
                })
                .collect()
        }
    }
}

struct Faults {
    dropouts: Vec<(f64, usize)>,
    stuck: Vec<(f64, Option<f64>, usize, Side)>,
    currents: Vec<(f64, f64, DVec2)>,
}

impl Faults {
    fn extra_current(&self, t: f64) -> DVec2 {
        self.currents.iter().filter(|c| t >= c.0 && t < c.0 + c.1).map(|c| c.2).sum()
    }
}

/// Run a scenario to the end (or until `stop` is set).
pub fn run(s: &Scenario, opts: &RunOptions) -> Result<RunOutput, RunError> {
    let wall = Instant::now();
    let n = s.robots();
    let dt = s.dt;
    let mut field: Box<dyn BoundaryField> = field::from_scenario(s)?;
    field.advance_to(0.0);
    let poly0 = field.polygon(0.0);
    let contour0 = Contour::new(poly0.clone());
    // The cut of eq. 5 needs several samples between neighbours.
    let gap = perimeter(&poly0) / n as f64;
    let step = s.fleet.speed * s.sample_period;
    if n > 1 && step > 0.5 * gap {
        return Err(RunError::Input(InputError::in_file(
            &s.source,
            "fleet.speed",
            format!(
                "robots move {step:.2} m between samples but are only {gap:.2} m apart on this boundary; \
                 need speed × sample_period ≤ {:.2} m (lower speed or sample_period, or use fewer robots)",
                0.5 * gap
            ),
        )));
    }
    let mut warnings = Vec::new();
    // A time polynomial of degree N needs each part of the boundary seen N + 1 times or
    // more within the window; below that the fit extrapolates.
    let passes = s.estimator.window as f64 * s.sample_period * n as f64 * s.fleet.speed / perimeter(&poly0);
    if s.estimator.poly > 0 && passes < (s.estimator.poly + 1) as f64 {
        warnings.push(format!(
            "{}: estimator.window: the fleet passes each part of the boundary only {passes:.1} times per window; \
             a degree-{} time fit needs at least {} (raise window, speed or robots)",
            s.source.display(),
            s.estimator.poly,
            s.estimator.poly + 1
        ));
    }
    let poses = start_poses(s, &poly0, &contour0);
    let mut fleet = match s.fleet.mode {
        Mode::Physics => {
            let params = crate::boats::hull::BoatParams::from_config(&s.boat, s.fleet.mode)
                .map_err(|e| e.within("boat").with_file(&s.source))?;
            Fleet::physics(params, &poses, dt)
        }
        Mode::Kinematic => Fleet::kinematic(&poses.iter().map(|p| p.0).collect::<Vec<_>>(), &poly0),
    };

    let outages = |i: usize| -> Vec<(f64, f64)> {
        s.faults
            .gps_outage
            .iter()
            .filter(|g| g.robot as usize == i)
            .map(|g| (g.at, g.at + g.duration))
            .collect()
    };
    let mut sensors: Vec<Sensor> = (0..n)
        .map(|i| {
            Sensor::new(
                s.sensing.clone(),
                s.seed.wrapping_mul(1_000_003).wrapping_add(i as u64 + 1),
                outages(i),
            )
        })
        .collect();
    let faults = Faults {
        dropouts: s.faults.dropout.iter().map(|d| (d.at, d.robot as usize)).collect(),
        stuck: s.faults.thruster_stuck.iter().map(|f| (f.at, f.duration, f.robot as usize, f.side)).collect(),
        currents: s.faults.current.iter().map(|c| (c.at, c.duration, DVec2::from(c.velocity))).collect(),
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
    let cut_radius = 4.0 * speed * s.sample_period + 3.0 * (s.sensing.gps_noise + s.sensing.gps_bias);
    let mut sampler = CooperativeSampler::new(n, cut_radius);
    let mut ring = RingNetwork::new(n, s.faults.message_loss, s.seed ^ 0x5EED_F0A1);
    let est = &s.estimator;
    let window = est.window as usize;
    let mut estimator = FleetEstimator::new(
        n,
        est.fourier as usize,
        est.poly as usize,
        window,
        est.forgetting,
        window as f64 * s.sample_period,
    );
    let zdot_mode = s.boundary_velocity();

    let recorder = match (&opts.sinks.rrd, &opts.sinks.connect, opts.sinks.spawn) {
        (None, None, false) => None,
        _ => Some(
            Recorder::open("boundary-fleet", &format!("{}-seed{}-n{}", s.name, s.seed, n), &opts.sinks)
                .map_err(RunError::Recording)?,
        ),
    };
    let rec_err = RunError::Recording;

    let total_steps = (s.duration / dt).round() as usize;
    let sensor_every = s.sensing.rate.map_or(1, |r| steps_of(1.0 / r, dt));
    let sample_every = steps_of(s.sample_period, dt);
    let record_every = steps_of(1.0 / s.recording.rate, dt);
    let record_period = record_every as f64 * dt;
    let forecast_ticks = (est.forecast / record_period).round() as usize;
    let forecast_horizon = forecast_ticks as f64 * record_period;
    let trail_len = ((s.recording.trail / s.sample_period).ceil() as usize).max(2);
    let flow_grid = flow_grid(s, &poly0, &poses);

    let progress = if opts.progress {
        let pb = indicatif::ProgressBar::new(total_steps as u64);
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} {msg} [{bar:40}] {percent}% sim {pos}/{len} steps, eta {eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        pb.set_message(s.name.clone());
        Some(pb)
    } else {
        None
    };

    let mut active = vec![true; n];
    let mut found = vec![s.fleet.mode == Mode::Kinematic; n];
    let mut first_reading: Vec<Option<bool>> = vec![None; n];
    // Physics: a boat's sample counts only if its dye sensor crossed the edge recently;
    // a boat that has not crossed for half a turning circle is off the boundary.
    let max_crossing_gap = fleet.params().map(|p| std::f64::consts::PI / p.turn_rate);
    let mut last_crossing: Vec<Option<f64>> = vec![None; n];
    let mut readings: Vec<Option<Reading>> = vec![None; n];
    let mut last_fix: Vec<Option<(f64, DVec2)>> = vec![None; n];
    let mut trails: Vec<VecDeque<DVec2>> = vec![VecDeque::new(); n];
    let mut stuck_state: Vec<(bool, bool)> = vec![(false, false); n];
    let mut in_outage = vec![false; n];
    let mut pending_forecasts: VecDeque<(usize, Vec<DVec2>)> = VecDeque::new();
    let mut events: Vec<(f64, String)> = Vec::new();
    let mut history = Vec::new();
    let (mut st_delta, mut st_fc, mut st_base, mut st_track, mut st_dist) = (
        RunningStats::default(),
        RunningStats::default(),
        RunningStats::default(),
        RunningStats::default(),
        RunningStats::default(),
    );
    let mut samples_total = 0usize;
    let mut tick = 0usize;
    let mut last_resent = 0u64;
    let mut stopped_early = false;
    let mut t_end = 0.0;
    let mut speeds = vec![speed; n];
    // The true polygon at step k + 1, when kinematic robots needed it at step k.
    let mut next_boundary: Option<(usize, Vec<DVec2>)> = None;

    // Events go to the recording; they are kept in memory only with the history,
    // so a very long run does not grow.
    let keep_events = opts.keep_history;
    let record_from = s.recording.start;
    let log_event = |events: &mut Vec<(f64, String)>,
                     rec: &Option<Recorder>,
                     t: f64,
                     text: String,
                     warn: bool|
     -> Result<(), RunError> {
        if let Some(r) = rec.as_ref().filter(|_| t >= record_from) {
            r.set_time(t);
            r.event(&text, warn).map_err(rec_err)?;
        }
        if keep_events {
            events.push((t, text));
        }
        Ok(())
    };

    for k in 0..=total_steps {
        let t = k as f64 * dt;
        t_end = t;
        if opts.stop.as_ref().is_some_and(|f| f.load(Ordering::Relaxed)) {
            stopped_early = true;
            break;
        }
        field.advance_to(t);

        // Faults.
        for &(at, robot) in &faults.dropouts {
            if active[robot] && t >= at {
                active[robot] = false;
                fleet.remove(robot);
                let text = match ring.drop_member(robot) {
                    Some((p, q)) => format!("robot {robot} dropped out; ring re-linked {p} -> {q}"),
                    None => format!("robot {robot} dropped out"),
                };
                log_event(&mut events, &recorder, t, text, true)?;
            }
        }
        for i in 0..n {
            let mut port = false;
            let mut stbd = false;
            for &(at, dur, robot, side) in &faults.stuck {
                if robot == i && t >= at && dur.is_none_or(|d| t < at + d) {
                    match side {
                        Side::Port => port = true,
                        Side::Starboard => stbd = true,
                    }
                }
            }
            if (port, stbd) != stuck_state[i] {
                stuck_state[i] = (port, stbd);
                fleet.set_stuck(i, port, stbd);
                let text = format!("robot {i}: thrusters stuck at zero: port {port}, starboard {stbd}");
                log_event(&mut events, &recorder, t, text, true)?;
            }
        }

        // Sensing.
        if k % sensor_every == 0 {
            for i in (0..n).filter(|&i| active[i]) {
                let truth = fleet.state(i);
                let r = sensors[i].read(&truth, field.as_ref(), t);
                let outage = r.fix.is_none();
                if outage != in_outage[i] {
                    in_outage[i] = outage;
                    let text = if outage {
                        format!("robot {i}: GPS outage begins")
                    } else {
                        format!("robot {i}: GPS fix regained")
                    };
                    log_event(&mut events, &recorder, t, text, outage)?;
                }
                if let Some(est) = fleet.motion_estimate(i) {
                    est.update(&r);
                }
                match first_reading[i] {
                    None => first_reading[i] = Some(r.inside),
                    Some(first) if first != r.inside && !found[i] => found[i] = true,
                    _ => {}
                }
                if readings[i].is_some_and(|prev| prev.inside != r.inside) {
                    last_crossing[i] = Some(t);
                }
                readings[i] = Some(r);
            }
        }

        // Sampling and the ring protocol.
        if k % sample_every == 0 {
            let mut obs: Vec<Option<Observation>> = vec![None; n];
            for i in (0..n).filter(|&i| active[i] && found[i]) {
                let Some(fix) = readings[i].and_then(|r| r.fix) else {
                    continue;
                };
                if let Some(gap) = max_crossing_gap {
                    if last_crossing[i].is_none_or(|tc| t - tc > gap) {
                        continue;
                    }
                }
                let zdot = match zdot_mode {
                    BoundaryVelocity::Measured => field.normal_velocity(fix, t),
                    BoundaryVelocity::Perpendicular => {
                        let v = match last_fix[i] {
                            Some((t0, p0)) if t > t0 => (fix - p0) / (t - t0),
                            _ => {
                                let h = fleet.state(i).heading;
                                DVec2::new(h.cos(), h.sin())
                            }
                        };
                        DVec2::new(v.y, -v.x)
                    }
                };
                last_fix[i] = Some((t, fix));
                obs[i] = Some(Observation { t, p: fix, zdot });
                trails[i].push_back(fleet.state(i).position);
                if trails[i].len() > trail_len {
                    trails[i].pop_front();
                }
            }
            let mut sampling_events = Vec::new();
            let labelled = sampler.step(&obs, &mut ring, &mut sampling_events);
            for (robot, sample) in labelled {
                estimator.add_sample(robot, sample);
                samples_total += 1;
            }
            for e in sampling_events {
                let SamplingEvent::Enclosed { t: te } = e;
                log_event(
                    &mut events,
                    &recorder,
                    t,
                    format!("boundary enclosed at t = {te:.1} s; curve parameterized (eq. 5)"),
                    false,
                )?;
            }
            if sampler.enclosed_at().is_some() {
                for &i in ring.members() {
                    speeds[i] = law.speed(sampler.length(i), sampler.successor_length(i));
                }
            }
        }

        // Estimation, metrics and recording.
        if k % record_every == 0 {
            // Kinematic mode already built this step's polygon to move the robots.
            let truth = match next_boundary.take() {
                Some((step, poly)) if step == k => poly,
                _ => field.polygon(t),
            };
            // Per boat, |distance| to the true boundary (None for boats out of the water);
            // brute force: a few boats against one polygon is cheaper than building a BVH.
            let distance: Vec<Option<f64>> =
                (0..n).map(|i| active[i].then(|| nearest_edge(fleet.state(i).position, &truth).1)).collect();
            let track: Vec<f64> = distance.iter().flatten().copied().collect();
            let lost_limit = 0.5 * perimeter(&truth);
            for (i, d) in distance.iter().enumerate() {
                if let Some(d) = *d {
                    if d > lost_limit {
                        return Err(RunError::BoatLost { robot: i, t, distance: d });
                    }
                }
            }
            let members = ring.members().to_vec();
            let lengths: Vec<f64> = members.iter().map(|&i| sampler.length(i)).collect();
            let enclosed = sampler.enclosed_at().is_some();
            let dist = if enclosed { distribution_errors(&lengths) } else { vec![] };
            let mut row = MetricRow {
                t,
                delta: None,
                forecast_delta: None,
                baseline_delta: None,
                tracking_error: track.clone(),
                distribution_error: dist.clone(),
                total_variation: field.total_variation(t),
                samples_in_windows: members.iter().map(|&i| estimator.window(i).len()).sum(),
                windows_full: members.iter().all(|&i| estimator.window(i).is_full()),
            };
            let mut estimate_curve = None;
            let mut forecast_curve = None;
            let mut baseline_poly = None;
            // Estimates start once every robot's window is full: before that the time
            // polynomial is fitted to too short a history and extrapolates wildly.
            if enclosed && row.windows_full && !members.is_empty() {
                let requester = members[tick % members.len()];
                if let Ok(fit) = estimator.estimate(t, requester, &mut ring) {
                    let k_pts = est.points as usize;
                    let curve = fit.curve(t, k_pts);
                    let d = delta(&truth, &curve);
                    row.delta = Some(d);
                    st_delta.push(d);
                    let fc = fit.curve(t + forecast_horizon, k_pts);
                    pending_forecasts.push_back((tick + forecast_ticks, fc.clone()));
                    forecast_curve = Some(fc);
                    if recorder.is_some() && t >= s.recording.start {
                        // The drawn band needs fewer points than the metrics.
                        estimate_curve = Some(fit.curve_with_sigma(t, k_pts.min(DRAWN_CURVE_POINTS)));
                    }
                }
                let base = last_lap_polygon(estimator.samples(&ring));
                if base.len() >= 3 {
                    let d = delta(&truth, &base);
                    row.baseline_delta = Some(d);
                    st_base.push(d);
                    baseline_poly = Some(base);
                }
            }
            if enclosed {
                st_track.push(track.iter().sum::<f64>() / track.len().max(1) as f64);
                st_dist.push(dist.iter().map(|e| e.abs()).sum::<f64>() / dist.len().max(1) as f64);
            }
            while pending_forecasts.front().is_some_and(|f| f.0 <= tick) {
                let (due, fc) = pending_forecasts.pop_front().expect("checked non-empty");
                if due == tick {
                    let d = delta(&truth, &fc);
                    row.forecast_delta = Some(d);
                    st_fc.push(d);
                }
            }

            if let Some(rec) = recorder.as_ref().filter(|_| t >= s.recording.start) {
                rec.set_time(t);
                rec.true_boundary(&truth).map_err(rec_err)?;
                if let Some(c) = &estimate_curve {
                    rec.estimate(c).map_err(rec_err)?;
                }
                if let Some(c) = &forecast_curve {
                    rec.forecast(c).map_err(rec_err)?;
                }
                if let Some(b) = &baseline_poly {
                    rec.baseline(b).map_err(rec_err)?;
                }
                let boats: Vec<Option<BoatFrame>> = (0..n)
                    .map(|i| {
                        if !active[i] {
                            return None;
                        }
                        let st = fleet.state(i);
                        let (pp, sp) = fleet.thruster_points(i);
                        let th = fleet.thrust(i);
                        let (len, wid, tmax) = match fleet.params() {
                            Some(p) => (p.length, p.width, p.thrust_forward),
                            None => (0.01 * perimeter(&truth), 0.005 * perimeter(&truth), 1.0),
                        };
                        let pos_in_ring = members.iter().position(|&m| m == i);
                        Some(BoatFrame {
                            position: st.position,
                            heading: st.heading,
                            length: len,
                            width: wid,
                            thrusters: [(pp, th.port / tmax), (sp, th.starboard / tmax)],
                            path: trails[i].iter().copied().collect(),
                            piecewise: sampler.path(i).collect(),
                            tracking_error: distance[i].unwrap_or(f64::NAN),
                            distribution_error: pos_in_ring.and_then(|k| dist.get(k).copied()),
                        })
                    })
                    .collect();
                rec.boats(&boats).map_err(rec_err)?;
                let samples: Vec<(usize, DVec2)> = members
                    .iter()
                    .flat_map(|&i| estimator.window(i).samples().map(move |s| (i, s.p)))
                    .collect();
                rec.samples(&samples).map_err(rec_err)?;
                if let Some(grid) = &flow_grid {
                    let arrows: Vec<(DVec2, DVec2)> =
                        grid.iter().map(|&p| (p, field.current(p, t) * grid_arrow_scale(s))).collect();
                    rec.flow(&arrows).map_err(rec_err)?;
                }
                use crate::recording::entities as ent;
                if let Some(d) = row.delta {
                    rec.scalar(ent::DELTA, d).map_err(rec_err)?;
                }
                if let Some(d) = row.forecast_delta {
                    rec.scalar(ent::FORECAST_DELTA, d).map_err(rec_err)?;
                }
                if let Some(d) = row.baseline_delta {
                    rec.scalar(ent::BASELINE_DELTA, d).map_err(rec_err)?;
                }
                if let Some(e) = row.total_variation {
                    rec.scalar(ent::TOTAL_VARIATION, e).map_err(rec_err)?;
                }
            }
            let resent = ring.traffic().resent;
            if resent > last_resent {
                let text = format!("{} ring messages lost and sent again", resent - last_resent);
                last_resent = resent;
                log_event(&mut events, &recorder, t, text, false)?;
            }
            if opts.keep_history {
                history.push(row);
            }
            tick += 1;
        }

        if k == total_steps {
            break;
        }

        // Control and motion.
        for i in (0..n).filter(|&i| active[i]) {
            if let Some(r) = readings[i] {
                fleet.command(i, r.inside, r.heading, speeds[i]);
            }
        }
        let t_next = (k + 1) as f64 * dt;
        let kin_poly = if s.fleet.mode == Mode::Kinematic {
            field.advance_to(t_next);
            Some(field.polygon(t_next))
        } else {
            None
        };
        let extra = faults.extra_current(t);
        let f = &field;
        fleet.step(dt, |p| f.current(p, t) + extra, kin_poly.as_deref(), &speeds, &active);
        next_boundary = kin_poly.map(|p| (k + 1, p));
        if let Some(pb) = &progress {
            if k % 256 == 0 {
                pb.set_position(k as u64);
            }
        }
    }
    if let Some(pb) = progress {
        pb.finish_and_clear();
    }
    if stopped_early {
        log_event(&mut events, &recorder, t_end, "run stopped early".into(), true)?;
    }
    if let Some(rec) = recorder {
        rec.finish().map_err(RunError::Recording)?;
    }
    let wall_s = wall.elapsed().as_secs_f64();
    let traffic = ring.traffic().clone();
    let summary = Summary {
        scenario: s.name.clone(),
        robots: n,
        seed: s.seed,
        mode: s.fleet.mode.as_str().to_string(),
        duration_s: t_end,
        wall_s,
        realtime_factor: if wall_s > 0.0 { t_end / wall_s } else { f64::INFINITY },
        enclosed_at_s: sampler.enclosed_at(),
        samples: samples_total,
        ring_messages: traffic.messages,
        ring_bytes: traffic.bytes,
        ring_resent: traffic.resent,
        delta: st_delta.summary(),
        forecast_delta: st_fc.summary(),
        baseline_delta: st_base.summary(),
        tracking_error_m: st_track.summary(),
        distribution_error: st_dist.summary(),
        forecast_horizon_s: forecast_horizon,
        active_robots: active.iter().filter(|a| **a).count(),
        stopped_early,
    };
    let final_samples = estimator.samples(&ring).copied().collect();
    Ok(RunOutput { summary, history, events, final_samples, warnings })
}

/// The history as CSV: one row per recording tick; per-robot columns hold the mean over robots.
pub fn history_csv(rows: &[MetricRow]) -> String {
    let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v}"));
    let mean = |v: &[f64]| {
        if v.is_empty() {
            String::new()
        } else {
            format!("{}", v.iter().map(|x| x.abs()).sum::<f64>() / v.len() as f64)
        }
    };
    let mut out = String::from(
        "t,delta,forecast_delta,baseline_delta,tracking_error_m,distribution_error_m,total_variation,samples_in_windows,windows_full\n",
    );
    for r in rows {
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{}\n",
            r.t,
            opt(r.delta),
            opt(r.forecast_delta),
            opt(r.baseline_delta),
            mean(&r.tracking_error),
            mean(&r.distribution_error),
            opt(r.total_variation),
            r.samples_in_windows,
            r.windows_full
        ));
    }
    out
}

/// Arrow points for the flow entity: a 12 × 12 grid over the start region and a
/// quarter cell around it (advected kind only).
fn flow_grid(s: &Scenario, poly: &[DVec2], poses: &[(DVec2, f64)]) -> Option<Vec<DVec2>> {
    let BoundaryConfig::Advected { cell_size, .. } = &s.boundary else {
        return None;
    };
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for p in poly.iter().copied().chain(poses.iter().map(|p| p.0)) {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    lo -= DVec2::splat(0.25 * cell_size);
    hi += DVec2::splat(0.25 * cell_size);
    let m = 12;
    Some(
        (0..m * m)
            .map(|k| {
                let (a, b) = ((k % m) as f64 + 0.5, (k / m) as f64 + 0.5);
                DVec2::new(lo.x + (hi.x - lo.x) * a / m as f64, lo.y + (hi.y - lo.y) * b / m as f64)
            })
            .collect(),
    )
}

/// Flow arrows are drawn as the distance the water moves in this many seconds.
fn grid_arrow_scale(s: &Scenario) -> f64 {
    match &s.boundary {
        BoundaryConfig::Advected { cell_size, strength, .. } if *strength > 0.0 => {
            0.12 * cell_size / strength
        }
        _ => 1.0,
    }
}
