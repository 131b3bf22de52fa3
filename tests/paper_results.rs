//! The paper's Sec. 6.1 results, reproduced in kinematic mode on its analytic
//! boundary with M = 10 and N = 2.

mod common;

use boundary_fleet::boats::kinematic::KinematicRobot;
use boundary_fleet::comms::{LinkModel, RingNetwork};
use boundary_fleet::control::spacing::SpacingLaw;
use boundary_fleet::geometry::{DVec2, wrap_unit};
use boundary_fleet::sampling::{CooperativeSampler, Observation};
use boundary_fleet::simulation::MetricRow;
use std::f64::consts::TAU;

/// Oscillation period of the paper's boundary, 2π/0.03 s.
const PERIOD: f64 = TAU / 0.03;

/// Rows from the first tick at which every window is full.
fn after_first_full_window(history: &[MetricRow]) -> &[MetricRow] {
    let start = history.iter().position(|r| r.windows_full && r.delta.is_some()).expect("windows fill");
    &history[start..]
}

fn check_delta_bound(robots: usize, window: i64, bound: f64) {
    let mut s = common::scenario("paper-analytic");
    s.fleet.robots = robots as i64;
    s.estimator.window = window;
    s.validate().unwrap();
    let out = common::run_with_history(&s);
    let rows = after_first_full_window(&out.history);
    let span = rows.last().unwrap().t - rows[0].t;
    assert!(span >= PERIOD, "evaluated over {span:.0} s, less than one oscillation");
    let worst = rows.iter().filter_map(|r| r.delta).fold(0.0, f64::max);
    assert!(rows.iter().all(|r| r.delta.is_some()), "an estimate at every evaluation");
    assert!(worst < bound, "n = {robots}: worst δ = {worst:.4} (bound {bound})");
}

/// Paper Fig. 5: "even in the worst case for n = 3 robots the error is below 6.0%".
#[test]
fn three_robots_keep_delta_below_six_percent() {
    check_delta_bound(3, 399, 0.06);
}

/// Paper Fig. 5: "seven robots are enough to keep the prediction error smaller than 1.0%".
/// The window is 490 samples in all (70 per robot, 35 s): long enough that the
/// robots' spacing has settled when it first fills.
#[test]
fn seven_robots_keep_delta_below_one_percent() {
    check_delta_bound(7, 490, 0.01);
}

/// Paper Fig. 4: the distribution error converges and stays bounded, and is
/// smaller for more robots.
#[test]
fn distribution_error_converges_and_stays_bounded() {
    let mut means = Vec::new();
    for n in [3usize, 9] {
        let mut s = common::scenario("paper-analytic");
        s.fleet.robots = n as i64;
        s.validate().unwrap();
        let out = common::run_with_history(&s);
        let rows: Vec<&MetricRow> = out.history.iter().filter(|r| !r.distribution_error.is_empty()).collect();
        let mean_abs = |r: &MetricRow| r.distribution_error.iter().map(|e| e.abs()).sum::<f64>() / n as f64;
        // Started on half the loop: large initial error.
        let early = mean_abs(rows[0]);
        let late: Vec<f64> = rows.iter().filter(|r| r.t > 150.0).map(|r| mean_abs(r)).collect();
        let late_max = late.iter().copied().fold(0.0, f64::max);
        let late_mean = late.iter().sum::<f64>() / late.len() as f64;
        // Perimeter is about 480-620 m; the robots keep their gaps within a few metres.
        assert!(early > 40.0, "n={n}: initial spread should be uneven ({early})");
        assert!(late_max < 0.25 * early, "n={n}: late max {late_max} vs early {early}");
        assert!(late_max < 30.0, "n={n}: bounded ({late_max} m)");
        means.push(late_mean);
    }
    assert!(means[1] < means[0], "more robots, smaller distribution error: {means:?}");
}

/// On a static circle the s given to each sample matches the true normalised
/// arc length within 2% of a lap (up to the choice of origin, which is arbitrary).
#[test]
fn parameter_matches_arc_length_on_a_static_circle() {
    let n = 4;
    let radius = 40.0;
    let circle: Vec<DVec2> = (0..2048)
        .map(|k| radius * DVec2::new((TAU * k as f64 / 2048.0).cos(), (TAU * k as f64 / 2048.0).sin()))
        .collect();
    let mut robots: Vec<KinematicRobot> =
        (0..n).map(|i| KinematicRobot::new(circle[i * 300], &circle)).collect();
    // Cut radius as the runner sets it: 4 × speed × sample period.
    let mut sampler = CooperativeSampler::new(n, 4.0 * 5.0 * 0.5);
    let mut ring = RingNetwork::new(n, LinkModel::ideal(0.0), 1);
    let law = SpacingLaw { cruise: 5.0, gain: 0.05, min_speed: 1.0, max_speed: 10.0 };
    let mut speeds = vec![5.0; n];
    let mut events = Vec::new();
    let mut labelled = Vec::new();
    let dt = 0.1;
    for k in 0..6000 {
        let t = k as f64 * dt;
        if k % 5 == 0 {
            let obs: Vec<Option<Observation>> = robots
                .iter()
                .map(|r| Some(Observation { t, p: r.state().position, zdot: DVec2::ZERO }))
                .collect();
            labelled.extend(sampler.step(t, &obs, &mut ring, &mut events, None));
            if sampler.enclosed_at().is_some() {
                for (i, speed) in speeds.iter_mut().enumerate().take(n) {
                    *speed = law.speed(sampler.length(i), sampler.successor_length(i));
                }
            }
        }
        for (i, r) in robots.iter_mut().enumerate() {
            r.step(&circle, speeds[i] * dt, dt);
        }
    }
    assert!(sampler.enclosed_at().is_some());
    assert!(labelled.len() > 1000);
    let truth = |p: DVec2| p.y.atan2(p.x).rem_euclid(TAU) / TAU;
    let diffs: Vec<f64> = labelled.iter().map(|(_, s)| wrap_unit(s.s - truth(s.p))).collect();
    // Circular mean offset.
    let (sx, cx) = diffs.iter().fold((0.0, 0.0), |(a, b), d| (a + (TAU * d).sin(), b + (TAU * d).cos()));
    let offset = sx.atan2(cx) / TAU;
    let worst = diffs.iter().map(|d| wrap_unit(d - offset).abs()).fold(0.0, f64::max);
    assert!(worst < 0.02, "worst deviation {worst} of a lap");
    // s is continuous and ever-increasing for each robot.
    for i in 0..n {
        let s: Vec<f64> = labelled.iter().filter(|(r, _)| *r == i).map(|(_, s)| s.s).collect();
        assert!(s.windows(2).all(|w| w[1] >= w[0]), "robot {i}: s decreases");
        assert!(s.last().unwrap() - s[0] > 5.0, "robot {i}: several laps, unwrapped");
    }
}

/// A lone robot encloses when it has gone once round (Sec. 3.1 with n = 1).
#[test]
fn a_single_robot_encloses_after_one_lap() {
    let mut s = common::scenario("paper-analytic");
    s.fleet.robots = 1;
    s.duration = 60.0;
    s.validate().unwrap();
    let out = common::run_with_history(&s);
    // At t ≈ 0 the boundary is an ellipse with semi-axes 100 and 50 m: perimeter ≈ 484.4 m.
    let lap = 484.4 / s.fleet.speed;
    let t = out.summary.enclosed_at_s.expect("encloses");
    assert!(t > 0.9 * lap && t < 1.2 * lap, "enclosed at {t} s, lap {lap:.1} s");
}
