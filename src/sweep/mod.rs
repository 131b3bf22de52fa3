//! Sweeps: many runs of one scenario over robot counts, seeds and `--set` values,
//! in parallel, shardable across machines, with the paper's figures as plots.
//!
//! Output directory:
//! - `results.csv`: one row per run: its parameters, then the summary figures, or its error;
//! - `runs/<id>.csv`: each run's per-tick history (what the plots are drawn from);
//! - `*.svg`: the plots (see [`plots`]).
//!
//! Runs are numbered in a fixed order (robots, then seeds, then each `--set` in
//! turn), so `--shard i/N` (1-based) takes every run whose id ≡ i−1 mod N, and
//! `merge` of all shards equals the unsharded sweep.

pub mod plan;
pub mod plots;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use crate::estimation::dynamics::Method;
use crate::runner::{self, RunOptions};
pub use plan::{Plan, RunSpec, parse_list, parse_seeds, parse_set, parse_shard};

/// One finished (or failed) run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    pub spec: RunSpec,
    pub summary: Option<runner::Summary>,
    pub error: Option<String>,
}

/// Columns of `results.csv` after the run id, robots, seed and the `--set` keys.
const SUMMARY_COLUMNS: [&str; 52] = [
    "status",
    "error",
    "enclosed_at_s",
    "samples",
    "ring_messages",
    "ring_bytes",
    "ring_dropped",
    "ring_bytes_per_s",
    "delta_mean",
    "delta_max",
    "delta_final",
    "forecast_delta_mean",
    "forecast_delta_max",
    "forecast_delta_final",
    "persistence_delta_mean",
    "persistence_delta_max",
    "persistence_delta_final",
    "baseline_delta_mean",
    "baseline_delta_max",
    "baseline_delta_final",
    "band_coverage_mean",
    "band_coverage_max",
    "band_coverage_final",
    "forecast_band_coverage_mean",
    "forecast_band_coverage_max",
    "forecast_band_coverage_final",
    "tracking_error_m_mean",
    "tracking_error_m_max",
    "tracking_error_m_final",
    "distribution_error_mean",
    "distribution_error_max",
    "distribution_error_final",
    "sample_offset_m_mean",
    "sample_offset_m_max",
    "sample_offset_m_final",
    "label_error_m_mean",
    "label_error_m_max",
    "label_error_m_final",
    "estimate_age_s_mean",
    "estimate_age_s_max",
    "estimate_age_s_final",
    "first_estimate_at_s",
    // Share of the scored forecasts each method made, in `Method::ALL`'s order.
    "forecast_by_persistence",
    "forecast_by_motion",
    "forecast_by_kalman",
    "forecast_by_polynomial",
    "forecast_by_oscillation",
    "forecast_by_advection",
    "labelled_share",
    // The run's warnings (as the command line prints them), joined by " | ".
    "warnings",
    "wall_s",
    "realtime_factor",
];

/// Columns that depend on the machine, not the run.
pub const WALL_COLUMNS: [&str; 2] = ["wall_s", "realtime_factor"];

