//! Large fleets (issue 18): labelling keeps up whatever the number of robots, and a
//! run whose labelling or estimation stalls says so.

mod common;

use std::f64::consts::TAU;

use boundary_fleet::comms::{LinkModel, RingNetwork};
use boundary_fleet::geometry::DVec2;
use boundary_fleet::metrics::stats::StatsSummary;
use boundary_fleet::sampling::{CooperativeSampler, Observation};
use boundary_fleet::scenario::{BoundaryConfig, Mode, Scenario};
use boundary_fleet::simulation::Simulation;

/// paper-analytic with `boundary.scale = 10` (a perimeter of 4-5.7 km), as issue 18 ran
/// it: 133 samples (66.5 s) per robot in the window, as paper-analytic had then.
fn paper_analytic_scaled(robots: i64, duration: f64) -> Scenario {
    let text = std::fs::read_to_string(common::repo().join("scenarios/paper-analytic.toml")).unwrap();
    let text = text.replace("kind = \"analytic-paper\"", "kind = \"analytic-paper\"\nscale = 10.0");
    let mut s = common::scenario_from(&text);
    s.fleet.robots = robots;
    s.estimator.window = 133 * robots;
    s.duration = duration;
    s.validate().unwrap();
    s
}

/// Every sample due after enclosure is labelled, the first estimate comes within one
/// window of enclosure and one is made at every tick after it; the run warns of
/// nothing but what `warned` lists (parts of each line). Returns δ's summary.
fn assert_labels_and_estimates(s: &Scenario, warned: &[&str]) -> StatsSummary {
    let out = common::run_with_history(s);
    let sum = &out.summary;
    let enclosed = sum.enclosed_at_s.expect("encloses");
    let share = sum.labelled_share.expect("samples were due after enclosure");
    assert!(share >= 0.9, "labelled {share} of the samples due after enclosure");
    assert_eq!(out.warnings.len(), warned.len(), "{:?}", out.warnings);
    for (w, part) in out.warnings.iter().zip(warned) {
        assert!(w.contains(part), "{w}");
    }
    assert_eq!(sum.warnings, out.warnings);
    let window_s = s.estimator.window as f64 * s.sample_period;
    let first = out.history.iter().find(|r| r.delta.is_some()).expect("an estimate is made").t;
    assert!(first <= enclosed + window_s, "first estimate at {first} s, enclosed at {enclosed} s");
    let missing: Vec<f64> =
        out.history.iter().filter(|r| r.t >= first && r.delta.is_none()).map(|r| r.t).collect();
    assert!(missing.is_empty(), "no estimate at ticks {missing:?}");
    sum.delta
}

/// Issue 18's run: 100 robots started on half the loop enclose at 154 s, and labelled
/// 2% of their samples after that, so no window ever filled. (δ stays above 1% here:
/// 133 samples a robot are too long a window for this fast boundary even with exact
/// labels, and the run says so: δ mean 2.38% against the polygon baseline's 0.56%.
/// `large-fleet.toml` has the window for it.)
#[test]
fn a_hundred_robots_as_issue_18_ran_them_label_their_samples() {
    let warned = "δ mean (2.38%) is above the polygon baseline's (0.56%) on the same ticks";
    assert_labels_and_estimates(&paper_analytic_scaled(100, 400.0), &[warned]);
}

/// `scenarios/large-fleet.toml`: 100 kinematic robots on the 10×-scaled paper boundary
/// at 20 m/s, with a window for it: δ under 1% at every tick, not only on average
/// (without cuts that reach as far as the boundary has drifted, it peaks at 3.6%).
#[test]
fn large_fleet_labels_its_samples_and_estimates_within_one_percent() {
    let s = common::scenario("large-fleet");
    assert_eq!(s.robots(), 100);
    assert_eq!(s.fleet.mode, Mode::Kinematic);
    assert_eq!(s.fleet.speed, 20.0);
    assert!(matches!(s.boundary, BoundaryConfig::AnalyticPaper { scale, .. } if scale == 10.0));
    let delta = assert_labels_and_estimates(&s, &[]);
    let (mean, max) = (delta.mean.unwrap(), delta.max.unwrap());
    assert!(mean < 0.01 && max < 0.01, "δ mean {mean}, max {max}");
}

/// 30 robots on the same boundary, as paper-analytic with `boundary.scale = 10`: the
/// labels do not stall later in the run (in issue 18 only 200 samples were labelled
/// between 500 and 600 s, where 6 000 were due).
#[test]
fn thirty_robots_keep_labelling_to_the_end_of_a_900_s_run() {
    let s = paper_analytic_scaled(30, 900.0);
    let mut sim = Simulation::new(&s).unwrap();
    sim.advance(800.0).unwrap();
    let at_800 = sim.summary().samples;
    while !sim.is_finished() {
        sim.step().unwrap();
    }
    assert!(sim.last_row().unwrap().delta.is_some(), "an estimate at the last tick");
    let out = sim.finish().unwrap();
    let sum = &out.summary;
    assert_eq!(sum.duration_s, 900.0);
    let share = sum.labelled_share.expect("encloses");
    assert!(share >= 0.9, "labelled {share} of the samples due after enclosure");
    // 30 robots, two samples a second each.
    let last_100_s = sum.samples - at_800;
    assert!(last_100_s >= 5400, "{last_100_s} samples labelled in the last 100 s, 6000 due");
    assert!(out.warnings.is_empty(), "{:?}", out.warnings);
}

