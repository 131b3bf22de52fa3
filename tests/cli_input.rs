//! The command line: every shipped scenario checks; bad input gives one clear line and a
//! non-zero exit, never a panic.

mod common;

use common::assert_one_clear_line;

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_boundary-fleet"))
}

/// advected-dye with `from` (which it must hold) replaced by `to`, written to a
/// fresh temp dir as `name`: (the dir, the file).
fn edited_advected_dye(
    tag: &str,
    name: &str,
    from: &str,
    to: &str,
) -> (std::path::PathBuf, std::path::PathBuf) {
    let dir = common::tempdir(tag);
    let text = std::fs::read_to_string(common::repo().join("scenarios/advected-dye.toml")).unwrap();
    assert!(text.contains(from), "advected-dye.toml holds `{from}`");
    let path = dir.join(name);
    std::fs::write(&path, text.replace(from, to)).unwrap();
    (dir, path)
}

/// Run `check` on a scenario text written to a temp file; return (success, stderr).
fn check_text(tag: &str, text: &str) -> (bool, String, std::path::PathBuf) {
    let dir = common::tempdir(tag);
    let path = dir.join("bad.toml");
    std::fs::write(&path, text).unwrap();
    let out = bin().arg("check").arg(&path).output().unwrap();
    (out.status.success(), String::from_utf8_lossy(&out.stderr).to_string(), path)
}

const GOOD: &str = r#"
name = "t"
duration = 10.0
dt = 0.1
sample_period = 1.0
[boundary]
kind = "analytic-paper"
[fleet]
robots = 3
mode = "kinematic"
speed = 5.0
gain = 0.1
"#;

#[test]
fn every_shipped_scenario_passes_check() {
    let dir = common::repo().join("scenarios");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let out = bin().arg("check").arg(&path).output().unwrap();
            assert!(out.status.success(), "{}: {}", path.display(), String::from_utf8_lossy(&out.stderr));
            let stdout = String::from_utf8_lossy(&out.stdout);
            assert!(
                stdout.contains("ok") && stdout.contains("[estimator]"),
                "prints resolved parameters: {stdout}"
            );
            n += 1;
        }
    }
    assert!(n >= 5, "found {n} scenarios");
}

#[test]
fn unknown_key() {
    let (ok, err, path) = check_text("unknown", &GOOD.replace("gain = 0.1", "gain = 0.1\nspeeed = 3"));
    assert!(!ok);
    assert_one_clear_line(&err, &path, "fleet.speeed");
    assert!(err.contains("expected one of"), "says what is allowed: {err}");
}

#[test]
fn wrong_type() {
    let (ok, err, path) = check_text("type", &GOOD.replace("speed = 5.0", "speed = \"fast\""));
    assert!(!ok);
    assert_one_clear_line(&err, &path, "fleet.speed");
    assert!(err.contains("expected f64") || err.contains("invalid type"), "{err}");
}

#[test]
fn negative_robots() {
    let (ok, err, path) = check_text("negative", &GOOD.replace("robots = 3", "robots = -3"));
    assert!(!ok);
    assert_one_clear_line(&err, &path, "fleet.robots");
    assert!(err.contains("between 1 and 1000"), "{err}");
}

#[test]
fn not_toml() {
    let (ok, err, path) = check_text("nottoml", "this is { not toml\n");
    assert!(!ok);
    assert_one_clear_line(&err, &path, "line 1");
}

#[test]
fn missing_scenario_file() {
    let out = bin().args(["run", "/nonexistent/none.toml", "--quiet"]).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim(), "error: /nonexistent/none.toml: file not found");
}

#[test]
fn an_unsound_hull_fails_check() {
    let text = GOOD.replace("mode = \"kinematic\"", "mode = \"physics\"")
        + "[boat]\npreset = \"heron\"\nmass = -4.0\n";
    let (ok, err, path) = check_text("hull", &text);
    assert!(!ok);
    assert_one_clear_line(&err, &path, "boat.mass");
}

fn recorded_scenario(csv_name: &str) -> String {
    GOOD.replace("kind = \"analytic-paper\"", &format!("kind = \"recorded\"\nfile = \"{csv_name}\""))
}

