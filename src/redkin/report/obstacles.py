"""Report section: obstacle avoidance in the redundant space (the paper's closing section; docs/obstacles.md)."""
from __future__ import annotations

import html
import math
import time

import numpy as np

from ..analysis.scenes import scene_near_path
from ..kinematics.inverse import DEFAULT_BRANCH
from ..obstacles import Plane, Scene, Sphere
from ..obstacles.freeset import GRID_STEP, RESOLUTION
from ..planning import paths as P
from .. import planning as T
from ..planning.avoidance import free_along, free_path_exists
from ..planning.feasible import FeasibleSets, feasible_sets
from ..viz import obstacles as VO
from ..viz.redundancy import branch_text
from .html import figure_html, html_table

__all__ = ["obstacles_section", "DEMO_SCENE", "DEMO_MARGIN"]

#: The report's scene: the floor z = 0 and a ball of radius 6 cm beside the eq. (43) path.
DEMO_SCENE = Scene([Plane((0, 0, 1), 0.0), Sphere((0.0, 0.3, 0.2), 0.06)])
#: Its clearance margin (m).
DEMO_MARGIN = 0.02
_CM = 100.0


def _best_constant(arm, path, dt):
    """The constant eps among -90, -75, ..., 90 deg feasible throughout with the largest mean manipulability."""
    best = None
    for d in range(-90, 91, 15):
        tr = T.track(arm, path, dt, "constant", DEFAULT_BRANCH, eps=math.radians(d))
        if tr.valid.all() and (best is None or np.mean(tr.manipulability) > best[0]):
            best = (float(np.mean(tr.manipulability)), d)
    return 0.0 if best is None else math.radians(best[1])


def _row(arm, tr, name):
    c = tr.clearance
    err = np.linalg.norm(arm.position(tr.q[tr.valid]) - tr.p[tr.valid], axis=1) if tr.valid.any() else np.array([np.nan])
    margin = DEMO_MARGIN if tr.info.margin is None else tr.info.margin
    return [name, f"{100 * tr.valid.mean():.1f}", f"{_CM * np.nanmin(c):.2f}", f"{_CM * np.nanmean(c):.2f}",
            str(int(np.sum(c < 0))), str(int(np.sum(c < margin))), f"{err.max():.1e}"]


