"""boundary-fleet from Python: robotic boats tracking a moving boundary.

The simulator, the step-by-step :class:`Simulation` and the curve estimator of the
Rust crate ``boundary-fleet``, through PyO3: the same code as the command line, so
results match ``boundary-fleet run`` and ``boundary-fleet fit`` bit for bit.

>>> import boundary_fleet as bf
>>> r = bf.run("scenarios/paper-analytic.toml", robots=5, duration=120.0)
>>> r.summary["delta"]["mean"]  # doctest: +SKIP

Bad input raises ValueError with the command line's one-line message (file, field,
what is allowed), without its ``error:`` prefix.
"""

from ._native import Fit, RunResult, Simulation, fit, run

__all__ = ["Fit", "RunResult", "Simulation", "fit", "run"]
