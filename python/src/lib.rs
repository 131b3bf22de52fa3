//! `boundary_fleet._native`: the crate's runner, step-by-step `Simulation` and fit,
//! called from Python. Conversions and glue only: every number comes from the same
//! library code as the command line's, and every input error carries the same line.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use boundary_fleet::error::{InputError, check_count, check_positive};
use boundary_fleet::estimation::{CurveFit, user_fit};
use boundary_fleet::geometry::DVec2;
use boundary_fleet::recording::Sinks;
use boundary_fleet::runner::{self, HistoryColumn, RunOptions};
use boundary_fleet::simulation::Summary;
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// How often a run on its worker thread lets the caller look for Ctrl-C.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// `set={"estimator.poly": 1}` as the (dotted key, TOML value) pairs `--set` gives.
fn sets_from(set: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(String, toml::Value)>> {
    let Some(set) = set else { return Ok(Vec::new()) };
    set.iter()
        .map(|(k, v)| {
            let key: String = k.extract().map_err(|_| {
                value_error(InputError::arg("set", "keys must be dotted scenario keys as strings"))
            })?;
            let value =
                toml_value(&v).map_err(|m| value_error(InputError::arg(&format!("set: {key}"), m)))?;
            Ok((key, value))
        })
        .collect()
}

/// A Python value as TOML: bool, int, float, str, and lists and dicts of them.
fn toml_value(v: &Bound<'_, PyAny>) -> Result<toml::Value, String> {
    // bool before int: a Python bool is an int.
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(toml::Value::Boolean(b.is_true()));
    }
    if v.is_instance_of::<PyInt>() {
        return v
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| format!("{v} does not fit in 64 bits"));
    }
    if let Ok(f) = v.cast::<PyFloat>() {
        return Ok(toml::Value::Float(f.value()));
    }
    if v.is_instance_of::<PyString>() {
        return v.extract::<String>().map(toml::Value::String).map_err(|e| e.to_string());
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items = v.try_iter().map_err(|e| e.to_string())?;
        return items
            .map(|item| toml_value(&item.map_err(|e| e.to_string())?))
            .collect::<Result<Vec<_>, _>>()
            .map(toml::Value::Array);
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, item) in d.iter() {
            let k: String = k.extract().map_err(|_| "table keys must be strings".to_string())?;
            table.insert(k, toml_value(&item)?);
        }
        return Ok(toml::Value::Table(table));
    }
    let type_name = v.get_type().name().map(|n| n.to_string()).unwrap_or_default();
    Err(format!("a value must be a bool, int, float, str, or a list or dict of them (got {type_name})"))
}

/// `seed` as the command line takes it: a whole number that fits in 64 bits.
fn seed_from(seed: Option<&Bound<'_, PyAny>>) -> PyResult<Option<u64>> {
    seed.map(|s| {
        s.extract::<u64>().map_err(|_| {
            value_error(InputError::arg(
                "--seed",
                format!("must be an integer between 0 and {} (got {s})", u64::MAX),
            ))
        })
    })
    .transpose()
}

/// The scenario as `boundary-fleet run` would run it with these options.
fn load(
    scenario: PathBuf,
    robots: Option<i64>,
    seed: Option<&Bound<'_, PyAny>>,
    duration: Option<f64>,
    set: Option<&Bound<'_, PyDict>>,
) -> PyResult<boundary_fleet::scenario::Scenario> {
    let sets = sets_from(set)?;
    runner::load_scenario(&scenario, &sets, seed_from(seed)?, robots, duration).map_err(value_error)
}

/// The summary as the dict `json.load` makes of `run --summary`'s file.
fn summary_dict<'py>(py: Python<'py>, summary: &Summary) -> PyResult<Bound<'py, PyAny>> {
    let json = summary.to_json().map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (json,))
}

/// Points as an (n, 2) array.
fn points_array<'py>(py: Python<'py>, points: &[DVec2]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = points.iter().flat_map(|p| [p.x, p.y]).collect();
    PyArray1::from_vec(py, flat).reshape([points.len(), 2])
}

