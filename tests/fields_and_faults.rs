//! Boundary fields on their shipped scenarios, and the dropout fault.

mod common;

use boundary_fleet::field::{self, recorded};
use boundary_fleet::geometry::{is_simple, signed_area};

/// The shipped advected patch with a vertex budget of `budget`.
fn advected_dye_with_budget(budget: i64) -> boundary_fleet::scenario::Scenario {
    use boundary_fleet::scenario::BoundaryConfig;
    let mut s = common::scenario("advected-dye");
    let BoundaryConfig::Advected { max_vertices, .. } = &mut s.boundary else {
        panic!("advected-dye is advected")
    };
    *max_vertices = budget;
    s
}

/// Shipped scenario `name`, `duration` s long, with one GPS outage: `robot`'s fix
/// lost for `outage` s from `at`.
fn with_gps_outage(
    name: &str,
    duration: f64,
    robot: i64,
    at: f64,
    outage: f64,
) -> boundary_fleet::scenario::Scenario {
    use boundary_fleet::scenario::GpsOutageFault;
    let mut s = common::scenario(name);
    s.duration = duration;
    s.faults.gps_outage = vec![GpsOutageFault { robot, at, duration: outage }];
    s
}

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

/// Before a quiet robot left the piecewise boundary, a 30-s GPS outage of any one of
/// five robots stretched its successor's piece by a lap: label errors of 70 m and
/// δ mean 12–14 % for the rest of the run.
#[test]
fn a_gps_outage_leaves_the_labels_and_the_estimate_intact() {
    use boundary_fleet::scenario::{GpsOutageFault, NetworkConfig};
    let mut s = common::scenario("radio-ring");
    s.network = NetworkConfig::default();
    s.seed = 0;
    // Robot 4 is the leader, whose s the others' labels start from.
    for robot in [0, 2, 4] {
        s.faults.gps_outage = vec![GpsOutageFault { robot, at: 180.0, duration: 30.0 }];
        let out = common::run_with_history(&s);
        let label = out.summary.label_error_m.mean.unwrap();
        let (mean, max) = (out.summary.delta.mean.unwrap(), out.summary.delta.max.unwrap());
        assert!(label < 2.5, "robot {robot}: label error mean {label:.2} m");
        assert!(mean < 0.015 && max < 0.2, "robot {robot}: δ mean {mean:.4}, max {max:.4}");
        // After it, as good as before.
        let late: Vec<f64> = out.history.iter().filter(|r| r.t > 300.0).filter_map(|r| r.delta).collect();
        let worst = late.iter().copied().fold(0.0, f64::max);
        assert!(worst < 0.03, "robot {robot}: δ after the outage up to {worst:.4}");
    }
}

/// The leader and the robot after it out at once, and back at once: the leader's s
/// is placed from that robot's cut, and both came back with unlabelled paths, so
/// nothing was labelled again and the estimate stopped for good (first seen on
/// advected-dye with 4 boats, seed 8, from 766 s). Now the last robot whose path
/// carries s leads until the token has placed them.
#[test]
fn the_leader_and_its_successor_out_together_come_back_labelled() {
    use boundary_fleet::scenario::{GpsOutageFault, NetworkConfig};
    let mut s = common::scenario("radio-ring");
    s.network = NetworkConfig::default();
    s.seed = 0;
    s.faults.gps_outage = [0, 4].map(|robot| GpsOutageFault { robot, at: 180.0, duration: 30.0 }).to_vec();
    let out = common::run_with_history(&s);
    let late: Vec<f64> = out.history.iter().filter(|r| r.t > 300.0).filter_map(|r| r.delta).collect();
    let ticks = out.history.iter().filter(|r| r.t > 300.0).count();
    assert_eq!(late.len(), ticks, "an estimate at every tick after 300 s");
    let worst = late.iter().copied().fold(0.0, f64::max);
    assert!(worst < 0.03, "δ after the outages up to {worst:.4}");
    let share = out.summary.labelled_share.unwrap();
    assert!(share > 0.9, "labelled share {share:.3}");
}

/// Crossing samples come irregularly, so a boat that lost its fix was once left in
/// the piecewise boundary: after a 60-s outage its stale path was joined to its next
/// fix by a chord across the boundary, and over these 700 s δ reached 163 % (mean
/// 13.6 %; 8.0 % and 13.8 % without the outage). Then it left and rejoined as on the
/// clock: 10.9 % and 36 %. Now its old piece stays in until its predecessor passes
/// it, and the others' samples go on being labelled: 8.9 % and 18.5 %.
#[test]
fn a_gps_outage_with_crossing_samples_takes_the_boat_out_and_back() {
    use boundary_fleet::simulation::Simulation;
    let s = with_gps_outage("paper-analytic-boats", 700.0, 1, 500.0, 60.0);
    let mut sim = Simulation::new(&s).unwrap();
    sim.advance(540.0).unwrap();
    assert!(sim.sampler().is_away(1), "robot 1 quiet for 40 s");
    assert!(!sim.sampler().is_away(0) && !sim.sampler().is_away(2));
    sim.advance(100.0).unwrap();
    assert!(!sim.sampler().is_away(1), "robot 1 back 80 s after its fix returned");
    let out = sim.finish().unwrap();
    let (mean, max) = (out.summary.delta.mean.unwrap(), out.summary.delta.max.unwrap());
    assert!(mean < 0.095 && max < 0.21, "δ mean {mean:.4}, max {max:.4}");
}

