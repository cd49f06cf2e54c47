"""The IK solution nearest to a configuration: a certified global minimum over every branch and feasible eps.

"Move to this point from where the arm is now." For a target ``p`` and a seed
configuration ``s`` (the arm's current joint angles), :func:`ik_nearest`
finds the branch ``k`` and the redundant angle ``eps`` in that branch's exact
feasible set ``F_k`` (:func:`redkin.redundancy.redundant_range`) that minimise
the weighted joint distance

* ``norm="l2"`` (default): ``d = sqrt(sum_j w_j delta_j^2)``;
* ``norm="max"``: ``d = max_j w_j |delta_j|``;

with ``delta_j = q_j(eps) - s_j`` and ``q(eps)`` the closed-form IK of the
branch (:func:`redkin.kinematics.ik`). On a joint whose limits span a full
turn or more (no limit; the default ``[-pi, pi]``) the difference is wrapped to
(-pi, pi]: the joint may turn either way. On a limited joint it is the plain
difference: the joint cannot pass through its excluded arc. A seed value
outside a limited joint's range is first replaced by its equivalent +-2 pi
inside the range, if there is one.

Method: interval branch and bound on eps, with rigorous lower bounds
--------------------------------------------------------------------
The feasible set of each branch is a finite union of closed intervals, known
exactly. Each interval, shrunk by ``EDGE`` = 1e-9 rad at each end (so that
``ik`` accepts every point), is cut into cells of at most 1 deg. Every cell's
midpoint and every interval end is evaluated with the IK. ``U`` is the
smallest distance found so far. For a cell ``[a, b]`` of width ``h`` the joint
values are bounded in closed form (paper eqs. 27-34, in the arm plane with the
shoulder A at the origin, the end point D' = (m, n) = R (cos theta, sin theta)
and the wrist C = D' - l4 (cos eps, sin eps)):

1. ``S^2 = |AC|^2 = R^2 + l4^2 - 2 l4 R cos(eps - theta)`` is a sinusoid in
   eps, so its exact range over ``[a, b]`` is known (the ends, plus its
   extremes at ``theta`` and ``theta + pi`` if they fall inside);
2. ``|q3| = arccos((S^2 - l2^2 - l3^2) / (2 l2 l3))`` is monotone in ``S^2``:
   exact range;
3. the shoulder angle ``alpha`` of the triangle (l2, l3, S) is monotone in S
   except at one turning point, ``S = sqrt(l2^2 - l3^2)``: exact range;
4. the direction ``phi`` of AC turns at ``|d phi/d eps| <= l4 / S`` (C moves on
   its circle at speed l4), so ``phi`` is within ``l4 h / (2 S_min)`` of its
   value at the midpoint;
5. ``q2 = phi - elbow alpha``, ``q3 = elbow |q3|`` and ``q4 = eps - q2 - q3``
   by interval arithmetic; q1 does not depend on eps on a branch.

Every range is widened by ``PAD`` = 1e-7 rad for rounding (arccos loses half
its digits next to +-1). Two lower bounds of the distance over the cell follow:

* first order: the distance of the seed to those ranges (per joint the
  wrapped or the plain distance; on a limited joint the range cut to the
  joint's limits, modulo 2 pi);
* second order: with ``D`` the squared distance (``"l2"``), ``D'' <= K`` on the
  cell, where ``K = sum_j 2 w_j (max|q_j'|^2 + max|delta_j| max|q_j''|)`` and
  q', q'' are bounded through the 2-link Jacobian of (q2, q3) (its inverse has
  norm <= sqrt(S^2 + l3^2) / (l2 l3 |sin q3|): the Jacobian bound of the brief);
  the wrap of an unlimited joint at |delta| = pi is a concave corner and keeps
  ``D'' <= K``. Then ``D >= chord - (K/2)(eps - a)(b - eps)`` on the cell, with
  the chord through the values at the cell ends. For ``"max"`` this bound is used
  only where one joint dominates the whole cell and its delta keeps its sign
  (elsewhere the max has convex corners).

``U`` is the smallest distance found so far. A cell whose bound is
``>= U - tol`` cannot hold a point better than ``U - tol`` and is dropped; the
other cells are halved (their midpoints evaluated) and the round repeats until
the remaining cells are at most ``STOP`` = 1e-8 rad wide, their q2 and q3 ranges
too, and (``"l2"``) their bound within ``TOL`` = 1e-10 rad of their end values;
never below ``FLOOR`` = 1e-14 rad. (Next to a stretched or folded elbow
q3 ~ sqrt(eps - eps0): a STOP-wide end cell spans ~sqrt(STOP) = 1e-4 rad in q3
and only the first-order bound applies, so a width in eps alone left gaps of
2e-5 rad there, issue 23.) An interval narrower than 4 EDGE is replaced by its
midpoint, a cell of no width whose bound is its value. Last, a golden-section
search refines the best point next to it.

Proof of coverage: every eps of every feasible interval lies in a cell that was
either dropped with the proof ``bound >= U - tol`` or kept to the end. Hence the
minimum over the whole feasible set is at least
``min(U - tol, min bound of the cells kept)``; the result's ``gap`` is the
returned distance minus that: a certificate, not an estimate. Stated bound:
``gap <= 1e-9`` rad for ``"l2"`` (TOL and rounding) and ``<= 1e-6`` rad for
``"max"``, whose minimum usually sits on a corner where only the first-order
bound and its PAD apply (measured worst over 900 LWA targets, a third at or next
to a stretched or folded elbow: 9.5e-11 and 3.0e-7 rad here, 2.0e-10 and 3.1e-7 rad
with the compiled kernel,
``python benchmarks/bench_nearest.py --gap 300``). The
second-order bound drops all but a few cells round each near-optimal basin per
round; the first-order one covers the reach ends (q3 -> 0 or +-pi, where
|sin q3| -> 0 and K is void; the ranges there shrink like sqrt(h)). Only with the
wrist at the shoulder (S -> 0, possible only if l2 = l3) are both void; those
cells are kept to the end and the gap says so.

Targets, branches and cells are vectorised: one IK call per branch and round.
With Numba the same search runs as one compiled kernel,
:func:`redkin._backend.nearest.nearest_kernel` (depth first per target, these
bounds and the same certificate, plus a third bound from the slopes at the cell
ends and an enclosure of ``D''``, a local minimum found first and whole bases
dropped on their q1 term: its module docstring); this vectorised search is then
its NumPy twin (``REDKIN_NO_NUMBA=1``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, Sequence

import numpy as np

from .._numeric import as_joints, as_points, wrap
from .._numeric.angles import TAU
from .._backend import candidates as CK
from .._backend import nearest as NK
from .._numeric.intervals import EDGE, arc, intersect
from .._typing import ArrayLike, Branch, IntArray
from ..kinematics import inverse
from ..models.arm import ArmModel
from .ranges import candidate_params, redundant_ranges

__all__ = ["NearestSolution", "ik_nearest", "branch_of", "NORMS", "CELL", "STOP", "FLOOR", "TOL", "PAD"]

PI = math.pi
#: The distances ik_nearest minimises.
NORMS = ("l2", "max")
#: Width (rad) of the first cells: 1 deg.
CELL = math.radians(1.0)
#: Cells are halved until they are at most this wide (rad).
STOP = 1e-8
#: Cells are never halved below this width (rad): a few ulps of eps.
FLOOR = 1e-14
#: For ``"l2"``, a cell is halved until its bound is within this much (rad) of the distance at its ends.
TOL = 1e-10
#: Every joint range of a cell is widened by this much (rad) for rounding.
PAD = 1e-7
#: A joint whose limits span at least this much (rad) has no limit: its difference is wrapped.
_FULL_TURN = NK.FULL_TURN
#: The most live cells of one call (bounds the memory; past it the refinement stops and ``gap`` says so).
_MAX_CELLS = 2_000_000
_ROUNDS = 80
#: Halvings of cells already STOP wide, per target, past which they are kept (the kernel's DEEP budget; larger here:
#: this search halves every live cell each round, where the kernel's depth-first one drops more on the way).
_DEEP = 16 * NK.DEEP


@dataclass(frozen=True, eq=False)
class NearestSolution:
    """What :func:`ik_nearest` returns: the nearest configuration per target, with its branch, eps and distance.

    Attributes (``...`` is the broadcast batch shape of ``p`` and ``q_seed``; ``()`` for one target)
    ----------
    q : ndarray, (..., 4)
        rad; the IK solution (:func:`redkin.kinematics.ik` at ``eps`` on ``branch``); NaN where none.
    ok : ndarray of bool, (...)
        False where no allowed branch reaches the target within the limits (and ``eps_range``).
    status : ndarray of uint8, (...)
        :class:`redkin.kinematics.Status` bits of ``q``; where ``ok`` is False, of the seed's
        branch at the seed's eps (why the target cannot be reached).
    eps : ndarray, (...)
        rad in (-pi, pi]; NaN where none.
    distance : ndarray, (...)
        The minimised distance (rad; weighted as given); ``inf`` where none.
    gap : ndarray, (...)
        Certified: ``distance`` exceeds the global minimum by at most this (rad); <= 1e-9 for ``"l2"``,
        <= 1e-6 for ``"max"`` (module docstring).
    index : ndarray of int, (...)
        Index of the branch in :data:`redkin.kinematics.BRANCHES`; -1 where none.
    norm : str
        ``"l2"`` or ``"max"``.
    weights : ndarray, (4,)
    """

    q: np.ndarray
    ok: np.ndarray
    status: np.ndarray
    eps: np.ndarray
    distance: np.ndarray
    gap: np.ndarray
    index: np.ndarray
    norm: str
    weights: np.ndarray

    @classmethod
    def _of(cls, *values) -> "NearestSolution":
        """The solution of these field values in order, without the dataclass __init__'s per-field setattr (the
        single call's cost; the same object)."""
        sol = object.__new__(cls)
        sol.__dict__.update(zip(_FIELDS, values))
        return sol

    @property
    def branch(self) -> tuple[int, ...] | IntArray | None:
        """``(base, elbow)`` for one target (None if unreachable); for a batch an int array (..., 2), 0 where none."""
        b = np.array(inverse.BRANCHES + ((0, 0),))[self.index]
        if self.index.ndim == 0:
            return None if int(self.index) < 0 else tuple(int(v) for v in b)
        return b

    def reasons(self) -> np.ndarray:
        """Text of every status value (same shape as ``status``)."""
        return np.vectorize(inverse.describe, otypes=[object])(self.status)

    def __repr__(self) -> str:
        if self.index.ndim == 0:
            if not bool(self.ok):
                return f"NearestSolution(none: {inverse.describe(int(self.status))})"
            b: Any = self.branch              # a tuple: one reachable target
            return (f"NearestSolution(branch=({b[0]:+d}, {b[1]:+d}), eps={float(self.eps):.6g} rad, "
                    f"q={np.array2string(self.q, precision=6)}, distance={float(self.distance):.6g} rad ({self.norm}))")
        return f"NearestSolution(shape={self.ok.shape}, found={int(self.ok.sum())}/{self.ok.size}, norm={self.norm!r})"


