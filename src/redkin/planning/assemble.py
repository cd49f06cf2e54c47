"""The last stage of :func:`redkin.planning.track` for every n: from the chosen phi to the :class:`Trajectory`.

:func:`assemble` solves the IK of the branch at the policy's phi (N, d) (the lean
closed form for the paper's arm, eqs. 10-16; the n-link IK of
:mod:`redkin.kinematics.nlink` otherwise), invalidates samples reached by a
limited joint crossing its limit gap, unwraps the unlimited joints, shifts them
next to ``start``, makes eps continuous, lists the steps that outran the rate
bound, takes the finite-difference derivatives and builds the Trajectory.

Joint angles are unwrapped along the trajectory on joints whose limits span a
full turn (the default [-pi, pi] means "no limit"), so no joint jumps by 2 pi;
joints with narrower limits keep the value inside them.
"""
from __future__ import annotations

import math

import numpy as np

from .._numeric import TAU, runs, wrap
from ..kinematics import forward, inverse, nlink
from .objectives import FULL_TURN
from .search import in_ranges
from .trajectory import TrackInfo, Trajectory, finite_difference

__all__ = ["assemble", "hold"]


def hold(phi, valid) -> np.ndarray:
    """The last valid phi before each sample, else the next one, else 0 (rad), (N, d).

    Examples
    --------
    >>> hold(np.array([[np.nan], [1.0], [np.nan]]), np.array([False, True, False])).tolist()
    [[1.0], [1.0], [1.0]]
    """
    n = valid.size
    idx = np.arange(n)
    prev = np.maximum.accumulate(np.where(valid, idx, -1))
    nxt = np.minimum.accumulate(np.where(valid, idx, n)[::-1])[::-1]
    src = np.where(valid, idx, np.where(prev >= 0, prev, np.where(nxt < n, nxt, -1)))
    out = np.where((src >= 0)[:, None], phi[np.clip(src, 0, n - 1)], 0.0)
    return np.nan_to_num(out)


def _ik(arm, P, phi, branch):
    """The IK of ``branch`` at phi (N, d): the n = 3 kernel (eps) for the paper's arm, the n-link IK otherwise."""
    if len(arm.links) == 3:
        return inverse.ik(arm, P, phi[:, 0], base=branch[0], elbow=branch[1])
    return nlink.ik_all_n(arm, P, phi, branch=inverse.branch_index(branch))


def _continuous(e, ok):
    """A 1-D angle continuous (unwrapped) on each valid run, starting in (-pi, pi]; NaN elsewhere."""
    e = np.where(ok, e, np.nan)
    for a, b in runs(ok):
        e[a:b] = np.unwrap(e[a:b])
        e[a:b] -= TAU * np.round((e[a] - wrap(e[a])) / TAU)
    return e


