"""The Python package against the command line it shares its code with.

The CLI binary comes from $BOUNDARY_FLEET_BIN (default: target/release/boundary-fleet
of this repository, as `cargo test --release` or `cargo build --release` leaves it).
"""

import csv
import importlib.util
import json
import math
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import boundary_fleet as bf

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("BOUNDARY_FLEET_BIN", ROOT / "target" / "release" / "boundary-fleet"))
PAPER = ROOT / "scenarios" / "paper-analytic.toml"
# Timing, not results: these two differ between any two runs.
WALL_CLOCK = {"wall_s", "realtime_factor"}


def cli(*args, check=True):
    if not BIN.exists():
        pytest.fail(f"no CLI binary at {BIN}; build it (cargo build --release) or set BOUNDARY_FLEET_BIN")
    return subprocess.run([str(BIN), *map(str, args)], capture_output=True, text=True, check=check)


def cli_error(*args):
    """The CLI's error line for a failing command, without its `error: ` prefix."""
    out = cli(*args, check=False)
    assert out.returncode != 0, out.stdout
    line = out.stderr.strip()
    assert line.startswith("error: "), line
    return line[len("error: "):]


def without_wall_clock(summary):
    return {k: v for k, v in summary.items() if k not in WALL_CLOCK}


def read_history_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    columns = {}
    for name in rows[0]:
        if name == "windows_full":
            columns[name] = np.array([r[name] == "true" for r in rows])
        else:
            columns[name] = np.array([float(r[name]) if r[name] else math.nan for r in rows])
    return columns


def test_run_matches_the_cli_bit_for_bit(tmp_path):
    args = dict(robots=4, seed=3, duration=120.0, set={"estimator.poly": 1})
    cli("run", PAPER, "--robots", 4, "--seed", 3, "--duration", 120, "--set", "estimator.poly=1",
        "--quiet", "--rrd", tmp_path / "cli.rrd",
        "--summary", tmp_path / "summary.json", "--history", tmp_path / "history.csv")
    expected = json.loads((tmp_path / "summary.json").read_text())
    r = bf.run(PAPER, rrd=tmp_path / "py.rrd", **args)
    assert (tmp_path / "py.rrd").stat().st_size > 0
    assert expected["robots"] == 4 and expected["seed"] == 3 and expected["delta"]["mean"] is not None
    assert without_wall_clock(r.summary) == without_wall_clock(expected)
    assert r.warnings == expected["warnings"]

    history = read_history_csv(tmp_path / "history.csv")
    assert list(r.history) == list(history)
    for name, column in history.items():
        got = r.history[name]
        assert got.dtype == column.dtype, name
        assert np.array_equal(got, column, equal_nan=column.dtype != bool), name
    assert len(history["t"]) > 100


def test_the_default_scenario_matches_the_cli(tmp_path):
    cli("run", PAPER, "--duration", 60, "--quiet", "--rrd", tmp_path / "a.rrd", "--summary", tmp_path / "s.json")
    expected = json.loads((tmp_path / "s.json").read_text())
    assert without_wall_clock(bf.run(str(PAPER), duration=60.0).summary) == without_wall_clock(expected)


def test_stepping_to_the_end_matches_run():
    opts = dict(robots=5, duration=120.0)
    whole = bf.run(PAPER, **opts)
    sim = bf.Simulation(PAPER, **opts)
    assert sim.estimate() is None and sim.time == 0.0 and sim.robots == 5
    times, estimated = [], 0
    while sim.step(10.0):
        times.append(sim.time)
        boats = sim.boats()
        assert boats.shape == (5, 3) and np.isfinite(boats).all()
        truth = sim.truth()
        assert truth.ndim == 2 and truth.shape[1] == 2 and len(truth) > 10
        est = sim.estimate(points=50)
        if est is not None:
            estimated += 1
            assert est.shape == (50, 2)
            # The estimate lies near the truth: within 10 % of the boundary's size.
            size = np.ptp(truth, axis=0).max()
            nearest = np.min(np.linalg.norm(est[:, None, :] - truth[None, :, :], axis=2), axis=1)
            assert nearest.max() < 0.1 * size
    assert times == [10.0 * k for k in range(1, 12)]
    assert sim.time == 120.0 and sim.finished and not sim.step(10.0)
    assert estimated >= 5
    assert without_wall_clock(sim.summary()) == without_wall_clock(whole.summary)


def synthetic_samples(rng):
    """A drifting, breathing ellipse sampled with noise at scattered t and s."""
    n = 600
    t = np.sort(rng.uniform(0.0, 300.0, n))
    s = rng.uniform(0.0, 3.0, n)  # unwrapped; used mod 1
    angle = 2 * np.pi * s
    x = 0.1 * t + (40 + 0.02 * t) * np.cos(angle) + rng.normal(0, 0.5, n)
    y = 5.0 + 25 * np.sin(angle) + 3 * np.sin(3 * angle) + rng.normal(0, 0.5, n)
    return t, s, x, y