/// Run `command` (`run` or `check`) on a recorded-kind scenario reading `c.csv`,
/// written with `csv` (`None`: no such file). The run must fail with one line on
/// stderr, which is returned.
fn failing_recorded_run(tag: &str, command: &str, csv: Option<&str>) -> String {
    let dir = common::tempdir(tag);
    if let Some(text) = csv {
        std::fs::write(dir.join("c.csv"), text).unwrap();
    }
    let path = dir.join("s.toml");
    std::fs::write(&path, recorded_scenario("c.csv")).unwrap();
    let mut cmd = bin();
    cmd.arg(command).arg(&path).current_dir(&dir);
    if command == "run" {
        cmd.arg("--quiet");
    }
    let out = cmd.output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(err.lines().count(), 1, "{err}");
    err
}

#[test]
fn missing_recorded_file() {
    let err = failing_recorded_run("missing-rec", "run", None);
    assert!(err.contains("c.csv") && err.contains("file not found"), "{err}");
}

#[test]
fn check_finds_a_missing_recorded_file() {
    let err = failing_recorded_run("check-missing-rec", "check", None);
    assert!(err.contains("c.csv") && err.contains("file not found"), "{err}");
}

#[test]
fn nan_in_contour_csv() {
    let err = failing_recorded_run("nan", "run", Some("t,x,y\n0,0,0\n0,1,0\n0,1,nan\n"));
    assert!(err.contains("c.csv: line 4, column y: must be a finite number (got nan)"), "{err}");
}

#[test]
fn a_repeated_column_in_a_contour_csv_is_rejected_by_name() {
    let err = failing_recorded_run("contour-dup", "run", Some("t,x,y,y\n0,0,0,0\n0,1,0,0\n0,1,1,1\n"));
    assert!(
        err.contains("c.csv: line 1: column `y` appears twice; each column may appear only once"),
        "{err}"
    );
}

#[test]
fn impossible_overrides_are_rejected() {
    let path = common::repo().join("scenarios/paper-analytic.toml");
    let out = bin().arg("run").arg(&path).args(["--robots", "0", "--quiet"]).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("fleet.robots: must be an integer between 1 and 1000 (got 0)"), "{err}");
}

