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
point is D' = (m, n) with m = base * sqrt(x^2 + y^2), n = z - l1 (eqs. 36-37);
with a lateral offset d, m = base * sqrt(x^2 + y^2 - d^2) (the target taken to
the base frame O first when the arm has a base transform; no eps is feasible
inside the offset cylinder x^2 + y^2 < d^2).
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
  from the ``q1_hint`` (default 0) for ``base=+1`` and hint + pi for
  ``base=-1``. Both base branches then solve the same planar problem (m = 0),
  so their eps sets are equal unless the q1 limits reject one of the two base
  angles.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._backend import candidates as C
from .._numeric import FULL_CIRCLE, WRAP_FAST_BOUND, as_points, as_real, merge_arcs, wrap, wrap_float
from .._numeric.angles import TAU
from .._typing import ArrayLike, BoolArray, Branch, FloatArray, IntArray
from ..kinematics import inverse
from ..kinematics.inverse import LIMIT_TOL, REACH_TOL
from ..models.arm import ArmModel, require_three_links

__all__ = ["RedundantRange", "redundant_range", "redundant_ranges", "self_motion", "redundancy_map", "FULL_CIRCLE"]

PI = math.pi
_CHUNK = 16384      # targets per vectorised block in the batch functions


# ---------------------------------------------------------------------------------------------
# closed-form candidate ends (kernels in redkin._backend.candidates)
# ---------------------------------------------------------------------------------------------
def candidate_params(arm: ArmModel, full: bool) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The constants of the candidate equations: rho2 (|AC|^2), alpha (q2), delta2 (|BD|^2).

    They depend on the arm alone; the last few arms' are kept (an arm is immutable).
    """
    require_three_links(arm, "the exact eps sets")
    key = (id(arm), bool(full))
    hit = _PARAMS.get(key)
    if hit is not None and hit[0] is arm:
        return hit[1]
    l2, l3, l4 = arm.links
    lo, hi = arm.limits[:, 0] - LIMIT_TOL, arm.limits[:, 1] + LIMIT_TOL
    narrow = (hi - lo) < TAU
    s, p = l2 * l2 + l3 * l3, 2.0 * l2 * l3
    rho2 = [s + p * (1.0 + REACH_TOL), s - p * (1.0 + REACH_TOL)]          # reach, eqs. (29)-(31)
    if full or narrow[2]:
        rho2 += [s + p * math.cos(lo[2]), s + p * math.cos(hi[2])]           # q3 at a limit
    alpha = [lo[1], hi[1]] if full or narrow[1] else []                      # q2 at a limit
    if full:
        alpha.append(PI)                                                     # q2 wraps
    s4, p4 = l3 * l3 + l4 * l4, 2.0 * l3 * l4
    delta2 = [s4 + p4 * math.cos(lo[3]), s4 + p4 * math.cos(hi[3])] if full or narrow[3] else []
    if full:
        delta2 += [(l3 + l4) ** 2, (l3 - l4) ** 2]                           # q4 = 0, pi: q2 stationary
    out = tuple(np.array(v, dtype=float) for v in (rho2, alpha, delta2))
    for v in out:
        v.setflags(write=False)
    if len(_PARAMS) >= 16:
        _PARAMS.clear()
    _PARAMS[key] = (arm, out)       # holds the arm, so its id is not reused while cached
    return out  # type: ignore[return-value]  # three arrays


_PARAMS: dict = {}


def candidate_ends(arm, P, full):
    """Candidate ends, (N, 2, K) per base branch in [-pi, pi), NaN where none.

    ``full=False``: only where validity can change. ``full=True`` adds every point
    where a joint value can be stationary or jump (for :func:`joint_ranges`).
    """
    rho2, alpha, delta2 = candidate_params(arm, full)
    return C.candidates(inverse.to_base(arm, P), arm.base_height, *arm.links, rho2, alpha, delta2, full,
                        arm.lateral_offset, arm.radial_offset)


def eps_arcs(arm, P, q1, full=False) -> tuple[FloatArray, FloatArray, IntArray, BoolArray]:
    """Cut the circle at the candidates and test the midpoint of every arc of positive length.

    P (N, 3) C-contiguous, q1 (N,) the q1 hints (within +-2^20 rad). Returns
    ``(lo, hi, rows, ok)`` of :func:`redkin._backend.candidates.range_arcs`: flat
    over the arcs in order of target, base index and angle (rad, ``lo`` in
    [-pi, pi), ``hi <= lo_first + 2 pi``), rows = 2 * target + base index, and
    ok (M, 2) [arc, elbow index], the ``ik_all`` validity of the branches of that
    base at the arc's midpoint.
    """
    return C.range_arcs(inverse.to_base(arm, P), q1, arm.default_hints[1], arm.packed, *candidate_params(arm, full),
                        full)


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

    def __eq__(self, other):
        """Equal by value: the same end point and the same sets."""
        if not isinstance(other, RedundantRange):
            return NotImplemented
        return bool(np.array_equal(self.p, other.p)) and self.sets == other.sets and self.branches == other.branches

    def __hash__(self):
        return hash((self.p.tobytes(), self.sets, self.branches))

    def __post_init__(self):
        p = np.array(as_points(self.p), dtype=float)          # a copy: later changes to the caller's array
        if p.shape != (3,):                                   # do not reach this value
            raise ValueError(f"p must have shape (3,), got {p.shape}")
        p.setflags(write=False)
        object.__setattr__(self, "p", p)
        object.__setattr__(self, "sets", tuple(tuple((float(lo), float(hi)) for lo, hi in iv) for iv in self.sets))
        object.__setattr__(self, "branches", tuple(tuple(b) for b in self.branches))

    def intervals(self, branch: Branch) -> list:
        """Sorted list of closed intervals ``(lo, hi)`` (rad) of one branch.

        ``branch`` is ``(base, elbow)`` or its index in the ``ik_all`` order.
        ``lo`` is in (-pi, pi], ``lo <= hi <= lo + 2 pi``; ``[]`` if empty.
        """
        return list(self.sets[inverse.branch_index(branch)])

    def contains(self, eps: ArrayLike) -> np.ndarray:
        """Whether each eps (rad, any real; taken mod 2 pi) is in each branch's set.

        Returns bool, shape ``eps.shape + (4,)``.
        """
        e = as_real(eps, "eps")
        if not np.isfinite(e).all():
            raise ValueError("eps contains NaN or infinity")
        e = wrap(e)                                           # exact for any finite eps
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
def hints(arm, q1_hint, shape):
    """The q1 hint of every target, flat (n,): ``q1_hint`` broadcast to ``shape``, default the arm's.

    Values beyond +-2^20 rad are reduced exactly (:func:`redkin.wrap`).
    """
    if q1_hint is None:
        return np.full(math.prod(shape), arm.default_hints[0])
    h = as_real(q1_hint, "q1_hint")
    if not np.isfinite(h).all():
        raise ValueError("q1_hint contains NaN or infinity")
    if h.size and np.abs(h).max() > WRAP_FAST_BOUND:
        h = wrap(h)
    try:
        return np.ascontiguousarray(np.broadcast_to(h, shape).reshape(-1))
    except ValueError:
        raise ValueError(f"q1_hint of shape {h.shape} does not broadcast to the points {shape}") from None


def _new_range(p, sets, _new=object.__new__):
    """A RedundantRange from a fresh read-only p (3,) and tuples of float pairs, without __post_init__."""
    r = _new(RedundantRange)
    d = r.__dict__
    d["p"] = p
    d["sets"] = sets
    d["branches"] = inverse.BRANCHES
    return r


def _batch_sets(lo, hi, rows, ok, n):
    """The four branches' interval sets of each of n targets from the flat arcs of :func:`eps_arcs`."""
    if n == 1:                                          # one target: its rows are 0 (base +1) then 1
        r = rows.tolist()
        start = [0, r.count(0), len(r)]
    else:
        start = [0] + np.cumsum(np.bincount(rows, minlength=2 * n)).tolist()
    lo, hi = lo.tolist(), hi.tolist()
    ok0, ok1 = ok[:, 0].tolist(), ok[:, 1].tolist()
    out = []
    for i in range(n):
        sets = []
        for j in (2 * i, 2 * i + 1):
            a, b = start[j], start[j + 1]
            la, ha = lo[a:b], hi[a:b]
            sets.append(tuple(merge_arcs(la, ha, ok0[a:b])))
            sets.append(tuple(merge_arcs(la, ha, ok1[a:b])))
        out.append(tuple(sets))
    return out


