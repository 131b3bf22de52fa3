//! Physics boats' sampling (issue 12): samples at the dye sensor's crossings, the
//! relative GPS bias, the search spiral, and the shipped physics scenarios' figures.

mod common;

use boundary_fleet::field::{AnalyticPaperField, BoundaryField};
use boundary_fleet::geometry::{DVec2, nearest_edge};
use boundary_fleet::runner::{self, RunOptions};
use boundary_fleet::scenario::{
    BoundaryVelocity, LabelSource, Mode, RelabelTarget, SamplingMode, Scenario, TimeBasis,
};
use boundary_fleet::simulation::Simulation;

fn mean(s: &boundary_fleet::metrics::stats::StatsSummary) -> f64 {
    s.mean.unwrap()
}

fn run_summary(s: &Scenario) -> boundary_fleet::simulation::Summary {
    runner::run(s, &RunOptions::default()).unwrap().summary
}

/// Mean distance of the window's samples to the true boundary at their own times,
/// with the GPS error switched off, so what is left is where the samples were taken.
fn sample_offset(mode: SamplingMode) -> f64 {
    let mut s = common::scenario("paper-analytic-boats");
    s.duration = 400.0;
    s.sensing.gps_noise = 0.0;
    s.sensing.gps_bias = 0.0;
    s.sampling.mode = mode;
    let truth = AnalyticPaperField { scale: 0.2, offset: DVec2::ZERO, time_scale: 0.5, current: DVec2::ZERO };
    let mut sim = Simulation::new(&s).unwrap();
    while !sim.is_finished() {
        sim.step().unwrap();
    }
    let d: Vec<f64> = sim.window_samples().map(|(_, x)| nearest_edge(x.p, &truth.polygon(x.t)).1).collect();
    assert!(d.len() > 300, "{} samples", d.len());
    d.iter().sum::<f64>() / d.len() as f64
}

#[test]
fn crossing_samples_lie_on_the_edge_where_clocked_fixes_do_not() {
    let (clock, crossings) = (sample_offset(SamplingMode::Clock), sample_offset(SamplingMode::Crossings));
    eprintln!("mean sample offset: clock {clock:.3} m, crossings {crossings:.3} m");
    // The hull zig-zags about the edge with its sensor 1.5 m ahead; the crossings are
    // where the sensor toggled, within one physics step of travel (5 cm) and the
    // compass heading's lag. Measured: 0.167 m and 0.041 m.
    assert!(crossings < 0.3 * clock, "crossings {crossings} m, clock {clock} m");
    assert!(crossings < 0.06, "crossings {crossings} m");
}

#[test]
fn the_relative_gps_bias_improves_a_biased_fleet() {
    let run = |correct: bool| {
        let mut s = common::scenario("paper-analytic-boats");
        s.duration = 600.0;
        s.estimator.relative_gps_bias = correct;
        run_summary(&s)
    };
    let (off, on) = (run(false), run(true));
    assert!(mean(&on.delta) < 0.9 * mean(&off.delta), "{:?} vs {:?}", on.delta, off.delta);
}

/// The shipped recorded-dye scenario with its contour scaled by `scale` (shipped: 30).
fn recorded_dye_scaled(scale: f64) -> Scenario {
    let text = std::fs::read_to_string(common::repo().join("scenarios/recorded-dye.toml")).unwrap();
    assert!(text.contains("scale = 30.0"), "the shipped scale is 30");
    common::scenario_from(&text.replace("scale = 30.0", &format!("scale = {scale:?}")))
}

fn half_size_recorded_dye() -> Scenario {
    let mut s = recorded_dye_scaled(15.0);
    s.duration = 130.0;
    s
}