_FIELDS = tuple(f.name for f in fields(NearestSolution))


def branch_of(arm: ArmModel, q: ArrayLike) -> tuple:
    """The IK branch ``(base, elbow)`` a configuration is on, ``q`` (4,) rad.

    ``base`` is +1 where the end point is in front of the base in the arm plane
    of q1 (the m coordinate of eq. 13 is >= 0), ``elbow`` the sign of q3 wrapped
    to (-pi, pi] (+1 at 0).

    Examples
    --------
    >>> from redkin import powercube
    >>> branch_of(powercube(), [0.0, 0.5, -1.0, 0.2]), branch_of(powercube(), [0.0, 2.8, 0.3, 0.2])
    ((1, -1), (-1, 1))
    """
    q = as_joints(q, name="q")
    if q.shape != (4,):
        raise ValueError(f"q must have shape (4,), got {q.shape}")
    l2, l3, l4 = arm.links
    m = l2 * math.cos(q[1]) + l3 * math.cos(q[1] + q[2]) + l4 * math.cos(q[1] + q[2] + q[3])
    return (1 if m >= 0 else -1, 1 if float(wrap(q[2])) >= 0 else -1)


# ---------------------------------------------------------------------------------------------
# distances
# ---------------------------------------------------------------------------------------------
def _seed_into_limits(arm, s, cont):
    """Seeds (n, 4): a limited joint's value outside its limits is replaced by its +-2 pi equivalent inside, if any."""
    lo, hi = arm.limits[:, 0], arm.limits[:, 1]
    out = s.copy()
    w = wrap(s)
    for k in (0.0, -TAU, TAU):
        v = w + k
        fit = ~cont & ((out < lo) | (out > hi)) & (v >= lo) & (v <= hi)
        out = np.where(fit, v, out)
    return out


