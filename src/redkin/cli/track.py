"""``redkin track``: track a path with a chosen eps policy (paper §4)."""
from __future__ import annotations

import contextlib
import math
import os
from pathlib import Path

import click
import numpy as np

from ..kinematics import inverse
from ..planning import paths as P
from .. import planning as T
from ..planning.registry import POLICIES, policy_from
from .common import (CTX, checkpoint, common_options, convention_option, emit, main, output_dir, parse_floats,
                     progress_bar)


#: The exit status of a run that wrote a trajectory violating a constraint it was asked to meet.
EXIT_VIOLATION = 3


@main.command("track", context_settings=CTX)
@click.argument("path")
@click.option("--policy", type=click.Choice(list(POLICIES)),
              default="manipulability", show_default=True, help="How eps is chosen (docs/trajectory.md).")
@click.option("--branch", default="%+d,%+d" % inverse.DEFAULT_BRANCH, show_default=True,
              help="IK branch BASE,ELBOW, each +1 or -1.")
@click.option("--dt", default="0.01", show_default=True, help="Sample step (s).")
@click.option("--eps", "eps", default=None,
              help="constant: the eps (else one seeded random draw); mid-range: the start value.")
@click.option("--seed", type=click.IntRange(min=0), default=None,
              help="Seed of the random draws (constant, random-per-sample), >= 0.")
@click.option("--eps-rate", "eps_rate", default=None,
              help="Bound on |d eps/dt| (rad/s, deg/s with --deg) of mid-range, manipulability and limits "
                   "[default: 1.0]; inf: the per-sample optimum of manipulability and limits.")
@click.option("--obstacles", "scene_file", default=None, metavar="SCENE.json",
              help="Obstacles (a scene file, SI units; docs/obstacles.md): clearance and repulsive avoid them; "
                   "every policy reports its clearance.")
@click.option("--margin", "margin", default=None,
              help="Clearance floor with --obstacles, in the --unit length unit [default: 0.02 m].")
@click.option("--retime", "retime", is_flag=True,
              help="Retime the tracked path: the fastest timing within the arm's speed, acceleration and torque "
                   "limits, from rest to rest (TOPP-RA; docs/trajectory.md).")
@click.option("--jerk", "jerk", default=None, metavar="J[,J...]",
              help="With --retime: a jerk limit, rad/s^3 (deg/s^3 with --deg), one value or one per joint; "
                   "the timing is then not time-optimal (docs/trajectory.md).")
@click.option("--no-self-collision", "no_self", is_flag=True,
              help="Do not keep the arm clear of itself and the floor, nor flag it (track's self_collision=False).")