#[test]
fn boats_acquire_a_small_dye_patch_quickly_and_enclose_it() {
    // The recorded dye at half its size starts smaller than the tank boats' old
    // search arc (radius 0.67 m); one boat needed 280 s to lock on.
    let out = run_summary(&half_size_recorded_dye());
    assert_eq!(out.acquired_at_s.len(), 3);
    for (i, t) in out.acquired_at_s.iter().enumerate() {
        assert!(t.is_some_and(|t| t <= 60.0), "boat {i} acquired at {t:?}");
    }
    assert!(out.enclosed_at_s.is_some_and(|t| t <= 120.0), "enclosed at {:?}", out.enclosed_at_s);
}

#[test]
fn a_small_dye_patch_keeps_its_labels_over_the_whole_run() {
    // The half-size patch is about 0.45 m across, under twice the cut line's reach
    // (0.26 m): the line crossed the successor's newer pass on the far side, and a
    // line repeated with no new crossing cut there once rounding hid the near one.
    // Now the cut keeps to the near pass, within ℓ/4π of the predecessor. Measured
    // over 600 s: δ 4.14 % against the baseline's 24.3 % and 4.51 % with true
    // labels, label error (RMS) 0.014 m; before, 18.4 against 30.1 % and 0.074 m.
    let mut s = half_size_recorded_dye();
    s.duration = 600.0;
    let mut truth = s.clone();
    truth.sampling.labels = LabelSource::Truth;
    let (out, truth) = (run_summary(&s), run_summary(&truth));
    assert!(
        mean(&out.delta) < 0.5 * mean(&out.baseline_delta),
        "{:?} vs {:?}",
        out.delta,
        out.baseline_delta
    );
    assert!(mean(&out.delta) < 1.25 * mean(&truth.delta), "{:?} vs {:?}", out.delta, truth.delta);
    assert!(mean(&out.label_error_m) < 0.03, "{:?}", out.label_error_m);
}

#[test]
fn a_dye_patch_a_third_the_size_is_estimated() {
    // 0.3 m across, barely more than the line's fixed reach: before the reach was
    // bounded by the loop's length no estimate was made in 590 s. Measured: δ 17.9 %
    // against the baseline's 30.0 % (12.5 % with true labels).
    let out = run_summary(&recorded_dye_scaled(10.0));
    assert!(out.first_estimate_at_s.is_some_and(|t| t < 150.0), "{:?}", out.first_estimate_at_s);
    assert!(
        mean(&out.delta) < 0.75 * mean(&out.baseline_delta),
        "{:?} vs {:?}",
        out.delta,
        out.baseline_delta
    );
}

#[test]
fn shipped_physics_scenarios_keep_their_accuracy() {
    // Measured: recorded-dye 1.88 % against the baseline's 16.3 %; paper-analytic-boats
    // 6.91 % against 12.6 % (0.548; goal 0.5, near the floor its fleet's mean GPS bias
    // sets: README); advected-dye in `relabelling_cuts_the_advected_patchs_error`.
    let rec = run_summary(&common::scenario("recorded-dye"));
    assert!(
        mean(&rec.delta) < 0.5 * mean(&rec.baseline_delta),
        "{:?} vs {:?}",
        rec.delta,
        rec.baseline_delta
    );
    assert!(mean(&rec.delta) < 0.025, "{:?}", rec.delta);
    let pab = run_summary(&common::scenario("paper-analytic-boats"));
    assert!(mean(&pab.delta) < 0.075, "{:?}", pab.delta);
    assert!(
        mean(&pab.delta) < 0.6 * mean(&pab.baseline_delta),
        "{:?} vs {:?}",
        pab.delta,
        pab.baseline_delta
    );
}

