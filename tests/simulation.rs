//! The stepping `Simulation`: today's figures pinned, the same numbers however
//! the run is driven, and views and observers that see the run as it goes.

mod common;

use std::sync::{Arc, Mutex};

use boundary_fleet::metrics::stats::StatsSummary;
use boundary_fleet::runner::{self, RunOptions};
use boundary_fleet::scenario::{ForecastModel, TimeBasis};
use boundary_fleet::simulation::{Event, Observer, RunError, RunOutput, Simulation, Summary};

/// Relative agreement asked of pinned figures: they were printed with full precision.
const PIN_TOLERANCE: f64 = 1e-12;

/// Absolute agreement asked of pinned δ. The pins were printed when every δ went
/// through the clipper, which snaps vertices to a grid of 2⁻²⁹ of the scene's
/// half-extent; δ of star-shaped regions is now summed exactly, sector by sector,
/// and a star-shaped truth's area μ(Ω) too (so the baseline's δ, still clipped,
/// moves through its denominator).
/// The grid moves δ by at most 2 (P + P̂) step / μ(Ω) (the bound `metrics::delta`'s
/// tests check): up to 1.5e-8 for a roundish boundary of any size. The changes
/// seen are below 1e-9. The baseline's δ is now swept exactly too
/// (`metrics::sweep`), and its pins were printed again: they moved by at most
/// 1.07e-9 from the clipped ones.
const PIN_DELTA_TOLERANCE: f64 = 1e-9;

fn close(got: f64, want: f64) -> bool {
    (got - want).abs() <= PIN_TOLERANCE * want.abs().max(1e-300)
}

fn assert_stats_within(name: &str, got: &StatsSummary, want: [f64; 3], close: impl Fn(f64, f64) -> bool) {
    let got = [got.mean.unwrap(), got.max.unwrap(), got.last.unwrap()];
    for (g, w) in got.iter().zip(want) {
        assert!(close(*g, w), "{name}: got {got:?}, pinned {want:?}");
    }
}

fn assert_stats(name: &str, got: &StatsSummary, want: [f64; 3]) {
    assert_stats_within(name, got, want, close);
}

fn assert_delta_stats(name: &str, got: &StatsSummary, want: [f64; 3]) {
    assert_stats_within(name, got, want, |g, w| (g - w).abs() <= PIN_DELTA_TOLERANCE);
}

struct Pinned {
    enclosed_at_s: f64,
    samples: usize,
    ring_messages: u64,
    ring_bytes: u64,
    delta: [f64; 3],
    forecast_delta: [f64; 3],
    baseline_delta: [f64; 3],
    tracking_error_m: [f64; 3],
    distribution_error: [f64; 3],
}

fn assert_pinned(s: &Summary, p: &Pinned) {
    assert_eq!(s.enclosed_at_s, Some(p.enclosed_at_s));
    assert_eq!(s.samples, p.samples);
    assert_eq!(s.ring_messages, p.ring_messages);
    assert_eq!(s.ring_bytes, p.ring_bytes);
    assert_eq!(s.ring_resent, 0);
    assert_delta_stats("delta", &s.delta, p.delta);
    assert_delta_stats("forecast_delta", &s.forecast_delta, p.forecast_delta);
    assert_delta_stats("baseline_delta", &s.baseline_delta, p.baseline_delta);
    assert_stats("tracking_error_m", &s.tracking_error_m, p.tracking_error_m);
    assert_stats("distribution_error", &s.distribution_error, p.distribution_error);
}

/// The scenario with the paper's polynomial forecast, as it was shipped.
fn with_paper_model(name: &str) -> boundary_fleet::scenario::Scenario {
    let mut s = common::scenario(name);
    s.estimator.forecast_model = ForecastModel::Polynomial;
    s.estimator.time_basis = TimeBasis::Polynomial;
    s
}

/// Figures of `boundary-fleet run scenarios/paper-analytic.toml --summary`, printed
/// by the last version before the run became a `Simulation` (commit bbb44cd), with
/// the paper's polynomial forecast. Ring traffic is larger since estimates start
/// before the windows are full (issue 11): its figures are today's.
#[test]
fn paper_analytic_summary_is_unchanged() {
    let out = runner::run(&with_paper_model("paper-analytic"), &RunOptions::default()).unwrap();
    assert_eq!(out.summary.duration_s, 420.0);
    assert_pinned(
        &out.summary,
        &Pinned {
            enclosed_at_s: 17.0,
            samples: 2470,
            ring_messages: 9085,
            ring_bytes: 41692609,
            delta: [0.01332506582465623, 0.02728965574887538, 0.011804516105880028],
            forecast_delta: [0.18811113703561208, 0.39537621194638733, 0.0539362535610105],
            baseline_delta: [0.07273765847423869, 0.14572934085420888, 0.1307265558709776],
            tracking_error_m: [6.038471388892151e-16, 4.736951571734001e-15, 0.0],
            distribution_error: [6.570283987469157, 171.59965395888048, 8.816237975932864],
        },
    );
}