/// Run every spec of the plan (this shard's only), writing results and histories to `out`.
pub fn run_plan(
    plan: &Plan,
    out: &Path,
    jobs: Option<usize>,
    progress: bool,
) -> Result<Vec<RunResult>, String> {
    std::fs::create_dir_all(out.join("runs")).map_err(|e| format!("{}: {e}", out.display()))?;
    let plan_path = out.join(plan::PLAN_FILE);
    std::fs::write(&plan_path, plan.to_file_text()).map_err(|e| format!("{}: {e}", plan_path.display()))?;
    let specs = plan.specs();
    let bar = if progress {
        let pb = indicatif::ProgressBar::new(specs.len() as u64);
        pb.set_style(
            indicatif::ProgressStyle::with_template("{spinner} sweep [{bar:40}] {pos}/{len} runs, eta {eta}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(pb)
    } else {
        None
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .map_err(|e| format!("--jobs: cannot start the worker pool: {e}"))?;
    let results: Vec<RunResult> = pool.install(|| {
        specs
            .par_iter()
            .map(|spec| {
                let r = run_one(plan, spec, out);
                if let Some(b) = &bar {
                    b.inc(1);
                }
                r
            })
            .collect()
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    write_results(out, &plan.set_keys(), &results)?;
    // The fixed-dataset forecast (Fig. 6) and the horizon experiment belong to run 0,
    // so to exactly one shard.
    if specs.iter().any(|s| s.id == 0) {
        if let Err(e) = plots::forecast_experiment(plan, out) {
            eprintln!("warning: no forecast plot: {e}");
        }
        if let Err(e) = plots::horizon_experiment(plan, out) {
            eprintln!("warning: no forecast-against-horizon plot: {e}");
        }
    }
    plots::draw_all(out, plan)?;
    Ok(results)
}

fn run_one(plan: &Plan, spec: &RunSpec, out: &Path) -> RunResult {
    let outcome = plan.scenario_for(spec).map_err(|e| e.to_string()).and_then(|s| {
        runner::run(&s, &RunOptions { keep_history: true, ..Default::default() }).map_err(|e| e.to_string())
    });
    match outcome {
        Ok(o) => {
            let path = out.join("runs").join(format!("{:04}.csv", spec.id));
            let written = std::fs::write(&path, runner::history_csv(&o.history));
            match written {
                Ok(()) => RunResult { spec: spec.clone(), summary: Some(o.summary), error: None },
                Err(e) => RunResult {
                    spec: spec.clone(),
                    summary: None,
                    error: Some(format!("{}: {e}", path.display())),
                },
            }
        }
        Err(e) => RunResult { spec: spec.clone(), summary: None, error: Some(e) },
    }
}

fn stat_cells(s: &crate::metrics::stats::StatsSummary) -> [String; 3] {
    let f = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v}"));
    [f(s.mean), f(s.max), f(s.last)]
}

/// Write `results.csv`, rows ordered by run id.
pub fn write_results(out: &Path, set_keys: &[String], results: &[RunResult]) -> Result<(), String> {
    let mut sorted: Vec<&RunResult> = results.iter().collect();
    sorted.sort_by_key(|r| r.spec.id);
    let path = out.join("results.csv");
    let mut w = csv::Writer::from_path(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut header: Vec<String> = vec!["run".into(), "robots".into(), "seed".into()];
    header.extend(set_keys.iter().cloned());
    header.extend(SUMMARY_COLUMNS.iter().map(|s| s.to_string()));
    w.write_record(&header).map_err(|e| e.to_string())?;
    for r in sorted {
        let mut row: Vec<String> =
            vec![r.spec.id.to_string(), r.spec.robots.to_string(), r.spec.seed.to_string()];
        for k in set_keys {
            row.push(r.spec.sets.iter().find(|(key, _)| key == k).map_or(String::new(), |(_, v)| v.clone()));
        }
        match &r.summary {
            Some(s) => {
                row.push("ok".into());
                row.push(String::new());
                row.push(s.enclosed_at_s.map_or(String::new(), |v| v.to_string()));
                row.push(s.samples.to_string());
                row.push(s.ring_messages.to_string());
                row.push(s.ring_bytes.to_string());
                row.push(s.ring_dropped.to_string());
                row.push(s.ring_bytes_per_s.to_string());
                for st in [
                    &s.delta,
                    &s.forecast_delta,
                    &s.persistence_delta,
                    &s.baseline_delta,
                    &s.band_coverage,
                    &s.forecast_band_coverage,
                    &s.tracking_error_m,
                    &s.distribution_error,
                    &s.sample_offset_m,
                    &s.label_error_m,
                    &s.estimate_age_s,
                ] {
                    row.extend(stat_cells(st));
                }
                row.push(s.first_estimate_at_s.map_or(String::new(), |v| v.to_string()));
                // Empty where no forecast was scored; 0 where others made them all.
                let scored = !s.forecast_methods.is_empty();
                for m in Method::ALL {
                    let share = s.forecast_methods.get(m.name()).copied().unwrap_or(0.0);
                    row.push(if scored { share.to_string() } else { String::new() });
                }
                row.push(s.labelled_share.map_or(String::new(), |v| v.to_string()));
                row.push(s.warnings.join(" | "));
                row.push(s.wall_s.to_string());
                row.push(s.realtime_factor.to_string());
            }
            None => {
                row.push("error".into());
                row.push(r.error.clone().unwrap_or_default());
                row.extend(std::iter::repeat_n(String::new(), SUMMARY_COLUMNS.len() - 2));
            }
        }
        w.write_record(&row).map_err(|e| e.to_string())?;
    }
    w.flush().map_err(|e| format!("{}: {e}", path.display()))
}

/// Read a `results.csv` as header + rows of strings.
pub fn read_results(path: &Path) -> Result<(Vec<String>, Vec<Vec<String>>), String> {
    let mut r = csv::Reader::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let header: Vec<String> =
        r.headers().map_err(|e| format!("{}: {e}", path.display()))?.iter().map(String::from).collect();
    let mut rows = Vec::new();
    for rec in r.records() {
        rows.push(rec.map_err(|e| format!("{}: {e}", path.display()))?.iter().map(String::from).collect());
    }
    Ok((header, rows))
}

/// Read one run's history (as written by [`runner::history_csv`]): (t, delta) pairs.
pub fn read_history_delta(path: &Path) -> Result<Vec<(f64, f64)>, String> {
    let (header, rows) = read_results(path)?;
    let ti =
        header.iter().position(|h| h == "t").ok_or_else(|| format!("{}: no t column", path.display()))?;
    let di = header
        .iter()
        .position(|h| h == "delta")
        .ok_or_else(|| format!("{}: no delta column", path.display()))?;
    Ok(rows.iter().filter_map(|r| Some((r[ti].parse().ok()?, r[di].parse().ok()?))).collect())
}

/// Combine shard directories into `out`: results (ordered by run id) and histories.
/// The plan file written with each shard must agree.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<usize, String> {
    if dirs.is_empty() {
        return Err("merge: name at least one sweep directory".into());
    }
    std::fs::create_dir_all(out.join("runs")).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut header: Option<Vec<String>> = None;
    let mut plan_text: Option<String> = None;
    let mut rows: BTreeMap<u64, Vec<String>> = BTreeMap::new();
    for d in dirs {
        let plan_path = d.join(plan::PLAN_FILE);
        let text =
            std::fs::read_to_string(&plan_path).map_err(|e| format!("{}: {e}", plan_path.display()))?;
        let text = plan::strip_shard(&text);
        match &plan_text {
            None => plan_text = Some(text),
            Some(p) if *p != text => {
                return Err(format!("{}: this shard belongs to a different sweep", plan_path.display()));
            }
            _ => {}
        }
        let (h, rs) = read_results(&d.join("results.csv"))?;
        match &header {
            None => header = Some(h),
            Some(prev) if *prev != h => {
                return Err(format!("{}: results have different columns", d.display()));
            }
            _ => {}
        }
        for r in rs {
            let id: u64 = r[0].parse().map_err(|_| format!("{}: bad run id `{}`", d.display(), r[0]))?;
            rows.insert(id, r);
            let src = d.join("runs").join(format!("{id:04}.csv"));
            for file in [plots::FORECAST_FILE, plots::HORIZON_FILE] {
                if id == 0 && d.join(file).exists() {
                    std::fs::copy(d.join(file), out.join(file)).map_err(|e| e.to_string())?;
                }
            }
            if src.exists() {
                std::fs::copy(&src, out.join("runs").join(format!("{id:04}.csv")))
                    .map_err(|e| format!("{}: {e}", src.display()))?;
            }
        }
    }
    let header = header.unwrap_or_default();
    let path = out.join("results.csv");
    let mut w = csv::Writer::from_path(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    w.write_record(&header).map_err(|e| e.to_string())?;
    for r in rows.values() {
        w.write_record(r).map_err(|e| e.to_string())?;
    }
    w.flush().map_err(|e| e.to_string())?;
    let plan_text = plan_text.unwrap_or_default();
    std::fs::write(out.join(plan::PLAN_FILE), &plan_text).map_err(|e| e.to_string())?;
    let plan = Plan::from_file_text(&plan_text)?;
    plots::draw_all(out, &plan)?;
    Ok(rows.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_forecast_share_columns_follow_the_methods() {
        let first = SUMMARY_COLUMNS.iter().position(|c| *c == "forecast_by_persistence").unwrap();
        for (k, m) in Method::ALL.iter().enumerate() {
            assert_eq!(SUMMARY_COLUMNS[first + k], format!("forecast_by_{}", m.name()));
        }
    }
}
