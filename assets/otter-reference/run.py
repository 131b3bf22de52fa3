"""Reference figures for the `otter` preset (README, Boat dynamics; tests/maneuvers.rs).

    python3 assets/otter-reference/run.py PATH/TO/PythonVehicleSimulator [dt]

runs the three shipped Otter maneuvers (maneuvers/otter-*.toml: the same thrust, the
same zig-zag switching rule, the same 30 s means) on two models, prints their figures
as JSON (results.json beside this file is that output, for commit c717e07) and writes
the turning track of the first to assets/otter-turning-reference.csv (10 Hz, in
boundary-fleet's frame):

- "fossen": Fossen's otter.py (github.com/cybergalactic/PythonVehicleSimulator; the
  figures in the repository are from commit c717e073d7a839dcb5956cf20c595132f1fa249a),
  imported and reduced to surge, sway and yaw (fossen_reduced.py);
- "independent": the same 3-DOF equations written out from the published parameters,
  with boundary-fleet's thrust lag (independent.py); it agrees with the first to
  1e-12 in the steady turn, which checks the reduction.

Both are integrated with RK4 at dt (default 0.001 s). Needs numpy only.
"""
import json
import os
import sys

import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
import fossen_reduced  # noqa: E402
import independent  # noqa: E402
import maneuvers  # noqa: E402

checkout = sys.argv[1]
dt = float(sys.argv[2]) if len(sys.argv) > 2 else 0.001
T = 119.68
cases = {
    "speed-step": dict(kind="speed-step", duration=60.0, thrust=[T, T]),
    "turning": dict(kind="turning", duration=120.0, thrust=[T, T / 2]),
    "zigzag": dict(kind="zigzag", duration=120.0, approach=[T, T], approach_time=20.0,
                   turn=[T, T / 2], angle_deg=20.0),
}
fossen = fossen_reduced.Reduced(fossen_reduced.load_otter(checkout))
results = {}
for name, case in cases.items():
    for model, deriv in (("fossen", fossen.deriv), ("independent", independent.deriv)):
        rows, out = maneuvers.run(deriv, dt=dt, **case)
        results[f"{name}/{model}"] = out
        if (name, model) == ("turning", "fossen"):
            stride = int(round(0.1 / dt))
            path = os.path.join(here, "..", "otter-turning-reference.csv")
            np.savetxt(path, rows[::stride], delimiter=",", header="t,x,y,psi,u,v,r",
                       comments="", fmt="%.6f")
print(json.dumps(results, indent=1))
