"""The best eps for one target on every branch, ties reported: :func:`best_eps` (``redkin.best_eps``, ``Arm.best_eps``).

"The eps with the best manipulability for this target." :func:`best_eps`
maximises an objective (a name, an :class:`~redkin.planning.objectives.Objective`
or a function ``f(arm, q) -> (...)``, larger is better) over the exact feasible
eps set of each branch, with :func:`redkin.planning.objectives.best_eps` (a
grid bracket projected onto the intervals, refined by golden section), and
returns a :class:`BestEps` with every branch's optimum and the branches that
tie with the best.

Ties are common, for two reasons of symmetry:

* the branch ``(-base, -elbow)`` at ``eps' = pi - eps`` is the SAME physical
  pose (q1 + pi, pi - q2, -q3, -q4): every objective of the pose alone has the
  same value there, wherever the limits allow both;
* reflecting the links about the line from the shoulder A to the end point D
  keeps A, D and the yaw axis and swaps the elbow: the other elbow at
  ``eps' = 2 atan2(n, m) - eps`` has the same manipulability.

With the preset's [-pi, pi] limits all four branches then tie for the best
manipulability; joint limits break the ties. :attr:`BestEps.ties` lists them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, NamedTuple

import numpy as np

from .._numeric import as_points
from .._typing import ArrayLike, Branch, FloatArray
from ..models.arm import ArmModel
from ..kinematics import inverse
from . import objectives as _objectives
from .objectives import DEFAULT_GRID_STEP, Objective

__all__ = ["BestEps", "Best", "best_eps", "TIE_RTOL"]

#: Values within this relative tolerance of the best (plus 1e-12 absolute) tie with it.
TIE_RTOL = 1e-8


class Best(NamedTuple):
    """The best branch of a :class:`BestEps`.

    Attributes
    ----------
    branch : (base, elbow)
        The first best branch in :data:`redkin.kinematics.BRANCHES` order.
    eps : float
        rad.
    value : float
        The objective there.
    q : ndarray, (4,)
        rad.
    ties : tuple of ((base, elbow), eps)
        Every branch within the tie tolerance of ``value``, ``branch`` first.
    """

    branch: tuple
    eps: float
    value: float
    q: np.ndarray
    ties: tuple


@dataclass(frozen=True, eq=False)
class BestEps:
    """The best eps of one target on each branch (:func:`best_eps`).

    Attributes
    ----------
    p : ndarray, (3,)
        m.
    objective : Objective
    eps : ndarray, (4,)
        rad in (-pi, pi], per branch of :attr:`branches`; NaN where the branch
        has no feasible eps or was not asked.
    value : ndarray, (4,)
        The objective there; -inf where none.
    q : ndarray, (4, 4)
        The configurations (branch, joint), rad; NaN where none.
    branches : tuple
        :data:`redkin.kinematics.BRANCHES`.
    """

    p: np.ndarray
    objective: Objective
    eps: np.ndarray
    value: np.ndarray
    q: np.ndarray
    branches: tuple = inverse.BRANCHES

    @property
    def ok(self) -> bool:
        """Whether any branch reaches the target."""
        return bool(np.isfinite(self.value).any())

    @property
    def best(self) -> Best | None:
        """The best branch with its ties (:class:`Best`), or None if no branch reaches the target."""
        if not self.ok:
            return None
        vmax = float(np.max(self.value))
        tol = TIE_RTOL * abs(vmax) + 1e-12
        ties = tuple((self.branches[k], float(self.eps[k])) for k in range(4)
                     if np.isfinite(self.value[k]) and self.value[k] >= vmax - tol)
        k = self.branches.index(ties[0][0])
        return Best(ties[0][0], float(self.eps[k]), float(self.value[k]), self.q[k].copy(), ties)

    @property
    def ties(self) -> tuple:
        """The branches that tie for the best value (``best.ties`` without the eps); () if none reaches."""
        b = self.best
        return () if b is None else tuple(br for br, _ in b.ties)

    def to_dict(self) -> dict:
        """JSON-ready: p (m), the objective's name, and per branch eps (rad) and value (None where none)."""
        f = lambda v: float(v) if np.isfinite(v) else None  # noqa: E731
        return {"p": [float(v) for v in self.p], "objective": self.objective.name,
                "branches": [{"base": b, "elbow": e, "eps": f(self.eps[k]), "value": f(self.value[k])}
                             for k, (b, e) in enumerate(self.branches)],
                "best": None if self.best is None else list(self.best.branch), "ties": [list(b) for b in self.ties]}

    def __repr__(self) -> str:
        rows = []
        best = self.best
        for k, (b, e) in enumerate(self.branches):
            mark = "" if best is None or (b, e) not in self.ties else ("  <- best" if (b, e) == best.branch
                                                                          else "  <- tie")
            if np.isfinite(self.value[k]):
                rows.append(f"  ({b:+d}, {e:+d}): eps = {self.eps[k]:.6g} rad ({math.degrees(self.eps[k]):.4g} deg), "
                            f"value = {self.value[k]:.6g}{mark}")
            else:
                rows.append(f"  ({b:+d}, {e:+d}): none")
        p = ", ".join(f"{v:.6g}" for v in self.p)
        return f"BestEps(p=[{p}] m, objective={self.objective.name!r},\n" + "\n".join(rows) + "\n)"


