//! Forecasts, bands and early estimates (issue 11), on the shipped scenarios,
//! against the truth the fleet never sees and the trivial forecast, persistence,
//! scored at the same ticks.

mod common;

use boundary_fleet::runner::{self, RunOptions};
use boundary_fleet::scenario::{ForecastModel, TimeBasis};

fn mean(s: &boundary_fleet::metrics::stats::StatsSummary) -> f64 {
    s.mean.expect("measured")
}

#[test]
fn the_learned_motion_beats_persistence_and_the_polynomial_on_the_paper_boundary() {
    let mut s = common::scenario("paper-analytic");
    assert_eq!(s.estimator.forecast_model, ForecastModel::Motion, "shipped with the learned motion");
    let learned = runner::run(&s, &RunOptions::default()).unwrap().summary;
    s.estimator.forecast_model = ForecastModel::Polynomial;
    let paper = runner::run(&s, &RunOptions::default()).unwrap().summary;
    // Persistence is the same in both: the estimates are.
    assert_eq!(learned.persistence_delta, paper.persistence_delta);
    assert_eq!(learned.delta, paper.delta);
    let (f, p, poly) =
        (mean(&learned.forecast_delta), mean(&learned.persistence_delta), mean(&paper.forecast_delta));
    // Measured: 5.87 % against persistence's 14.8 % and the polynomial's 18.8 %
    // ("dynamics", over six horizons and across the early fits' jumps: 11.4 %;
    // without the short forecasts' evidence, 7.12 %).
    assert!(f < 0.8 * p, "forecast {f}, persistence {p}");
    assert!(f < 0.5 * p, "forecast {f}, persistence {p}");
    // The goal: a 30-s forecast δ mean of 6 % at most.
    assert!(f <= 0.06, "forecast {f}");
    assert!(
        paper.forecast_skill.unwrap() < 0.0,
        "the paper's extrapolation loses to persistence: {poly} vs {p}"
    );
    assert!(learned.forecast_skill.unwrap() > 0.2);
    // What made the scored forecasts: the motion, but for the first ones (measured
    // 93.4 %); the paper's model is its polynomial throughout.
    let shares = &learned.forecast_methods;
    assert!((shares.values().sum::<f64>() - 1.0).abs() < 1e-12, "{shares:?}");
    assert!(shares["motion"] > 0.85 && shares["motion"] < 1.0, "{shares:?}");
    assert_eq!(paper.forecast_methods.len(), 1, "{:?}", paper.forecast_methods);
    assert_eq!(paper.forecast_methods["polynomial"], 1.0);
}

#[test]
fn the_learned_motion_never_does_much_worse_than_persistence() {
    // Where the estimates jitter more than the boundary moves in a horizon, there is
    // nothing to learn, and the rolling-origin check falls back to persistence.
    // On advected-dye (shipped with the measured current, "advect") the six-horizon
    // motion ("dynamics") no longer holds to this since its labels are carried: its
    // check takes the motion half the time and scores 1.05 of persistence. The
    // ten-horizon one ("motion") scores 0.84 there, and stands for it.
    for (name, model) in [
        ("advected-dye", ForecastModel::Motion),
        ("paper-analytic-boats", ForecastModel::Dynamics),
        ("fault-dropout", ForecastModel::Dynamics),
    ] {
        let mut s = common::scenario(name);
        s.estimator.forecast_model = model;
        // The quadratic in time (paper-analytic-boats ships oscillating terms, whose
        // own extrapolation the check may take: see the test after this one).
        s.estimator.time_basis = TimeBasis::Polynomial;
        let out = runner::run(&s, &RunOptions::default()).unwrap().summary;
        let (f, p) = (mean(&out.forecast_delta), mean(&out.persistence_delta));
        // Measured: 0.84, 1.00 and 0.70 of persistence.
        assert!(f < 1.02 * p, "{name}: forecast {f}, persistence {p}");
        // On paper-analytic-boats the check kept persistence throughout: the
        // forecasts scored are the estimates held, so the two scores agree (to the
        // rounding of the curve made again from its coefficients).
        if name == "paper-analytic-boats" {
            assert_eq!(out.forecast_methods.len(), 1, "{:?}", out.forecast_methods);
            assert_eq!(out.forecast_methods["persistence"], 1.0);
            assert!((f - p).abs() < 1e-6 * p, "{name}: forecast {f}, persistence {p}");
        }
    }
}

