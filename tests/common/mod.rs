//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use boundary_fleet::runner::{self, RunOptions, RunOutput};
use boundary_fleet::scenario::Scenario;

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn scenario(name: &str) -> Scenario {
    Scenario::load(&repo().join("scenarios").join(format!("{name}.toml"))).expect("shipped scenario loads")
}

/// Parse scenario text as if it were a file in `scenarios/` (so relative asset paths resolve).
pub fn scenario_from(text: &str) -> Scenario {
    Scenario::from_toml(text, &repo().join("scenarios/inline-test.toml")).expect("test scenario parses")
}

pub fn run_with_history(s: &Scenario) -> RunOutput {
    runner::run(s, &RunOptions { keep_history: true, ..Default::default() }).expect("run succeeds")
}

pub fn run_to_rrd(s: &Scenario, rrd: &Path) -> RunOutput {
    let opts = RunOptions {
        sinks: boundary_fleet::recording::Sinks { rrd: Some(rrd.to_path_buf()), ..Default::default() },
        keep_history: true,
        ..Default::default()
    };
    runner::run(s, &opts).expect("run succeeds")
}

pub fn tempdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("boundary-fleet-test-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// 150 exact samples of the paper's boundary over t ∈ [0, 22.35] s: three robots a
/// third of the curve apart take turns every 0.15 s, each moving along s at `ds_dt`
/// per second. At 0.016 (a third of a lap each) the design matrix for M = 10, N = 2
/// has σ_min/σ_max = 4.9e-11, the ill-conditioned case of issue 17; faster robots
/// cover more of (s, t) and condition it better.
pub fn three_robots_on_the_paper_boundary(ds_dt: f64) -> Vec<boundary_fleet::estimation::Sample> {
    let field = boundary_fleet::field::analytic::AnalyticPaperField::default();
    (0..150)
        .map(|k| {
            let t = 0.15 * k as f64;
            let s = (k % 3) as f64 / 3.0 + ds_dt * t;
            boundary_fleet::estimation::Sample { t, s, p: field.gamma(t, s) }
        })
        .collect()
}

/// A command's stderr is one line: `error: `, naming the file and the field, never a panic.
pub fn assert_one_clear_line(stderr: &str, file: &Path, field: &str) {
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "expected one line, got: {stderr}");
    let line = lines[0];
    assert!(line.starts_with("error: "), "{line}");
    assert!(line.contains(&file.display().to_string()), "names the file: {line}");
    assert!(line.contains(field), "names the field `{field}`: {line}");
    assert!(!line.contains("panicked"), "{line}");
}
