//! Boundary fields on their shipped scenarios, and the dropout fault.

mod common;

use boundary_fleet::field::{self, recorded};
use boundary_fleet::geometry::{is_simple, signed_area};

#[test]
fn shipped_recording_is_the_documented_synthetic_one() {
    let shipped = std::fs::read_to_string(common::repo().join("assets/recorded-dye.csv")).unwrap();
    assert_eq!(
        shipped,
        recorded::synthetic::csv(),
        "regenerate with `cargo run --release --example make_recorded_dye`"
    );
}

#[test]
fn advected_patch_keeps_its_area_and_stays_simple() {
    let s = common::scenario("advected-dye");
    let mut f = field::from_scenario(&s).unwrap();
    f.advance_to(0.0);
    let a0 = signed_area(&f.polygon(0.0));
    let p0 = boundary_fleet::geometry::perimeter(&f.polygon(0.0));
    let mut max_perimeter: f64 = 0.0;
    let mut t = 0.0;
    while t <= s.duration {
        f.advance_to(t);
        let poly = f.polygon(t);
        let a = signed_area(&poly);
        assert!((a - a0).abs() / a0 < 0.02, "t = {t}: area {a} vs {a0}");
        assert!(is_simple(&poly), "t = {t}: not simple");
        max_perimeter = max_perimeter.max(boundary_fleet::geometry::perimeter(&poly));
        t += 20.0;
    }
    // The flow really deforms it: the perimeter grows (a circle has the least perimeter).
    assert!(max_perimeter > 1.05 * p0, "{max_perimeter} vs {p0}");
}

#[test]
fn dropout_relinks_the_ring_and_estimation_continues() {
    let s = common::scenario("fault-dropout");
    let out = common::run_with_history(&s);
    assert!(out.events.iter().any(|e| (e.t - 200.0).abs() < 0.2
        && e.warning
        && e.text.contains("robot 2 dropped out; ring re-linked 1 -> 3")));
    assert_eq!(out.summary.active_robots, 4);
    assert!(out.summary.ring_resent > 0, "5% message loss is resent");
    let after: Vec<f64> = out.history.iter().filter(|r| r.t > 260.0).filter_map(|r| r.delta).collect();
    assert!(after.len() > 100, "estimates continue after the dropout");
    let worst = after.iter().copied().fold(0.0, f64::max);
    assert!(worst < 0.06, "worst δ after dropout {worst:.3}");
    assert!(out.history.last().unwrap().tracking_error.len() == 4);
}
