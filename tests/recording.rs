//! Recordings: every shipped scenario writes an .rrd that Rerun's own decoder reads
//! back with the documented entities; runs are deterministic.

mod common;

use boundary_fleet::recording::entities;
use boundary_fleet::recording::inspect::read_rrd;
use boundary_fleet::scenario::{BoundaryConfig, ForecastModel, LabelSource};
use boundary_fleet::simulation::Summary;

#[test]
fn short_run_of_each_shipped_scenario_writes_a_readable_rrd() {
    let dir = common::tempdir("rrd");
    for name in [
        "paper-analytic",
        "paper-analytic-boats",
        "recorded-dye",
        "advected-dye",
        "fault-dropout",
        "large-fleet",
    ] {
        let mut s = common::scenario(name);
        // Long enough to enclose and fill the windows, so every entity appears.
        s.duration = match name {
            "large-fleet" => 70.0,
            "paper-analytic" | "fault-dropout" => 120.0,
            "recorded-dye" => 150.0,
            _ => 320.0,
        };
        s.validate().unwrap();
        let rrd = dir.join(format!("{name}.rrd"));
        let out = common::run_to_rrd(&s, &rrd);
        assert!(out.summary.enclosed_at_s.is_some(), "{name} encloses");
        let contents = read_rrd(&rrd).unwrap_or_else(|e| panic!("{name}: {e}"));
        let with_flow = matches!(s.boundary, BoundaryConfig::Advected { .. });
        let carried = s.estimator.forecast_model == ForecastModel::Advect;
        let carried_labels = s.sampling.labels == LabelSource::Carried;
        for e in entities::expected(s.robots(), with_flow, carried, carried_labels) {
            assert!(
                contents.entities.contains(&e),
                "{name}: missing entity {e}; has {:?}",
                contents.entities
            );
        }
    }
}

fn strip_wall(mut s: Summary) -> Summary {
    s.wall_s = 0.0;
    s.realtime_factor = 0.0;
    s
}

#[test]
fn same_seed_same_summary() {
    for name in ["paper-analytic-boats", "fault-dropout"] {
        let mut s = common::scenario(name);
        s.duration = 200.0;
        let a = strip_wall(common::run_with_history(&s).summary);
        let b = strip_wall(common::run_with_history(&s).summary);
        assert_eq!(a, b, "{name}");
        s.seed += 1;
        let c = strip_wall(common::run_with_history(&s).summary);
        if name == "paper-analytic-boats" {
            assert_ne!(a.tracking_error_m, c.tracking_error_m, "a different seed changes the noise");
        }
    }
}

#[test]
fn stopped_run_still_leaves_a_valid_recording() {
    use std::sync::Arc;
    use std::sync::atomic::AtomicBool;
    let dir = common::tempdir("stop");
    let s = common::scenario("paper-analytic");
    let rrd = dir.join("stopped.rrd");
    let stop = Arc::new(AtomicBool::new(true));
    let opts = boundary_fleet::runner::RunOptions {
        sinks: boundary_fleet::recording::Sinks { rrd: Some(rrd.clone()), ..Default::default() },
        stop: Some(stop),
        ..Default::default()
    };
    let out = boundary_fleet::runner::run(&s, &opts).unwrap();
    assert!(out.summary.stopped_early);
    let contents = read_rrd(&rrd).unwrap();
    assert!(contents.entities.contains(entities::EVENTS));
}

/// Frames are buffered per entity and sent as columns once an entity's rows make a
/// chunk (the truth's after about 50 s) or are two minutes old (a boat's tracking
/// error); a run that ends between two flushes, finished or abandoned after an
/// error, loses none.
#[test]
fn frames_between_flushes_reach_the_file_on_finish_and_on_abandon() {
    use boundary_fleet::runner::RecordingObserver;
    use boundary_fleet::simulation::Simulation;
    let dir = common::tempdir("flush");
    let s = common::scenario("paper-analytic");
    for abandon in [false, true] {
        let rrd = dir.join(format!("part-{abandon}.rrd"));
        let mut sim = Simulation::new(&s).unwrap();
        let sinks = boundary_fleet::recording::Sinks { rrd: Some(rrd.clone()), ..Default::default() };
        let observer = RecordingObserver::open(&sim, &sinks).unwrap();
        sim.add_observer(Box::new(observer));
        sim.advance(130.0).unwrap();
        let ticks = (sim.time() * s.recording.rate).round() as usize + 1;
        if abandon {
            sim.abandon();
        } else {
            sim.stop_early().unwrap();
            sim.finish().unwrap();
        }
        let contents = read_rrd(&rrd).unwrap();
        let truth = &contents.rows[&(entities::TRUE_BOUNDARY.to_string(), "LineStrips2D:strips".to_string())];
        assert_eq!(truth.len(), ticks, "abandon = {abandon}: one frame per tick up to 130 s");
        assert_eq!(truth.last().unwrap().0, 130_000_000_000, "the last frame, at 130 s");
        let error = &contents.rows[&(entities::tracking_error(0), "Scalars:scalars".to_string())];
        assert_eq!(error.len(), ticks, "abandon = {abandon}: the tracking error at every tick");
        assert!(contents.chunks > contents.entities.len(), "some entities flushed before the end");
    }
}

#[test]
fn ctrl_c_on_the_command_line_finishes_the_file() {
    let dir = common::tempdir("sigint");
    let rrd = dir.join("int.rrd");
    let scenario = common::repo().join("scenarios/advected-dye.toml");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_boundary-fleet"))
        .arg("run")
        .arg(&scenario)
        .args(["--duration", "100000", "--quiet", "--rrd"])
        .arg(&rrd)
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_secs(3));
    // SIGINT, as Ctrl-C sends.
    let ok = std::process::Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(ok.success());
    let status = child.wait().unwrap();
    assert!(status.success(), "exits cleanly after Ctrl-C");
    let out = std::io::read_to_string(child.stdout.take().unwrap()).unwrap();
    assert!(out.contains("stopped early"), "{out}");
    let contents = read_rrd(&rrd).unwrap();
    assert!(contents.entities.contains(entities::TRUE_BOUNDARY));
}

#[test]
fn summary_json_has_the_documented_fields() {
    let dir = common::tempdir("json");
    let json = dir.join("s.json");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_boundary-fleet"))
        .arg("run")
        .arg(common::repo().join("scenarios/fault-dropout.toml"))
        .args(["--duration", "150", "--quiet", "--rrd"])
        .arg(dir.join("x.rrd"))
        .arg("--summary")
        .arg(&json)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    for key in [
        "scenario",
        "robots",
        "seed",
        "mode",
        "duration_s",
        "wall_s",
        "realtime_factor",
        "enclosed_at_s",
        "samples",
        "ring_messages",
        "ring_bytes",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    for key in ["delta", "forecast_delta", "baseline_delta", "tracking_error_m", "distribution_error"] {
        for stat in ["mean", "max", "final"] {
            assert!(v[key].get(stat).is_some(), "missing {key}.{stat}");
        }
    }
    assert_eq!(v["robots"], 5);
    assert!(v["delta"]["mean"].as_f64().unwrap() < 0.05);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("delta") && stdout.contains("ring:"), "{stdout}");
}
