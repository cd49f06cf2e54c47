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

import os
import sys
import time
import types

import click
import numpy as np

from .._backend import COMPILED
from .common import CTX, main


def declared_kernels():
    """(name, dispatcher, signature) of every kernel declared with :func:`redkin._backend.kernel`."""
    from .._backend import KERNELS, candidates, distance, ik, nearest, nlink, nlink_distance, rnea  # noqa: F401  (importing declares them)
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


def compile_some(names):
    """Compile (or load from the cache) the declared kernels ``names`` in this process, in order: a list of
    (name, wall s, CPU s, error), up to the first error.

    The unit of work of ``redkin compile --jobs``: each worker process compiles whole kernels into
    Numba's shared on-disk cache; ``error`` is None, or the exception's type and message.
    """
    declared = {name: (dispatcher, sig) for name, dispatcher, sig in declared_kernels()}
    done = []
    for name in names:
        t0, c0 = time.perf_counter(), time.process_time()
        error = None
        try:
            if name not in declared:
                error = "no such kernel"
            elif declared[name][1] not in declared[name][0].overloads:   # (if compiled, compiling is off)
                declared[name][0].compile(declared[name][1])
        except Exception as exc:   # any failure of Numba or LLVM: reported as one line by the parent
            error = f"{type(exc).__name__}: {exc}"
        done.append((name, time.perf_counter() - t0, time.process_time() - c0, error))
        if error is not None:
            break
    return done


def build_order(kernels):
    """The names of ``kernels`` in groups for the workers, each group compiled by one worker in order, so that a
    callee several kernels share is compiled once and then found in memory or in the cache: one group per module
    for the serial builds (its kernels share the module's callees), then one per parallel build (its callees are
    the serial build's). Among the serial groups, the modules whose functions other kernel modules call (the IK
    kernel's) come first, then those that call no other kernel module, then the ones that do."""
    modules = {sys.modules[d.py_func.__module__] for _, d, _ in kernels}

    def calls(m):                        # the other kernel modules that module m refers to
        return {v for v in vars(m).values() if isinstance(v, types.ModuleType) and v in modules and v is not m}

    called = set().union(*(calls(m) for m in modules))
    serial, parallel = {}, []
    for name, d, _ in kernels:
        if d.targetoptions.get("parallel"):
            parallel.append([name])
        else:
            serial.setdefault(sys.modules[d.py_func.__module__], []).append(name)
    rank = {m: 0 if m in called else (1 if not calls(m) else 2) for m in serial}
    return [serial[m] for m in sorted(serial, key=rank.get)] + parallel


def compile_in_workers(groups, jobs, report):
    """Compile the kernels of ``groups`` (lists of names, as :func:`build_order` gives them) in ``jobs`` spawned
    worker processes, each group as a worker frees; call ``report(name, wall, cpu)`` for each kernel.
    A failure raises click.ClickException (the CLI: one line, exit status 2)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool
    try:
        with ProcessPoolExecutor(min(jobs, len(groups)), mp_context=multiprocessing.get_context("spawn")) as pool:
            futures = [pool.submit(compile_some, names) for names in groups]
            for fut in as_completed(futures):
                for name, wall, cpu, error in fut.result():
                    if error is not None:
                        for other in futures:               # (those not started are dropped)
                            other.cancel()
                        raise click.ClickException(f"compiling {name}: {error}")
                    report(name, wall, cpu)
    except BrokenProcessPool as exc:
        raise click.ClickException(f"a compile worker died ({exc})") from None


@main.command("compile", context_settings=CTX)
@click.option("--quiet", is_flag=True, help="Print nothing.")
@click.option("--jobs", "-j", type=click.IntRange(1, 64), default=None,
              help="Worker processes compiling kernels side by side into the cache (default: the CPUs, at most 4; "
                   "1: compile in this process).")
def compile_cmd(quiet, jobs):
    """Compile and cache the Numba kernels now (make does this after installing).

    Prints the wall and CPU seconds of each kernel (of its worker process with --jobs > 1), then of
    each compiled path of the public API (each loads its kernels from the cache just filled).
    """
    if not COMPILED:
        if not quiet:
            click.echo("numba is not in use (REDKIN_NO_NUMBA or not installed): nothing to compile")
        return
    t_all, c_all = time.perf_counter(), time.process_time()
    workers_cpu = []

    def report(name, wall, cpu):
        if not quiet:
            click.echo(f"{name:32s} {wall:6.1f} s  {cpu:6.1f} s CPU")

    kernels = declared_kernels()
    todo = [k for k in kernels if k[2] not in k[1].overloads]   # (in a process that has called it, it is there)
    jobs = jobs or min(os.cpu_count() or 1, 4)
    if jobs > 1 and len(todo) > 1:
        def report_worker(name, wall, cpu):
            workers_cpu.append(cpu)
            report(name, wall, cpu)
        compile_in_workers(build_order(todo), jobs, report_worker)
        t0, c0 = time.perf_counter(), time.process_time()
        compiled_here = []
        for name, dispatcher, sig in todo:       # load what the workers cached; compile here what they could not
            misses = sum(dispatcher.stats.cache_misses.values())
            dispatcher.compile(sig)
            if sum(dispatcher.stats.cache_misses.values()) > misses:
                compiled_here.append(name)
        report("(loaded here from the cache)", time.perf_counter() - t0, time.process_time() - c0)
        if compiled_here and not quiet:
            click.echo(f"not found in the cache, compiled here: {', '.join(compiled_here)}")
    else:
        for name, wall, cpu, error in compile_some([name for name, _, _ in kernels]):
            if error is not None:
                raise click.ClickException(f"compiling {name}: {error}")
            report(name, wall, cpu)
    for _, dispatcher, _ in kernels:
        dispatcher.disable_compile()
    for name, call in warm_calls():
        t0, c0 = time.perf_counter(), time.process_time()
        call()
        report(name, time.perf_counter() - t0, time.process_time() - c0)
    if not quiet:
        cpu = sum(workers_cpu) + time.process_time() - c_all      # (this process's and its workers')
        click.echo(f"{'all (cached for later runs)':32s} {time.perf_counter() - t_all:6.1f} s  {cpu:6.1f} s CPU")
