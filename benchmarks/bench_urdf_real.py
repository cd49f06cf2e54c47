"""Published arms and convention files as loaded (issue 20): the detected offsets, the FK of every loaded arm
against yourdfpy and Pinocchio (urdfdom) on 10^4 configurations within the URDF's limits, and the IK of the
3-link arms round-tripped through the file's own FK on 10^4 targets.

FK: the reference end points are the files' own FK at ``arm.to_robot(q)``; redkin's side is the closed form
p = T @ Rz(q1) @ (a + m, d, l1 + n) written in tests/models/oracles.py from the DETECTED parameters only.
Bound: 1e-12 m on exact files, ``arm.model_error`` with ``tol=``.

IK: the targets are Pinocchio's FK of the file at random configurations within its limits; every valid branch
of ``arm.ik_all(p, eps)`` must lie within the limits and ``arm.to_robot(q)`` must drive Pinocchio's FK of the
file back onto the target (<= 1e-9 m, + model_error with tol=), and every target must have a valid branch.
(tests/models/test_urdf_ik.py runs the same check on 200 targets per arm, through yourdfpy.)

Run: ``PYTHONPATH=src .venv/bin/python benchmarks/bench_urdf_real.py [--n 10000]``.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
import warnings

import numpy as np

HERE = os.path.dirname(__file__)
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "tests", "models"))
from _common import print_table  # noqa: E402
from oracles import ARMS, closed_form, pinocchio_fk, yourdfpy_fk  # noqa: E402

import redkin  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10_000, help="configurations per arm")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(20)
    rows, worst_ok = [], True
    for f, tip, lock, tol in ARMS:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t0 = time.perf_counter()
            arm = redkin.from_urdf(f, tip=tip, lock=lock, tol=tol)
            t_load = time.perf_counter() - t0
        q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (args.n, 1 + arm.n_links))
        ours = closed_form(arm, q)
        e_y = float(np.linalg.norm(ours - yourdfpy_fk(f, arm, q, tip), axis=1).max())
        e_p = float(np.linalg.norm(ours - pinocchio_fk(f, arm, q, tip), axis=1).max())
        bound = 1e-12 if tol is None else arm.model_error
        ok = max(e_y, e_p) <= bound
        worst_ok &= ok
        T = arm.base_transform
        base = "none" if T is None else "(" + ", ".join(f"{v:.4g}" for v in T[:3, 3]) + ")" + \
            ("" if np.array_equal(T[:3, :3], np.eye(3)) else f" tilt {np.degrees(np.arccos(T[2, 2])):.3g} deg")
        locks = ", ".join(f"{k}={v:.4g}" for k, v in lock.items()) or "-"
        rows.append([f.parent.name + "/" + f.name, locks, f"{arm.radial_offset:.6g}", f"{arm.lateral_offset:.6g}", base,
                     "strict" if tol is None else f"{tol:g}", f"{arm.model_error:.3g}", f"{e_y:.2e}", f"{e_p:.2e}",
                     f"{t_load * 1e3:.0f}", "yes" if ok else "NO"])
    print_table(f"Loaded arms: FK against yourdfpy and Pinocchio, {args.n} configurations each (m)",
                ["file", "locked", "a (m)", "d (m)", "base offset (m)", "tol", "model_error", "vs yourdfpy", "vs pinocchio",
                 "load ms", "<= bound"], rows)
    worst_ok &= ik_round_trips(args.n, rng)
    return 0 if worst_ok else 1


def ik_round_trips(n, rng):
    """The IK table: every valid branch through the file's own FK (Pinocchio), n targets per 3-link arm."""
    rows, good = [], True
    for f, tip, lock, tol in ARMS:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            arm = redkin.from_urdf(f, tip=tip, lock=lock, tol=tol)
        if arm.n_links != 3:                                  # eps = q2 + q3 + q4: the 3-link IK
            continue
        q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (n, 4))
        p = pinocchio_fk(f, arm, q, tip)
        sol = arm.ik_all(p, eps=q[:, 1:].sum(1))
        worst, count, inside = 0.0, 0, True
        for b in range(4):
            ok = sol.ok[:, b]
            if ok.any():
                qb = sol.q[ok, b]
                inside &= bool(np.all((qb >= arm.limits[:, 0]) & (qb <= arm.limits[:, 1])))
                worst = max(worst, float(np.linalg.norm(pinocchio_fk(f, arm, qb, tip) - p[ok], axis=1).max()))
                count += int(ok.sum())
        every = bool(sol.ok.any(1).all())
        bound = 1e-9 + arm.model_error
        ok = worst <= bound and inside and every
        good &= ok
        rows.append([f.parent.name + "/" + f.name, f"{count}", "yes" if every else "NO", "yes" if inside else "NO",
                     f"{worst:.2e}", f"{bound:.2e}", "yes" if ok else "NO"])
    print_table(f"IK of the loaded 3-link arms: every valid branch through the file's own FK (Pinocchio), "
                f"{n} targets each",
                ["file", "valid branches", "every target", "in limits", "worst |FK(to_robot(q)) - p| (m)", "bound",
                 "ok"], rows)
    return good


if __name__ == "__main__":
    sys.exit(main())
