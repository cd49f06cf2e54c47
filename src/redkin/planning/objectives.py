"""What a policy maximises over eps (paper §4, eqs. 45 and 47), and the per-sample optimum.

An objective is a value ``objective(arm, q) -> (...)``, larger is better, for
joint angles ``q`` (..., 4) (rad) that reach the target:

* :class:`Manipulability` — Yoshikawa's manipulability ``sqrt(det(J J^T))``, eq. (45) (m^3);
* :class:`LimitMargin` — the smallest normalised joint-limit margin of the
  pitch joints, ``min(q - lo, hi - q) / (hi - lo)`` (see :func:`margins`);
* any function ``f(arm, q) -> (...)``, larger is better, wrapped by
  :func:`objective_from` as a :class:`FunctionObjective` (it must be vectorised:
  index joints as ``q[..., j]``).

:func:`best_eps` maximises one at each end point independently (eq. 47 at one
sample); the policies of :mod:`redkin.planning.policies` couple the samples.

Examples
--------
>>> from redkin import powercube
>>> arm = powercube("lwa")
>>> q = [0.0, 0.5, 1.0, -0.5]
>>> round(float(Manipulability()(arm, q)), 5), round(float(LimitMargin()(arm, q)), 4)
(0.04255, 0.2462)
"""
from __future__ import annotations

import abc
import math
from dataclasses import dataclass
from typing import Callable, ClassVar

import numpy as np

from .._numeric import TAU, wrap
from .._typing import ArrayLike, Branch, FloatArray
from ..models.arm import ArmModel
from ..kinematics import forward, inverse
from . import serial
from .feasible import DEFAULT_GRID_STEP, eps_grid, evaluate, feasible_sets, on_grid, window

__all__ = ["Objective", "Manipulability", "LimitMargin", "FunctionObjective", "Preferred", "OBJECTIVES",
           "objective_from", "margins", "min_margin", "best_eps", "FULL_TURN", "DEFAULT_GRID_STEP"]

#: A joint whose limits span at least this much (rad) has no limit (a continuous joint).
FULL_TURN = TAU - 1e-9


def margins(arm: ArmModel, q: ArrayLike, limits: ArrayLike | None = None) -> FloatArray:
    """Normalised joint-limit margins ``min(q - lo, hi - q) / (hi - lo)``, ``(..., 4)``.

    Parameters
    ----------
    arm : ArmModel
    q : array_like, (..., 4)
        Joint angles (rad).
    limits : array_like, (4, 2), optional
        rad; replaces the arm's limits.

    Returns
    -------
    ndarray, (..., 4)
        Dimensionless: in [0, 0.5] inside the limits, negative outside; NaN on
        joints whose limits span a full turn or more (:data:`FULL_TURN`: no limit).

    Examples
    --------
    >>> from redkin import powercube
    >>> margins(powercube("lwa"), [0.0, 0.985, -1.97, 0.0]).round(3).tolist()
    [0.5, 0.25, 0.0, 0.5]
    """
    q = np.asarray(q, dtype=float)
    lim = arm.limits if limits is None else np.asarray(limits, dtype=float)
    lo, hi = lim[:, 0], lim[:, 1]
    span = hi - lo
    m = np.minimum(q - lo, hi - q) / np.maximum(span, 1e-300)
    return np.where(span >= FULL_TURN, np.nan, m)


def min_margin(m: FloatArray, none: float = np.nan) -> FloatArray:
    """Smallest margin over the last axis, ignoring NaN (unlimited joints); ``none`` where all are NaN.

    Examples
    --------
    >>> min_margin(np.array([[np.nan, 0.2, 0.1, np.nan], [np.nan] * 4])).tolist()
    [0.1, nan]
    """
    m = np.asarray(m, dtype=float)
    with np.errstate(all="ignore"):
        return np.where(np.all(np.isnan(m), axis=-1), none, np.nanmin(np.where(np.isnan(m), np.inf, m), axis=-1))


class Objective(abc.ABC):
    """A function of the joint angles to maximise over eps; subclasses are frozen dataclasses.

    ``objective(arm, q)`` takes ``q`` (..., 4) (rad, finite) and returns (...), larger is better.
    """

    #: The registered name (:data:`OBJECTIVES`).
    name: ClassVar[str] = ""

    @abc.abstractmethod
    def __call__(self, arm: ArmModel, q: ArrayLike) -> np.ndarray:
        """The objective at q (..., 4) rad: (...)."""


@serial.register
@dataclass(frozen=True)
class Manipulability(Objective):
    """Yoshikawa's manipulability ``M = sqrt(det(J J^T))`` of the position Jacobian, eq. (45) (m^3).

    Examples
    --------
    >>> from redkin import powercube
    >>> round(float(Manipulability()(powercube(), [0.0, 0.5, 1.0, -0.5])), 5)
    0.04255
    """

    name: ClassVar[str] = "manipulability"

    def __call__(self, arm: ArmModel, q: ArrayLike) -> FloatArray:
        return forward.manipulability(arm, q)