def test_fit_matches_the_cli_on_the_same_csv(tmp_path):
    t, s, x, y = synthetic_samples(np.random.default_rng(7))
    path = tmp_path / "samples.csv"
    with open(path, "w") as f:
        f.write("t,s,x,y,robot\n")
        for row in zip(t, s, x, y):
            # repr gives the shortest text that reads back as the same float.
            f.write(",".join(repr(float(v)) for v in row) + ",0\n")
    out = cli("fit", path, "--fourier", 4, "--poly", 1, "--at", 150, "--points", 120)
    lines = out.stdout.strip().splitlines()
    assert lines[0] == "s,x,y,sigma"
    expected = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])

    fit = bf.fit(t, s, x, y, fourier=4, poly=1)
    assert fit.samples == 600 and 0.3 < fit.residual_sigma < 0.8
    curve, sigma = fit.curve(150.0, points=120), fit.sigma(150.0, points=120)
    assert curve.shape == (120, 2) and sigma.shape == (120,)
    np.testing.assert_array_equal(expected[:, 0], np.arange(120) / 120)
    np.testing.assert_array_equal(curve, expected[:, 1:3])
    np.testing.assert_array_equal(sigma, expected[:, 3])
    # And the fit is of the ellipse: its centre has drifted to x = 15 by t = 150.
    assert abs(curve[:, 0].mean() - 15.0) < 1.0 and (sigma > 0).all() and (sigma < 0.5).all()

    # Lists and integer arrays are taken as float arrays.
    again = bf.fit(list(t), list(s), list(x), list(y), fourier=4, poly=1)
    np.testing.assert_array_equal(again.curve(150.0, points=120), curve)


def test_bad_scenarios_and_overrides_raise_the_cli_message(tmp_path):
    missing = ROOT / "scenarios" / "missing.toml"
    with pytest.raises(ValueError) as e:
        bf.run(missing)
    assert str(e.value) == cli_error("run", missing) == f"{missing}: file not found"

    with pytest.raises(ValueError) as e:
        bf.run(PAPER, robots=0, duration=10.0)
    assert str(e.value) == cli_error("run", PAPER, "--robots", 0, "--rrd", tmp_path / "x.rrd")
    assert "fleet.robots: must be an integer between 1 and 1000 (got 0)" in str(e.value)

    with pytest.raises(ValueError) as e:
        bf.Simulation(PAPER, set={"estimator.polyy": 1})
    assert str(e.value) == cli_error("run", PAPER, "--set", "estimator.polyy=1", "--rrd", tmp_path / "x.rrd")
    assert "estimator.polyy" in str(e.value) and "unknown field `polyy`" in str(e.value)

    with pytest.raises(ValueError) as e:
        bf.run(PAPER, set={"estimator.poly": 9})
    assert str(e.value) == cli_error("run", PAPER, "--set", "estimator.poly=9", "--rrd", tmp_path / "x.rrd")
    assert str(e.value).startswith(f"{PAPER}: estimator.poly")

    with pytest.raises(ValueError, match=r"^set: estimator\.poly: a value must be a bool, int, float, str"):
        bf.run(PAPER, set={"estimator.poly": object()})
    with pytest.raises(ValueError, match=r"^--seed: must be an integer between 0 and 18446744073709551615 \(got -1\)$"):
        bf.Simulation(PAPER, seed=-1)
    with pytest.raises(ValueError) as e:
        bf.run(PAPER, duration=-5.0)
    assert str(e.value) == cli_error("run", PAPER, "--duration", -5, "--rrd", tmp_path / "x.rrd")
    assert str(e.value).startswith(f"{PAPER}: duration: ")
    sim = bf.Simulation(PAPER, duration=20.0)
    with pytest.raises(ValueError, match=r"^seconds: must be a positive number \(got NaN\)$"):
        sim.step(float("nan"))
    with pytest.raises(ValueError, match=r"^points: must be an integer between 1 and 100000 \(got 0\)$"):
        sim.estimate(points=0)


