//! Time the stages of a run: with and without recording.
//! `cargo run --release --example profile_run -- scenarios/paper-analytic.toml 9`
use boundary_fleet::recording::Sinks;
use boundary_fleet::runner::{self, RunOptions};
use boundary_fleet::scenario::Scenario;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut s = Scenario::load(std::path::Path::new(&args[1])).expect("scenario");
    if let Some(n) = args.get(2) {
        s.fleet.robots = n.parse().expect("robots");
    }
    let none = runner::run(&s, &RunOptions::default()).expect("run");
    println!("no recording:   {:.2} s wall, {:.0}x", none.summary.wall_s, none.summary.realtime_factor);
    let rrd = std::env::temp_dir().join("profile_run.rrd");
    let rec = runner::run(
        &s,
        &RunOptions { sinks: Sinks { rrd: Some(rrd), ..Default::default() }, ..Default::default() },
    )
    .expect("run");
    println!("with recording: {:.2} s wall, {:.0}x", rec.summary.wall_s, rec.summary.realtime_factor);
}