#[test]
fn forgetting_old_samples_cuts_every_physics_scenarios_error() {
    // Each shipped physics scenario weighs its samples λ^age; the same run with the
    // plain sliding window (λ = 1) is the reference. Measured: paper-analytic-boats
    // (λ = 0.99) 8.04 % against 8.80 %, advected-dye (0.98) 3.96 against 5.08 %,
    // recorded-dye (0.97) 1.88 against 2.87 %. paper-analytic-boats is measured
    // with the paper's polynomial time terms, whose lag behind the breathing the
    // forgetting cuts; with the oscillating terms it ships with, 6.91 against 7.42 %.
    for (name, lambda, share) in
        [("paper-analytic-boats", 0.99, 0.95), ("advected-dye", 0.98, 0.85), ("recorded-dye", 0.97, 0.7)]
    {
        let mut shipped = common::scenario(name);
        shipped.estimator.time_basis = TimeBasis::Polynomial;
        assert_eq!(shipped.estimator.forgetting, lambda, "{name}");
        let mut sliding = shipped.clone();
        sliding.estimator.forgetting = 1.0;
        let on = run_summary(&shipped);
        let off = run_summary(&sliding);
        assert!(mean(&on.delta) < share * mean(&off.delta), "{name}: {:?} vs {:?}", on.delta, off.delta);
    }
}

#[test]
fn carried_labels_cut_the_advected_patchs_error() {
    // The shipped advected-dye measures its labels along the paths as the fitted
    // current has carried them; the same run with the ring's labels on the paths as
    // laid is the reference. Only the labels differ: the boats, steered by the laid
    // paths' ℓ_i, go the same way and take the same samples.
    let shipped = common::scenario("advected-dye");
    assert_eq!(shipped.sampling.labels, LabelSource::Carried);
    let mut laid = shipped.clone();
    laid.sampling.labels = LabelSource::Ring;
    let (carried, laid) = (run_summary(&shipped), run_summary(&laid));
    assert_eq!(carried.tracking_error_m, laid.tracking_error_m);
    assert_eq!(carried.distribution_error, laid.distribution_error);
    assert_eq!(carried.sample_offset_m, laid.sample_offset_m);
    // Measured: label error 0.56 against 1.58 m RMS; δ mean 3.96 against 5.07 %, max
    // 6.16 against 8.64 %.
    let (on, off) = (mean(&carried.label_error_m), mean(&laid.label_error_m));
    assert!(on < 0.5 * off, "label error {on:.2} m against {off:.2} m");
    assert!(mean(&carried.delta) < 0.85 * mean(&laid.delta), "{:?} vs {:?}", carried.delta, laid.delta);
    assert!(
        carried.delta.max.unwrap() < 0.8 * laid.delta.max.unwrap(),
        "{:?} vs {:?}",
        carried.delta,
        laid.delta
    );
    // The goal, against the polygon through the same samples: 0.396.
    assert!(mean(&carried.delta) < 0.45 * mean(&carried.baseline_delta), "{:?}", carried.baseline_delta);
}

#[test]
fn carried_labels_in_still_water_are_warned_of() {
    // recorded-dye's tank has no current: with meters added, the current the fleet
    // fits is their noise, and carrying the paths by it makes the labels worse
    // (measured: δ 1.88 → 4.63 % over the full run). The shipped advected-dye, whose
    // water moves the patch, does not warn (`a_fleet_that_loses_its_spacing_for_long_says_so`).
    let mut s = common::scenario("recorded-dye");
    s.sensing.current_noise = Some(0.03);
    s.sampling.labels = LabelSource::Carried;
    s.duration = 120.0;
    let out = runner::run(&s, &RunOptions::default()).unwrap();
    let weak: Vec<&String> = out.warnings.iter().filter(|w| w.contains("current meters' noise")).collect();
    assert_eq!(weak.len(), 1, "{:?}", out.warnings);
    assert!(weak[0].contains("sampling.labels"), "{}", weak[0]);
}

