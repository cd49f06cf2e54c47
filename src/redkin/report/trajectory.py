"""Report section for trajectory tracking (paper §4, eqs. 43-47, Figs. 7-10).

:func:`trajectory_section` is one entry of :data:`redkin.report.SECTIONS`:
Figs. 7-10 for both paths, the policy comparison on an arm whose pitch limits
bind (+-2.2 rad), the smoothness tables, the spans where the LWA limits empty
the feasible set (with the failing joint), the animation of eq. (43) and the
tracking time at dt = 1 ms.
"""
from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from ..kinematics.inverse import BRANCHES
from ..models import PRESET_LIMITS
from ..planning import paths as P
from ..planning import tracking as T
from ..viz import trajectory as PT
from .html import figure_html, html_table, image_html

__all__ = ["trajectory_section", "comparison_rows", "COMPARISON_HEADER", "variants"]

#: Columns of :func:`comparison_rows`.
COMPARISON_HEADER = ["policy", "valid (%)", "mean M (m³)", "min M (m³)", "min margin (fraction of range)",
                     "max |Δq| q1..q4 (rad)",
                     "peak |q̇| q1..q4 (rad/s)", "peak |q̈| q1..q4 (rad/s²)", "max |ε̇| (rad/s)",
                     "continuity", "over speed limit"]


def variants(arm):
    """The arm with its own limits, with q2..q4 limited to +-2.2 rad, and with the LWA limits."""
    pi = math.pi
    tight = arm.with_limits([(-pi, pi)] + [(-2.2, 2.2)] * 3, name=f"{arm.name} q2-q4 ±2.2 rad")
    lwa = arm.with_limits(PRESET_LIMITS["lwa"], name=f"{arm.name} LWA limits")
    return arm, tight, lwa


def _label(tr, how=None):
    if tr.policy.name == "constant":
        e = tr.params.get("eps", float("nan"))
        how = how or ("random draw" if tr.params.get("drawn") else "given")
        return f"constant ε = {math.degrees(e):.1f}° ({how})"
    return tr.policy.name


def _vec(v, fmt="{:.3g}"):
    return ", ".join("-" if x is None else fmt.format(x) for x in v)


def comparison_rows(trajs, notes=None):
    """One row of formatted cells per trajectory, :data:`COMPARISON_HEADER` order.

    ``notes``: per trajectory, None or how a constant eps was chosen (shown in its label).
    """
    rows = []
    for tr, note in zip(trajs, notes or [None] * len(trajs)):
        r = tr.report()
        m = r["manipulability"]
        g = lambda v, fmt="{:.4g}": "-" if v is None else fmt.format(v)  # noqa: E731
        over = sorted({s["joint"] for s in r["speed_exceeded"]})
        rows.append([_label(tr, note), f"{100 * r['valid_fraction']:.1f}", g(m["mean"]), g(m["min"]),
                     g(r["margin_min"], "{:.3f}"), _vec(r["max_step"]), _vec(r["peak_speed"]), _vec(r["peak_accel"]),
                     g(r["eps"]["max_rate"], "{:.3g}"), _continuity(r["continuity"]),
                     ", ".join(over) or "none"])
    return rows


def _continuity(c):
    text = "ok" if c["ok"] else "EXCEEDED"
    if c["near_singular_steps"]:
        text += f" ({c['near_singular_steps']} steps near a singularity, max |Δq| {c['near_singular_max_step']:.3g} rad)"
    return text


def _best_constant(arm, path, dt, key):
    """The best constant eps among -90, -75, ..., 90 deg that stays feasible, by mean M or min margin."""
    best = None
    for d in range(-90, 91, 15):
        tr = T.track(arm, path, dt, "constant", eps=math.radians(d))
        if not tr.ok.all():
            continue
        v = tr.manipulability.mean() if key == "M" else np.nanmin(tr.margin)
        if best is None or v > best[0]:
            best = (v, tr)
    return None if best is None else best[1]


