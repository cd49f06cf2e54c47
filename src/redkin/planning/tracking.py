"""Trajectory tracking with a chosen, continuous redundant angle eps (paper §4, eqs. 43-47).

:func:`track` samples a :class:`redkin.planning.Path` at ``t = start, start + dt, ..., end``,
chooses eps(t) inside the feasible set of one IK branch (computed by
:func:`redkin.redundancy.redundant_ranges`) with a policy (:mod:`redkin.planning.policies`),
solves the closed-form IK on that branch only and returns a
:class:`redkin.planning.Trajectory`.

Joint angles are unwrapped along the trajectory on joints whose limits span a
full turn (the default [-pi, pi] means "no limit"), so no joint jumps by 2 pi;
joints with narrower limits keep the value inside them.
"""
from __future__ import annotations

import math

import numpy as np

from .._numeric import positive as _positive
from .._numeric.intervals import contains as _contains
from . import budget as _budget
from ..kinematics import forward, inverse
from .paths import Path
from .policies import (DEFAULT_EPS_RATE, DEFAULT_GRID_STEP, DEFAULT_SMOOTH, POLICIES, TAU, _FULL, _branch,
                       _coupled, _draw, _feasible, _mid_range, _runs)
from .trajectory import Trajectory, _fd

__all__ = ["track"]


# ---------------------------------------------------------------------------------------------
# track
# ---------------------------------------------------------------------------------------------
_LIMIT_BITS = (inverse.Status.Q1_LIMIT, inverse.Status.Q2_LIMIT, inverse.Status.Q3_LIMIT, inverse.Status.Q4_LIMIT)


def _limit_crossings(arm, q, ok, status):
    """Invalidate samples reached by a joint crossing its limit gap between two valid samples.

    A joint whose limits span less than a full turn can go from near ``hi`` to
    near ``lo`` between samples only by passing the excluded arc (e.g. q1 past
    +-pi with limits +-3.1415): |dq| > pi there. The later sample is marked
    invalid with that joint's limit bit (``ok``, ``status`` modified in place).
    """
    span = arm.limits[:, 1] - arm.limits[:, 0]
    for j in range(4):
        if span[j] < _FULL:
            d = np.abs(np.diff(q[:, j]))
            cross = np.flatnonzero((np.nan_to_num(d) > math.pi) & ok[:-1] & ok[1:]) + 1
            ok[cross] = False
            status[cross] |= np.uint8(_LIMIT_BITS[j])


def _unwrap_joints(arm, q, ok):
    """Unwrap joints without limits along each valid run; q (N, 4) modified copy."""
    q = q.copy()
    span = arm.limits[:, 1] - arm.limits[:, 0]
    for a, b in _runs(ok):
        for j in range(4):
            if span[j] >= _FULL:
                q[a:b, j] = np.unwrap(q[a:b, j])
    return q