#[test]
fn oscillating_time_terms_carried_ahead_beat_persistence_on_paper_analytic_boats() {
    // Once the estimate's time terms oscillate (from 467 s), the fit carried to the
    // horizon is one more candidate of the check. Measured: 11.07 % against
    // persistence's 11.60 % (0.954; 0.86-0.95 over seeds 0-5, 1.00 without it), the
    // fit's own terms making 29 % of the scored forecasts.
    let s = common::scenario("paper-analytic-boats");
    assert_eq!(s.estimator.time_basis, TimeBasis::Oscillation);
    let out = runner::run(&s, &RunOptions::default()).unwrap().summary;
    let (f, p) = (mean(&out.forecast_delta), mean(&out.persistence_delta));
    assert!(f < 0.98 * p, "forecast {f}, persistence {p}");
    let share = out.forecast_methods.get("oscillation").copied().unwrap_or(0.0);
    assert!(share > 0.1 && share < 0.6, "{:?}", out.forecast_methods);
    // Its band, from the scored errors of the method chosen: measured 96 %.
    let coverage = mean(&out.forecast_band_coverage);
    assert!((0.85..=1.0).contains(&coverage), "forecast band coverage {coverage}");
}

#[test]
fn the_measured_current_carries_the_advected_patch_forecast() {
    // The patch is carried by the water; the boats' current meters sample it, and
    // the estimate carried through the fitted flow forecasts where persistence and
    // the learned motion cannot (the estimates jitter as much as the patch moves).
    let mut s = common::scenario("advected-dye");
    assert_eq!(s.estimator.forecast_model, ForecastModel::Advect, "shipped with the measured current");
    let advect = runner::run(&s, &RunOptions::default()).unwrap().summary;
    s.estimator.forecast_model = ForecastModel::Dynamics;
    let learned = runner::run(&s, &RunOptions::default()).unwrap().summary;
    assert_eq!(advect.forecast_methods.len(), 1, "{:?}", advect.forecast_methods);
    assert_eq!(advect.forecast_methods["advection"], 1.0);
    // The meter has its own noise stream: the estimates, and so persistence, are the same.
    assert_eq!(advect.delta, learned.delta);
    assert_eq!(advect.persistence_delta, learned.persistence_delta);
    let (f, p, l) =
        (mean(&advect.forecast_delta), mean(&advect.persistence_delta), mean(&learned.forecast_delta));
    // Measured: 5.32 % against persistence's 10.5 % (0.504; 0.501–0.508 over seeds
    // 0–5), and the six-horizon learned motion's 11.1 %.
    assert!(f <= 0.6 * p, "forecast {f}, persistence {p}");
    assert!(f < 0.7 * l, "forecast {f}, the learned motion {l}");
    // Its band, widened by the readings' scatter over the horizon: measured 98.8 %.
    let coverage = mean(&advect.forecast_band_coverage);
    assert!((0.85..=1.0).contains(&coverage), "forecast band coverage {coverage}");
}

#[test]
fn the_kalman_filter_forecasts_the_recorded_dye_best() {
    // The recorded patch drifts steadily: a constant-velocity filter of the
    // coefficients, chosen by the rolling-origin check, forecasts it best.
    let mut s = common::scenario("recorded-dye");
    assert_eq!(s.estimator.forecast_model, ForecastModel::Kalman, "shipped with the filter");
    let kalman = runner::run(&s, &RunOptions::default()).unwrap().summary;
    s.estimator.forecast_model = ForecastModel::Dynamics;
    let dynamics = runner::run(&s, &RunOptions::default()).unwrap().summary;
    assert_eq!(kalman.persistence_delta, dynamics.persistence_delta);
    let (f, p, d) =
        (mean(&kalman.forecast_delta), mean(&kalman.persistence_delta), mean(&dynamics.forecast_delta));
    // Measured: 7.30 % against persistence's 14.3 % and the motion alone's 10.6 %.
    assert!(f < 0.6 * p, "forecast {f}, persistence {p}");
    assert!(f < 0.8 * d, "forecast {f}, the learned motion alone {d}");
    // Its band, widened by the filter's recent errors, covers the truth: measured 99.3 %.
    let coverage = mean(&kalman.forecast_band_coverage);
    assert!((0.85..=1.0).contains(&coverage), "forecast band coverage {coverage}");
}

