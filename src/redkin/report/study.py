"""Report section "Design study": which l3, l4 around the paper's arm keep the most eps freedom (issue 15).

:func:`study_section` is one entry of :data:`redkin.report.SECTIONS`. It runs a small
:class:`redkin.analysis.DesignStudy` in this process (no Dask: a few seconds): the report
arm's l1 and l2 with l3 and l4 each varied by up to +-10 cm in 5 cm steps (25
candidates), SCHUNK's LWA joint limits (the paper's +-pi limits leave almost every
reachable target the whole eps circle), over the issue's example task box, and shows the
Pareto set of reachable share and mean feasible-eps measure, maps over (l3, l4) and the
table.
"""
from __future__ import annotations

import html
import math
import time

import numpy as np

from ..analysis import Box, DesignStudy, grid
from ..analysis.statistics import DEAD_BELOW, EPS_SAMPLES
from ..viz.study import plot_link_map, plot_pareto
from .html import figure_html, html_table

__all__ = ["study_section", "REGION", "OFFSETS", "STUDY_HEADER"]

#: The task box of the section (m): the issue's example region, in front of the arm.
REGION = Box((0.2, -0.3, 0.1), (0.6, 0.3, 0.6))
#: Offsets (m) of l3 and l4 from the report arm's.
OFFSETS = (-0.10, -0.05, 0.0, 0.05, 0.10)
#: Columns of the section's table.
STUDY_HEADER = ["l3 (cm)", "l4 (cm)", "reachable (%)", "mean ε measure (deg)", "min ε measure (deg)",
                "min manipulability (m³)", "dead spots (%)", "dead-spot volume (cm³)", "Pareto set"]


def _f(v, fmt):
    return "—" if not np.isfinite(v) else fmt.format(v)


def study_section(arm, out, progress, resolution=0.04, offsets=OFFSETS):
    """The design-study section: ``(title, html)``; figures ``study_pareto.png``, ``study_map.png`` in ``out``."""
    progress("design study")
    t0 = time.perf_counter()
    l2, l3, l4 = arm.links
    links = [(l2, round(l3 + a, 6), round(l4 + b, 6)) for a in offsets for b in offsets
             if l3 + a > 0 and l4 + b > 0]
    cands = grid([arm.base_height], links, limits="lwa")
    study = DesignStudy(REGION, cands, resolution)
    result = study.run(client="process")
    seconds = time.perf_counter() - t0
    own = [c.name for c in cands if c.links == tuple(arm.links)]
    own = own[0] if own else None
    front = result.pareto(("reachable", "mean_measure"))
    names = {r["name"] for r in front}
    progress("design study figures")
    parts = []
    n = study.targets
    parts.append(
        f"<p>Which assembly keeps the most ε freedom over a task region? A design study "
        f"(<code>redkin.analysis.DesignStudy</code>, docs/study.md) of {len(cands)} candidates: "
        f"l1 = {100 * arm.base_height:g} cm and l2 = {100 * l2:g} cm as the report's arm, l3 and l4 each "
        f"{', '.join(f'{100 * o:+g}' for o in offsets)} cm from its {100 * l3:g} and {100 * l4:g} cm, with "
        f"SCHUNK's LWA joint limits (±1.97 rad on q2–q4). The region is the box "
        f"x ∈ [{100 * REGION.lo[0]:g}, {100 * REGION.hi[0]:g}], "
        f"y ∈ [{100 * REGION.lo[1]:g}, {100 * REGION.hi[1]:g}], "
        f"z ∈ [{100 * REGION.lo[2]:g}, {100 * REGION.hi[2]:g}] cm in cells of at most {100 * resolution:g} cm: "
        f"{n} targets per candidate, {n * len(cands)} in all, evaluated in {seconds:.1f} s in this process "
        f"(the same numbers as on a Dask cluster).</p>"
        f"<p>Per target, the ε measure is the length of the feasible ε set of its best branch (the exact "
        f"sets of the redundancy section, within the limits); the mean and min are over the reachable targets. "
        f"Manipulability (eq. 45) is the best over {EPS_SAMPLES} equally spaced ε and the four branches, and "
        f"the table gives its worst target. A dead spot is a target with less than "
        f"{math.degrees(DEAD_BELOW):g}° of ε freedom (unreachable targets included); its volume is the count "
        f"times the cell volume. All candidates here have three links, so the table and the Pareto set rank by "
        f"the mean ε measure (rad); a study mixing link counts ranks by the mean share of the redundant-angle "
        f"torus instead (docs/study.md).</p>")
    parts.append(figure_html(
        plot_pareto(result, ("reachable", "mean_measure"), highlight=own), out, "study_pareto.png",
        f"Every candidate's reachable share and mean ε measure; the Pareto set (no candidate better on both) "
        f"joined in red; the report's arm ({own}) circled in blue."))
    parts.append(figure_html(
        plot_link_map(result, "l3", "l4", ("mean_measure", "reachable", "min_manipulability")), out,
        "study_map.png", "The three statistics over l3 and l4 (the value printed in each cell)."))
    rows = []
    for r in result.table(sort="mean_measure"):
        mark = ("Pareto" if r["name"] in names else "") + (" · report arm" if r["name"] == own else "")
        rows.append([f"{100 * r['l3']:g}", f"{100 * r['l4']:g}", _f(100 * r["reachable"], "{:.1f}"),
                     _f(math.degrees(r["mean_measure"]), "{:.1f}"), _f(math.degrees(r["min_measure"]), "{:.2f}"),
                     _f(r["min_manipulability"], "{:.4f}"), _f(100 * r["dead_share"], "{:.1f}"),
                     _f(1e6 * r["dead_volume"], "{:.0f}"), mark.strip(" ·") or "—"])
    parts.append(html_table(STUDY_HEADER, rows, caption=f"The {len(cands)} candidates, by mean ε measure"))
    if own is not None:
        mine = [r for r in result.table() if r["name"] == own][0]
        best = front[0]
        parts.append(
            f"<p>The report's arm reaches {100 * mine['reachable']:.1f} % of the box with a mean ε measure of "
            f"{math.degrees(mine['mean_measure']):.1f}°; it is "
            f"{'on' if own in names else 'not on'} the Pareto set. On the set, the candidate reaching most "
            f"is {html.escape(best['name'])} ({100 * best['reachable']:.1f} %, "
            f"{math.degrees(best['mean_measure']):.1f}°). Here a shorter l4 keeps more ε freedom where it reaches, "
            f"but reaches less of the box: the paper's conclusion that the size of the redundant range depends "
            f"on the geometry, made a design choice.</p>")
    return "Design study: l3 and l4 around the paper's arm", "\n".join(parts)
