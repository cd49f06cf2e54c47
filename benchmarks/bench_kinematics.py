"""Benchmarks of the kinematic model (issue 2): batch IK, single-target IK latency, batch FK.

Baseline, measured in the same run: a straightforward NumPy transcription of
the paper's eqs. (19)-(39) (corrected as docs/errata.md says) for ONE branch.
A "solution" is one (target, branch) pair: ``ik_all`` gives four per target.

Run: ``.venv/bin/python benchmarks/bench_kinematics.py [--n 1000000]``.
"""
from __future__ import annotations

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _common import best_time, median_latency, print_table  # noqa: E402

import redkin  # noqa: E402
from redkin._backend import ik as _kernels  # noqa: E402
from redkin.kinematics import inverse  # noqa: E402


def paper_ik_one_branch(arm, p, eps):
    """Eqs. (19)-(39) as printed, with the errata fixed (atan2, arccos, the sign), one branch, no limit checks."""
    l1 = arm.base_height
    l2, l3, l4 = arm.links
    x, y, z = p[:, 0], p[:, 1], p[:, 2]
    q1 = np.arctan2(y, x)                                                    # (35)
    xpp = np.sqrt(x ** 2 + y ** 2)                                           # (36)
    ypp = z - l1                                                             # (37)
    xp = xpp - l4 * np.cos(eps)                                              # (38)
    yp = ypp - l4 * np.sin(eps)                                              # (39)
    S = np.sqrt(xp ** 2 + yp ** 2)
    phi = np.arctan2(yp, xp)                                                 # (19)
    q2 = phi - np.arccos((xp ** 2 + yp ** 2 + l2 ** 2 - l3 ** 2) / (2 * S * l2))   # (28)
    q3 = np.pi - np.arccos((l2 ** 2 + l3 ** 2 - xp ** 2 - yp ** 2) / (2 * l2 * l3))  # (31)
    q4 = eps - q2 - q3                                                       # (34)
    return np.stack([q1, q2, q3, q4], axis=-1)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1_000_000, help="targets in the batch benchmarks")
    args = ap.parse_args(argv)
    n = args.n
    arm = redkin.powercube("lwa")
    rng = np.random.default_rng(0)
    q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (n, 4))
    p = arm.position(q)
    eps = q[:, 1:].sum(axis=1)

    with np.errstate(invalid="ignore"):
        t_base = best_time(lambda: paper_ik_one_branch(arm, p, eps), repeat=5)
    t_all = best_time(lambda: arm.ik_all(p, eps), repeat=5)
    rows = [["NumPy transcription of eqs. (19)-(39), 1 branch (baseline)", f"{n:,}", f"{t_base * 1e3:.1f}",
             f"{n / t_base / 1e6:.2f}", "1.00"]]
    rows.append(["redkin ik_all, 4 branches + limit checks" + (" (Numba)" if _kernels.ik_serial else " (NumPy)"),
                 f"{4 * n:,}", f"{t_all * 1e3:.1f}", f"{4 * n / t_all / 1e6:.2f}",
                 f"{(4 * n / t_all) / (n / t_base):.2f}"])
    if _kernels.ik_serial is not None:
        _, P, E, H1, H2 = inverse._prepare(arm, p, eps, None, None)
        t_np = best_time(lambda: _kernels.ik_numpy(arm.packed, P[:, 0], P[:, 1], P[:, 2], E, H1, H2,
                                                   inverse._ALL_BASES, inverse._ALL_ELBOWS), repeat=3)
        rows.append(["redkin NumPy fallback (REDKIN_NO_NUMBA=1), 4 branches", f"{4 * n:,}", f"{t_np * 1e3:.1f}",
                     f"{4 * n / t_np / 1e6:.2f}", f"{(4 * n / t_np) / (n / t_base):.2f}"])
    def write_floor():
        O = np.empty((4, 4, n))
        O.fill(0.0)
        np.empty((4, n), dtype=np.uint8).fill(0)
    t_floor = best_time(write_floor, repeat=5)
    rows.append(["floor: allocating and writing the 4x4 x N float64 output alone", f"{4 * n:,}",
                 f"{t_floor * 1e3:.1f}", f"{4 * n / t_floor / 1e6:.2f}", f"{(4 * n / t_floor) / (n / t_base):.2f}"])
    print_table(f"Batch IK on {n:,} targets (solutions = target x branch; ratio = solutions/s vs baseline)",
                ["method", "solutions", "ms", "M solutions/s", "ratio"], rows)

    x, e = p[0].copy(), float(eps[0])
    lat = [["ik_all(p (3,), eps) through the public API", f"{median_latency(lambda: arm.ik_all(x, e)) * 1e6:.2f}"],
           ["ik(p, eps, base, elbow)", f"{median_latency(lambda: arm.ik(x, e, +1, -1)) * 1e6:.2f}"],
           ["baseline transcription on one target", f"{median_latency(lambda: paper_ik_one_branch(arm, x[None], np.array([e]))) * 1e6:.2f}"],
           ["position(q) of one configuration", f"{median_latency(lambda: arm.position(q[0])) * 1e6:.2f}"]]
    print_table("Single-target latency (median over 5 runs of 2000 calls; target <= 20 us for IK)",
                ["call", "us / call"], lat)

    t_pos = best_time(lambda: arm.position(q), repeat=5)
    t_fk = best_time(lambda: arm.fk(q), repeat=3)
    t_jac = best_time(lambda: arm.jacobian(q), repeat=3)
    t_man = best_time(lambda: arm.manipulability(q), repeat=3)
    print_table(f"Batch forward kinematics on {n:,} configurations",
                ["call", "ms", "M configurations/s"],
                [[name, f"{t * 1e3:.1f}", f"{n / t / 1e6:.2f}"] for name, t in
                 (("position(q), eq. (12)", t_pos), ("fk(q) 4x4, eq. (11)", t_fk), ("jacobian(q)", t_jac),
                  ("manipulability(q), eq. (45)", t_man))])


if __name__ == "__main__":
    main()
