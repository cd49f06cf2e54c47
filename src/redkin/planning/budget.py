"""How much work :func:`redkin.planning.track` will do, estimated before it starts, and its bounds.

:func:`track` calls :func:`check` once it knows the sample times, before any heavy
computation, with the policy object: the policy knows its work
(:meth:`redkin.planning.Policy.work`, from :func:`work` and :func:`dp_work`). :func:`check`
refuses (``ValueError`` with what to change) a run that would exceed :data:`MAX_BYTES`
of memory, :data:`MAX_DP_MOVES` steps of a rate-bounded DP (every policy that runs
one: manipulability, limits, Maximize, clearance) or :data:`MAX_SEARCH_CALLS` IK
calls of the phi search of n >= 4 (:mod:`redkin.planning.search`), or that has
fewer than :data:`MIN_SAMPLES` samples. Besides the policy's own work, :func:`estimate` counts what
the track adds around it: the scene's obstacles (``samples * scene.work()`` bytes: the clearances the
flags measure) and, with ``self_collision=True`` on the paper's arm (n = 3), the exact
self-collision-free eps sets (:data:`BYTES_PER_SELF_SAMPLE` bytes and :data:`SELF_EVALS_PER_SAMPLE`
obstacle evaluations per sample). The DP policies work with the rate bound
of :func:`dp_eps_rate` (:meth:`redkin.planning.Policy.rate`): a bound that lets eps
move half a turn or more in one sample step constrains nothing the eps grid can
express and is taken as unbounded (``inf``, the per-sample optimum).

The memory model is the measured peak of ``track`` + ``Trajectory.report``: about
0.6-0.8 KB per sample (feasible sets, IK, derivatives, the report's SVDs), counted as
:data:`BYTES_PER_SAMPLE`; plus, for a policy with the DP, the DP arrays over knots x
grid cells (about 70 B per cell, counted as :data:`BYTES_PER_CELL`) or, with no rate
bound, the per-sample optimum's grid over samples x grid cells (about 22 B per cell,
:data:`BYTES_PER_CELL_UNBOUNDED`).

Examples
--------
>>> import numpy as np
>>> t = np.linspace(0.0, 3.0, 301)
>>> e = dp_work(Size(t), 1.0, np.radians(0.5))
>>> e["samples"], e["knots"], e["grid_cells"], e["window"]
(301, 301, 720, 1)
>>> dp_eps_rate(1e4, t, np.radians(0.5))
inf
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple, Protocol

import numpy as np

from .._numeric import positive as _positive
from .._typing import FloatArray

if TYPE_CHECKING:
    from ..obstacles.scene import Scene
    from .paths import Path

__all__ = ["MAX_BYTES", "MAX_DP_MOVES", "MAX_SEARCH_CALLS", "MAX_OBSTACLE_EVALS", "MIN_SAMPLES", "Size", "work", "dp_work",
           "dp_eps_rate", "estimate", "check", "BYTES_PER_SELF_SAMPLE", "SELF_EVALS_PER_SAMPLE"]

#: The most memory (bytes) a call of ``track`` may plan to use: 2 GiB.
MAX_BYTES = 2 * 1024 ** 3
#: The most (knot x window cell) moves of the rate-bounded DP (about 30-40 us each: ~30 s).
MAX_DP_MOVES = 1_000_000
#: The most batched IK calls the phi search of n >= 4 may make (0.2-1 ms each, measured on n = 4: ~30-100 s).
MAX_SEARCH_CALLS = 100_000
#: The most (sample x obstacle) evaluations of the avoiding policies: the exact collision-free sets of
#: "clearance" (about 0.1 ms per sample and obstacle, docs/obstacles.md) or the repulsive field's gradient at
#: every sample of "repulsive": ~30 s.
MAX_OBSTACLE_EVALS = 250_000
#: The fewest samples a trajectory has (finite differences need three).
MIN_SAMPLES = 3
#: Memory per sample (bytes), rounded up from the measured 0.6-0.8 KB.
BYTES_PER_SAMPLE = 1024
#: Memory per knot x grid cell of the rate-bounded DP (bytes), measured about 70.
BYTES_PER_CELL = 80
#: Memory per sample x grid cell of the per-sample optimum (bytes), measured about 22.
BYTES_PER_CELL_UNBOUNDED = 24
#: Peak memory per sample (bytes) of the self-collision cut (the exact self-collision-free eps sets of n = 3,
#: :func:`redkin.planning.track.self_free`): measured 63 KB (tracemalloc, 1000 and 8000 samples of eq. 43).
BYTES_PER_SELF_SAMPLE = 64 * 1024
#: The self-collision cut's time per sample in obstacle evaluations (:data:`MAX_OBSTACLE_EVALS`): measured
#: 0.6-0.75 ms of CPU per sample (the same runs), about six evaluations of one obstacle.
SELF_EVALS_PER_SAMPLE = 6

_TAU = 2 * math.pi


class Size(NamedTuple):
    """The size of a tracking problem: sample times ``t`` (N,) s, ``d`` redundant parameters per
    sample, and for d >= 2 the search's first grid (points per angle) and pattern-search rounds;
    ``branches`` the IK branches whose feasible set is measured at every sample first (4 for
    ``branch="auto"``: for d >= 2 one grid IK call a sample and branch, and its mask kept)."""

    t: np.ndarray
    d: int = 1
    grid: int = 0
    rounds: int = 3
    branches: int = 0


def _nominal_dt(t):
    return float(np.median(np.diff(t))) if t.size > 1 else 1.0


def dp_eps_rate(eps_rate: float, t: FloatArray, grid_step: float) -> float:
    """The rate bound the DP policies work with, given the sample times ``t`` and the eps grid.

    ``inf`` when one sample step may move eps by half a turn or more (the DP's move
    window, ``floor(eps_rate * dt / grid_step)`` cells, is at least half the grid):
    every cell is then reachable from every cell and the bound means nothing the
    grid can express; the per-sample optimum is used, as for ``eps_rate=inf``.
    A bound too small to move eps by one grid cell over the whole path is raised to
    the largest such bound (the DP's knots and windows, hence its result, are the
    same for all of them), so that the knot spacing stays a finite integer.
    """
    step = _positive(grid_step, "grid_step")
    rate = float(eps_rate)
    if not rate > 0:
        raise ValueError(f"eps_rate must be > 0 (rad/s), got {eps_rate!r}")
    if math.isinf(rate):
        return rate
    cells = int(round(_TAU / step))
    with np.errstate(over="ignore"):
        if rate * _nominal_dt(t) / step + 1e-9 >= cells // 2:
            return math.inf
    span = float(t[-1] - t[0]) if t.size > 1 else 0.0
    if span > 0 and rate * span < 0.5 * step:
        rate = 0.5 * step / span
    return rate


def work(size: Size, search: str | None = None) -> dict:
    """The work of a policy without a DP at ``size`` (:class:`Size`): samples and bytes.

    ``search``: for d >= 2, the kind of phi search whose IK calls are counted
    (:func:`redkin.planning.search.work`: ``"maximize"``, ``"mid-range"``, ``"constant"``, ``"random"``).
    """
    n = int(size.t.size)
    out = {"samples": n, "knots": 0, "grid_cells": 0, "window": 0, "dp_moves": 0,
           "bytes": BYTES_PER_SAMPLE * n, "unbounded": False, "search_calls": 0, "obstacle_evals": 0,
           "eps_rate": None}
    if search is not None and size.d >= 2:
        from .search import work as search_work
        out["search_calls"] = search_work(n, size.d, size.grid, size.rounds, search)
    if size.d >= 2 and size.branches:                   # branch="auto": every branch's grid at every sample
        cells = size.grid ** size.d
        out["search_calls"] += size.branches * n * -(-cells // 4096)
        out["bytes"] += size.branches * n * cells
    return out


def dp_work(size: Size, eps_rate: float, grid_step: float, passes: int = 2) -> dict:
    """The work of a policy with the rate-bounded DP at ``size``: samples, DP knots, grid cells, window, bytes, moves.

    ``knots`` and ``window`` follow the DP's knot spacing (one grid step per knot at
    the rate bound of :func:`dp_eps_rate`). ``bytes`` is the planned peak memory (see the
    module docstring); ``dp_moves = knots * window * passes`` (reachability + sum, + a bottleneck
    or second pass).
    """
    t = size.t
    out = work(size)
    n = out["samples"]
    step = _positive(grid_step, "grid_step")
    g = int(round(_TAU / step))
    rate = dp_eps_rate(eps_rate, t, step)
    out.update(grid_cells=g, eps_rate=float(eps_rate))
    if math.isinf(rate):
        out.update(knots=n, unbounded=True, bytes=out["bytes"] + BYTES_PER_CELL_UNBOUNDED * n * g)
        return out
    dt = _nominal_dt(t)
    k = max(1, math.ceil(step / (rate * dt) - 1e-9))
    knots = min(n, math.ceil(max(n - 1, 0) / k) + 1)
    window = math.floor(rate * k * dt / step + 1e-9)
    out.update(knots=knots, window=window, dp_moves=knots * max(window, 1) * passes,
               bytes=out["bytes"] + BYTES_PER_CELL * knots * g)
    return out


class Worker(Protocol):
    """What :func:`check` reads of a policy (a :class:`redkin.planning.Policy`)."""

    @property
    def name(self) -> str: ...

    def work(self, size: Size) -> dict: ...

    def with_rate(self, rate: float | None) -> Worker: ...


def estimate(policy: Worker, size: Size, scene: Scene | None = None, self_collision: bool = False) -> dict:
    """The work of a track: ``policy.work(size)`` plus what the track adds around the policy.

    ``scene`` (a :class:`redkin.obstacles.Scene` or None): ``samples * scene.work()`` bytes (the
    clearances of every sample to every obstacle). ``self_collision``: for n = 3 (``size.d == 1``) the
    self-collision cut, :data:`BYTES_PER_SELF_SAMPLE` bytes and :data:`SELF_EVALS_PER_SAMPLE` obstacle
    evaluations per sample; for n >= 4 one batched IK call per sample (the chosen branch's phi grid, its
    self-collision-free points; with ``branch="auto"`` the IK of the points of the reach mask the branch
    was chosen on, counted with the branches in :func:`work`). Arithmetic only.

    Examples
    --------
    >>> import numpy as np
    >>> from redkin.planning import Constant
    >>> from redkin.obstacles import Scene, Sphere
    >>> t = np.linspace(0.0, 3.0, 301)
    >>> e = estimate(Constant(), Size(t), Scene([Sphere((0, 0, 1), 0.1)] * 2), self_collision=True)
    >>> e["bytes"] == 301 * (BYTES_PER_SAMPLE + Scene([Sphere((0, 0, 1), 0.1)] * 2).work() + BYTES_PER_SELF_SAMPLE)
    True
    >>> e["obstacle_evals"]
    1806
    """
    e = dict(policy.work(size))
    n = int(size.t.size)
    if scene is not None:
        e["bytes"] += n * scene.work()
    if self_collision and size.d == 1:
        e["bytes"] += n * BYTES_PER_SELF_SAMPLE
        e["obstacle_evals"] += n * SELF_EVALS_PER_SAMPLE
    elif self_collision and size.d >= 2:                # the chosen branch's phi grid of every sample, once
        e["search_calls"] += n                          # (PhiSets._grid_ok; "auto": its reach mask reused)
    return e


def check(path: Path, t: FloatArray, dt: float, policy: Worker, size: Size | None = None,
          scene: Scene | None = None, self_collision: bool = False) -> dict:
    """Refuse a run that is too small or too big (``ValueError`` saying what to change); returns its work.

    ``path`` is the :class:`redkin.planning.Path` (for the messages), ``t`` its sample
    times at step ``dt``, ``policy`` the policy object: its :meth:`~redkin.planning.Policy.work`
    at ``size`` (default ``Size(t)``), with the ``scene`` and the self-collision cut
    (:func:`estimate`), is what is counted. Arithmetic only: it answers in
    microseconds whatever the size.
    """
    n = int(t.size)
    if n < MIN_SAMPLES:
        raise ValueError(f"dt = {dt:g} s gives {n} samples over the {path.duration:g} s of path {path.name!r}; "
                         f"need at least {MIN_SAMPLES} (dt <= {path.duration / (MIN_SAMPLES - 1):g} s)")
    size = Size(t) if size is None else size
    e = estimate(policy, size, scene, self_collision)
    if e["bytes"] > MAX_BYTES:
        how = ["a larger dt", "a shorter path"]
        if self_collision and size.d == 1:
            how.insert(0, "self_collision=False")
        if e["grid_cells"]:
            what = f"{e['knots']:,} {'samples' if e['unbounded'] else 'DP knots'} x {e['grid_cells']} eps grid cells"
            if not e["unbounded"]:
                what = f"{n:,} samples, {what}"
            if not e["unbounded"] and estimate(policy.with_rate(math.inf), size, scene, self_collision)["bytes"] \
                    <= MAX_BYTES:
                how.append("eps_rate=inf (--eps-rate inf: the per-sample optimum)")
            elif e["unbounded"] and estimate(policy.with_rate(1.0), size, scene, self_collision)["bytes"] \
                    <= MAX_BYTES:
                how.append("a rate bound such as eps_rate=1 (--eps-rate 1)")
        else:
            what = f"{n:,} samples"
        extra = ([f"the scene's {len(scene)} obstacle{'s' if len(scene) != 1 else ''}"]
                 if scene is not None and len(scene) else []) + \
            (["the self-collision cut"] if self_collision and size.d == 1 else [])
        what += "; " + " and ".join(extra) if extra else ""
        raise ValueError(f"tracking {path.name!r} at dt = {dt:g} s would take about "
                         f"{e['bytes'] / 1024 ** 3:.1f} GiB of memory ({what}); the bound is "
                         f"{MAX_BYTES / 1024 ** 3:g} GiB: choose {', '.join(how[:-1])} or {how[-1]}")
    if e["dp_moves"] > MAX_DP_MOVES:
        raise ValueError(f"the eps-rate bound {e['eps_rate']:g} rad/s lets eps move {e['window']} grid cells per "
                         f"knot at {e['knots']:,} knots ({e['dp_moves']:,} DP moves; the bound is {MAX_DP_MOVES:,}): "
                         f"choose eps_rate=inf (--eps-rate inf: the per-sample optimum), a smaller bound or a larger dt")
    cut = " and the self-collision cut" if self_collision and size.d == 1 else ""
    for key, bound, what, fix in (
            ("search_calls", MAX_SEARCH_CALLS, "make about {:,} IK calls in the phi search",
             "fewer rounds= or a smaller grid="),
            ("obstacle_evals", MAX_OBSTACLE_EVALS, "evaluate the obstacles{} {{:,}} times".format(cut),
             "self_collision=False" if cut else "")):
        if e[key] > bound:
            raise ValueError(f"policy {policy.name!r} tracking {path.name!r} at dt = {dt:g} s would "
                             f"{what.format(e[key])} ({n:,} samples; the bound is {bound:,}): choose a larger dt, "
                             f"a shorter path" + (f" or {fix}" if fix else ""))
    return e
