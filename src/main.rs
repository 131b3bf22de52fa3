//! The `boundary-fleet` command.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use boundary_fleet::error::InputError;
use boundary_fleet::estimation::{samples_csv, user_fit};
use boundary_fleet::recording::Sinks;
use boundary_fleet::recording::inspect::read_rrd;
use boundary_fleet::runner::{self, RunOptions};
use boundary_fleet::scenario::{Scenario, overrides};
use boundary_fleet::simulation::Simulation;
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "boundary-fleet",
    version,
    about = "Robotic boats tracking and predicting a moving boundary"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario and record it (default: <scenario name>.rrd in the current directory).
    Run {
        scenario: PathBuf,
        /// Write the recording here.
        #[arg(long)]
        rrd: Option<PathBuf>,
        /// Stream to a running viewer (default URL rerun+http://127.0.0.1:9876/proxy).
        #[arg(long, num_args = 0..=1, default_missing_value = "rerun+http://127.0.0.1:9876/proxy")]
        connect: Option<String>,
        /// Start the `rerun` viewer and stream to it.
        #[arg(long)]
        spawn: bool,
        #[arg(long)]
        seed: Option<u64>,
        #[arg(long, allow_negative_numbers = true)]
        robots: Option<i64>,
        /// Simulated seconds.
        #[arg(long, allow_negative_numbers = true)]
        duration: Option<f64>,
        /// key=value with a dotted scenario key, e.g. estimator.poly=1 (repeatable).
        #[arg(long = "set")]
        sets: Vec<String>,
        /// Write the summary as JSON.
        #[arg(long)]
        summary: Option<PathBuf>,
        /// Write the per-tick metrics (t, delta, ...) as CSV.
        #[arg(long)]
        history: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Validate scenario files and print their resolved parameters.
    Check { scenarios: Vec<PathBuf> },
    /// Fit the curve model to samples (t,s,x,y[,robot]) and print the curve at time T.
    Fit {
        samples: PathBuf,
        // Signed, so that a negative value gets the range message rather than clap's.
        #[arg(long, default_value_t = 10, allow_negative_numbers = true)]
        fourier: i64,
        #[arg(long, default_value_t = 2, allow_negative_numbers = true)]
        poly: i64,
        #[arg(long, allow_negative_numbers = true)]
        at: f64,
        #[arg(long, default_value_t = 400, allow_negative_numbers = true)]
        points: i64,
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// List the entities and message count of a recording.
    Inspect { rrd: PathBuf },
    /// Run a scenario over robot counts, seeds and --set values, in parallel.
    Sweep {
        scenario: PathBuf,
        /// Robot counts, e.g. 3,5,7,9 (default: the scenario's).
        #[arg(long)]
        robots: Option<String>,
        /// Seeds: a range 0..8 (eight seeds) or a list 1,2,3 (default: the scenario's).
        #[arg(long)]
        seeds: Option<String>,
        /// key=value or key=v1,v2,... with a dotted scenario key, e.g. estimator.poly=0,1,2.
        #[arg(long = "set")]
        sets: Vec<String>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        jobs: Option<usize>,
        /// Run only the i-th of N slices (1-based), e.g. --shard 2/4.
        #[arg(long)]
        shard: Option<String>,
        #[arg(long)]
        out: PathBuf,
        #[arg(long)]
        quiet: bool,
    },
    /// Run an open-loop maneuver (speed step, turning circle, zig-zag) from rest in calm
    /// water and print its figures.
    Maneuver {
        file: PathBuf,
        /// Write the figures as JSON.
        #[arg(long)]
        summary: Option<PathBuf>,
        /// Write t,x,y,psi,u,v,r at 10 Hz as CSV (psi in rad, u and v in m/s, r in rad/s).
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Write a recording of the track and of u, v and r.
        #[arg(long)]
        rrd: Option<PathBuf>,
    },
    /// Combine sweep shard directories into one.
    Merge {
        dirs: Vec<PathBuf>,
        #[arg(long)]
        out: PathBuf,
    },
}

fn main() -> ExitCode {
    // Rust ignores SIGPIPE, which turns a closed pipe (`| head`) into a panic in
    // `print!`; a command-line tool should end quietly instead, as others do.
    #[cfg(unix)]
    // SAFETY: called first in main, before any thread exists; SIG_DFL is a valid action.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    match dispatch(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("error: {msg}");
            ExitCode::FAILURE
        }
    }
}

