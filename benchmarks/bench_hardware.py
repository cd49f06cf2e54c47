"""Hardware benchmarks (issue 13): the 100 Hz FSTEP stream for 4 modules on python-can's virtual bus, and
check-before-send of a 10^5-sample trajectory.

Run: ``.venv/bin/python benchmarks/bench_hardware.py [--seconds S] [--repeat R]``.

Rows:

* ``play`` at dt = 10 ms (100 Hz) for S seconds on 4 simulated modules on the real clock
  (:class:`redkin.hardware.SimulatedBus`,
  the modules a thread of this process): achieved step rate, the step period's mean and standard deviation
  (jitter, from the host's START_MOTION_ALL times), the lateness of the steps (how long after its
  due time each step's START had gone out: median, 99th percentile, max; a late START delays the later
  ones, never caught up), the host's busy time per step (4 FSTEP_EXT frames out, their 4 ACKs in and
  checked), and the max following error;
* the same stream scheduled at dt = 1 ms (the finest time the FSTEP field carries), and the capacity
  1 / (busy time per step), each over the 100 Hz asked for: the margin, measured in the same run;
* ``check_trajectory`` of 10^5 samples x 4 joints against the arm and the modules' limits (target < 100 ms),
  with and without the torque check; the latter against a per-sample Python loop doing the same checks
  (baseline, same run);
* the proof that the motion is clear of the arm itself and the floor at and between the samples
  (``check_motion`` with no obstacles, part of every ``check_trajectory``, issue 21) on eq. (43) at dt = 1 ms
  (the LWA span of tests/hardware/cases.py, 2601 samples) and on the 10^5-sample sine trajectory.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from types import SimpleNamespace

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import best_time, print_table  # noqa: E402

import redkin  # noqa: E402
from redkin import paths  # noqa: E402
from redkin.hardware import ModuleLimits, PowerCubeChain, SimulatedBus, check_trajectory  # noqa: E402
from redkin.hardware.safety import check_motion  # noqa: E402
from redkin.planning.paths import Path  # noqa: E402

IDS = (3, 4, 5, 6)


def sine_trajectory(seconds, dt):
    """A smooth joint trajectory inside the LWA limits (|q - (0, 1, 0, 0)| <= 0.6 rad, |qd| <= 0.6 rad/s), (t, q);
    q2 around 1 rad (the arm raised: at least 0.2 m clear of itself and the floor)."""
    n = int(round(seconds / dt)) + 1
    t = np.round(np.arange(n) * dt, 9)
    w = 2 * np.pi / 10.0
    q = 0.6 * np.sin(w * t[:, None] + np.array([0.0, 0.5, 1.0, 1.5])) + np.array([0.0, 1.0, 0.0, 0.0])
    return SimpleNamespace(t=t, q=q, ok=np.ones(n, bool))


def stream(arm, seconds, dt):
    tr = sine_trajectory(seconds, dt)
    with SimulatedBus(IDS, arm, positions=tr.q[0], homed=True) as bus, \
            PowerCubeChain(bus, IDS, arm, ack_timeout=0.5) as chain:
        t0 = time.perf_counter()
        rep = chain.play(tr)
        wall = time.perf_counter() - t0
    # host busy per step, from the log: first FSTEP of the step out -> its 4th FSTEP ACK in and checked (the
    # START then waits for its time: the previous START + the step time)
    first, acks, busy = None, 0, []
    for m in rep.log:
        if not m.is_rx and m.arbitration_id == 0x0E0 + IDS[0] and bytes(m.data[:2]) == b"\x0b\x10":
            first, acks = m.timestamp, 0
        elif m.is_rx and first is not None and bytes(m.data[:2]) == b"\x0b\x10":
            acks += 1
            if acks == len(IDS):
                busy.append(m.timestamp - first)
                first = None
    d = np.diff(rep.start_times)
    return SimpleNamespace(rep=rep, wall=wall, steps=rep.steps_started, rate=(rep.steps_started - 1) /
                           rep.start_times[-1], mean=d.mean(), std=d.std(), late=rep.lateness,
                           busy=float(np.median(busy)))


def naive_check(arm, t, q, lim):
    """Baseline: the same checks, one sample and joint at a time."""
    lo, hi = arm.limits[:, 0], arm.limits[:, 1]
    for i in range(t.size):
        for j in range(4):
            v = q[i, j]
            if not np.isfinite(v) or v < lo[j] or v > hi[j]:
                raise ValueError(i, j)
            m = np.float32(v)
            if m < np.float32(lim.min_pos[j]) or m > np.float32(lim.max_pos[j]):
                raise ValueError(i, j)
            if i:
                dt = round((t[i] - t[i - 1]) * 1000) / 1000
                s = abs(v - q[i - 1, j]) / dt
                if s > arm.speed_limits[j] or s > lim.max_vel[j]:
                    raise ValueError(i, j)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=5.0, help="length of the 100 Hz stream (s)")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    arm = redkin.powercube("lwa")

    s100 = stream(arm, args.seconds, 0.01)
    fast = stream(arm, min(args.seconds, 2.0), 0.001)
    ms = lambda v: f"{v * 1e3:.3f} ms"  # noqa: E731
    rows = [
        ["play, dt = 10 ms, 4 modules", f"{s100.steps} steps", f"{s100.rate:.2f} steps/s",
         f"ok={s100.rep.ok}, wall {s100.wall:.2f} s"],
        ["  step period mean / std (jitter)", "", ms(s100.mean), f"std {ms(s100.std)}"],
        ["  lateness median / p99 / max", "", ms(float(np.median(s100.late))),
         f"p99 {ms(float(np.percentile(s100.late, 99)))}, max {ms(float(s100.late.max()))}"],
        ["  host busy per step (4 FSTEP out + their 4 ACKs in, checked)", "", ms(s100.busy),
         f"{s100.busy / 0.01:.1%} of the 10 ms period"],
        ["  max following error", "", f"{s100.rep.max_following_error:.2e} rad", ""],
        ["same stream at dt = 1 ms (the finest FSTEP time)", f"{fast.steps} steps", f"{fast.rate:.0f} steps/s",
         f"ok={fast.rep.ok}, busy {ms(fast.busy)}/step, jitter {ms(fast.std)}"],
        ["ratio: 1 ms stream rate / 100 Hz", "", f"{fast.rate / 100:.1f}x", ""],
        ["ratio: capacity (1 / busy per step) / 100 Hz (margin)", "", f"{1 / s100.busy / 100:.0f}x", ""],
    ]
    print_table(f"FSTEP streaming on python-can's virtual bus, {len(IDS)} simulated modules", ["case", "size",
                                                                                            "result", "note"], rows)

    n = 100_000
    tr = sine_trajectory((n - 1) * 0.01, 0.01)
    lim = ModuleLimits(IDS, arm.limits[:, 0], arm.limits[:, 1], arm.speed_limits, [10.0] * 4)
    t_vec = best_time(lambda: check_trajectory(arm, tr.t, tr.q, lim, ok=tr.ok), repeat=args.repeat)
    t_pos = best_time(lambda: check_trajectory(arm, tr.t, tr.q, lim, ok=tr.ok, torque=False), repeat=args.repeat)
    t0 = time.perf_counter()
    naive_check(arm, tr.t, tr.q, lim)
    t_naive = time.perf_counter() - t0
    rows = [["check_trajectory (all checks, torques by inverse dynamics)", f"{n} x 4", f"{t_vec * 1e3:.1f} ms",
             "target < 100 ms"],
            ["check_trajectory(torque=False) (limits, speeds, ms steps)", f"{n} x 4", f"{t_pos * 1e3:.1f} ms", ""],
            ["baseline: per-sample Python loop, the torque=False checks", f"{n} x 4", f"{t_naive * 1e3:.0f} ms",
             "measured once, same run"],
            ["ratio: baseline / check_trajectory(torque=False)", "", f"{t_naive / t_pos:.0f}x", "like for like"]]
    eq43 = arm.with_limits(accel_limits=[np.inf] * 4).track(Path(paths.eq43(4.0, 4.0).fn, 2.6, 0.4, "eq43-lwa"),
                                                             0.001, "limits", (-1, 1))
    for name, case in (("eq. (43), LWA span, dt = 1 ms", eq43), ("sine, dt = 10 ms", tr)):
        t_self = best_time(lambda: check_motion(arm, case.t, case.q, None, 0.0), repeat=args.repeat)
        rows.append([f"check_motion, the arm itself and the floor, at + between samples: {name}",
                     f"{case.t.size} x 4", f"{t_self * 1e3:.1f} ms", "inside check_trajectory"])
    print_table(f"Check before send (best of {args.repeat})", ["case", "size", "wall time", "note"], rows)


if __name__ == "__main__":
    main()
