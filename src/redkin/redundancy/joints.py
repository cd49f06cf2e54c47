"""Joint ranges over an eps range: the paper's "motion range of other joints" (Figs. 12-13).

Between consecutive special points of the self-motion each joint is continuous
and monotone in eps; :func:`joint_ranges` evaluates the kinematics layer's IK
at every special point (closed forms from :mod:`redkin._backend.candidates`)
and at the ends of the feasible part of the range.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._numeric import WRAP_FAST_BOUND, as_float, as_points, as_real, clip_range, wrap_float
from .._numeric.angles import TAU
from ..kinematics import inverse
from .ranges import candidate_ends, redundant_range

__all__ = ["JointRanges", "joint_ranges"]

PI = math.pi
_MERGE = 1e-10      # special points closer than this (rad) are one point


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

    def __post_init__(self):
        for name, shape in (("p", (3,)), ("lo", (4, 4)), ("hi", (4, 4))):
            v = np.array(as_real(getattr(self, name), name), dtype=float)     # copies: the value is frozen
            if v.shape != shape:
                raise ValueError(f"{name} must have shape {shape}, got {v.shape}")
            v.setflags(write=False)
            object.__setattr__(self, name, v)
        object.__setattr__(self, "eps_range", tuple(float(v) for v in self.eps_range))
        object.__setattr__(self, "pieces", tuple(tuple((float(a), float(b)) for a, b in pc) for pc in self.pieces))
        object.__setattr__(self, "branches", tuple(tuple(b) for b in self.branches))

    def __eq__(self, other):
        """Equal by value (NaN equals NaN in ``lo`` and ``hi``)."""
        if not isinstance(other, JointRanges):
            return NotImplemented
        return (bool(np.array_equal(self.p, other.p)) and tuple(self.eps_range) == tuple(other.eps_range)
                and bool(np.array_equal(self.lo, other.lo, equal_nan=True))
                and bool(np.array_equal(self.hi, other.hi, equal_nan=True))
                and self.pieces == other.pieces and self.branches == other.branches)

    __hash__ = None                      # holds arrays: equal by value, not hashable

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


def joint_ranges(arm, p, eps_range, q1_hint=None) -> JointRanges:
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
    q1_hint : float, optional
        q1 (rad) used where the target is on the base axis, as in ``ik_all``;
        default the arm's (0, or the nearest limit).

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
    P = as_points(p)
    if P.shape != (3,):
        raise ValueError(f"p must have shape (3,), got {P.shape}")
    er = as_real(eps_range, "eps_range")
    if er.shape != (2,) or not np.all(np.isfinite(er)):
        raise ValueError(f"eps_range must be two finite angles (lo, hi) in rad, got {eps_range!r}")
    e0, e1 = float(er[0]), float(er[1])
    if not (e0 <= e1 <= e0 + TAU):
        raise ValueError(f"eps_range must satisfy lo <= hi <= lo + 2 pi, got ({e0}, {e1})")
    if max(abs(e0), abs(e1)) > WRAP_FAST_BOUND:
        # the pieces are reported in the range's own coordinates, which out there are too coarse
        # (float spacing >= 2.3e-10 rad) for the interval ends: refuse rather than round them
        raise ValueError(f"eps_range must lie within +-2^20 rad (the results are given in its coordinates), "
                         f"got ({e0!r}, {e1!r}); wrap it first, e.g. with redkin.wrap")
    h1 = arm.default_hints[0] if q1_hint is None else as_float(q1_hint, "q1_hint")
    if abs(h1) > WRAP_FAST_BOUND:
        h1 = wrap_float(h1)
    rr = redundant_range(arm, P, q1_hint=h1)
    cand = candidate_ends(arm, P[None], full=True)[0]            # (2, K)
    lim_lo, lim_hi = arm.limits[:, 0], arm.limits[:, 1]
    lo = np.full((4, 4), np.nan)
    hi = np.full((4, 4), np.nan)
    pieces = []
    for j, (b, e) in enumerate(inverse.BRANCHES):
        pc = clip_range(rr.sets[j], e0, e1)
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
        sol = inverse.ik(arm, P[None], inner, base=b, elbow=e, q1_hint=h1)
        qi = sol.q[sol.ok]
        if not qi.size:
            continue
        raw = inverse.planar_ik(arm, P, ends[sol.ok], b, e)
        snap = raw + TAU * np.round((qi[:, 1:] - raw) / TAU)
        vals = np.clip(np.concatenate([qi[:, :1], snap], axis=1), lim_lo, lim_hi)
        lo[j], hi[j] = vals.min(axis=0), vals.max(axis=0)
    return JointRanges(P.copy(), (e0, e1), lo, hi, tuple(pieces))
