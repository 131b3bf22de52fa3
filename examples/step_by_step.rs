//! Drive a run from your own code: load the paper's scenario, advance it 10 s at
//! a time for 200 s, and print what the fleet sees at each advance.
//!
//! `cargo run --release --example step_by_step`

use std::path::Path;

use boundary_fleet::scenario::Scenario;
use boundary_fleet::simulation::Simulation;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper-analytic.toml");
    let mut scenario = Scenario::load(&path)?;
    scenario.duration = 200.0;
    let mut sim = Simulation::new(&scenario)?;
    println!("{:>7}  {:>15}  {:>22}", "t (s)", "delta", "boat 0 (m)");
    while !sim.is_finished() {
        sim.advance(10.0)?;
        // Before every window is full the estimate is an early one, of a lowered degree.
        let delta = match sim.last_row().map(|r| (r.delta, r.early_delta)) {
            Some((Some(d), _)) => format!("{:.3}%", 100.0 * d),
            Some((None, Some(d))) => format!("{:.3}% early", 100.0 * d),
            _ => "none yet".to_string(),
        };
        let p = sim.true_state(0).position;
        println!("{:7.1}  {delta:>15}  ({:9.3}, {:9.3})", sim.time(), p.x, p.y);
    }
    let out = sim.finish()?;
    match out.summary.delta.mean {
        Some(m) => println!("delta mean {:.3}%", 100.0 * m),
        None => println!("delta mean n/a"),
    }
    Ok(())
}