def track(arm, path, dt=0.01, policy="manipulability", branch=inverse.DEFAULT_BRANCH, eps=None, seed=None,
          eps_rate=DEFAULT_EPS_RATE, grid_step=DEFAULT_GRID_STEP, smooth=DEFAULT_SMOOTH, duration=None,
          progress=None):
    """Track a Cartesian path with a chosen, continuous eps on one IK branch (paper §4).

    Parameters
    ----------
    arm : Arm
    path : Path or callable
        A :class:`redkin.paths.Path`, or a callable ``t -> (..., 3)`` (m) with ``duration``.
    dt : float
        Sample step (s), > 0; samples ``t = start, start + dt, ..., end`` inclusive.
    policy : str
        One of :data:`POLICIES`; see the module docstring.
    branch : (base, elbow) or int
        The IK branch, never switched.
    eps : float, optional
        ``"constant"``: the eps (rad); if None, one uniform draw (``seed``) from the
        feasible set at the first reachable sample. ``"mid-range"``: the start
        value (default: the middle of the widest interval). Ignored otherwise.
    seed : int, optional
        Random seed of the draws.
    eps_rate : float
        Bound on |d eps/dt| (rad/s) of ``"mid-range"``, ``"manipulability"`` and
        ``"limits"``; ``inf`` = no coupling (per-sample global optimum, :func:`best_eps`).
        A bound that lets eps move half a turn or more per sample step is taken as
        ``inf`` (:func:`redkin.planning.budget.dp_eps_rate`).
    grid_step : float
        eps grid of the DP (rad), must divide 2 pi.
    smooth : float
        Total width (s) of the eps smoothing filter of the DP policies (0 = none).
    duration : float, optional
        Duration (s) when ``path`` is a plain callable.
    progress : callable, optional
        ``progress(text)`` is called as each stage starts (feasible sets, eps, IK, derivatives).

    The work is estimated before it starts and refused past the bounds of
    :mod:`redkin.planning.budget` (memory, DP size, at least 3 samples): ValueError
    saying what to change.

    Returns
    -------
    Trajectory

    Examples
    --------
    >>> from redkin import powercube, paths
    >>> tr = track(powercube(), paths.eq43(), dt=0.05, policy="constant", eps=-0.5)
    >>> tr
    Trajectory('eq43', policy='constant', branch=(1, 1), samples=61, dt=0.05 s, valid=61/61)
    >>> bool(abs(tr.eps - -0.5).max() < 1e-12)
    True
    """
    dt = _positive(dt, "dt")
    if policy not in POLICIES:
        raise ValueError(f"policy must be one of {', '.join(POLICIES)}; got {policy!r}")
    base, elbow = _branch(branch)
    try:
        eps_rate = float(eps_rate)
    except (TypeError, ValueError):
        raise ValueError(f"eps_rate must be a number (rad/s), got {eps_rate!r}") from None
    if not eps_rate > 0:
        raise ValueError(f"eps_rate must be > 0 (rad/s), got {eps_rate!r}")
    smooth = float(smooth)
    if not (math.isfinite(smooth) and smooth >= 0):
        raise ValueError(f"smooth must be >= 0 (s), got {smooth!r}")
    if eps is not None:
        eps = float(eps)
        if not math.isfinite(eps):
            raise ValueError(f"eps must be finite (rad), got {eps!r}")
    if not isinstance(path, Path):
        if not callable(path):
            raise ValueError(f"path must be a redkin.paths.Path or a callable t -> (..., 3), got {path!r}")
        if duration is None:
            raise ValueError("path is a plain callable: give duration (s)")
        from .paths import from_callable
        path = from_callable(path, duration)
    t = path.times(dt)
    rate_dp = _budget.check(path, t, dt, policy, eps_rate, grid_step)     # refuses too little / too much work
    step = progress or (lambda text: None)
    P = path(t)
    if not np.all(np.isfinite(P)):
        i = int(np.flatnonzero(~np.all(np.isfinite(P), axis=1))[0])
        raise ValueError(f"path {path.name!r} is NaN or infinite at t = {t[i]!r} s")
    step("feasible eps sets")
    IV, n_iv = _feasible(arm, P, (base, elbow))
    step(f"eps ({policy})")
    rng = np.random.default_rng(seed)
    jumps = []
    params = {"eps_rate": eps_rate, "grid_step": float(grid_step), "smooth": smooth}
    if policy == "constant":
        if eps is None:
            first = np.flatnonzero(n_iv > 0)
            eps = float(_draw(IV[first[:1]], n_iv[first[:1]], rng)[0]) if first.size else 0.0
            params["drawn"] = True
            params["seed"] = seed
        eps = float(inverse.wrap(eps))                   # the value the trajectory holds, in (-pi, pi]
        params["eps"] = eps
        E = np.full(t.size, eps)
        E = np.where(_contains(E, IV), E, np.nan)        # outside the closed feasible set: invalid
    elif policy == "random-per-sample":
        params["seed"] = seed
        E = _draw(IV, n_iv, rng)
    elif policy == "mid-range":
        E = _mid_range(t, IV, n_iv, eps, eps_rate)
    else:
        if math.isinf(rate_dp) and math.isfinite(eps_rate):
            params["eps_rate_unbounded"] = True         # the bound allows half a turn per step: no coupling
        E, jumps = _coupled(arm, t, P, IV, n_iv, base, elbow, policy, rate_dp, float(grid_step), smooth)
    valid_e = np.isfinite(E)
    # status at invalid samples: IK at the last valid eps before (else the next one, else the constant / 0)
    if policy == "constant":
        held = np.full(t.size, eps)
    else:                                   # the last valid eps before, else the next one, else 0
        idx = np.arange(t.size)
        prev = np.maximum.accumulate(np.where(valid_e, idx, -1))
        nxt = np.minimum.accumulate(np.where(valid_e, idx, t.size)[::-1])[::-1]
        held = np.where(valid_e, E, np.where(prev >= 0, E[np.maximum(prev, 0)],
                                             np.where(nxt < t.size, E[np.minimum(nxt, t.size - 1)], 0.0)))
    step("inverse kinematics")
    sol = inverse.ik(arm, P, held, base=base, elbow=elbow)
    ok = valid_e & sol.ok
    status = sol.status.copy()
    _limit_crossings(arm, sol.q, ok, status)
    q = np.where(ok[:, None], sol.q, np.nan)
    q = _unwrap_joints(arm, q, ok)
    E = np.where(ok, E, np.nan)
    for a, b in _runs(ok):                        # eps continuous, starting in (-pi, pi]
        E[a:b] = np.unwrap(E[a:b])
        E[a:b] -= TAU * np.round((E[a] - inverse.wrap(E[a])) / TAU)
    if policy in ("mid-range", "manipulability", "limits") and math.isfinite(eps_rate):
        # steps where eps outran its rate bound (by more than one grid step): pinned to a boundary
        # of the feasible set that moves faster, or the interval holding it vanished
        fast = ok[:-1] & ok[1:] & (np.abs(np.diff(E)) > eps_rate * np.diff(t) + float(grid_step))
        jumps = sorted(set(int(i) for i in jumps if ok[i] and ok[i - 1]) | set(int(i) + 1 for i in np.flatnonzero(fast)))
    step("derivatives")
    qd = _fd(q, t, ok)
    qdd = _fd(qd, t, ok)
    M = np.where(ok, forward.manipulability(arm, np.nan_to_num(q)), np.nan)
    return Trajectory(t, P, q, E, qd, qdd, ok, status, M, tuple(jumps), arm, path, policy, (base, elbow), dt, params)
