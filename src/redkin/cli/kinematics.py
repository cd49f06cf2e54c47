"""``redkin fk``, ``redkin ik`` and ``redkin range``: the kinematics and the exact feasible eps sets of one target."""
from __future__ import annotations

from pathlib import Path

import click
import numpy as np

from .. import redundancy
from ..kinematics import forward, inverse
from .common import CTX, angle_option, checkpoint, common_options, emit, fmt_num, fmt_vec, main, parse_floats


def _invalid_detail(arm, p, e, base, elbow, q1_hint, units):
    """An invalid branch's :func:`redkin.kinematics.shortfall`, JSON-ready in the output units.

    ``raw_q`` (the angles before the limits; None out of reach), ``out_of_limits``
    ({joint: excess} of the joints outside their limits) and ``reach_excess``.
    """
    s = inverse.shortfall(arm, p, e, base, elbow, q1_hint)
    return {"raw_q": None if s.q is None else units.ang_out(s.q).tolist(),
            "out_of_limits": {f"q{j + 1}": float(units.ang_out(d)) for j, d in enumerate(s.limit_excess) if d > 0},
            "reach_excess": None if s.reach_excess is None else float(units.len_out(s.reach_excess))}


@main.command(context_settings=CTX)
@click.argument("q", nargs=4)
@common_options
def fk(q, units, arm, as_json):
    """Forward kinematics of joint angles Q1 Q2 Q3 Q4 (eqs. 11-12)."""
    q = units.ang_in(parse_floats(q, ("Q1", "Q2", "Q3", "Q4")))
    T = forward.fk(arm, q)
    pts = forward.joint_positions(arm, q)
    if not (np.all(np.isfinite(T)) and np.all(np.isfinite(pts)) and np.isfinite(q[1:].sum())):
        raise click.UsageError("Q1..Q4 are too large: the forward kinematics is not finite (the angle sums "
                               "overflow); give angles of a meaningful size")
    obj = {
        "q": units.ang_out(q).tolist(),
        "position": units.len_out(T[:3, 3]).tolist(),
        "rotation": T[:3, :3].tolist(),
        "eps": float(units.ang_out(inverse.wrap(q[1:].sum()))),
        "joint_positions": {k: units.len_out(p).tolist() for k, p in zip("OABCD", pts)},
        "manipulability": float(forward.manipulability(arm, q)) / units.length ** 3,
        "units": units.as_dict(),
    }
    text = "\n".join([f"position D = {fmt_vec(obj['position'])} {units.unit}",
                      f"eps = q2+q3+q4 = {fmt_num(obj['eps'])} {units.as_dict()['angle']}",
                      "points: " + ", ".join(f"{k}={fmt_vec(v, 4)}" for k, v in obj["joint_positions"].items()),
                      f"manipulability (eq. 45) = {fmt_num(obj['manipulability'])} {units.unit}^3",
                      "rotation =\n" + np.array2string(T[:3, :3], precision=6, suppress_small=True)])
    emit(obj, as_json, text)


@main.command(context_settings=CTX)
@click.argument("xyz", nargs=3)
@click.option("--eps", "eps", required=True, help="Redundant angle eps = q2+q3+q4.")
@click.option("--q1", "q1_hint", default=None, help="q1 to use if the target is on the base axis.")
@common_options
def ik(xyz, eps, q1_hint, units, arm, as_json):
    """Inverse kinematics of a target X Y Z at --eps: every branch, with validity and reason."""
    p = units.len_in(parse_floats(xyz, ("X", "Y", "Z")))
    (e,) = parse_floats([eps], ["--eps"])
    e = float(units.ang_in(e))
    hint = angle_option(q1_hint, units)
    sols = inverse.ik_all(arm, p, e, q1_hint=hint)
    ang, ln = units.as_dict()["angle"], units.unit
    branches = []
    for k, (b, el) in enumerate(sols.branches):
        ok = bool(sols.ok[k])
        br = {"base": b, "elbow": el, "ok": ok, "status": int(sols.status[k]),
              "reason": inverse.describe(sols.status[k]),
              "q": units.ang_out(sols.q[k]).tolist() if ok else None}
        br.update(_invalid_detail(arm, p, e, b, el, hint, units) if not ok else
                  {"raw_q": None, "out_of_limits": {}, "reach_excess": None})
        branches.append(br)
    obj = {"target": units.len_out(p).tolist(), "eps": float(units.ang_out(e)), "branches": branches,
           "units": units.as_dict()}
    lines = [f"target {fmt_vec(obj['target'])} {ln}, eps = {fmt_num(obj['eps'])} {ang}"]
    lim = units.ang_out(arm.limits)
    for br in branches:
        head = f"  ({br['base']:+d}, {br['elbow']:+d}): "
        if br["ok"]:
            lines.append(head + f"valid   q = {fmt_vec(br['q'])} {ang}  ({br['reason']})")
        elif br["raw_q"] is None:
            by = "" if br["reach_excess"] is None else f" by {fmt_num(br['reach_excess'], 4)} {ln}"
            lines.append(head + f"invalid q = -  ({br['reason']}{by})")
        else:
            why = []
            for name, d in br["out_of_limits"].items():
                j = int(name[1]) - 1
                v = br["raw_q"][j]
                side = "below" if abs(v - lim[j, 0]) <= abs(v - lim[j, 1]) else "above"
                edge = lim[j, 0] if side == "below" else lim[j, 1]
                why.append(f"{name} = {fmt_num(v)} is {fmt_num(d, 4)} {ang} {side} its limit {fmt_num(edge)}")
            lines.append(head + f"invalid q = {fmt_vec(br['raw_q'])} {ang} before the limits: " + "; ".join(why))
    emit(obj, as_json, "\n".join(lines))


