"""Fossen's Otter (PythonVehicleSimulator otter.py), reduced to surge, sway, yaw.

Nothing of otter.py is copied: its class is imported and its `dynamics` is used
only as a force evaluator. With sampleTime = 1 and no current, `dynamics`
returns nu + M^-1 sum_tau and n + (n_c - n)/T_n, so sum_tau = M (nu' - nu) and
n_dot = n' - n exactly. The 3-DOF model keeps the rows and columns of surge,
sway and yaw (0, 1, 5): nu_dot3 = M[idx, idx]^-1 sum_tau[idx], with heave,
roll and pitch held at zero (so the payload has no horizontal force).
"""
import math
import sys
import types

import numpy as np


def load_otter(checkout):
    """The `otter` class from a PythonVehicleSimulator checkout."""
    # The package imports matplotlib at module level (for plotting, unused here).
    for name in ["matplotlib", "matplotlib.pyplot", "matplotlib.animation", "mpl_toolkits",
                 "mpl_toolkits.mplot3d", "mpl_toolkits.mplot3d.axes3d"]:
        sys.modules.setdefault(name, types.ModuleType(name))
    sys.path.insert(0, checkout + "/src")
    from python_vehicle_simulator.vehicles.otter import otter
    return otter

IDX = [0, 1, 5]


class Reduced:
    def __init__(self, otter):
        self.o = otter()
        self.M3inv = np.linalg.inv(self.o.M[np.ix_(IDX, IDX)])

    def n_cmd(self, thrust):
        o = self.o
        return np.array([math.copysign(math.sqrt(abs(T) / (o.k_pos if T > 0 else o.k_neg)), T)
                         for T in thrust])

    def deriv(self, s, cmd):
        o = self.o
        eta = np.array([s[0], s[1], 0, 0, 0, s[2]])
        nu = np.array([s[3], s[4], 0, 0, 0, s[5]])
        n = s[6:8].copy()
        nu1, n1 = o.dynamics(eta, nu, n, self.n_cmd(cmd), 1.0)
        sum_tau = o.M @ (nu1 - nu)
        nud = self.M3inv @ sum_tau[IDX]
        u, v, r, psi = s[3], s[4], s[5], s[2]
        c, sn = math.cos(psi), math.sin(psi)
        return np.array([u * c - v * sn, u * sn + v * c, r, nud[0], nud[1], nud[2],
                         n1[0] - n[0], n1[1] - n[1]])
