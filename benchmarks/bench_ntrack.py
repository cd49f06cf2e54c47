"""Tracking with n-link arms (planning/track.py, planning/search.py): time per policy for n = 3, 4, 5 on one line, and the checks.

Prints, per n and policy, the best time of ``track`` on a 1 s line at ``--dt``, its valid samples, the largest
|dphi/dt| (rad/s; the bound is ``phi_rate`` = 1) and the mean manipulability. The baseline is n = 3 (the exact
interval DP of planning/dp.py) on the same line, measured in the same run.
"""
from __future__ import annotations

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _common import best_time, options, print_table  # noqa: E402

import redkin  # noqa: E402
from redkin.planning import paths  # noqa: E402

LINKS = {3: (0.3, 0.3, 0.2), 4: (0.3, 0.3, 0.2, 0.15), 5: (0.3, 0.3, 0.2, 0.15, 0.1)}


def main(argv=None):
    args = options(__doc__, argv, dt=0.01, repeat=3)
    line = paths.line([0.5, -0.2, 0.4], [0.5, 0.2, 0.5], 1.0)
    rows, base = [], {}
    for n, links in LINKS.items():
        arm = redkin.YawPlanarArm(0.3, links, [(-3.1415, 3.1415)] + [(-1.97, 1.97)] * n)
        for pol in ("manipulability", "limits", "mid-range"):
            sec = best_time(lambda: arm.track(line, args.dt, pol), repeat=args.repeat)
            tr = arm.track(line, args.dt, pol)
            pair = tr.valid[1:] & tr.valid[:-1]
            rate = float(np.abs(np.diff(tr.phi, axis=0))[pair].max() / args.dt) if pair.any() else float("nan")
            base.setdefault(pol, sec)
            rows.append([f"n = {n}, {pol}", f"{tr.t.size}", f"{int(tr.valid.sum())}", f"{sec:.3f} s",
                         f"{sec / base[pol]:.1f}x", f"{rate:.4f}", f"{np.nanmean(tr.manipulability):.5f}"])
    print_table(f"track a 1 s line, dt = {args.dt} s (ratio: to n = 3 in this run)",
                ["case", "samples", "valid", "time", "vs n = 3", "max |dphi/dt| rad/s", "mean M m^3"], rows)


if __name__ == "__main__":
    main()
