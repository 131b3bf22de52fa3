//! The ring on a real radio (`[network]`): latency, bandwidth, loss, resends and
//! link outages, against the same fleet on the ideal network; and a fusion pass
//! whose robots add their pairs as the sum reaches them, against a sum made by hand.

mod common;

use boundary_fleet::comms::{LinkModel, RingNetwork};
use boundary_fleet::estimation::fusion::FleetEstimator;
use boundary_fleet::estimation::pass::FusionPass;
use boundary_fleet::estimation::{Information, Sample};
use boundary_fleet::geometry::DVec2;
use boundary_fleet::metrics::delta;
use boundary_fleet::runner::RunOutput;
use boundary_fleet::scenario::{LinkOutage, NetworkConfig, Scenario, WireFormat};
use boundary_fleet::simulation::Simulation;
use std::collections::BTreeMap;
use std::f64::consts::TAU;

fn ideal_twin(s: &Scenario) -> Scenario {
    let mut ideal = s.clone();
    ideal.network = NetworkConfig::default();
    ideal
}

fn mean_delta(out: &RunOutput, from: f64, to: f64) -> f64 {
    let d: Vec<f64> =
        out.history.iter().filter(|r| r.t >= from && r.t < to).filter_map(|r| r.delta).collect();
    assert!(!d.is_empty(), "no estimate in [{from}, {to})");
    d.iter().sum::<f64>() / d.len() as f64
}

#[test]
fn radio_ring_stays_within_1_5x_of_the_ideal_network() {
    let radio = common::scenario("radio-ring");
    let (r, i) = (common::run_with_history(&radio), common::run_with_history(&ideal_twin(&radio)));
    let (dr, di) = (r.summary.delta.mean.unwrap(), i.summary.delta.mean.unwrap());
    assert!(dr <= 1.5 * di, "radio δ mean {dr:.5} against ideal {di:.5}: {:.3}×", dr / di);
    // It really is a slow network: estimates seconds old, no link over its rate.
    let age = r.summary.estimate_age_s.mean.unwrap();
    assert!(age > 2.0, "estimate age {age}");
    assert_eq!(i.summary.estimate_age_s.max, Some(0.0));
    let rate = radio.network.bandwidth / 8.0;
    assert!(r.summary.ring_bytes_per_s <= rate * (1.0 + 1e-9), "{} B/s", r.summary.ring_bytes_per_s);
    assert!(r.summary.ring_resent > 0);
    // Labels arrive late, but each sample is counted once.
    let share = r.summary.labelled_share.unwrap();
    assert!(share > 0.95 && share <= 1.0, "labelled share {share}");
    // f32 halves the fusion message: 8 576 bytes at D = 63.
    assert_eq!(Information::message_bytes(63, WireFormat::F32), 8576);
    assert_eq!(Information::message_bytes(63, WireFormat::F64), 17152);
}

