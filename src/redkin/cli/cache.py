"""``redkin compile``: compile and cache the Numba kernels now, so that no later run waits for them.

Numba compiles a kernel on its first call and caches the machine code next to the source
(``__pycache__``). Every process that finds no cache compiles for itself: the first
``redkin`` command, each Dask worker, each CLI subprocess. ``make`` runs this command once
after installing, so they all start from the cache. It compiles every kernel declared with
:func:`redkin._backend.kernel` for its one signature (:data:`redkin._backend.KERNELS`), then
calls the compiled paths through the public API on small inputs (one target, a batch large
enough for the parallel kernels), which compiles any other kernel, and prints the time each
step took. With ``REDKIN_NO_NUMBA=1`` there is nothing to compile.
"""
from __future__ import annotations

import time

import click
import numpy as np

from .._backend import COMPILED
from .common import CTX, main


def declared_kernels():
    """(name, dispatcher, signature) of every kernel declared with :func:`redkin._backend.kernel`."""
    from .._backend import KERNELS, candidates, distance, ik, nearest, nlink, rnea  # noqa: F401  (importing declares them)
    return list(KERNELS)


def warm_calls():
    """(name, call) of every compiled path: IK, feasible sets, n links, dynamics, obstacles, tracking."""
    from .. import obstacles
    from ..arm import Arm, powercube
    from ..planning import paths
    from ..redundancy import redundancy_map
    arm = powercube("lwa")
    rng = np.random.default_rng(0)
    P = rng.uniform(-0.5, 0.5, (5000, 3)) + [0.0, 0.0, 0.3]
    q = rng.uniform(-1.0, 1.0, (5000, 4))
    five = Arm(0.30, (0.30, 0.25, 0.20, 0.15))
    scene = obstacles.Scene([obstacles.Sphere((0.3, 0.0, 0.5), 0.05), obstacles.Plane((0, 0, 1), 0.0)])
    p = [0.45, 0.0, 0.35]
    return [
        ("ik, one target", lambda: arm.ik_all(p, -1.0)),
        ("ik, batch", lambda: arm.ik_all(P, np.zeros(len(P)))),
        ("feasible eps sets, one target", lambda: arm.redundant_range(p)),
        ("feasible eps sets, batch", lambda: redundancy_map(arm, P)),
        ("joint ranges", lambda: arm.joint_ranges(p, (-1.0, 0.0))),
        ("n-link ik, one target", lambda: five.ik_all([0.5, 0.1, 0.4], phi=(-0.5, 0.3))),
        ("n-link ik, batch", lambda: five.ik_all(P, phi=np.zeros((len(P), 2)))),
        ("inverse dynamics", lambda: arm.inverse_dynamics(q, q, q)),
        ("clearance", lambda: arm.clearance(q, scene)),
        ("collision-free eps sets", lambda: arm.redundant_range(p, obstacles=scene, margin=0.02)),
        ("track", lambda: arm.track(paths.eq43(), 0.05, "manipulability")),
    ]


@main.command("compile", context_settings=CTX)
@click.option("--quiet", is_flag=True, help="Print nothing.")
def compile_cmd(quiet):
    """Compile and cache the Numba kernels now (make does this after installing)."""
    if not COMPILED:
        if not quiet:
            click.echo("numba is not in use (REDKIN_NO_NUMBA or not installed): nothing to compile")
        return
    t_all = time.perf_counter()
    for name, dispatcher, sig in declared_kernels():
        t0 = time.perf_counter()
        if sig not in dispatcher.overloads:   # (in a process that has called it already, it is there)
            dispatcher.compile(sig)
        dispatcher.disable_compile()
        if not quiet:
            click.echo(f"{name:32s} {time.perf_counter() - t0:6.1f} s")
    for name, call in warm_calls():
        t0 = time.perf_counter()
        call()
        if not quiet:
            click.echo(f"{name:32s} {time.perf_counter() - t0:6.1f} s")
    if not quiet:
        click.echo(f"{'all (cached for later runs)':32s} {time.perf_counter() - t_all:6.1f} s")
