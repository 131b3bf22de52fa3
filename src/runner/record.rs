//! The Rerun recording as an observer: each tick's truth, estimate, forecast,
//! baseline, boats, samples and metrics, and every event. What it looks like is
//! `recording`'s business; this file only gathers the data from the views.

use crate::estimation::dynamics::Method;
use crate::geometry::{DVec2, perimeter};
use crate::recording::entities as ent;
use crate::recording::{BoatFrame, Recorder, Sinks};
use crate::scenario::{BoundaryConfig, Scenario};
use crate::simulation::{Event, Observer, RunError, RunOutput, Simulation};

/// Every how many of the curve's points an arrow of the carried estimate is drawn.
const CARRIED_STEP: usize = 10;

pub struct RecordingObserver {
    recorder: Option<Recorder>,
    /// Frames and events before this simulated time are not recorded.
    start: f64,
    /// Where flow arrows are drawn (advected fields only).
    flow_grid: Option<Vec<DVec2>>,
    arrow_scale: f64,
}

impl RecordingObserver {
    /// Open the sinks for `sim`, which should not have stepped yet (the flow
    /// grid is laid over the boundary and the boats as they start).
    pub fn open(sim: &Simulation, sinks: &Sinks) -> Result<Self, RunError> {
        let s = sim.scenario();
        let id = format!("{}-seed{}-n{}", s.name, s.seed, sim.robots());
        let recorder =
            Recorder::open("boundary-fleet", &id, sinks, s.recording.footer).map_err(RunError::Recording)?;
        let starts: Vec<DVec2> = sim.start_poses().iter().map(|p| p.0).collect();
        Ok(Self {
            recorder: Some(recorder),
            start: s.recording.start,
            flow_grid: flow_grid(s, &sim.truth(), &starts),
            arrow_scale: arrow_scale(s),
        })
    }

    fn frame(rec: &mut Recorder, sim: &Simulation, flow: Option<(&[DVec2], f64)>) -> Result<(), String> {
        let Some(tick) = sim.last_tick() else { return Ok(()) };
        rec.set_time(tick.t)?;
        rec.true_boundary(&tick.truth);
        if let Some(e) = sim.last_estimate() {
            rec.estimate(&e.band);
            rec.forecast(&e.forecast, &e.forecast_band);
            if e.forecast_method == Method::Advection {
                rec.carried(&e.curve, &e.forecast, CARRIED_STEP);
            }
        }
        if let Some(b) = sim.baseline() {
            rec.baseline(b);
        }
        rec.boats(&boat_frames(sim));
        let samples: Vec<(usize, DVec2)> = sim.window_samples().map(|(i, s)| (i, s.p)).collect();
        rec.samples(&samples);
        if let Some((grid, scale)) = flow {
            let arrows: Vec<(DVec2, DVec2)> = grid.iter().map(|&p| (p, sim.current(p) * scale)).collect();
            rec.flow(&arrows);
        }
        if let Some(row) = sim.last_row() {
            for (path, value) in [
                (ent::DELTA, row.delta),
                (ent::EARLY_DELTA, row.early_delta),
                (ent::FORECAST_DELTA, row.forecast_delta),
                (ent::PERSISTENCE_DELTA, row.persistence_delta),
                (ent::BASELINE_DELTA, row.baseline_delta),
                (ent::BAND_COVERAGE, row.band_coverage),
                (ent::FORECAST_BAND_COVERAGE, row.forecast_band_coverage),
                (ent::TOTAL_VARIATION, row.total_variation),
                (ent::SAMPLE_OFFSET, row.sample_offset),
                (ent::LABEL_ERROR, row.label_error),
                (ent::ESTIMATE_AGE, row.estimate_age),
                (ent::RING_BYTES_PER_S, Some(row.ring_bytes_per_s)),
            ] {
                if let Some(v) = value {
                    rec.scalar(path, v);
                }
            }
        }
        Ok(())
    }
}

impl Observer for RecordingObserver {
    fn on_event(&mut self, _sim: &Simulation, event: &Event) -> Result<(), RunError> {
        match &mut self.recorder {
            Some(rec) if event.t >= self.start => rec
                .set_time(event.t)
                .and_then(|_| rec.event(&event.text, event.warning))
                .map_err(RunError::Recording),
            _ => Ok(()),
        }
    }

    fn on_tick(&mut self, sim: &Simulation) -> Result<(), RunError> {
        let flow = self.flow_grid.as_deref().map(|g| (g, self.arrow_scale));
        match &mut self.recorder {
            Some(rec) if sim.time() >= self.start => Self::frame(rec, sim, flow).map_err(RunError::Recording),
            _ => Ok(()),
        }
    }

    fn on_finish(&mut self, _sim: &Simulation, _output: &mut RunOutput) -> Result<(), RunError> {
        match self.recorder.take() {
            Some(rec) => rec.finish().map_err(RunError::Recording),
            None => Ok(()),
        }
    }
}

/// Every boat as drawn: `None` for boats out of the water.
fn boat_frames(sim: &Simulation) -> Vec<Option<BoatFrame>> {
    let Some(tick) = sim.last_tick() else { return Vec::new() };
    let fleet = sim.fleet();
    // Kinematic robots have no hull: draw them in proportion to the boundary.
    let (length, width, max_thrust) = match fleet.params() {
        Some(p) => (p.length, p.width, p.thrust_forward),
        None => (0.01 * perimeter(&tick.truth), 0.005 * perimeter(&tick.truth), 1.0),
    };
    (0..sim.robots())
        .map(|i| {
            if !sim.is_active(i) {
                return None;
            }
            let st = fleet.state(i);
            let (port, starboard) = fleet.thruster_points(i);
            let thrust = fleet.thrust(i);
            let in_ring = tick.members.iter().position(|&m| m == i);
            Some(BoatFrame {
                position: st.position,
                heading: st.heading,
                length,
                width,
                thrusters: [(port, thrust.port / max_thrust), (starboard, thrust.starboard / max_thrust)],
                path: sim.trail(i).collect(),
                piecewise: sim.sampler().path(i).collect(),
                piecewise_carried: sim.label_sampler().map(|s| s.path(i).collect()),
                tracking_error: tick.distances[i].unwrap_or(f64::NAN),
                distribution_error: in_ring.and_then(|k| tick.distribution.get(k).copied()),
            })
        })
        .collect()
}

/// Arrow points for the flow entity: a 12 × 12 grid over the start region and a
/// quarter cell around it (advected kind only).
fn flow_grid(s: &Scenario, boundary: &[DVec2], starts: &[DVec2]) -> Option<Vec<DVec2>> {
    let BoundaryConfig::Advected { cell_size, .. } = &s.boundary else {
        return None;
    };
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for &p in boundary.iter().chain(starts) {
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
fn arrow_scale(s: &Scenario) -> f64 {
    match &s.boundary {
        BoundaryConfig::Advected { cell_size, strength, .. } if *strength > 0.0 => {
            0.12 * cell_size / strength
        }
        _ => 1.0,
    }
}
