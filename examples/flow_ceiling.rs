//! How well an estimate carried by the water could forecast, with the current known.
//!
//! Runs a scenario and, at every tick with an estimate, carries its curve one
//! horizon ahead three ways, each scored against the truth when its time comes:
//! - held (persistence);
//! - through the true current, frozen at the tick (fourth-order Runge–Kutta);
//! - through the flow fitted (`estimation::flow`) to noise-free readings at the
//!   boats' fixes, every tick, of the last `flow_window` seconds: the model's own error.
//!
//! The run's own forecast, from its boats' noisy meters, is in its summary.
//! `--` arguments: [SCENARIO]. `cargo run --release --example flow_ceiling`
use std::collections::VecDeque;
use std::path::Path;

use boundary_fleet::estimation::flow::{FlowPair, FlowReading, FlowWindow, Frame};
use boundary_fleet::geometry::DVec2;
use boundary_fleet::metrics::delta;
use boundary_fleet::scenario::Scenario;
use boundary_fleet::simulation::Simulation;

/// Runge–Kutta steps over one horizon.
const STEPS: usize = 6;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).unwrap_or_else(|| "scenarios/advected-dye.toml".into());
    let scenario = Scenario::load(Path::new(&path))?;
    let span = scenario.estimator.flow_window;
    let tick = 1.0 / scenario.recording.rate;
    let mut sim = Simulation::new(&scenario)?;
    let h = sim.forecast_horizon();
    let lag = (h / tick).round() as usize;
    let mut windows = vec![FlowWindow::new(span); sim.robots()];
    // Per tick: the estimate, carried by the true current, and by the fitted flow.
    let mut pending: VecDeque<Option<[Vec<DVec2>; 3]>> = VecDeque::new();
    let mut sums = [0.0; 3];
    let mut scored = 0usize;
    while !sim.is_finished() {
        sim.advance(tick)?;
        let t = sim.time();
        for (i, w) in windows.iter_mut().enumerate() {
            if let Some(p) = sim.sensed(i).and_then(|r| r.fix) {
                w.push(FlowReading { t, p, v: sim.current(p) });
            }
            w.prune(t);
        }
        let truth = sim.truth();
        if pending.len() == lag {
            if let Some(curves) = pending.pop_front().flatten() {
                for (sum, c) in sums.iter_mut().zip(&curves) {
                    *sum += delta(&truth, c);
                }
                scored += 1;
            }
        }
        let full = sim.last_row().is_some_and(|r| r.delta.is_some());
        let Some(estimate) = sim.estimate(scenario.estimator.points as usize).filter(|_| full) else {
            pending.push_back(None);
            continue;
        };
        let dt = h / STEPS as f64;
        let exact: Vec<DVec2> = estimate
            .iter()
            .map(|&x0| {
                let mut x = x0;
                for _ in 0..STEPS {
                    let k1 = sim.current(x);
                    let k2 = sim.current(x + k1 * (dt / 2.0));
                    let k3 = sim.current(x + k2 * (dt / 2.0));
                    let k4 = sim.current(x + k3 * dt);
                    x += (k1 + 2.0 * k2 + 2.0 * k3 + k4) * (dt / 6.0);
                }
                x
            })
            .collect();
        let centre = estimate.iter().copied().sum::<DVec2>() / estimate.len() as f64;
        let scale = estimate.iter().map(|p| p.distance(centre)).fold(0.0, f64::max);
        let frame = Frame { centre, scale, t_ref: t, t_scale: span };
        let mut sum = FlowPair::new();
        for w in &windows {
            sum.merge(&w.pair(frame));
        }
        let fitted = match sum.solve(frame) {
            Some(flow) => estimate.iter().map(|&x| flow.carried(x, t, h)).collect(),
            None => estimate.clone(),
        };
        pending.push_back(Some([estimate, exact, fitted]));
    }
    let n = scored.max(1) as f64;
    println!("{scored} forecasts of {h} s scored (δ mean):");
    println!("  persistence                          {:6.2} %", 100.0 * sums[0] / n);
    println!("  carried by the true current, frozen  {:6.2} %", 100.0 * sums[1] / n);
    println!("  carried by the flow fitted to noise-free readings {:6.2} %", 100.0 * sums[2] / n);
    Ok(())
}