/// The result of [`run`]: the summary, the per-tick history and the warnings.
#[pyclass(frozen, get_all, module = "boundary_fleet._native")]
struct RunResult {
    /// The summary, as `boundary-fleet run --summary` writes it.
    summary: Py<PyAny>,
    /// One float array per `--history` CSV column (NaN where a tick had no value;
    /// `windows_full` is a bool array).
    history: Py<PyDict>,
    /// What the command line prints as `warning: …` lines.
    warnings: Vec<String>,
}

#[pymethods]
impl RunResult {
    fn __repr__(&self, py: Python<'_>) -> String {
        let rows = self.history.bind(py).get_item("t").ok().flatten().and_then(|t| t.len().ok()).unwrap_or(0);
        format!("RunResult({rows} ticks, {} warnings)", self.warnings.len())
    }
}

/// Run a scenario to the end, as `boundary-fleet run` does, and return its summary and
/// history. The run releases the GIL; Ctrl-C stops it early, finishes the recording
/// (if `rrd` was given) and then raises KeyboardInterrupt. `rrd=None` records nothing.
#[pyfunction]
#[pyo3(signature = (scenario, robots=None, seed=None, duration=None, rrd=None, set=None))]
fn run(
    py: Python<'_>,
    scenario: PathBuf,
    robots: Option<i64>,
    seed: Option<&Bound<'_, PyAny>>,
    duration: Option<f64>,
    rrd: Option<PathBuf>,
    set: Option<&Bound<'_, PyDict>>,
) -> PyResult<RunResult> {
    let scenario = load(scenario, robots, seed, duration, set)?;
    let stop = Arc::new(AtomicBool::new(false));
    let opts = RunOptions {
        sinks: Sinks { rrd, connect: None, spawn: false },
        progress: false,
        keep_history: true,
        stop: Some(stop.clone()),
    };
    // The run goes on a worker thread so that this one, which Python delivers
    // signals to, can look for Ctrl-C while it runs.
    let caller = std::thread::current();
    let worker = std::thread::spawn(move || {
        let out = runner::run(&scenario, &opts);
        caller.unpark();
        out
    });
    let mut interrupted = None;
    while !worker.is_finished() {
        py.detach(|| std::thread::park_timeout(SIGNAL_POLL));
        if interrupted.is_none()
            && let Err(e) = py.check_signals()
        {
            stop.store(true, Ordering::Relaxed);
            interrupted = Some(e);
        }
    }
    // A panic on the worker goes on here, where PyO3 turns it into a PanicException.
    let out = worker.join().unwrap_or_else(|p| std::panic::resume_unwind(p));
    // The run has stopped and its recording is finished: now raise the interrupt.
    if let Some(e) = interrupted {
        return Err(e);
    }
    let out = out.map_err(value_error)?;
    let history = PyDict::new(py);
    for (name, column) in runner::history_columns(&out.history) {
        match column {
            HistoryColumn::Numbers(v) => {
                let v: Vec<f64> = v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect();
                history.set_item(name, PyArray1::from_vec(py, v))?;
            }
            HistoryColumn::Flags(v) => history.set_item(name, PyArray1::from_vec(py, v))?,
        }
    }
    Ok(RunResult {
        summary: summary_dict(py, &out.summary)?.unbind(),
        history: history.unbind(),
        warnings: out.warnings,
    })
}

/// A run to step through: `while sim.step(10.0): ...` looks at it every 10 s.
#[pyclass(module = "boundary_fleet._native")]
struct Simulation {
    // A Mutex so the class is Sync, as Python objects must be; only one call at a
    // time holds it.
    sim: Mutex<boundary_fleet::Simulation>,
}

impl Drop for Simulation {
    /// A recording left open is finished, so that it is readable.
    fn drop(&mut self) {
        if let Ok(sim) = self.sim.get_mut() {
            let _ = sim.close_observers_now();
        }
    }
}

