//! The scenario runner: a whole run as the command line and sweeps do it. Build
//! the [`Simulation`], attach observers (the Rerun recording, the history, the
//! progress bar), step until finished or stopped, finish.

mod observers;
mod record;

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::{InputError, InputResult};
use crate::recording::Sinks;
use crate::scenario::{Scenario, StartConfig};
use crate::simulation::{MetricRow, RunError, Simulation};

pub use crate::simulation::{RunOutput, Summary};
pub use observers::{HistoryObserver, ProgressObserver};
pub use record::RecordingObserver;

/// Options that do not belong in the scenario file.
#[derive(Clone, Default)]
pub struct RunOptions {
    pub sinks: Sinks,
    pub progress: bool,
    /// Keep a per-tick history of the metrics (for sweeps and tests).
    pub keep_history: bool,
    /// Set to stop the run early (Ctrl-C); the recording is still finished.
    pub stop: Option<Arc<AtomicBool>>,
}

/// Run a scenario to the end (or until `stop` is set).
///
/// The run goes onto one of rayon's workers, so that each tick's joins start on
/// its own thread and only their second half waits for the other worker. Called
/// from outside the pool, every join first waited for a worker to wake, and its
/// halves often ran one after the other beside the recording's threads
/// (`paper-analytic` with 9 robots, recording: 0.87 → 0.73 s, with the estimate first
/// in the tick's join; the same numbers).
pub fn run(s: &Scenario, opts: &RunOptions) -> Result<RunOutput, RunError> {
    rayon::scope(|_| run_on_this_thread(s, opts))
}

fn run_on_this_thread(s: &Scenario, opts: &RunOptions) -> Result<RunOutput, RunError> {
    let mut sim = Simulation::new(s)?;
    let sinks = &opts.sinks;
    if sinks.rrd.is_some() || sinks.connect.is_some() || sinks.spawn {
        let recording = RecordingObserver::open(&sim, sinks)?;
        sim.add_observer(Box::new(recording));
    }
    if opts.keep_history {
        sim.add_observer(Box::new(HistoryObserver::default()));
    }
    if opts.progress {
        let progress = ProgressObserver::new(&sim);
        sim.add_observer(Box::new(progress));
    }
    let stop_requested = || opts.stop.as_ref().is_some_and(|f| f.load(Ordering::Relaxed));
    while !sim.is_finished() {
        let stepped = if stop_requested() { sim.stop_early() } else { sim.step() };
        if let Err(e) = stepped {
            sim.abandon();
            return Err(e);
        }
    }
    sim.finish()
}

/// Apply command-line overrides and re-validate.
pub fn apply_overrides(
    mut s: Scenario,
    seed: Option<u64>,
    robots: Option<i64>,
    duration: Option<f64>,
) -> InputResult<Scenario> {
    if let Some(seed) = seed {
        s.seed = seed;
    }
    if let Some(n) = robots {
        if matches!(s.fleet.start, StartConfig::Positions(_)) {
            return Err(InputError::arg(
                "--robots",
                "this scenario lists explicit start positions; use a scenario with start = \"spread\"",
            ));
        }
        s.fleet.robots = n;
    }
    if let Some(d) = duration {
        s.duration = d;
    }
    let source = s.source.clone();
    s.validate().map_err(|e| e.with_file(&source))?;
    Ok(s)
}

/// The scenario as `run` takes it: the file with the `--set` values written in, then
/// the `--seed`, `--robots` and `--duration` overrides, validated. The command line and
/// Python's `run` and `Simulation` share it, so that they run the same scenario.
pub fn load_scenario(
    path: &Path,
    sets: &[(String, toml::Value)],
    seed: Option<u64>,
    robots: Option<i64>,
    duration: Option<f64>,
) -> InputResult<Scenario> {
    // The file is checked with the new duration in it, so that keys bounded by the
    // duration (recording.start) are held to the run's, not the file's.
    let mut sets = sets.to_vec();
    if let Some(d) = duration {
        sets.push(("duration".to_owned(), toml::Value::Float(d)));
    }
    apply_overrides(Scenario::load_with_sets(path, &sets)?, seed, robots, duration)
}

/// One column of the history: a number per tick (`None` where the tick had none) or a flag.
#[derive(Debug, Clone, PartialEq)]
pub enum HistoryColumn {
    Numbers(Vec<Option<f64>>),
    Flags(Vec<bool>),
}

/// The history by column, in the order of [`history_csv`], which is made from it (and
/// Python's `run(...).history`, so the two agree). Per-robot metrics hold the mean of
/// their absolute values over robots.
pub fn history_columns(rows: &[MetricRow]) -> Vec<(&'static str, HistoryColumn)> {
    let mean = |v: &[f64]| (!v.is_empty()).then(|| v.iter().map(|x| x.abs()).sum::<f64>() / v.len() as f64);
    let numbers =
        |f: &dyn Fn(&MetricRow) -> Option<f64>| HistoryColumn::Numbers(rows.iter().map(f).collect());
    vec![
        ("t", numbers(&|r| Some(r.t))),
        ("delta", numbers(&|r| r.delta)),
        ("early_delta", numbers(&|r| r.early_delta)),
        ("degree", numbers(&|r| r.degree.map(|d| d as f64))),
        ("forecast_delta", numbers(&|r| r.forecast_delta)),
        ("persistence_delta", numbers(&|r| r.persistence_delta)),
        ("baseline_delta", numbers(&|r| r.baseline_delta)),
        ("band_coverage", numbers(&|r| r.band_coverage)),
        ("forecast_band_coverage", numbers(&|r| r.forecast_band_coverage)),
        ("tracking_error_m", numbers(&|r| mean(&r.tracking_error))),
        ("distribution_error_m", numbers(&|r| mean(&r.distribution_error))),
        ("total_variation", numbers(&|r| r.total_variation)),
        ("samples_in_windows", numbers(&|r| Some(r.samples_in_windows as f64))),
        ("windows_full", HistoryColumn::Flags(rows.iter().map(|r| r.windows_full).collect())),
        ("sample_offset_m", numbers(&|r| r.sample_offset)),
        ("label_error_m", numbers(&|r| r.label_error)),
        ("estimate_age_s", numbers(&|r| r.estimate_age)),
        ("ring_bytes_per_s", numbers(&|r| Some(r.ring_bytes_per_s))),
    ]
}

/// The history as CSV: one row per tick, the columns of [`history_columns`]; a tick
/// without a value leaves its cell empty. (Whole numbers print without a fraction,
/// so `degree` and `samples_in_windows` read as integers.)
pub fn history_csv(rows: &[MetricRow]) -> String {
    let columns = history_columns(rows);
    let names: Vec<&str> = columns.iter().map(|(name, _)| *name).collect();
    let mut out = names.join(",") + "\n";
    for i in 0..rows.len() {
        let cells: Vec<String> = columns
            .iter()
            .map(|(_, c)| match c {
                HistoryColumn::Numbers(v) => v[i].map_or(String::new(), |x| format!("{x}")),
                HistoryColumn::Flags(v) => v[i].to_string(),
            })
            .collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}