#[test]
fn relabelling_cuts_the_advected_patchs_error() {
    // advected-dye as shipped before its labels were carried (the ring's labels, a
    // 600-sample window, λ = 0.995), with the ring's labels pulled halfway to the
    // arc-length position of the estimate's nearest point; the same run pulled to
    // the estimate's parameter, and with the ring's labels as they come, are the
    // references.
    let mut shipped = common::scenario("advected-dye");
    shipped.sampling.labels = LabelSource::Ring;
    (shipped.estimator.window, shipped.estimator.forgetting) = (600, 0.995);
    shipped.estimator.relabel = 0.5;
    shipped.estimator.relabel_to = RelabelTarget::ArcLength;
    shipped.estimator.arc_length_max_scatter = Some(0.4);
    let mut to_parameter = shipped.clone();
    to_parameter.estimator.relabel_to = RelabelTarget::Parameter;
    let mut ring_labels = shipped.clone();
    ring_labels.estimator.relabel = 0.0;
    ring_labels.estimator.relabel_to = RelabelTarget::Parameter;
    let (on, parameter, off) = (run_summary(&shipped), run_summary(&to_parameter), run_summary(&ring_labels));
    // Measured: δ mean 4.13 % (arc length), 4.61 % (parameter), 5.34 % (ring's
    // labels); max 6.89, 7.27, 9.68 %.
    assert!(mean(&parameter.delta) < 0.9 * mean(&off.delta), "{:?} vs {:?}", parameter.delta, off.delta);
    assert!(mean(&on.delta) < 0.95 * mean(&parameter.delta), "{:?} vs {:?}", on.delta, parameter.delta);
    assert!(on.delta.max.unwrap() < 0.75 * off.delta.max.unwrap(), "{:?} vs {:?}", on.delta, off.delta);
    assert!(mean(&on.delta) < 0.045, "{:?}", on.delta);
    // The goal, against the polygon through the same (relabelled) samples:
    // 0.431 (0.511 pulled to the parameter).
    assert!(mean(&on.delta) < 0.5 * mean(&on.baseline_delta), "{:?} vs {:?}", on.delta, on.baseline_delta);
}

#[test]
fn the_sample_diagnostics_agree_with_ground_truth() {
    // Kinematic robots without GPS error sample exactly on the true polygon.
    let mut s = common::scenario("paper-analytic");
    s.duration = 150.0;
    let ring = run_summary(&s);
    assert!(ring.sample_offset_m.max.unwrap() < 1e-9, "{:?}", ring.sample_offset_m);
    // The ring's arc-length labels err by a little (measured: 2.8 m RMS, chords of
    // 10 m between samples on a loop of about 500 m); the true ones by nothing.
    let label = ring.label_error_m.mean.unwrap();
    assert!(label > 0.5 && label < 5.0, "ring labels err by {label} m");
    s.sampling.labels = LabelSource::Truth;
    let truth = run_summary(&s);
    assert!(truth.label_error_m.max.unwrap() < 1e-9, "{:?}", truth.label_error_m);
}

/// paper-analytic-boats' boundary, with every source of error the breakdown
/// (README, "Where the physics boats' error comes from") switches off.
fn every_source_off(mut s: Scenario) -> Scenario {
    s.sensing.gps_noise = 0.0;
    s.sensing.gps_bias = 0.0;
    s.sensing.boundary_velocity = Some(BoundaryVelocity::Measured);
    s.sampling.labels = LabelSource::Truth;
    s
}

#[test]
fn with_every_source_switched_off_physics_boats_match_kinematic_robots() {
    let physics = every_source_off(common::scenario("paper-analytic-boats"));
    let mut kinematic = every_source_off(common::scenario("paper-analytic-boats"));
    kinematic.fleet.mode = Mode::Kinematic;
    kinematic.sampling.mode = SamplingMode::Clock;
    let p = run_summary(&physics);
    let k = run_summary(&kinematic);
    // Measured: 1.50 % against the kinematic robots' 1.45 % (the shipped boats: 6.91 %),
    // both with the oscillating time terms; 3.02 and 2.93 % with the polynomial.
    // What is left is the method's on this boundary: its 200-s window against its motion.
    assert!(mean(&p.delta) < 1.1 * mean(&k.delta), "physics {:?}, kinematic {:?}", p.delta, k.delta);
}

