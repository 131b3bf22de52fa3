//! Whole runs: real-time factor by scenario, and how wall time grows with fleet size.
//! Each case also prints its real-time factor (simulated s per wall s).

use std::path::PathBuf;

use boundary_fleet::recording::Sinks;
use boundary_fleet::runner::{self, RunOptions};
use boundary_fleet::scenario::Scenario;
use criterion::{Criterion, criterion_group, criterion_main};

fn scenario(name: &str) -> Scenario {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(format!("{name}.toml"));
    Scenario::load(&p).unwrap()
}

fn run_once(s: &Scenario, rrd: bool) -> f64 {
    let sinks = if rrd {
        Sinks {
            rrd: Some(std::env::temp_dir().join(format!("bench-{}-{}.rrd", s.name, s.robots()))),
            ..Default::default()
        }
    } else {
        Sinks::default()
    };
    let out = runner::run(s, &RunOptions { sinks, ..Default::default() }).unwrap();
    out.summary.realtime_factor
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("runs");
    g.sample_size(10);

    let mut pa9 = scenario("paper-analytic");
    pa9.fleet.robots = 9;
    pa9.estimator.window = 60 * 9; // 60 samples per robot
    println!("realtime_factor paper-analytic n=9 with recording: {:.0}x", run_once(&pa9, true));
    g.bench_function("paper-analytic n=9 420 s, recording", |b| b.iter(|| run_once(&pa9, true)));

    for n in [3usize, 10] {
        let mut adv = scenario("advected-dye");
        adv.fleet.robots = n as i64;
        println!("realtime_factor advected-dye physics n={n} with recording: {:.0}x", run_once(&adv, true));
        g.bench_function(format!("advected-dye n={n} 480 s, recording"), |b| b.iter(|| run_once(&adv, true)));
    }

    let large = scenario("large-fleet");
    println!("realtime_factor large-fleet n=100 with recording: {:.0}x", run_once(&large, true));
    g.bench_function("large-fleet n=100 260 s, recording", |b| b.iter(|| run_once(&large, true)));

    // Fleet size: robots share the loop, so they slow down as there are more of them
    // (the paper's trade-off), keeping about four samples between neighbours. Each
    // robot's window covers 60 s (the fleet's window is k = 120 n samples).
    for n in [3usize, 9, 30, 100] {
        let mut s = scenario("paper-analytic");
        s.fleet.robots = n as i64;
        s.fleet.spread_fraction = 1.0;
        s.fleet.speed = (120.0 / n as f64).min(20.0);
        s.estimator.window = 120 * n as i64;
        s.duration = 200.0;
        let rf = run_once(&s, false);
        println!("scaling paper-analytic 200 s n={n}: {:.3} s wall ({rf:.0}x)", 200.0 / rf);
        g.bench_function(format!("scaling n={n} 200 s, no recording"), |b| b.iter(|| run_once(&s, false)));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
