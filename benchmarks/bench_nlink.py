"""Benchmarks and long checks of n-link arms (issue 12): the general-n IK kernel against the n = 3 special
kernel and the NumPy twin, in the same run; the URDF FK against yourdfpy over 10^4 configurations per
shipped arm; the n = 4 redundant region against 10^6 samples.

A "solution" is one (target, branch) pair: ``ik_all`` gives four per target.

Run: ``PYTHONPATH=src .venv/bin/python benchmarks/bench_nlink.py [--n 1000000] [--no-checks]``.
"""
from __future__ import annotations

import argparse
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _common import best_time, median_latency, print_table  # noqa: E402

import redkin  # noqa: E402
from redkin.kinematics import ik_all_n  # noqa: E402
from redkin.models import urdf  # noqa: E402

LWA = (-3.1415, 3.1415), (-1.97, 1.97)


def arm_of(n):
    if n == 3:
        return redkin.powercube("lwa")
    return redkin.YawPlanarArm(0.30, (0.30, 0.30, 0.20, 0.15, 0.10)[:n], [LWA[0]] + [LWA[1]] * n, [2.0] * (n + 1),
                               name=f"{n}-link")


def inputs(arm, n, rng):
    q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (n, 1 + arm.n_links))
    return arm.position(q), np.ascontiguousarray(np.cumsum(q[:, 1:], axis=-1)[:, 2:])


def speed(N, n_twin):
    rng = np.random.default_rng(0)
    rows = []
    base = None
    for n in (3, 4, 5):
        arm = arm_of(n)
        P, phi = inputs(arm, N, rng)
        t_gen = best_time(lambda: ik_all_n(arm, P, phi), repeat=3)
        Pt, phit = P[:n_twin], phi[:n_twin]
        t_twin = best_time(lambda: ik_all_n(arm, Pt, phit, backend="numpy"), repeat=3) * N / n_twin
        one = median_latency(lambda: ik_all_n(arm, P[0], phi[0]), calls=500, repeat=3)
        if n == 3:
            base = best_time(lambda: arm.ik_all(P, phi[:, 0]), repeat=3)
            one3 = median_latency(lambda: arm.ik_all(P[0], float(phi[0, 0])), calls=2000, repeat=3)
            rows.append(["n = 3 special kernel (arm.ik_all)", f"{4 * N / base / 1e6:.1f}", "1.00", f"{one3 * 1e6:.2f}"])
        rows.append([f"n = {n} general kernel", f"{4 * N / t_gen / 1e6:.1f}", f"{t_gen / base:.2f}", f"{one * 1e6:.2f}"])
        rows.append([f"n = {n} NumPy twin ({n_twin:,} targets)", f"{4 * N / t_twin / 1e6:.1f}", f"{t_twin / base:.2f}", ""])
    print_table(f"IK of every branch, {N:,} targets (batch) and one target (latency)",
                ["kernel", "M solutions/s", "time / special n=3", "one target (us)"], rows)


def fk_check(n_cfg):
    import yourdfpy
    rows = []
    for name, lock in (("powercube_4dof.urdf", None), ("powercube_5link.urdf", None),
                       ("lwa_like_7dof.urdf", {"arm_3_joint": 0.0, "arm_5_joint": 0.0, "arm_7_joint": 0.0})):
        ch = urdf.load_chain(urdf.DATA / name, lock=lock)
        rng = np.random.default_rng(1)
        q = rng.uniform(ch.arm.limits[:, 0], ch.arm.limits[:, 1], (n_cfg, 1 + ch.arm.n_links))
        cfg = ch.to_urdf_cfg(q)
        robot = yourdfpy.URDF.load(str(urdf.DATA / name), load_meshes=False)
        ref = np.empty((n_cfg, 3))
        for i in range(n_cfg):
            robot.update_cfg({k: float(v[i]) for k, v in cfg.items()})
            ref[i] = robot.get_transform("tool0", "base_link")[:3, 3]
        err = np.abs(redkin.kinematics.position(ch.arm, q) - ref).max()
        rows.append([name, str(lock and sorted(lock)), f"{n_cfg:,}", f"{err:.2e}", "yes" if err <= 1e-12 else "NO"])
    print_table("FK of the loaded arm against yourdfpy's FK of the URDF", ["file", "locked", "configurations",
                                                                          "max |dp| (m)", "<= 1e-12 m"], rows)


def region_check(n_samples, slices):
    arm = arm_of(4)
    rows = []
    for p in ((0.5, 0.0, 0.4), (0.2, 0.3, 0.9), (-0.3, 0.1, 0.1)):
        reg = redkin.redundant_set(arm, p, slices=slices)
        rng = np.random.default_rng(2)
        phi = rng.uniform(-math.pi, math.pi, (n_samples, 2))
        phi[:, 1] = rng.uniform(-math.pi, math.pi, 10_000)[rng.integers(0, 10_000, n_samples)]  # 10^4 exact slices
        ok = ik_all_n(arm, p, phi).ok
        inside = reg.contains(phi[:, 0], phi[:, 1])
        for b in range(4):
            bad = np.flatnonzero(ok[:, b] != inside[:, b])
            dmax = 0.0
            for i in bad[:200]:
                ends = [e for lo, hi in reg.slice(phi[i, 1], b) for e in (lo, hi)]
                dmax = max(dmax, min(abs((phi[i, 0] - e + math.pi) % (2 * math.pi) - math.pi) for e in ends))
            frac = ok[:, b].mean()
            mc = frac * 4 * math.pi ** 2
            se = math.sqrt(frac * (1 - frac) / n_samples) * 4 * math.pi ** 2
            rows.append([str(p), str(reg.branches[b]), f"{reg.area(b):.4f}", f"{reg.area_error(b):.1e}",
                         f"{mc:.4f} ± {se:.4f}", f"{bad.size}", f"{dmax:.1e}" if bad.size else "-"])
    print_table(f"n = 4 region ({slices} exact slices; membership from the exact slice at each of 10^4 random phi4) "
                f"against {n_samples:,} random (phi3, phi4) samples of the IK",
                ["p (m)", "branch", "area (rad^2)", "area error est.", "sampled area ± s.e. (independent samples; "
                 "phi4 repeats, so the spread is larger)", "disagreements",
                 "max dist. to an end (rad)"], rows)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1_000_000, help="targets in the batch benchmarks")
    ap.add_argument("--no-checks", dest="checks", action="store_false", help="only the speed table")
    args = ap.parse_args(argv)
    speed(args.n, max(1000, args.n // 5))
    if args.checks:
        fk_check(10_000)
        region_check(1_000_000, 720)


if __name__ == "__main__":
    main()
