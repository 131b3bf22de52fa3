//! Inputs under fire: generated malformed and adversarial scenario files, contour
//! CSVs, samples CSVs and maneuver files. Each must end with one clear line of
//! error or load and run; none may panic (a panic fails the property). Runs are
//! cut to a few hundred steps, so a valid but enormous scenario cannot hang the
//! suite; the case counts are bounded so that CI stays quick.

mod common;

use std::fmt::Display;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use boundary_fleet::estimation::samples_csv::parse_samples;
use boundary_fleet::estimation::user_fit;
use boundary_fleet::field::recorded::parse_frames;
use boundary_fleet::maneuver::{self, Maneuver};
use boundary_fleet::scenario::Scenario;
use boundary_fleet::simulation::Simulation;
use proptest::prelude::*;

const SCENARIOS: [&str; 6] = [
    "paper-analytic",
    "paper-analytic-boats",
    "advected-dye",
    "fault-dropout",
    "recorded-dye",
    "large-fleet",
];
const MANEUVERS: [&str; 3] = ["otter-speed-step", "otter-turning", "otter-zigzag-20-20"];
/// Steps a run that loads is taken through.
const STEPS: usize = 300;

/// An error must be one non-empty line.
fn assert_one_line(e: impl Display) {
    let text = e.to_string();
    assert!(!text.trim().is_empty(), "an empty error");
    assert!(!text.contains('\n'), "an error of more than one line: {text}");
}

/// Build the run and take it a few hundred steps; errors must be one clear line.
fn run_briefly(s: &Scenario) {
    let mut sim = match Simulation::new(s) {
        Ok(sim) => sim,
        Err(e) => return assert_one_line(e),
    };
    for _ in 0..STEPS {
        if sim.is_finished() {
            break;
        }
        if let Err(e) = sim.step() {
            sim.abandon();
            return assert_one_line(e);
        }
    }
    match sim.finish() {
        Ok(out) => assert!(out.summary.wall_s >= 0.0),
        Err(e) => assert_one_line(e),
    }
}

fn load_and_run(text: &str, path: &Path) {
    match Scenario::from_toml(text, path) {
        Ok(s) => run_briefly(&s),
        Err(e) => assert_one_line(e),
    }
}

fn maneuver_briefly(text: &str, path: &Path) {
    match Maneuver::from_toml(text, path) {
        Ok(mut m) => {
            m.duration = m.duration.min(STEPS as f64 * m.dt);
            if let Err(e) = maneuver::run(&m) {
                assert_one_line(e);
            }
        }
        Err(e) => assert_one_line(e),
    }
}

fn shipped(dir: &str, name: &str) -> (String, PathBuf) {
    let path = common::repo().join(dir).join(format!("{name}.toml"));
    (std::fs::read_to_string(&path).unwrap(), path)
}

/// Values a hostile or careless file might put anywhere.
fn hostile_value() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e308".to_string()),
        Just("-1e308".to_string()),
        Just("1e-300".to_string()),
        Just("0".to_string()),
        Just("-1".to_string()),
        Just("0.0".to_string()),
        Just("9223372036854775807".to_string()),
        Just("-9223372036854775808".to_string()),
        Just("\"text\"".to_string()),
        Just("\"\"".to_string()),
        Just("true".to_string()),
        Just("[]".to_string()),
        Just("[nan, 1e308]".to_string()),
        Just("[[0.0, 0.0], [0.0, 0.0], [0.0, 0.0]]".to_string()),
        Just("{ a = 1 }".to_string()),
        Just("1979-05-27".to_string()),
        (-1e6f64..1e6).prop_map(|x| format!("{x}")),
        (-100i64..2000).prop_map(|x| x.to_string()),
    ]
}

/// What can happen to one line of a file.
#[derive(Debug, Clone)]
enum Edit {
    /// Give the key on this line another value.
    Value(String),
    Delete,
    /// The line twice: a duplicate key (or table).
    Duplicate,
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        6 => hostile_value().prop_map(Edit::Value),
        1 => Just(Edit::Delete),
        1 => Just(Edit::Duplicate),
    ]
}

