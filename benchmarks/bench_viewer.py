"""The viewer's server-side cost per user action (issue 14): what one slider step or target move computes.

Run: ``.venv/bin/python benchmarks/bench_viewer.py [--calls N] [--repeat R]``.

Rows (median latency per call, ``powercube("lwa")``, target D1 = (0.45, 0, 0.35)):

* ``explorer.solve``: one eps slider step or target move: the IK on the branch, the exact
  feasible set (``redundant_range``), joint bars, manipulability, margin;
* its two computing parts alone: ``kinematics.ik`` and ``redundant_range``;
* ``Viewer.set_eps``: the whole server-side update (solve + every scene node, GUI element and
  the SVG widgets queued for the browser), in-process, no browser connected;
* ``explorer.best_state``: a "best eps for manipulability" button press.

The floor is one frame at 60 Hz (16.7 ms): each row prints its share of a frame.
"""
from __future__ import annotations

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import median_latency, print_table  # noqa: E402

import redkin  # noqa: E402
from redkin import kinematics, redundancy  # noqa: E402
from redkin.viz import explorer as X  # noqa: E402

FRAME = 1.0 / 60.0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=300)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args(argv)
    arm = redkin.powercube("lwa")
    p = (0.45, 0.0, 0.35)
    states = [X.ViewState(p, e, (1, -1)) for e in (-1.0, -1.2, -1.4, -0.8)]
    k = [0]

    def next_state():
        k[0] = (k[0] + 1) % len(states)
        return states[k[0]]

    rows = []
    timed = [
        ("kinematics.ik (one branch, one eps)", lambda: kinematics.ik(arm, p, -1.0, base=1, elbow=-1)),
        ("redundancy.redundant_range (one target)", lambda: redundancy.redundant_range(arm, p)),
        ("explorer.solve (a slider step / target move)", lambda: X.solve(arm, next_state())),
        ("explorer.best_state (a best-eps button)", lambda: X.best_state(arm, states[0], "manipulability")),
    ]
    try:
        from redkin.viz.viewer import Viewer
        viewer = Viewer(arm, port=0)
    except ImportError:
        viewer = None
    if viewer is not None:
        eps = [s.eps for s in states]
        timed.append(("Viewer.set_eps (whole server-side update)",
                      lambda: viewer.set_eps(eps[(k.__setitem__(0, (k[0] + 1) % 4) or k[0])])))
    try:
        for name, fn in timed:
            calls = a.calls if "best" not in name else max(a.calls // 10, 10)
            t = median_latency(fn, calls=calls, repeat=a.repeat)
            rows.append((name, f"{t * 1e6:,.1f} µs", f"{t / FRAME:.1%}"))
    finally:
        if viewer is not None:
            viewer.stop()
    print_table("viewer: server-side cost per user action (median)", ["what", "per call", "of a 60 Hz frame"], rows)


if __name__ == "__main__":
    main()