def _branches(branch):
    if isinstance(branch, str):
        if branch != "all":
            raise ValueError(f"branch must be 'all', (base, elbow), an index 0-3 or a list of them; got {branch!r}")
        return list(range(4))
    if isinstance(branch, (int, np.integer)) or (isinstance(branch, tuple) and len(branch) == 2
                                                 and set(branch) <= {1, -1}):
        return [inverse.branch_index(branch)]
    return sorted({inverse.branch_index(b) for b in branch})


def best_eps(arm: ArmModel, p: ArrayLike, objective: str | Objective | Callable[[ArmModel, FloatArray], ArrayLike] = "manipulability",
             branch: Branch | str = "all", eps_range: tuple[float, float] | None = None,
             grid_step: float = DEFAULT_GRID_STEP,
             iterations: int = 40) -> BestEps:
    """The eps maximising an objective for one target, on every branch, with ties between branches reported.

    Parameters
    ----------
    arm : ArmModel
    p : array_like, (3,)
        The end point (m).
    objective : {"manipulability", "limit-margin", "limits"}, Objective or callable
        What is maximised: eq. (45) manipulability (m^3), the smallest
        normalised joint-limit margin (:class:`redkin.planning.objectives.LimitMargin`),
        or a function ``f(arm, q) -> (...)``, larger is better, vectorised over
        ``q`` (..., 4) (index joints as ``q[..., j]``).
    branch : "all", (base, elbow), index or a list of them
        The branches searched; the others get NaN.
    eps_range : (lo, hi), optional
        rad; only eps in this range (mod 2 pi).
    grid_step : float
        rad; the bracketing grid (must divide 2 pi).
    iterations : int
        Golden-section steps.

    Returns
    -------
    BestEps
        ``eps`` (4,), ``value`` (4,), ``q`` (4, 4) per branch; ``best`` (branch,
        eps, value, q, ties); ``ties``.

    Examples
    --------
    >>> from redkin import powercube
    >>> r = best_eps(powercube(), [0.1, 0.15, 0.4])
    >>> r.best.branch, round(r.best.eps, 3), round(r.best.value, 5), r.ties
    ((1, 1), 2.349, 0.01706, ((1, 1), (1, -1), (-1, 1), (-1, -1)))
    >>> bool(abs(r.eps[3] - (math.pi - r.eps[0])) < 1e-6)        # the same pose on (-1, -1)
    True
    >>> best_eps(powercube("lwa"), [0.1, 0.15, 0.4]).ties           # the LWA limits keep two
    ((1, 1), (-1, 1))
    """
    P = as_points(p)
    if P.shape != (3,):
        raise ValueError(f"p must have shape (3,), got {P.shape}; for many targets use "
                         f"redkin.planning.objectives.best_eps")
    obj = _objectives.objective_from(objective)
    eps = np.full(4, np.nan)
    value = np.full(4, -np.inf)
    q = np.full((4, 4), np.nan)
    for k in _branches(branch):
        b = inverse.BRANCHES[k]
        e, v = _objectives.best_eps(arm, P[None], b, obj, grid_step, iterations, eps_range=eps_range)
        if np.isfinite(e[0]):
            eps[k], value[k] = e[0], v[0]
            q[k] = inverse.ik(arm, P, e[0], base=b[0], elbow=b[1]).q
    return BestEps(P.copy(), obj, eps, value, q)
