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

from .._numeric import runs as _runs
from ..kinematics.inverse import BRANCHES, DEFAULT_BRANCH
from ..models import PRESET_LIMITS
from ..planning import paths as P
from .. import planning as T
from ..planning.summary import continuity_verdict
from ..viz import trajectory as PT
from ..viz.redundancy import branch_text
from .html import figure_html, html_table, image_html

__all__ = ["trajectory_section", "comparison_rows", "COMPARISON_HEADER", "COMPARISON_GROUPS", "variants",
           "tool_text", "TRACK_BRANCH", "INSTANTS"]

#: The branch every trajectory of the section tracks: the library default. The paper does not say which
#: branch its Figs. 7-10 show; its Figs. 5 and 11-13 draw (+1, -1) (``viz.redundancy.PAPER_BRANCH``).
TRACK_BRANCH = DEFAULT_BRANCH
#: Arm instants drawn in Figs. 7 and 9.
INSTANTS = 6
_JOINTS = ("q1", "q2", "q3", "q4")
#: Columns of :func:`comparison_rows`; the per-joint columns sit under the group of
#: :data:`COMPARISON_GROUPS` (the page shows the group once above them).
COMPARISON_HEADER = (["policy", "valid (%)", "mean M (m³)", "min M (m³)", "min margin (% of range)"]
                     + list(_JOINTS) + list(_JOINTS)
                     + ["max |ε̇| (rad/s)", "max |Δq| / step bound", "near-singular steps", "continuity",
                        "over speed limit"])
#: Group of each column of :data:`COMPARISON_HEADER` (None: a column of its own).
COMPARISON_GROUPS = [None] * 5 + ["peak |q̇| (rad/s)"] * 4 + ["peak |q̈| (rad/s²)"] * 4 + [None] * 5


def variants(arm):
    """The arm with its own limits, with q2..q4 limited to +-2.2 rad, and with the LWA limits."""
    pi = math.pi
    tight = arm.with_limits([(-pi, pi)] + [(-2.2, 2.2)] * 3, name=f"{arm.name} q2-q4 ±2.2 rad")
    lwa = arm.with_limits(PRESET_LIMITS["lwa"], name=f"{arm.name} LWA limits")
    return arm, tight, lwa


def _label(tr, how=None):
    if tr.policy.name == "constant":
        e = tr.info.values.get("eps", float("nan"))
        how = how or ("random draw" if tr.info.values.get("drawn") else "given")
        return f"constant ε = {math.degrees(e):.1f}° ({how})"
    return tr.policy.name



def _vec(v, fmt="{:.3g}"):
    return ", ".join("-" if x is None else fmt.format(x) for x in v)


def _g(v, fmt="{:.4g}"):
    return "—" if v is None else fmt.format(v)


def _rate(v):
    """A rate to 3 significant digits, without an exponent from 0.001 to 10^6 (``16900``, not ``1.69e+04``)."""
    if v is None:
        return "—"
    if v == 0 or 1e-3 <= abs(v) < 100:
        return f"{v:.3g}"
    if 100 <= abs(v) < 1e6:
        return f"{float(f'{v:.3g}'):.0f}"
    return f"{v:.2e}"


def comparison_rows(trajs, notes=None):
    """One row of formatted cells per trajectory, :data:`COMPARISON_HEADER` order: one value per cell.

    ``notes``: per trajectory, None or how a constant eps was chosen (shown in its label).
    """
    rows = []
    for tr, note in zip(trajs, notes or [None] * len(trajs)):
        r = tr.report()
        m = r["manipulability"]
        c = r["continuity"]
        over = sorted({s["joint"] for s in r["speed_exceeded"]})
        margin = None if r["margin_min"] is None else 100 * r["margin_min"]
        rows.append([_label(tr, note), f"{100 * r['valid_fraction']:.1f}", _g(m["mean"]), _g(m["min"]),
                     _g(margin, "{:.1f}")]
                    + [_rate(v) for v in r["peak_speed"]] + [_rate(v) for v in r["peak_accel"]]
                    + [_rate(r["eps"]["max_rate"]), _g(c["max_ratio"], "{:.3g}"),
                       str(c["near_singular_steps"]), continuity_verdict(tr), ", ".join(over) or "none"])
    return rows


