"""How much work :func:`redkin.planning.track` will do, estimated before it starts, and its bounds.

:func:`track` calls :func:`check` once it knows the sample times, before any heavy
computation. :func:`check` refuses (``ValueError`` with what to change) a run that
would exceed :data:`MAX_BYTES` of memory or :data:`MAX_DP_MOVES` steps of the
rate-bounded DP, or that has fewer than :data:`MIN_SAMPLES` samples. It also
returns the rate bound the DP policies work with (:func:`dp_eps_rate`): a bound
that lets eps move half a turn or more in one sample step constrains nothing the
eps grid can express and is taken as unbounded (``inf``, the per-sample optimum).

The memory model (:func:`estimate`) is the measured peak of ``track`` +
``Trajectory.report``: about 0.6-0.8 KB per sample (feasible sets, IK, derivatives,
the report's SVDs), counted as :data:`BYTES_PER_SAMPLE`; plus, for ``"manipulability"``
and ``"limits"``, the DP arrays over knots x grid cells (about 70 B per cell, counted as
:data:`BYTES_PER_CELL`) or, with no rate bound, the per-sample optimum's grid over
samples x grid cells (about 22 B per cell, :data:`BYTES_PER_CELL_UNBOUNDED`).

>>> import numpy as np
>>> t = np.linspace(0.0, 3.0, 301)
>>> e = estimate(t, "manipulability", 1.0, np.radians(0.5))
>>> e["samples"], e["knots"], e["grid_cells"], e["window"]
(301, 301, 720, 1)
>>> dp_eps_rate(1e4, t, np.radians(0.5))
inf
"""
from __future__ import annotations

import math

import numpy as np

from .._numeric import positive as _positive

__all__ = ["MAX_BYTES", "MAX_DP_MOVES", "MIN_SAMPLES", "estimate", "dp_eps_rate", "check"]

#: The most memory (bytes) a call of ``track`` may plan to use: 2 GiB.
MAX_BYTES = 2 * 1024 ** 3
#: The most (knot x window cell) moves of the rate-bounded DP (about 30-40 us each: ~30 s).
MAX_DP_MOVES = 1_000_000
#: The fewest samples a trajectory has (finite differences need three).
MIN_SAMPLES = 3
#: Memory per sample (bytes), rounded up from the measured 0.6-0.8 KB.
BYTES_PER_SAMPLE = 1024
#: Memory per knot x grid cell of the rate-bounded DP (bytes), measured about 70.
BYTES_PER_CELL = 80
#: Memory per sample x grid cell of the per-sample optimum (bytes), measured about 22.
BYTES_PER_CELL_UNBOUNDED = 24

_DP = ("manipulability", "limits")
_TAU = 2 * math.pi


def _nominal_dt(t):
    return float(np.median(np.diff(t))) if t.size > 1 else 1.0


def dp_eps_rate(eps_rate, t, grid_step):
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


def estimate(t, policy, eps_rate, grid_step) -> dict:
    """The work of tracking at sample times ``t``: samples, DP knots, grid cells, window, bytes, DP moves.

    ``knots`` and ``window`` follow the DP's knot spacing (one grid step per knot at
    the rate bound); both are 0 for policies without the DP. ``bytes`` is the planned
    peak memory (see the module docstring); ``dp_moves = knots * window * passes``.
    """
    n = int(t.size)
    out = {"samples": n, "knots": 0, "grid_cells": 0, "window": 0, "dp_moves": 0,
           "bytes": BYTES_PER_SAMPLE * n, "unbounded": False}
    if policy not in _DP:
        return out
    step = _positive(grid_step, "grid_step")
    g = int(round(_TAU / step))
    rate = dp_eps_rate(eps_rate, t, step)
    out["grid_cells"] = g
    if math.isinf(rate):
        out.update(knots=n, unbounded=True, bytes=out["bytes"] + BYTES_PER_CELL_UNBOUNDED * n * g)
        return out
    dt = _nominal_dt(t)
    k = max(1, math.ceil(step / (rate * dt) - 1e-9))
    knots = min(n, math.ceil(max(n - 1, 0) / k) + 1)
    window = math.floor(rate * k * dt / step + 1e-9)
    passes = 3 if policy == "limits" else 2           # reachability + sum (+ bottleneck)
    out.update(knots=knots, window=window, dp_moves=knots * max(window, 1) * passes,
               bytes=out["bytes"] + BYTES_PER_CELL * knots * g)
    return out


def check(path, t, dt, policy, eps_rate, grid_step) -> float:
    """Refuse a run that is too small or too big (``ValueError`` saying what to change); returns the DP's rate bound.

    ``path`` is the :class:`redkin.planning.Path` (for the messages), ``t`` its sample
    times at step ``dt``. The returned rate is :func:`dp_eps_rate` (``eps_rate`` itself for the
    policies without the DP).
    """
    n = int(t.size)
    if n < MIN_SAMPLES:
        raise ValueError(f"dt = {dt:g} s gives {n} samples over the {path.duration:g} s of path {path.name!r}; "
                         f"need at least {MIN_SAMPLES} (dt <= {path.duration / (MIN_SAMPLES - 1):g} s)")
    e = estimate(t, policy, eps_rate, grid_step)
    if e["bytes"] > MAX_BYTES:
        how = ["a larger dt", "a shorter path"]
        if e["grid_cells"]:
            what = f"{e['knots']:,} {'samples' if e['unbounded'] else 'DP knots'} x {e['grid_cells']} eps grid cells"
            if not e["unbounded"] and estimate(t, policy, math.inf, grid_step)["bytes"] <= MAX_BYTES:
                how.append("eps_rate=inf (--eps-rate inf: the per-sample optimum)")
            elif e["unbounded"] and estimate(t, policy, 1.0, grid_step)["bytes"] <= MAX_BYTES:
                how.append("a rate bound such as eps_rate=1 (--eps-rate 1)")
        else:
            what = f"{n:,} samples"
        raise ValueError(f"tracking {path.name!r} at dt = {dt:g} s would take about "
                         f"{e['bytes'] / 1024 ** 3:.1f} GiB of memory ({what}); the bound is "
                         f"{MAX_BYTES / 1024 ** 3:g} GiB: choose {', '.join(how[:-1])} or {how[-1]}")
    if e["dp_moves"] > MAX_DP_MOVES:
        raise ValueError(f"the eps-rate bound {float(eps_rate):g} rad/s lets eps move {e['window']} grid cells per "
                         f"knot at {e['knots']:,} knots ({e['dp_moves']:,} DP moves; the bound is {MAX_DP_MOVES:,}): "
                         f"choose eps_rate=inf (--eps-rate inf: the per-sample optimum), a smaller bound or a larger dt")
    return dp_eps_rate(eps_rate, t, grid_step) if policy in _DP else float(eps_rate)
