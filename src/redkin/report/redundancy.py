"""Report section "Redundant space" (paper §3, Figs. 5, 11-13): exact feasible sets, joint ranges, maps."""
from __future__ import annotations

import html
import math
import time

import numpy as np

from .. import redundancy
from ..kinematics import inverse
from ..models import PRESET_LIMITS
from ..viz.redundancy import D1, D2, EPS1, EPS2, PAPER_BRANCH, fig5, fig11, fig12, fig13, heatmap_grid, \
    intervals_text, redundancy_heatmap
from .html import figure_html, html_table

__all__ = ["redundancy_section"]


def _deg(v, nd=2):
    return "—" if not np.isfinite(v) else f"{math.degrees(v):.{nd}f}"


def _rng(lo, hi, span=True):
    if not np.isfinite(lo):
        return "— (no feasible eps)"
    return f"[{_deg(lo)}, {_deg(hi)}]" + (f" (span {_deg(hi - lo)})" if span else "")


def redundancy_section(arm, out, progress):
    """Report section "Redundant space": Figs. 5, 11-13 with their tables, feasible sets, redundancy maps.

    Signature of a :mod:`redkin.report.build` section: ``(arm, out, progress) -> (title, html)``.
    """
    esc = html.escape
    parts = [
        "<p>For a fixed end point D the arm keeps one degree of freedom, the angle eps = q2 + q3 + q4 of the "
        "last link (eq. 33). The feasible set of eps per IK branch is computed exactly: its ends are found in "
        "closed form (reach |AC| = l2 ± l3, q3 at a limit: |AC| fixed; q2 at a limit: B fixed, C on two "
        "circles; q4 at a limit: |BD| fixed; q1 does not depend on eps), then the arcs between them are "
        "tested with the core IK (docs/redundancy.md). Figures are drawn in the arm plane at q1 = 0: "
        "horizontal distance m and height z in the base frame, z including l1 = "
        f"{100 * arm.base_height:g} cm, so the paper's D1 = (45, 35) cm and D2 = (50, 50) cm are the "
        "base-frame points (0.45, 0, 0.35) m and (0.50, 0, 0.50) m. Drawn branch: base +1, elbow -1 "
        "(q3 &lt;= 0, elbow up).</p>"]

    progress("redundancy: feasible sets of D1, D2")
    rows = []
    for name, p in (("D1", D1), ("D2", D2)):
        rr = redundancy.redundant_range(arm, p)
        for j, br in enumerate(rr.branches):
            rows.append([name, f"({br[0]:+d}, {br[1]:+d})", intervals_text(rr.intervals(j)),
                         f"{math.degrees(rr.measure()[j]):.2f}°"])
    parts.append(html_table(["point", "branch (base, elbow)", "feasible eps (exact)", "measure"], rows,
                            "Exact feasible eps set per branch (closed intervals; one through ±180° has hi > 180°)"))

    progress("redundancy: exact sets vs 10^6 samples of eps")
    rows = []
    eps = np.linspace(-math.pi, math.pi, 1_000_000, endpoint=False)
    free = bool(np.all(arm.limits[:, 1] - arm.limits[:, 0] >= 2 * math.pi))
    other = (arm.with_limits(PRESET_LIMITS["lwa"], name="powercube-lwa") if free else
             arm.with_limits(PRESET_LIMITS["paper"], name="no limits"))
    for a_ in (arm, other):
        for name, p in (("D1", D1), ("D2", D2)):
            rr = redundancy.redundant_range(a_, p)
            t0 = time.perf_counter()
            for _ in range(200):
                redundancy.redundant_range(a_, p)
            us = 1e6 * (time.perf_counter() - t0) / 200
            ok = inverse.ik_all(a_, np.reshape(p, (1, 3)), eps).ok
            dis = (ok != rr.contains(eps)).sum()
            dmu = np.abs(ok.mean(axis=0) * 2 * math.pi - rr.measure()).max()
            rows.append([name, esc(a_.name if a_ is arm else ("LWA limits" if free else "no limits")), f"{us:.0f} µs",
                         f"{int(dis)} of 4,000,000", f"{math.degrees(dmu):.5f}°"])
    parts.append(html_table(["point", "limits", "redundant_range time (mean of 200)", "samples where contains != ik_all.ok",
                             "max |measure(samples) - measure(exact)|"], rows,
                            "Exactness: the exact sets against 10^6 samples of eps per branch (disagreements "
                            "only within one sample step, 0.00036°, of an interval end)"))

    progress("redundancy: Fig. 5")
    parts.append(figure_html(fig5(arm, D1, branch=PAPER_BRANCH), out, "redundancy_fig5.png",
                             "Fig. 5 for D1: B on arc B1B2 of the circle of radius l2 about A (within l3 + l4 of D), "
                             "C on arc C1C2 of the circle of radius l4 about D (within l2 + l3 of A); bold dots: "
                             "the part allowed by the joint limits for the drawn branch"))

    br = PAPER_BRANCH
    j = inverse.branch_index(br)
    figs = (("Fig. 11", fig11, [(D1, EPS1), (D2, EPS1)], "redundancy_fig11.png",
             "Redundant space at D1 and D2 for the same eps range [-75°, -45°]"),
            ("Fig. 12", fig12, [(D1, EPS1), (D1, EPS2)], "redundancy_fig12.png",
             "Redundant space at D1 for eps1 = [-75°, -45°] and eps2 = [-75°, -60°]"),
            ("Fig. 13", fig13, [(D2, EPS1), (D2, EPS2)], "redundancy_fig13.png",
             "Redundant space at D2 for eps1 = [-75°, -45°] and eps2 = [-75°, -60°]"))
    spans = {}
    for label, fn, cases, fname, cap in figs:
        progress(f"redundancy: {label}")
        parts.append(f"<h3>{esc(label)}</h3>")
        parts.append(figure_html(fn(arm, branch=PAPER_BRANCH), out, fname, cap))
        rows = []
        for p, rng in cases:
            jr = redundancy.joint_ranges(arm, p, rng)
            for k, b in enumerate(jr.branches[:2]):
                miss = jr.outside(k)
                rows.append([f"({100 * p[0]:.0f}, {100 * p[2]:.0f})", f"[{_deg(rng[0], 0)}°, {_deg(rng[1], 0)}°]",
                             f"({b[0]:+d}, {b[1]:+d})",
                             "none" if not miss else intervals_text(miss)]
                            + [_rng(jr.lo[k, q], jr.hi[k, q]) for q in (1, 2, 3)])
            spans[(p, rng)] = jr.hi[j, 1:] - jr.lo[j, 1:]
        parts.append(html_table(["D (cm)", "eps range", "branch", "part of the range outside the feasible set",
                                 "q2 (deg)", "q3 (deg)", "q4 (deg)"], rows,
                                f"{label}: exact joint ranges over the feasible part of the eps range (deg)"))
    if free:                                                             # no limits: show what limits do
        lwa = arm.with_limits(PRESET_LIMITS["lwa"], name="powercube-lwa")
        rows = []
        for p in (D1, D2):
            rr = redundancy.redundant_range(lwa, p)
            for rng in (EPS1, EPS2):
                jr = redundancy.joint_ranges(lwa, p, rng)
                for k, b in enumerate(jr.branches[:2]):
                    miss = jr.outside(k)
                    rows.append([f"({100 * p[0]:.0f}, {100 * p[2]:.0f})", intervals_text(rr.intervals(k)),
                                 f"[{_deg(rng[0], 0)}°, {_deg(rng[1], 0)}°]", f"({b[0]:+d}, {b[1]:+d})",
                                 "none" if not miss else intervals_text(miss)]
                                + [_rng(jr.lo[k, q], jr.hi[k, q], span=False) for q in (1, 2, 3)])
        parts.append(html_table(["D (cm)", "feasible eps (exact)", "eps range", "branch", "outside the feasible set",
                                 "q2 (deg)", "q3 (deg)", "q4 (deg)"], rows,
                                "The same ranges with the LWA limits (±1.97 rad on q2-q4): where the paper's eps "
                                "range leaves the feasible set, and the joint ranges over the part that remains"))
    a, b, c = spans[(D1, EPS1)], spans[(D2, EPS1)], spans[(D1, EPS2)]
    if np.all(np.isfinite(np.concatenate([a, b, c]))):
        parts.append(
            "<p>The paper's claim in numbers (branch (+1, -1)): with the same eps range [-75°, -45°], moving the end "
            f"point from D1 to D2 changes the spans of q2, q3, q4 from {', '.join(f'{math.degrees(v):.1f}°' for v in a)} "
            f"to {', '.join(f'{math.degrees(v):.1f}°' for v in b)}; at D1, narrowing the range to [-75°, -60°] "
            f"gives {', '.join(f'{math.degrees(v):.1f}°' for v in c)}.</p>")

    unlimited = arm.with_limits(PRESET_LIMITS["paper"], name=f"{arm.name} without limits")
    maps = [(other, "LWA limits (the preset has none)") if free else (arm, "preset limits"), (unlimited, "no limits")]
    n = 400
    for k, (a_, label) in enumerate(maps):
        progress(f"redundancy: map {n}x{n}, {label}")
        t0 = time.perf_counter()
        grid = heatmap_grid(a_, n)
        secs = time.perf_counter() - t0
        mu = grid[2]
        inside = mu.max(axis=-1) > 0
        parts.append(figure_html(
            redundancy_heatmap(a_, n, grid=grid), out, f"redundancy_map_{k}.png",
            f"Redundancy map, {label}: measure of the exact feasible eps set over {n}x{n} = {n * n:,} targets in the "
            f"arm plane (computed in {secs:.2f} s); reachable with some eps: {100 * inside.mean():.1f} % of the grid; "
            f"mean measure there {math.degrees(mu.max(axis=-1)[inside].mean()):.1f}° (best elbow)"))
    return "Redundant space (paper §3, Figs. 5, 11-13)", "\n".join(parts)