impl Simulation {
    fn with<T>(&self, f: impl FnOnce(&mut boundary_fleet::Simulation) -> T) -> PyResult<T> {
        let mut sim = self.sim.lock().map_err(|_| PyRuntimeError::new_err("an earlier call panicked"))?;
        Ok(f(&mut sim))
    }
}

#[pymethods]
impl Simulation {
    /// Build the run `boundary-fleet run` would make with the same options, recorded to
    /// `rrd` if given. The recording is complete once the run reaches its end, or at
    /// `close()` (also on leaving a `with` block, or when the object is collected).
    #[new]
    #[pyo3(signature = (scenario, robots=None, seed=None, duration=None, rrd=None, set=None))]
    fn new(
        scenario: PathBuf,
        robots: Option<i64>,
        seed: Option<&Bound<'_, PyAny>>,
        duration: Option<f64>,
        rrd: Option<PathBuf>,
        set: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let scenario = load(scenario, robots, seed, duration, set)?;
        let mut sim = boundary_fleet::Simulation::new(&scenario).map_err(value_error)?;
        if let Some(rrd) = rrd {
            let sinks = Sinks { rrd: Some(rrd), connect: None, spawn: false };
            let recording = runner::RecordingObserver::open(&sim, &sinks).map_err(value_error)?;
            sim.add_observer(Box::new(recording));
        }
        Ok(Self { sim: Mutex::new(sim) })
    }

    /// End the recording now (if there is one); the run can still be looked at and
    /// stepped, unrecorded.
    fn close(&self) -> PyResult<()> {
        self.with(|s| s.close_observers_now())?.map_err(value_error)
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    #[pyo3(signature = (*_exc))]
    fn __exit__(&self, _exc: &Bound<'_, PyTuple>) -> PyResult<bool> {
        self.close()?;
        Ok(false)
    }

    /// Advance `seconds` of simulated time (whole physics steps, at least one), with
    /// the GIL released. Returns False once the run has reached its duration.
    #[pyo3(signature = (seconds=10.0))]
    fn step(&self, py: Python<'_>, seconds: f64) -> PyResult<bool> {
        check_positive("seconds", seconds).map_err(value_error)?;
        let sim = &self.sim;
        py.detach(|| {
            let mut sim = sim.lock().map_err(|_| PyRuntimeError::new_err("an earlier call panicked"))?;
            if let Err(e) = sim.advance(seconds) {
                // The recording so far stays readable; the step's error is the one raised.
                let _ = sim.close_observers_now();
                return Err(value_error(e));
            }
            if sim.is_finished() {
                sim.close_observers_now().map_err(value_error)?;
            }
            Ok(!sim.is_finished())
        })
    }

    /// Simulated time, s.
    #[getter]
    fn time(&self) -> PyResult<f64> {
        self.with(|s| s.time())
    }

    /// Whether the run has reached its duration.
    #[getter]
    fn finished(&self) -> PyResult<bool> {
        self.with(|s| s.is_finished())
    }

    /// The number of boats.
    #[getter]
    fn robots(&self) -> PyResult<usize> {
        self.with(|s| s.robots())
    }

    /// (n, 3): x, y, heading (rad) of each boat as it last sensed itself (its GPS fix and
    /// compass). NaN where a boat has no reading yet, and x, y NaN in a GPS outage.
    fn boats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let flat = self.with(|s| {
            (0..s.robots())
                .flat_map(|i| match s.sensed(i) {
                    Some(r) => {
                        let p = r.fix.unwrap_or(DVec2::NAN);
                        [p.x, p.y, r.heading]
                    }
                    None => [f64::NAN; 3],
                })
                .collect::<Vec<f64>>()
        })?;
        let n = flat.len() / 3;
        PyArray1::from_vec(py, flat).reshape([n, 3])
    }

