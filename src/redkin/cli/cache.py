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


def compiled_code(func, seen=None):
    """The code objects that compiling the Python function ``func`` types and lowers: its own and, once each, those of
    the compiled functions it calls (found through its global names, the attributes it reads of modules it names, as
    ``K.both_bases``, and those of the functions it defines inside)."""
    seen = set() if seen is None else seen
    if func.__code__ in seen:
        return seen
    seen.add(func.__code__)

    def names(code):
        yield from code.co_names
        for const in code.co_consts:
            if isinstance(const, types.CodeType):
                yield from names(const)

    used = set(names(func.__code__))
    for name in used:
        value = func.__globals__.get(name)
        found = [getattr(value, a, None) for a in used] if isinstance(value, types.ModuleType) else [value]
        for callee in found:
            if hasattr(callee, "py_func") and hasattr(callee.py_func, "__code__"):
                compiled_code(callee.py_func, seen)
    return seen


def build_order(kernels):
    """The names of ``kernels`` in the order the workers take them (each the next one as it frees): the kernel with the
    most left to compile first (the LPT rule, cost = bytes of bytecode). What is left of a kernel is its own code (apart
    for a parallel build) and that of its callees no kernel before it compiles: a callee one worker compiled is in
    Numba's on-disk cache for the others (every callee is ``cache=True``). So the longest kernel starts first and the
    next ones share the fewest callees with those before them, compiled in the meantime."""
    code = {name: {(c, c is d.py_func.__code__ and bool(d.targetoptions.get("parallel"))) for c in
                   compiled_code(d.py_func)} for name, d, _ in kernels}
    size = {key: len(key[0].co_code) for keys in code.values() for key in keys}
    taken, order, left = set(), [], [name for name, _, _ in kernels]
    while left:
        name = max(left, key=lambda k: sum(size[key] for key in code[k] - taken))   # (of equals: the first declared)
        taken |= code[name]
        order.append(name)
        left.remove(name)
    return order


def load_cached(dispatcher, sig):
    """Load the kernel ``dispatcher`` for ``sig`` from Numba's on-disk cache, compiling nothing: True if it was there
    (or is compiled in this process already). The lines of ``numba.core.dispatcher.Dispatcher.compile`` that load."""
    if sig in dispatcher.overloads:
        return True
    cres = dispatcher._cache.load_overload(sig, dispatcher.targetctx)
    if cres is None:
        return False
    dispatcher._cache_hits[sig] += 1
    dispatcher.targetctx.insert_user_function(cres.entry_point, cres.fndesc, [cres.library])
    dispatcher.add_overload(cres)
    return True


def compile_in_workers(names, jobs, report):
    """Compile the kernels ``names`` (in the order of :func:`build_order`) in ``jobs`` spawned worker processes, each
    the next kernel as it frees (a worker keeps what it compiled: the callees shared by its next kernels); call
    ``report(name, wall, cpu)`` for each kernel.
    A failure raises click.ClickException (the CLI: one line, exit status 2)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool
    try:
        with ProcessPoolExecutor(min(jobs, len(names)), mp_context=multiprocessing.get_context("spawn")) as pool:
            futures = [pool.submit(compile_some, [name]) for name in names]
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
    jobs = jobs or min(os.cpu_count() or 1, 4)
    if jobs > 1:
        t0, c0 = time.perf_counter(), time.process_time()
        todo = [k for k in kernels if not load_cached(k[1], k[2])]     # (what the cache holds: no worker for it)
        if len(todo) < len(kernels):
            report(f"({len(kernels) - len(todo)} loaded from the cache)", time.perf_counter() - t0,
                   time.process_time() - c0)
    if jobs > 1 and len(todo) > 1:
        def report_worker(name, wall, cpu):
            workers_cpu.append(cpu)
            report(name, wall, cpu)
        compile_in_workers(build_order(todo), jobs, report_worker)
        t0, c0 = time.perf_counter(), time.process_time()
        compiled_here = [name for name, dispatcher, sig in todo if not load_cached(dispatcher, sig)]
        for name, dispatcher, sig in todo:       # compile here what the workers could not cache
            dispatcher.compile(sig)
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
