"""Open-loop maneuvers and their summary, shared by both reference models.

A model is `deriv(state, cmd) -> dstate` on the state
[x, y, psi, u, v, r, a1, a2] in Fossen's frame (x north, y east, z down,
psi clockwise, v to starboard, r clockwise), where a1, a2 are the actuator
states (port, starboard) and cmd the commanded thrusts [port, starboard] in N.
Outputs are converted to boundary-fleet's frame (x forward/+x, y to port,
psi counter-clockwise): y -> -y, psi -> -psi, v -> -v, r -> -r.
"""
import math
import numpy as np


def rk4(f, s, cmd, h):
    k1 = f(s, cmd)
    k2 = f(s + 0.5 * h * k1, cmd)
    k3 = f(s + 0.5 * h * k2, cmd)
    k4 = f(s + h * k3, cmd)
    return s + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


def run(deriv, kind, duration, thrust=None, approach=None, approach_time=None,
        turn=None, angle_deg=None, dt=0.01):
    s = np.zeros(8)
    n = int(round(duration / dt))
    rows = []  # t, x, y, psi, u, v, r in boundary-fleet's frame
    switches = []  # (t, side) side=-1: reached -angle (starboard)
    cmd = np.array(thrust if kind != "zigzag" else approach, float)
    psi0 = None
    toward_stbd = True
    for k in range(n + 1):
        t = k * dt
        psi = -s[2]
        if kind == "zigzag":
            if psi0 is None and t >= approach_time - 1e-9:
                psi0 = psi
                cmd = np.array(turn, float)  # port high: to starboard
                toward_stbd = True
                t_cmd = t
            if psi0 is not None:
                d = math.degrees(psi - psi0)
                if toward_stbd and d <= -angle_deg:
                    switches.append((t, -1))
                    toward_stbd = False
                    cmd = np.array([turn[1], turn[0]], float)
                elif not toward_stbd and d >= angle_deg:
                    switches.append((t, 1))
                    toward_stbd = True
                    cmd = np.array(turn, float)
        rows.append((t, s[0], -s[1], psi, s[3], -s[4], -s[5]))
        if k < n:
            s = rk4(deriv, s, cmd, dt)
    rows = np.array(rows)
    out = summary(rows, duration)
    if kind == "zigzag":
        psi = rows[:, 3]
        out["time_to_angle_s"] = switches[0][0] - t_cmd if switches else None
        over = []
        for i in range(len(switches) - 1):
            (ta, side), (tb, _) = switches[i], switches[i + 1]
            sel = (rows[:, 0] >= ta) & (rows[:, 0] <= tb)
            d = np.degrees(psi[sel] - psi0)
            over.append(float(-d.min() - angle_deg if side < 0 else d.max() - angle_deg))
        out["zigzag_overshoots_deg"] = over
        per = [switches[i + 2][0] - switches[i][0] for i in range(len(switches) - 2)]
        out["zigzag_period_s"] = float(np.mean(per)) if per else None
        out["switches"] = [t for t, _ in switches]
    return rows, out


def summary(rows, duration):
    last = rows[:, 0] >= duration - 30.0 - 1e-9
    u, v, r = rows[last, 4].mean(), rows[last, 5].mean(), rows[last, 6].mean()
    U = np.hypot(rows[last, 4], rows[last, 5]).mean()
    out = {
        "steady_surge_mps": float(u),
        "steady_speed_mps": float(U),
        "steady_yaw_rate_deg_s": float(math.degrees(r)),
        "drift_angle_deg": float(np.degrees(np.arctan2(rows[last, 5], rows[last, 4])).mean()),
        "turning_radius_m": float(U / abs(r)) if abs(r) > 1e-6 else None,
    }
    for frac, key in ((0.63, "t63_s"), (0.9, "t90_s")):
        hit = np.nonzero(rows[:, 4] >= frac * u)[0]
        out[key] = float(rows[hit[0], 0]) if len(hit) else None
    return out
