"""``redkin view``: the interactive redundancy explorer in the browser (docs/viewer.md)."""
from __future__ import annotations

import os

import click
import numpy as np

from ..arm import powercube
from ..models import PRESET_LIMITS
from .common import CTX, convention_option, describe_loaded, load_urdf_arm, main, parse_floats


def load_scene(path):
    """``--scene``: a scene file (:meth:`redkin.Scene.from_json`); a usage error (exit 2, one line) if bad."""
    from ..obstacles import Scene
    if os.path.isdir(path):
        raise click.UsageError(f"--scene must be a scene JSON file; {path!r} is a folder")
    try:
        return Scene.from_json(os.fspath(path))
    except UnicodeDecodeError:
        raise click.UsageError(f"--scene {path!r} is not a text JSON file") from None
    except ValueError as e:
        raise click.UsageError(f"--scene: {e}") from None


def load_arm(limits, urdf_file, base, tip, lock, tol=None):
    """The PowerCube with ``--limits``, or the arm of ``--urdf`` (n planar links: n - 2 phi sliders; 3: eps)."""
    if urdf_file is None:
        if base or tip or lock or tol is not None:
            raise click.UsageError("--base, --tip, --lock and --tol need --urdf")
        return powercube(limits or "paper")
    if limits is not None:
        raise click.UsageError("--limits is for the PowerCube; a --urdf arm has the URDF's joint limits")
    try:
        return load_urdf_arm(urdf_file, base, tip, lock, tol)
    except UnicodeDecodeError:
        raise click.UsageError(f"--urdf {urdf_file!r} is not a text URDF file") from None


def load_trajectory(arm, spec, convention=None):
    """``--traj``: eq43 / eq44 (tracked with the default policy) or a q CSV (``Trajectory.from_csv``, in the
    ``--convention`` given, default the one its header has) of this arm's 1 + n joints (any n)."""
    from ..planning import Trajectory
    from ..planning import paths as P
    from .. import planning as T
    if spec in ("eq43", "eq44"):
        return T.track(arm, getattr(P, spec)(), 0.01, "manipulability")
    if os.path.isdir(spec):
        raise click.UsageError(f"--traj must be eq43, eq44 or a CSV file of q; {spec!r} is a folder")
    if not os.path.isfile(spec):
        raise click.UsageError(f"--traj must be eq43, eq44 or a CSV file of q; no file {spec!r}")
    try:
        tr = Trajectory.from_csv(spec, arm, convention=convention)
        joints = _joint_columns(spec)
    except UnicodeDecodeError:
        raise click.UsageError(f"--traj {spec!r} is not a text CSV file") from None
    nj = arm.n_links + 1
    if joints and joints != nj:                              # from_csv reads q1..q{nj} and would drop the rest
        raise click.UsageError(f"--traj {spec}: a trajectory of {joints} joints (q1..q{joints}); this arm has "
                               f"{nj} (q1..q{nj})")
    bad = ~np.isfinite(tr.q)                                 # what play refuses, the viewer refuses too
    if bad.any() or not np.isfinite(tr.t).all():
        i = int(np.flatnonzero(bad.any(axis=1) | ~np.isfinite(tr.t))[0])
        what = "t" if not np.isfinite(tr.t[i]) else f"q{int(np.flatnonzero(bad[i])[0]) + 1}"
        value = tr.t[i] if what == "t" else tr.q[i, int(what[1:]) - 1]
        raise click.UsageError(f"--traj {spec}: sample {i} (t = {tr.t[i]:g} s): {what} is {value:g}")
    return tr


def _joint_columns(path):
    """The number of model-convention joint columns (q1, q2, ...) in the CSV header of ``path`` (0: none)."""
    import csv
    import re
    with open(path, newline="", encoding="utf-8-sig") as fh:
        for row in csv.reader(fh):
            if row and any(c.strip() for c in row) and not row[0].lstrip().startswith("#"):
                ks = [int(m.group(1)) for c in row if (m := re.fullmatch(r"\s*q(\d+)\s*(\[.*\])?\s*", c))]
                return max(ks, default=0)
    return 0


@main.command("view", context_settings=CTX)
@click.option("--limits", "limits", type=click.Choice(list(PRESET_LIMITS)), default=None,
              help="Joint-limit preset of the PowerCube arm (default: paper).")
@click.option("--urdf", "urdf_file", default=None, metavar="ROBOT.urdf",
              help="Show the arm of a URDF (yaw + 2..11 parallel-axis links; redkin.from_urdf) instead of the PowerCube.")
@click.option("--base", "base", default=None, help="With --urdf: the chain's base link (default: the root).")
@click.option("--tip", "tip", default=None, help="With --urdf: the chain's tip link (default: the only leaf).")
@click.option("--lock", "lock", multiple=True, metavar="NAME=VALUE",
              help="With --urdf: hold joint NAME fixed at VALUE (rad); repeat for several joints.")
@click.option("--tol", "tol", default=None,
              help="With --urdf: accept the structure within TOL (rad and m; CAD rounding); the model's FK error "
                   "is printed.")
@click.option("--scene", "scene_file", default=None, metavar="SCENE.json",
              help="Obstacles to draw and avoid (a scene file, SI units; docs/obstacles.md).")
@click.option("--margin", "margin", default="0", show_default=True,
              help="With --scene: the clearance floor of the collision-free eps (m).")
@click.option("--traj", "traj", default=None,
              help="Play back a trajectory: a q CSV (redkin track --out writes q.csv), or eq43 / eq44 tracked "
                   "with the default policy.")
@convention_option(None)
@click.option("--port", type=click.IntRange(1, 65535), default=8080, show_default=True, help="TCP port (must be free).")
@click.option("--host", default="127.0.0.1", show_default=True,
              help="Address to listen on; 0.0.0.0 opens the viewer to the network.")
def view_cmd(limits, urdf_file, base, tip, lock, tol, scene_file, margin, traj, convention, port, host):
    """Open the interactive redundancy explorer: drag the target, slide eps, watch the feasible set.

    Prints the address and serves until Ctrl-C. The page works offline (viser's
    client is in its wheel).
    """
    from ..viz.explorer import check_scene
    from ..viz.viewer import Viewer
    arm = load_arm(limits, urdf_file, base, tip, lock, tol)
    (m,) = parse_floats([margin], ["--margin"])
    if m < 0:
        raise click.UsageError(f"--margin must be >= 0 (m), got {margin}")
    if scene_file is None and m:
        raise click.UsageError("--margin needs --scene")
    try:
        check_scene(arm, scene_file)                          # before reading the file: the arm may take none
    except ValueError as e:
        raise click.UsageError(f"--{e}") from None
    scene = None if scene_file is None else load_scene(scene_file)
    if convention is not None and (traj is None or traj in ("eq43", "eq44")):
        raise click.UsageError("--convention is for a --traj CSV file")
    tr = None if traj is None else load_trajectory(arm, traj, convention)
    v = Viewer(arm, traj=tr, host=host, port=port, scene=scene, margin=m)
    if urdf_file is not None:
        click.echo(describe_loaded(arm, urdf_file))
    try:
        click.echo(f"redkin view: {v.url} (Ctrl-C stops)")
        if host not in ("127.0.0.1", "localhost", "::1"):
            click.echo(f"redkin view: listening on {host}: reachable from other machines", err=True)
        v.wait()
    finally:
        v.stop()