def _combine(d, w, norm):
    """Per-joint distances d (..., 4) -> the distance measure (squared for l2)."""
    if norm == "l2":
        return np.sum(w * d * d, axis=-1)
    return np.max(w * d, axis=-1)


def _range_distance(lo, hi, s, cont, llo, lhi):
    """Distance from s to the values a joint can take in [lo, hi] (mod 2 pi; cut to [llo, lhi] if limited)."""
    width = hi - lo
    u = np.mod(s - lo, TAU)
    d_cont = np.where((width >= TAU) | (u <= width), 0.0, np.minimum(u - width, TAU - u))
    d_lim = np.full(np.shape(lo), np.inf)
    for k in (-2, -1, 0, 1, 2):
        a = np.maximum(lo + k * TAU, llo)
        b = np.minimum(hi + k * TAU, lhi)
        d = np.where(a <= b, np.maximum(0.0, np.maximum(a - s, s - b)), np.inf)
        d_lim = np.minimum(d_lim, d)
    return np.where(cont, d_cont, d_lim)


# ---------------------------------------------------------------------------------------------
# the search
# ---------------------------------------------------------------------------------------------
class _Problem:
    """The targets, seeds and constants of one ik_nearest call (flat over the batch)."""

    def __init__(self, arm, P, S, w, norm, H1, H2):
        self.arm, self.P, self.S, self.w, self.norm, self.H1, self.H2 = arm, P, S, w, norm, H1, H2
        span = arm.limits[:, 1] - arm.limits[:, 0]
        self.cont = span >= _FULL_TURN
        self.llo = arm.limits[:, 0] - 1e-6
        self.lhi = arm.limits[:, 1] + 1e-6
        pO = inverse.to_base(arm, P)                               # m: base sqrt(r^2 - d^2) - a, per base
        r, n, _ = inverse.planar_target(arm, pO, 1)
        m = np.stack([r, -r if arm.radial_offset == 0.0 else inverse.planar_target(arm, pO, -1)[0]], axis=1)
        self.m, self.n = m, n[:, None]
        self.R = np.hypot(m, self.n)
        self.theta = np.arctan2(self.n, m)

    def evaluate(self, tgt, br, e):
        """The distance measure, q (M, 4) and status at (target, branch, eps) triples."""
        D = np.full(e.shape, np.inf)
        Q = np.full(e.shape + (4,), np.nan)
        ST = np.zeros(e.shape, dtype=np.uint8)
        for k, (b, el) in enumerate(inverse.BRANCHES):
            sel = np.flatnonzero(br == k)
            if not sel.size:
                continue
            i = tgt[sel]
            sol = inverse.ik(self.arm, self.P[i], e[sel], base=b, elbow=el, q1_hint=self.H1[i], q2_hint=self.H2[i])
            delta = sol.q - self.S[i]
            d = np.abs(np.where(self.cont, wrap(delta), delta))
            D[sel] = np.where(sol.ok, _combine(d, self.w, self.norm), np.inf)
            Q[sel], ST[sel] = sol.q, sol.status
        return D, Q, ST

    def lower_bound(self, tgt, br, a, b, Da, Db, q1):
        """A lower bound of the distance measure over each cell [a, b] (see the module docstring).

        ``Da``, ``Db`` are the measure at the cell ends (inf if unknown), ``q1`` the branch's q1.
        """
        l2, l3, l4 = self.arm.links
        bi, elbow = br // 2, np.where(br % 2 == 0, 1.0, -1.0)
        R, th = self.R[tgt, bi], self.theta[tgt, bi]
        m, n = self.m[tgt, bi], self.n[tgt, 0]
        h = b - a
        # 1. S^2 = |AC|^2, a sinusoid in eps: exact range
        ca, cb = np.cos(a - th), np.cos(b - th)
        cmax = np.where(np.mod(th - a, TAU) <= h, 1.0, np.maximum(ca, cb))
        cmin = np.where(np.mod(th + PI - a, TAU) <= h, -1.0, np.minimum(ca, cb))
        k2 = R * R + l4 * l4
        s2lo = np.maximum(k2 - 2 * l4 * R * cmax, 0.0)
        s2hi = np.maximum(k2 - 2 * l4 * R * cmin, 0.0)
        # 2. |q3|, monotone in S^2
        c3 = lambda s2: np.clip((s2 - l2 * l2 - l3 * l3) / (2 * l2 * l3), -1.0, 1.0)  # noqa: E731
        q3lo, q3hi = np.arccos(c3(s2hi)), np.arccos(c3(s2lo))
        # 3. alpha, monotone in S but for one turning point
        kk = l2 * l2 - l3 * l3

        def alpha(S):
            return np.arccos(np.clip((S * S + kk) / (2 * l2 * np.maximum(S, 1e-300)), -1.0, 1.0))

        slo, shi = np.sqrt(s2lo), np.sqrt(s2hi)
        alo_, ahi_ = alpha(slo), alpha(shi)
        alo, ahi = np.minimum(alo_, ahi_), np.maximum(alo_, ahi_)
        if kk > 0:
            turn = math.sqrt(kk)
            inside = (slo <= turn) & (turn <= shi)
            ahi = np.where(inside, np.maximum(ahi, alpha(np.full_like(slo, turn))), ahi)
        # 4. phi, the direction of AC: |d phi / d eps| <= l4 / S
        mid = 0.5 * (a + b)
        phi = np.arctan2(n - l4 * np.sin(mid), m - l4 * np.cos(mid))
        with np.errstate(divide="ignore"):
            r = np.where(slo > 1e-12, l4 * 0.5 * h / slo, np.inf)
        # 5. q2, q3, q4 by interval arithmetic, padded
        lo = np.empty(a.shape + (4,))
        hi = np.empty(a.shape + (4,))
        lo[:, 0] = hi[:, 0] = q1
        lo[:, 1] = np.where(elbow > 0, phi - r - ahi, phi - r + alo) - PAD
        hi[:, 1] = np.where(elbow > 0, phi + r - alo, phi + r + ahi) + PAD
        lo[:, 2] = np.where(elbow > 0, q3lo, -q3hi) - PAD
        hi[:, 2] = np.where(elbow > 0, q3hi, -q3lo) + PAD
        lo[:, 3] = a - hi[:, 1] - hi[:, 2] - PAD
        hi[:, 3] = b - lo[:, 1] - lo[:, 2] + PAD
        bad = ~(np.isfinite(lo) & np.isfinite(hi))
        lo, hi = np.where(bad, 0.0, lo), np.where(bad, TAU, hi)
        S = self.S[tgt]
        near = np.empty(lo.shape)                       # distance from the seed to each joint's range
        far = np.empty(lo.shape)                        # largest |delta| over the range
        for j in range(4):
            near[:, j] = _range_distance(lo[:, j], hi[:, j], S[:, j], self.cont[j], self.llo[j], self.lhi[j])
            if self.cont[j]:
                u = np.mod(S[:, j] + PI - lo[:, j], TAU)            # does the range hold the far side, s + pi?
                kink = (hi[:, j] - lo[:, j] >= TAU) | (u <= hi[:, j] - lo[:, j])
                far[:, j] = np.where(kink, np.inf, np.maximum(np.abs(wrap(lo[:, j] - S[:, j])),
                                                              np.abs(wrap(hi[:, j] - S[:, j]))))
            else:                                               # the values are the range + 2 pi k inside the limits
                fl = np.full(lo.shape[0], -np.inf)
                for k in (-2, -1, 0, 1, 2):
                    x = np.maximum(lo[:, j] + k * TAU, self.llo[j])
                    y = np.minimum(hi[:, j] + k * TAU, self.lhi[j])
                    fl = np.maximum(fl, np.where(x <= y, np.maximum(np.abs(x - S[:, j]), np.abs(y - S[:, j])), -np.inf))
                far[:, j] = np.where(np.isfinite(fl), fl, np.inf)
        q1_unknown = np.isnan(q1)
        near[:, 0] = np.where(q1_unknown, 0.0, near[:, 0])
        lb1 = _combine(near, self.w, self.norm)
        # second order: D'' <= K on the cell, with q' and q'' bounded through the 2-link Jacobian of
        # (q2, q3): ||J2^-1|| <= sqrt(S^2 + l3^2) / (l2 l3 |sin q3|), ||(q2', q3')|| <= l4 ||J2^-1|| = B1,
        # |q4'| <= 1 + sqrt(2) B1, ||(q2'', q3'')|| <= ||J2^-1|| (l4 + (l2 + 2 l3) B1^2) = B2, |q4''| <= sqrt(2) B2
        s3 = np.maximum(np.minimum(np.sin(np.clip(q3lo - PAD, 0.0, PI)), np.sin(np.clip(q3hi + PAD, 0.0, PI))), 0.0)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            jinv = np.where(s3 > 1e-9, np.sqrt(s2hi + l3 * l3) / (l2 * l3 * s3), np.inf)
            b1 = l4 * jinv
            b2 = jinv * (l4 + (l2 + 2 * l3) * b1 * b1)
            zero = np.zeros_like(b1)
            d1 = np.stack([zero, b1, b1, 1 + math.sqrt(2) * b1], axis=-1)
            d2 = np.stack([zero, b2, b2, math.sqrt(2) * b2], axis=-1)
            w = self.w
            if self.norm == "l2":
                # D = sum w delta^2: D'' = sum 2 w (q'^2 + delta q''); the wrap of an unlimited joint at
                # |delta| = pi is a concave corner, which keeps D'' <= K
                K = np.sum(np.where(w > 0, 2 * w * (d1 * d1 + far * d2), 0.0), axis=-1)
            else:
                # D = max w |delta| has convex corners (delta = 0, where the max changes joint): a bound
                # only where one joint dominates the whole cell and its delta keeps its sign
                wn, wf = w * near, np.where(w > 0, w * far, 0.0)
                jm = np.argmax(wn, axis=-1)
                rows = np.arange(jm.size)
                wf_other = np.where(np.arange(4) == jm[:, None], -np.inf, wf).max(axis=-1)
                smooth = (wn[rows, jm] >= wf_other) & (near[rows, jm] > 0)
                K = np.where(smooth, w[jm] * d2[rows, jm], np.inf)
            K = np.nan_to_num(K, nan=np.inf, posinf=np.inf)
            # min over [a, b] of the chord minus (K/2)(e - a)(b - e)
            slope = (Db - Da) / np.where(h > 0, h, 1.0)
            x = np.clip(0.5 * h - slope / np.where(K > 0, K, 1.0), 0.0, h)
            x = np.where(K > 0, x, np.where(Db < Da, h, 0.0))
            lb2 = Da + (slope - 0.5 * K * h) * x + 0.5 * K * x * x          # the vertex, clipped to the cell
            known = np.isfinite(K) & np.isfinite(Da) & np.isfinite(Db)
            lb2 = np.where(known, lb2 - (1e-14 * np.abs(Da) + 1e-30), -np.inf)
        spread = np.max(hi[:, 1:3] - lo[:, 1:3], axis=-1) - 2 * PAD      # the widest range of q2, q3 (rad)
        # a cell of no width (an interval narrower than 4 EDGE, replaced by its midpoint) holds one point
        lb = np.where(h > 0, np.maximum(lb1, lb2), np.minimum(Da, Db))
        return lb, spread


