//! Boats with physics: tracking a boundary, surviving faults, and the paper's
//! real-boat results on the shipped scenarios.

mod common;

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use boundary_fleet::runner::{self, RunOptions};
use boundary_fleet::scenario::{LostBoat, Scenario};
use boundary_fleet::simulation::{Event, MetricRow, Observer, RunError, Simulation};

/// A static circle of radius 20 m (an advected patch in still water).
fn circle_scenario(extra: &str) -> String {
    format!(
        r#"
name = "circle"
duration = 300.0
dt = 0.05
sample_period = 1.0
seed = 1
[boundary]
kind = "advected"
center = [0.0, 0.0]
radius = 20.0
cell_size = 100.0
strength = 0.0
[fleet]
robots = 1
mode = "physics"
speed = 1.0
gain = 0.0
start = [[25.0, 0.0]]
[boat]
preset = "heron"
[sensing]
bow_offset = 1.5
[estimator]
fourier = 4
poly = 0
window = 100
{extra}
"#
    )
}

fn mean_tracking(rows: &[MetricRow], from: f64) -> f64 {
    let v: Vec<f64> =
        rows.iter().filter(|r| r.t >= from).flat_map(|r| r.tracking_error.iter().copied()).collect();
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn heron_reaches_a_circle_and_circulates_counter_clockwise() {
    let s = common::scenario_from(&circle_scenario(""));
    let out = common::run_with_history(&s);
    // It starts 5 m outside and reaches the edge.
    assert!((out.history[0].tracking_error[0] - 5.0).abs() < 1e-6);
    let reached = out.history.iter().find(|r| r.tracking_error[0] < 0.5).expect("reaches the boundary").t;
    assert!(reached < 60.0, "reached at {reached}");
    // Bound: mean |distance| over the 300 s below 1.0 m (hull 1.35 m, sensor 1.5 m ahead).
    let mean = mean_tracking(&out.history, 0.0);
    assert!(mean < 1.0, "mean tracking error {mean:.3} m");
    // Counter-clockwise: the enclosure happened, which needs a closed CCW loop, and the
    // summary counted a lap's worth of samples.
    assert!(out.summary.enclosed_at_s.is_some());
}

#[test]
fn otter_reaches_the_circle_and_tracks_it_as_closely() {
    // The Otter preset's tracker turn rate and gains (not from otter.py) on the same test.
    let s = common::scenario_from(&circle_scenario("").replace("preset = \"heron\"", "preset = \"otter\""));
    assert_eq!(s.boat.preset.as_deref(), Some("otter"));
    let out = common::run_with_history(&s);
    let reached = out.history.iter().find(|r| r.tracking_error[0] < 0.5).expect("reaches the boundary").t;
    assert!(reached < 60.0, "reached at {reached}");
    let mean = mean_tracking(&out.history, 0.0);
    assert!(mean < 1.0, "mean tracking error {mean:.3} m");
    assert!(out.summary.enclosed_at_s.is_some());
}

#[test]
fn tracking_survives_gps_outage_stuck_thruster_and_strong_current() {
    let top = boundary_fleet::boats::hull::BoatParams::heron().top_speed();
    let faults = format!(
        r#"
[[faults.gps_outage]]
robot = 0
at = 100.0
duration = 5.0
[[faults.thruster_stuck]]
robot = 0
side = "port"
at = 150.0
duration = 30.0
[[faults.current]]
at = 200.0
duration = 100.0
velocity = [{:.3}, 0.0]
"#,
        top / 3.0
    );
    let s = common::scenario_from(&circle_scenario(&faults));
    let out = common::run_with_history(&s);
    let texts: Vec<&str> = out.events.iter().map(|e| e.text.as_str()).collect();
    assert!(texts.iter().any(|t| t.contains("GPS outage begins")));
    assert!(texts.iter().any(|t| t.contains("stuck")));
    // Never diverges: every boat stays within a few metres through every fault.
    let worst = out
        .history
        .iter()
        .filter(|r| r.t > 60.0)
        .flat_map(|r| r.tracking_error.iter().copied())
        .fold(0.0, f64::max);
    assert!(worst < 8.0, "worst tracking error {worst:.2} m");
    assert!(
        mean_tracking(&out.history, 200.0) < 3.0,
        "current phase mean {:.2}",
        mean_tracking(&out.history, 200.0)
    );
}

fn after_first_full_window(rows: &[MetricRow]) -> Vec<&MetricRow> {
    let start = rows.iter().position(|r| r.windows_full && r.delta.is_some()).expect("windows fill");
    rows[start..].iter().collect()
}

/// Paper Fig. 11 (δ "generally under 13 %" for three real boats) and Sec. 6.2 (the
/// polygon baseline's error is larger), on a shipped physics scenario.
fn under_13_percent_and_beats_baseline(name: &str) {
    let s = common::scenario(name);
    let out = common::run_with_history(&s);
    let rows = after_first_full_window(&out.history);
    assert!(rows.len() > 100, "{name}: {} evaluations", rows.len());
    assert!(rows.iter().all(|r| r.delta.is_some()), "{name}: an estimate at every tick");
    let worst = rows.iter().filter_map(|r| r.delta).fold(0.0, f64::max);
    assert!(worst < 0.13, "{name}: worst δ {worst:.3}");
    let mean = |f: fn(&MetricRow) -> Option<f64>| {
        let v: Vec<f64> = rows.iter().filter_map(|r| f(r)).collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let (est, base) = (mean(|r| r.delta), mean(|r| r.baseline_delta));
    assert!(est < base, "{name}: estimate {est:.3} vs baseline {base:.3}");
}

#[test]
fn advected_dye_stays_under_13_percent_and_beats_the_baseline() {
    under_13_percent_and_beats_baseline("advected-dye");
}

#[test]
fn recorded_dye_stays_under_13_percent_and_beats_the_baseline() {
    under_13_percent_and_beats_baseline("recorded-dye");
}

/// Three boats on the still circle (r = 20 m, half its length 63 m); robot 1's
/// thrusters die at 50 s and a 0.4 m/s current carries it off.
fn drifting_boat(lost_boat: LostBoat) -> Scenario {
    let faults = r#"
[[faults.thruster_stuck]]
robot = 1
side = "port"
at = 50.0
[[faults.thruster_stuck]]
robot = 1
side = "starboard"
at = 50.0
[[faults.current]]
at = 50.0
duration = 350.0
velocity = [0.4, 0.0]
"#;
    // The one-boat circle, made three (the faults name robot 1, so before parsing).
    let text = circle_scenario(faults)
        .replace("duration = 300.0", "duration = 400.0")
        .replace("robots = 1", "robots = 3")
        .replace("gain = 0.0", "gain = 0.05")
        .replace("start = [[25.0, 0.0]]", "start = [[25.0, 0.0], [-25.0, 0.0], [0.0, 25.0]]")
        .replace("window = 100", "window = 150");
    let mut s = common::scenario_from(&text);
    assert_eq!(s.robots(), 3);
    s.fleet.lost_boat = lost_boat;
    s
}

#[test]
fn a_lost_boat_ends_the_run_unless_it_is_to_drop_out() {
    use boundary_fleet::runner::{self, RunOptions};
    // By default the run fails, naming the boat.
    let err = runner::run(&drifting_boat(LostBoat::EndRun), &RunOptions::default()).map(|_| ()).unwrap_err();
    let text = err.to_string();
    assert!(text.contains("boat 1 was lost"), "{text}");
    // With drop-out it leaves the fleet as a dropout would, and the others go on.
    let out = common::run_with_history(&drifting_boat(LostBoat::DropOut));
    let lost = out.events.iter().find(|e| e.text.contains("lost the boundary")).expect("an event");
    assert!(lost.warning && lost.text.starts_with("robot 1 ") && lost.t > 50.0, "{lost:?}");
    let last = out.history.last().unwrap();
    assert!(last.t > 399.0, "the run goes on to its end");
    // The two left (the history lists the boats still in the fleet) still track the
    // boundary after the loss.
    let after: Vec<&Vec<f64>> =
        out.history.iter().filter(|r| r.t > lost.t + 30.0).map(|r| &r.tracking_error).collect();
    assert!(!after.is_empty() && after.iter().all(|e| e.len() == 2));
    let after: Vec<f64> = after.into_iter().flatten().copied().collect();
    let worst = after.iter().copied().fold(0.0, f64::max);
    assert!(worst < 8.0, "worst tracking error of the others {worst:.2} m");
}

#[test]
fn advected_dye_run_to_900_s_holds() {
    // Issue 12's goal for the folding patch: δ mean ≤ 8 %, max ≤ 15 % over 900 s.
    // Measured on the shipped seed: 5.81 / 12.20 % (polygon baseline 12.00 %); seeds
    // 0–3 stay within 13.1 % (README, "What the fold does to the boats").
    let mut s = common::scenario("advected-dye");
    s.duration = 900.0;
    let out = runner::run(&s, &RunOptions::default()).unwrap().summary;
    let (mean, max) = (out.delta.mean.unwrap(), out.delta.max.unwrap());
    assert!(mean <= 0.08 && max <= 0.15, "δ {mean:.4} / {max:.4}");
    assert!(mean < 0.5 * out.baseline_delta.mean.unwrap(), "{:?}", out.baseline_delta);
}

#[test]
fn homing_holds_the_folding_patch_where_circling_loses_it() {
    // advected-dye's seeds 10–19 run to 900 s, with the tracker homing on its last
    // crossing point and without (circling a full turn before the search spiral).
    // Measured: homing, all ten within the 8 / 15 % goal and none loses its spacing
    // (δ means 5.38–5.96 %); circling, five within it and four lose their spacing
    // (README, "What the fold does to the boats"; 54 against 35 of seeds 0–59).
    use rayon::prelude::*;
    struct Run {
        homing: bool,
        seed: u64,
        delta: (f64, f64),
        lost_spacing: bool,
        /// Timeline events: heading back to a crossing point, losing the boundary.
        heads_back: usize,
        searches: usize,
    }
    let runs: Vec<Run> = [true, false]
        .into_par_iter()
        .flat_map(|homing| (10..20u64).into_par_iter().map(move |seed| (homing, seed)))
        .map(|(homing, seed)| {
            let mut s = common::scenario("advected-dye");
            (s.seed, s.duration, s.boat.homing) = (seed, 900.0, Some(homing));
            let out = runner::run(&s, &RunOptions::default()).unwrap();
            let lost_spacing = out.warnings.iter().any(|w| w.contains("lost their even spacing"));
            let events = |text: &str| out.events.iter().filter(|e| e.text.contains(text)).count();
            Run {
                homing,
                seed,
                delta: (out.summary.delta.mean.unwrap(), out.summary.delta.max.unwrap()),
                lost_spacing,
                heads_back: events("heads back to where it last crossed"),
                searches: events("lost the boundary and searches"),
            }
        })
        .collect();
    let count =
        |homing: bool, f: fn(&Run) -> bool| runs.iter().filter(|r| r.homing == homing && f(r)).count();
    let within = |r: &Run| r.delta.0 <= 0.08 && r.delta.1 <= 0.15;
    let lost = |r: &Run| r.lost_spacing;
    let table: Vec<String> = runs
        .iter()
        .map(|r| {
            format!(
                "homing {} seed {}: δ {:.4} / {:.4}, lost {}, heads back {}, searches {}",
                r.homing, r.seed, r.delta.0, r.delta.1, r.lost_spacing, r.heads_back, r.searches
            )
        })
        .collect();
    assert_eq!((count(true, within), count(true, lost)), (10, 0), "{table:#?}");
    assert_eq!((count(false, within), count(false, lost)), (5, 4), "{table:#?}");
    // The timeline says why: homing boats head back 1–4 times a run and never lose
    // the boundary; circling ones lose it 14 times, 12 of them in the four runs that
    // lose their spacing.
    let total =
        |homing: bool, f: fn(&Run) -> usize| runs.iter().filter(|r| r.homing == homing).map(f).sum::<usize>();
    let (heads_back, searches) = (|r: &Run| r.heads_back, |r: &Run| r.searches);
    assert!(runs.iter().filter(|r| r.homing).all(|r| r.heads_back >= 1), "{table:#?}");
    assert_eq!((total(true, heads_back), total(true, searches)), (19, 0), "{table:#?}");
    assert_eq!((total(false, heads_back), total(false, searches)), (0, 14), "{table:#?}");
}

/// Runs `s` step by step; returns the summary's δ (mean, max), the warnings, the
/// give-way events, and the seconds any two boats spent within 1.2 hull lengths.
fn run_counting_close_passes(s: &Scenario) -> ((f64, f64), Vec<String>, usize, f64) {
    /// Counts the give-way events that reach the observers (the recording is one).
    struct GiveWays(Arc<AtomicUsize>);
    impl Observer for GiveWays {
        fn on_event(&mut self, _: &Simulation, e: &Event) -> Result<(), RunError> {
            if e.text.contains("gives way") {
                self.0.fetch_add(1, Ordering::Relaxed);
            }
            Ok(())
        }
    }
    let heard = Arc::new(AtomicUsize::new(0));
    let mut sim = Simulation::new(s).unwrap();
    sim.add_observer(Box::new(GiveWays(heard.clone())));
    let length = sim.fleet().params().unwrap().length;
    let mut close = 0.0;
    while !sim.is_finished() {
        sim.step().unwrap();
        let n = sim.robots();
        let near = (0..n).any(|i| {
            (i + 1..n).any(|j| sim.true_state(i).position.distance(sim.true_state(j).position) < 1.2 * length)
        });
        if near {
            close += s.dt;
        }
    }
    let out = sim.finish().unwrap();
    let gave_way = out.events.iter().filter(|e| e.text.contains("gives way")).count();
    assert_eq!(heard.load(Ordering::Relaxed), gave_way, "every give-way event reaches the observers");
    ((out.summary.delta.mean.unwrap(), out.summary.delta.max.unwrap()), out.warnings, gave_way, close)
}

#[test]
fn boats_meeting_head_on_give_way_instead_of_jamming() {
    // advected-dye's seed 5 run to 900 s, the tracker circling rather than homing
    // (with homing no boat of seeds 0–59 ever gives way, and seed 5 scores 5.79 /
    // 15.3 %). From about 615 s the patch folds into a
    // filament, and two boats meet nose to nose on its banks. Without avoidance they
    // push against each other, the current pressing them together, from about 650 s
    // to the end: the spacing is never regained and δ reaches 346 %. Giving way, they
    // pass, the fleet spreads again after 70 s, and δ is 7.44 / 42.7 % (README,
    // "Keeping clear"; 7.71 / 30.9 % before the cut kept to the near pass, which
    // moved the labels on the folded patch). Measured without: 34.5 / 346 %, 250 s
    // within 1.2 hull lengths.
    let mut s = common::scenario("advected-dye");
    (s.seed, s.duration, s.boat.homing) = (5, 900.0, Some(false));
    let ((mean, max), warnings, gave_way, close) = run_counting_close_passes(&s);
    assert_eq!(close, 0.0, "no two boats within 1.2 hull lengths");
    assert!(gave_way >= 2, "{gave_way} give-way events");
    assert!(mean < 0.08 && max < 0.45, "δ {mean:.4} / {max:.4}");
    let lost: Vec<&String> = warnings.iter().filter(|w| w.contains("lost their even spacing")).collect();
    assert!(lost.len() == 1 && lost[0].contains("for 70 s from 620.0 s"), "{warnings:?}");

    s.boat.avoid_distance = Some(0.0);
    let ((_, max), _, gave_way, close) = run_counting_close_passes(&s);
    assert_eq!(gave_way, 0);
    assert!(close > 200.0 && max > 3.0, "{close} s close, δ max {max:.3}");
}

#[test]
fn a_fleet_that_loses_its_spacing_for_long_says_so() {
    // advected-dye's seed 5 run to 900 s without collision avoidance, and circling
    // rather than homing: two boats meet head-on on the folded patch and jam
    // (`boats_meeting_head_on_give_way_instead_of_jamming`), and δ reaches 346 %.
    // Measured: the spacing lost from 627 s to the end. The shipped run, and seed 4
    // to 900 s, keep it.
    let mut long = common::scenario("advected-dye");
    (long.seed, long.duration, long.boat.homing) = (5, 900.0, Some(false));
    long.boat.avoid_distance = Some(0.0);
    let out = runner::run(&long, &RunOptions::default()).unwrap();
    let lost: Vec<&String> = out.warnings.iter().filter(|w| w.contains("lost their even spacing")).collect();
    assert_eq!(lost.len(), 1, "{:?}", out.warnings);
    assert!(lost[0].contains("from 627.0 s"), "{}", lost[0]);
    let timeline: Vec<_> = out.events.iter().filter(|e| e.text.contains("spacing is lost")).collect();
    assert_eq!(timeline.len(), 1, "{:?}", out.events);
    assert!(timeline[0].warning && (timeline[0].t - 687.0).abs() < 1.0, "{:?}", timeline[0]);
    assert!(
        out.summary.delta.max.unwrap() > 1.0,
        "the run it flags is the failing one: {:?}",
        out.summary.delta
    );
    for (seed, duration) in [(4, 480.0), (4, 900.0)] {
        let mut s = common::scenario("advected-dye");
        (s.seed, s.duration) = (seed, duration);
        let out = runner::run(&s, &RunOptions::default()).unwrap();
        assert!(out.warnings.is_empty(), "seed {seed}, {duration} s: {:?}", out.warnings);
    }
}
