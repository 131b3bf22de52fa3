//! The floor that the fleet's common GPS bias puts under δ.
//!
//! Each boat's receiver has its own slowly drifting bias. Against its neighbours'
//! view of the same stretch of boundary a boat can learn its bias relative to the
//! fleet (`estimator.relative_gps_bias`), but the fleet's mean bias moves every
//! sample, and the estimate, together: nothing the fleet senses can see it. So an
//! estimate that were otherwise perfect would be the truth shifted by that mean,
//! and its δ is the floor printed here, tick by tick, beside the run's own δ.
//! `--` arguments: [SCENARIO] [SEED].
//! `cargo run --release --example bias_floor -- scenarios/paper-analytic-boats.toml`
use std::path::Path;

use boundary_fleet::geometry::DVec2;
use boundary_fleet::metrics::delta;
use boundary_fleet::scenario::Scenario;
use boundary_fleet::simulation::Simulation;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arg = |i: usize| std::env::args().nth(i);
    let path = arg(1).unwrap_or_else(|| "scenarios/paper-analytic-boats.toml".into());
    let mut scenario = Scenario::load(Path::new(&path))?;
    if let Some(seed) = arg(2) {
        scenario.seed = seed.parse()?;
    }
    let mut sim = Simulation::new(&scenario)?;
    let (mut floor_sum, mut delta_sum, mut ticks) = (0.0, 0.0, 0usize);
    let mut bias_sum = 0.0;
    println!("{:>7} {:>14} {:>9} {:>9}", "t (s)", "mean bias (m)", "floor", "delta");
    while !sim.is_finished() {
        sim.advance(scenario.sample_period.max(1.0))?;
        let active: Vec<usize> = (0..sim.robots()).filter(|&i| sim.is_active(i)).collect();
        let mean_bias = active.iter().map(|&i| sim.gps_bias(i)).sum::<DVec2>() / active.len().max(1) as f64;
        let truth = sim.truth();
        let shifted: Vec<DVec2> = truth.iter().map(|&p| p + mean_bias).collect();
        let floor = delta(&truth, &shifted);
        // Over the ticks that have an estimate, as the run's δ mean is.
        let Some(d) = sim.last_row().and_then(|r| r.delta) else { continue };
        floor_sum += floor;
        delta_sum += d;
        bias_sum += mean_bias.length();
        ticks += 1;
        if ticks % 60 == 1 {
            println!(
                "{:7.1} {:14.3} {:8.2}% {:8.2}%",
                sim.time(),
                mean_bias.length(),
                100.0 * floor,
                100.0 * d
            );
        }
    }
    let n = ticks.max(1) as f64;
    println!(
        "over {ticks} ticks with an estimate: mean |bias| {:.3} m, floor {:.2} %, delta {:.2} %",
        bias_sum / n,
        100.0 * floor_sum / n,
        100.0 * delta_sum / n
    );
    Ok(())
}
