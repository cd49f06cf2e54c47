"""Joint ranges over an eps range: the paper's "motion range of other joints" (Figs. 12-13).

Between consecutive special points of the self-motion each joint is continuous
and monotone in eps; :func:`joint_ranges` evaluates the kinematics layer's IK
at every special point (closed forms from :mod:`redkin._backend.candidates`)
and at the ends of the feasible part of the range. Each such arc of eps sweeps
one arc of joint values; their union is the joint's exact range, a cyclic set
(:mod:`redkin._numeric.intervals`): it may cross +-pi, and it may have several pieces.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._numeric import WRAP_FAST_BOUND, as_float, as_points, as_real, clip_range, wrap_float
from .._numeric.angles import TAU
from .._numeric.intervals import FULL_CIRCLE, union
from .._typing import ArrayLike, Branch
from ..kinematics import inverse
from ..models.arm import ArmModel
from .ranges import candidate_ends, redundant_range

__all__ = ["JointRanges", "joint_ranges", "cyclic_text"]

PI = math.pi
_MERGE = 1e-10      # special points closer than this (rad) are one point
_INNER = 6          # points evaluated inside each arc between special points
_GAP = 1e-7         # joint-value pieces closer than this (rad) are one: the ends come from the IK at its tolerance


# ---------------------------------------------------------------------------------------------
# joint ranges over an eps range
# ---------------------------------------------------------------------------------------------
def cyclic_text(ivs) -> str:
    """A cyclic interval set in degrees, in (-180, 180]: an arc through 180 deg as two pieces joined by U."""
    if list(ivs) == [FULL_CIRCLE]:
        return "[-180.00°, 180.00°] (all)"
    parts = []
    for a, b in ivs:
        if b > PI + 1e-12:                           # through +-pi: [a, 180] U [-180, b - 360]
            parts += [(math.degrees(a), 180.0), (-180.0, math.degrees(b - TAU))]
        else:
            parts.append((math.degrees(a), math.degrees(b)))
    parts.sort()
    return " U ".join(f"[{a:.2f}°, {b:.2f}°]" for a, b in parts)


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
        ``lo`` and ``hi`` then span the jump (e.g. -pi and pi): they are the hull
        of the reported values, not the range; :attr:`sets` is the range.
    sets : tuple of 4 tuples of 4 tuples of (lo, hi)
        ``sets[branch][joint]``: the exact set of values (rad) the joint takes,
        a cyclic interval set (closed intervals, ``lo`` in (-pi, pi], ``hi <= lo + 2 pi``;
        an arc through pi is one interval with ``hi > pi``; the full circle is
        ``(pi, 3 pi)``), sorted, with more than one interval where the range has
        pieces (e.g. q4 in [-180°, -120°] U [120°, 180°] is ``((2.094, 4.189),)``,
        one arc through 180°). Empty where the branch has no feasible eps.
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
    sets: tuple = ()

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
        object.__setattr__(self, "sets", tuple(tuple(tuple((float(a), float(b)) for a, b in jt) for jt in br)
                                               for br in self.sets))

    def __eq__(self, other):
        """Equal by value (NaN equals NaN in ``lo`` and ``hi``)."""
        if not isinstance(other, JointRanges):
            return NotImplemented
        return (bool(np.array_equal(self.p, other.p)) and tuple(self.eps_range) == tuple(other.eps_range)
                and bool(np.array_equal(self.lo, other.lo, equal_nan=True))
                and bool(np.array_equal(self.hi, other.hi, equal_nan=True))
                and self.pieces == other.pieces and self.branches == other.branches and self.sets == other.sets)

    __hash__ = None  # type: ignore[assignment]  # holds arrays: equal by value, not hashable

    def outside(self, branch: Branch) -> list:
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

    def covered(self, branch: Branch) -> float:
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
                              "lo": [f(v) for v in self.lo[j]], "hi": [f(v) for v in self.hi[j]],
                              "sets": [[[a, c] for a, c in jt] for jt in self.sets[j]] if self.sets else None}
                             for j, ((b, e), pc) in enumerate(zip(self.branches, self.pieces))]}

    def __repr__(self) -> str:
        e0, e1 = self.eps_range
        rows = []
        for j, br in enumerate(self.branches):
            if not self.pieces[j]:
                rows.append(f"  {'(%+d, %+d)' % br}: no feasible eps in the range")
                continue
            q = "; ".join(f"q{k + 1} " + cyclic_text(self.sets[j][k] if self.sets else [(self.lo[j, k], self.hi[j, k])])
                          for k in range(4))
            miss = self.outside(j)
            note = "" if not miss else " (outside: " + ", ".join(
                f"[{math.degrees(a):.2f}°, {math.degrees(b):.2f}°]" for a, b in miss) + ")"
            rows.append(f"  {'(%+d, %+d)' % br}: {q}{note}")
        p = ", ".join(f"{v:.6g}" for v in self.p)
        return (f"JointRanges(p=[{p}] m, eps in [{math.degrees(e0):.2f}°, {math.degrees(e1):.2f}°],\n"
                + "\n".join(rows) + "\n)")


def joint_ranges(arm: ArmModel, p: ArrayLike, eps_range: tuple[float, float],
                 q1_hint: float | None = None) -> JointRanges:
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
        ``lo``, ``hi`` (the hull of the reported values) and ``sets``: each
        joint's exact range as a cyclic interval set (an arc may cross +-pi;
        several arcs where the range has pieces).

    Examples
    --------
    >>> import numpy as np
    >>> from redkin import powercube
    >>> jr = joint_ranges(powercube(), [0.45, 0, 0.35], np.radians([-75, -45]))
    >>> np.degrees([jr.lo[0, 2], jr.hi[0, 2]]).round(2).tolist()
    [77.9, 105.51]
    >>> arm = powercube().with_limits([(2, 3)] + [(-np.pi, np.pi)] * 3)    # q1 in (2, 3): the base reaches back
    >>> jr = joint_ranges(arm, [0, 0, 0.6], (-1, 1))
    >>> np.degrees(jr.sets[0][3]).round(1).tolist()    # q4 on (+1, +1): one arc through 180 deg, not [-180, 180]
    [[162.9, 214.4]]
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
    sets: list[tuple] = [((),) * 4 for _ in range(4)]
    for j, (b, e) in enumerate(inverse.BRANCHES):
        pc = clip_range(rr.sets[j], e0, e1)
        pieces.append(pc)
        if not pc:
            continue
        c = cand[j // 2]
        c = c[np.isfinite(c)]
        per: list[list] = [[], [], [], []]
        arcs = []                     # (start, end) of every arc between special points
        for a, bb in pc:
            if bb == a:
                arcs.append((a, a))
                continue
            k = np.arange(math.floor((a - PI) / TAU), math.ceil((bb + PI) / TAU) + 1)
            t = (c[None, :] + TAU * k[:, None]).ravel()
            t = np.sort(t[(t > a + _MERGE) & (t < bb - _MERGE)])
            t = t[np.concatenate([[True], np.diff(t) > _MERGE])] if t.size else t   # merge near-equal points
            t = np.concatenate([[a], t, [bb]])
            arcs += list(zip(t[:-1], t[1:]))
        u0, u1 = np.array(arcs).T
        d = np.minimum(1e-8, (u1 - u0) / 4)
        # inside each arc: just past each end and _INNER - 2 points between, where every joint is continuous
        f = np.linspace(0.0, 1.0, _INNER)[1:-1]
        inner = np.concatenate([(u0 + d)[:, None], u0[:, None] + f * (u1 - u0)[:, None], (u1 - d)[:, None]], axis=1)
        sol = inverse.ik(arm, P[None], inner.ravel(), base=b, elbow=e, q1_hint=h1)
        ok = sol.ok.reshape(inner.shape)
        if not ok.any():
            continue
        qi = sol.q.reshape(inner.shape + (4,))
        raw = inverse.planar_ik(arm, P, np.concatenate([u0, u1]), b, e).reshape(2, -1, 3)
        reported = []
        for n_arc in np.flatnonzero(ok.any(axis=1)):
            row = qi[n_arc][ok[n_arc]]                       # the valid inner values, in order along the arc
            first, last = row[0], row[-1]
            v = [row]
            if ok[n_arc, 0]:                                 # the ends as one-sided limits from inside
                v.insert(0, np.concatenate([[first[0]], raw[0, n_arc] + TAU * np.round((first[1:] - raw[0, n_arc])
                                                                                      / TAU)])[None])
            if ok[n_arc, -1]:
                v.append(np.concatenate([[last[0]], raw[1, n_arc] + TAU * np.round((last[1:] - raw[1, n_arc])
                                                                                  / TAU)])[None])
            reported.append(np.concatenate(v))
            arcs_q = np.unwrap(reported[-1], axis=0)          # continuous along the arc
            lo_a, hi_a = arcs_q.min(axis=0), arcs_q.max(axis=0)
            for n in range(4):
                lo_n = max(lo_a[n], lim_lo[n]) if hi_a[n] - lo_a[n] < TAU else lo_a[n]
                hi_n = min(hi_a[n], lim_hi[n]) if hi_a[n] - lo_a[n] < TAU else hi_a[n]
                per[n].append(_arc(lo_n, max(lo_n, hi_n)))
        okv = np.clip(np.concatenate(reported), lim_lo, lim_hi)        # as ik_all reports them
        lo[j], hi[j] = okv.min(axis=0), okv.max(axis=0)
        # each arc sweeps [min, max] of its values (monotone, continuous): their union is the joint's range
        sets[j] = tuple(tuple(union(per[n], tol=_GAP)) for n in range(4))
    return JointRanges(P.copy(), (e0, e1), lo, hi, tuple(pieces), inverse.BRANCHES, tuple(sets))


def _arc(a, b):
    """The values [a, b] (rad, a <= b, unwrapped) as a cyclic interval list."""
    if b - a >= TAU:
        return [FULL_CIRCLE]
    w = wrap_float(a) if not -PI < a <= PI else a
    if w == -PI:
        w = PI
    return [(w, b + (w - a))]
