"""Torque bounds along a path (paper eq. 47: tau_min <= tau <= tau_max): the torques of a trajectory, the eps
that keep them inside the arm's torque limits.

:func:`torque_of` is :attr:`Trajectory.tau`. :func:`torque_cut` is the set of eps (n = 3) and
:func:`torque_ok` the test of phi (n >= 4) whose torque is within the limits; :func:`torque_feasible` cuts a
branch's feasible eps sets (:class:`redkin.planning.feasible.FeasibleSets`) to
the eps whose torque is within ``scale * arm.torque_limits``, judged at every
sample on the eps grid with eps held (q̇ and q̈ of the IK at that eps along the
path, central differences over ``dt``): the DP of the coupled policies then
chooses inside it. Where eps moves, q̈ also has d²eps/dt² terms the cut does not
see; :func:`redkin.planning.track` with ``torque_limits=True`` checks the
trajectory it built and tightens the cut (``scale``) until the torques are
within the limits or it cannot (docs/dynamics.md).
"""
from __future__ import annotations

import numpy as np

from .. import dynamics
from .._numeric.intervals import arc
from ..kinematics import inverse, nlink
from .feasible import FeasibleSets, eps_grid, intersect_sets, pack

__all__ = ["torque_of", "torque_cut", "torque_ok", "torque_feasible", "TORQUE_GRID_STEP"]

#: eps grid (rad) on which the torque cut is judged: 1 deg.
TORQUE_GRID_STEP = 2 * np.pi / 360


def torque_of(arm, q, qd, qdd, ok):
    """Inverse-dynamics torques (N, n + 1) (N m) at the valid samples, NaN elsewhere.

    Examples
    --------
    >>> from redkin import powercube
    >>> z = np.zeros((2, 4))
    >>> torque_of(powercube(), z, z, z, np.array([True, False]))[:, 1].round(3).tolist()
    [62.877, nan]
    """
    out = np.full(q.shape, np.nan)
    if np.any(ok):
        out[ok] = dynamics.inverse_dynamics(arm, q[ok], qd[ok], qdd[ok])
    return out