/// Per tick with an estimate: (its age, δ of its fit at the time its pass set off
/// against the truth then). The second says whether the estimate is right about
/// the moment its data are from, whatever its age.
fn ages_and_deltas_at_origin(s: &Scenario) -> (f64, f64) {
    let mut sim = Simulation::new(s).unwrap();
    let mut truths: BTreeMap<i64, Vec<DVec2>> = BTreeMap::new();
    let key = |t: f64| (t * 1000.0).round() as i64;
    let (mut ages, mut deltas) = (Vec::new(), Vec::new());
    while !sim.is_finished() {
        sim.step().unwrap();
        let Some(tick) = sim.last_tick().filter(|k| k.t == sim.time()) else { continue };
        truths.insert(key(tick.t), tick.truth.clone());
        if let Some(e) = sim.last_estimate().filter(|e| e.full_model && e.t == tick.t) {
            let origin = e.t - e.age;
            let truth = &truths[&key(origin)];
            ages.push(e.age);
            deltas.push(delta(truth, &e.fit.curve(origin, 400)));
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    (mean(&ages), mean(&deltas))
}

#[test]
fn half_the_copies_lost_makes_estimates_older_but_keeps_them_correct() {
    let mut clean = common::scenario("radio-ring");
    clean.network.loss = 0.0;
    let mut lossy = clean.clone();
    lossy.network.loss = 0.5;
    lossy.network.max_resends = 30;
    let ((ac, dc), (al, dl)) = (ages_and_deltas_at_origin(&clean), ages_and_deltas_at_origin(&lossy));
    println!("clean: age {ac:.3} s, δ at origin {dc:.5}; 50% loss: age {al:.3} s, δ at origin {dl:.5}");
    assert!(al > ac + 1.0, "age {al:.2} s with 50% loss, {ac:.2} s without");
    // Older, but right about its own time: no pair lost or counted twice on the way.
    assert!(dl < 1.2 * dc && dl < 0.01, "δ at origin {dl:.5} with 50% loss, {dc:.5} without");
    // On the ideal network a lost copy is resent at once: 50% loss changes nothing but bytes.
    let mut instant = ideal_twin(&clean);
    let reference = common::run_with_history(&instant).summary;
    instant.network.loss = 0.5;
    let lossy_instant = common::run_with_history(&instant).summary;
    assert_eq!(lossy_instant.delta, reference.delta);
    assert!(lossy_instant.ring_resent > lossy_instant.ring_messages / 2, "every other copy is resent");
    assert!(lossy_instant.ring_bytes > reference.ring_bytes);
}

#[test]
fn a_link_outage_splits_the_ring_and_fusion_recovers_after_it() {
    let plain = common::scenario("radio-ring");
    let mut cut = plain.clone();
    cut.network.outage.push(LinkOutage { between: [1, 2], at: 200.0, duration: 40.0 });
    let (p, c) = (common::run_with_history(&plain), common::run_with_history(&cut));
    assert!(c.events.iter().any(|e| e.warning && e.text.contains("ring link 1 <-> 2 down") && e.t >= 200.0));
    assert!(c.events.iter().any(|e| e.text.contains("ring link 1 <-> 2 up again") && e.t >= 240.0));
    // No pass gets round during the outage: the estimate ages but is still there.
    let during: Vec<_> = c.history.iter().filter(|r| r.t > 215.0 && r.t < 240.0).collect();
    assert!(during.iter().all(|r| r.delta.is_some()), "an estimate at every tick");
    let oldest = during.iter().filter_map(|r| r.estimate_age).fold(0.0, f64::max);
    assert!(oldest > 35.0, "the estimate should be as old as the outage, is {oldest:.1} s");
    assert!(c.summary.fusion_passes_lost > 0 && c.summary.ring_dropped > 0);
    // After it, passes get round again and δ comes back to that of the run without it.
    let after: Vec<_> = c.history.iter().filter(|r| r.t > 300.0).collect();
    let newest = after.iter().filter_map(|r| r.estimate_age).fold(0.0, f64::max);
    assert!(newest < 8.0, "estimates after the outage are {newest:.1} s old at most");
    let (dc, dp) = (mean_delta(&c, 300.0, 420.0), mean_delta(&p, 300.0, 420.0));
    assert!(dc < 1.2 * dp, "δ after the outage {dc:.5}, without one {dp:.5}");
}

/// Samples on a circle of radius 10 that grows by 0.1 m/s.
fn sample(t: f64, s: f64) -> Sample {
    let r = 10.0 + 0.1 * t;
    Sample { t, s, p: DVec2::new(r * (TAU * s).cos(), r * (TAU * s).sin()) }
}

/// A lossless link on which every hop takes one second.
fn one_second_link() -> LinkModel {
    LinkModel {
        latency: 1.0,
        bandwidth: f64::INFINITY,
        loss: 0.0,
        resend_timeout: 0.0,
        max_resends: 0,
        pass_timeout: None,
        outages: Vec::new(),
    }
}

#[test]
fn each_robot_adds_the_pair_it_holds_when_the_sum_reaches_it() {
    let mut ring = RingNetwork::new(3, one_second_link(), 1);
    let mut est = FleetEstimator::new(3, 3, 1, 100, 1.0, 100.0);
    let feed = |est: &mut FleetEstimator, t: f64| {
        for r in 0..3 {
            for k in 0..12 {
                est.add_sample(r, sample(t, (r as f64 + k as f64 / 12.0) / 3.0 + t / 1000.0));
            }
        }
    };
    feed(&mut est, 0.0);
    // Robot 0 asks at t = 0; its predecessor (2) is reached at 1 s, then 1 at 2 s, home at 3 s.
    let mut pass = FusionPass::start(&mut est, 0.0, 0, &mut ring, WireFormat::F64);
    let own_at_0 = est.window(0).information().clone();
    feed(&mut est, 0.5);
    pass.advance(&est, 1.0, true, &mut ring);
    let two_at_1 = est.window(2).information().clone();
    feed(&mut est, 1.5);
    pass.advance(&est, 2.0, true, &mut ring);
    let one_at_2 = est.window(1).information().clone();
    feed(&mut est, 2.5);
    pass.advance(&est, 2.9, true, &mut ring);
    assert_eq!(pass.home_at(), None, "not home before 3 s");
    pass.advance(&est, 3.0, true, &mut ring);
    assert_eq!(pass.home_at(), Some(3.0));
    // Home, the requester swapped its pair of t = 0 for the one it holds at 3 s.
    let mut expected = own_at_0.clone();
    for p in [&two_at_1, &one_at_2] {
        expected.accumulate(p);
    }
    expected.withdraw(&own_at_0);
    expected.accumulate(est.window(0).information());
    let diff = (&pass.sum.info.p - &expected.p).norm() / expected.p.norm();
    assert!(diff < 1e-12, "relative difference {diff}");
    assert_eq!(pass.sum.info.count, expected.count);
    assert_eq!(ring.traffic().messages, 3);
}

#[test]
fn the_current_meters_pairs_travel_with_the_pass() {
    use boundary_fleet::estimation::flow::{FlowPair, FlowReading, FlowWindow, Frame};
    let mut ring = RingNetwork::new(3, one_second_link(), 1);
    let mut est = FleetEstimator::new(3, 3, 1, 100, 1.0, 100.0);
    // A drift plus a slow rotation about (2, 1): within the flow's polynomial.
    let flow = |p: DVec2| DVec2::new(0.05, -0.02) + DVec2::new(-(p.y - 1.0), p.x - 2.0) * 0.01;
    let mut meters = vec![FlowWindow::new(100.0); 3];
    let feed = |est: &mut FleetEstimator, meters: &mut [FlowWindow], t: f64| {
        for (r, meter) in meters.iter_mut().enumerate() {
            for k in 0..12 {
                let smp = sample(t, (r as f64 + k as f64 / 12.0) / 3.0 + t / 1000.0);
                est.add_sample(r, smp);
                meter.push(FlowReading { t, p: smp.p, v: flow(smp.p) });
            }
        }
    };
    feed(&mut est, &mut meters, 0.0);
    let frame = Frame { centre: DVec2::ZERO, scale: 10.0, t_ref: 0.0, t_scale: 100.0 };
    let mut pass =
        FusionPass::start_with_flow(&mut est, Some((frame, &meters)), 0.0, 0, &mut ring, WireFormat::F64);
    // Robot 2 is reached at 1 s and robot 1 at 2 s; home at 3 s, robot 0 swaps its pair.
    for (t, fed) in [(1.0, 0.5), (2.0, 1.5), (3.0, 2.5)] {
        feed(&mut est, &mut meters, fed);
        pass.advance_with_flow(&est, &meters, t, true, &mut ring);
    }
    assert_eq!(pass.home_at(), Some(3.0));
    let sum = pass.flow.as_ref().expect("the pass carries the meters' pair");
    // Robot 2 added 24 readings, robot 1 36 and robot 0, home, all its 48.
    assert_eq!(sum.pair.count(), 24 + 36 + 48);
    let fitted = sum.pair.solve(sum.frame).expect("readings");
    for p in [DVec2::new(5.0, 5.0), DVec2::new(-8.0, 2.0)] {
        assert!((fitted.at(p) - flow(p)).length() < 1e-6, "{p}: {} vs {}", fitted.at(p), flow(p));
    }
    // Each of the three hops carried both pairs.
    let bytes = Information::message_bytes(est.basis().dim(), WireFormat::F64)
        + FlowPair::message_bytes(WireFormat::F64);
    assert_eq!(ring.traffic().bytes, 3 * bytes as u64);
}

#[test]
fn f32_on_the_wire_changes_the_fused_fit_by_little() {
    let mut ring64 = RingNetwork::new(3, LinkModel::ideal(0.0), 1);
    let mut ring32 = RingNetwork::new(3, LinkModel::ideal(0.0), 1);
    let mut est = FleetEstimator::new(3, 4, 1, 200, 1.0, 60.0);
    for k in 0..600 {
        let t = k as f64 * 0.1;
        est.add_sample(k % 3, sample(t, k as f64 * 0.013));
    }
    let fit = |wire, ring: &mut RingNetwork, est: &mut FleetEstimator| {
        let mut pass = FusionPass::start(est, 60.0, 1, ring, wire);
        pass.advance(est, 60.0, true, ring);
        est.solve(&pass.sum, 1).unwrap().curve(60.0, 64)
    };
    let a = fit(WireFormat::F64, &mut ring64, &mut est);
    let b = fit(WireFormat::F32, &mut ring32, &mut est);
    let worst = a.iter().zip(&b).map(|(p, q)| p.distance(*q)).fold(0.0, f64::max);
    // On a 16 m circle: well under a millimetre.
    assert!(worst < 1e-3 && worst > 0.0, "{worst} m");
    assert_eq!(ring32.traffic().bytes * 2, ring64.traffic().bytes);
}

#[test]
fn every_corner_of_the_fault_matrix_ends_with_a_valid_recording() {
    use boundary_fleet::recording::inspect::read_rrd;
    use boundary_fleet::scenario::{DropoutFault, GpsOutageFault};
    let dir = common::tempdir("fault-corners");
    let base = common::scenario("radio-ring");
    // The README's matrix at its harshest, and each fault alone at its harshest.
    let dropouts = vec![
        DropoutFault { robot: 1, at: 120.0 },
        DropoutFault { robot: 2, at: 200.0 },
        DropoutFault { robot: 3, at: 280.0 },
    ];
    let gps = vec![GpsOutageFault { robot: 0, at: 180.0, duration: 30.0 }];
    let link = vec![LinkOutage { between: [1, 2], at: 200.0, duration: 40.0 }];
    for (k, (drop, loss, with_gps, with_link)) in [
        (true, 0.5, true, true),
        (true, 0.0, false, false),
        (false, 0.5, false, false),
        (false, 0.0, true, false),
        (false, 0.0, false, true),
    ]
    .into_iter()
    .enumerate()
    {
        let mut s = base.clone();
        s.faults.dropout = if drop { dropouts.clone() } else { vec![] };
        s.network.loss = loss;
        s.faults.gps_outage = if with_gps { gps.clone() } else { vec![] };
        s.network.outage = if with_link { link.clone() } else { vec![] };
        let rrd = dir.join(format!("corner-{k}.rrd"));
        let out = common::run_to_rrd(&s, &rrd);
        let contents = read_rrd(&rrd).unwrap_or_else(|e| panic!("corner {k}: {e}"));
        assert!(contents.entities.contains("metrics/estimate_age"), "corner {k}");
        assert!(out.summary.delta.mean.is_some(), "corner {k}: estimates were made");
        // Where a fit would be wild it is withheld: no δ in the hundreds of per cent.
        assert!(out.summary.delta.max.unwrap() < 1.0, "corner {k}: δ max {:?}", out.summary.delta.max);
    }
    // The README matrix's three dropouts at its random times, on a lossless radio: the
    // last two robots' f32 pair was once solved, ill-conditioned, to δ of 10⁴ %.
    let mut s = base.clone();
    s.faults.dropout = [(1, 118.1), (2, 234.0), (3, 191.4)]
        .into_iter()
        .map(|(robot, at)| DropoutFault { robot, at })
        .collect();
    s.network.loss = 0.0;
    s.seed = 0;
    let out = common::run_with_history(&s);
    assert!(out.summary.delta.max.unwrap() < 1.0, "δ max {:?}", out.summary.delta.max);
}

/// The README matrix's worst runs: three dropouts and half the copies lost leave two
/// robots with 160 samples, under three laps of the boundary, whose degree-2 fits
/// scored δ up to 145 % (seed 0) and 36 % (seed 1). A full model now needs N + 1
/// laps, as an early one does, and falls back to the degree whose band is narrowest
/// where its band is wide.
#[test]
fn a_fleet_cut_to_two_robots_fits_the_degree_its_data_pin_down() {
    use boundary_fleet::scenario::DropoutFault;
    let mut s = common::scenario("radio-ring");
    s.faults.dropout = [(1, 118.1), (2, 234.0), (3, 191.4)]
        .into_iter()
        .map(|(robot, at)| DropoutFault { robot, at })
        .collect();
    s.network.loss = 0.5;
    let n = s.estimator.poly as usize;
    // (seed, δ max and mean before)
    for (seed, max_before, mean_before) in [(0, 1.451, 0.0426), (1, 0.360, 0.0337)] {
        s.seed = seed;
        let out = common::run_with_history(&s);
        let lowered =
            out.history.iter().filter(|r| r.delta.is_some() && r.degree.is_some_and(|d| d < n)).count();
        let (mean, max) = (out.summary.delta.mean.unwrap(), out.summary.delta.max.unwrap());
        println!("seed {seed}: δ mean {mean:.4}, max {max:.4}; {lowered} full-model ticks at a lower degree");
        assert!(lowered > 0, "seed {seed}: no full-model tick at a lower degree");
        assert!(max < 0.2, "seed {seed}: δ max {max:.4} ({max_before} before)");
        assert!(mean < 0.031, "seed {seed}: δ mean {mean:.4} ({mean_before} before)");
    }
}

#[test]
fn a_requester_gives_up_on_a_lost_pass_only_after_its_timeout() {
    // Behind the 40-s outage, passes are dropped at their first copy (no resends,
    // and no loss outside it); each requester learns of it only when its timeout
    // runs out, and only then sets off another. So a requester loses at most one
    // pass per timeout (and one more in flight when it began). A pass sets off
    // every second, each requester's turn every 5 s, so a 2-s timeout holds
    // nobody back.
    let mut cut = common::scenario("radio-ring");
    cut.network.loss = 0.0;
    cut.network.max_resends = 0;
    cut.network.outage.push(LinkOutage { between: [1, 2], at: 200.0, duration: 40.0 });
    let lost = |timeout: f64| {
        let mut s = cut.clone();
        s.network.pass_timeout = Some(timeout);
        common::run_with_history(&s).summary.fusion_passes_lost
    };
    let robots = cut.robots() as u64;
    let (patient, hasty) = (lost(20.0), lost(2.0));
    println!("passes lost: {patient} with a 20-s timeout, {hasty} with 2 s");
    assert!(patient > 0 && patient <= robots * (40 / 20 + 2), "{patient} lost with a 20-s timeout");
    assert!(hasty > 2 * patient, "{hasty} lost with a 2-s timeout, {patient} with 20 s");
}
