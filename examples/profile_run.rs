//! Where a run's time goes: one run without recording and one with, each stage's
//! wall time side by side. `--` arguments: SCENARIO [ROBOTS] [REPEATS]; with
//! repeats, each figure is the fastest of them (the least disturbed by other load).
//! `cargo run --release --example profile_run -- scenarios/paper-analytic.toml 9 3`
use boundary_fleet::recording::Sinks;
use boundary_fleet::runner::{self, RunOptions};
use boundary_fleet::scenario::Scenario;
use boundary_fleet::simulation::{RunOutput, Stage};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(path) = args.get(1) else {
        eprintln!("usage: profile_run SCENARIO [ROBOTS] [REPEATS]");
        std::process::exit(2);
    };
    let mut s = match Scenario::load(std::path::Path::new(path)) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    if let Some(n) = args.get(2) {
        s.fleet.robots = n.parse().expect("ROBOTS is a whole number");
    }
    let repeats: usize = args.get(3).map_or(1, |r| r.parse().expect("REPEATS is a whole number"));
    let rrd = std::env::temp_dir().join("profile_run.rrd");
    // The two kinds of run alternate, so that a drift of the machine's speed
    // (a shared one drifts by tens of percent) falls on both alike.
    let once = |sinks: Sinks| runner::run(&s, &RunOptions { sinks, ..Default::default() }).expect("run");
    let faster = |a: RunOutput, b: RunOutput| if b.summary.wall_s < a.summary.wall_s { b } else { a };
    let to_file = || Sinks { rrd: Some(rrd.clone()), ..Default::default() };
    let (mut plain, mut recorded) = (once(Sinks::default()), once(to_file()));
    for _ in 1..repeats {
        plain = faster(plain, once(Sinks::default()));
        recorded = faster(recorded, once(to_file()));
    }
    println!("{} with {} robots, {:.0} s simulated", s.name, s.robots(), s.duration);
    println!("{:<14} {:>12} {:>16}", "stage", "no recording", "with recording");
    for stage in Stage::ALL {
        let (a, b) = (plain.stage_times.get(stage), recorded.stage_times.get(stage));
        println!("{:<14} {:>10.3} s {:>14.3} s", stage.name(), a.as_secs_f64(), b.as_secs_f64());
    }
    for (label, out) in [("no recording", &plain), ("with recording", &recorded)] {
        println!(
            "{label}: {:.3} s wall ({:.3} s in stages), {:.0}x real time",
            out.summary.wall_s,
            out.stage_times.total().as_secs_f64(),
            out.summary.realtime_factor
        );
    }
    let size = std::fs::metadata(&rrd).map_or(0, |m| m.len());
    println!(
        "recording: {:.1} MB, +{:.0} % wall time",
        size as f64 / 1e6,
        100.0 * (recorded.summary.wall_s / plain.summary.wall_s - 1.0)
    );
}