/// A boat without a fix cannot measure its speed. Its speed loop once held the last
/// estimate, one noisy sample: over a 120-s outage boat 2 crept at 0.37 m/s, was
/// lapped by its neighbours, and came back out of its place in the ring (δ mean
/// 110 %, label error 10.9 m). Without a fix the loop holds the feed-forward.
#[test]
fn a_boat_without_a_fix_keeps_its_cruise_speed() {
    use boundary_fleet::simulation::Simulation;
    let s = with_gps_outage("paper-analytic-boats", 700.0, 2, 250.0, 120.0);
    let mut sim = Simulation::new(&s).unwrap();
    sim.advance(270.0).unwrap();
    let mut speeds = Vec::new();
    while sim.time() < 365.0 {
        sim.advance(1.0).unwrap();
        speeds.push(sim.true_state(2).velocity.length());
    }
    let mean = speeds.iter().sum::<f64>() / speeds.len() as f64;
    let cruise = s.fleet.speed;
    assert!((mean / cruise - 1.0).abs() < 0.1, "mean speed {mean:.3} m/s without a fix, cruise {cruise}");
    let out = sim.finish().unwrap();
    let (delta, label) = (out.summary.delta.mean.unwrap(), out.summary.label_error_m.mean.unwrap());
    assert!(delta < 0.13 && label < 1.6, "δ mean {delta:.4}, label error mean {label:.2} m");
}

/// A quiet robot's old piece is kept only between the neighbours it went quiet
/// between. Here its successor drops out a second after its fix is lost; kept, the
/// piece waited on a line the new successor's path never met, and δ reached 30 %
/// (5.6 % without keeping it).
#[test]
fn a_quiet_robots_piece_is_dropped_when_its_successor_drops_out() {
    use boundary_fleet::scenario::DropoutFault;
    let mut s = with_gps_outage("radio-ring", 420.0, 0, 180.0, 30.0);
    s.seed = 0;
    s.network.loss = 0.0;
    s.faults.dropout = vec![DropoutFault { robot: 1, at: 181.0 }];
    let out = common::run_with_history(&s);
    let (mean, max) = (out.summary.delta.mean.unwrap(), out.summary.delta.max.unwrap());
    assert!(mean < 0.012 && max < 0.07, "δ mean {mean:.4}, max {max:.4}");
}

/// The same once the piece is held: boat 0 of five goes quiet at 300 s and away at
/// 315 s, and its successor drops out at 318 s, while the piece is still being
/// passed. Kept on, it waited on a line the new successor's path never met: δ mean
/// 36.6 %, against 14.3 % (14.6 % when pieces were dropped at once; 6.5 % without
/// either fault).
#[test]
fn a_held_piece_is_dropped_when_the_ring_is_relinked() {
    use boundary_fleet::scenario::DropoutFault;
    let mut s = with_gps_outage("paper-analytic-boats", 600.0, 0, 300.0, 60.0);
    s.fleet.robots = 5;
    s.faults.dropout = vec![DropoutFault { robot: 1, at: 318.0 }];
    let out = common::run_with_history(&s);
    let mean = out.summary.delta.mean.unwrap();
    assert!(mean < 0.17, "δ mean {mean:.4}");
}

/// While a quiet boat's old piece is passed, the piecewise boundary stays closed and
/// the others' samples keep their labels. When the piece was dropped as the boat went
/// away, ℓ fell by a quarter (the stretch up to its last fix held by no path) and no
/// sample was labelled for 40 s, until its predecessor reached its successor's path.
#[test]
fn a_quiet_boats_old_piece_holds_its_stretch_until_it_is_passed() {
    use boundary_fleet::simulation::Simulation;
    let s = with_gps_outage("paper-analytic-boats", 600.0, 1, 500.0, 60.0);
    let mut sim = Simulation::new(&s).unwrap();
    sim.advance(499.0).unwrap();
    let before = sim.sampler().total_length();
    let (mut shortest, mut longest, mut most_behind) = (f64::INFINITY, 0.0f64, 0.0f64);
    let mut seen_away = false;
    while sim.time() < 556.0 {
        sim.advance(1.0).unwrap();
        seen_away |= sim.sampler().is_away(1);
        let length = sim.sampler().total_length();
        (shortest, longest) = (shortest.min(length), longest.max(length));
        for robot in [0, 2] {
            let newest =
                sim.window_samples().filter(|(r, _)| *r == robot).map(|(_, smp)| smp.t).fold(0.0, f64::max);
            most_behind = most_behind.max(sim.time() - newest);
        }
    }
    assert!(seen_away, "robot 1 went away");
    assert!(
        shortest > 0.9 * before && longest < 1.15 * before,
        "ℓ {shortest:.1}–{longest:.1} m, {before:.1} m before"
    );
    assert!(most_behind < 6.0, "the others' newest labelled sample fell {most_behind:.1} s behind");
}

