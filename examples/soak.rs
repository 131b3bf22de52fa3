//! The soak benchmark: a long run with recording, its memory and file size as it
//! goes. `--` arguments: SCENARIO [HOURS] [footer|no-footer]. Prints, every
//! simulated half hour, the resident memory (and its peak) and the .rrd's size;
//! Linux only (it reads /proc/self/status).
//! `cargo run --release --example soak -- scenarios/advected-dye.toml 6 no-footer`
use boundary_fleet::recording::Sinks;
use boundary_fleet::runner::RecordingObserver;
use boundary_fleet::scenario::Scenario;
use boundary_fleet::simulation::Simulation;

/// (resident, peak resident) in MB.
fn memory_mb() -> (f64, f64) {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let field = |name: &str| {
        status
            .lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|kb| kb.parse::<f64>().ok())
            .map_or(f64::NAN, |kb| kb / 1024.0)
    };
    (field("VmRSS:"), field("VmHWM:"))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(path) = args.get(1) else {
        eprintln!("usage: soak SCENARIO [HOURS] [footer|no-footer]");
        std::process::exit(2);
    };
    let mut s = Scenario::load(std::path::Path::new(path)).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let hours: f64 = args.get(2).map_or(6.0, |h| h.parse().expect("HOURS is a number"));
    s.duration = hours * 3600.0;
    s.recording.footer = args.get(3).is_none_or(|f| f != "no-footer");
    // A long mission goes on without a boat that lost the patch.
    s.fleet.lost_boat = boundary_fleet::scenario::LostBoat::DropOut;
    let rrd = std::env::temp_dir().join(format!("soak-{}.rrd", s.name));
    let mut sim = Simulation::new(&s).expect("scenario runs");
    let sinks = Sinks { rrd: Some(rrd.clone()), ..Default::default() };
    sim.add_observer(Box::new(RecordingObserver::open(&sim, &sinks).expect("recording opens")));
    let started = std::time::Instant::now();
    println!(
        "{}: {hours} h simulated, footer {}, lost boats drop out, to {}",
        s.name,
        s.recording.footer,
        rrd.display()
    );
    println!("{:>8} {:>8} {:>10} {:>10} {:>10}", "sim h", "wall s", "RSS MB", "peak MB", "rrd MB");
    let report = |sim: &Simulation| {
        let (rss, peak) = memory_mb();
        let size = std::fs::metadata(&rrd).map_or(0.0, |m| m.len() as f64 / 1e6);
        let wall = started.elapsed().as_secs_f64();
        println!("{:>8.2} {:>8.0} {:>10.1} {:>10.1} {:>10.1}", sim.time() / 3600.0, wall, rss, peak, size);
    };
    let mut seen = 0;
    while !sim.is_finished() {
        if let Err(e) = sim.advance(1800.0) {
            report(&sim);
            eprintln!("error: {e}");
            std::process::exit(1);
        }
        report(&sim);
        for e in sim.events()[seen..].iter().filter(|e| e.warning) {
            println!("  t = {:.0} s: {}", e.t, e.text);
        }
        seen = sim.events().len();
    }
    let out = sim.finish().expect("recording closes");
    report_final(&out.summary, &rrd);
}

fn report_final(summary: &boundary_fleet::simulation::Summary, rrd: &std::path::Path) {
    let (_, peak) = memory_mb();
    let size = std::fs::metadata(rrd).map_or(0.0, |m| m.len() as f64 / 1e6);
    println!(
        "peak RSS {peak:.1} MB, .rrd {size:.1} MB, {:.0}x real time, δ mean {:.2} %",
        summary.realtime_factor,
        100.0 * summary.delta.mean.unwrap_or(f64::NAN)
    );
}
