"""Closed-loop simulation speed: it2fpid (Rust) next to baselines in the same process.

Scenario "hover to waypoint": start hovering at the origin, fly to (1, 1, 1) m.

* it2fpid, built-in source: Y6, 1 kHz RK4 physics, 1 kHz geometric controller, 100 Hz
  proportional waypoint law (`Waypoint`, GIL released), 100 Hz logging.
* it2fpid, Python callable: same, with the waypoint law as a Python function (100 Hz).
* numpy baseline: the same Y6 model, RK4 and controller written in pure numpy, same rates.
  Its trajectory is also compared against the Rust one (independent implementation check).
* rotorpy (if installed): its own quadrotor (Hummingbird, 0.5 kg) with its SE3Control
  tracking a HoverTraj at the waypoint, `Multirotor.step` (scipy RK45 per step) at its
  default 100 Hz and at 1 kHz. A quadrotor, since rotorpy has no coaxial Y6 model.

Figure of merit: simulated seconds per wall-clock second (median of --runs runs).
Run: `python benches/bench_sim.py [--runs 7]`
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

from it2fpid._core import Tricopter, VelocityController, Waypoint, simulate

TARGET = np.array([1.0, 1.0, 1.0])
KP, VMAX = 1.0, 2.0


def median_rate(fn, sim_seconds: float, runs: int) -> tuple[float, float]:
    walls = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        walls.append(time.perf_counter() - t0)
    w = statistics.median(walls)
    return sim_seconds / w, w


def waypoint_law(p):
    v = KP * (TARGET - p)
    n = np.linalg.norm(v)
    return v * (VMAX / n) if n > VMAX else v


# ----------------------------------------------------------------------------------------
# Pure numpy re-implementation of the same model and controller (see rust/uav, rust/control)
# ----------------------------------------------------------------------------------------
class NumpyY6:
    def __init__(self, params: dict, gains: dict):
        self.m = params["mass"]
        self.J = params["inertia"]
        self.Jinv = np.linalg.inv(self.J)
        self.g = params["gravity"]
        self.c = params["linear_drag"]
        self.tu = params["motor_time_constant_up"]
        self.td = params["motor_time_constant_down"]
        self.wmin, self.wmax = params["min_rotor_speed"], params["max_rotor_speed"]
        r = params["rotor_positions"]
        kf, km, d = (
            params["thrust_coefficients"],
            params["moment_coefficients"],
            params["rotor_directions"],
        )
        self.A = np.vstack([kf, kf * r[:, 1], -kf * r[:, 0], -d * km])
        self.P = self.A.T @ np.linalg.inv(self.A @ self.A.T)
        col = self.P[:, 0]
        tiny = 1e-9 * np.max(np.abs(col))
        self.inv_c = np.where(np.abs(col) > tiny, 1.0 / np.where(col == 0, 1, col), 0.0)
        self.raise_limit = self.m * self.g
        for i in range(6):
            band = self._band(i, 0.0)
            if band is not None:
                self.raise_limit = max(self.raise_limit, band[0])
        self.kv, self.kr, self.kw = gains["k_v"], gains["k_r"], gains["k_omega"]
        self.tilt = gains["max_tilt"]
        self.azmin = gains["min_vertical_acceleration"]

    @staticmethod
    def hat(w):
        return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])

    def deriv(self, v, R, om, u):
        dv = R[:, 2] * (u[0] / self.m) - v * (self.c / self.m)
        dv[2] -= self.g
        dw = self.Jinv @ (u[1:] - np.cross(om, self.J @ om))
        return v, dv, R @ self.hat(om), dw

    def step(self, s, cmd, h):
        p, v, R, om, w0 = s
        c = np.clip(cmd, self.wmin, self.wmax)
        k = np.where(c > w0, math.exp(-0.5 * h / self.tu), math.exp(-0.5 * h / self.td))
        wh, w1 = c + (w0 - c) * k, c + (w0 - c) * k * k
        u0, uh, u1 = self.A @ w0**2, self.A @ wh**2, self.A @ w1**2
        k1 = self.deriv(v, R, om, u0)
        k2 = self.deriv(v + 0.5 * h * k1[1], R + 0.5 * h * k1[2], om + 0.5 * h * k1[3], uh)
        k3 = self.deriv(v + 0.5 * h * k2[1], R + 0.5 * h * k2[2], om + 0.5 * h * k2[3], uh)
        k4 = self.deriv(v + h * k3[1], R + h * k3[2], om + h * k3[3], u1)
        f = [(a + 2 * b + 2 * cc + d) * (h / 6) for a, b, cc, d in zip(k1, k2, k3, k4)]
        Rn = R + f[2]
        Rn = Rn @ (1.5 * np.eye(3) - 0.5 * Rn.T @ Rn)
        return p + f[0], v + f[1], Rn, om + f[3], w1

    def control(self, s, vd):
        _, v, R, om, _ = s
        a = -self.kv * (v - vd)
        a[2] = max(a[2] + self.g, self.azmin)
        hor, mh = math.hypot(a[0], a[1]), a[2] * math.tan(self.tilt)
        if hor > mh:
            a[:2] *= mh / hor
        f = max(self.m * a @ R[:, 2], 0.1 * self.m * self.g)  # MIN_THRUST_FRACTION
        b3 = a / np.linalg.norm(a)
        b2 = np.cross(b3, [1.0, 0.0, 0.0])
        b2 /= np.linalg.norm(b2)
        Rd = np.column_stack([np.cross(b2, b3), b2, b3])
        E = Rd.T @ R - R.T @ Rd
        # attitude_error below 90 deg (this flight stays within the 35 deg tilt limit)
        eR = 0.5 * np.array([E[2, 1], E[0, 2], E[1, 0]])
        M = -self.kr * eR - self.kw * om + np.cross(om, self.J @ om)
        return self.allocate(np.concatenate([[f], M]))

    @staticmethod
    def _scale(base, d, lo, hi):
        s = 1.0
        for b, x in zip(base, d):
            if x > 0:
                s = min(s, (hi - b) / x)
            elif x < 0:
                s = min(s, (lo - b) / x)
        return max(s, 0.0)

    def _band(self, i, offset):
        """Collective band (l, u) of rotor i for a fixed moment part `offset` (None: fixed)."""
        k = self.inv_c[i]
        if k == 0.0:
            return None
        lo, hi = self.wmin**2, self.wmax**2
        lo_k, hi_k = (lo * k, hi * k) if k > 0 else (hi * k, lo * k)
        return lo_k - offset * k, hi_k - offset * k

    @staticmethod
    def _limit(s, a, b):
        if a < 0.0:
            return 0.0
        return min(s, -a / b) if b < 0.0 else s

    def allocate(self, u):
        # Same priority as rust/uav/y6.rs Allocator::allocate: roll/pitch first, then the
        # collective within the band leaving room for them (raised at most to m g), yaw
        # with what is left, then the collective as close to the request as that allows.
        lo, hi = self.wmin**2, self.wmax**2
        c = self.P[:, 0]
        rp = self.P[:, 1] * u[1] + self.P[:, 2] * u[2]
        yaw = self.P[:, 3] * u[3]
        q = c * u[0] + rp + yaw
        if np.all((q >= lo) & (q <= hi)):
            return np.sqrt(q)
        f_up = max(u[0], self.raise_limit)
        s = 1.0
        for i in range(6):
            k = self.inv_c[i]
            if k == 0.0:
                s = self._limit(s, -lo, rp[i])
                s = self._limit(s, hi, -rp[i])
                continue
            li, _ = self._band(i, 0.0)
            mi = -rp[i] * k
            s = self._limit(s, f_up - li, -mi)
            for j in range(6):
                if self.inv_c[j] != 0.0:
                    _, uj = self._band(j, 0.0)
                    s = self._limit(s, uj - li, -rp[j] * self.inv_c[j] - mi)

        def band(offset):
            edges = [self._band(i, offset[i]) for i in range(6)]
            edges = [e for e in edges if e is not None]
            return max(e[0] for e in edges), min(e[1] for e in edges)

        f_lo, f_hi = band(rp * s)
        f = min(max(u[0], f_lo), f_hi)
        f = f if math.isfinite(f) else 0.0
        offset = rp * s + yaw * self._scale(c * f + rp * s, yaw, lo, hi)
        g_lo, g_hi = band(offset)
        if g_lo <= g_hi:
            f = min(max(u[0], g_lo), g_hi)
        return np.sqrt(np.clip(c * f + offset, lo, hi))

    def run(self, duration, w_hover, dt=1e-3, every=10):
        s = (np.zeros(3), np.zeros(3), np.eye(3), np.zeros(3), w_hover.copy())
        n = int(np.rint(duration / dt))
        vd = np.zeros(3)
        for k in range(n):
            if k % every == 0:
                vd = waypoint_law(s[0])
            s = self.step(s, self.control(s, vd), dt)
        return s


def rotorpy_runner(t_step: float, duration: float):
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.trajectories.hover_traj import HoverTraj
    from rotorpy.vehicles.hummingbird_params import quad_params
    from rotorpy.vehicles.multirotor import Multirotor

    params = dict(quad_params, motor_noise_std=0.0)
    w0 = 1788.53  # rotorpy's Hummingbird hover speed (Multirotor default initial state)
    x0 = {
        "x": np.zeros(3),
        "v": np.zeros(3),
        "q": np.array([0, 0, 0, 1.0]),
        "w": np.zeros(3),
        "wind": np.zeros(3),
        "rotor_speeds": np.full(4, w0),
    }
    vehicle = Multirotor(params, initial_state=x0)
    ctl = SE3Control(params)
    traj = HoverTraj(x0=TARGET)

    def go():
        s = {k: v.copy() for k, v in x0.items()}
        t = 0.0
        for _ in range(int(np.rint(duration / t_step))):
            c = ctl.update(t, s, traj.update(t))
            s = vehicle.step(s, c, t_step)
            t += t_step
        return s

    return go


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--duration", type=float, default=60.0, help="it2fpid flight [s]")
    ap.add_argument("--baseline-duration", type=float, default=2.0)
    args = ap.parse_args()
    rows = []

    wp = Waypoint(TARGET, gain=KP, max_speed=VMAX)
    log = simulate(wp, 15.0)
    err = np.linalg.norm(log["position"][-1] - TARGET)
    r, w = median_rate(lambda: simulate(wp, args.duration), args.duration, args.runs)
    rows.append(("it2fpid Y6, built-in Waypoint (GIL released)", args.duration, w, r))

    def py_src(t, s):
        return waypoint_law(s["position"])

    r, w = median_rate(lambda: simulate(py_src, args.duration), args.duration, args.runs)
    rows.append(("it2fpid Y6, Python callable source @100 Hz", args.duration, w, r))

    tri = Tricopter()
    ny6 = NumpyY6(tri.params, VelocityController().gains)
    bd = args.baseline_duration
    s_np = ny6.run(bd, tri.hover_rotor_speeds())
    s_rs = simulate(wp, bd, log_dt=bd)
    agree = np.abs(s_np[0] - s_rs["position"][-1]).max()
    runs_np = max(3, args.runs // 2)
    r, w = median_rate(lambda: ny6.run(bd, tri.hover_rotor_speeds()), bd, runs_np)
    rows.append(("pure numpy, same Y6 model/controller/rates", bd, w, r))

    rotorpy_note = ""
    try:
        for t_step in (0.01, 0.001):
            go = rotorpy_runner(t_step, bd)
            s = go()
            e = np.linalg.norm(s["x"] - TARGET)
            r, w = median_rate(go, bd, runs_np)
            label = (
                f"rotorpy quadrotor, SE3Control, step {t_step * 1e3:g} ms (|e|@{bd:g}s={e:.2f} m)"
            )
            rows.append((label, bd, w, r))
    except Exception as exc:  # rotorpy is optional: report why it could not run
        rotorpy_note = f"rotorpy unavailable: {type(exc).__name__}: {exc}"

    print(f"hover-to-waypoint {TARGET.tolist()}, median of {args.runs} runs (baselines: {runs_np})")
    print(f"{'simulator':66s} {'sim s':>6s} {'wall s':>9s} {'sim s / wall s':>15s}")
    for name, d, w, r in rows:
        print(f"{name:66s} {d:6.1f} {w:9.5f} {r:15.1f}")
    base = rows[0][3]
    for name, _, _, r in rows[1:]:
        print(f"  it2fpid built-in is {base / r:9.1f}x faster than: {name}")
    print(f"it2fpid final position error after 15 s: {err:.2e} m")
    print(f"numpy vs Rust position after {bd:g} s, max abs difference: {agree:.2e} m")
    if rotorpy_note:
        print(rotorpy_note)


if __name__ == "__main__":
    main()
