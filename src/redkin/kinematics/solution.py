"""The result types of the IK, shared by every n: branches, status bits, :class:`IKSolution`.

:func:`redkin.kinematics.ik_all` (any n) and :func:`redkin.kinematics.nlink.ik_all_n` (the general
kernel) both return an :class:`IKSolution`; the bits of :class:`Status` are the kernels' own
(:mod:`redkin._backend.ik`), with one limit bit per joint up to q12.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from .._backend import ik as K
from .._numeric import wrap
from .._typing import ArrayLike, Branch, JointKey

__all__ = ["Status", "IKSolution", "BRANCHES", "DEFAULT_BRANCH", "branch_index", "parse_branch", "describe",
           "INVALID", "TOO_FAR_BIT", "new_solution"]

#: Branch order of :func:`ik_all`: (base, elbow).
BRANCHES = ((+1, +1), (+1, -1), (-1, +1), (-1, -1))
#: The branch taken wherever one branch is taken by default (track, best_eps, figures, the CLI):
#: base in front (m >= 0), elbow +1 (q3 >= 0).
DEFAULT_BRANCH = (+1, +1)


class Status(enum.IntFlag):
    """Why a branch is what it is; a bit set, stored as uint8.

    ``BASE_AXIS`` and ``SHOULDER`` are notes on a valid solution (a joint is
    free and was taken from the hint); all other bits make the branch invalid.
    """

    OK = 0
    BASE_AXIS = K.BASE_AXIS   #: target on the base axis: q1 is free, taken from the ``q1`` hint
    SHOULDER = K.SHOULDER     #: wrist C at the shoulder A (S = 0, needs l2 = l3): q2 free, from the ``q2`` hint
    TOO_FAR = K.TOO_FAR       #: |AC| > l2 + l3: out of reach
    TOO_NEAR = K.TOO_NEAR     #: |AC| < |l2 - l3|: out of reach
    Q1_LIMIT = K.Q_LIMIT[0]   #: q1 outside its limits
    Q2_LIMIT = K.Q_LIMIT[1]
    Q3_LIMIT = K.Q_LIMIT[2]
    Q4_LIMIT = K.Q_LIMIT[3]
    #: joints 5 .. 12 of an n-link arm (eqs. 40-42); their status arrays are uint16
    Q5_LIMIT = 16 << 4
    Q6_LIMIT = 16 << 5
    Q7_LIMIT = 16 << 6
    Q8_LIMIT = 16 << 7
    Q9_LIMIT = 16 << 8
    Q10_LIMIT = 16 << 9
    Q11_LIMIT = 16 << 10
    Q12_LIMIT = 16 << 11
    #: hypot(x, y) < |d|: the target is inside the cylinder the offset chain plane cannot enter (both reach bits)
    INSIDE_OFFSET = K.INSIDE_OFFSET


#: Status values at or above this make a branch invalid (every invalid bit is >= TOO_FAR).
TOO_FAR_BIT = K.TOO_FAR

INVALID = Status.TOO_FAR | Status.TOO_NEAR | Status.Q1_LIMIT | Status.Q2_LIMIT | Status.Q3_LIMIT | Status.Q4_LIMIT
for _j in range(5, 13):
    INVALID |= Status[f"Q{_j}_LIMIT"]

_TEXT = {
    Status.BASE_AXIS: "target on the base axis: q1 free, taken from the hint",
    Status.SHOULDER: "wrist at the shoulder: q2 free, taken from the hint",
    Status.TOO_FAR: "out of reach: wrist farther than l2+l3 from the shoulder",
    Status.TOO_NEAR: "out of reach: wrist nearer than |l2-l3| to the shoulder",
    Status.Q1_LIMIT: "q1 outside its limits",
    Status.Q2_LIMIT: "q2 outside its limits",
    Status.Q3_LIMIT: "q3 outside its limits",
    Status.Q4_LIMIT: "q4 outside its limits",
    **{Status[f"Q{_j}_LIMIT"]: f"q{_j} outside its limits" for _j in range(5, 13)},
}


def branch_index(branch: Branch) -> int:
    """Index in :data:`BRANCHES` of a branch given as (base, elbow) or as its index 0-3.

    Examples
    --------
    >>> branch_index((+1, -1)), branch_index(3)
    (1, 3)
    """
    if isinstance(branch, (int, np.integer)) and not isinstance(branch, bool):
        if 0 <= branch < 4:
            return int(branch)
    else:
        try:
            return BRANCHES.index(tuple(int(v) for v in branch))  # type: ignore[union-attr]  # TypeError: caught
        except (TypeError, ValueError):
            pass
    raise ValueError(f"branch must be (base, elbow) with each +1 or -1, or an index 0-3; got {branch!r}")


def parse_branch(branch: Branch) -> tuple:
    """A branch as ``(base, elbow)``, from (base, elbow) or its index 0-3 in :data:`BRANCHES`.

    The one place a branch argument is parsed; ValueError otherwise.

    Examples
    --------
    >>> parse_branch(1), parse_branch((-1, -1))
    ((1, -1), (-1, -1))
    """
    return BRANCHES[branch_index(branch)]


_INSIDE_TEXT = "out of reach: target inside the offset cylinder (hypot(x, y) < |d|, the lateral offset)"


def describe(status: int) -> str:
    """A one-line text for one status value, e.g. ``'q2 outside its limits'``.

    Examples
    --------
    >>> describe(Status.OK)
    'ok'
    >>> describe(Status.Q2_LIMIT | Status.Q4_LIMIT)
    'q2 outside its limits; q4 outside its limits'
    >>> describe(Status.INSIDE_OFFSET)
    'out of reach: target inside the offset cylinder (hypot(x, y) < |d|, the lateral offset)'
    """
    s = int(status)
    if s & K.INSIDE_OFFSET == K.INSIDE_OFFSET:           # both reach bits: only the offset cylinder sets them
        return "; ".join([_INSIDE_TEXT] + [t for bit, t in _TEXT.items() if s & bit & ~K.INSIDE_OFFSET])
    parts = [t for bit, t in _TEXT.items() if s & bit]
    if not parts:
        return "ok"
    return ("ok; " if not s & INVALID else "") + "; ".join(parts)


@dataclass(frozen=True, eq=False)
class IKSolution:
    """IK result: configurations, validity and reasons.

    Attributes
    ----------
    q : ndarray, ``(..., 1 + n)`` for one branch, ``(..., 4, 1 + n)`` for :func:`ik_all`
        (the second-last axis is the branch, in :data:`BRANCHES` order). NaN
        where invalid.
    ok : ndarray of bool, ``(...)`` or ``(..., 4)``.
    status : ndarray of uint8 (n = 3) or uint16, same shape as ``ok``; bits of :class:`Status`.
    branches : tuple of (base, elbow)

    Notes
    -----
    The arrays are new for every call, except with ``ik_all(..., out=...)``,
    where they are the caller's buffers.
    """

    q: np.ndarray
    ok: np.ndarray
    status: np.ndarray
    branches: tuple

    def reasons(self) -> np.ndarray:
        """Text of every status value (same shape as ``status``)."""
        return np.vectorize(describe, otypes=[object])(self.status)

    def __repr__(self) -> str:
        shape = self.ok.shape
        if self.ok.size == len(self.branches):
            lines = [f"  ({b[0]:+d}, {b[1]:+d}): q={np.array2string(qq, precision=6)} {describe(st)}"
                     for b, qq, st in zip(self.branches, self.q.reshape(-1, self.q.shape[-1]),
                                          self.status.reshape(-1))]
            return "IKSolution(\n" + "\n".join(lines) + "\n)"
        return (f"IKSolution(shape={shape}, branches={self.branches}, "
                f"valid={int(self.ok.sum())}/{self.ok.size})")

    # -- a solution per branch: indexing, iteration, choice (issue 9) --------------------------
    # Indexing selects a BRANCH, not a target: ``sols[0]``, ``sols[(+1, -1)]``. For targets, index
    # the arrays (``sols.q[i]``). These methods only read the four fields.
    def __len__(self) -> int:
        """The number of branches held (4 from :func:`ik_all`, 1 from :func:`ik`)."""
        return len(self.branches)

    def _branch_key(self, key) -> int:
        n = len(self.branches)
        if isinstance(key, (int, np.integer)) and not isinstance(key, bool):
            if -n <= key < n:
                return int(key) % n
            raise IndexError(f"branch index {key} out of range for {n} branch(es)")
        try:
            b = parse_branch(key)
        except ValueError:
            raise KeyError(f"a branch is an index 0-{n - 1} or (base, elbow) with each +1 or -1; got {key!r}") from None
        if b not in self.branches:
            raise KeyError(f"branch {b} is not in this solution (branches {self.branches})")
        return self.branches.index(b)

    def __getitem__(self, key) -> "IKSolution":
        """The one-branch solution of a branch: ``key`` an index into :attr:`branches` or ``(base, elbow)``.

        Returns an IKSolution with ``q`` (..., 4), ``ok`` and ``status`` (...).

        Examples
        --------
        >>> from redkin import powercube
        >>> from redkin.kinematics import ik_all
        >>> sols = ik_all(powercube("lwa"), [0.45, 0.0, 0.35], -1.0)
        >>> sols[(+1, -1)].branch, bool(sols[(+1, -1)].ok), bool(sols[0].ok)
        ((1, -1), True, False)
        """
        k = self._branch_key(key)
        if len(self.branches) == 1:
            return self
        return IKSolution(self.q[..., k, :], self.ok[..., k], self.status[..., k], (self.branches[k],))

    def __iter__(self):
        """The one-branch solutions, in :attr:`branches` order."""
        return (self[k] for k in range(len(self.branches)))

    @property
    def branch(self) -> tuple:
        """``(base, elbow)`` of a one-branch solution; ValueError if it holds several branches."""
        if len(self.branches) != 1:
            raise ValueError(f"this solution holds {len(self.branches)} branches; index it: sols[k] or "
                             f"sols[(base, elbow)]")
        return tuple(self.branches[0])

    def valid(self) -> list:
        """The one-branch solutions that are valid (at every target of a batch), in branch order.

        Examples
        --------
        >>> from redkin import powercube
        >>> from redkin.kinematics import ik_all
        >>> [s.branch for s in ik_all(powercube("lwa"), [0.45, 0.0, 0.35], -1.0).valid()]
        [(1, -1)]
        """
        return [s for s in self if bool(np.all(s.ok))]

    def best_index(self, key: JointKey | None = None, *, near: ArrayLike | None = None,
                   weights: ArrayLike | None = None) -> np.ndarray:
        """Index of the best valid branch per target, ``(...)`` int; -1 where no branch is valid.

        Parameters
        ----------
        key : callable, optional
            ``key(q) -> (...)`` for ``q`` (..., 4) rad; LARGER is better (as the
            objectives of :mod:`redkin.planning.objectives`), e.g.
            ``arm.manipulability``.
        near : array_like, (4,) or (..., 4), optional
            rad; the branch nearest to this configuration instead: the smallest
            ``sum_j w_j angdiff(q_j, near_j)^2`` (every joint wrapped: the
            solution does not know the limits; :func:`redkin.redundancy.ik_nearest`
            also chooses eps and treats limited joints exactly).
        weights : array_like, (4,), optional
            The ``w_j`` of ``near`` (default 1).

        Notes
        -----
        Exactly one of ``key`` and ``near``; ties go to the first branch.
        """
        if (key is None) == (near is None):
            raise ValueError("give key= (a function of q, larger is better) or near= (a configuration), not both")
        n = len(self.branches)
        q = self.q[..., None, :] if n == 1 else self.q
        ok = self.ok[..., None] if n == 1 else self.ok
        qs = np.where(ok[..., None], q, 0.0)
        if near is not None:
            s = np.asarray(near, dtype=float)
            nj = self.q.shape[-1]
            if s.shape[-1:] != (nj,) or not np.all(np.isfinite(s)):
                raise ValueError(f"near must be finite joint angles of shape (..., {nj}) (rad), got shape {s.shape}")
            w = np.ones(nj) if weights is None else np.asarray(weights, dtype=float)
            if w.shape != (nj,) or not np.all(np.isfinite(w)) or np.any(w < 0):
                raise ValueError(f"weights must be {nj} finite values >= 0, got {weights!r}")
            d = wrap(qs - s[..., None, :])
            score = -np.sum(w * d * d, axis=-1)
        else:
            score = np.asarray(key(qs), dtype=float)  # type: ignore[misc]  # key is given where near is not
            if score.shape != ok.shape:
                raise ValueError(f"key returned shape {score.shape} for q of shape {qs.shape}; it must return "
                                 f"q.shape[:-1] (index joints as q[..., j])")
        score = np.where(ok & ~np.isnan(score), score, -np.inf)
        k = np.argmax(score, axis=-1)
        return np.where(np.any(ok, axis=-1), k, -1)

    def best(self, key: JointKey | None = None, *, near: ArrayLike | None = None,
             weights: ArrayLike | None = None) -> IKSolution | None:
        """The best valid branch of ONE target as a one-branch IKSolution, or None if no branch is valid.

        ``key`` (larger is better) or ``near`` as in :meth:`best_index`; for a
        batch use :meth:`best_index`.

        Examples
        --------
        >>> import numpy as np
        >>> from redkin import powercube
        >>> from redkin.kinematics import ik_all
        >>> arm = powercube()
        >>> sols = ik_all(arm, [0.45, 0.0, 0.35], -1.0)
        >>> sols.best(near=[0.0, 1.4, -1.7, -0.7]).branch
        (1, -1)
        >>> s = sols.best(key=arm.manipulability)         # larger is better
        >>> s.branch, round(float(arm.manipulability(s.q)), 5)
        ((1, -1), 0.07145)
        """
        if self.ok.size != len(self.branches):
            n = self.ok.size // len(self.branches)
            raise ValueError(f"best() picks a branch of one target; this solution has {n} targets: use best_index()")
        k = int(np.asarray(self.best_index(key, near=near, weights=weights)).reshape(-1)[0])
        return None if k < 0 else self[k]



def new_solution(q, ok, status, branches, _new=object.__new__):
    """An IKSolution without the dataclass __init__ (the hot path of the single-target calls)."""
    s = _new(IKSolution)
    d = s.__dict__
    d["q"] = q
    d["ok"] = ok
    d["status"] = status
    d["branches"] = branches
    return s