/// The same for the physics scenario (Rapier boats, GPS noise, bow sensor).
/// Re-pinned for issues 12 and 13, which changed what the boats do and sample: the
/// search spiral (enclosed at 48.0 s, was 104 s), samples at the dye sensor's
/// crossings, the relative GPS bias, and the full 3-DOF boat model (δ 9.63 /
/// 16.7 %, was 12.0 / 23.6 %). The bias offsets use the curve's analytic normal
/// (`CurveFit::normal_residuals`); with a finite difference, δ differed by 2e-8 relative.
/// Re-pinned again for the boats' speed from a Kalman filter of their fixes
/// (`control::motion`): enclosed at 45.9 s, δ 8.80 / 15.8 %. And for the fit's
/// forgetting factor, shipped at 0.99: δ 8.04 / 14.7 %. And for the cut that keeps
/// to the near pass (`sampling::cut::NEAR_BAND`): δ 8.05 / 14.4 %.
#[test]
fn paper_analytic_boats_summary_is_unchanged() {
    let out = runner::run(&with_paper_model("paper-analytic-boats"), &RunOptions::default()).unwrap();
    assert_eq!(out.summary.duration_s, 900.0);
    assert_pinned(
        &out.summary,
        &Pinned {
            enclosed_at_s: 45.875,
            samples: 2666,
            ring_messages: 12226,
            ring_bytes: 58833949,
            delta: [0.08045111448623869, 0.14411819129547015, 0.07787626273087697],
            forecast_delta: [0.19529607828835133, 0.35293632423706817, 0.1643549787920397],
            baseline_delta: [0.12610381318279879, 0.21244535350164523, 0.12587904501536318],
            tracking_error_m: [0.12512566967790972, 0.2934524793099009, 0.0746591298040197],
            distribution_error: [1.3594652050973002, 8.778918501946526, 1.9043161171667222],
        },
    );
}

/// The advected patch, as shipped (the measured current's forecast). Printed at
/// 2a04e54, before the cells' Runge–Kutta step by turned phases and the current's
/// pair as one matrix product (issue 14): both reorder sums and products, so the
/// run may move by rounding only, and did (1e-15 of the tracking error).
#[test]
fn advected_dye_summary_is_unchanged() {
    let out = runner::run(&common::scenario("advected-dye"), &RunOptions::default()).unwrap();
    assert_eq!(out.summary.duration_s, 480.0);
    assert_pinned(
        &out.summary,
        &Pinned {
            enclosed_at_s: 49.775000000000006,
            samples: 1388,
            ring_messages: 9670,
            ring_bytes: 23231953,
            delta: [0.039661640544365155, 0.06162521936132958, 0.04125305238905111],
            forecast_delta: [0.05318917376877964, 0.08548988640458449, 0.03795198718575727],
            baseline_delta: [0.10047411125099052, 0.14385901449926125, 0.11046994951219563],
            tracking_error_m: [0.12766084148323506, 1.17420882940709, 0.2388885827082988],
            distribution_error: [1.4909111596839675, 10.679826291000134, 2.6590566770572224],
        },
    );
}

/// Counts what it is shown, and checks the views agree with each other as it goes.
#[derive(Default)]
struct Tally {
    ticks: usize,
    steps: usize,
    events: Vec<String>,
    deltas: Vec<f64>,
    finished: bool,
}

struct TallyObserver(Arc<Mutex<Tally>>);

impl Observer for TallyObserver {
    fn on_event(&mut self, sim: &Simulation, event: &Event) -> Result<(), RunError> {
        assert_eq!(event.t, sim.time(), "events come at the step they happen");
        self.0.lock().unwrap().events.push(event.text.clone());
        Ok(())
    }

    fn on_tick(&mut self, sim: &Simulation) -> Result<(), RunError> {
        let row = sim.last_row().expect("a tick has a row");
        assert_eq!(row.t, sim.time());
        assert_eq!(sim.last_tick().unwrap().t, sim.time());
        if let Some(d) = row.delta {
            // The estimate view at the metrics' resolution is the curve δ was scored on.
            let points = sim.scenario().estimator.points as usize;
            let curve = sim.estimate(points).unwrap();
            let again = boundary_fleet::metrics::delta(&sim.truth(), &curve);
            assert_eq!(again, d);
            self.0.lock().unwrap().deltas.push(d);
        }
        self.0.lock().unwrap().ticks += 1;
        Ok(())
    }

    fn on_step(&mut self, _sim: &Simulation) -> Result<(), RunError> {
        self.0.lock().unwrap().steps += 1;
        Ok(())
    }

    fn on_finish(&mut self, _sim: &Simulation, _out: &mut RunOutput) -> Result<(), RunError> {
        self.0.lock().unwrap().finished = true;
        Ok(())
    }
}