@main.command("range", context_settings=CTX)
@click.argument("xyz", nargs=3)
@click.option("--q1", "q1_hint", default=None, help="q1 to use if the target is on the base axis.")
@click.option("--plot", "plot_file", default=None, metavar="FILE.png", help="Also draw the sets into FILE.png.")
@click.option("--obstacles", "scene_file", default=None, metavar="SCENE.json",
              help="Also the collision-free sets among these obstacles (a scene file, SI units; docs/obstacles.md).")
@click.option("--margin", "margin", default="0", show_default=True,
              help="With --obstacles: the clearance floor, in the --unit length unit.")
@common_options
def range_(xyz, q1_hint, plot_file, scene_file, margin, units, arm, as_json):
    """Exact feasible set of eps for a target X Y Z, per IK branch, and its measure (paper §3).

    Intervals are closed, [lo, hi] with lo in (-180, 180] deg (-pi, pi] rad and
    hi <= lo + 360 deg; one through +-180 deg has hi > 180; the full circle is
    [180, 540] deg. An unreachable target gives empty sets (exit status 0).
    """
    p = units.len_in(parse_floats(xyz, ("X", "Y", "Z")))
    if plot_file is not None and Path(plot_file).suffix.lower() not in (".png", ".pdf", ".svg"):
        raise click.UsageError(f"--plot must name a .png, .pdf or .svg file, got {plot_file!r}")
    rr = redundancy.redundant_range(arm, p, q1_hint=angle_option(q1_hint, units))
    free = None
    if scene_file is not None:
        from ..obstacles import Scene
        from ..obstacles.freeset import free_range
        (m_v,) = parse_floats([margin], ["--margin"])
        m_v = float(units.len_in(m_v))
        free = free_range(arm, p, Scene.from_json(scene_file), m_v, q1_hint=angle_option(q1_hint, units))
    ang = units.as_dict()["angle"]
    branches = [{"base": b, "elbow": e, "intervals": [units.ang_out(iv).tolist() for iv in rr.intervals(k)],
                 "measure": float(units.ang_out(mu)), "full": rr.intervals(k) == [redundancy.FULL_CIRCLE]}
                for k, ((b, e), mu) in enumerate(zip(rr.branches, rr.measure()))]
    obj = {"target": units.len_out(p).tolist(), "arm": arm.name, "branches": branches, "empty": rr.empty,
           "units": units.as_dict()}
    if free is not None:
        obj["obstacles"] = {"scene": scene_file, "margin": float(units.len_out(m_v)),
                            "branches": [{"base": b, "elbow": e,
                                          "intervals": [units.ang_out(iv).tolist() for iv in free.intervals(k)],
                                          "measure": float(units.ang_out(mu))}
                                         for k, ((b, e), mu) in enumerate(zip(free.branches, free.measure()))]}
    if plot_file is not None:
        from ..viz.arm import save_figure
        from ..viz.redundancy import range_plot
        if free is not None:
            from ..viz.obstacles import plot_free_range
            fig = plot_free_range(rr, free, m_v)
        else:
            fig = range_plot(arm, p)
        checkpoint()
        save_figure(fig, plot_file)
        obj["plot"] = plot_file
    lines = [f"target {fmt_vec(obj['target'])} {units.unit}, {arm.name}: feasible eps per branch ({ang})"]
    for br in branches:
        ivs = ("all (full circle)" if br["full"] else
               ", ".join(f"[{fmt_num(lo)}, {fmt_num(hi)}]" for lo, hi in br["intervals"]) or "none")
        lines.append(f"  ({br['base']:+d}, {br['elbow']:+d}): {ivs}  measure {fmt_num(br['measure'])} {ang}")
    if free is not None:
        lines.append(f"collision-free eps per branch ({ang}), margin {fmt_num(obj['obstacles']['margin'])} "
                     f"{units.unit}, obstacles {scene_file}:")
        for br in obj["obstacles"]["branches"]:
            ivs = ", ".join(f"[{fmt_num(lo)}, {fmt_num(hi)}]" for lo, hi in br["intervals"]) or "none"
            lines.append(f"  ({br['base']:+d}, {br['elbow']:+d}): {ivs}  measure {fmt_num(br['measure'])} {ang}")
    if p[0] == 0 and p[1] == 0:
        lines.append("note: target on the base axis: q1 is free, taken from --q1 (default 0); base -1 uses q1 + pi")
    if plot_file:
        lines.append(f"plot: {plot_file}")
    emit(obj, as_json, "\n".join(lines))


