"""Trajectory tracking benchmarks (issue 4): eq. (43) at dt = 1 ms (3001 samples), every policy.

Run: ``.venv/bin/python benchmarks/bench_trajectory.py [--dt DT] [--repeat R]``.

Rows: wall time (best of R) of ``track(powercube(), eq43(), dt, policy)`` for
each policy (target: "manipulability" under 1 s), of the uncoupled per-sample
optimum (``eps_rate=inf``: vectorised grid bracketing + golden section), and of
its pieces (the feasible sets, the batched IK over the eps grid); then the
baseline, measured in the same run: a naive per-sample Python loop that
evaluates a 1° eps grid with one ``ik`` call per sample and refines with
``scipy.optimize.minimize_scalar`` (bounded, one scalar IK per evaluation), and
the ratios.
"""
from __future__ import annotations

import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import best_time, options, print_table  # noqa: E402

import redkin  # noqa: E402
from redkin import paths, redundancy  # noqa: E402
from redkin.kinematics import forward, inverse  # noqa: E402
from redkin.planning import feasible, policies  # noqa: E402
from redkin import planning as trajectory  # noqa: E402


def naive_per_sample(arm, P, branch=(1, 1)):
    """Baseline: per sample, a 1° grid then a bounded scalar minimiser; returns eps (N,), M (N,)."""
    from scipy.optimize import minimize_scalar
    grid = np.radians(np.arange(-180.0, 180.0, 1.0))
    step = math.radians(1.0)
    eps = np.full(P.shape[0], np.nan)
    val = np.full(P.shape[0], -np.inf)
    for i, p in enumerate(P):
        sol = inverse.ik(arm, p, grid, *branch)
        if not sol.ok.any():
            continue
        m = np.where(sol.ok, forward.manipulability(arm, np.nan_to_num(sol.q)), -np.inf)
        k = int(np.argmax(m))

        def neg(e, p=p):
            s = inverse.ik(arm, p, e, *branch)
            return -float(forward.manipulability(arm, s.q)) if s.ok else 0.0

        r = minimize_scalar(neg, bounds=(grid[k] - step, grid[k] + step), method="bounded",
                            options={"xatol": 1e-9})
        eps[i], val[i] = (r.x, -r.fun) if -r.fun > m[k] else (grid[k], m[k])
    return eps, val


def main(argv=None):
    args = options(__doc__, argv, dt=0.001, repeat=5)
    arm = redkin.powercube()
    path = paths.eq43()
    t = path.times(args.dt)
    P = path(t)
    n = t.size
    rows = []
    times = {}
    for pol in ("constant", "mid-range", "manipulability", "limits"):
        kw = {"eps": -0.5} if pol == "constant" else {}
        times[pol] = best_time(lambda: trajectory.track(arm, path, args.dt, pol, **kw), repeat=args.repeat)
        note = "target < 1 s" if pol == "manipulability" else ""
        rows.append([f"track eq43, {pol}", f"{n} samples", f"{times[pol]:.3f} s", note])
    times["no_self"] = best_time(lambda: trajectory.track(arm, path, args.dt, "manipulability", self_collision=False),
                                 repeat=args.repeat)
    rows.append(["track eq43, manipulability, self_collision=False", f"{n} samples", f"{times['no_self']:.3f} s",
                 "without the default self-collision cut"])
    times["uncoupled"] = best_time(lambda: trajectory.track(arm, path, args.dt, "manipulability", eps_rate=math.inf),
                                   repeat=args.repeat)
    rows.append(["track eq43, manipulability, no rate bound (per-sample optimum)", f"{n} samples",
                 f"{times['uncoupled']:.3f} s", "grid + vectorised golden section"])
    t_rr = best_time(lambda: redundancy.redundant_ranges(arm, P), repeat=args.repeat)
    rows.append(["  of which: redundant_ranges (feasible sets)", f"{n} targets", f"{t_rr:.3f} s", ""])
    G = feasible.eps_grid(policies.DEFAULT_GRID_STEP)
    k = max(1, math.ceil(policies.DEFAULT_GRID_STEP / (policies.DEFAULT_EPS_RATE * args.dt) - 1e-9))
    Pk = P[::k]
    t_ik = best_time(lambda: inverse.ik(arm, Pk[:, None, :], G[None, :], 1, 1), repeat=args.repeat)
    rows.append(["  of which: batched ik over the eps grid at the DP knots", f"{Pk.shape[0]} x {G.size}",
                 f"{t_ik:.3f} s", f"{Pk.shape[0] * G.size / t_ik / 1e6:.1f} M solutions/s"])

    t0 = time.perf_counter()
    e_naive, m_naive = naive_per_sample(arm, P)
    t_naive = time.perf_counter() - t0
    rows.append(["baseline: per-sample loop, 1° grid + minimize_scalar", f"{n} samples", f"{t_naive:.3f} s",
                 "measured once, same run"])
    unc = trajectory.track(arm, path, args.dt, "manipulability", eps_rate=math.inf)
    gap = float(np.max(m_naive - unc.manipulability))
    rows.append(["ratio: baseline / manipulability policy", "", f"{t_naive / times['manipulability']:.1f}x", ""])
    rows.append(["ratio: baseline / per-sample optimum (same problem)", "", f"{t_naive / times['uncoupled']:.1f}x",
                 f"max M(baseline) - M(ours) = {gap:.1e} m^3"])
    print_table(f"Trajectory tracking, eq. (43), dt = {args.dt:g} s, {arm.name} (best of {args.repeat})",
                ["case", "size", "wall time", "note"], rows)


if __name__ == "__main__":
    main()
