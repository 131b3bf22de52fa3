//! Sweeps: rows per run, failed runs as rows, and shards that merge into the whole.

mod common;

use std::path::Path;
use std::process::Command;

use boundary_fleet::sweep::{WALL_COLUMNS, read_results};

/// `sweep scenarios/paper-analytic.toml ARGS --quiet --out OUT`, which must succeed.
fn sweep_paper_analytic(out: &Path, args: &[&str]) {
    let status = Command::new(env!("CARGO_BIN_EXE_boundary-fleet"))
        .arg("sweep")
        .arg(common::repo().join("scenarios/paper-analytic.toml"))
        .args(args)
        .args(["--quiet", "--out"])
        .arg(out)
        .output()
        .unwrap();
    assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
}

/// Two robot counts by two seeds, 200 s each, and `extra`.
fn sweep(out: &Path, extra: &[&str]) {
    let args = [&["--robots", "3,5", "--seeds", "0..2", "--set", "duration=200"], extra].concat();
    sweep_paper_analytic(out, &args);
}

/// Results without the machine-dependent columns.
fn comparable(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let (header, rows) = read_results(&dir.join("results.csv")).unwrap();
    let keep: Vec<usize> =
        (0..header.len()).filter(|&i| !WALL_COLUMNS.contains(&header[i].as_str())).collect();
    let pick = |r: &Vec<String>| keep.iter().map(|&i| r[i].clone()).collect::<Vec<_>>();
    (pick(&header), rows.iter().map(pick).collect())
}

#[test]
fn two_robot_counts_by_two_seeds_give_four_sane_rows_and_plots() {
    let dir = common::tempdir("sweep-all");
    sweep(&dir, &[]);
    let (header, rows) = read_results(&dir.join("results.csv")).unwrap();
    assert_eq!(rows.len(), 4);
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    let robots: Vec<&str> = rows.iter().map(|r| r[col("robots")].as_str()).collect();
    assert_eq!(robots, ["3", "3", "5", "5"]);
    for r in &rows {
        assert_eq!(r[col("status")], "ok");
        let d: f64 = r[col("delta_mean")].parse().unwrap();
        assert!(d > 0.0 && d < 0.06, "δ mean {d}");
        // paper-analytic's scored forecasts, in 200 s, are the learned motion's or,
        // until it has been scored, persistence's (measured: 0.48 and 0.78 the motion's).
        let motion: f64 = r[col("forecast_by_motion")].parse().unwrap();
        let persistence: f64 = r[col("forecast_by_persistence")].parse().unwrap();
        assert!(motion > 0.3 && (motion + persistence - 1.0).abs() < 1e-12, "{motion} {persistence}");
        let enclosed: f64 = r[col("enclosed_at_s")].parse().unwrap();
        assert!(enclosed > 0.0 && enclosed < 60.0);
        assert!(r[col("ring_messages")].parse::<u64>().unwrap() > 0);
        let share: f64 = r[col("labelled_share")].parse().unwrap();
        assert!(share > 0.9 && share <= 1.0, "labelled share {share}");
    }
    for plot in [
        "delta_over_time.svg",
        "forecast_by_poly.svg",
        "forecast_vs_horizon.svg",
        "delta_vs_samples.svg",
        "estimator_vs_baseline.svg",
    ] {
        let svg = std::fs::read_to_string(dir.join(plot)).unwrap();
        assert!(svg.contains("<svg") && svg.contains("δ"), "{plot} has labels");
    }
    // Forecast and persistence against the horizon: the same at 0 s, and persistence
    // worse the further ahead (the paper's boundary breathes with a 209-s period).
    let (h, rows) = read_results(&dir.join("forecast_vs_horizon.csv")).unwrap();
    assert_eq!(h, ["horizon_s", "forecast_delta_mean", "persistence_delta_mean", "delta_mean"]);
    let num = |r: &Vec<String>, i: usize| r[i].parse::<f64>().unwrap();
    assert_eq!(rows.len(), 7);
    assert_eq!(num(&rows[0], 0), 0.0);
    assert_eq!(num(&rows[0], 1), num(&rows[0], 2));
    for w in rows.windows(2) {
        assert!(num(&w[1], 0) > num(&w[0], 0) && num(&w[1], 2) > num(&w[0], 2), "{rows:?}");
    }
}

#[test]
fn shards_merge_into_the_unsharded_sweep() {
    let whole = common::tempdir("sweep-whole");
    sweep(&whole, &[]);
    let a = common::tempdir("sweep-a");
    let b = common::tempdir("sweep-b");
    sweep(&a, &["--shard", "1/2"]);
    sweep(&b, &["--shard", "2/2"]);
    assert_eq!(read_results(&a.join("results.csv")).unwrap().1.len(), 2);
    let merged = common::tempdir("sweep-merged");
    let out = Command::new(env!("CARGO_BIN_EXE_boundary-fleet"))
        .arg("merge")
        .arg(&b)
        .arg(&a)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(comparable(&merged), comparable(&whole));
    assert!(merged.join("forecast_by_poly.svg").exists());
    assert!(merged.join("forecast_vs_horizon.svg").exists());
}

#[test]
fn a_failed_run_is_a_row_with_its_error() {
    let dir = common::tempdir("sweep-fail");
    sweep_paper_analytic(&dir, &["--robots", "3", "--set", "duration=100", "--set", "fleet.speed=-1,20"]);
    let (header, rows) = read_results(&dir.join("results.csv")).unwrap();
    assert_eq!(rows.len(), 2);
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    assert_eq!(rows[0][col("status")], "error");
    assert!(
        rows[0][col("error")].contains("fleet.speed: must be a positive number (got -1)"),
        "{:?}",
        rows[0]
    );
    assert_eq!(rows[1][col("status")], "ok");
}

#[test]
fn a_runs_warnings_are_in_its_row() {
    // With M = 64 the 20-s run encloses at 17 s and makes no estimate in the 3 s after
    // (as `a_run_that_never_estimates_says_so` finds on the command line); M = 10 has
    // its first estimate at 17 s and no warning.
    let dir = common::tempdir("sweep-warnings");
    sweep_paper_analytic(
        &dir,
        &["--seeds", "0..1", "--set", "duration=20", "--set", "estimator.fourier=10,64"],
    );
    let (header, rows) = read_results(&dir.join("results.csv")).unwrap();
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    assert_eq!(rows.len(), 2);
    for r in &rows {
        let warnings = &r[col("warnings")];
        match r[col("estimator.fourier")].as_str() {
            "10" => assert_eq!(warnings, "", "{r:?}"),
            "64" => assert!(
                warnings.ends_with(
                    "paper-analytic.toml: the boundary was enclosed at 17.0 s but no estimate was made in the \
                     3.0 s after (estimator.window = 399 samples, 66.5 s of sampling)"
                ),
                "{warnings}"
            ),
            other => panic!("fourier {other}"),
        }
    }
}
