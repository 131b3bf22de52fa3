//! Whole runs: real-time factor by scenario, and how wall time grows with fleet size.
//! Each case also prints its real-time factor (simulated s per wall s), and the
//! recorded ones what the recording costs.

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

/// What recording adds to a run's wall time: the median, over `pairs` runs without
/// and with it one after the other, of the second's wall time over the first's, less
/// one. Pairs, because the shared machine's speed drifts more than the cost.
fn recording_cost(s: &Scenario, pairs: usize) -> f64 {
    let mut ratios: Vec<f64> = (0..pairs).map(|_| run_once(s, false) / run_once(s, true) - 1.0).collect();
    ratios.sort_by(f64::total_cmp);
    ratios[pairs / 2]
}

fn print_recording_cost(label: &str, s: &Scenario) {
    let pairs = 7;
    println!("recording cost {label}: {:+.0} % (median of {pairs} pairs)", 100.0 * recording_cost(s, pairs));
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("runs");
    g.sample_size(10);

    let mut pa9 = scenario("paper-analytic");
    pa9.fleet.robots = 9;
    pa9.estimator.window = 60 * 9; // 60 samples per robot
    println!("realtime_factor paper-analytic n=9 with recording: {:.0}x", run_once(&pa9, true));
    print_recording_cost("paper-analytic n=9", &pa9);
    g.bench_function("paper-analytic n=9 420 s, recording", |b| b.iter(|| run_once(&pa9, true)));
    g.bench_function("paper-analytic n=9 420 s, no recording", |b| b.iter(|| run_once(&pa9, false)));

    for n in [3usize, 10] {
        let mut adv = scenario("advected-dye");
        adv.fleet.robots = n as i64;
        println!("realtime_factor advected-dye physics n={n} with recording: {:.0}x", run_once(&adv, true));
        if n == 3 {
            print_recording_cost("advected-dye n=3", &adv);
        }
        g.bench_function(format!("advected-dye n={n} 480 s, recording"), |b| b.iter(|| run_once(&adv, true)));
    }

    let large = scenario("large-fleet");
    println!("realtime_factor large-fleet n=100 with recording: {:.0}x", run_once(&large, true));
    print_recording_cost("large-fleet n=100", &large);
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