@serial.register
@dataclass(frozen=True)
class LimitMargin(Objective):
    """The smallest normalised joint-limit margin of q2..q4 (dimensionless, <= 0.5; see :func:`margins`).

    eps moves q2..q4 only (q1 is fixed on a branch), so maximising this also
    maximises the margin over all four joints. Where none of q2..q4 is limited
    the value is 0.5.

    Parameters
    ----------
    elbow : {+1, -1}, optional
        Also bound q3 by its branch's own range, [0, pi] for elbow +1 and
        [-pi, 0] for -1: q3 = 0 (links 2 and 3 aligned) and |q3| = pi (folded)
        are the reach boundaries of a branch and singular. The ``"limits"``
        policy uses this to keep away from them once the limit margin is secured.

    Examples
    --------
    >>> from redkin import powercube
    >>> q = [0.0, 0.5, 0.3, -0.5]
    >>> LimitMargin()(powercube(), q), round(float(LimitMargin(elbow=1)(powercube(), q)), 4)
    (array(0.5), 0.0955)
    """

    elbow: int | None = None
    name: ClassVar[str] = "limits"

    def __post_init__(self):
        if self.elbow is not None and self.elbow not in (1, -1):
            raise ValueError(f"elbow must be None, +1 or -1, got {self.elbow!r}")

    def __call__(self, arm: ArmModel, q: ArrayLike) -> FloatArray:
        if self.elbow is None:
            return min_margin(margins(arm, q)[..., 1:], none=0.5)
        lim = np.array(arm.limits, dtype=float)
        b = (0.0, math.pi) if self.elbow > 0 else (-math.pi, 0.0)
        lim[2] = (max(lim[2, 0], b[0]), min(lim[2, 1], b[1]))
        return min_margin(margins(arm, q, lim)[..., 1:], none=0.5)


@dataclass(frozen=True)
class FunctionObjective(Objective):
    """A user's function ``fn(arm, q) -> (...)`` as an objective, larger is better.

    ``fn`` gets ``q`` (..., 4) rad (a whole grid of configurations at once) and
    must return ``q.shape[:-1]`` values: index joints as ``q[..., j]``.
    ``label`` is what reports print (default the function's name).

    Examples
    --------
    >>> from redkin import powercube
    >>> f = FunctionObjective(lambda arm, q: -abs(q[..., 3]), "small q4")
    >>> f.name, f(powercube(), np.array([[0.0, 0.5, 1.0, -0.5]])).tolist()
    ('small q4', [-0.5])
    """

    fn: Callable
    label: str = ""

    def __post_init__(self):
        if not callable(self.fn):
            raise TypeError(f"an objective must be callable f(arm, q) -> (...), got {self.fn!r}")
        object.__setattr__(self, "name", self.label or getattr(self.fn, "__name__", "objective"))

    def __call__(self, arm: ArmModel, q: ArrayLike) -> FloatArray:
        q = np.asarray(q, dtype=float)
        v = np.asarray(self.fn(arm, q), dtype=float)
        if v.shape != q.shape[:-1]:
            raise ValueError(f"objective {self.name!r} returned shape {v.shape} for q of shape {q.shape}; it must "
                             f"return q.shape[:-1] = {q.shape[:-1]} (index joints as q[..., j])")
        return v


@dataclass(frozen=True)
class Preferred(Objective):
    """``objective / scale - weight * angdiff(eps, eps0)^2``: an objective with a preferred eps (rad).

    ``eps = q2 + q3 + q4``; ``weight`` per rad^2 relative to ``scale`` (the
    objective's best value, so that the weight means the same for every objective).

    Examples
    --------
    >>> from redkin import powercube
    >>> p = Preferred(Manipulability(), 0.0, 1.0, 0.05)
    >>> round(float(p(powercube(), [0.0, 0.5, 1.0, -0.5])), 4)
    -0.1491
    """

    objective: Objective
    eps0: float
    weight: float
    scale: float = 1.0
    name: ClassVar[str] = "preferred"

    def __call__(self, arm: ArmModel, q: ArrayLike) -> FloatArray:
        q = np.asarray(q, dtype=float)
        d = wrap(q[..., 1] + q[..., 2] + q[..., 3] - self.eps0)
        return self.objective(arm, q) / self.scale - self.weight * d * d


#: The objectives by name ("limit-margin" is another name of "limits").
OBJECTIVES = {"manipulability": Manipulability, "limits": LimitMargin, "limit-margin": LimitMargin}


