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