#[test]
fn an_advected_patch_stays_within_its_vertex_budget() {
    let s = advected_dye_with_budget(300);
    let mut f = field::from_scenario(&s).unwrap();
    let (mut most, mut t) = (0, 0.0);
    let first_perimeter = boundary_fleet::geometry::perimeter(&f.polygon(0.0));
    let mut last_perimeter = first_perimeter;
    while t <= 3600.0 {
        f.advance_to(t);
        let poly = f.polygon(t);
        most = most.max(poly.len());
        last_perimeter = boundary_fleet::geometry::perimeter(&poly);
        t += 60.0;
    }
    // Unbudgeted, this hour takes the contour from 393 to about 1 400 vertices.
    assert!(most <= 330, "{most} vertices, budget 300");
    // The flow still draws the patch out; the budget only coarsens it.
    assert!(last_perimeter > 2.0 * first_perimeter, "{last_perimeter} vs {first_perimeter}");
}

#[test]
fn an_advected_contour_that_crosses_itself_is_redrawn_and_keeps_its_area() {
    use boundary_fleet::metrics::delta::valid_area;
    // 300 vertices: past the budget from about 20 minutes; the chords first cut
    // across a filament at about 93 minutes. The flow is incompressible, so the
    // patch's area (1520.4 m²) is the reference, until the patch splits (at about
    // 143 minutes, after this test's end).
    let s = advected_dye_with_budget(300);
    let mut f = field::from_scenario(&s).unwrap();
    let area0 = valid_area(&f.polygon(0.0));
    let (mut t, mut warnings, mut checked) = (0.0, Vec::new(), 0);
    while t < 8000.0 {
        t += 0.25;
        f.advance_to(t);
        warnings.extend(f.take_warnings());
        if !warnings.is_empty() && (t % 60.0).abs() < 1e-9 {
            let area = valid_area(&f.polygon(t));
            assert!((area / area0 - 1.0).abs() < 5e-3, "area {area:.1} at {t} s, {area0:.1} at first");
            checked += 1;
        }
    }
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].1.contains("crossed itself") && warnings[0].0 > 3600.0, "{warnings:?}");
    assert!(checked > 20 && is_simple(&f.polygon(t)));
}

#[test]
fn a_patch_that_comes_apart_keeps_every_piece() {
    use boundary_fleet::metrics::delta::valid_area;
    // With 300 vertices the patch comes apart at about 143 minutes (the largest
    // piece alone would be 1292 of 1526 m²).
    let s = advected_dye_with_budget(300);
    let mut f = field::from_scenario(&s).unwrap();
    let area0 = valid_area(&f.polygon(0.0));
    let mut t = 0.0;
    let mut apart = None;
    while t < 10_800.0 {
        t += 0.25;
        f.advance_to(t);
        if f.take_warnings().iter().any(|w| w.1.contains("came apart")) {
            apart = Some(t);
        }
        if apart.is_some_and(|at| t >= at + 600.0) {
            break;
        }
    }
    let at = apart.expect("the patch comes apart within three hours");
    assert!(at > 7200.0, "came apart at {at} s");
    // Ten minutes on, the pieces are all there: the area is the patch's.
    let area = valid_area(&f.polygon(t));
    assert!((area / area0 - 1.0).abs() < 0.01, "area {area:.1} at {t} s, {area0:.1} at first");
}

#[test]
fn a_run_whose_true_boundary_crosses_itself_warns_once() {
    // Its contour first crosses itself at 2100 s.
    let mut s = advected_dye_with_budget(40);
    s.duration = 2150.0;
    let out = common::run_with_history(&s);
    let warned: Vec<_> = out.events.iter().filter(|e| e.text.contains("crossed itself")).collect();
    assert_eq!(warned.len(), 1, "{warned:?}");
    assert!(warned[0].warning && warned[0].t >= 2100.0, "{:?}", warned[0]);
    // The shipped budget: no such warning.
    let plain = common::run_with_history(&common::scenario("advected-dye"));
    assert!(!plain.events.iter().any(|e| e.text.contains("crossed itself")));
}
