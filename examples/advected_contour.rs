//! How an advected patch's contour holds up over a long run, without boats: its
//! vertex count, whether it is simple, its area (the flow conserves it) and the
//! time to convert and measure it as δ's true region, every STEP seconds, with the
//! field's warnings (redrawn where it crossed, splits) as they come.
//! `--` arguments: [MAX_VERTICES] [STEP_S] [HOURS] [SCENARIO].
//! `cargo run --release --example advected_contour -- 4000 1800 6`
use boundary_fleet::field::advected::CONTOUR_STEP;
use boundary_fleet::field::from_scenario;
use boundary_fleet::metrics::TrueRegion;
use boundary_fleet::scenario::{BoundaryConfig, Scenario};

fn main() {
    let arg = |i: usize| std::env::args().nth(i);
    let number = |i: usize, default: f64| arg(i).map_or(default, |v| v.parse().expect("a number"));
    let path = arg(4).unwrap_or_else(|| "scenarios/advected-dye.toml".into());
    let mut s = Scenario::load(std::path::Path::new(&path)).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let BoundaryConfig::Advected { max_vertices, .. } = &mut s.boundary else {
        eprintln!("{path}: boundary.kind must be \"advected\"");
        std::process::exit(2)
    };
    *max_vertices = number(1, *max_vertices as f64) as i64;
    let (step, hours) = (number(2, 1800.0), number(3, 6.0));
    let mut field = from_scenario(&s).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    println!("{:>7} {:>9} {:>7} {:>10} {:>10}", "h", "vertices", "simple", "area m²", "region ms");
    let mut t = 0.0;
    while t <= hours * 3600.0 {
        // In the contour's own steps, as a run advances it.
        let mut u = (t - step).max(0.0);
        while u < t {
            u = (u + CONTOUR_STEP).min(t);
            field.advance_to(u);
        }
        field.advance_to(t);
        for (at, text) in field.take_warnings() {
            println!("  t = {at:.0} s: {text}");
        }
        let p = field.polygon(t);
        let started = std::time::Instant::now();
        let region = TrueRegion::new(&p);
        let ms = started.elapsed().as_secs_f64() * 1e3;
        let simple = boundary_fleet::geometry::is_simple(&p);
        println!("{:>7.2} {:>9} {:>7} {:>10.1} {:>10.2}", t / 3600.0, p.len(), simple, region.area(), ms);
        t += step;
    }
}