def _update(best, tgt, br, e, D, ivlo, ivhi):
    """Keep, per target, the smallest D seen: best = (U, e, k, ivlo, ivhi) arrays, updated in place."""
    U = best[0]
    better = D < U[tgt]
    if not better.any():
        return
    tgt, br, e, D, ivlo, ivhi = (v[better] for v in (tgt, br, e, D, ivlo, ivhi))
    order = np.lexsort((D, tgt))
    tg = tgt[order]
    first = np.concatenate([[True], tg[1:] != tg[:-1]])
    o = order[first]
    t = tgt[o]
    keep = D[o] < U[t]
    o, t = o[keep], t[keep]
    for arr, val in zip(best, (D, e, br, ivlo, ivhi)):
        arr[t] = val[o]


def _golden(prob, tgt, br, a, b, iterations=24):
    """Golden-section minimisation of the distance measure on [a, b] per row."""
    r = (math.sqrt(5) - 1) / 2
    c, d = b - r * (b - a), a + r * (b - a)
    fc = prob.evaluate(tgt, br, c)[0]
    fd = prob.evaluate(tgt, br, d)[0]
    for _ in range(iterations):
        left = fc <= fd
        b = np.where(left, d, b)
        a = np.where(left, a, c)
        nc = np.where(left, b - r * (b - a), d)
        nd = np.where(left, c, a + r * (b - a))
        fnew = prob.evaluate(tgt, br, np.where(left, nc, nd))[0]
        fc, fd = np.where(left, fnew, fd), np.where(left, fc, fnew)
        c, d = nc, nd
    e = np.where(fc <= fd, c, d)
    return e, np.minimum(fc, fd)


