#!/usr/bin/python3
"""Independent replay of archived runs with numpy, from docs/archive.md alone.

    /usr/bin/python3 docs/archive_replay.py study.h5 [RUN-ID ...]

Recomputes every synthesis of the named runs (all runs by default) with a separate
implementation of the chain, the IK optimisers, the synergy models and the controller's
scoring mode, and prints the largest difference to the stored motion. Exit status 1 when any
exceeds 1e-9 m. Needs h5py and numpy (Debian: python3-h5py). Models: the built-in GAIN-TIME
kinds (phiMJ, phiBell, phiBellC included), SA-SD and the minimum-jerk target MJ; optimisers: JT,
NJT, SVD, DLS. Runs in free mode (frames <= 0) are skipped.
"""
import sys

import h5py
import numpy as np

def text(value):
    """A string attribute: format 3 stores fixed-length UTF-8, which h5py returns as bytes."""
    return value.decode("utf-8") if isinstance(value, (bytes, np.bytes_)) else str(value)


ALIASES = {"SA": "MA-phiA", "SB": "MB-phiA", "SC": "MB-phiB", "SD": "MB-phiC"}


def rot(a, theta):
    """Rodrigues' formula: rotation by theta about unit axis a."""
    c, s, v = np.cos(theta), np.sin(theta), 1.0 - np.cos(theta)
    x, y, z = a
    return np.array([[c + x * x * v, x * y * v - z * s, x * z * v + y * s],
                     [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
                     [z * x * v - y * s, z * y * v + x * s, c + z * z * v]])


class Chain:
    def __init__(self, g):
        self.offsets = g["joint_offsets"][()]
        self.dof_joint = g["dof_joint"][()]
        self.axes = g["dof_axes"][()]
        self.lower, self.upper = g["dof_lower"][()], g["dof_upper"][()]
        self.end = g["end_offset"][()]

    def kinematics(self, theta):
        """Points (joints, then end effector) and the 3 x n position Jacobian."""
        r, p = np.eye(3), np.zeros(3)
        points, world_axes = [], []
        k = 0
        for j, offset in enumerate(self.offsets):
            p = p + r @ offset
            points.append(p)
            while k < len(self.dof_joint) and self.dof_joint[k] == j:
                world_axes.append(r @ self.axes[k])
                r = r @ rot(self.axes[k], theta[k])
                k += 1
        ee = p + r @ self.end
        points.append(ee)
        jac = np.column_stack([np.cross(world_axes[k], ee - points[self.dof_joint[k]]) for k in range(len(theta))])
        return np.array(points), jac


def optimiser(name, o):
    if name == "JT":
        return lambda j, dx: o["jt_gain"] * (j.T @ dx)
    if name == "NJT":
        def njt(j, dx):
            v = j.T @ dx
            norm = np.linalg.norm(v)
            return np.zeros_like(v) if not norm > 1e-300 else v * (o["njt_speed"] / norm)
        return njt
    if name == "SVD":
        def svd(j, dx):
            gram, min_sq = j @ j.T, o["svd_min_singular"] ** 2
            lam, u = np.linalg.eigh(gram)
            if lam.min() > 4.0 * min_sq:
                y = np.linalg.solve(gram, dx)
            else:  # truncated: singular values below sigma_min are dropped
                inv = np.array([1.0 / l if (l >= min_sq and l > 0.0) else 0.0 for l in lam])
                y = u @ (inv * (u.T @ dx))
            return o["svd_gain"] * (j.T @ y)
        return svd
    if name == "DLS":
        def dls(j, dx):
            gram = j @ j.T + o["dls_damping"] ** 2 * np.eye(3)
            return o["dls_gain"] * (j.T @ np.linalg.solve(gram, dx))
        return dls
    raise SystemExit(f"unsupported optimiser {name}")


def sig(x):
    """The paper's sigmoid 1 / (1 + e^x)."""
    return 1.0 / (1.0 + np.exp(x)) if x <= 0 else np.exp(-x) / (1.0 + np.exp(-x))


def bell(tau):
    """The minimum-jerk speed bell 16 tau^2 (1 - tau)^2 on [0, 1), 0 outside."""
    return 16.0 * tau * tau * (1.0 - tau) ** 2 if 0.0 <= tau < 1.0 else 0.0


def min_jerk_target(t, start, goal, p):
    """MJ: the minimum-jerk path from the hand's start, tau = min(t / T, 1)."""
    tau = min(max(t / p[1], 0.0), 1.0)
    return start + (goal - start) * (tau ** 3 * (10.0 - 15.0 * tau + 6.0 * tau * tau))


def model(name, p, n):
    if name == "MJ":
        return lambda t, v: p[0] * v
    gain, time = ALIASES.get(name, name).split("-")
    g = {"MA": 1, "MB": n, "MF": n * n}[gain]

    def apply(t, v):
        out = {"MA": lambda: p[0] * v, "MB": lambda: p[:n] * v,
               "MF": lambda: p[:g].reshape(n, n) @ v}[gain]()
        if time == "phiB":
            out = out * sig(-p[g + 1] * t + p[g])
        elif time == "phiC":
            out = out * np.array([sig(-p[g + n + i] * t + p[g + i]) for i in range(n)])
        elif time == "phiMJ":
            tau = t / p[g]
            out = out * (16.0 * tau * tau * (1.0 - tau) ** 2 if 0.0 <= tau < 1.0 else 0.0)
        elif time == "phiBell":
            out = out * bell((t - p[g]) / p[g + 1])
        elif time == "phiBellC":
            out = out * np.array([bell((t - p[g + i]) / p[g + n + i]) for i in range(n)])
        return out
    return apply


def replay(run, s):
    chain = Chain(s["chain"])
    c = run["controller"].attrs
    # Format 2: each synthesis has its own rate; format 1 stored it on the synthesised motion.
    rate = s.attrs["rate_hz"] if "rate_hz" in s.attrs else s["motion"].attrs["rate_hz"]
    dt, tol = 1.0 / rate, c["reach_tolerance"]
    clamp, hold = bool(c["clamp_limits"]), bool(c["hold_on_reach"])
    opt = optimiser(text(run["ik"].attrs["name"]), run["ik"].attrs)
    p = run["best_parameters"][()]
    theta = s["theta0"][()].copy()
    name = text(run.attrs["model"])
    syn = model(name, p, len(theta))
    targets, begins = s["targets"][()], s["begin_frames"][()]
    frames, last = int(s.attrs["frames"]), len(targets) - 1
    if clamp:
        theta = np.clip(theta, chain.lower, chain.upper)
    active, begin, held = 0, 0, False
    positions, angles = [], []
    start = None  # MJ: the hand where the sub-movement began
    for k in range(frames):
        pts, jac = chain.kinematics(theta)
        dx = targets[active] - pts[-1]
        if start is None:
            start = pts[-1].copy()
        if active < last:
            nxt = begins[active + 1]
            if (nxt >= 0 and k >= nxt) or (nxt < 0 and np.linalg.norm(dx) <= tol):
                active, begin = active + 1, k
                dx = targets[active] - pts[-1]
                start = pts[-1].copy()
        positions.append(pts)
        angles.append(theta.copy())
        if k == frames - 1:
            break
        if active == last and np.linalg.norm(dx) <= tol and hold:
            held = True
        if held:
            continue
        if name == "MJ":  # steer to the shaped target; the reach test above used the target itself
            dx = min_jerk_target((k - begin) * dt, start, targets[active], p) - pts[-1]
        theta = theta + dt * syn((k - begin) * dt, opt(jac, dx))
        if clamp:
            theta = np.clip(theta, chain.lower, chain.upper)
    return np.array(positions), np.array(angles)


def main(path, ids):
    worst = 0.0
    with h5py.File(path, "r") as f:
        for run_id in ids or list(f["runs"]):
            run = f["runs"][run_id]
            for k, s in sorted(run["syntheses"].items(), key=lambda kv: int(kv[0])):
                if int(s.attrs["frames"]) <= 0:
                    print(f"{run_id}/{k}: free mode, skipped")
                    continue
                pos, ang = replay(run, s)
                dpos = np.abs(pos - s["motion"]["positions"][()]).max()
                dang = np.abs(ang - s["motion"]["angles"][()]).max()
                worst = max(worst, dpos)
                print(f"{run_id}/{k}: max |dx| {dpos:.3g} m, max |dtheta| {dang:.3g} rad")
    return 0 if worst <= 1e-9 else 1


if __name__ == "__main__":
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2:]))