def tool_text(tr, level=None):
    """Where ε leaves the tool (the last link C-D) in ``tr``, and why, as one or two sentences.

    ε is the angle of the last link above the horizontal in the arm plane: 0° level, 90° straight up, above
    90° up and back over the column. ``level``: the same path tracked with the tool held level (constant
    ε = 0°), to compare the manipulability the policy gains.
    """
    ok = tr.valid
    if not ok.any():
        return "No sample is valid, so no ε is drawn."
    e = np.degrees(tr.eps[ok])
    t = tr.t[ok]
    up = e > 0
    lo, hi = e.min(), e.max()
    if up.all():
        where = (f"ε stays between {lo:.0f}° and {hi:.0f}°: the tool points up " +
                 ("and back over the column (ε > 90°) " if lo > 90 else "") + "over the whole path")
    elif not up.any():
        where = f"ε stays between {lo:.0f}° and {hi:.0f}°: the tool points level or down over the whole path"
    else:
        spans = [(t[a], t[b - 1]) for a, b in _runs(up)]
        where = (f"ε runs from {e[0]:.0f}° to {e[-1]:.0f}° (range {lo:.0f}° to {hi:.0f}°): the tool points up "
                 f"(ε > 0°) for t in " + ", ".join(f"[{a:.2f}, {b:.2f}] s" for a, b in spans)
                 + " and level or down elsewhere")
    name = tr.policy.name
    r = 100 * np.hypot(tr.p[:, 0], tr.p[:, 1])
    links = ", ".join(f"{100 * v:g}" for v in tr.arm.links)
    why = (f". Why: the {name} policy maximises eq. (45) over the feasible ε and has no term for the tool's "
           f"direction; the targets are {r.min():.0f}-{r.max():.0f} cm from the column, with links of {links} cm, "
           "so the arm must fold, and the fold with the largest M turns the last link up")
    if name != "manipulability":
        why = ""
    if level is not None and why:
        mean = np.nanmean(level.manipulability) if level.valid.any() else float("nan")
        why += (f"; holding the tool level (constant ε = 0°) is feasible at {100 * level.valid.mean():.0f} % of the "
                f"samples, with mean M {mean:.4f} m³ against {np.nanmean(tr.manipulability):.4f} m³ here")
    return where + why + "."