def assemble(arm, path, t, points, choice, branch, policy, dt, *, start=None, rate=None, tolerance=0.0, ranges=(),
             params=None, progress=None) -> Trajectory:
    """The :class:`Trajectory` of the policy's ``choice`` on ``branch`` (every n).

    Parameters
    ----------
    arm : ArmModel
    path : Path
    t : ndarray, (N,)
        Sample times (s).
    points : ndarray, (N, 3)
        The targets (m) at t.
    choice : Choice
        The policy's phi (N, d) ((N,) for d = 1), NaN where it has none; its ``hold``
        (the phi at which an invalid sample's IK status is reported, default
        :func:`hold`), ``q`` (the policy's own configurations, used instead of the IK)
        and ``jumps``.
    branch : (base, elbow)
    policy : Policy
        Stored in the trajectory.
    dt : float
        s.
    start : ndarray, (1 + n,), optional
        rad; unlimited joints of the first valid run are shifted by whole turns next to it.
    rate : float, optional
        rad/s; steps where a coordinate of phi moved more than ``rate * dt + tolerance``
        between valid samples are added to the jumps.
    ranges : tuple of (lo, hi) or None
        rad per coordinate of phi (d >= 2: ``phi_range``); phi outside is invalid.
        (For d = 1 ``eps_range`` is already in the exact feasible sets.)
    params : mapping
        What the track recorded, in the JSON form of :class:`TrackInfo` (the trajectory's ``info``).
    progress : callable, optional
        ``progress(text)`` as the IK and the derivatives start.

    Returns
    -------
    Trajectory
    """
    N = t.size
    d = len(arm.links) - 2
    phi = np.asarray(choice.phi, dtype=float)
    if d == 1 and phi.ndim == 1:
        phi = phi[:, None]
    if phi.shape != (N, d):
        raise ValueError(f"{type(policy).__name__}.choose returned phi of shape {phi.shape}, expected {(N, d)}"
                         + (f" or {(N,)}" if d == 1 else ""))
    valid = np.all(np.isfinite(phi), axis=1)
    if choice.hold is None:
        held = hold(phi, valid)
    else:
        held = np.asarray(choice.hold, dtype=float)
        held = held[:, None] if held.ndim == 1 else held
    step = progress if progress is not None else (lambda text: None)
    step("inverse kinematics")
    sol = _ik(arm, points, held, branch)
    ok = valid & sol.ok
    if ranges:
        ok &= in_ranges(held, ranges)
    status = np.array(sol.status, copy=True)
    qs = sol.q
    lim = np.asarray(arm.limits, dtype=float)
    span = lim[:, 1] - lim[:, 0]
    if choice.q is not None:                   # the policy's own configurations (a resolved-rate baseline)
        qs = np.asarray(choice.q, dtype=float)
        w = wrap(np.nan_to_num(qs))
        inside = np.all((span >= FULL_TURN) | ((w >= lim[:, 0] - 1e-9) & (w <= lim[:, 1] + 1e-9)), axis=1)
        ok = valid & np.all(np.isfinite(qs), axis=1) & inside
    for j in range(span.size):                 # a limited joint may not cross its limit gap between samples
        if span[j] < FULL_TURN:
            dq = np.abs(np.diff(qs[:, j]))
            cross = np.flatnonzero((np.nan_to_num(dq) > math.pi) & ok[:-1] & ok[1:]) + 1
            ok[cross] = False
            status[cross] |= status.dtype.type(int(inverse.Status[f"Q{j + 1}_LIMIT"]))
    q = np.ascontiguousarray(np.where(ok[:, None], qs, np.nan))    # C order: the kernels' results follow it
    for a, b in runs(ok):                      # unlimited joints unwrapped along each valid run
        for j in range(span.size):
            if span[j] >= FULL_TURN:
                q[a:b, j] = np.unwrap(q[a:b, j])
    if start is not None and ok[0]:            # unlimited joints next to where the arm is
        a, b = runs(ok)[0]
        q[a:b] += np.where(span >= FULL_TURN, TAU * np.round((start - q[0]) / TAU), 0.0)
    if d >= 2:                                 # the search moves phi within its rate bound: kept as chosen
        phi = np.where(ok[:, None], phi, np.nan)
        eps = phi[:, -1].copy()
    else:                                      # eps (d = 1, the DP's unwrapped grid) or the tool's angle (d = 0)
        e = phi[:, 0] if d == 1 else np.sum(np.where(ok[:, None], q[:, 1:], 0.0), axis=1)
        eps = _continuous(e, ok)
        phi = eps[:, None] if d == 1 else np.zeros((N, 0))
    jumps = tuple(choice.jumps)
    if rate is not None and math.isfinite(rate) and d:
        # steps where phi outran its rate bound (by more than the tolerance): pinned to a boundary
        # of the feasible set that moves faster, or the interval holding it vanished
        moved = np.max(np.abs(np.diff(phi, axis=0)), axis=1)
        fast = ok[:-1] & ok[1:] & (moved > rate * np.diff(t) + tolerance)
        kept = {int(i) for i in jumps if ok[i] and ok[i - 1]}
        jumps = tuple(sorted(kept | {int(i) + 1 for i in np.flatnonzero(fast)}))
    step("derivatives")
    qd = finite_difference(q, t, ok)
    qdd = finite_difference(qd, t, ok)
    M = np.where(ok, forward.manipulability(arm, np.nan_to_num(q)), np.nan)
    return Trajectory(t=t, p=points, q=q, eps=eps, qd=qd, qdd=qdd, valid=ok, status=status, manipulability=M,
                      jumps=jumps, arm=arm, path=path, policy=policy, branch=branch, dt=dt,
                      info=TrackInfo.from_dict(params or {}), phi=phi)
