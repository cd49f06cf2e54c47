"""Redundant space: the exact feasible set of the redundant angle eps for a target (paper §3).

For a fixed end point D the arm keeps one degree of freedom, the angle
``eps = q2 + q3 + q4`` of the last link to the horizontal (eq. 33). Sweeping eps
moves the wrist C = D - l4 (cos eps, sin eps) round a circle of radius l4 about
D and the elbow B round a circle of radius l2 about the shoulder A (Fig. 5):
that family of configurations is the arm's *self-motion*, its *redundant
space*. This module computes, for each IK branch ``(base, elbow)`` of
:func:`redkin.inverse.ik_all`, the set of eps for which that branch is valid
(reachable and within the joint limits), in closed form.

Method (see ``docs/redundancy.md``). In the arm plane, relative to A, the end
point is D' = (m, n) with m = base * sqrt(x^2 + y^2), n = z - l1 (eqs. 36-37).
A branch changes validity only where one of these happens, each solved in
closed form:

* reach (eqs. 29-31): ``|AC|^2 = |D'|^2 + l4^2 - 2 l4 D'.(cos eps, sin eps)``
  equals ``(l2 + l3)^2`` or ``(l2 - l3)^2``; a sinusoid in eps, so
  ``eps = theta_D +- acos((|D'|^2 + l4^2 - rho^2) / (2 l4 |D'|))``;
* q3 at a limit: ``cos q3`` fixes |AC|: the same equation;
* q2 at a limit fixes B = l2 (cos q2, sin q2); C lies on the circle of radius
  l3 about B and of radius l4 about D: ``eps = beta +- acos((|BD|^2 + l4^2 - l3^2) / (2 l4 |BD|))``
  with beta the direction of D - B;
* q4 at a limit fixes ``|BD|^2 = l3^2 + l4^2 + 2 l3 l4 cos q4``; B is on the
  circle of radius l2 about A and of radius |BD| about D, then as for q2;
* q1 does not depend on eps: a branch whose base angle is outside the q1
  limits is empty.

The candidate ends are sorted round the circle, the validity of the core
:func:`redkin.inverse.ik` is tested at the midpoint of every arc between
consecutive candidates, and valid arcs are merged. Joint limits and the reach
use the core's tolerances (``REACH_TOL``, ``LIMIT_TOL``), so the ends agree with
the validity of ``ik`` to rounding.

Conventions
-----------
* An interval is a closed ``(lo, hi)`` (rad) with ``lo`` in (-pi, pi] and
  ``lo <= hi <= lo + 2 pi``; an interval through eps = pi is ONE interval with
  ``hi > pi``; a branch's intervals are sorted by ``lo`` and disjoint.
* The full circle is ``(pi, 3 pi)``: it starts at eps = -pi, written pi in the
  (-pi, pi] convention of :func:`redkin.inverse.wrap`.
* Sets are reported up to points of measure zero: an isolated feasible eps
  (a tangency) is not listed. Where the core's tolerance widens such a point
  into a sliver it is listed as ``ik`` sees it: at full stretch (|AD| = l2 +
  l3 + l4) the set is ``[-3.3e-7, 3.3e-7]`` rad about the stretched eps.
* Unreachable targets give empty sets, not errors.
* Target on the base axis (x = y = 0): q1 is free; as in ``ik_all`` it is taken
  from the ``q1`` hint (default 0) for ``base=+1`` and hint + pi for
  ``base=-1``. Both base branches then solve the same planar problem (m = 0),
  so their eps sets are equal unless the q1 limits reject one of the two base
  angles.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from . import _kernels as K
from . import inverse

__all__ = ["RedundantRange", "JointRanges", "redundant_range", "redundant_ranges", "self_motion",
           "joint_ranges", "redundancy_map", "FULL_CIRCLE"]

PI = math.pi
TAU = 2.0 * math.pi
#: The full circle of eps as one interval (starts at -pi, written pi).
FULL_CIRCLE = (PI, 3.0 * PI)
_ARG_TOL = 1e-9     # acos arguments this far beyond +-1 (rounding at a tangency) are clipped
_MERGE = 1e-10      # joint_ranges: special points closer than this (rad) are one point
_CHUNK = 16384      # targets per vectorised block in the batch functions
_BASES = (1, -1)


def _points(p, name="p"):
    p = np.asarray(p, dtype=float)
    if p.ndim == 0 or p.shape[-1] != 3:
        raise ValueError(f"{name} must have shape (..., 3), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{name} contains NaN or infinity")
    return p


# ---------------------------------------------------------------------------------------------
# closed-form candidate ends
# ---------------------------------------------------------------------------------------------
def _acos(c):
    return np.arccos(np.where(np.abs(c) <= 1.0 + _ARG_TOL, np.clip(c, -1.0, 1.0), np.nan))


def _by_wrist_distance(arm, R, th, rho2):
    """eps with |AC(eps)|^2 = rho2: ``cos(eps - theta_D) = (R^2 + l4^2 - rho2) / (2 l4 R)``."""
    l4 = arm.links[2]
    a = _acos((R * R + l4 * l4 - rho2) / (2.0 * l4 * R))
    return np.concatenate([th + a, th - a], axis=-1)


def _by_elbow_angle(arm, m, n, alpha):
    """eps with q2 = alpha: B = l2 (cos, sin) alpha; C on circle(B, l3) and circle(D, l4)."""
    l2, l3, l4 = arm.links
    vx, vy = m - l2 * np.cos(alpha), n - l2 * np.sin(alpha)
    d2 = vx * vx + vy * vy
    beta = np.arctan2(vy, vx)
    g = _acos((d2 + l4 * l4 - l3 * l3) / (2.0 * l4 * np.sqrt(d2)))
    return np.concatenate([beta + g, beta - g], axis=-1)


def _by_elbow_distance(arm, m, n, R, th, delta2):
    """eps with |BD|^2 = delta2: B on circle(A, l2) and circle(D, |BD|), then as q2 = angle of B."""
    l2 = arm.links[0]
    a = _acos((R * R + l2 * l2 - delta2) / (2.0 * l2 * R))
    return _by_elbow_angle(arm, m, n, np.concatenate([th + a, th - a], axis=-1))


def _candidate_params(arm, full):
    """The constants of the candidate equations: rho2 (|AC|^2), alpha (q2), delta2 (|BD|^2)."""
    l2, l3, l4 = arm.links
    lo, hi = arm.limits[:, 0] - K.LIMIT_TOL, arm.limits[:, 1] + K.LIMIT_TOL
    narrow = (hi - lo) < TAU
    s, p = l2 * l2 + l3 * l3, 2.0 * l2 * l3
    rho2 = [s + p * (1.0 + K.REACH_TOL), s - p * (1.0 + K.REACH_TOL)]          # reach, eqs. (29)-(31)
    if full or narrow[2]:
        rho2 += [s + p * math.cos(lo[2]), s + p * math.cos(hi[2])]           # q3 at a limit
    alpha = [lo[1], hi[1]] if full or narrow[1] else []                      # q2 at a limit
    if full:
        alpha.append(PI)                                                     # q2 wraps
    s4, p4 = l3 * l3 + l4 * l4, 2.0 * l3 * l4
    delta2 = [s4 + p4 * math.cos(lo[3]), s4 + p4 * math.cos(hi[3])] if full or narrow[3] else []
    if full:
        delta2 += [(l3 + l4) ** 2, (l3 - l4) ** 2]                           # q4 = 0, pi: q2 stationary
    return np.array(rho2), np.array(alpha), np.array(delta2)


def _candidates_numpy(arm, P, full):
    rho2, alpha, delta2 = _candidate_params(arm, full)
    r = np.hypot(P[:, 0:1], P[:, 1:2])
    n = P[:, 2:3] - arm.base_height
    R = np.hypot(r, n)
    out = []
    with np.errstate(divide="ignore", invalid="ignore"):
        for b in _BASES:
            m = b * r
            th = np.arctan2(n, m)
            parts = [_by_wrist_distance(arm, R, th, rho2), th, th + PI]      # th, th+pi: |AC| extreme
            al = np.broadcast_to(alpha, (P.shape[0], alpha.size))
            if full:
                al = np.concatenate([al, th, th + PI], axis=-1)              # A, B, D aligned: q4 stationary
            if al.shape[1]:
                parts.append(_by_elbow_angle(arm, m, n, al))
            if delta2.size:
                parts.append(_by_elbow_distance(arm, m, n, R, th, delta2))
            c = np.concatenate(parts, axis=-1)
            out.append(np.mod(c + PI, TAU) - PI)
    return np.stack(out, axis=1)


def _cand_acos(c):
    if c > 1.0 + _ARG_TOL or c < -1.0 - _ARG_TOL or c != c:
        return math.nan
    return math.acos(min(1.0, max(-1.0, c)))


def _cand_wrap(e):
    return e - TAU * math.floor((e + PI) / TAU)


def _cand_elbow(out, i, ib, k, l2, l3, l4, m, n, ca, sa):
    """eps with B = l2 (ca, sa): C on circle(B, l3) and circle(D, l4); writes 2 candidates."""
    vx = m - l2 * ca
    vy = n - l2 * sa
    d2 = vx * vx + vy * vy
    beta = math.atan2(vy, vx)
    g = _cand_acos((d2 + l4 * l4 - l3 * l3) / (2.0 * l4 * math.sqrt(d2))) if d2 > 0.0 else math.nan
    out[i, ib, k] = _cand_wrap(beta + g)
    out[i, ib, k + 1] = _cand_wrap(beta - g)
    return k + 2


def _cand_kernel(P, l1, l2, l3, l4, rho2, ca, sa, delta2, full, out, i0, i1):
    """Scalar twin of :func:`_candidates_numpy` for targets i0 <= i < i1 (compiled with Numba when present).

    ``ca, sa``: cos and sin of the fixed q2 angles (limits, pi).
    """
    for i in range(i0, i1):
        r = math.hypot(P[i, 0], P[i, 1])
        n = P[i, 2] - l1
        R = math.hypot(r, n)
        for ib in range(2):
            m = r if ib == 0 else -r
            th = math.atan2(n, m)
            ct, st = (m / R, n / R) if R > 0.0 else (1.0, 0.0)
            k = 0
            for j in range(rho2.shape[0]):
                a = _cand_acos((R * R + l4 * l4 - rho2[j]) / (2.0 * l4 * R)) if R > 0.0 else math.nan
                out[i, ib, k] = _cand_wrap(th + a)
                out[i, ib, k + 1] = _cand_wrap(th - a)
                k += 2
            out[i, ib, k] = _cand_wrap(th)
            out[i, ib, k + 1] = _cand_wrap(th + PI)
            k += 2
            for j in range(ca.shape[0]):
                k = _cand_elbow(out, i, ib, k, l2, l3, l4, m, n, ca[j], sa[j])
            if full:
                k = _cand_elbow(out, i, ib, k, l2, l3, l4, m, n, ct, st)
                k = _cand_elbow(out, i, ib, k, l2, l3, l4, m, n, -ct, -st)
            for j in range(delta2.shape[0]):
                c = (R * R + l2 * l2 - delta2[j]) / (2.0 * l2 * R) if R > 0.0 else math.nan
                if abs(c) <= 1.0 + _ARG_TOL:
                    c = min(1.0, max(-1.0, c))
                    s = math.sqrt((1.0 - c) * (1.0 + c))
                else:
                    c = s = math.nan
                k = _cand_elbow(out, i, ib, k, l2, l3, l4, m, n, ct * c - st * s, st * c + ct * s)
                k = _cand_elbow(out, i, ib, k, l2, l3, l4, m, n, ct * c + st * s, st * c - ct * s)


def _cand_chunked(P, l1, l2, l3, l4, rho2, ca, sa, delta2, full, out):
    """:func:`_cand_kernel` over 64 chunks of the targets, in parallel threads."""
    n = P.shape[0]
    for c in prange(64):
        _cand_kernel(P, l1, l2, l3, l4, rho2, ca, sa, delta2, full, out, (n * c) // 64, (n * (c + 1)) // 64)


prange = range
_cand_serial = _cand_parallel = None
if not os.environ.get("REDKIN_NO_NUMBA"):      # same switch as the core's IK kernel
    try:
        import numba as _nb
        _jit = dict(cache=True, nogil=True)
        _cand_acos = _nb.njit(**_jit)(_cand_acos)
        _cand_wrap = _nb.njit(**_jit)(_cand_wrap)
        _cand_elbow = _nb.njit(**_jit)(_cand_elbow)
        _cand_kernel = _cand_serial = _nb.njit(**_jit)(_cand_kernel)
        prange = _nb.prange
        _cand_parallel = _nb.njit(parallel=True, **_jit)(_cand_chunked)
    except ImportError:  # pragma: no cover - numba missing: NumPy path
        _cand_serial = _cand_parallel = None


def _candidates(arm, P, full):
    """Candidate ends, (N, 2, K) per base branch in [-pi, pi), NaN where none.

    ``full=False``: only where validity can change. ``full=True`` adds every point
    where a joint value can be stationary or jump (for :func:`joint_ranges`).
    """
    if _cand_serial is None:
        return _candidates_numpy(arm, P, full)
    rho2, alpha, delta2 = _candidate_params(arm, full)
    k = 2 * rho2.size + 2 + 2 * alpha.size + (4 if full else 0) + 4 * delta2.size
    out = np.empty((P.shape[0], 2, k))
    l2, l3, l4 = arm.links
    args = (P, arm.base_height, l2, l3, l4, rho2, np.cos(alpha), np.sin(alpha), delta2, bool(full), out)
    if P.shape[0] <= 1024:
        _cand_serial(*args, 0, P.shape[0])
    else:
        _cand_parallel(*args)
    return out


def _arcs_numpy(c):
    """Flat arcs between the sorted candidates ``c`` (N, 2, K): (lo, hi, row = 2 * target + base index)."""
    first = np.where(np.isnan(c[..., :1]), -PI, c[..., :1])
    cuts = np.concatenate([np.where(np.isnan(c), first + TAU, c), first + TAU], axis=-1)
    cuts[..., :1] = first
    i, b, k = np.nonzero(cuts[..., 1:] > cuts[..., :-1])                  # arcs of positive length
    return cuts[i, b, k], cuts[i, b, k + 1], 2 * i + b


def _arc_kernel(c, lo, hi, rows):
    """Scalar twin of :func:`_arcs_numpy`; returns the number of arcs written."""
    m = 0
    for i in range(c.shape[0]):
        for b in range(2):
            nf = 0
            while nf < c.shape[2] and c[i, b, nf] == c[i, b, nf]:
                nf += 1
            if nf == 0:                                    # no candidate: one arc, the whole circle
                lo[m], hi[m], rows[m] = -PI, PI, 2 * i + b
                m += 1
                continue
            for k in range(nf):
                a = c[i, b, k]
                e = c[i, b, k + 1] if k + 1 < nf else c[i, b, 0] + TAU
                if e > a:
                    lo[m], hi[m], rows[m] = a, e, 2 * i + b
                    m += 1
    return m


_arc_compiled = None if _cand_serial is None else _nb.njit(**_jit)(_arc_kernel)


def _arcs(arm, P, q1, full=False):
    """Cut the circle at the candidates and test the midpoint of every arc of positive length.

    Returns flat arrays over the arcs, in order of target, base branch and
    angle: ``lo``, ``hi`` (rad, ``lo`` in [-pi, pi), ``hi <= lo_first + 2 pi``),
    ``rows`` (2 * target + base index) and ``ok`` (M, 4), the ``ik_all``
    validity at the arc's midpoint (columns 2b, 2b+1 are the branches of base b).
    """
    c = np.sort(_candidates(arm, P, full), axis=-1)
    if _arc_compiled is None:
        lo, hi, rows = _arcs_numpy(c)
    else:
        size = c.shape[0] * 2 * c.shape[2] + 2 * c.shape[0]
        lo, hi, rows = np.empty(size), np.empty(size), np.empty(size, dtype=np.int64)
        m = _arc_compiled(c, lo, hi, rows)
        lo, hi, rows = lo[:m], hi[:m], rows[:m]
    i = rows >> 1
    ok = inverse.ik_all(arm, P[i], 0.5 * (lo + hi), q1=q1[i]).ok         # (M, 4): one core call
    return lo, hi, rows, ok


def _intervals(lo, hi, flags):
    """Merge the valid arcs (python lists, consecutive round the circle) into the interval convention."""
    if not flags or not any(flags):
        return []
    if all(flags):
        return [FULL_CIRCLE]
    i0 = flags.index(False)
    arcs = list(zip(lo[i0:], hi[i0:], flags[i0:])) + [(a + TAU, b + TAU, v) for a, b, v in
                                                      zip(lo[:i0], hi[:i0], flags[:i0])]
    out, cur = [], None
    for a, b, v in arcs:
        if v:
            cur = [a, b] if cur is None else [cur[0], b]
        elif cur is not None:
            out.append(cur)
            cur = None
    if cur is not None:
        out.append(cur)
    res = []
    for a, b in out:
        w = PI - (PI - a) % TAU          # lo into (-pi, pi]
        res.append((w, b + (w - a)))
    res.sort()
    return res


# ---------------------------------------------------------------------------------------------
# value types
# ---------------------------------------------------------------------------------------------
def _fmt_intervals(iv):
    if not iv:
        return "none"
    return ", ".join(f"[{a:.6f}, {b:.6f}] rad = [{math.degrees(a):.3f}°, {math.degrees(b):.3f}°]" for a, b in iv)


@dataclass(frozen=True, eq=False)
class RedundantRange:
    """The exact feasible set of eps for one end point, per IK branch.

    Attributes
    ----------
    p : ndarray, (3,)
        The end point D (m), base frame.
    sets : tuple of 4 tuples of (lo, hi)
        Closed intervals (rad) per branch in :data:`redkin.inverse.BRANCHES`
        order; see the module docstring for the conventions.
    branches : tuple
        ``BRANCHES``: (base, elbow) of each entry.
    """

    p: np.ndarray
    sets: tuple
    branches: tuple = inverse.BRANCHES

    def intervals(self, branch) -> list:
        """Sorted list of closed intervals ``(lo, hi)`` (rad) of one branch.

        ``branch`` is ``(base, elbow)`` or its index in the ``ik_all`` order.
        ``lo`` is in (-pi, pi], ``lo <= hi <= lo + 2 pi``; ``[]`` if empty.
        """
        return list(self.sets[inverse.branch_index(branch)])

    def contains(self, eps) -> np.ndarray:
        """Whether each eps (rad, any real; taken mod 2 pi) is in each branch's set.

        Returns bool, shape ``eps.shape + (4,)``.
        """
        e = np.asarray(eps, dtype=float)
        if not np.all(np.isfinite(e)):
            raise ValueError("eps contains NaN or infinity")
        out = np.zeros(e.shape + (4,), dtype=bool)
        for j, iv in enumerate(self.sets):
            for lo, hi in iv:
                out[..., j] |= lo + np.mod(e - lo, TAU) <= hi
        return out

    def measure(self) -> np.ndarray:
        """Total length (rad) of each branch's set, (4,), in [0, 2 pi]."""
        return np.array([sum(hi - lo for lo, hi in iv) for iv in self.sets], dtype=float)

    @property
    def empty(self) -> bool:
        """True if no branch can reach the point with any eps."""
        return not any(self.sets)

    def to_dict(self) -> dict:
        """JSON-ready: p (m), and per branch its intervals and measure (rad)."""
        return {"p": [float(v) for v in self.p],
                "branches": [{"base": b, "elbow": e, "intervals": [[lo, hi] for lo, hi in iv],
                              "measure": float(mu)}
                             for (b, e), iv, mu in zip(self.branches, self.sets, self.measure())]}

    def __repr__(self) -> str:
        p = ", ".join(f"{v:.6g}" for v in self.p)
        rows = [f"  {'(%+d, %+d)' % br}: {_fmt_intervals(iv)}; measure {mu:.6f} rad ({math.degrees(mu):.3f}°)"
                for br, iv, mu in zip(self.branches, self.sets, self.measure())]
        return f"RedundantRange(p=[{p}] m,\n" + "\n".join(rows) + "\n)"