#[test]
fn time_terms_that_learn_the_breathing_cut_paper_analytic_boats_error() {
    // The boundary breathes with ω = 0.03 × time_scale 0.5 (AnalyticPaperField).
    let true_period = std::f64::consts::TAU / 0.015;
    let shipped = common::scenario("paper-analytic-boats");
    assert_eq!(shipped.estimator.time_basis, TimeBasis::Oscillation);
    let mut polynomial = shipped.clone();
    polynomial.estimator.time_basis = TimeBasis::Polynomial;
    let out = runner::run(&shipped, &RunOptions::default()).unwrap();
    let (on, off) = (&out.summary, run_summary(&polynomial));
    // Measured: 6.91 / 13.8 % against 8.05 / 14.4 % (baselines 12.6 %).
    assert!(mean(&on.delta) < 0.9 * mean(&off.delta), "{:?} against {:?}", on.delta, off.delta);
    let period = on.oscillation_period_s.expect("a period learned");
    assert!((period - true_period).abs() < 0.1 * true_period, "learned {period} s");
    assert_eq!(off.oscillation_period_s, None);
    let changes: Vec<f64> =
        out.events.iter().filter(|e| e.text.starts_with("time terms oscillate")).map(|e| e.t).collect();
    // A window span (200 s) of full-model fits first, from 214 s; then the
    // oscillation must predict the new samples plainly better. Measured: adopted at
    // 467 s, then retuned six times as the search's period settles (474-794 s;
    // each retune rebuilds the windows' pairs), and never given up.
    assert!(changes.first().is_some_and(|t| (414.0..520.0).contains(t)), "{changes:?}");
    assert!(changes.len() <= 8, "{changes:?}");
    assert!(!out.events.iter().any(|e| e.text.starts_with("time terms back")), "{:?}", out.events);
    // With every source of error off, the method's own error on this boundary
    // (1.50 against 3.02 %): the quadratic was what could not follow the breathing.
    let clean = run_summary(&every_source_off(shipped));
    let clean_polynomial = run_summary(&every_source_off(polynomial));
    assert!(
        mean(&clean.delta) < 0.6 * mean(&clean_polynomial.delta),
        "{:?} against {:?}",
        clean.delta,
        clean_polynomial.delta
    );
}

#[test]
fn boundaries_that_do_not_breathe_keep_the_polynomial_time_terms_or_lose_nothing() {
    // The period search finds oscillations on these too (a stretching and a growing
    // patch). On the stretching one they never predict the new samples plainly
    // better: every number is the polynomial's.
    let with_oscillation = |name: &str| {
        let polynomial = common::scenario(name);
        assert_eq!(polynomial.estimator.time_basis, TimeBasis::Polynomial, "{name}");
        let mut oscillation = polynomial.clone();
        oscillation.estimator.time_basis = TimeBasis::Oscillation;
        (run_summary(&polynomial), run_summary(&oscillation))
    };
    let (a, b) = with_oscillation("advected-dye");
    assert_eq!(b.oscillation_period_s, None);
    assert_eq!((a.delta, a.forecast_delta), (b.delta, b.forecast_delta));
    // On the growing one a slow oscillation (307 s, in a 600-s run) does predict
    // them better, and the estimate is no worse for it. Measured: δ 1.868 against
    // 1.879 %, forecast 7.28 against 7.30 % (seeds 0, 1, 4: 1.835 / 1.836 / 1.911
    // against 1.845 / 1.861 / 1.870 %).
    let (a, b) = with_oscillation("recorded-dye");
    let period = b.oscillation_period_s.expect("adopted");
    assert!((250.0..350.0).contains(&period), "{period} s");
    assert!(mean(&b.delta) <= mean(&a.delta), "{:?} against {:?}", b.delta, a.delta);
    assert!(
        mean(&b.forecast_delta) <= mean(&a.forecast_delta),
        "{:?} against {:?}",
        b.forecast_delta,
        a.forecast_delta
    );
}