fn dispatch(cmd: Command) -> Result<(), String> {
    match cmd {
        Command::Run {
            scenario,
            rrd,
            connect,
            spawn,
            seed,
            robots,
            duration,
            sets,
            summary,
            history,
            quiet,
        } => {
            let sets =
                sets.iter().map(|s| run_set(s)).collect::<Result<Vec<_>, _>>().map_err(|e| e.to_string())?;
            let s =
                runner::load_scenario(&scenario, &sets, seed, robots, duration).map_err(|e| e.to_string())?;
            let rrd = match (rrd, &connect, spawn) {
                (Some(p), _, _) => Some(p),
                (None, None, false) => Some(PathBuf::from(format!("{}.rrd", s.name))),
                _ => None,
            };
            let stop = Arc::new(AtomicBool::new(false));
            {
                let stop = stop.clone();
                ctrlc::set_handler(move || stop.store(true, std::sync::atomic::Ordering::Relaxed))
                    .map_err(|e| format!("cannot install the Ctrl-C handler: {e}"))?;
            }
            let opts = RunOptions {
                sinks: Sinks { rrd: rrd.clone(), connect, spawn },
                progress: !quiet && std::io::stderr().is_terminal(),
                keep_history: history.is_some(),
                stop: Some(stop),
            };
            let out = runner::run(&s, &opts).map_err(|e| e.to_string())?;
            for w in &out.warnings {
                eprintln!("warning: {w}");
            }
            print!("{}", out.summary.to_text());
            if let Some(p) = rrd {
                println!("  recording        {}", p.display());
            }
            if let Some(p) = history {
                std::fs::write(&p, runner::history_csv(&out.history))
                    .map_err(|e| format!("{}: {e}", p.display()))?;
            }
            if let Some(p) = summary {
                let json = out.summary.to_json().map_err(|e| e.to_string())?;
                std::fs::write(&p, json).map_err(|e| format!("{}: {e}", p.display()))?;
            }
            Ok(())
        }
        Command::Check { scenarios } => check(&scenarios),
        Command::Fit { samples, fourier, poly, at, points, out } => {
            fit(&samples, fourier, poly, at, points, out.as_deref())
        }
        Command::Sweep { scenario, robots, seeds, sets, jobs, shard, out, quiet } => {
            use boundary_fleet::sweep;
            let base = Scenario::load(&scenario).map_err(|e| e.to_string())?;
            let robots = match robots {
                Some(r) => sweep::parse_list("--robots", &r).map_err(|e| e.to_string())?,
                None => vec![base.fleet.robots],
            };
            let seeds = match seeds {
                Some(s) => sweep::parse_seeds(&s).map_err(|e| e.to_string())?,
                None => vec![base.seed],
            };
            let sets = sets
                .iter()
                .map(|s| sweep::parse_set(s))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| e.to_string())?;
            let shard = shard.map(|s| sweep::parse_shard(&s)).transpose().map_err(|e| e.to_string())?;
            if jobs == Some(0) {
                return Err(InputError::arg("--jobs", "must be at least 1").to_string());
            }
            let plan = sweep::Plan::new(&scenario, robots, seeds, sets, shard).map_err(|e| e.to_string())?;
            let progress = !quiet && std::io::stderr().is_terminal();
            let results = sweep::run_plan(&plan, &out, jobs, progress)?;
            let failed = results.iter().filter(|r| r.error.is_some()).count();
            println!(
                "{} runs ({} failed) written to {}",
                results.len(),
                failed,
                out.join("results.csv").display()
            );
            Ok(())
        }
        Command::Merge { dirs, out } => {
            let n = boundary_fleet::sweep::merge(&dirs, &out)?;
            println!("{n} runs merged into {}", out.join("results.csv").display());
            Ok(())
        }
        Command::Maneuver { file, summary, csv, rrd } => maneuver(&file, summary, csv, rrd),
        Command::Inspect { rrd } => {
            let c = read_rrd(&rrd)?;
            println!("{}: {} messages, {} chunks", rrd.display(), c.messages, c.chunks);
            for e in &c.entities {
                println!("  {e}");
            }
            Ok(())
        }
    }
}