def _blocks(arm, points, q1_hint):
    """``(shape, blocks)``: the targets' batch shape, and the targets (m, 3) (m) with their q1 hints (m,) (rad)
    in C order, in blocks of at most ``_CHUNK``."""
    P = as_points(points, "points")
    shape = P.shape[:-1]
    P = np.ascontiguousarray(P.reshape(-1, 3))
    H = hints(arm, q1_hint, shape)
    return shape, [(P[s:s + _CHUNK], H[s:s + _CHUNK]) for s in range(0, P.shape[0], _CHUNK)]


def _frozen(row):
    p = np.array(row, dtype=float)
    p.setflags(write=False)
    return p


def redundant_ranges(arm: ArmModel, points: ArrayLike, q1_hint: ArrayLike | None = None) -> list:
    """:func:`redundant_range` of many targets, vectorised: a list, targets in C order.

    Parameters
    ----------
    arm : Arm
    points : array_like, (..., 3)
        End points (m).
    q1_hint : array_like, optional
        q1 (rad) for targets on the base axis, broadcast to ``points[..., 0]``.

    Returns
    -------
    list of RedundantRange, length ``prod(points.shape[:-1])``.

    Examples
    --------
    >>> from redkin import powercube
    >>> [round(float(rr.measure()[0]), 6) for rr in redundant_ranges(powercube(), [[0.45, 0, 0.35], [2, 0, 0]])]
    [4.517561, 0.0]
    """
    out = []
    for P, H in _blocks(arm, points, q1_hint)[1]:
        sets = _batch_sets(*eps_arcs(arm, P, H), P.shape[0])
        out += [_new_range(_frozen(row), st) for row, st in zip(P.tolist(), sets)]
    return out


