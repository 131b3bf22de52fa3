"""Type stubs of the native module (PyO3); see the package docstring."""

from collections.abc import Mapping, Sequence
from os import PathLike
from typing import Any, Optional, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike[str]]
_Set = Mapping[str, Any]

class RunResult:
    """The result of :func:`run`."""

    summary: dict[str, Any]
    """The summary, as ``boundary-fleet run --summary`` writes it (parsed JSON)."""
    history: dict[str, npt.NDArray[Any]]
    """One array per ``--history`` CSV column: float64 with NaN where a tick had no
    value; ``windows_full`` is bool."""
    warnings: list[str]
    """What the command line prints as ``warning: ...`` lines."""

def run(
    scenario: _Path,
    robots: Optional[int] = None,
    seed: Optional[int] = None,
    duration: Optional[float] = None,
    rrd: Optional[_Path] = None,
    set: Optional[_Set] = None,
) -> RunResult:
    """Run a scenario to the end, as ``boundary-fleet run`` does.

    ``robots``, ``seed`` and ``duration`` override the file as ``--robots``, ``--seed``
    and ``--duration`` do; ``set={"estimator.poly": 1}`` as ``--set estimator.poly=1``
    (any dotted key; values bool, int, float, str, or lists and dicts of them).
    ``rrd`` writes a Rerun recording there; ``None`` records nothing.

    The run releases the GIL. Ctrl-C stops it early, finishes the recording, then
    raises KeyboardInterrupt. Bad input raises ValueError with the CLI's message.
    """

class Simulation:
    """A run to step through, built as ``boundary-fleet run`` would build it."""

    def __init__(
        self,
        scenario: _Path,
        robots: Optional[int] = None,
        seed: Optional[int] = None,
        duration: Optional[float] = None,
        rrd: Optional[_Path] = None,
        set: Optional[_Set] = None,
    ) -> None:
        """Recorded to ``rrd`` if given: complete once the run ends, or at :meth:`close`."""
    def step(self, seconds: float = 10.0) -> bool:
        """Advance ``seconds`` of simulated time (GIL released); False once finished."""
    def close(self) -> None:
        """End the recording now; the run can still be looked at and stepped, unrecorded."""
    def __enter__(self) -> "Simulation": ...
    def __exit__(self, *exc: Any) -> bool: ...
    @property
    def time(self) -> float:
        """Simulated time, s."""
    @property
    def finished(self) -> bool:
        """Whether the run has reached its duration."""
    @property
    def robots(self) -> int:
        """The number of boats."""
    def boats(self) -> npt.NDArray[np.float64]:
        """(n, 3): x, y, heading of each boat's last sensed pose (GPS fix, compass);
        NaN before a boat's first reading, x and y NaN in a GPS outage."""
    def true_boats(self) -> npt.NDArray[np.float64]:
        """(n, 3): x, y, heading of each boat's true pose."""
    def truth(self) -> npt.NDArray[np.float64]:
        """(K, 2): the true boundary now."""
    def estimate(self, points: int = 400) -> Optional[npt.NDArray[np.float64]]:
        """(points, 2): the latest estimate at s = j/points; None before the first."""
    def summary(self) -> dict[str, Any]:
        """The summary so far; at the end, what :func:`run` returns."""

class Fit:
    """A fit of the curve model, as ``boundary-fleet fit`` makes it."""

    def curve(self, t: float, points: int = 400) -> npt.NDArray[np.float64]:
        """(points, 2): the curve at time t, at s = j/points."""
    def sigma(self, t: float, points: int = 400) -> npt.NDArray[np.float64]:
        """(points,): the predictive σ at those points, m."""
    @property
    def residual_sigma(self) -> float:
        """The residual standard deviation per coordinate, m."""
    @property
    def samples(self) -> int:
        """How many samples were fitted."""

def fit(
    t: npt.ArrayLike,
    s: npt.ArrayLike,
    x: npt.ArrayLike,
    y: npt.ArrayLike,
    fourier: int = 10,
    poly: int = 2,
) -> Fit:
    """Fit ``fourier`` harmonics in s times a degree-``poly`` polynomial in t to
    samples in four equal-length 1-D arrays (s used mod 1), as ``boundary-fleet fit``
    fits a CSV. Non-finite values and mismatched lengths raise ValueError."""