def _best_constant(arm, path, dt, key):
    """The best constant eps among -90, -75, ..., 90 deg that stays feasible, by mean M or min margin."""
    best = None
    for d in range(-90, 91, 15):
        tr = T.track(arm, path, dt, "constant", eps=math.radians(d))
        if not tr.valid.all():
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
    br = branch_text(TRACK_BRANCH)
    parts = [
        "<p>The paper tracks eqs. (43) and (44) (given in cm; redkin's paths are in m) for 3 s with ε "
        "“randomly obtained” and states that the joint curves are smooth. Here ε is chosen on purpose "
        f"on one IK branch, {br} (the library's default; the paper does not say which branch its Figs. 7-10 "
        "show), never switched, inside the exact feasible set of the redundant-range "
        f"analysis; samples t = 0, {dt:g}, …, 3 s. Policies: <b>constant</b> (the paper's single random draw, "
        "seeded), <b>mid-range</b> (middle of the feasible interval holding ε), <b>manipulability</b> "
        "(maximise eq. (45) subject to the joint limits of eq. (47) and |ε̇| ≤ 1 rad/s, by dynamic programming "
        "over a 0.5° ε grid), <b>limits</b> (maximise the smallest normalised joint-limit margin), and the "
        "strawman <b>random-per-sample</b> (a fresh draw at every sample). The τ bounds of eq. (47) are in the "
        "section on dynamics below (the paper gives no dynamics model); joint speeds are checked against the arm's "
        f"speed limits ({_vec(arm.speed_limits, '{:g}')} rad/s). ε is the angle of the last link above the "
        "horizontal: 0° holds the tool level, 90° points it straight up. See docs/trajectory.md.</p>"]
    figs = {"eq43": ("7", "8"), "eq44": ("9", "10")}
    for name, path in (("eq43", P.eq43()), ("eq44", P.eq44())):
        progress(f"trajectory: {name}, figures")
        f3, fj = figs[name]
        tr = T.track(base, path, dt, "manipulability", TRACK_BRANCH)
        level = T.track(base, path, dt, "constant", TRACK_BRANCH, eps=0.0)
        shown = PT.instants_of(tr, INSTANTS)
        parts.append(f"<h3>Eq. ({name[2:]}): Figs. {f3} and {fj}</h3>")
        below = (" The path of eq. (44) descends to z = −30 cm, below the base plane z = 0 (the arm is taken "
                 "as mounted above its working area)." if tr.p[:, 2].min() < 0 else "")
        parts.append(figure_html(PT.plot_path_3d(tr, instants=INSTANTS), out, f"traj_{name}_3d.png",
                                 f"Fig. {f3}: end path of eq. ({name[2:]}) ({base.name}, manipulability policy, "
                                 f"branch {br}), drawn over the arm at {shown.size} instants, t = "
                                 + ", ".join(f"{v:.2f}" for v in tr.t[shown]) + " s, light to dark; grey: "
                                 f"the base plane z = 0 and the column O-A.{below} " + tool_text(tr, level)))
        parts.append(figure_html(PT.plot_joints(tr), out, f"traj_{name}_joints.png",
                                 f"Fig. {fj}: q1..q4 and ε against t (eq. {name[2:]}, manipulability policy, "
                                 f"branch {br})"))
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
            free = "; —: no limited joint" if np.all(a.limits[:, 1] - a.limits[:, 0] >= 2 * math.pi) else ""
            parts.append(html_table(COMPARISON_HEADER, comparison_rows(trs, notes),
                                    f"Eq. ({name[2:]}), {a.name}, branch {br}, dt = {dt} s: smoothness and "
                                    f"limits per policy ({best_note}; by "
                                    f"{'mean manipulability' if tag == 'preset' else 'minimum margin'}). "
                                    f"Margin: distance to the nearest joint limit in % of that joint's range{free}; "
                                    "continuity: largest |Δq| per step against the step bound of "
                                    "docs/trajectory.md (ok at most 1)", COMPARISON_GROUPS))
            if tag == "tight":
                compared = [t for t in trs if t.policy.name != "random-per-sample"]
                gaps = [_label(t) for t in compared if not t.valid.all()]
                cap = (f"Eq. ({name[2:]}), {a.name}: ε(t), manipulability(t) and the smallest joint-limit margin(t) "
                       "per policy; " + ("a line stops where its policy has no feasible ε (" + ", ".join(gaps) + ")"
                                         if gaps else "every policy stays feasible over the whole path"))
                parts.append(figure_html(PT.plot_comparison(compared), out, f"traj_{name}_policies.png", cap))
    # LWA limits: where each branch loses the path and why
    progress("trajectory: LWA limits")
    rows = []
    for name, path in (("eq43", P.eq43()), ("eq44", P.eq44())):
        for b in BRANCHES:
            tr = T.track(lwa, path, dt, "manipulability", b)
            spans = tr.report()["invalid_spans"]
            for s in spans:
                rows.append([name, branch_text(b), f"{100 * tr.valid.mean():.1f}", f"{s['t_start']:.2f}",
                             f"{s['t_end']:.2f}", s["samples"], s["reason"]])
            if not spans:
                rows.append([name, branch_text(b), "100.0", "—", "—", 0, "—"])
            if name == "eq43" and b == TRACK_BRANCH:
                parts.append(figure_html(PT.plot_joints(tr), out, "traj_eq43_lwa_joints.png",
                                         f"Eq. (43) with {lwa.name}, branch {br}: the joints where the branch "
                                         "can follow the path; grey: no feasible ε (the table says which joint)"))
    parts.append(html_table(["path", "branch", "valid (%)", "invalid from t (s)", "invalid to t (s)", "samples",
                             "why (IK status at the last ε)"],
                            rows, f"{lwa.name}: both paths leave the feasible set on every branch; the trajectory "
                                  "marks those samples invalid (no angles) and resumes after the gap on the same branch"))
    progress("trajectory: animation")
    tr = T.track(base, P.eq43(), 0.02, "manipulability", TRACK_BRANCH)
    PT.animate(tr, Path(out) / "traj_eq43.gif", frames=frames)
    parts.append(image_html("traj_eq43.gif", f"The arm along eq. (43), manipulability policy, branch {br}: "
                                             f"{frames} frames, t and ε in the title"))
    progress("trajectory: timing")
    T.track(base, P.eq43(), 0.001, "manipulability")
    t0 = time.perf_counter()
    T.track(base, P.eq43(), 0.001, "manipulability")
    sec = time.perf_counter() - t0
    parts.append(f"<p>Tracking eq. (43) at dt = 1 ms (3001 samples) with the manipulability policy took "
                 f"{sec:.3f} s (target: under 1 s).</p>")
    return "Trajectory tracking with a chosen ε (paper §4, eqs. 43-47, Figs. 7-10)", "\n".join(parts)