#[test]
fn the_band_is_calibrated_on_the_paper_boundary() {
    let out = runner::run(&common::scenario("paper-analytic"), &RunOptions::default()).unwrap().summary;
    let coverage = mean(&out.band_coverage);
    // A calibrated ±2σ band covers about 95 %; measured 96.2 %.
    assert!((0.85..=0.99).contains(&coverage), "band coverage {coverage}");
    let forecast = mean(&out.forecast_band_coverage);
    assert!((0.80..=1.0).contains(&forecast), "forecast band coverage {forecast}");
}

#[test]
fn estimates_start_within_a_minute_of_enclosure_and_stay_sane() {
    let out = runner::run(&common::scenario("advected-dye"), &RunOptions::default()).unwrap();
    let s = &out.summary;
    let enclosed = s.enclosed_at_s.unwrap();
    let first = s.first_estimate_at_s.unwrap();
    let full = s.full_model_at_s.unwrap();
    assert!(first - enclosed <= 60.0, "first estimate {first} s, enclosed {enclosed} s");
    // 140 samples a boat at one a second. Measured: 96 s after enclosure.
    assert!(full - enclosed > 90.0, "the full model waits for full windows: {full} s");
    // The early estimates are of a lowered degree, worse than the full model
    // (measured: 7.27 % against 3.96 %) but better than the polygon through the
    // full windows' samples (10.0 %).
    assert!(s.early_delta.max.unwrap() < 0.25, "{:?}", s.early_delta);
    assert!(
        mean(&s.early_delta) < 0.8 * mean(&s.baseline_delta),
        "{:?} vs {:?}",
        s.early_delta,
        s.baseline_delta
    );
    // The timeline marks both.
    let texts: Vec<&str> = out.events.iter().map(|e| e.text.as_str()).collect();
    assert!(texts.iter().any(|t| t.starts_with("first estimate at t =")), "{texts:?}");
    assert!(texts.iter().any(|t| t.starts_with("full model (time degree 2) takes over")), "{texts:?}");
}

#[test]
fn early_estimates_of_large_fleets_do_not_blow_up() {
    // Nine robots fill a third of the paper's window in a few seconds, too soon for a
    // time slope: the narrowest band picks the degree the data support.
    let mut s = common::scenario("paper-analytic");
    s.fleet.robots = 9;
    s.duration = 120.0;
    let out = runner::run(&s, &RunOptions { keep_history: true, ..Default::default() }).unwrap();
    let early: Vec<f64> = out.history.iter().filter_map(|r| r.early_delta).collect();
    assert!(early.len() > 20, "{} early estimates", early.len());
    assert!(early.iter().all(|&d| d < 0.1), "early δ up to {:?}", early.iter().cloned().fold(0.0, f64::max));
}

#[test]
fn the_window_is_the_fleets_so_more_robots_help() {
    // The paper's k = 399 samples in all: δ falls as robots are added (Sec. 6.1).
    let means: Vec<f64> = [3, 7]
        .iter()
        .map(|&n| {
            let mut s = common::scenario("paper-analytic");
            s.fleet.robots = n;
            mean(&runner::run(&s, &RunOptions::default()).unwrap().summary.delta)
        })
        .collect();
    // Measured 1.33 % and 0.31 %; the paper's claim for n = 7 is δ < 1 %.
    assert!(means[0] < 0.02 && means[1] < 0.005, "{means:?}");
    assert!(means[1] < 0.3 * means[0], "{means:?}");
}