def _allowed(branches) -> list[int]:
    if branches is None or (isinstance(branches, str) and branches == "all"):
        return list(range(4))
    if isinstance(branches, (int, np.integer)) or (isinstance(branches, tuple) and len(branches) == 2
                                                   and all(isinstance(v, (int, np.integer)) for v in branches)
                                                   and set(branches) <= {1, -1}):
        return [inverse.branch_index(branches)]
    ks = sorted({inverse.branch_index(b) for b in branches})
    if not ks:
        raise ValueError("branches is empty")
    return ks


def ik_nearest(arm: ArmModel, p: ArrayLike, q_seed: ArrayLike, weights: ArrayLike | None = None, norm: str = "l2",
               branches: Branch | str | Sequence[Branch] = "all", eps_range: tuple[float, float] | None = None,
               q1_hint: ArrayLike | None = None, q2_hint: ArrayLike | None = None, *,
               _twin: bool = False) -> NearestSolution:
    """The IK solution nearest to ``q_seed``: the global minimum over every branch and the whole feasible eps set.

    Parameters
    ----------
    arm : ArmModel
    p : array_like, (..., 3)
        Target end points D (m), base frame.
    q_seed : array_like, (..., 4)
        The configuration to stay near, e.g. where the arm is now (rad);
        broadcast against ``p[..., 0]``.
    weights : array_like, (4,), optional
        ``w_j >= 0`` per joint (default 1): e.g. ``(3, 1, 1, 1)`` to move the
        base less.
    norm : {"l2", "max"}
        ``"l2"``: ``sqrt(sum_j w_j delta_j^2)``; ``"max"``: ``max_j w_j |delta_j|``
        (module docstring: wrapped differences on unlimited joints, plain ones
        on limited joints).
    branches : "all", (base, elbow), index or a list of them
        The IK branches searched (default all four).
    eps_range : (lo, hi), optional
        rad; only eps in this range (mod 2 pi), e.g. ``(-0.35, 0.35)`` for the
        tool within 20 deg of horizontal.
    q1_hint, q2_hint : array_like, optional
        The free joint on the base axis / with the wrist at the shoulder
        (rad); default the seed's own q1 / q2 (in the limits): staying put.

    Returns
    -------
    NearestSolution
        ``q`` (..., 4), ``ok``, ``status``, ``eps``, ``distance``, ``gap``
        (the certified bound on the distance to the true minimum), ``index`` /
        ``branch``. Unreachable targets are not errors: ``ok`` is False.

    Examples
    --------
    >>> from redkin import powercube
    >>> arm = powercube("lwa")
    >>> q_now = [0.1, 0.9, -1.2, -0.4]
    >>> sol = ik_nearest(arm, [0.45, 0.0, 0.35], q_now)
    >>> sol.branch, round(float(sol.eps), 4), round(float(sol.distance), 4), bool(sol.gap < 1e-6)
    ((1, -1), -1.0559, 0.7566, True)
    >>> bool(np.allclose(arm.position(sol.q), [0.45, 0.0, 0.35]))
    True
    """
    P = as_points(p)
    S = as_joints(q_seed, name="q_seed")
    if norm not in NORMS:
        raise ValueError(f"norm must be one of {', '.join(map(repr, NORMS))}, got {norm!r}")
    w = _ONES if weights is None else np.array(weights, dtype=float)
    if weights is not None and (w.shape != (4,) or not np.all(np.isfinite(w)) or np.any(w < 0)):
        raise ValueError(f"weights must be 4 finite values >= 0, got {weights!r}")
    ks = _allowed(branches)
    restrict = None if eps_range is None else arc(*eps_range)
    compiled = NK.nearest_compiled is not None and not _twin
    if compiled and P.shape == (3,) and S.shape == (4,) and q1_hint is None and q2_hint is None:
        return _one(arm, P, S, w, norm, ks, restrict)
    shape = P.shape[:-1]
    if S.shape[:-1] != shape:
        try:
            shape = np.broadcast_shapes(shape, S.shape[:-1])
        except ValueError:
            raise ValueError(f"p {P.shape} and q_seed {S.shape} do not broadcast") from None
        P = np.broadcast_to(P, shape + (3,))
        S = np.broadcast_to(S, shape + (4,))
    N = math.prod(shape)
    P = np.ascontiguousarray(P.reshape(N, 3))
    lim = arm.limits

    def hint(v, j):
        if v is None:
            return np.empty(N) if compiled else np.clip(S[:, j], lim[j, 0], lim[j, 1])
        h = np.asarray(v, dtype=float)
        if not np.all(np.isfinite(h)):
            raise ValueError(f"q{j + 1}_hint contains NaN or infinity")
        return np.array(np.broadcast_to(h, shape).reshape(N), dtype=float)   # a writable copy (the kernel writes)

    if compiled:                                          # the kernel fits the seeds and sets the default hints
        S = np.array(S.reshape(N, 4), dtype=float, order="C")
        H1, H2 = hint(q1_hint, 0), hint(q2_hint, 1)
        out = _search_compiled(arm, P, S, w, norm, ks, restrict, H1, H2, _GIVEN[q1_hint is not None, q2_hint is not None])
    else:
        S = _seed_into_limits(arm, S.reshape(N, 4), _unlimited(arm))
        H1, H2 = hint(q1_hint, 0), hint(q2_hint, 1)
        out = _search(arm, P, S, w, norm, ks, restrict, H1, H2)
    q, found, status, eps, dist, gap, K = out
    if not found.all():                                   # why not: the seed's branch at the seed's eps
        for i in np.flatnonzero(~found):
            status[i] = _why_not(arm, P[i], S[i], H1[i], H2[i], ks)
    return NearestSolution(q.reshape(shape + (4,)), found.reshape(shape), status.reshape(shape),
                           eps.reshape(shape), dist.reshape(shape), gap.reshape(shape), K.reshape(shape), norm, w)


