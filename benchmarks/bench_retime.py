"""Time-optimal retiming benchmark (issue 22): ``retime`` of eq. (43) at dt = 0.01 s (target < 0.5 s).

Run: ``PYTHONPATH=src .venv/bin/python benchmarks/bench_retime.py [--dt DT] [--repeat R]``.

Rows: wall time (best of R) of ``traj.retime()`` (speed, acceleration and torque limits of the preset) on the
manipulability track of eq. (43); of ``traj.retime(jerk=2)`` (the jerk LP, no target: a few seconds); of toppra
called directly on the same joint path and grid with toppra's own
``JointTorqueConstraint`` (a per-gridpoint inverse-dynamics callable; one run per piece between the path's stop
points), measured in the same run; the ratio.
``retime`` does more than the direct call (IK back on the path, the checks on the written samples) and less
(three batched inverse-dynamics calls instead of 3 per gridpoint).

Measured (best of 3 runs alternating with a worktree of the previous version, 2 cores, load average 10-16):
0.21 s (was 0.39 s), toppra direct 0.16 s (docs/trajectory.md says what was cut). The jerk row (the jerk LP,
load average 12-15): 7.4 s for a 15.75 s timing (1.53x the jerk-free 10.27 s); with the tapered tightening
(--repeat 2, load average 3.2, alternating with main): 4.44 s (main 4.08 s) for 15.78 s (1.54x), 56 LPs.
"""
from __future__ import annotations

import os
import sys


sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import best_time, options, print_table  # noqa: E402

import redkin  # noqa: E402
from redkin import paths  # noqa: E402
from redkin.planning import retime as R  # noqa: E402

JERK = 2.0                                     # rad/s^3, the jerk row's limit (as tests/planning/test_retime.py)


def main(argv=None):
    a = options(__doc__, argv, dt=0.01, repeat=5)
    arm = redkin.powercube()
    tr = arm.track(paths.eq43(), a.dt, "manipulability")
    v, acc, tq = R.retime_limits(tr)
    jp = R.joint_path(tr)

    def direct():                              # one run per piece between the path's stop points, rest to rest
        return sum(R.toppra_instance(arm, f, jp.sigma[lo:hi + 1], v, acc, tq, batched=False)
                   .compute_trajectory(0, 0).duration
                   for f, lo, hi in zip(jp.spline.fns, jp.breaks[:-1], jp.breaks[1:]))

    ours = best_time(tr.retime, a.repeat)
    ref = best_time(direct, a.repeat)
    rt = tr.retime()
    d = rt.params["retime"]
    jt = best_time(lambda: tr.retime(jerk=JERK), min(a.repeat, 2))
    dj = tr.retime(jerk=JERK).params["retime"]
    print_table(f"retime eq. (43), dt = {a.dt:g} s ({tr.t.size} samples), limits: speed 2 rad/s, accel "
                f"{acc[0]:g} rad/s^2, torque {tq.tolist()} N m",
                ["what", "time [s]", "duration [s]"],
                [["traj.retime() (target < 0.5 s)", f"{ours:.4f}", f"{d['duration']:.3f}"],
                 ["toppra direct (same path and grid)", f"{ref:.4f}", f"{direct():.3f}"],
                 ["ratio retime / direct", f"{ours / ref:.2f}", ""],
                 [f"traj.retime(jerk={JERK:g}) ({dj['method']})", f"{jt:.4f}", f"{dj['duration']:.3f}"]])
    print(f"original duration {d['original_duration']:.3f} s -> retimed {d['duration']:.3f} s "
          f"({d['stops']} stop points); "
          f"{'OK' if ours < 0.5 else 'SLOWER THAN'} the 0.5 s target")
    print(f"jerk {JERK:g} rad/s^3: {dj['duration']:.3f} s = {dj['duration'] / d['duration']:.3f}x the jerk-free "
          f"TOPP-RA duration {d['duration']:.3f} s (a lower bound)")


if __name__ == "__main__":
    main(sys.argv[1:])