/// Robots on a static circle, the leader one metre ahead of its predecessor, less
/// than one sample step: the leader's cut falls on its newest segment, before that
/// point has an s. (It used to take s = NaN from it; with the leader's s lost, only
/// the leader's own sample came out each period, with s = NaN.)
#[test]
fn a_predecessor_within_one_step_does_not_stall_the_labels() {
    let n = 4;
    let radius = 40.0;
    let speed = 5.0;
    let period = 0.5;
    let circumference = TAU * radius;
    // Arc positions: robot 2 half-way round, the leader (3) 1 m ahead of it.
    let mut arc = [0.0, 0.25 * circumference, 0.5 * circumference, 0.5 * circumference + 1.0];
    let at = |a: f64| radius * DVec2::new((a / radius).cos(), (a / radius).sin());
    let mut sampler = CooperativeSampler::new(n, 4.0 * speed * period);
    let mut ring = RingNetwork::new(n, LinkModel::ideal(0.0), 1);
    let mut events = Vec::new();
    let mut periods_after = 0;
    let mut last_s = [f64::NEG_INFINITY; 4];
    for k in 0..400 {
        let t = k as f64 * period;
        let obs: Vec<Option<Observation>> =
            arc.iter().map(|&a| Some(Observation { t, p: at(a), zdot: DVec2::ZERO })).collect();
        let was_enclosed = sampler.enclosed_at().is_some();
        let labelled = sampler.step(t, &obs, &mut ring, &mut events, None);
        if was_enclosed {
            periods_after += 1;
            let mut robots: Vec<usize> = labelled.iter().map(|(i, _)| *i).collect();
            robots.sort_unstable();
            assert_eq!(robots, vec![0, 1, 2, 3], "t = {t}: every robot's sample gets its s this period");
            for (i, smp) in &labelled {
                assert!(smp.s.is_finite() && smp.t == t, "t = {t}: robot {i} got {smp:?}");
                assert!(smp.s >= last_s[*i], "t = {t}: robot {i}'s s decreases");
                last_s[*i] = smp.s;
            }
        }
        for a in &mut arc {
            *a += speed * period;
        }
    }
    assert!(periods_after > 300, "enclosed at {:?}", sampler.enclosed_at());
}

/// A run that encloses but never makes an estimate says so on stderr and in the
/// summary, and reports the labelled share. Here M = 64 needs 129 samples even for
/// a time degree of 0, and 3 s after enclosure the ring has labelled 70.
#[test]
fn a_run_that_never_estimates_says_so() {
    let dir = common::tempdir("never-estimates");
    let text = std::fs::read_to_string(common::repo().join("scenarios/paper-analytic.toml")).unwrap();
    let path = dir.join("m64.toml");
    std::fs::write(&path, text.replace("fourier = 10", "fourier = 64")).unwrap();
    let summary = dir.join("s.json");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_boundary-fleet"))
        .arg("run")
        .arg(&path)
        .args(["--duration", "20", "--quiet", "--rrd"])
        .arg(dir.join("s.rrd"))
        .arg("--summary")
        .arg(&summary)
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    let want = format!(
        "warning: {}: the boundary was enclosed at 17.0 s but no estimate was made in the 3.0 s after \
         (estimator.window = 399 samples, 66.5 s of sampling)",
        path.display()
    );
    assert_eq!(err.trim(), want);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("labelled         100.0% of the samples due after enclosure"), "{stdout}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(json["labelled_share"], 1.0);
    assert_eq!(json["warnings"][0].as_str().unwrap(), want.trim_start_matches("warning: "));
    assert!(json["delta"]["mean"].is_null() && json["early_delta"]["mean"].is_null());
}

/// A fleet still bunched on half the loop when its short windows fill: no curve is
/// fitted over the half with no samples (it measured δ up to 4980 % before), the
/// first estimate waits until every part of the loop holds a sample.
#[test]
fn a_fleet_bunched_on_half_the_loop_waits_until_it_covers_it() {
    let mut s = common::scenario("large-fleet");
    s.fleet.spread_fraction = 0.5;
    let out = boundary_fleet::runner::run(&s, &Default::default()).unwrap().summary;
    let (enclosed, first) = (out.enclosed_at_s.unwrap(), out.first_estimate_at_s.unwrap());
    assert!(first > enclosed + 20.0, "enclosed {enclosed} s, first estimate {first} s");
    assert!(out.delta.max.unwrap() < 0.01, "{:?}", out.delta);
    assert!(out.early_delta.max.is_none_or(|d| d < 0.05), "{:?}", out.early_delta);
}