def _one(arm, P, S, w, norm, ks, restrict):
    """:func:`ik_nearest` of one target P (3,) and seed S (4,), default hints, compiled: the same kernel and numbers
    without the broadcasting and reshaping of a batch."""
    S = np.array(S, dtype=float).reshape(1, 4)          # a copy: the kernel fits it in place
    H = np.empty(2)
    H1, H2 = H[:1], H[1:]
    P = P.reshape(1, 3)
    q, found, status, eps, dist, gap, K = _search_compiled(arm, P, S, w, norm, ks, restrict, H1, H2, _GIVEN[False, False])
    if not found[0]:
        status[0] = _why_not(arm, P[0], S[0], H1[0], H2[0], ks)
    e = ()
    return NearestSolution._of(q.reshape(4), found.reshape(e), status.reshape(e), eps.reshape(e), dist.reshape(e),
                               gap.reshape(e), K.reshape(e), norm, w)


def _why_not(arm, p, s, h1, h2, ks):
    """The status of an unreachable target p (3,): the IK's on the seed s's branch (if allowed) at the seed's eps."""
    bk = inverse.branch_index(branch_of(arm, s))
    b_, e_ = inverse.BRANCHES[bk if bk in ks else ks[0]]
    return inverse.ik(arm, p, float(wrap(s[1:].sum())), base=b_, elbow=e_, q1_hint=h1, q2_hint=h2).status


