//! Large fleets (issue 18): labelling keeps up whatever the number of robots, and a
//! run whose labelling or estimation stalls says so.

mod common;

use std::f64::consts::TAU;

use boundary_fleet::comms::RingNetwork;
use boundary_fleet::geometry::DVec2;
use boundary_fleet::sampling::{CooperativeSampler, Observation};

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
    let mut ring = RingNetwork::new(n, 0.0, 1);
    let mut events = Vec::new();
    let mut periods_after = 0;
    let mut last_s = [f64::NEG_INFINITY; 4];
    for k in 0..400 {
        let t = k as f64 * period;
        let obs: Vec<Option<Observation>> =
            arc.iter().map(|&a| Some(Observation { t, p: at(a), zdot: DVec2::ZERO })).collect();
        let was_enclosed = sampler.enclosed_at().is_some();
        let labelled = sampler.step(&obs, &mut ring, &mut events);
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

/// A run that encloses but ends before any window fills says so on stderr and in
/// the summary, and reports the labelled share.
#[test]
fn a_run_that_never_estimates_says_so() {
    let dir = common::tempdir("never-estimates");
    let path = common::repo().join("scenarios/paper-analytic.toml");
    let summary = dir.join("s.json");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_boundary-fleet"))
        .arg("run")
        .arg(&path)
        .args(["--duration", "40", "--quiet", "--rrd"])
        .arg(dir.join("s.rrd"))
        .arg("--summary")
        .arg(&summary)
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    let want = format!(
        "warning: {}: the boundary was enclosed at 17.0 s but no estimate was made in the 23.0 s after; \
         an estimate needs every robot's window full (estimator.window = 133 samples, 66.5 s)",
        path.display()
    );
    assert_eq!(err.trim(), want);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("labelled         100.0% of the samples due after enclosure"), "{stdout}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(json["labelled_share"], 1.0);
    assert_eq!(json["warnings"][0].as_str().unwrap(), want.trim_start_matches("warning: "));
    assert!(json["delta"]["mean"].is_null());
}