/// `text` with edits on the lines picked by `picks` (indices wrap).
fn edited(text: &str, edits: &[(usize, Edit)]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for (pick, edit) in edits {
        if lines.is_empty() {
            break;
        }
        let i = pick % lines.len();
        match edit {
            Edit::Value(v) => {
                if let Some((key, _)) = lines[i].split_once('=') {
                    lines[i] = format!("{key}= {v}");
                }
            }
            Edit::Delete => {
                lines.remove(i);
            }
            Edit::Duplicate => {
                let line = lines[i].clone();
                lines.insert(i, line);
            }
        }
    }
    lines.join("\n")
}

static CASE: AtomicUsize = AtomicUsize::new(0);

/// A fresh file in the suite's temporary folder.
fn temp_file(ext: &str) -> PathBuf {
    let dir = common::tempdir("fuzz");
    dir.join(format!("case-{}.{ext}", CASE.fetch_add(1, Ordering::Relaxed)))
}

/// A coordinate, sometimes hostile.
fn coordinate() -> impl Strategy<Value = String> {
    prop_oneof![
        8 => (-0.2f64..0.2).prop_map(|x| format!("{x:.6}")),
        1 => prop_oneof![Just("nan"), Just("inf"), Just("-inf"), Just("1e308"), Just(""), Just("x"), Just("0")]
            .prop_map(str::to_string),
    ]
}

/// Contour frames as CSV rows: a few times (maybe repeated or out of order), each
/// with a handful of vertices (maybe too few, repeated, collinear or crossing).
fn contour_csv() -> impl Strategy<Value = String> {
    let vertex = (coordinate(), coordinate());
    let frame = (
        prop_oneof![(0u32..4).prop_map(|t| t.to_string()), Just("nan".to_string())],
        prop::collection::vec(vertex, 0..10),
    );
    (prop::collection::vec(frame, 0..4), any::<bool>()).prop_map(|(frames, header)| {
        let mut csv = if header { "t,x,y\n".to_string() } else { String::new() };
        for (t, vertices) in frames {
            for (x, y) in vertices {
                csv.push_str(&format!("{t},{x},{y}\n"));
            }
        }
        csv
    })
}

/// A recorded-dye scenario that reads `contour`.
fn recorded_scenario(contour: &Path) -> String {
    let (text, _) = shipped("scenarios", "recorded-dye");
    text.replace("../assets/recorded-dye.csv", &contour.display().to_string())
}

/// Samples CSV rows t,s,x,y with hostile values mixed in.
fn samples_csv() -> impl Strategy<Value = String> {
    let value = prop_oneof![
        8 => (-100.0f64..100.0).prop_map(|x| format!("{x}")),
        1 => prop_oneof![Just("nan"), Just("inf"), Just("1e308"), Just(""), Just("abc")].prop_map(str::to_string),
    ];
    let row = prop::collection::vec(value, 3..6);
    (prop::collection::vec(row, 0..120), any::<bool>()).prop_map(|(rows, header)| {
        let mut csv = if header { "t,s,x,y\n".to_string() } else { String::new() };
        for r in rows {
            csv.push_str(&r.join(","));
            csv.push('\n');
        }
        csv
    })
}

fn cases(n: u32) -> ProptestConfig {
    ProptestConfig { cases: n, failure_persistence: None, ..ProptestConfig::default() }
}

proptest! {
    #![proptest_config(cases(1000))]

    /// Random bytes, as every format (most fail to parse: cheap, so many of them).
    #[test]
    fn random_bytes_give_a_clear_error_or_a_run(bytes in prop::collection::vec(any::<u8>(), 0..600)) {
        let text = String::from_utf8_lossy(&bytes);
        let path = common::repo().join("scenarios/fuzz.toml");
        load_and_run(&text, &path);
        maneuver_briefly(&text, &common::repo().join("maneuvers/fuzz.toml"));
        if let Err(e) = parse_frames(&bytes[..], Path::new("fuzz.csv")) {
            assert_one_line(e);
        }
        if let Err(e) = parse_samples(&bytes[..], Path::new("fuzz.csv")) {
            assert_one_line(e);
        }
    }

}