#[test]
fn stepping_by_hand_gives_the_same_run_and_observers_see_all_of_it() {
    let mut s = common::scenario("fault-dropout");
    s.duration = 260.0;
    let whole = common::run_with_history(&s);

    let tally = Arc::new(Mutex::new(Tally::default()));
    let mut sim = Simulation::new(&s).unwrap();
    sim.add_observer(Box::new(TallyObserver(tally.clone())));
    assert_eq!(sim.time(), 0.0);
    assert!(sim.last_row().is_none() && sim.estimate(10).is_none());
    // Uneven advances, and single steps, end where one run ends.
    sim.step().unwrap();
    assert_eq!(sim.step_index(), 1);
    while !sim.is_finished() {
        sim.advance(7.3).unwrap();
        assert!(sim.time() <= s.duration + 1e-9);
    }
    assert_eq!(sim.time(), s.duration);
    let summary = sim.summary();
    let out = sim.finish().unwrap();

    let t = tally.lock().unwrap();
    assert!(t.finished);
    assert_eq!(t.ticks, whole.history.len());
    assert_eq!(t.steps, (s.duration / s.dt).round() as usize);
    let whole_deltas: Vec<f64> = whole.history.iter().filter_map(|r| r.delta).collect();
    assert_eq!(t.deltas, whole_deltas);
    let whole_events: Vec<&str> = whole.events.iter().map(|e| e.text.as_str()).collect();
    assert_eq!(t.events, whole_events);
    assert!(t.events.iter().any(|e| e.contains("robot 2 dropped out")));
    for (a, b) in [(&out.summary, &whole.summary), (&summary, &whole.summary)] {
        assert_eq!(a.delta, b.delta);
        assert_eq!(a.forecast_delta, b.forecast_delta);
        assert_eq!(a.samples, b.samples);
        assert_eq!(a.ring_bytes, b.ring_bytes);
    }
}

#[test]
fn views_describe_one_instant() {
    let mut s = common::scenario("paper-analytic-boats");
    s.duration = 400.0;
    let mut sim = Simulation::new(&s).unwrap();
    sim.advance(400.0).unwrap();
    assert!(sim.is_finished());
    let n = sim.robots();
    for i in 0..n {
        let truth = sim.true_state(i);
        let sensed = sim.sensed(i).expect("every boat has read its sensors");
        assert_eq!(sensed.t, sim.time());
        let fix = sensed.fix.expect("no GPS outage in this scenario");
        // Noise and bias are metres, not tens of metres.
        assert!((fix - truth.position).length() < 10.0, "{fix:?} vs {:?}", truth.position);
    }
    let estimate = sim.estimate_band(57).expect("estimating by 400 s");
    assert_eq!(estimate.len(), 57);
    assert!(estimate.iter().all(|(p, sigma)| p.is_finite() && *sigma > 0.0));
    // The views at any resolution agree with what was scored and drawn.
    let e = sim.last_estimate().unwrap();
    assert_eq!(sim.forecast(e.forecast.len()).unwrap(), e.forecast);
    assert_eq!(sim.forecast_band(e.forecast_band.len()).unwrap(), e.forecast_band);
    assert_eq!(sim.estimate_band(e.band.len()).unwrap(), e.band);
    let forecast = sim.forecast_band(33).unwrap();
    assert_eq!(forecast.len(), 33);
    assert!(forecast.iter().zip(sim.estimate_band(33).unwrap()).all(|(f, b)| f.1 >= b.1));
    assert_eq!(sim.forecast_horizon(), 30.0);
    let windows: Vec<usize> = (0..n).map(|i| sim.window_samples().filter(|(r, _)| *r == i).count()).collect();
    let per_robot = (s.estimator.window as usize).div_ceil(n);
    assert!(windows.iter().all(|&k| k == per_robot), "full windows: {windows:?}");
    let row = sim.last_row().unwrap();
    assert_eq!(row.samples_in_windows, windows.iter().sum::<usize>());
    assert!(sim.summary().enclosed_at_s.is_some());
    assert!(sim.events().iter().any(|e| e.text.starts_with("boundary enclosed")));
}

#[test]
fn a_simulation_rejects_a_scenario_edited_out_of_range() {
    let mut s = common::scenario("paper-analytic");
    s.sample_period = -1.0;
    let e = Simulation::new(&s).err().expect("rejected").to_string();
    assert!(e.contains("paper-analytic.toml: sample_period"), "{e}");
}

#[test]
fn an_unsound_hull_is_rejected_when_the_run_is_built() {
    let mut s = common::scenario("paper-analytic-boats");
    s.boat.mass = Some(-3.0);
    let e = Simulation::new(&s).err().expect("rejected").to_string();
    assert!(e.contains("paper-analytic-boats.toml: boat.mass"), "{e}");
}
