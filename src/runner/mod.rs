//! The scenario runner: a whole run as the command line and sweeps do it. Build
//! the [`Simulation`], attach observers (the Rerun recording, the history, the
//! progress bar), step until finished or stopped, finish.

mod observers;
mod record;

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
pub fn run(s: &Scenario, opts: &RunOptions) -> Result<RunOutput, RunError> {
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

/// The history as CSV: one row per tick; per-robot columns hold the mean over robots.
pub fn history_csv(rows: &[MetricRow]) -> String {
    let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v}"));
    let mean = |v: &[f64]| {
        if v.is_empty() {
            String::new()
        } else {
            format!("{}", v.iter().map(|x| x.abs()).sum::<f64>() / v.len() as f64)
        }
    };
    let mut out = String::from(
        "t,delta,early_delta,degree,forecast_delta,persistence_delta,baseline_delta,band_coverage,\
         forecast_band_coverage,tracking_error_m,distribution_error_m,total_variation,samples_in_windows,windows_full,\
         sample_offset_m,label_error_m\n",
    );
    for r in rows {
        let fields = [
            format!("{}", r.t),
            opt(r.delta),
            opt(r.early_delta),
            r.degree.map_or(String::new(), |d| d.to_string()),
            opt(r.forecast_delta),
            opt(r.persistence_delta),
            opt(r.baseline_delta),
            opt(r.band_coverage),
            opt(r.forecast_band_coverage),
            mean(&r.tracking_error),
            mean(&r.distribution_error),
            opt(r.total_variation),
            r.samples_in_windows.to_string(),
            r.windows_full.to_string(),
            opt(r.sample_offset),
            opt(r.label_error),
        ];
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    out
}