def objective_from(objective: Objective | str | Callable[[ArmModel, FloatArray], ArrayLike]) -> Objective:
    """An :class:`Objective` from itself, its name in :data:`OBJECTIVES`, or a function ``f(arm, q) -> (...)``.

    Examples
    --------
    >>> objective_from("limits"), objective_from("limit-margin")
    (LimitMargin(elbow=None), LimitMargin(elbow=None))
    >>> objective_from(lambda arm, q: q[..., 0]).name
    '<lambda>'
    """
    if isinstance(objective, Objective):
        return objective
    if isinstance(objective, str) and objective in OBJECTIVES:
        return OBJECTIVES[objective]()
    if callable(objective) and not isinstance(objective, (type, str)):
        return FunctionObjective(objective)
    raise ValueError(f"objective must be an Objective, one of {', '.join(map(repr, OBJECTIVES))} or a function "
                     f"f(arm, q) -> (...), got {objective!r}")


def best_eps(arm: ArmModel, points: ArrayLike, branch: Branch = inverse.DEFAULT_BRANCH,
             objective: Objective | str | Callable[[ArmModel, FloatArray], ArrayLike] = "manipulability",
             grid_step: float = DEFAULT_GRID_STEP,
             iterations: int = 40, eps_range: tuple[float, float] | None = None) -> tuple[FloatArray, FloatArray]:
    """The globally best eps at each point, independently: eq. (47) as a 1-D problem on known intervals.

    Brackets the maximum on the eps grid projected onto the exact feasible
    intervals of :func:`redkin.redundancy.redundant_ranges`, then refines it by
    a vectorised bounded golden-section search on ``[e - step, e + step]``
    intersected with the interval holding the bracket.

    Parameters
    ----------
    arm, points, branch, eps_range
        As :func:`redkin.planning.feasible.feasible_sets`: the arm, the end points (N, 3) (m), the IK
        branch and an optional (lo, hi) (rad) that eps must lie in (mod 2 pi).
    objective : Objective, {"manipulability", "limits", "limit-margin"} or callable
        What is maximised, e.g. eq. (45) manipulability (m^3), the pitch-joint
        limit margin (see :class:`LimitMargin`), or ``f(arm, q) -> (...)``.
    grid_step : float
        Bracketing grid step (rad); must divide 2 pi.
    iterations : int
        Golden-section steps (each shrinks the bracket by 0.618).

    Returns
    -------
    eps : ndarray, (N,)
        rad in (-pi, pi], NaN where the branch's feasible set is empty.
    value : ndarray, (N,)
        The objective there (-inf where empty).

    Examples
    --------
    >>> from redkin import powercube
    >>> e, m = best_eps(powercube(), [[0.1, 0.15, 0.4]])
    >>> round(float(e[0]), 3), round(float(m[0]), 5)
    (2.349, 0.01706)
    """
    branch = inverse.parse_branch(branch)
    objective = objective_from(objective)
    P = np.asarray(points, dtype=float).reshape(-1, 3)
    IV, _ = feasible_sets(arm, P, branch, eps_range)
    g = eps_grid(grid_step)
    E, f, _, _ = on_grid(arm, P, IV, g, grid_step, branch, objective)
    k = np.argmax(f, axis=1)
    rows = np.arange(P.shape[0])
    e0, f0 = E[rows, k], f[rows, k]
    have = np.isfinite(f0)
    a, b = window(np.where(have, e0, 0.0), grid_step, IV)
    e1, f1 = _golden(arm, P, a, b, branch, objective, iterations)
    better = have & (f1 > f0)
    e = np.where(better, e1, e0)
    v = np.where(better, f1, f0)
    return np.where(have, wrap(e), np.nan), np.where(have, v, -np.inf)


def _golden(arm, P, a, b, branch, objective, iterations):
    """Vectorised golden-section maximisation of the objective on [a, b] per point."""
    r = (math.sqrt(5) - 1) / 2
    c, d = b - r * (b - a), a + r * (b - a)
    fc = evaluate(arm, P, c[:, None], branch, objective)[0][:, 0]
    fd = evaluate(arm, P, d[:, None], branch, objective)[0][:, 0]
    for _ in range(iterations):
        left = fc >= fd                      # maximum in [a, d]
        b = np.where(left, d, b)
        a = np.where(left, a, c)
        nc = np.where(left, b - r * (b - a), d)
        nd = np.where(left, c, a + r * (b - a))
        fnew = evaluate(arm, P, np.where(left, nc, nd)[:, None], branch, objective)[0][:, 0]
        fc, fd = np.where(left, fnew, fd), np.where(left, fc, fnew)
        c, d = nc, nd
    e = np.where(fc >= fd, c, d)
    return e, np.maximum(fc, fd)