# ---------------------------------------------------------------------------------------------
# public functions
# ---------------------------------------------------------------------------------------------
def _hints(arm, q1, shape):
    h = arm._default_hints[0] if q1 is None else np.asarray(q1, dtype=float)
    if not np.all(np.isfinite(h)):
        raise ValueError("q1 contains NaN or infinity")
    try:
        return np.ascontiguousarray(np.broadcast_to(h, shape).reshape(-1))
    except ValueError:
        raise ValueError(f"q1 of shape {h.shape} does not broadcast to the points {shape}") from None


def redundant_ranges(arm, points, q1=None) -> list:
    """:func:`redundant_range` of many targets, vectorised: a list, targets in C order.

    Parameters
    ----------
    arm : Arm
    points : array_like, (..., 3)
        End points (m).
    q1 : array_like, optional
        q1 hint for targets on the base axis (rad), broadcast to ``points[..., 0]``.

    Returns
    -------
    list of RedundantRange, length ``prod(points.shape[:-1])``.

    >>> from redkin import powercube
    >>> [round(float(rr.measure()[0]), 6) for rr in redundant_ranges(powercube(), [[0.45, 0, 0.35], [2, 0, 0]])]
    [4.517561, 0.0]
    """
    P = _points(points, "points")
    shape = P.shape[:-1]
    P = np.ascontiguousarray(P.reshape(-1, 3))
    H = _hints(arm, q1, shape)
    out = []
    for s in range(0, P.shape[0], _CHUNK):
        n = min(_CHUNK, P.shape[0] - s)
        lo, hi, rows, ok = _arcs(arm, P[s:s + n], H[s:s + n])
        start = np.concatenate([[0], np.cumsum(np.bincount(rows, minlength=2 * n))]).tolist()
        lo, hi, okT = lo.tolist(), hi.tolist(), ok.T.tolist()
        for i in range(n):
            sets = []
            for j in range(4):
                a, b = start[2 * i + j // 2], start[2 * i + j // 2 + 1]
                sets.append(tuple(_intervals(lo[a:b], hi[a:b], okT[j][a:b])))
            out.append(RedundantRange(P[s + i].copy(), tuple(sets)))
    return out


def redundant_range(arm, p, q1=None) -> RedundantRange:
    """Exact feasible set of the redundant angle eps for one end point, per branch (paper §3, Fig. 5).

    Parameters
    ----------
    arm : Arm
    p : array_like, (3,)
        End point D (m), base frame.
    q1 : float, optional
        q1 hint (rad) used only on the base axis (x = y = 0), as in ``ik_all``.

    Returns
    -------
    RedundantRange
        Per branch, the closed eps intervals (rad) where ``ik_all(arm, p, eps).ok``
        holds: reach (eqs. 29-31), q1 (eq. 35), and q2, q3, q4 (eqs. 27-34)
        within the arm's limits.

    Examples
    --------
    >>> from redkin import powercube
    >>> rr = redundant_range(powercube("lwa"), [0.45, 0.0, 0.35])
    >>> [(round(lo, 4), round(hi, 4)) for lo, hi in rr.intervals((+1, -1))]
    [(-1.8766, -0.6193)]
    >>> bool(rr.contains(-1.0)[1]), bool(rr.contains(0.0)[1])
    (True, False)
    """
    P = _points(p)
    if P.shape != (3,):
        raise ValueError(f"p must have shape (3,), got {P.shape}; use redundant_ranges for many targets")
    return redundant_ranges(arm, P, q1)[0]


def redundancy_map(arm, points, q1=None) -> np.ndarray:
    """Measure (rad) of the feasible eps set per branch, vectorised over targets.

    Parameters
    ----------
    arm : Arm
    points : array_like, (..., 3)
        End points (m).
    q1 : array_like, optional
        q1 hint for targets on the base axis (rad).

    Returns
    -------
    ndarray, (..., 4)
        ``redundant_range(arm, p).measure()`` at every point, in [0, 2 pi].

    >>> from redkin import powercube
    >>> redundancy_map(powercube("lwa"), [[0.45, 0, 0.35], [0, 0, 2.0]]).round(4)
    array([[1.2573, 1.2573, 0.    , 0.    ],
           [0.    , 0.    , 0.    , 0.    ]])
    """
    P = _points(points, "points")
    shape = P.shape[:-1]
    P = np.ascontiguousarray(P.reshape(-1, 3))
    H = _hints(arm, q1, shape)
    out = np.empty((P.shape[0], 4))
    for s in range(0, P.shape[0], _CHUNK):
        n = min(_CHUNK, P.shape[0] - s)
        lo, hi, rows, ok = _arcs(arm, P[s:s + n], H[s:s + n])
        length = hi - lo
        b = rows & 1
        m = np.arange(rows.size)
        mu = np.bincount(2 * rows, length * ok[m, 2 * b], minlength=4 * n) \
            + np.bincount(2 * rows + 1, length * ok[m, 2 * b + 1], minlength=4 * n)
        out[s:s + n] = mu.reshape(n, 4)
    return out.reshape(shape + (4,))


def self_motion(arm, p, eps, q1=None) -> inverse.IKSolution:
    """Self-motion of the arm with the end point held at p: the configurations along eps (paper §3).

    Parameters
    ----------
    arm : Arm
    p : array_like, (3,)
        End point D (m).
    eps : array_like
        Redundant angles (rad), any shape.
    q1 : float, optional
        q1 hint on the base axis.

    Returns
    -------
    IKSolution
        As ``ik_all(arm, p, eps)``: ``q`` of shape ``eps.shape + (4, 4)``
        (branch, joint), NaN and ``ok`` False where eps is outside the branch's
        feasible set (:func:`redundant_range`). q1 is the same at every eps.

    >>> import numpy as np
    >>> from redkin import powercube
    >>> sm = self_motion(powercube("lwa"), [0.45, 0, 0.35], np.radians([-60, 0, 90]))
    >>> sm.ok[:, 1].tolist()
    [True, False, False]
    """
    P = _points(p)
    if P.shape != (3,):
        raise ValueError(f"p must have shape (3,), got {P.shape}")
    e = np.asarray(eps, dtype=float)
    return inverse.ik_all(arm, P.reshape((1,) * e.ndim + (3,)), e, q1=q1)


# ---------------------------------------------------------------------------------------------
# joint ranges over an eps range
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class JointRanges:
    """Min/max of every joint over the feasible part of an eps range, per branch (paper Figs. 12-13).

    Attributes
    ----------
    p : ndarray (3,)
        End point (m).
    eps_range : (float, float)
        The requested range (rad).
    lo, hi : ndarray, (4, 4)
        ``[branch, joint]``: smallest / largest value (rad) of q1..q4, as
        :func:`redkin.inverse.ik_all` reports them, over the feasible eps of the
        range (closure); NaN where the branch has no feasible eps in the range.
        q1 does not depend on eps: ``lo == hi`` for it. A joint whose limits
        span 2 pi or more (e.g. the default [-pi, pi]) may pass through the
        point where its reported value jumps by 2 pi (at +-pi, or at a limit);
        ``lo`` and ``hi`` then span the jump (e.g. -pi and pi).
    pieces : tuple of 4 lists of (a, b)
        The feasible part of the range per branch, in the range's own
        coordinates (``eps_range[0] <= a <= b <= eps_range[1]``).
    branches : tuple
        ``BRANCHES``.
    """

    p: np.ndarray
    eps_range: tuple
    lo: np.ndarray
    hi: np.ndarray
    pieces: tuple
    branches: tuple = inverse.BRANCHES

    def outside(self, branch) -> list:
        """The parts ``(a, b)`` of ``eps_range`` outside the branch's feasible set."""
        e0, e1 = self.eps_range
        out, t = [], e0
        for a, b in self.pieces[inverse.branch_index(branch)]:
            if a > t:
                out.append((t, a))
            t = max(t, b)
        if t < e1:
            out.append((t, e1))
        return out

    def covered(self, branch) -> float:
        """Fraction of ``eps_range`` that is feasible for the branch (1.0 for a point range that is)."""
        e0, e1 = self.eps_range
        pc = self.pieces[inverse.branch_index(branch)]
        if e1 == e0:
            return float(bool(pc))
        return sum(b - a for a, b in pc) / (e1 - e0)

    def to_dict(self) -> dict:
        """JSON-ready, SI (rad)."""
        def f(v):
            return None if not np.isfinite(v) else float(v)
        return {"p": [float(v) for v in self.p], "eps_range": [float(v) for v in self.eps_range],
                "branches": [{"base": b, "elbow": e, "feasible": [[a, c] for a, c in pc],
                              "outside": [[a, c] for a, c in self.outside(j)],
                              "lo": [f(v) for v in self.lo[j]], "hi": [f(v) for v in self.hi[j]]}
                             for j, ((b, e), pc) in enumerate(zip(self.branches, self.pieces))]}

    def __repr__(self) -> str:
        e0, e1 = self.eps_range
        rows = []
        for j, br in enumerate(self.branches):
            if not self.pieces[j]:
                rows.append(f"  {'(%+d, %+d)' % br}: no feasible eps in the range")
                continue
            q = "; ".join(f"q{k + 1} [{math.degrees(self.lo[j, k]):.2f}°, {math.degrees(self.hi[j, k]):.2f}°]"
                          for k in range(4))
            miss = self.outside(j)
            note = "" if not miss else " (outside: " + ", ".join(
                f"[{math.degrees(a):.2f}°, {math.degrees(b):.2f}°]" for a, b in miss) + ")"
            rows.append(f"  {'(%+d, %+d)' % br}: {q}{note}")
        p = ", ".join(f"{v:.6g}" for v in self.p)
        return (f"JointRanges(p=[{p}] m, eps in [{math.degrees(e0):.2f}°, {math.degrees(e1):.2f}°],\n"
                + "\n".join(rows) + "\n)")


def _raw_q(arm, p, eps, base, elbow):
    """q2, q3, q4 of eqs. (27)-(34) without wrapping or validity (reach clipped), (..., 3)."""
    l2, l3, l4 = arm.links
    m = base * math.hypot(p[0], p[1])
    n = p[2] - arm.base_height
    xp, yp = m - l4 * np.cos(eps), n - l4 * np.sin(eps)
    c3 = np.clip((xp * xp + yp * yp - l2 * l2 - l3 * l3) / (2 * l2 * l3), -1.0, 1.0)
    q3 = elbow * np.arccos(c3)
    q2 = np.arctan2(yp, xp) - np.arctan2(l3 * np.sin(q3), l2 + l3 * np.cos(q3))
    return np.stack([q2, q3, eps - q2 - q3], axis=-1)


def _clip_range(iv, e0, e1):
    """Parts of the cyclic intervals ``iv`` inside [e0, e1], in [e0, e1] coordinates, sorted."""
    out = []
    for lo, hi in iv:
        k0 = math.floor((e0 - hi) / TAU)
        k1 = math.ceil((e1 - lo) / TAU)
        for k in range(k0, k1 + 1):
            a, b = max(e0, lo + k * TAU), min(e1, hi + k * TAU)
            if a <= b:
                out.append((a, b))
    out.sort()
    merged = []
    for a, b in out:
        if merged and a <= merged[-1][1]:
            merged[-1] = (merged[-1][0], max(merged[-1][1], b))
        else:
            merged.append((a, b))
    return merged


def joint_ranges(arm, p, eps_range, q1=None) -> JointRanges:
    """Exact min/max of q1..q4 over the feasible part of an eps range, per branch (Figs. 12-13).

    The paper's "motion range of other joints" for a free motion range of eps.
    Between consecutive special points each joint is continuous and monotone in
    eps, so its extremes are among: the range ends, the feasible-interval ends,
    the stationary points (closed form: q3 is stationary where A, C, D are
    aligned, q2 where B, C, D are (q4 = 0 or pi), q4 where A, B, D are), and the
    points where the reported value jumps (a joint at +-pi or at a limit, the
    fit of :func:`redkin.inverse.ik_all`). The value there is taken as the
    one-sided limit from inside each arc. q1 is constant along the self-motion.

    Parameters
    ----------
    arm : Arm
    p : array_like, (3,)
        End point D (m).
    eps_range : (float, float)
        ``(eps_lo, eps_hi)`` (rad), ``eps_lo <= eps_hi <= eps_lo + 2 pi``.
    q1 : float, optional
        q1 hint on the base axis.

    Returns
    -------
    JointRanges

    Examples
    --------
    >>> import numpy as np
    >>> from redkin import powercube
    >>> jr = joint_ranges(powercube(), [0.45, 0, 0.35], np.radians([-75, -45]))
    >>> np.degrees([jr.lo[0, 2], jr.hi[0, 2]]).round(2).tolist()
    [77.9, 105.51]
    """
    P = _points(p)
    if P.shape != (3,):
        raise ValueError(f"p must have shape (3,), got {P.shape}")
    rng = np.asarray(eps_range, dtype=float)
    if rng.shape != (2,) or not np.all(np.isfinite(rng)):
        raise ValueError(f"eps_range must be two finite angles (lo, hi) in rad, got {eps_range!r}")
    e0, e1 = float(rng[0]), float(rng[1])
    if not (e0 <= e1 <= e0 + TAU):
        raise ValueError(f"eps_range must satisfy lo <= hi <= lo + 2 pi, got ({e0}, {e1})")
    h1 = np.zeros(1) if q1 is None else np.array([float(q1)])
    if not np.isfinite(h1[0]):
        raise ValueError("q1 contains NaN or infinity")
    rr = redundant_range(arm, P, q1=h1[0])
    cand = _candidates(arm, P[None], full=True)[0]            # (2, K)
    lim_lo, lim_hi = arm.limits[:, 0], arm.limits[:, 1]
    lo = np.full((4, 4), np.nan)
    hi = np.full((4, 4), np.nan)
    pieces = []
    for j, (b, e) in enumerate(inverse.BRANCHES):
        pc = _clip_range(rr.sets[j], e0, e1)
        pieces.append(pc)
        if not pc:
            continue
        c = cand[j // 2]
        c = c[np.isfinite(c)]
        ends, inner = [], []          # ends of every arc between special points, and a point just inside
        for a, bb in pc:
            if bb == a:
                ends.append(a)
                inner.append(a)
                continue
            k = np.arange(math.floor((a - PI) / TAU), math.ceil((bb + PI) / TAU) + 1)
            t = (c[None, :] + TAU * k[:, None]).ravel()
            t = np.sort(t[(t > a + _MERGE) & (t < bb - _MERGE)])
            t = t[np.concatenate([[True], np.diff(t) > _MERGE])] if t.size else t   # merge near-equal points
            t = np.concatenate([[a], t, [bb]])
            d = np.minimum(1e-8, np.diff(t) / 4)
            ends += list(t[:-1]) + list(t[1:])
            inner += list(t[:-1] + d) + list(t[1:] - d)
        ends, inner = np.array(ends), np.array(inner)
        sol = inverse.ik(arm, P[None], inner, base=b, elbow=e, q1=h1[0])
        qi = sol.q[sol.ok]
        if not qi.size:
            continue
        raw = _raw_q(arm, P, ends[sol.ok], b, e)
        snap = raw + TAU * np.round((qi[:, 1:] - raw) / TAU)
        vals = np.clip(np.concatenate([qi[:, :1], snap], axis=1), lim_lo, lim_hi)
        lo[j], hi[j] = vals.min(axis=0), vals.max(axis=0)
    return JointRanges(P.copy(), (e0, e1), lo, hi, tuple(pieces))