_ONES = np.ones(4)
_ONES.setflags(write=False)
_ALLOWED_ALL = np.ones(4, dtype=bool)
_NO_RESTRICTION = np.zeros(3)
#: The kernel's ``given`` flags (q1_hint, q2_hint given), read-only.
_GIVEN = {(g1, g2): np.array([g1, g2]) for g1 in (False, True) for g2 in (False, True)}
for _v in _GIVEN.values():
    _v.setflags(write=False)


def _unlimited(arm):
    """The arm's joints (4,) bool whose limits span a full turn or more (no limit: their difference is wrapped)."""
    return (arm.limits[:, 1] - arm.limits[:, 0]) >= _FULL_TURN


_CONSTS: dict = {}


def _kernel_consts(arm):
    """The arm's constants of the compiled kernel: (packed geometry, q2's default hint, rho2, cos alpha, sin alpha,
    delta2), kept for the last few arms (an arm is immutable)."""
    hit = _CONSTS.get(id(arm))
    if hit is not None and hit[0] is arm:
        return hit[1]
    rho2, alpha, delta2 = candidate_params(arm, False)   # (raises for n != 3)
    ca, sa = CK.trig(alpha)
    v = (arm.packed, arm.default_hints[1], rho2, ca, sa, delta2)
    if len(_CONSTS) >= 16:
        _CONSTS.clear()
    _CONSTS[id(arm)] = (arm, v)                            # holds the arm, so its id is not reused while cached
    return v


def _search_compiled(arm, P, S, w, norm, ks, restrict, H1, H2, given):
    """:func:`_search` by the compiled kernel (:func:`redkin._backend.nearest.nearest_kernel`, one call): the same
    tuple. S (N, 4) (a C-contiguous copy) gets the seeds fitted into the limits, H1, H2 (N,) the default hints
    unless ``given`` (2,) bool."""
    N = P.shape[0]
    geo, h2a, rho2, ca, sa, delta2 = _kernel_consts(arm)
    allowed = _ALLOWED_ALL if len(ks) == 4 else np.array([k in ks for k in range(4)])
    rs = _NO_RESTRICTION if restrict is None or restrict[0][1] - restrict[0][0] >= TAU else \
        np.array([1.0, restrict[0][0], restrict[0][1]])
    F = np.empty((4, N))                                  # distance, gap, eps, branch index
    q = np.empty((N, 4))
    K, status = np.empty(N, dtype=np.int64), np.empty(N, dtype=np.uint8)
    NK.nearest_compiled(np.ascontiguousarray(inverse.to_base(arm, P), dtype=float), S, H1, H2,  # type: ignore[misc]
                        given, geo, w, norm == "max", allowed, rs, h2a, rho2, ca, sa, delta2, F[0], F[1], F[2], K, q,
                        status)
    return q, K >= 0, status, F[2], F[0], F[1], K


