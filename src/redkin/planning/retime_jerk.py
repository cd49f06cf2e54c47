"""Time-optimal jerk-limited path velocity on a grid: sequential linear programming (issue 22).

TOPP-RA is second order: it has no jerk constraint. :func:`jerk_profile` solves the third-order problem
on the same gridpoints ``s_0 < ... < s_N`` of one piece of the joint path (rest to rest), after
Consolini, Locatelli, Minari et al., "Time-optimal path tracking for jerk controlled robots" (and Palleschi et
al.'s sequential linear programming for the same problem):

* **Variables** ``x_i = sd(s_i)^2`` (rad^2/s^2), ``x_0 = x_N = 0``. Between gridpoints the path acceleration
  is constant, ``u_i = sdd = (x_{i+1} - x_i) / (2 ds_i)`` (the clock :class:`redkin.planning.retime.Retimed`
  runs); at an interior gridpoint ``x'`` and ``x''`` are the 3-point differences on the non-uniform grid.
* **Speed** ``|q'_j| sqrt(x_i) <= v_j``: an upper bound on each ``x_i``.
* **Acceleration and torque**, both ``|A u + B x + C| <= limit`` (acceleration: ``A = q'``, ``B = q''``,
  ``C = 0``; torque: ``A``, ``B``, ``C`` from three batched inverse-dynamics calls along the path, toppra's form
  ``tau = a sdd + b sd^2 + c``), on every interval at both its ends: linear in x.
* **Jerk** ``qddd = sd (q''' x + 3/2 q'' x' + 1/2 q' x'')``, so ``|qddd_j| <= J_j`` is
  ``|L_j(x)| <= J_j / sqrt(x)`` at each interior gridpoint. ``1/sqrt(x)`` is convex: its tangent at the current
  iterate ``x0`` lies below it, ``J (3/2 x0^(-1/2) - x / (2 x0^(3/2)))``, so the linearised constraint is
  conservative and every iterate is feasible for the discretised problem (and ``x0`` itself is feasible for
  the linearised one).
* **Objective** the duration ``T(x) = sum 2 ds_i / (sqrt(x_i) + sqrt(x_{i+1}))``, convex in x. Each
  iteration solves the LP (``scipy.optimize.linprog``, HiGHS, sparse rows) maximising ``-grad T(x0) . x``
  over the linearised set, then moves from ``x0`` towards the LP's solution by the step that minimises T on
  that segment (inside the convex linearised set: still feasible); stop when T improves by less than
  :data:`TOL`.
* **Start**: the jerk-free TOPP-RA profile scaled down, ``x0 = c x_toppra``, ``c <= 1`` the largest that meets
  the jerk rows (jerk ~ c^(3/2)) and the acceleration and torque rows (``A u + B x`` scale with c).

What is optimal: the LP iterates converge to a local optimum of the discretised, conservatively
linearised problem (the SLP's fixed point); the jerk-free TOPP-RA duration is a lower bound of the
jerk-limited one. The written samples are checked on their own (and slowed down locally where they
exceed, :func:`redkin.planning.retime._warp_pass`): the discretisation between gridpoints is not exact.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["jerk_profile", "path_coefficients", "JerkProfile", "TOL", "MAX_ITER"]

#: Stop when an iteration shortens the duration by less than this fraction.
TOL = 3e-3
#: The most LP iterations per piece.
MAX_ITER = 40
REST = 6.0 ** (4.0 / 3.0) / 4.0
_LINE = np.array([0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0])        # the step sizes tried on the segment x0 -> LP solution


class JerkProfile(NamedTuple):
    """:func:`jerk_profile`'s result: ``sd`` (N+1,) rad/s at the gridpoints, ``duration`` (s), ``iterations``,
    ``start`` (s, the duration of the scaled TOPP-RA start)."""

    sd: np.ndarray
    duration: float
    iterations: int
    start: float


def path_coefficients(arm, path, s, torque):
    """The path's derivatives and the constraint coefficients at gridpoints ``s`` (N+1,) rad.

    ``path(s, nu)`` is the joint path q(s) (its nu-th derivative); returns ``(d1, d2, d3, rows)``: q', q'', q'''
    (N+1, nj) (q''' the 3-point difference of q'' on the grid) and ``rows`` a list of ``(A, B, C, limit)`` of
    ``|A u + B x + C| <= limit`` (each (N+1, nj), limit (nj,)): acceleration, and torque when ``torque`` (nj,)
    is not None (inverse dynamics of ``arm``, toppra's ``a, b, c``).
    """
    from ..dynamics import inverse_dynamics
    q, d1, d2 = path(s), path(s, 1), path(s, 2)
    d3 = np.gradient(d2, s, axis=0)
    rows = [(d1, d2, np.zeros_like(d1))]
    if torque is not None:
        zero = np.zeros_like(q)
        c = inverse_dynamics(arm, q, zero, zero)
        rows.append((inverse_dynamics(arm, q, zero, d1) - c, inverse_dynamics(arm, q, d1, d2) - c, c))
    return d1, d2, d3, rows


def _duration(s, x):
    """T(x) = sum 2 ds / (sqrt(x_i) + sqrt(x_{i+1})) (s), 3 ds / sqrt(x) on an interval from or to rest (one x
    zero: s ~ t^3 there), and its gradient (N+1,) (0 where x = 0)."""
    r = np.sqrt(np.maximum(x, 0.0))
    den = r[:-1] + r[1:]
    ds = np.diff(s) * np.where((r[:-1] > 0) & (r[1:] > 0), 1.0, 1.5)
    with np.errstate(divide="ignore", invalid="ignore"):
        T = float(np.sum(2.0 * ds / den))
        g_int = -2.0 * ds / den ** 2                         # dT/d(r_i + r_{i+1}) per interval
        dr = np.where(r > 0, 0.5 / r, 0.0)
    g = np.zeros_like(x)
    g[:-1] += g_int
    g[1:] += g_int
    return T, np.nan_to_num(g * dr, nan=0.0, neginf=0.0, posinf=0.0)


def _operators(s):
    """Sparse difference operators on grid s (N+1,): forward u = (x_{i+1} - x_i) / (2 ds_i) (N, N+1) and the
    3-point first and second derivatives at the interior gridpoints (N-1, N+1), non-uniform grid."""
    from scipy import sparse
    N = s.size - 1
    h = np.diff(s)
    U = sparse.diags([-0.5 / h, 0.5 / h], [0, 1], shape=(N, N + 1), format="csr")
    h0, h1 = h[:-1], h[1:]
    D1 = sparse.diags([-h1 / (h0 * (h0 + h1)), (h1 - h0) / (h0 * h1), h0 / (h1 * (h0 + h1))], [0, 1, 2],
                      shape=(N - 1, N + 1), format="csr")
    D2 = sparse.diags([2.0 / (h0 * (h0 + h1)), -2.0 / (h0 * h1), 2.0 / (h1 * (h0 + h1))], [0, 1, 2],
                      shape=(N - 1, N + 1), format="csr")
    return U, D1, D2


def _linear_rows(s, rows, cache=None):
    """The acceleration and torque rows ``G x <= h`` (sparse, h (M,)): for every interval, both its ends, every
    joint with a finite limit, both signs. ``cache`` (a dict, optional) keeps G (it does not depend on the
    limits' values) for the next call on the same piece."""
    from scipy import sparse
    N = s.size - 1
    mask = tuple(tuple(np.isfinite(np.broadcast_to(lim, A.shape)[0]).tolist()) for A, B, C, lim in rows)
    G = None if cache is None else cache.get(mask)
    h = []
    if G is None:
        U, _, _ = _operators(s)
        G = []
    for A, B, C, lim in rows:
        L = np.broadcast_to(lim, A.shape)
        for end in (0, 1):                                  # the interval's start and end gridpoint
            k = np.arange(N) + end
            if isinstance(G, list):
                Ek = sparse.csr_matrix((np.ones(N), (np.arange(N), k)), shape=(N, N + 1))
            for j in np.flatnonzero(np.isfinite(L[0])):
                if isinstance(G, list):
                    R = sparse.diags(A[k, j]) @ U + sparse.diags(B[k, j]) @ Ek
                    G += [R, -R]
                h += [L[k, j] - C[k, j], L[k, j] + C[k, j]]
    if isinstance(G, list):
        G = sparse.vstack(G, format="csr") if G else sparse.csr_matrix((0, N + 1))
        if cache is not None:
            cache[mask] = G
    return G, (np.concatenate(h) if h else np.zeros(0))


def _jerk_ops(s, d1, d2, d3, jerk):
    """Per joint with a finite jerk limit ``(L_j, J_j)``: ``L_j x`` (N-1 interior gridpoints) is
    ``q''' x + 3/2 q'' x' + 1/2 q' x''`` there (sparse), the jerk divided by sd."""
    from scipy import sparse
    _, D1, D2 = _operators(s)
    N = s.size - 1
    inner = np.arange(1, N)
    E = sparse.csr_matrix((np.ones(N - 1), (np.arange(N - 1), inner)), shape=(N - 1, N + 1))
    jerk = np.broadcast_to(jerk, d1.shape)
    return [(sparse.diags(d3[inner, j]) @ E + sparse.diags(1.5 * d2[inner, j]) @ D1
             + sparse.diags(0.5 * d1[inner, j]) @ D2, jerk[inner, j])
            for j in np.flatnonzero(np.isfinite(jerk[0]))]


def jerk_profile(s, sd, d1, d2, d3, rows, speed, jerk, cache=None):
    """The time-optimal path velocity within speed, acceleration, torque and jerk limits on grid ``s``, rest to rest.

    Parameters
    ----------
    s : (N+1,) rad
        Gridpoints of one piece of the joint path (increasing), N >= 2.
    sd : (N+1,) rad/s
        A jerk-free profile within the other limits (TOPP-RA's), zero at both ends; the start, scaled down.
    d1, d2, d3 : (N+1, nj)
        q', q'', q''' at the gridpoints; ``rows`` the ``(A, B, C, limit)`` of :func:`path_coefficients`.
    speed : (nj,)
        rad/s (inf: not limited).
    jerk : (nj,) or (N+1, nj)
        rad/s^3 (per gridpoint; inf: not limited). The ``limit`` of a row may be (N+1, nj) too.
    cache : dict, optional
        Keeps the rows' matrices for the next call on the same piece and gridpoints.

    Returns
    -------
    JerkProfile
        ``sd`` zero at both ends, within the discretised limits (module docstring).

    Examples
    --------
    A straight joint path (q' constant, q'' = 0) of 1 rad under 1 rad/s^3 alone: the jerk-limited rest-to-rest
    optimum is ``T = (32 L / J)^(1/3)`` = 3.17 s (jerk +J, -J, +J for T/4, T/2, T/4); the LP on 200
    intervals is within 1 % above it (conservative):

    >>> s = np.linspace(0.0, 1.0, 201)
    >>> d1 = np.ones((201, 1)); z = np.zeros((201, 1))
    >>> sd0 = np.sqrt(np.minimum(s, 1.0 - s))                       # a start (scaled down to the jerk)
    >>> out = jerk_profile(s, sd0, d1, z, z, [], np.array([np.inf]), np.array([1.0]))
    >>> round(out.duration, 2), round(float(32.0 ** (1 / 3)), 2), float(out.sd[0]), float(out.sd[-1])
    (3.19, 3.17, 0.0, 0.0)
    """
    from scipy.optimize import linprog
    from scipy import sparse
    s = np.asarray(s, dtype=float)
    N = s.size - 1
    # speed: x_i <= min_j v_j^2 / q'_j^2
    jerk = np.broadcast_to(np.asarray(jerk, dtype=float), d1.shape)
    with np.errstate(divide="ignore"):
        xmax = np.min(np.where(np.abs(d1) > 0, (speed / np.abs(d1)) ** 2, np.inf), axis=1)
    xmax[[0, -1]] = 0.0
    # leaving (reaching) rest: s = j t^3 / 6 with |q'_j| j <= J_j over the first interval ds_0, which takes
    # 3 ds_0 / sqrt(x_1): x_1 <= 6^(4/3) / 4 (J_j ds_0^2 / |q'_j|)^(2/3) (and the same at the end)
    h = np.diff(s)
    for i, end, ds in ((1, 0, h[0]), (N - 1, N, h[-1])):
        with np.errstate(divide="ignore"):
            b = np.where(np.abs(d1[end]) > 0, REST * (jerk[end] * ds * ds / np.abs(d1[end])) ** (2.0 / 3.0), np.inf)
        xmax[i] = min(xmax[i], float(np.min(b)))
    G, h = _linear_rows(s, rows, cache)
    J = _jerk_ops(s, d1, d2, d3, jerk)
    x = np.minimum(np.asarray(sd, dtype=float) ** 2, xmax)
    x[[0, -1]] = 0.0
    # the start: the largest c <= 1 with c x within the linear rows (they hold at x = 0) and the jerk rows
    c = 1.0
    if G.shape[0]:
        Gx = G @ x
        pos = Gx > 0
        if pos.any():
            c = min(c, float(np.min(np.maximum(h[pos], 0.0) / Gx[pos])))
    r = np.sqrt(x[1:-1])
    for L, Jj in J:
        peak = float(np.max(np.abs(L @ x) * r / Jj))
        if peak > 0:
            c = min(c, peak ** (-2.0 / 3.0))
    x = c * x
    floor = 1e-12 * max(float(x.max()), 1e-300)
    T, g = _duration(s, x)
    T_start = T
    bounds = [(0.0, float(b) if np.isfinite(b) else None) for b in xmax]
    it = 0
    for it in range(1, MAX_ITER + 1):
        x0 = np.maximum(x[1:-1], floor)
        inv = 1.0 / np.sqrt(x0)
        blocks, rhs = [G], [h]
        for L, Jj in J:
            # |L x| <= Jj (3/2 x0^-1/2 - x / (2 x0^3/2)) at the interior gridpoints
            slope = sparse.csr_matrix((0.5 * Jj * inv ** 3, (np.arange(N - 1), np.arange(1, N))),
                                      shape=(N - 1, N + 1))
            blocks += [L + slope, -L + slope]
            rhs += [1.5 * Jj * inv] * 2
        A_ub = sparse.vstack(blocks, format="csr")
        b_ub = np.concatenate(rhs)
        # the jerk rows imply x <= 3 x0 (where a joint's jerk is limited): on that box, a row that cannot reach
        # its bound is left out (most of them: HiGHS' time goes with the rows)
        ub = np.where(np.isfinite(xmax), xmax, np.inf)
        if J:
            ub[1:-1] = np.minimum(ub[1:-1], 3.0 * x0)
        ubf = np.where(np.isfinite(ub), ub, 1e300)
        reach = A_ub.maximum(0) @ ubf
        live = reach > b_ub - 1e-12 * np.abs(b_ub)
        # scaled: y = x / x0 (x0 at the ends: x1's), each row by its largest coefficient
        sc = np.concatenate([[x0[0]], x0, [x0[-1]]])
        A_s = A_ub[live] @ sparse.diags(sc)
        rn = 1.0 / np.maximum(abs(A_s).max(axis=1).toarray().ravel(), 1e-300)
        res = linprog(g * sc, A_ub=sparse.diags(rn) @ A_s, b_ub=b_ub[live] * rn,
                      bounds=np.column_stack([np.zeros(N + 1), ub / sc]),
                      method="highs")
        if res.x is not None:
            res.x = res.x * sc
        if res.status != 0 or res.x is None:
            break
        d = np.asarray(res.x) - x
        d[[0, -1]] = 0.0
        trial = [(_duration(s, x + a * d)[0], a) for a in _LINE]
        T_new, a = min(trial)
        if not T_new < T:
            break
        x = np.maximum(x + a * d, 0.0)
        done = T - T_new <= TOL * T
        T, g = _duration(s, x)
        if done:
            break
    return JerkProfile(np.sqrt(x), T, it, T_start)


def clock_knots(s, sd, breaks):
    """A jerk-limited clock through path velocities ``sd`` (K,) rad/s at gridpoints ``s`` (K,) rad, rest to rest on
    each piece between ``breaks`` (indices: 0, the stop points, K - 1): the knots ``(t, sdd)`` (K,) s, rad/s^2.

    The knot data are those of one smooth motion, so that the quintic Hermite clock through
    (s, sd, sdd) (:class:`redkin.planning.retime.Retimed` with ``sdd``) has the jerk the LP planned: on the
    interior gridpoints of a piece ``x = sd^2`` is the cubic spline of the x_i over s, clamped at
    ``x' = 4 x / (3 ds)`` (leaving rest) and ``-4 x / (3 ds)`` (reaching it); ``sdd = x' / 2``; an interval
    between them takes ``int ds / sqrt(x(s))`` (Gauss-Legendre, 5 points); the first and the last interval
    are ``s = j t^3 / 6`` from (to) rest, ``3 ds / sd`` long (its ``sdd = 2 x / (3 ds)``: the clamp).
    """
    from scipy.interpolate import CubicSpline
    s, sd = np.asarray(s, dtype=float), np.asarray(sd, dtype=float)
    x = sd * sd
    dt = np.zeros(s.size - 1)
    sdd = np.zeros(s.size)
    gx, gw = np.polynomial.legendre.leggauss(5)
    for lo, hi in zip(breaks[:-1], breaks[1:]):
        lo, hi = int(lo), int(hi)
        h = np.diff(s[lo:hi + 1])
        if hi - lo < 2 or not np.all(x[lo + 1:hi] > 0):
            dt[lo:hi] = np.inf
            continue
        a, b = 4.0 * x[lo + 1] / (3.0 * h[0]), -4.0 * x[hi - 1] / (3.0 * h[-1])
        dt[lo], dt[hi - 1] = 3.0 * h[0] / sd[lo + 1], 3.0 * h[-1] / sd[hi - 1]
        if hi - lo == 2:                                   # one interior gridpoint: from rest and back to it
            sdd[lo + 1] = 0.25 * (a + b)
            continue
        xs = CubicSpline(s[lo + 1:hi], x[lo + 1:hi], bc_type=((1, a), (1, b)))
        sdd[lo + 1:hi] = 0.5 * xs(s[lo + 1:hi], 1)
        left, w = s[lo + 1:hi - 1], h[1:-1]
        pts = left[:, None] + 0.5 * w[:, None] * (gx + 1.0)
        xv = np.maximum(xs(pts), 0.25 * np.minimum(x[lo + 1:hi - 1], x[lo + 2:hi])[:, None])
        dt[lo + 1:hi - 1] = 0.5 * w * np.sum(gw / np.sqrt(xv), axis=1)
    return np.concatenate([[0.0], np.cumsum(dt)]), sdd


def refine(s, breaks, least):
    """Gridpoints ``s`` (K,) with each piece between ``breaks`` (indices: 0, the stop points, K - 1) cut into at
    least ``least`` intervals (each of its intervals split evenly): ``(s_fine, breaks_fine)``."""
    out, b = [s[:1]], [0]
    for lo, hi in zip(breaks[:-1], breaks[1:]):
        r = max(1, -(-least // max(int(hi - lo), 1)))
        seg = s[int(lo):int(hi) + 1]
        out.append((seg[:-1, None] + np.diff(seg)[:, None] * (np.arange(1, r + 1) / r)).ravel())
        b.append(b[-1] + r * int(hi - lo))
    return np.concatenate(out), np.array(b)
