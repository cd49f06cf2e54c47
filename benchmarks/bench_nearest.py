"""Certified nearest IK (`arm.ik(p, q_seed=)`, issue 23 goal 1) against Robotics Toolbox's local `ets.ik_LM`, in one
run on the same LWA targets and seeds: redkin's single call and batch (per target), RTB's single call, the ratios;
and the worst certified gap over random LWA targets (a third of them at or next to a stretched or folded elbow).

    PYTHONPATH=src python benchmarks/bench_nearest.py           # times and ratios
    PYTHONPATH=src python benchmarks/bench_nearest.py --gap 300 # + the worst gap over 3 x 300 targets per norm
    PYTHONPATH=src python benchmarks/bench_nearest.py --count 40  # + IK evaluations and cell bounds per target
    PYTHONPATH=src python benchmarks/bench_nearest.py --compile   # + the nearest kernel's cold compile (CPU s)

Times are CPU times of this process (``time.process_time``), so that a machine shared with other jobs
gives the numbers of an idle core; ``--wall`` uses wall-clock time instead. RTB (``roboticstoolbox-python``) is
optional: without it its rows are skipped. RTB's ik_LM is local (one solution near its seed, position only,
joint limits on); redkin's is the certified global minimum over every branch and eps; the "nearest" row says how
often RTB's answer is the global nearest one.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

import redkin
from redkin.redundancy import ik_nearest

from _common import print_table

CLOCK = {"cpu": time.process_time, "wall": time.perf_counter}


def cases(arm, n, seed):
    """n targets reached from random joints (a third with q3 at or next to 0 or pi - 1e-3) and n random seeds."""
    rng = np.random.default_rng(seed)
    lo, hi = arm.limits[:, 0], arm.limits[:, 1]
    Q = rng.uniform(lo, hi, (n, 4))
    Q[: n // 3, 2] = rng.choice([0.0, np.pi - 1e-3, 1e-4, -1e-4], n // 3)
    return arm.position(Q), rng.uniform(lo, hi, (n, 4))


def worst_gap(arm, n):
    rows = []
    for norm in ("l2", "max"):
        worst = (0.0, None)
        for seed in (0, 1, 2):
            P, S = cases(arm, n, seed)
            g = ik_nearest(arm, P, S, norm=norm).gap
            i = int(np.nanargmax(g))
            if g[i] > worst[0]:
                worst = (float(g[i]), (seed, i))
        rows.append((norm, 3 * n, f"{worst[0]:.3g}", f"seed {worst[1][0]}, target {worst[1][1]}"))
    print_table("worst certified gap (rad)", ("norm", "targets", "worst gap", "where"), rows)


def count(n):
    """IK evaluations and cell bounds per target of the compiled kernel's search (its plain-Python form, run in a
    child process with REDKIN_NO_NUMBA=1 so that every call can be counted) on the first n timing targets."""
    import os
    import subprocess
    import sys
    code = COUNT_CODE.replace("HERE", repr(os.path.dirname(os.path.abspath(__file__)))).replace("NTARGETS", str(n))
    env = dict(os.environ, REDKIN_NO_NUMBA="1")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    rows = [(norm, n, f"{float(m):.0f}", f"{float(b):.0f}") for norm, m, b in (ln.split() for ln in out.splitlines())]
    print_table("the compiled search's work per target", ("norm", "targets", "IK evaluations", "cell bounds"), rows)


def compile_time():
    """CPU seconds to compile the nearest kernel (and every function it calls) from nothing: in a child process with
    an empty Numba cache of its own, so nothing is loaded from an earlier build; and the number of functions built."""
    import os
    import subprocess
    import sys
    import tempfile
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        env.pop("REDKIN_NO_NUMBA", None)
        out = subprocess.run([sys.executable, "-c", COMPILE_CODE], env=env, capture_output=True, text=True,
                             check=True).stdout.split()
    print_table("the nearest kernel's cold compile", ("kernel", "CPU s", "functions compiled"),
                [("nearest.nearest_kernel", f"{float(out[0]):.1f}", out[1])])


COMPILE_CODE = """
import time
from numba.core import event
from redkin._backend import KERNELS
n = [0]
class Count(event.Listener):
    def on_start(self, e):
        n[0] += 1
    def on_end(self, e):
        pass
event.register("numba:compile", Count())
(disp, sig), = [(d, s) for name, d, s in KERNELS if name == "nearest.nearest_kernel"]
c0 = time.process_time()
disp.compile(sig)
print(time.process_time() - c0, n[0])
"""


COUNT_CODE = """
import sys; sys.path.insert(0, HERE)
import redkin
from redkin._backend import nearest as NK
from redkin.redundancy import ik_nearest
from bench_nearest import cases
arm = redkin.powercube("lwa")
P, S = cases(arm, 200, 5)
c = [0, 0]
m0, b0 = NK._measure, NK.cell_bound
def m(*a):
    c[0] += 1
    return m0(*a)
