"""``redkin view``: the interactive redundancy explorer in the browser (docs/viewer.md)."""
from __future__ import annotations

import os

import click

from ..arm import powercube
from ..models import PRESET_LIMITS
from .common import CTX, main


def load_trajectory(arm, spec):
    """``--traj``: eq43 / eq44 (tracked with the default policy) or a q CSV (``Trajectory.from_csv``)."""
    from ..planning import Trajectory
    from ..planning import paths as P
    from ..planning import tracking as T
    if spec in ("eq43", "eq44"):
        return T.track(arm, getattr(P, spec)(), 0.01, "manipulability")
    if os.path.isdir(spec):
        raise click.UsageError(f"--traj must be eq43, eq44 or a CSV file of q; {spec!r} is a folder")
    if not os.path.isfile(spec):
        raise click.UsageError(f"--traj must be eq43, eq44 or a CSV file of q; no file {spec!r}")
    try:
        return Trajectory.from_csv(spec, arm)
    except UnicodeDecodeError:
        raise click.UsageError(f"--traj {spec!r} is not a text CSV file") from None


@main.command("view", context_settings=CTX)
@click.option("--limits", "limits", type=click.Choice(list(PRESET_LIMITS)), default="paper", show_default=True,
              help="Joint-limit preset of the PowerCube arm.")
@click.option("--traj", "traj", default=None,
              help="Play back a trajectory: a q CSV (redkin track --out writes q.csv), or eq43 / eq44 tracked "
                   "with the default policy.")
@click.option("--port", type=click.IntRange(1, 65535), default=8080, show_default=True, help="TCP port (must be free).")
@click.option("--host", default="127.0.0.1", show_default=True,
              help="Address to listen on; 0.0.0.0 opens the viewer to the network.")
def view_cmd(limits, traj, port, host):
    """Open the interactive redundancy explorer: drag the target, slide eps, watch the feasible set.

    Prints the address and serves until Ctrl-C. The page works offline (viser's
    client is in its wheel).
    """
    from ..viz.viewer import Viewer
    arm = powercube(limits)
    tr = None if traj is None else load_trajectory(arm, traj)
    v = Viewer(arm, traj=tr, host=host, port=port)
    try:
        click.echo(f"redkin view: {v.url} (Ctrl-C stops)")
        if host not in ("127.0.0.1", "localhost", "::1"):
            click.echo(f"redkin view: listening on {host}: reachable from other machines", err=True)
        v.wait()
    finally:
        v.stop()