/// One `run --set key=value`: a single value, unlike a sweep's `key=v1,v2`.
fn run_set(text: &str) -> Result<(String, toml::Value), InputError> {
    let (key, mut values) = boundary_fleet::sweep::parse_set(text)?;
    match (values.pop(), values.is_empty()) {
        (Some(v), true) => Ok((key, overrides::parse_value(&v))),
        _ => Err(InputError::arg(
            "--set",
            format!("run takes one value per key (got `{text}`); a sweep takes key=v1,v2"),
        )),
    }
}

/// `check`: every file parses, validates and builds a run.
fn check(scenarios: &[PathBuf]) -> Result<(), String> {
    if scenarios.is_empty() {
        return Err("check: name at least one scenario file".into());
    }
    for path in scenarios {
        let s = Scenario::load(path).map_err(|e| e.to_string())?;
        // Building the run also checks what only the boundary and the hull can tell.
        Simulation::new(&s).map_err(|e| e.to_string())?;
        println!("{}: ok", path.display());
        print!("{}", resolved(&s));
    }
    Ok(())
}

/// `maneuver`: an open-loop maneuver, its summary, and the files asked for.
fn maneuver(
    file: &Path,
    summary: Option<PathBuf>,
    csv: Option<PathBuf>,
    rrd: Option<PathBuf>,
) -> Result<(), String> {
    use boundary_fleet::maneuver::{self, Maneuver};
    let m = Maneuver::load(file).map_err(|e| e.to_string())?;
    let out = maneuver::run(&m)?;
    print!("{}", out.summary.to_text());
    let write = |p: &Path, text: String| std::fs::write(p, text).map_err(|e| format!("{}: {e}", p.display()));
    if let Some(p) = csv {
        write(&p, maneuver::csv(&out.rows))?;
    }
    if let Some(p) = summary {
        write(&p, serde_json::to_string_pretty(&out.summary).map_err(|e| e.to_string())? + "\n")?;
    }
    if let Some(p) = rrd {
        maneuver::record::write(&p, &m.name, &m.boat, &out.rows)?;
        println!("  recording        {}", p.display());
    }
    Ok(())
}

/// The scenario with every default filled in, as TOML.
fn resolved(s: &Scenario) -> String {
    let mut text = toml::to_string(s).unwrap_or_else(|e| format!("# cannot print: {e}\n"));
    let boat = boundary_fleet::boats::hull::BoatParams::from_config(&s.boat);
    if let Ok(b) = boat {
        text.push_str(&format!(
            "# boat as resolved: {}\n",
            toml::to_string(&b).unwrap_or_default().lines().collect::<Vec<_>>().join(", ")
        ));
    }
    text.push_str(&format!("# boundary velocity (ż): {:?}\n", s.boundary_velocity()));
    text.lines().map(|l| format!("    {l}\n")).collect()
}

fn fit(
    samples: &Path,
    fourier: i64,
    poly: i64,
    at: f64,
    points: i64,
    out: Option<&Path>,
) -> Result<(), String> {
    // Options first, so that a bad one is reported before the file is read.
    user_fit::check_orders(fourier, poly).map_err(|e| e.to_string())?;
    let points = user_fit::check_curve(at, points).map_err(|e| e.to_string())?;
    let data = samples_csv::read_samples(samples).map_err(|e| e.to_string())?;
    let fit = user_fit::fit(&data, fourier, poly, Some(samples)).map_err(|e| e.to_string())?;
    let mut text = String::from("s,x,y,sigma\n");
    for (j, (p, sigma)) in fit.curve_with_sigma(at, points).into_iter().enumerate() {
        text.push_str(&format!("{},{},{},{}\n", j as f64 / points as f64, p.x, p.y, sigma));
    }
    match out {
        Some(p) => std::fs::write(p, text).map_err(|e| format!("{}: {e}", p.display())),
        None => {
            print!("{text}");
            Ok(())
        }
    }
}