#[test]
fn run_set_changes_a_key_and_checks_it_as_the_file_would() {
    let path = common::repo().join("scenarios/paper-analytic.toml");
    let dir = common::tempdir("run-set");
    let summary = dir.join("summary.json");
    let out = bin()
        .arg("run")
        .arg(&path)
        .args(["--set", "estimator.forecast_model=polynomial", "--duration", "30", "--quiet", "--summary"])
        .arg(&summary)
        .arg("--rrd")
        .arg(dir.join("a.rrd"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(json["forecast_model"], "polynomial");

    let run = |set: &str| bin().arg("run").arg(&path).args(["--set", set, "--quiet"]).output().unwrap();
    let out = run("estimator.poly=9");
    assert_one_clear_line(&String::from_utf8_lossy(&out.stderr), &path, "estimator.poly");
    let out = run("estimator.relabel=1.5");
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_one_clear_line(&err, &path, "estimator.relabel");
    assert!(err.contains("must be a number between 0 and 1 (got 1.5)"), "{err}");
    let boats = common::repo().join("scenarios/paper-analytic-boats.toml");
    let out =
        bin().arg("run").arg(&boats).args(["--set", "boat.avoid_distance=-1", "--quiet"]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_one_clear_line(&err, &boats, "boat.avoid_distance");
    assert!(err.contains("(got -1)"), "{err}");
    // The measured-current forecast without a current meter to measure it.
    let out = run("estimator.forecast_model=advect");
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_one_clear_line(&err, &path, "estimator.forecast_model");
    assert!(err.contains("set [sensing] current_noise"), "{err}");
    // The oscillating time terms bend the quadratic: no other degree has them.
    let err = String::from_utf8_lossy(
        &bin().arg("run").arg(&boats).args(["--set", "estimator.poly=3", "--quiet"]).output().unwrap().stderr,
    )
    .to_string();
    assert_one_clear_line(&err, &boats, "estimator.time_basis");
    assert!(err.contains("needs poly = 2 (got poly = 3"), "{err}");
    // Arc-length labels with nothing relabelled, and without the scatter that gates them.
    let out = run("estimator.relabel_to=arc-length");
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_one_clear_line(&err, &path, "estimator.relabel_to");
    assert!(err.contains("needs relabel in (0, 1]"), "{err}");
    let runs = |sets: &[&str]| {
        let mut cmd = bin();
        cmd.arg("run").arg(&path).arg("--quiet");
        for set in sets {
            cmd.args(["--set", set]);
        }
        String::from_utf8_lossy(&cmd.output().unwrap().stderr).to_string()
    };
    let err = runs(&["estimator.relabel=0.5", "estimator.relabel_to=arc-length"]);
    assert_one_clear_line(&err, &path, "estimator.arc_length_max_scatter");
    let err = runs(&[
        "estimator.relabel=0.5",
        "estimator.relabel_to=arc-length",
        "estimator.arc_length_max_scatter=0",
    ]);
    assert_one_clear_line(&err, &path, "estimator.arc_length_max_scatter");
    let out = run("estimator.relabel_to=arclength");
    assert_one_clear_line(&String::from_utf8_lossy(&out.stderr), &path, "estimator.relabel_to");
    let out = run("sensing.current_noise=-0.1");
    assert_one_clear_line(&String::from_utf8_lossy(&out.stderr), &path, "sensing.current_noise");
    let out = run("estimator.polyy=1");
    assert_one_clear_line(&String::from_utf8_lossy(&out.stderr), &path, "unknown field `polyy`");
    let err = String::from_utf8_lossy(&run("estimator.poly=0,1").stderr).to_string();
    assert_eq!(
        err.trim(),
        "error: --set: run takes one value per key (got `estimator.poly=0,1`); a sweep takes key=v1,v2"
    );
}

#[test]
fn fit_command_reads_samples_and_reports_bad_lines() {
    let dir = common::tempdir("fit");
    // A circle of radius 3 + 0.1 t, sampled at many (t, s).
    let mut csv = String::from("t,s,x,y,robot\n");
    for k in 0..400 {
        let t = k as f64 * 0.5;
        let s = (k as f64 * 0.137) % 1.0;
        let r = 3.0 + 0.1 * t;
        let a = std::f64::consts::TAU * s;
        csv.push_str(&format!("{t},{s},{},{},{}\n", r * a.cos(), r * a.sin(), k % 3));
    }
    std::fs::write(dir.join("s.csv"), &csv).unwrap();
    let out = bin()
        .arg("fit")
        .arg(dir.join("s.csv"))
        .args(["--fourier", "2", "--poly", "1", "--at", "50", "--points", "8"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(rows[0], "s,x,y,sigma");
    assert_eq!(rows.len(), 9);
    for (j, row) in rows[1..].iter().enumerate() {
        let v: Vec<f64> = row.split(',').map(|x| x.parse().unwrap()).collect();
        assert!((v[0] - j as f64 / 8.0).abs() < 1e-12);
        let a = std::f64::consts::TAU * v[0];
        assert!((v[1] - 8.0 * a.cos()).abs() < 1e-9 && (v[2] - 8.0 * a.sin()).abs() < 1e-9, "{row}");
    }
    std::fs::write(dir.join("bad.csv"), "t,s,x,y\n0,0,1,1\n1,0.5,oops,1\n").unwrap();
    let out = bin().arg("fit").arg(dir.join("bad.csv")).args(["--at", "0"]).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("line 3, column x: `oops` is not a number"), "{err}");
}

#[test]
fn too_many_robots_for_the_sampling_rate_is_rejected() {
    let path = common::repo().join("scenarios/paper-analytic.toml");
    let out = bin().arg("run").arg(&path).args(["--robots", "100", "--quiet"]).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("paper-analytic.toml: fleet.speed: robots move 10.00 m between samples"), "{err}");
}

#[test]
fn duration_on_the_command_line_bounds_the_set_keys() {
    // recording.start must lie within the run: the run's duration, not the file's.
    let (dir, path) =
        edited_advected_dye("duration-bounds", "short.toml", "duration = 480.0", "duration = 10.0");
    let run = |duration: &str| {
        bin()
            .arg("run")
            .arg(&path)
            .args(["--duration", duration, "--set", "recording.start=15", "--quiet", "--rrd"])
            .arg(dir.join("s.rrd"))
            .output()
            .unwrap()
    };
    let out = run("20");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // Past the run's end it is still refused, naming the key.
    let out = run("12");
    assert!(!out.status.success());
    assert_one_clear_line(&String::from_utf8_lossy(&out.stderr), &path, "recording.start");
}

#[test]
fn a_type_error_keeps_the_files_line_with_overrides_and_a_set_value_is_named_by_its_key() {
    let (_dir, path) =
        edited_advected_dye("type-error-lines", "bad.toml", "robots = 3\n", "robots = \"three\"\n");
    let text = std::fs::read_to_string(&path).unwrap();
    let line = text.lines().position(|l| l == "robots = \"three\"").unwrap() + 1;
    // The file's own line, with or without overrides (which rewrite the file's TOML).
    for extra in [&[][..], &["--duration", "30"][..], &["--set", "estimator.poly=1"][..]] {
        let out = bin().arg("run").arg(&path).args(extra).arg("--quiet").output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        assert_one_clear_line(&err, &path, &format!("fleet.robots (line {line})"));
    }
    // A bad value set on the command line: its key, and no line of the rewritten text.
    let good = common::repo().join("scenarios/advected-dye.toml");
    let out = bin().arg("run").arg(&good).args(["--set", "fleet.robots=three", "--quiet"]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_one_clear_line(&err, &good, "fleet.robots: invalid type");
    assert!(!err.contains("(line"), "{err}");
}

#[test]
fn a_window_too_short_for_the_time_fit_is_warned_about() {
    // 180 samples of the fleet, 60 s of three boats: 1.3 passes of the boundary.
    let (dir, path) = edited_advected_dye("short-window", "short.toml", "window = 420", "window = 180");
    let out = bin()
        .arg("run")
        .arg(&path)
        .args(["--duration", "30", "--quiet", "--rrd"])
        .arg(dir.join("s.rrd"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning: ") && err.contains("estimator.window") && err.contains("1.3 times"),
        "{err}"
    );
}

#[test]
fn a_cruise_speed_beyond_the_hull_is_rejected() {
    // The paper's own 20 m/s with Heron-sized physics boats: before this check the run
    // capped the speed without a word and never enclosed.
    let top = format!("{:.2} m/s", boundary_fleet::boats::hull::BoatParams::heron().top_speed());
    let paper = common::repo().join("scenarios/paper-analytic.toml");
    let out = bin().arg("run").arg(&paper).args(["--set", "fleet.mode=physics", "--quiet"]).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_one_clear_line(&err, &paper, "fleet.speed");
    assert!(err.contains(&format!("20 m/s is faster than the heron hull's top speed of {top}")), "{err}");
    // `check` builds the run, so it says the same.
    let out = bin().arg("check").arg(&paper).output().unwrap();
    assert!(out.status.success(), "the shipped kinematic file is fine");
    let (ok, err, path) =
        check_text("fast-hull", &GOOD.replace("mode = \"kinematic\"", "mode = \"physics\""));
    assert!(!ok);
    assert_one_clear_line(&err, &path, "fleet.speed");
    assert!(
        err.contains("5 m/s is faster") && err.contains(&format!("physics boats: at most {top}")),
        "{err}"
    );
}

#[test]
fn a_boat_section_for_kinematic_robots_is_warned_about() {
    let dir = common::tempdir("kinematic-boat");
    let path = dir.join("k.toml");
    std::fs::write(&path, GOOD.to_string() + "[boat]\npreset = \"otter\"\n").unwrap();
    let out = bin().arg("run").arg(&path).args(["--quiet", "--rrd"]).arg(dir.join("k.rrd")).output().unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("warning: ") && err.contains("[boat] is ignored"), "{err}");
    // Without the section, no such warning.
    std::fs::write(&path, GOOD).unwrap();
    let out = bin().arg("run").arg(&path).args(["--quiet", "--rrd"]).arg(dir.join("k.rrd")).output().unwrap();
    assert!(out.status.success());
    assert!(!String::from_utf8_lossy(&out.stderr).contains("[boat]"));
}

/// Run `fit` on `csv` written to a temp file; return (success, stdout, stderr, path).
fn fit_text(tag: &str, csv: &str, args: &[&str]) -> (bool, String, String, std::path::PathBuf) {
    let dir = common::tempdir(tag);
    let path = dir.join("samples.csv");
    std::fs::write(&path, csv).unwrap();
    let out = bin().arg("fit").arg(&path).args(args).output().unwrap();
    let text = |b: &[u8]| String::from_utf8_lossy(b).to_string();
    (out.status.success(), text(&out.stdout), text(&out.stderr), path)
}

#[test]
fn fit_refuses_the_ill_conditioned_fit_of_issue_17() {
    let mut csv = String::from("t,s,x,y,robot\n");
    for (k, s) in common::three_robots_on_the_paper_boundary(0.016).iter().enumerate() {
        csv.push_str(&format!("{},{},{},{},{}\n", s.t, s.s, s.p.x, s.p.y, k % 3));
    }
    let (ok, stdout, err, path) = fit_text("fit-ill", &csv, &["--at", "20"]);
    assert!(!ok, "{stdout}");
    assert!(stdout.is_empty(), "no curve with σ = 0: {stdout}");
    assert_one_clear_line(&err, &path, "rank-deficient to working precision");
    assert!(
        err.contains("smallest singular value is 4.9e-11 of its largest, under the rank tolerance 1e-8"),
        "{err}"
    );
}

#[test]
fn fit_rejects_a_repeated_column_by_name() {
    let (ok, _, err, path) = fit_text("fit-dup", "t,s,x,y,x\n0,0,1,1,5\n", &["--at", "0"]);
    assert!(!ok);
    assert_one_clear_line(&err, &path, "line 1");
    assert!(err.contains("column `x` appears twice; each column may appear only once"), "{err}");
}

#[test]
fn fit_says_an_empty_file_is_empty() {
    let (ok, _, err, path) = fit_text("fit-empty", "", &["--at", "0"]);
    assert!(!ok);
    assert_eq!(
        err.trim(),
        format!(
            "error: {}: the file is empty; expected a header `t,s,x,y[,robot]` and one sample per line",
            path.display()
        )
    );
}

#[test]
fn fit_gives_range_errors_for_negative_and_large_counts() {
    for (args, want) in [
        (["--fourier", "-1"], "--fourier: must be an integer between 0 and 64 (got -1)"),
        (["--fourier", "65"], "--fourier: must be an integer between 0 and 64 (got 65)"),
        (["--poly", "-2"], "--poly: must be an integer between 0 and 6 (got -2)"),
        (["--points", "0"], "--points: must be an integer between 1 and 100000 (got 0)"),
    ] {
        let (ok, _, err, _) =
            fit_text("fit-range", "t,s,x,y\n0,0,1,1\n", &[&args[..], &["--at", "0"]].concat());
        assert!(!ok, "{args:?}");
        assert_eq!(err.trim(), format!("error: {want}"), "{args:?}");
    }
}

#[test]
fn crossing_samples_need_physics_boats() {
    let text = format!("{GOOD}[sampling]\nmode = \"crossings\"\n");
    let (ok, err, path) = check_text("crossings-kinematic", &text);
    assert!(!ok);
    assert_one_clear_line(&err, &path, "sampling.mode");
    assert!(err.contains("\"clock\""), "{err}");
}

#[test]
fn an_unknown_label_source_is_rejected_by_name() {
    let text = format!("{GOOD}[sampling]\nlabels = \"oracle\"\n");
    let (ok, err, path) = check_text("labels-unknown", &text);
    assert!(!ok);
    assert_one_clear_line(&err, &path, "sampling.labels");
}

#[test]
fn carried_labels_need_the_fitted_current() {
    // paper-analytic's robots have no current meters.
    let path = common::repo().join("scenarios/paper-analytic.toml");
    let out =
        bin().arg("run").arg(&path).args(["--set", "sampling.labels=carried", "--quiet"]).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_one_clear_line(&err, &path, "sampling.labels");
    assert!(err.contains("set [sensing] current_noise"), "{err}");
}

/// Peak resident memory of the finished child processes of this test binary, MB.
fn children_peak_mb() -> f64 {
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: getrusage fills the struct it is given.
    unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut usage) };
    usage.ru_maxrss as f64 / 1024.0
}

#[test]
fn a_million_samples_are_fitted_in_bounded_memory() {
    let dir = common::tempdir("fit-million");
    // The circle of radius 3 + 0.1 t, a million times (42 MB of CSV).
    let mut csv = String::with_capacity(45_000_000);
    csv.push_str("t,s,x,y\n");
    for k in 0..1_000_000u32 {
        let t = k as f64 * 0.001;
        let s = (k as f64 * 0.618_034) % 1.0;
        let (r, a) = (3.0 + 0.1 * t, std::f64::consts::TAU * s);
        csv.push_str(&format!("{t},{s},{:.9},{:.9}\n", r * a.cos(), r * a.sin()));
    }
    let path = dir.join("million.csv");
    std::fs::write(&path, &csv).unwrap();
    drop(csv);
    let out = bin()
        .arg("fit")
        .arg(&path)
        .args(["--fourier", "10", "--poly", "2", "--at", "500", "--points", "8"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    for (j, row) in text.lines().skip(1).enumerate() {
        let v: Vec<f64> = row.split(',').map(|x| x.parse().unwrap()).collect();
        let a = std::f64::consts::TAU * j as f64 / 8.0;
        assert!((v[1] - 53.0 * a.cos()).abs() < 1e-5 && (v[2] - 53.0 * a.sin()).abs() < 1e-5, "{row}");
    }
    // The samples themselves are 32 MB; the batch SVD of 10⁶ × 63 would need 1.5 GB.
    let peak = children_peak_mb();
    assert!(peak < 400.0, "the fit's process peaked at {peak:.0} MB");
}