def _search(arm, P, S, w, norm, ks, restrict, H1, H2):
    """The vectorised search (the NumPy twin of the compiled kernel): (q, found, status, eps, distance, gap, index)."""
    N = P.shape[0]
    prob = _Problem(arm, P, S, w, norm, H1, H2)

    # the cells: every feasible interval (shrunk by EDGE) of every allowed branch, cut into <= CELL
    rows = []                                             # (target, branch, lo, hi)
    for i, rr in enumerate(redundant_ranges(arm, P, q1_hint=H1)):
        for k in ks:
            ivs = rr.sets[k] if restrict is None else intersect(rr.sets[k], restrict)
            for lo, hi in ivs:
                if hi - lo < TAU - 4 * EDGE:
                    lo, hi = (lo + EDGE, hi - EDGE) if hi - lo > 4 * EDGE else (0.5 * (lo + hi),) * 2
                rows.append((i, k, lo, hi))
    best = [np.full(N, np.inf), np.full(N, np.nan), np.full(N, -1), np.full(N, np.nan), np.full(N, np.nan)]
    lower = np.full(N, np.inf)                            # min LB of the cells kept to the end
    width = np.zeros(N)                                   # the final cell width per target (for the polish)
    deep = np.zeros(N, dtype=np.int64)                    # halvings of cells already STOP wide, per target
    if rows:
        R = np.array(rows)
        rt, rk, rlo, rhi = R[:, 0].astype(int), R[:, 1].astype(int), R[:, 2], R[:, 3]
        cnt = np.maximum(1, np.ceil((rhi - rlo) / CELL).astype(int))
        # the cell boundaries of every interval, evaluated once
        nb = cnt + 1
        idx = np.repeat(np.arange(len(rows)), nb)
        j = np.arange(idx.size) - np.repeat(np.cumsum(nb) - nb, nb)
        step = (rhi - rlo) / cnt
        g = np.where(j == cnt[idx], rhi[idx], rlo[idx] + step[idx] * j)
        Dg, Qg, _ = prob.evaluate(rt[idx], rk[idx], g)
        _update(best, rt[idx], rk[idx], g, Dg, rlo[idx], rhi[idx])
        ok1 = np.isfinite(Qg[:, 0])
        q1 = np.full((N, 4), np.nan)
        q1[rt[idx][ok1], rk[idx][ok1]] = Qg[ok1, 0]
        first = np.ones(idx.size, dtype=bool)
        first[np.cumsum(nb) - 1] = False                  # a cell starts at every boundary but the last
        a, Da = g[first], Dg[first]
        b, Db = g[1:][first[:-1]], Dg[1:][first[:-1]]
        cell = idx[first]
        tgt, br, ivlo, ivhi = rt[cell], rk[cell], rlo[cell], rhi[cell]
        for _ in range(_ROUNDS):
            LB, spread = prob.lower_bound(tgt, br, a, b, Da, Db, q1[tgt, br])
            U = best[0][tgt]
            keep = LB < U - (1e-30 + 1e-12 * np.where(U < np.inf, U, 0.0))     # no incumbent (U = inf): kept
            # a cell is small enough when it is STOP wide in eps AND its q2, q3 ranges are STOP wide too: next to
            # a stretched or folded elbow q3 ~ sqrt(eps - e0), so a STOP-wide cell still spans ~sqrt(STOP) in q3
            # there and its first-order bound is that loose; such cells are halved further (down to FLOOR)
            narrow = ((b - a) <= STOP) & ~(spread > STOP)
            if norm == "l2":        # and (l2) its bound is within TOL of its end values: the gap is then <= TOL
                narrow &= np.minimum(Da, Db) - LB <= 2 * np.sqrt(U) * TOL + TOL * TOL
            narrow |= (b - a) <= FLOOR
            done = keep & narrow
            np.minimum.at(lower, tgt[done], LB[done])
            np.maximum.at(width, tgt[done], (b - a)[done])
            split = keep & ~narrow
            fine = split & ((b - a) <= STOP)              # past STOP: at most DEEP halvings per target (the kernel's
            if fine.any():                                # budget; then kept, and the gap says so)
                np.add.at(deep, tgt[fine], 1)
                over = fine & (deep[tgt] > _DEEP)
                np.minimum.at(lower, tgt[over], LB[over])
                np.maximum.at(width, tgt[over], (b - a)[over])
                split &= ~over
            if not split.any():
                break
            if 2 * int(split.sum()) > _MAX_CELLS:         # past the memory bound: stop refining, say so in gap
                np.minimum.at(lower, tgt[split], LB[split])
                np.maximum.at(width, tgt[split], (b - a)[split])
                break
            tgt, br, ivlo, ivhi, a, b, Da, Db = (v[split] for v in (tgt, br, ivlo, ivhi, a, b, Da, Db))
            mid = 0.5 * (a + b)
            Dm, Qm, _ = prob.evaluate(tgt, br, mid)
            _update(best, tgt, br, mid, Dm, ivlo, ivhi)
            tgt, br, ivlo, ivhi = (np.concatenate([v, v]) for v in (tgt, br, ivlo, ivhi))
            a, b = np.concatenate([a, mid]), np.concatenate([mid, b])
            Da, Db = np.concatenate([Da, Dm]), np.concatenate([Dm, Db])
    U_bb = best[0].copy()
    found = np.isfinite(U_bb)
    f = np.flatnonzero(found)
    if f.size:                                            # polish: golden section next to the best point
        h = 4 * np.maximum(width[f], STOP)
        lo_w = np.maximum(best[3][f], best[1][f] - h)
        hi_w = np.minimum(best[4][f], best[1][f] + h)
        e1, D1 = _golden(prob, f, best[2][f].astype(int), lo_w, hi_w)
        _update(best, f, best[2][f].astype(int), e1, D1, best[3][f], best[4][f])
    U, E, K = best[0], best[1], best[2].astype(int)
    q = np.full((N, 4), np.nan)
    status = np.zeros(N, dtype=np.uint8)
    if f.size:
        _, Qf, STf = prob.evaluate(f, K[f], E[f])
        q[f], status[f] = Qf, STf
    with np.errstate(invalid="ignore"):
        bound = np.minimum(U_bb - (1e-30 + 1e-12 * U_bb), lower)
        if norm == "l2":
            dist = np.sqrt(U)
            gap = dist - np.sqrt(np.maximum(bound, 0.0))
        else:
            dist, gap = U, U - np.maximum(bound, 0.0)
    gap = np.where(found, np.maximum(gap, 0.0), np.nan)
    eps = np.where(found, wrap(np.nan_to_num(E)), np.nan)
    return q, found, status, eps, np.where(found, dist, np.inf), gap, np.where(found, K, -1)