def torque_cut(arm, path, t, dt, branch, scale=1.0, step=TORQUE_GRID_STEP) -> FeasibleSets:
    """The eps (rad) of every sample whose held-eps torque is within ``scale * arm.torque_limits``: the cut alone.

    ``t`` (N,) s the sample times of ``path``, ``dt`` (s) the central-difference
    step of q̇ and q̈ (eps held at each grid point of ``step`` rad while the end point
    moves along ``path``), ``branch`` (base, elbow), ``scale`` the fraction of the
    limits (< 1 leaves room for eps's own motion). Returns FeasibleSets: the arcs of
    grid cells within the bound (cells of ``step`` around each grid point), empty at a
    sample where none is; :func:`redkin.planning.feasible.combine` intersects it.

    Examples
    --------
    >>> from redkin import powercube, paths
    >>> arm, path = powercube(), paths.eq43()
    >>> cut = torque_cut(arm.with_dynamics(torque_limits=[370, 20, 176, 20.1]), path, path.times(0.5), 0.5, (1, 1))
    >>> cut.counts.tolist(), cut.measure().round(2).tolist()        # q2 within 20 N m: part of the eps circle only
    ([2, 2, 1, 2, 2, 2, 2], [2.72, 1.97, 1.27, 3.12, 3.05, 2.74, 2.72])
    """
    g = eps_grid(step)
    N, G = t.size, g.size
    lim = np.asarray(arm.torque_limits, dtype=float) * scale
    good = np.zeros((N, G), dtype=bool)
    base, elbow = branch
    chunk = max(1, 65536 // G)
    for s in range(0, N, chunk):
        sl = slice(s, min(N, s + chunk))
        ts = t[sl]
        Ps = [path(ts + k * dt) for k in (-1, 0, 1)]
        qs = [inverse.ik(arm, P[:, None, :], np.broadcast_to(g, (P.shape[0], G)), base=base, elbow=elbow)
              for P in Ps]
        good[sl] = _held(arm, qs, dt, lim)
    half = 0.5 * step
    return pack([_cells_to_arcs(g, np.flatnonzero(good[i]), half) for i in range(N)])


def _held(arm, sols, dt, lim):
    """Whether the torque of the IK solutions ``sols`` at t - dt, t, t + dt (the redundant parameters held) is
    within ``lim`` (N m): central differences over ``dt`` for q̇ and q̈, inverse dynamics at t."""
    ok = sols[0].ok & sols[1].ok & sols[2].ok
    q0, q1, q2 = (np.where(ok[..., None], x.q, 0.0) for x in sols)
    dq = np.unwrap(np.stack([q0, q1, q2]), axis=0)
    qd = (dq[2] - dq[0]) / (2 * dt)
    qdd = (dq[2] - 2 * dq[1] + dq[0]) / dt ** 2
    tau = dynamics.inverse_dynamics(arm, q1, qd, qdd)
    return ok & np.all(np.abs(tau) <= lim, axis=-1)


def torque_ok(arm, around, phi, dt, branch, scale=1.0) -> np.ndarray:
    """Whether phi (..., d) rad held at the end points ``around`` = (p(t - dt), p(t), p(t + dt)) keeps the
    torque within ``scale * arm.torque_limits``: eq. (47)'s test for an arm of n >= 4 links, (...) bool.

    Each of ``around`` is (..., 3) m (broadcast against phi's leading shape); ``dt`` s;
    ``branch`` (base, elbow). The IK is :func:`redkin.kinematics.nlink.ik_all_n` on the branch.

    Examples
    --------
    >>> from redkin.models import ArmModel
    >>> arm = ArmModel(0.3, (0.3, 0.3, 0.2, 0.15))
    >>> p = np.array([0.5, 0.0, 0.4])
    >>> around = (p - [0, 0.001, 0], p, p + [0, 0.001, 0])
    >>> torque_ok(arm, around, np.array([[0.0, -0.5], [0.0, -0.5]]), 0.01, (1, 1), np.array([[1.0], [0.01]])).tolist()
    [True, False]
    """
    b = inverse.branch_index(branch)
    sols = [nlink.ik_all_n(arm, p, phi, branch=b) for p in around]
    return _held(arm, sols, dt, np.asarray(arm.torque_limits, dtype=float) * scale)


def torque_feasible(arm, path, t, dt, feasible: FeasibleSets, branch, scale=1.0, step=TORQUE_GRID_STEP):
    """``feasible`` cut to :func:`torque_cut` (same parameters), kept whole where that leaves nothing.

    Returns ``(cut, none)``: the cut FeasibleSets and the samples (N,) bool with a
    non-empty ``feasible`` but no eps within the bound (held eps): where the torque
    bound cannot be met (there ``cut`` is ``feasible``'s set, a preference, not a cut).
    """
    raw = torque_cut(arm, path, t, dt, branch, scale, step)
    none = (intersect_sets(feasible, raw).counts == 0) & (feasible.counts > 0)
    return intersect_sets(feasible, raw, fallback=True), none


def _cells_to_arcs(g, cells, half):
    """Runs of grid cells (circular) as (lo, hi) arcs of ±half around their centres."""
    if cells.size == 0:
        return []
    G = g.size
    if cells.size == G:
        return [(-np.pi, np.pi)]
    arcs = []
    start = prev = int(cells[0])
    for c in cells[1:].tolist() + [None]:
        if c is not None and c == prev + 1:
            prev = c
            continue
        arcs.append([g[start] - half, g[prev] + half])
        if c is not None:
            start = prev = c
    if len(arcs) > 1 and cells[0] == 0 and cells[-1] == G - 1:        # wrap-around run
        first = arcs.pop(0)
        arcs[-1][1] = first[1] + 2 * np.pi
    out = []
    for lo, hi in arcs:
        out += arc(lo, hi)
    return sorted(out)
