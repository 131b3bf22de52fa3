//! `boundary-fleet maneuver`: the shipped maneuver files run, the outputs have the
//! documented shape, and bad input gives one clear line and a non-zero exit.

mod common;

use common::assert_one_clear_line;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_boundary-fleet"))
}

fn shipped(name: &str) -> PathBuf {
    common::repo().join("maneuvers").join(format!("{name}.toml"))
}

fn maneuver(file: &Path, extra: &[&std::ffi::OsStr]) -> Output {
    bin().arg("maneuver").arg(file).args(extra).output().unwrap()
}

/// Write `text` as a maneuver file and run it; return (success, stderr, path).
fn run_text(tag: &str, text: &str) -> (bool, String, PathBuf) {
    let dir = common::tempdir(&format!("maneuver-{tag}"));
    let path = dir.join("bad.toml");
    std::fs::write(&path, text).unwrap();
    let out = maneuver(&path, &[]);
    (out.status.success(), String::from_utf8_lossy(&out.stderr).to_string(), path)
}

const GOOD: &str = r#"
name = "t"
duration = 40.0
[boat]
preset = "otter"
[maneuver]
kind = "turning"
thrust = [119.68, 59.84]
"#;

#[test]
fn zigzag_writes_summary_csv_and_recording() {
    let dir = common::tempdir("maneuver-outputs");
    let (json, csv, rrd) = (dir.join("s.json"), dir.join("t.csv"), dir.join("z.rrd"));
    let out = maneuver(
        &shipped("otter-zigzag-20-20"),
        &[
            "--summary".as_ref(),
            json.as_ref(),
            "--csv".as_ref(),
            csv.as_ref(),
            "--rrd".as_ref(),
            rrd.as_ref(),
        ],
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("overshoots") && stdout.contains("recording"), "{stdout}");

    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    for key in [
        "steady_surge_mps",
        "steady_speed_mps",
        "steady_yaw_rate_deg_s",
        "drift_angle_deg",
        "turning_radius_m",
        "t63_s",
        "t90_s",
        "time_to_angle_s",
        "zigzag_overshoots_deg",
        "zigzag_period_s",
    ] {
        assert!(summary.get(key).is_some(), "{key} missing: {summary}");
    }
    assert_eq!(summary["kind"], "zigzag");
    assert!(summary["zigzag_overshoots_deg"].as_array().unwrap().len() >= 10);

    // 10 Hz rows from t = 0 to 120 s, at rest at the origin first.
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,x,y,psi,u,v,r"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 1201);
    assert_eq!(rows[0], vec![0.0; 7]);
    assert_eq!(rows[1][0], 0.1);
    assert_eq!(rows[1200][0], 120.0);
    // Straight ahead along +x during the 20 s approach.
    assert!(rows[200][1] > 50.0 && rows[200][2].abs() < 1e-6 && rows[200][3].abs() < 1e-6, "{:?}", rows[200]);

    let contents = boundary_fleet::recording::inspect::read_rrd(&rrd).unwrap();
    for e in ["world/track", "world/boat", "plots/u", "plots/v", "plots/r"] {
        assert!(contents.entities.contains(e), "{e} missing: {:?}", contents.entities);
    }
}

#[test]
fn speed_step_and_turning_summaries_have_no_zigzag_fields() {
    let dir = common::tempdir("maneuver-plain");
    for name in ["otter-speed-step", "otter-turning"] {
        let json = dir.join(format!("{name}.json"));
        let out = maneuver(&shipped(name), &["--summary".as_ref(), json.as_ref()]);
        assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert!(summary.get("zigzag_period_s").is_none(), "{summary}");
        assert!(summary["t90_s"].as_f64().unwrap() > summary["t63_s"].as_f64().unwrap());
        // A speed step goes straight: no radius (null); a turn has one.
        assert_eq!(summary["turning_radius_m"].is_null(), name == "otter-speed-step", "{summary}");
    }
}

#[test]
fn unknown_kind() {
    let (ok, err, path) = run_text("kind", &GOOD.replace("\"turning\"", "\"spiral\""));
    assert!(!ok);
    assert_one_clear_line(&err, &path, "maneuver.kind");
    assert!(err.contains("speed-step") && err.contains("zigzag"), "says what is allowed: {err}");
}

#[test]
fn thrust_outside_the_boat_range() {
    let (ok, err, path) = run_text("thrust", &GOOD.replace("59.84]", "150.0]"));
    assert!(!ok);
    assert_one_clear_line(&err, &path, "maneuver.thrust[1]");
    assert!(err.contains("-66.708 and 119.682"), "{err}");
}

#[test]
fn bad_boat_override() {
    let (ok, err, path) =
        run_text("boat", &GOOD.replace("preset = \"otter\"", "preset = \"otter\"\ncg_x = 4.0"));
    assert!(!ok);
    assert_one_clear_line(&err, &path, "boat.cg_x");
    let (ok, err, path) = run_text("preset", &GOOD.replace("\"otter\"", "\"dinghy\""));
    assert!(!ok);
    assert_one_clear_line(&err, &path, "boat.preset");
    assert!(err.contains("\"otter\""), "{err}");
}

#[test]
fn zigzag_fields_are_checked() {
    let zz = GOOD.replace(
        "kind = \"turning\"\nthrust = [119.68, 59.84]",
        "kind = \"zigzag\"\napproach = [119.68, 119.68]\nturn = [119.68, 59.84]\nangle = 20.0",
    );
    let (ok, err, path) = run_text("zz-missing", &zz);
    assert!(!ok);
    assert_one_clear_line(&err, &path, "approach_time");
    let zz = zz.replace("angle = 20.0", "angle = 20.0\napproach_time = 35.0");
    let (ok, err, path) = run_text("zz-late", &zz);
    assert!(!ok);
    assert_one_clear_line(&err, &path, "maneuver.approach_time");
}

#[test]
fn short_duration_wrong_type_and_missing_file() {
    let (ok, err, path) = run_text("short", &GOOD.replace("duration = 40.0", "duration = 10.0"));
    assert!(!ok);
    assert_one_clear_line(&err, &path, "duration");
    assert!(err.contains("between 30 and"), "{err}");
    let (ok, err, path) = run_text("type", &GOOD.replace("duration = 40.0", "duration = \"long\""));
    assert!(!ok);
    assert_one_clear_line(&err, &path, "duration");
    let missing = common::tempdir("maneuver-missing").join("nope.toml");
    let out = maneuver(&missing, &[]);
    assert!(!out.status.success());
    assert_one_clear_line(&String::from_utf8_lossy(&out.stderr), &missing, "file not found");
}

#[test]
fn unwritable_output_is_one_line() {
    let dir = common::tempdir("maneuver-unwritable");
    let file = dir.join("ok.toml");
    std::fs::write(&file, GOOD).unwrap();
    let bad = dir.join("no-such-dir").join("s.json");
    let out = maneuver(&file, &["--summary".as_ref(), bad.as_ref()]);
    assert!(!out.status.success());
    assert_one_clear_line(&String::from_utf8_lossy(&out.stderr), &bad, "s.json");
}