def redundant_range(arm: ArmModel, p: ArrayLike, q1_hint: float | None = None) -> RedundantRange:
    """Exact feasible set of the redundant angle eps for one end point, per branch (paper §3, Fig. 5).

    Parameters
    ----------
    arm : Arm
    p : array_like, (3,)
        End point D (m), base frame.
    q1_hint : float, optional
        q1 (rad) used only on the base axis (x = y = 0), as in ``ik_all``.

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
    v = inverse.plain_point(p)
    if v is not None:
        P = np.array(v)                                 # a fresh array: the result's p, frozen
    else:
        P = as_points(p)
        if P.shape != (3,):
            raise ValueError(f"p must have shape (3,), got {P.shape}; use redundant_ranges for many targets")
        P = np.array(P, dtype=float)                    # a copy: the result's p, frozen
    if q1_hint is None:
        h: Any = arm.default_hints[0]
    else:
        h = as_real(q1_hint, "q1_hint")
        if h.ndim:
            raise ValueError(f"q1_hint must be one angle here, got shape {h.shape}")
        h = float(h)
        if not math.isfinite(h):
            raise ValueError("q1_hint contains NaN or infinity")
        if abs(h) > WRAP_FAST_BOUND:
            h = wrap_float(h)
    P.setflags(write=False)
    return _new_range(P, _batch_sets(*eps_arcs(arm, P.reshape(1, 3), np.array((h,))), 1)[0])


def redundancy_map(arm: ArmModel, points: ArrayLike, q1_hint: ArrayLike | None = None) -> np.ndarray:
    """Measure (rad) of the feasible eps set per branch, vectorised over targets.

    ``arm``, ``points`` (..., 3) (m) and ``q1_hint`` (rad) as in :func:`redundant_ranges`.

    Returns
    -------
    ndarray, (..., 4)
        ``redundant_range(arm, p).measure()`` at every point, in [0, 2 pi].

    Examples
    --------
    >>> from redkin import powercube
    >>> redundancy_map(powercube("lwa"), [[0.45, 0, 0.35], [0, 0, 2.0]]).round(4)
    array([[1.2573, 1.2573, 0.    , 0.    ],
           [0.    , 0.    , 0.    , 0.    ]])
    """
    shape, blocks = _blocks(arm, points, q1_hint)
    out: list[np.ndarray] = [np.empty((0, 4))]
    for P, H in blocks:
        n = P.shape[0]
        lo, hi, rows, ok = eps_arcs(arm, P, H)
        length = hi - lo
        mu = np.bincount(2 * rows, length * ok[:, 0], minlength=4 * n) \
            + np.bincount(2 * rows + 1, length * ok[:, 1], minlength=4 * n)      # 4 i + 2 b + elbow index
        out.append(mu.reshape(n, 4))
    return np.concatenate(out).reshape(shape + (4,))


def self_motion(arm: ArmModel, p: ArrayLike, eps: ArrayLike, q1_hint: float | None = None) -> inverse.IKSolution:
    """Self-motion of the arm with the end point held at p: the configurations along eps (paper §3).

    Parameters
    ----------
    arm : Arm
    p : array_like, (3,)
        End point D (m).
    eps : array_like
        Redundant angles (rad), any shape.
    q1_hint : float, optional
        q1 (rad) on the base axis.

    Returns
    -------
    IKSolution
        As ``ik_all(arm, p, eps)``: ``q`` of shape ``eps.shape + (4, 4)``
        (branch, joint), NaN and ``ok`` False where eps is outside the branch's
        feasible set (:func:`redundant_range`). q1 is the same at every eps.

    Examples
    --------
    >>> import numpy as np
    >>> from redkin import powercube
    >>> sm = self_motion(powercube("lwa"), [0.45, 0, 0.35], np.radians([-60, 0, 90]))
    >>> sm.ok[:, 1].tolist()
    [True, False, False]
    """
    P = as_points(p)
    if P.shape != (3,):
        raise ValueError(f"p must have shape (3,), got {P.shape}")
    e = as_real(eps, "eps")
    return inverse.ik_all(arm, P.reshape((1,) * e.ndim + (3,)), e, q1_hint=q1_hint)