def b(*a):
    c[1] += 1
    return b0(*a)
NK._measure, NK.cell_bound = m, b
NK.nearest_compiled = NK.nearest_kernel
for norm in ("l2", "max"):
    c[0] = c[1] = 0
    for p, s in zip(P[:NTARGETS], S[:NTARGETS]):
        ik_nearest(arm, p, s, norm=norm)
    print(norm, c[0] / NTARGETS, c[1] / NTARGETS)
"""


def per_call(clock, fn, items, repeat=3):
    """Best over ``repeat`` runs of the mean time (s) of ``fn(item)`` over the items (after one warm-up run)."""
    for it in items:
        fn(it)
    best = np.inf
    for _ in range(repeat):
        t0 = clock()
        for it in items:
            fn(it)
        best = min(best, (clock() - t0) / len(items))
    return best


def rtb_arm(arm):
    """The arm as a Robotics Toolbox ETS (yaw, then three pitch joints about -y: redkin's FK), or None without RTB."""
    try:
        import roboticstoolbox as rtb
    except ImportError:
        return None
    E = rtb.ET
    l1, (l2, l3, l4) = arm.base_height, arm.links
    ets = E.Rz() * E.tz(l1) * E.Ry(flip=True) * E.tx(l2) * E.Ry(flip=True) * E.tx(l3) * E.Ry(flip=True) * E.tx(l4)
    ets.qlim = arm.limits.T.copy()
    q = np.array([0.3, 0.5, -0.7, 0.4])
    assert np.allclose(ets.fkine(q).t, arm.position(q)), "the ETS does not match redkin's FK"
    return ets


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--gap", type=int, default=0, help="targets per seed for the worst-gap sweep (0: skip)")
    ap.add_argument("--n", type=int, default=200, help="targets of the timing set")
    ap.add_argument("--count", type=int, default=0, help="targets to count the search's work on (0: skip)")
    ap.add_argument("--wall", action="store_true", help="wall-clock time instead of CPU time")
    ap.add_argument("--compile", action="store_true", help="also time the nearest kernel's cold compile (CPU s)")
    args = ap.parse_args(argv)
    clock = CLOCK["wall" if args.wall else "cpu"]
    arm = redkin.powercube("lwa")
    P, S = cases(arm, args.n, 5)
    t, rows = {}, []
    items = list(zip(P, S))
    for norm in ("l2", "max"):
        t[f"{norm} single"] = per_call(clock, lambda it: arm.ik(it[0], q_seed=it[1], norm=norm), items)
        t[f"{norm} batch"] = per_call(clock, lambda _: ik_nearest(arm, P, S, norm=norm), [None], repeat=3) / len(P)
    ets = rtb_arm(arm)
    if ets is not None:
        mask = np.array([1, 1, 1, 0, 0, 0], dtype=float)
        Ts = [np.array([[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1.0]]) for x, y, z in P]
        rtb_items = list(zip(Ts, S))
        t["rtb"] = per_call(clock, lambda it: ets.ik_LM(it[0], q0=it[1], mask=mask, joint_limits=True), rtb_items)
        sols = [ets.ik_LM(T, q0=s, mask=mask, joint_limits=True) for T, s in rtb_items]
        valid = np.array([bool(r.success) for r in sols])
        q_rtb = np.array([np.asarray(r.q, dtype=float).reshape(4) for r in sols])
        near = ik_nearest(arm, P, S)
        d_rtb = np.linalg.norm(np.where((arm.limits[:, 1] - arm.limits[:, 0]) >= 2 * np.pi - 1e-9,
                                        (q_rtb - S + np.pi) % (2 * np.pi) - np.pi, q_rtb - S), axis=-1)
        same = valid & (d_rtb <= near.distance + 1e-6)
    for k in ("l2 single", "l2 batch", "max single", "max batch"):
        ratio = f"{t[k] / t['rtb']:.2f}x" if "rtb" in t else "-"
        rows.append((f"redkin {k}", f"{1e6 * t[k]:.1f}", ratio))
    if "rtb" in t:
        rows.append(("RTB ets.ik_LM single (local)", f"{1e6 * t['rtb']:.1f}", "1.00x"))
    print_table(f"certified nearest IK, LWA, {len(P)} targets ({'wall' if args.wall else 'CPU'} us per call; batch: "
                f"per target of one call; ratio: to RTB ik_LM's single call; target: single <= 1x, batch <= 5 us)",
                ("what", "us", "ratio to RTB"), rows)
    if "rtb" in t:
        print(f"RTB ik_LM: valid {valid.mean():.1%}; the global nearest (within 1e-6 rad, l2) {same.mean():.1%}; "
              f"> 0.1 rad farther {np.mean(valid & (d_rtb > near.distance + 0.1)):.1%}")
    if args.gap:
        worst_gap(arm, args.gap)
    if args.count:
        count(args.count)
    if args.compile:
        compile_time()
    return t


if __name__ == "__main__":
    import sys
    sys.exit(0 if main() is not None else 1)
