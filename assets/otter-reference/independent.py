"""An independent 3-DOF Otter, a cross-check of the reduction in fossen_reduced.py:
the textbook equations written out from the published parameters (Fossen 2021,
ch. 6-7; the numbers as in otter.py at c717e07), with boundary-fleet's actuator
(first-order lag on the thrust, T = 0.1 s).

M nu_dot + C_RB(nu) nu + C_A(nu) nu + D(nu) nu = tau, in Fossen's frame.
"""
import math
import numpy as np

g, rho = 9.81, 1025.0
m_hull, m_p = 55.0, 25.0
m = m_hull + m_p
L, B = 2.0, 1.08
xg = (m_hull * 0.2 + m_p * 0.05) / m           # CG x of hull + payload
# yaw inertia about the CG as otter.py builds it: m_hull R66^2 plus the
# parallel-axis terms of hull (at the combined CG) and payload.
Iz = m_hull * (0.25 * L) ** 2 + m_hull * xg ** 2 + m_p * 0.05 ** 2
Xud, Yvd, Nrd = 0.1 * m_hull, 1.5 * m_hull, 1.7 * Iz
M = np.array([[m + Xud, 0, 0], [0, m + Yvd, m * xg], [0, m * xg, Iz + m * xg ** 2 + Nrd]])
Minv = np.linalg.inv(M)
Umax = 6 * 0.5144
Xu = 24.4 * g / Umax
Yv = M[1, 1] / 1.0
Nr = M[2, 2] / 1.0
Nrr = 10 * Nr
T_draft = (m / rho) / (2 * 0.4 * 0.25 * L)
# Hoerner's 2-D cross-flow coefficient at B/2T, linear between the two table points.
x0, c0, x1, c1 = 0.5585, 1.0836, 0.6464, 0.9986
bt = 0.25 / (2 * T_draft)
Cd = c0 + (bt - x0) / (x1 - x0) * (c1 - c0)
kcf = 0.5 * 1026 * T_draft * Cd
y_t = 0.395
tau_thr = 0.1


def cross_flow(v, r):
    dx = L / 20
    Y = N = 0.0
    for i in range(21):
        x = -L / 2 + i * dx
        w = v + x * r
        Y -= kcf * abs(w) * w * dx
        N -= kcf * x * abs(w) * w * dx
    return Y, N


def deriv(s, cmd):
    psi, u, v, r = s[2], s[3], s[4], s[5]
    T1, T2 = s[6], s[7]
    tau = np.array([T1 + T2, 0.0, y_t * (T1 - T2)])
    # C_RB (linear-velocity-independent form) and C_A (Munk moment).
    crb = np.array([-m * (xg * r + v) * r, m * u * r, m * xg * r * u])
    ca = np.array([-Yvd * v * r, Xud * u * r, (Yvd - Xud) * u * v])
    Ycf, Ncf = cross_flow(v, r)
    d = np.array([Xu * u, Yv * v - Ycf, Nr * r + Nrr * abs(r) * r - Ncf])
    nud = Minv @ (tau - crb - ca - d)
    c, sn = math.cos(psi), math.sin(psi)
    return np.array([u * c - v * sn, u * sn + v * c, r, nud[0], nud[1], nud[2],
                     (cmd[0] - T1) / tau_thr, (cmd[1] - T2) / tau_thr])