proptest! {
    #![proptest_config(cases(250))]

    /// Every shipped scenario and maneuver file cut short anywhere.
    #[test]
    fn truncated_files_give_a_clear_error_or_a_run(which in 0usize..9, at in 0.0f64..1.0) {
        if which < SCENARIOS.len() {
            let (text, path) = shipped("scenarios", SCENARIOS[which]);
            let cut = text.char_indices().map(|(i, _)| i).nth((at * text.len() as f64) as usize).unwrap_or(text.len());
            load_and_run(&text[..cut], &path);
        } else {
            let (text, path) = shipped("maneuvers", MANEUVERS[which - SCENARIOS.len()]);
            let cut = text.char_indices().map(|(i, _)| i).nth((at * text.len() as f64) as usize).unwrap_or(text.len());
            maneuver_briefly(&text[..cut], &path);
        }
    }

    /// Shipped files with hostile values, deleted lines and duplicate keys.
    #[test]
    fn edited_files_give_a_clear_error_or_a_run(
        which in 0usize..9,
        edits in prop::collection::vec((any::<usize>(), edit()), 1..4),
    ) {
        if which < SCENARIOS.len() {
            let (text, path) = shipped("scenarios", SCENARIOS[which]);
            load_and_run(&edited(&text, &edits), &path);
        } else {
            let (text, path) = shipped("maneuvers", MANEUVERS[which - SCENARIOS.len()]);
            maneuver_briefly(&edited(&text, &edits), &path);
        }
    }

    /// Contour recordings with repeated, unordered, degenerate or crossing frames.
    #[test]
    fn adversarial_contours_give_a_clear_error_or_a_run(csv in contour_csv()) {
        let contour = temp_file("csv");
        std::fs::write(&contour, &csv).unwrap();
        let scenario = temp_file("toml");
        load_and_run(&recorded_scenario(&contour), &scenario);
        let _ = std::fs::remove_file(&contour);
    }

    /// Samples with hostile values, too few of them, ragged rows.
    #[test]
    fn adversarial_samples_give_a_clear_error_or_a_fit(csv in samples_csv(), fourier in 0i64..6, poly in 0i64..3) {
        match parse_samples(csv.as_bytes(), Path::new("samples.csv")) {
            Ok(samples) => match user_fit::fit(&samples, fourier, poly, Some(Path::new("samples.csv"))) {
                Ok(fit) => prop_assert!(fit.curve(samples[0].t, 16).iter().all(|p| p.is_finite())),
                Err(e) => assert_one_line(e),
            },
            Err(e) => assert_one_line(e),
        }
    }
}

/// Named shapes the generator may miss: a bow tie, a frame of one repeated point, a
/// flat line, two frames at one time.
#[test]
fn degenerate_contours_give_a_clear_error() {
    for (what, csv) in [
        ("bow tie", "t,x,y\n0,0,0\n0,0.1,0.1\n0,0.1,0\n0,0,0.1\n1,0,0\n1,0.1,0.1\n1,0.1,0\n1,0,0.1\n"),
        (
            "one point",
            "t,x,y\n0,0.05,0.05\n0,0.05,0.05\n0,0.05,0.05\n1,0.05,0.05\n1,0.05,0.05\n1,0.05,0.05\n",
        ),
        ("flat", "t,x,y\n0,0,0\n0,0.05,0\n0,0.1,0\n1,0,0\n1,0.05,0\n1,0.1,0\n"),
        (
            "time twice",
            "t,x,y\n0,0,0\n0,0.1,0\n0,0.1,0.1\n1,0,0\n1,0.1,0\n1,0.1,0.1\n0,0,0\n0,0.1,0\n0,0.1,0.1\n",
        ),
    ] {
        let contour = temp_file("csv");
        std::fs::write(&contour, csv).unwrap();
        let s = Scenario::from_toml(&recorded_scenario(&contour), &temp_file("toml"));
        let err = match s.map(|s| Simulation::new(&s).map(|_| ())) {
            Ok(Ok(())) => panic!("{what}: a degenerate contour was accepted"),
            Ok(Err(e)) => e.to_string(),
            Err(e) => e.to_string(),
        };
        assert_one_line(&err);
        assert!(err.contains(".csv"), "{what}: the message names the file: {err}");
    }
}