def obstacles_section(arm, out, progress, dt=0.02, scenes=6):
    """The arm among obstacles for constant eps, repulsive and clearance; clearance(t); the eps-t map; a scene study.

    ``dt``: sample step (s) of the demo; ``scenes``: seeded random scenes of the small study (dt 0.05 s).
    """
    path = P.eq43()
    br = branch_text(DEFAULT_BRANCH)
    progress("obstacles: demo")
    e_best = _best_constant(arm, path, dt)
    t0 = time.perf_counter()
    trs = [T.track(arm, path, dt, "constant", DEFAULT_BRANCH, eps=e_best, obstacles=DEMO_SCENE, margin=DEMO_MARGIN),
           T.track(arm, path, dt, "repulsive", DEFAULT_BRANCH, obstacles=DEMO_SCENE, margin=DEMO_MARGIN)]
    t1 = time.perf_counter()
    trs.append(T.track(arm, path, dt, "clearance", DEFAULT_BRANCH, obstacles=DEMO_SCENE, margin=DEMO_MARGIN))
    t2 = time.perf_counter()
    names = [f"constant ε = {math.degrees(e_best):.0f}° (best mean manipulability of −90°…90° by 15°)",
             "repulsive (Khatib / Maciejewski-Klein baseline)", "clearance (exact free sets + DP)"]
    scene_txt = "; ".join(html.escape(repr(s)) for s in DEMO_SCENE)
    parts = [
        "<p>The paper's closing section proposes to use the redundant space “to avoid the obstacle without "
        "affecting the terminal motion” with a virtual repulsive force on the links. redkin does it two ways "
        "(docs/obstacles.md). The links are capsules of radii "
        f"{', '.join(f'{_CM * r:g}' for r in arm.link_radii)} cm (column, l2, l3, l4: PowerCube module sizes). "
        "<b>clearance</b>: at every sample the exact collision-free ε set (the §3 feasible set minus where a link "
        f"comes within the margin of an obstacle; cells of {math.degrees(GRID_STEP):g}° refined by a Lipschitz "
        "certificate, so that no free or colliding interval wider than "
        f"{RESOLUTION:g} rad is missed, ends by root finding), then the rate-bounded DP maximising the smallest "
        "clearance. <b>repulsive</b>: resolved-rate control q̇ = J⁺(ṗ + Ke) + (I − J⁺J)q̇₀ with Khatib's "
        "repulsive potential on the links' closest points, started at the clearest ε; it integrates q and "
        "drifts off the path. <b>constant</b>: the paper's ε held fixed. "
        f"Scene: {scene_txt}; margin {_CM * DEMO_MARGIN:g} cm; eq. (43), branch {br}, dt = {dt:g} s. "
        "The end point's own path is not checked against the obstacles (it is the task).</p>"]
    parts.append(figure_html(VO.plot_avoidance_3d(trs), out, "obstacles_3d.png",
                             "The arm at 5 instants among the obstacles (the floor and the ball, red) for the three "
                             "policies; a link within the margin of an obstacle is drawn red."))
    parts.append(figure_html(VO.plot_clearance(trs, DEMO_MARGIN), out, "obstacles_clearance.png",
                             "Smallest link-obstacle clearance along the path; dashed: the margin, solid: contact."))
    progress("obstacles: eps-t map")
    parts.append(figure_html(VO.plot_eps_map(arm, trs, DEMO_SCENE, DEMO_MARGIN), out, "obstacles_eps_map.png",
                             f"The ε–t map of eq. (43), branch {br}: where ε is infeasible (grey), feasible but "
                             "within the margin of an obstacle (red), collision-free (white), from the exact sets "
                             "of every sample; each policy's ε(t) on it. The constant ε runs through the red band; "
                             "the clearance policy stays in the white."))
    header = ["policy", "valid (%)", "min clearance (cm)", "mean clearance (cm)", "samples colliding",
              "samples within margin", "max path error (m)"]
    rows = [_row(arm, tr, n) for tr, n in zip(trs, names)]
    parts.append(html_table(header, rows, f"The demo scene, dt = {dt:g} s: clearance and path error per policy "
                                          f"(repulsive: drift of its integrated q, "
                                          f"{trs[1].info.values['drift_max']:.1e} m at most). Time: repulsive "
                                          f"{t1 - t0:.2f} s (with constant), clearance {t2 - t1:.2f} s."))
    # a small seeded study (benchmarks/bench_obstacles.py runs 200 scenes)
    progress("obstacles: random scenes")
    dts = 0.05
    t = path.times(dts)
    Pp = path(t)
    fs = feasible_sets(arm, Pp, DEFAULT_BRANCH)
    stats = {k: [] for k in ("constant", "repulsive", "clearance")}
    fails = []
    exists_n = 0
    for seed in range(scenes):
        scene = scene_near_path(arm, path, np.random.default_rng(seed))
        free, empty = free_along(arm, Pp, scene, DEMO_MARGIN, t, DEFAULT_BRANCH, fs)
        keep = ~empty                          # eq. (43)'s ends fold the arm onto itself for every eps (E44)
        exists = free_path_exists(FeasibleSets(free.intervals[keep], free.counts[keep]))
        exists_n += exists
        for pol, kw in (("constant", {"eps": e_best}), ("repulsive", {}), ("clearance", {})):
            tr = T.track(arm, path, dts, pol, DEFAULT_BRANCH, obstacles=scene, margin=DEMO_MARGIN, **kw)
            stats[pol].append(float(np.nanmin(tr.clearance)))
            if pol == "repulsive" and stats[pol][-1] < DEMO_MARGIN:
                fails.append(f"seed {seed} ({_CM * stats[pol][-1]:.1f} cm)")
    rows = [[pol, f"{100 * np.mean(np.array(v) >= 0):.0f}", f"{100 * np.mean(np.array(v) >= DEMO_MARGIN):.0f}",
             f"{_CM * np.mean(v):.2f}", f"{_CM * np.min(v):.2f}"] for pol, v in stats.items()]
    parts.append(html_table(["policy", "scenes without collision (%)", "scenes never within margin (%)",
                             "mean of min clearance (cm)", "worst min clearance (cm)"], rows,
                            f"{scenes} seeded random scenes (1-3 balls near the swept links, "
                            "analysis.scenes.scene_near_path, seeds 0.."
                            f"{scenes - 1}), dt = {dts} s, self-collision on; a continuous ε collision-free over "
                            f"every sample where some ε is exists in {exists_n} of them. "
                            "Repulsive below the margin: " + (", ".join(fails) if fails else "none") +
                            ". benchmarks/bench_obstacles.py runs 200."))
    parts.append(_self_collision_html(arm))
    return "Obstacle avoidance in the redundant space (paper §5)", "\n".join(parts)


def _spans(t, idx):
    """``n (t a–b s, c–d s)`` for the sample indices ``idx``: how many, and their runs in time."""
    from .._numeric import runs
    mask = np.zeros(t.size, dtype=bool)
    mask[list(idx)] = True
    spans = ", ".join(f"{t[a]:.2f}–{t[b - 1]:.2f} s" for a, b in runs(mask))
    return f"{len(idx)} (t {spans})" if len(idx) else "0"


def _self_collision_html(arm, dt=0.01):
    """Eq. (43) and (44) with the default policy, without and with the self-collision cut: where the arm hits itself."""
    from ..obstacles import SELF_NAMES, self_clearances
    rows = []
    for name in ("eq43", "eq44"):
        path = getattr(P, name)()
        for sc in (False, True):
            tr = T.track(arm, path, dt, "manipulability", DEFAULT_BRANCH, self_collision=sc)
            c = self_clearances(arm, tr.q)
            hit = (c < 0) & tr.valid[:, None]
            worst = {n: int(k) for n, k in zip(SELF_NAMES, hit.sum(axis=0)) if k}
            none = tr.params.get("self_collision", {}).get("unavoidable", [])
            rows.append([name, "on" if sc else "off", f"{int(hit.any(axis=1).sum())} of {tr.t.size}",
                         html.escape("; ".join(f"{n}: {k}" for n, k in worst.items()) or "none"),
                         f"{_CM * float(np.nanmin(c.min(axis=1))):.2f}",
                         "-" if not sc else _spans(tr.t, none)])
    return html_table(["path", "self-collision cut", "samples self-colliding", "pairs (samples)",
                       "smallest self-clearance (cm)", "samples where no ε avoids it"], rows,
                      f"Self-collision (errata E44): the default manipulability policy at dt = {dt} s, with and "
                      "without the exact self-collision-free cut (track(..., self_collision=...)); links against "
                      "the column, non-adjacent links, and every link but the column against the floor z = 0. "
                      "Where no ε avoids it, the samples carry ok = 0 in q.csv.")