def trajectory_section(arm, out, progress, dt=0.01, frames=40):
    """Figs. 7-10, policy comparison, smoothness tables, LWA failure spans, animation, timing.

    ``dt``: the sample step (s) of the figures and tables; ``frames``: of the animation.
    """
    base, tight, lwa = variants(arm)
    parts = [
        "<p>The paper tracks eqs. (43) and (44) (converted from cm to m) for 3 s with ε "
        "“randomly obtained” and states that the joint curves are smooth. Here ε is chosen on purpose "
        "on one IK branch, (+1, +1), never switched, inside the exact feasible set of the redundant-range "
        f"analysis; samples t = 0, {dt:g}, …, 3 s. Policies: <b>constant</b> (the paper's single random draw, "
        "seeded), <b>mid-range</b> (middle of the feasible interval holding ε), <b>manipulability</b> "
        "(maximise eq. (45) subject to the joint limits of eq. (47) and |ε̇| ≤ 1 rad/s, by dynamic programming "
        "over a 0.5° ε grid), <b>limits</b> (maximise the smallest normalised joint-limit margin), and the "
        "strawman <b>random-per-sample</b> (a fresh draw at every sample). The τ bounds of eq. (47) need a "
        "dynamics model the paper does not give; joint speeds are checked against the arm's speed limits "
        f"({_vec(arm.speed_limits, '{:g}')} rad/s) instead. See docs/trajectory.md.</p>"]
    figs = {"eq43": ("7", "8"), "eq44": ("9", "10")}
    for name, path in (("eq43", P.eq43()), ("eq44", P.eq44())):
        progress(f"trajectory: {name}, figures")
        f3, fj = figs[name]
        tr = T.track(base, path, dt, "manipulability")
        parts.append(f"<h3>Eq. ({name[2:]}): Figs. {f3} and {fj}</h3>")
        parts.append(figure_html(PT.plot_path_3d(tr), out, f"traj_{name}_3d.png",
                                 f"Fig. {f3}: end path of eq. ({name[2:]}) and the arm at five instants "
                                 f"({base.name}, manipulability policy)"))
        parts.append(figure_html(PT.plot_joints(tr), out, f"traj_{name}_joints.png",
                                 f"Fig. {fj}: q1..q4 and ε against t (eq. {name[2:]}, manipulability policy)"))
        for a, tag in ((base, "preset"), (tight, "tight")):
            progress(f"trajectory: {name}, policies on {a.name}")
            trs = [T.track(a, path, dt, "constant", seed=0)]
            notes = [None]
            key_best = _best_constant(a, path, dt, "M" if tag == "preset" else "margin")
            if key_best is not None:
                trs.append(key_best)
                notes.append("best of −90°…90° by 15°")
            trs += [T.track(a, path, dt, p) for p in ("mid-range", "manipulability", "limits")]
            trs.append(T.track(a, path, dt, "random-per-sample", seed=0))
            notes += [None] * (len(trs) - len(notes))
            best_note = ("the best constant among ε = −90°, −75°, …, 90° that stays feasible"
                         if key_best is not None else "no constant among ε = −90°, −75°, …, 90° stays feasible")
            parts.append(html_table(COMPARISON_HEADER, comparison_rows(trs, notes),
                                    f"Eq. ({name[2:]}), {a.name}, branch (+1, +1), dt = {dt} s: smoothness and "
                                    f"limits per policy ({best_note}; by "
                                    f"{'mean manipulability' if tag == 'preset' else 'minimum margin'})"))
            if tag == "tight":
                parts.append(figure_html(PT.plot_comparison([t for t in trs if t.policy.name != "random-per-sample"]),
                                         out, f"traj_{name}_policies.png",
                                         f"Eq. ({name[2:]}), {a.name}: ε(t), manipulability(t) and the smallest "
                                         f"joint-limit margin(t) per policy (a line stops where its policy "
                                         f"has no feasible ε)"))
    # LWA limits: where each branch loses the path and why
    progress("trajectory: LWA limits")
    rows = []
    for name, path in (("eq43", P.eq43()), ("eq44", P.eq44())):
        for br in BRANCHES:
            tr = T.track(lwa, path, dt, "manipulability", br)
            spans = tr.report()["invalid_spans"]
            for s in spans:
                rows.append([name, f"({br[0]:+d}, {br[1]:+d})", f"{100 * tr.ok.mean():.1f}",
                             f"{s['t_start']:.2f}–{s['t_end']:.2f}", s["samples"], s["reason"]])
            if not spans:
                rows.append([name, f"({br[0]:+d}, {br[1]:+d})", "100.0", "-", 0, "-"])
            if name == "eq43" and br == (1, 1):
                parts.append(figure_html(PT.plot_joints(tr), out, "traj_eq43_lwa_joints.png",
                                         f"Eq. (43) with {lwa.name}, branch (+1, +1): the joints where the branch "
                                         "can follow the path; grey: no feasible ε (the table says which joint)"))
    parts.append(html_table(["path", "branch", "valid (%)", "invalid t (s)", "samples", "why (IK status at the last ε)"],
                            rows, f"{lwa.name}: both paths leave the feasible set on every branch; the trajectory "
                                  "marks those samples invalid (no angles) and resumes after the gap on the same branch"))
    progress("trajectory: animation")
    tr = T.track(base, P.eq43(), 0.02, "manipulability")
    PT.animate(tr, Path(out) / "traj_eq43.gif", frames=frames)
    parts.append(image_html("traj_eq43.gif", f"The arm along eq. (43), manipulability policy, {frames} frames "
                                             "(lengths in m)"))
    progress("trajectory: timing")
    T.track(base, P.eq43(), 0.001, "manipulability")
    t0 = time.perf_counter()
    T.track(base, P.eq43(), 0.001, "manipulability")
    sec = time.perf_counter() - t0
    parts.append(f"<p>Tracking eq. (43) at dt = 1 ms (3001 samples) with the manipulability policy took "
                 f"{sec:.3f} s (target: under 1 s).</p>")
    return "Trajectory tracking with a chosen ε (paper §4, eqs. 43-47, Figs. 7-10)", "\n".join(parts)
