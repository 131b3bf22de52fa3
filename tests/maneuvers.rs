//! The `otter` preset against Fossen's Otter model (issue 13's goals), on the shipped
//! maneuver files.
//!
//! Reference: `otter.py` of github.com/cybergalactic/PythonVehicleSimulator at commit
//! c717e073d7a839dcb5956cf20c595132f1fa249a, reduced to surge, sway and yaw (the
//! payload's horizontal force left out) and integrated with RK4 at 1 ms by
//! `assets/otter-reference/run.py`, which drives the same maneuvers (same thrust,
//! same switching rule, same 30 s means).

mod common;

use boundary_fleet::maneuver::{self, Maneuver, ManeuverSummary};

fn run(name: &str) -> ManeuverSummary {
    let m = Maneuver::load(&common::repo().join("maneuvers").join(format!("{name}.toml"))).unwrap();
    maneuver::run(&m).unwrap().summary
}

fn within_percent(what: &str, got: f64, want: f64, percent: f64) {
    let err = 100.0 * (got - want).abs() / want.abs();
    assert!(err <= percent, "{what}: {got} vs reference {want}: {err:.2} % off (goal {percent} %)");
}

fn within(what: &str, got: f64, want: f64, tol: f64, unit: &str) {
    assert!((got - want).abs() <= tol, "{what}: {got} vs reference {want} (goal ±{tol} {unit})");
}

#[test]
fn speed_step_reaches_the_reference_steady_speed() {
    let s = run("otter-speed-step");
    within_percent("steady surge", s.steady_surge_mps, 3.086348423321354, 3.0);
    within_percent("steady speed", s.steady_speed_mps, 3.086348423321354, 3.0);
    assert_eq!(s.turning_radius_m, None);
}

#[test]
fn turning_circle_matches_the_reference_radius_yaw_rate_and_drift() {
    let s = run("otter-turning");
    within_percent("steady speed", s.steady_speed_mps, 2.2108119711350187, 3.0);
    within_percent("turning radius", s.turning_radius_m.unwrap(), 8.033041596176844, 6.0);
    within_percent("steady yaw rate", s.steady_yaw_rate_deg_s, -15.76864674811605, 6.0);
    within("drift angle", s.drift_angle_deg, 5.712204579836292, 2.0, "deg");
}

#[test]
fn zigzag_matches_the_reference_first_overshoot_and_period() {
    let s = run("otter-zigzag-20-20");
    let z = s.zigzag.expect("a zig-zag has zig-zag figures");
    within("first overshoot", z.zigzag_overshoots_deg[0], 8.08427588483546, 2.0, "deg");
    within_percent("period", z.zigzag_period_s.unwrap(), 9.888111111111112, 10.0);
}