    /// (n, 3): x, y, heading (rad) of each boat's true pose.
    fn true_boats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let flat = self.with(|s| {
            (0..s.robots())
                .flat_map(|i| {
                    let b = s.true_state(i);
                    [b.position.x, b.position.y, b.heading]
                })
                .collect::<Vec<f64>>()
        })?;
        let n = flat.len() / 3;
        PyArray1::from_vec(py, flat).reshape([n, 3])
    }

    /// (K, 2): the true boundary now.
    fn truth<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        points_array(py, &self.with(|s| s.truth())?)
    }

    /// (points, 2): the fleet's latest estimate of the boundary at s = j/points, or
    /// None before the first estimate.
    #[pyo3(signature = (points=400))]
    fn estimate<'py>(&self, py: Python<'py>, points: i64) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        let k = check_count("points", points, 1, user_fit::MAX_POINTS).map_err(value_error)?;
        self.with(|s| s.estimate(k))?.map(|p| points_array(py, &p)).transpose()
    }

    /// The summary so far, as `run(...).summary` (the same at the end of the run).
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let summary = self.with(|s| s.summary())?;
        summary_dict(py, &summary)
    }

    fn __repr__(&self) -> PyResult<String> {
        self.with(|s| {
            format!("Simulation({:?}, t = {} s of {} s)", s.scenario().name, s.time(), s.scenario().duration)
        })
    }
}

/// A fit of the curve model to samples, as `boundary-fleet fit` makes it.
#[pyclass(frozen, module = "boundary_fleet._native")]
struct Fit {
    fit: CurveFit,
}

#[pymethods]
impl Fit {
    /// (points, 2): the fitted curve at time t, at s = j/points.
    #[pyo3(signature = (t, points=400))]
    fn curve<'py>(&self, py: Python<'py>, t: f64, points: i64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let k = user_fit::check_curve(t, points).map_err(value_error)?;
        points_array(py, &self.fit.curve(t, k))
    }

    /// (points,): the predictive σ at those points, σ√(hᵀP⁻¹h), m.
    #[pyo3(signature = (t, points=400))]
    fn sigma<'py>(&self, py: Python<'py>, t: f64, points: i64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let k = user_fit::check_curve(t, points).map_err(value_error)?;
        Ok(PyArray1::from_vec(py, self.fit.predictive_sigmas(t, k)))
    }

    /// The residual standard deviation per coordinate, m.
    #[getter]
    fn residual_sigma(&self) -> f64 {
        self.fit.sigma()
    }

    /// How many samples were fitted.
    #[getter]
    fn samples(&self) -> usize {
        self.fit.sample_count()
    }

    fn __repr__(&self) -> String {
        let b = self.fit.basis();
        format!("Fit(fourier={}, poly={}, {} samples)", b.fourier, b.poly, self.fit.sample_count())
    }
}

/// Fit γ(t, s) (`fourier` harmonics in s, a polynomial of degree `poly` in t) to
/// samples given as four equal-length arrays, as `boundary-fleet fit` fits a CSV.
/// s is used mod 1. The fit releases the GIL.
#[pyfunction]
#[pyo3(signature = (t, s, x, y, fourier=10, poly=2))]
fn fit(
    py: Python<'_>,
    t: PyArrayLike1<'_, f64, AllowTypeChange>,
    s: PyArrayLike1<'_, f64, AllowTypeChange>,
    x: PyArrayLike1<'_, f64, AllowTypeChange>,
    y: PyArrayLike1<'_, f64, AllowTypeChange>,
    fourier: i64,
    poly: i64,
) -> PyResult<Fit> {
    let column = |a: &PyArrayLike1<'_, f64, AllowTypeChange>| a.as_array().to_vec();
    let (t, s, x, y) = (column(&t), column(&s), column(&x), column(&y));
    user_fit::check_orders(fourier, poly).map_err(value_error)?;
    let samples = user_fit::samples_from_columns(&t, &s, &x, &y).map_err(value_error)?;
    let fit = py.detach(|| user_fit::fit(&samples, fourier, poly, None)).map_err(value_error)?;
    Ok(Fit { fit })
}

#[pymodule]
#[pyo3(name = "_native")]
fn native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_class::<RunResult>()?;
    m.add_class::<Simulation>()?;
    m.add_class::<Fit>()?;
    Ok(())
}
