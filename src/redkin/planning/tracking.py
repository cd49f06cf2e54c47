"""Trajectory tracking with a chosen, continuous redundant angle eps (paper §4, eqs. 43-47).

:func:`track` samples a :class:`redkin.planning.Path` at ``t = start, start + dt, ..., end``,
computes the feasible eps set of one IK branch at every sample
(:func:`redkin.planning.feasible.feasible_sets`), lets a policy
(:mod:`redkin.planning.policies`) choose eps inside it, solves the closed-form
IK on that branch only and returns a :class:`redkin.planning.Trajectory`.

Joint angles are unwrapped along the trajectory on joints whose limits span a
full turn (the default [-pi, pi] means "no limit"), so no joint jumps by 2 pi;
joints with narrower limits keep the value inside them.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from .._numeric import TAU, positive, runs, wrap
from ..kinematics import forward, inverse
from . import budget
from .feasible import feasible_sets
from .objectives import DEFAULT_GRID_STEP, FULL_TURN
from .paths import Path, from_callable
from .policies import DEFAULT_EPS_RATE, DEFAULT_SMOOTH, CoupledPolicy, policy_from
from .trajectory import Trajectory

__all__ = ["track"]

_LIMIT_BITS = (inverse.Status.Q1_LIMIT, inverse.Status.Q2_LIMIT, inverse.Status.Q3_LIMIT, inverse.Status.Q4_LIMIT)


def _finite_difference(x, t, ok):
    """``np.gradient(x, t)`` along axis 0 on each run of valid samples; NaN elsewhere, 0 on a lone sample.

    ``x`` (N, ...), ``t`` (N,) s, ``ok`` (N,) bool; central differences inside a
    run, one-sided at its ends (second / first order in dt).
    """
    out = np.full(x.shape, np.nan)
    for a, b in runs(ok):
        if b - a >= 2:
            out[a:b] = np.gradient(x[a:b], t[a:b], axis=0)
        else:
            out[a:b] = 0.0
    return out


def _limit_crossings(arm, q, ok, status):
    """Invalidate samples reached by a joint crossing its limit gap between two valid samples.

    A joint whose limits span less than a full turn can go from near ``hi`` to
    near ``lo`` between samples only by passing the excluded arc (e.g. q1 past
    +-pi with limits +-3.1415): |dq| > pi there. The later sample is marked
    invalid with that joint's limit bit (``ok``, ``status`` modified in place).
    """
    span = arm.limits[:, 1] - arm.limits[:, 0]
    for j in range(4):
        if span[j] < FULL_TURN:
            d = np.abs(np.diff(q[:, j]))
            cross = np.flatnonzero((np.nan_to_num(d) > math.pi) & ok[:-1] & ok[1:]) + 1
            ok[cross] = False
            status[cross] |= np.uint8(_LIMIT_BITS[j])


def _unwrap_joints(arm, q, ok):
    """Unwrap joints without limits along each valid run; q (N, 4) modified copy."""
    q = q.copy()
    span = arm.limits[:, 1] - arm.limits[:, 0]
    for a, b in runs(ok):
        for j in range(4):
            if span[j] >= FULL_TURN:
                q[a:b, j] = np.unwrap(q[a:b, j])
    return q


def _hold(E, valid):
    """The last valid eps before each sample, else the next one, else 0 (rad), (N,)."""
    n = E.size
    idx = np.arange(n)
    prev = np.maximum.accumulate(np.where(valid, idx, -1))
    nxt = np.minimum.accumulate(np.where(valid, idx, n)[::-1])[::-1]
    return np.where(valid, E, np.where(prev >= 0, E[np.maximum(prev, 0)],
                                       np.where(nxt < n, E[np.minimum(nxt, n - 1)], 0.0)))


def track(arm, path, dt=0.01, policy="manipulability", branch=inverse.DEFAULT_BRANCH, *, duration=None,
          progress=None, **options):
    """Track a Cartesian path with a chosen, continuous eps on one IK branch (paper §4, eqs. 43-47).

    Parameters
    ----------
    arm : ArmModel
    path : Path or callable
        A :class:`redkin.paths.Path`, or a callable ``t -> (..., 3)`` (m) with ``duration``.
    dt : float
        Sample step (s), > 0; samples ``t = start, start + dt, ..., end`` inclusive.
    policy : Policy or str
        How eps is chosen: a :class:`redkin.planning.policies.Policy` object, or
        a name of :data:`redkin.planning.policies.POLICIES` with its ``options``
        (built by :func:`redkin.planning.policies.policy_from`).
    branch : (base, elbow) or int
        The IK branch, never switched.
    duration : float, optional
        Duration (s) when ``path`` is a plain callable.
    progress : callable, optional
        ``progress(text)`` is called as each stage starts (feasible sets, eps, IK, derivatives).
    **options
        The named policy's parameters, e.g. ``eps=`` (rad) and ``seed=`` of
        ``"constant"``, ``start=`` of ``"mid-range"``, ``eps_rate=`` (rad/s;
        ``inf`` = the per-sample optimum), ``grid_step=`` (rad), ``smooth=`` (s).
        A rate bound that lets eps move half a turn or more per sample step is
        taken as ``inf`` (:func:`redkin.planning.budget.dp_eps_rate`).

    The work is estimated before it starts and refused past the bounds of
    :mod:`redkin.planning.budget` (memory, DP size, at least 3 samples): ValueError
    saying what to change.

    Returns
    -------
    Trajectory
        t (N,) s, q (N, 4) rad, eps (N,) rad, qd (N, 4) rad/s, qdd (N, 4) rad/s^2,
        validity and the IK status per sample.

    Raises
    ------
    ValueError
        A bad dt, branch, path, policy name or option (the message names it).
    TypeError
        ``policy`` is neither a Policy nor a str; an option of the wrong type.

    Examples
    --------
    >>> from redkin import powercube, paths
    >>> tr = track(powercube(), paths.eq43(), dt=0.05, policy="constant", eps=-0.5)
    >>> tr
    Trajectory('eq43', policy='constant', branch=(1, 1), samples=61, dt=0.05 s, valid=61/61)
    >>> bool(abs(tr.eps - -0.5).max() < 1e-12)
    True
    """
    dt = positive(dt, "dt")
    policy = policy_from(policy, **options)
    branch = inverse.parse_branch(branch)
    if not isinstance(path, Path):
        if not callable(path):
            raise ValueError(f"path must be a redkin.paths.Path or a callable t -> (..., 3), got {path!r}")
        if duration is None:
            raise ValueError("path is a plain callable: give duration (s)")
        path = from_callable(path, duration)
    step = progress if progress is not None else (lambda text: None)
    t = path.times(dt)
    rate = getattr(policy, "eps_rate", None)
    rate_dp = budget.check(path, t, dt, policy.name, DEFAULT_EPS_RATE if rate is None else rate,
                           float(getattr(policy, "grid_step", DEFAULT_GRID_STEP)))  # refuses too little / too much work
    unbounded = isinstance(policy, CoupledPolicy) and math.isinf(rate_dp) and math.isfinite(policy.eps_rate)
    run_policy = dataclasses.replace(policy, eps_rate=rate_dp) \
        if isinstance(policy, CoupledPolicy) and rate_dp != policy.eps_rate else policy
    P = path(t)
    if not np.all(np.isfinite(P)):
        i = int(np.flatnonzero(~np.all(np.isfinite(P), axis=1))[0])
        raise ValueError(f"path {path.name!r} is NaN or infinite at t = {t[i]!r} s")
    step("feasible eps sets")
    feasible = feasible_sets(arm, P, branch)
    step(f"eps ({policy.name})")
    choice = run_policy.choose(arm, t, P, feasible, branch)
    E = np.asarray(choice.eps, dtype=float)
    if E.shape != t.shape:
        raise ValueError(f"{type(policy).__name__}.choose returned eps of shape {E.shape}, expected {t.shape}")
    valid_e = np.isfinite(E)
    # status at invalid samples: the IK at the policy's hold value, else at the nearest valid eps
    held = _hold(E, valid_e) if choice.hold is None else np.asarray(choice.hold, dtype=float)
    step("inverse kinematics")
    sol = inverse.ik(arm, P, held, base=branch[0], elbow=branch[1])
    ok = valid_e & sol.ok
    status = sol.status.copy()
    _limit_crossings(arm, sol.q, ok, status)
    q = np.where(ok[:, None], sol.q, np.nan)
    q = _unwrap_joints(arm, q, ok)
    E = np.where(ok, E, np.nan)
    for a, b in runs(ok):                        # eps continuous, starting in (-pi, pi]
        E[a:b] = np.unwrap(E[a:b])
        E[a:b] -= TAU * np.round((E[a] - wrap(E[a])) / TAU)
    jumps = tuple(choice.jumps)
    rate = run_policy.eps_rate
    grid_step = float(getattr(policy, "grid_step", DEFAULT_GRID_STEP))
    if rate is not None and math.isfinite(rate):
        # steps where eps outran its rate bound (by more than one grid step): pinned to a boundary
        # of the feasible set that moves faster, or the interval holding it vanished
        fast = ok[:-1] & ok[1:] & (np.abs(np.diff(E)) > rate * np.diff(t) + grid_step)
        kept = {int(i) for i in jumps if ok[i] and ok[i - 1]}
        jumps = tuple(sorted(kept | {int(i) + 1 for i in np.flatnonzero(fast)}))
    step("derivatives")
    qd = _finite_difference(q, t, ok)
    qdd = _finite_difference(qd, t, ok)
    M = np.where(ok, forward.manipulability(arm, np.nan_to_num(q)), np.nan)
    # the report's parameters keep stable keys: the rate bound of the continuity check, the grid
    # step the jump check tolerates and the smoothing width (the policy's, else the defaults)
    params = {"eps_rate": float(DEFAULT_EPS_RATE if rate is None else rate), "grid_step": grid_step,
              "smooth": float(getattr(policy, "smooth", DEFAULT_SMOOTH)), **choice.params}
    if unbounded:
        params["eps_rate"] = float(policy.eps_rate)
        params["eps_rate_unbounded"] = True            # the bound allows half a turn per step: no coupling
    return Trajectory(t, P, q, E, qd, qdd, ok, status, M, jumps, arm, path, policy, branch, dt, params)
