"""Tracking with n-link arms (planning/track.py, planning/search.py): time per policy for n = 3, 4, 5 on one line, and the checks.

Prints, per n and policy, the best time of ``track`` on a 1 s line at ``--dt`` (the self-collision cut on, the
default), its valid samples, the largest |dphi/dt| (rad/s; the bound is ``phi_rate`` = 1) and the mean
manipulability. The baselines: n = 3 (the exact interval DP of planning/dp.py) on the same line, and the same
call with ``self_collision=False`` (what the cut costs), measured in the same run, the two calls alternating (a
load that comes and goes hits both). ``--cpu 1``: process CPU time (the machine's load hits it less than the wall
clock).
"""
from __future__ import annotations

import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _common import interleaved_min, machine_load, options, print_table  # noqa: E402

import redkin  # noqa: E402
from redkin.planning import paths  # noqa: E402

LINKS = {3: (0.3, 0.3, 0.2), 4: (0.3, 0.3, 0.2, 0.15), 5: (0.3, 0.3, 0.2, 0.15, 0.1)}


def main(argv=None):
    args = options(__doc__, argv, dt=0.01, repeat=3, cpu=0)
    clock = time.process_time if args.cpu else time.perf_counter
    line = paths.line([0.5, -0.2, 0.4], [0.5, 0.2, 0.5], 1.0)
    rows, base = [], {}
    for n, links in LINKS.items():
        arm = redkin.YawPlanarArm(0.3, links, [(-3.1415, 3.1415)] + [(-1.97, 1.97)] * n)
        for pol in ("manipulability", "limits", "mid-range"):
            sec, bare = interleaved_min([lambda: arm.track(line, args.dt, pol),
                                         lambda: arm.track(line, args.dt, pol, self_collision=False)],
                                        calls=1, rounds=args.repeat, clock=clock)
            tr = arm.track(line, args.dt, pol)
            pair = tr.valid[1:] & tr.valid[:-1]
            rate = float(np.abs(np.diff(tr.phi, axis=0))[pair].max() / args.dt) if pair.any() else float("nan")
            base.setdefault(pol, sec)
            rows.append([f"n = {n}, {pol}", f"{tr.t.size}", f"{int(tr.valid.sum())}", f"{sec:.3f} s",
                         f"{sec / base[pol]:.1f}x", f"{bare:.3f} s", f"{sec / bare:.2f}x", f"{rate:.4f}",
                         f"{np.nanmean(tr.manipulability):.5f}"])
    what = "process CPU time" if args.cpu else "wall time"
    print_table(f"track a 1 s line, dt = {args.dt} s, best {what} of {args.repeat} (ratios: to n = 3, to no cut; "
                f"{machine_load()})",
                ["case", "samples", "valid", "time", "vs n = 3", "self_collision=False", "cut / no cut",
                 "max |dphi/dt| rad/s", "mean M m^3"], rows)


if __name__ == "__main__":
    main()