def test_bad_fit_input_raises_a_clear_message(tmp_path):
    t, s, x, y = synthetic_samples(np.random.default_rng(1))
    x_nan = x.copy()
    x_nan[17] = np.nan
    with pytest.raises(ValueError, match=r"^x\[17\]: must be a finite number \(got NaN\)$"):
        bf.fit(t, s, x_nan, y)
    with pytest.raises(ValueError, match=r"^t, s, x, y: must have the same length \(got 600, 599, 600, 600\)$"):
        bf.fit(t, s[:-1], x, y)
    with pytest.raises(ValueError) as e:
        bf.fit(t, s, x, y, fourier=65)
    path = tmp_path / "one.csv"
    path.write_text("t,s,x,y\n0,0,1,1\n")
    assert str(e.value) == cli_error("fit", path, "--fourier", 65, "--at", 0)
    assert str(e.value) == "--fourier: must be an integer between 0 and 64 (got 65)"
    with pytest.raises(ValueError, match=r"^too few samples for the model: 5 samples, need at least 63"):
        bf.fit(t[:5], s[:5], x[:5], y[:5], fourier=10, poly=2)
    fit = bf.fit(t, s, x, y, fourier=3, poly=1)
    with pytest.raises(ValueError, match=r"^--at: must be a finite time$"):
        fit.curve(float("inf"))
    with pytest.raises(ValueError, match=r"^--points: must be an integer between 1 and 100000 \(got -3\)$"):
        fit.sigma(1.0, points=-3)


def test_a_long_run_releases_the_gil():
    ticks = 0
    done = threading.Event()

    def worker():
        bf.run(PAPER, duration=240.0)
        done.set()

    thread = threading.Thread(target=worker)
    thread.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    thread.join()
    # This thread ran Python all along (a held GIL would have frozen it for the run).
    assert ticks > 50


def rerun_verifier():
    """A Python with rerun-sdk==0.36.3: $RERUN_PYTHON (CI's), or this one if it has it."""
    return os.environ.get("RERUN_PYTHON") or (sys.executable if importlib.util.find_spec("rerun") else None)


def rows_by_entity(verifier, rrd):
    """Rows per (entity, columns) of a recording's data (not its blueprint), from `rerun rrd print`."""
    out = subprocess.run([verifier, "-m", "rerun", "rrd", "print", str(rrd)], check=True, capture_output=True, text=True)
    rows = {}
    for line in out.stdout.splitlines():
        m = re.match(r"Chunk\(\S+\) with (\d+) rows .* - (/\S*) - data columns: (\[.*\])", line)
        if m and m.group(2).split("/")[1] in ("world", "metrics", "events"):
            key = (m.group(2), m.group(3))
            rows[key] = rows.get(key, 0) + int(m.group(1))
    return rows


def test_a_stepped_simulation_records_what_run_records(tmp_path):
    # Stepped to its end, the recording is complete without a close(), and holds
    # what `run` would have written: the same bytes are not promised (Rerun stamps
    # ids and times), but the same rows of the same entities.
    stepped = tmp_path / "stepped.rrd"
    sim = bf.Simulation(PAPER, duration=100.0, rrd=stepped)
    while sim.step(10.0):
        pass
    assert stepped.stat().st_size > 0
    whole = tmp_path / "whole.rrd"
    bf.run(PAPER, duration=100.0, rrd=whole)
    # Stopped early: the `with` block's end finishes the recording so far.
    early = tmp_path / "early.rrd"
    with bf.Simulation(PAPER, duration=400.0, rrd=early) as sim:
        sim.step(30.0)
    assert early.stat().st_size > 0
    # Later steps are not recorded, and the views still work.
    assert sim.step(10.0) and sim.time == 40.0
    # Dropped without a close(), it is finished as it goes.
    dropped = tmp_path / "dropped.rrd"
    sim = bf.Simulation(PAPER, duration=400.0, rrd=dropped)
    sim.step(20.0)
    del sim
    assert dropped.stat().st_size > 0
    verifier = rerun_verifier()
    if verifier is not None:
        for rrd in (stepped, whole, early, dropped):
            subprocess.run([verifier, "-m", "rerun", "rrd", "verify", str(rrd)], check=True)
        rows = rows_by_entity(verifier, whole)
        # The full model takes over at 79 s: δ is drawn from then on.
        assert len(rows) > 30 and rows[("/metrics/delta", "[Scalars:scalars]")] > 10
        assert rows_by_entity(verifier, stepped) == rows


def test_ctrl_c_stops_a_run_with_a_finished_recording(tmp_path):
    rrd = tmp_path / "stopped.rrd"
    # Python's own handler, even where the test runs with SIGINT ignored (a job
    # started in the background by a non-interactive shell inherits that, and
    # Python then leaves Ctrl-C ignored).
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            bf.run(PAPER, duration=100000.0, rrd=rrd)
    finally:
        timer.join()
        signal.signal(signal.SIGINT, previous)
    assert time.monotonic() - start < 30.0
    assert rrd.stat().st_size > 0
    verifier = rerun_verifier()
    if verifier is not None:
        subprocess.run([verifier, "-m", "rerun", "rrd", "verify", str(rrd)], check=True)