@click.option("--out", "out", default=None, help="Folder for q.csv, the figures and the animation.")
@click.option("--no-animation", "no_anim", is_flag=True, help="Do not write the GIF.")
@convention_option("model")
@common_options
def track_cmd(path, policy, branch, dt, eps, seed, eps_rate, scene_file, margin, retime, jerk, no_self, out, no_anim,
              convention, units, arm, as_json):
    """Track PATH (eq43, eq44 or a CSV file t,x,y,z) with a chosen eps (paper §4, eqs. 43-47).

    --unit is the length unit of a CSV file, --deg the unit of --eps and --eps-rate;
    q.csv and the printed report are always SI (s, m, rad, rad/s).

    Exit status 3 (one line on stderr, the files kept for inspection): the trajectory
    violates a constraint it was asked to meet at some sample (joint limits, speed and
    acceleration limits, collision or the --margin with --obstacles, self-collision);
    q.csv has ok = 0 there and a flag column per kind (ok_limits, ok_speed, ...).
    """
    if path in ("eq43", "eq44"):
        pth = getattr(P, path)()
    else:
        if os.path.isdir(path):
            raise click.UsageError(f"PATH must be eq43, eq44 or a CSV file t,x,y,z; {path!r} is a folder")
        if not os.path.isfile(path):
            raise click.UsageError(f"PATH must be eq43, eq44 or a CSV file t,x,y,z; no file {path!r}")
        pth = P.from_csv(path, scale=units.length)
    parts = branch.replace(" ", "").split(",")
    try:
        br = inverse.parse_branch(tuple(int(v) for v in parts))
    except ValueError:
        raise click.UsageError(f"--branch must be BASE,ELBOW with each +1 or -1, got {branch!r}") from None
    (dt_v,) = parse_floats([dt], ["--dt"])
    # each option given goes to the policy's parameter of that meaning; --eps is mid-range's start
    given = {}
    if eps is not None:
        given["--eps"] = ("start" if policy == "mid-range" else "eps",
                          float(units.ang_in(parse_floats([eps], ["--eps"])[0])))
    if seed is not None:
        given["--seed"] = ("seed", seed)
    takes = POLICIES[policy].options()
    if eps_rate is not None or "eps_rate" in takes:
        rate = "1.0" if eps_rate is None else eps_rate          # the default is 1.0 in the angle unit
        given["--eps-rate"] = ("eps_rate", math.inf if rate.strip().lower() == "inf"
                               else float(units.ang_in(parse_floats([rate], ["--eps-rate"])[0])))
    for opt, (name, _) in given.items():
        if name not in takes:
            raise click.UsageError(f"{opt} does not apply to --policy {policy}")
    pol = policy_from(policy, **dict(given.values()))
    scene = margin_v = None
    if scene_file is not None:
        from ..obstacles import Scene
        scene = Scene.from_json(scene_file)
    elif policy in ("clearance", "repulsive"):
        raise click.UsageError(f"--policy {policy} needs --obstacles SCENE.json")
    if margin is not None:
        if scene is None:
            raise click.UsageError("--margin goes with --obstacles")
        margin_v = float(units.len_in(parse_floats([margin], ["--margin"])[0]))
    if jerk is not None:
        if not retime:
            raise click.UsageError("--jerk goes with --retime")
        jk = units.ang_in(parse_floats(jerk.split(","), ["--jerk"] * len(jerk.split(","))))
        nj = len(arm.links) + 1
        if jk.size not in (1, nj) or not np.all(jk > 0):
            raise click.UsageError(f"--jerk must be one positive value or {nj}, got {jerk!r}")
        retime = {"jerk": jk if jk.size > 1 else float(jk[0])}
    files = []
    with contextlib.ExitStack() as stack:
        od = output_dir(out) if out is not None else None
        d = stack.enter_context(od) if od is not None else None   # all files at once, or none
        bar, progress = progress_bar("track")
        stack.enter_context(bar)
        tr = T.track(arm, pth, dt_v, pol, br, progress=progress, obstacles=scene, margin=margin_v, retime=retime,
                     self_collision=not no_self)
        progress("report")
        rep = tr.report()
        from ..planning.violations import headline
        broken = headline(tr)
        rep["constraints"] = {"checked": list(tr.flags), "ok": not broken,
                              "samples_not_ok": int(np.count_nonzero(~tr.ok)),
                              "violations": [v.to_dict() for v in tr.violations()]}
        if od is not None:
            od.record["trajectory"] = {k: v for k, v in rep["constraints"].items() if k != "violations"}
            od.record["trajectory"]["violating_samples"] = {k: int(np.count_nonzero(~f)) for k, f in tr.flags.items()}
        if scene is not None:
            c = tr.clearance
            rep["clearance"] = {"min_m": float(np.nanmin(c)) if np.isfinite(c).any() else None,
                                "margin_m": float(tr.info.margin), "samples_colliding": int(np.sum(c < 0)),
                                "samples_within_margin": int(np.sum(c < tr.info.margin))}
        if d is not None:
            from ..viz import trajectory as PT
            from ..viz.arm import save_figure
            progress("writing files")
            tr.to_csv(d / "q.csv", convention=convention)
            save_figure(PT.plot_path_3d(tr), d / "path_3d.png")
            save_figure(PT.plot_joints(tr), d / "joints.png")
            names = ["q.csv", "path_3d.png", "joints.png"]
            if scene is not None:
                from ..viz import obstacles as VO
                save_figure(VO.plot_clearance([tr]), d / "clearance.png")
                save_figure(VO.plot_eps_map(arm, [tr], scene, tr.info.margin), d / "eps_map.png")
                names += ["clearance.png", "eps_map.png"]
            if not no_anim:
                progress("animation")
                PT.animate(tr, d / "animation.gif", frames=40)
                names.append("animation.gif")
            files = [str(Path(out) / name) for name in names]
        checkpoint()
    rep["files"] = files
    rep["units"] = {"length": "m", "angle": "rad"}
    text = tr.summary()
    if retime:
        rt = tr.params["retime"]
        text += (f"\nretimed: {rt['original_duration']:.3f} s -> {rt['duration']:.3f} s (x{rt['ratio']:.3f}), "
                 + ("the fastest within the speed, acceleration and torque limits, from rest to rest" if jerk is None
                    else f"within the speed, acceleration, torque and jerk limits, from rest to rest (not time-optimal "
                         f"in jerk: x{rt['duration'] / rt['jerk_free_duration']:.3f} the jerk-free "
                         f"{rt['jerk_free_duration']:.3f} s)"))
    if scene is not None:
        cl = rep["clearance"]
        text += (f"\nclearance: min {fmt_len(cl['min_m'])} m, margin {cl['margin_m']:g} m, "
                 f"{cl['samples_colliding']} samples colliding, {cl['samples_within_margin']} within the margin")
    gone = tr.info.emptied or {}
    if gone:
        rep["constraints"]["emptied"] = {k: len(v) for k, v in gone.items()}
        text += "\n" + emptied_line(tr.t, gone)
    if broken:
        text += f"\nconstraints: {broken}"
        for v in tr.violations()[:12]:
            text += f"\n  {v}"
    emit(rep, as_json, text + "".join(f"\nwrote {f}" for f in files))
    if broken:
        kept = f"; files kept in {out}" if out is not None else ""
        click.echo(f"redkin: track: {broken}: ok = 0 there{kept}", err=True)
        return EXIT_VIOLATION


def emptied_line(t, gone):
    """One line: where a constraint left no eps (kind, samples, the first time span), the set before it kept."""
    from .._numeric import runs
    parts = []
    for kind, idx in gone.items():
        mask = np.zeros(t.size, bool)
        mask[idx] = True
        spans = runs(mask)
        a, b = spans[0]
        more = f" +{len(spans) - 1} spans" if len(spans) > 1 else ""
        parts.append(f"{kind} {len(idx)} (t {t[a]:.3g}-{t[b - 1]:.3g} s{more})")
    return ("no eps meets every constraint at some samples, by the constraint that emptied the set: "
            + ", ".join(parts) + " (limits, eps_range: no eps; others: chosen without that constraint, flagged)")


def fmt_len(v):
    return "n/a" if v is None else f"{v:.4f}"


