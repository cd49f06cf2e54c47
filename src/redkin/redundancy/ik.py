"""IK in either mode: the closed form on one branch at a given eps, or the solution nearest to a configuration.

:func:`ik` is the function behind :meth:`redkin.Arm.ik`. With ``eps`` (or ``phi``) it is
:func:`redkin.kinematics.ik`; with ``q_seed`` and no eps it is :func:`redkin.redundancy.ik_nearest`
over the branches ``base`` / ``elbow`` select (all four when they are not given).
"""
from __future__ import annotations

from .. import kinematics
from .._typing import ArrayLike
from ..kinematics import BRANCHES, IKSolution
from ..models.arm import ArmModel
from .nearest import NearestSolution, ik_nearest

__all__ = ["ik", "EITHER"]


class _Either:
    """The default of ``ik``'s base and elbow: +1 with eps, either sign with q_seed (a sentinel that reads +1)."""

    def __repr__(self):
        return "+1"


#: The default ``base`` / ``elbow`` of :func:`ik`.
EITHER = _Either()
#: Its type (for annotations).
Either = _Either


def ik(arm: ArmModel, p: ArrayLike, eps: ArrayLike | None = None, base: int | _Either = EITHER,
       elbow: int | _Either = EITHER, q1_hint: ArrayLike | None = None, q2_hint: ArrayLike | None = None, *,
       q_seed: ArrayLike | None = None, 
       weights: ArrayLike | None = None, norm: str = "l2", eps_range: tuple[float, float] | None = None, phi: ArrayLike | None = None) -> IKSolution | NearestSolution:
    """Inverse kinematics: one branch at a given eps, or the solution nearest to ``q_seed``.

    * ``ik(arm, p, eps, base=+1, elbow=+1)``: the closed form, eqs. (19)-(39), on one branch
      (:func:`redkin.kinematics.ik`): an :class:`redkin.IKSolution` with ``q`` (..., 1 + n),
      ``ok`` and ``status`` (...). An n-link arm takes ``phi`` (..., n - 2) instead of eps.
    * ``ik(arm, p, q_seed=q_now)``: eps omitted: the solution nearest to ``q_seed`` (..., 1 + n)
      rad over every branch (or those ``base`` / ``elbow`` select when given) and the whole
      feasible eps set, the certified global minimum of the weighted joint distance
      (:func:`redkin.redundancy.ik_nearest`, which explains ``weights``, ``norm`` and
      ``eps_range``): a :class:`redkin.redundancy.NearestSolution`.

    ``p`` (..., 3) m; ``eps`` rad; ``q1_hint``, ``q2_hint`` rad (default the arm's
    ``default_hints``; in nearest mode the seed's q1 / q2).

    Examples
    --------
    >>> from redkin import powercube
    >>> arm = powercube("lwa")
    >>> ik(arm, [0.45, 0.0, 0.35], -1.0, base=+1, elbow=-1).q.round(4).tolist()
    [0.0, 1.3965, -1.6566, -0.7399]
    >>> near = ik(arm, [0.45, 0.0, 0.35], q_seed=[0.1, 0.9, -1.2, -0.4])
    >>> near.branch, round(float(near.eps), 4), round(float(near.distance), 4)
    ((1, -1), -1.0559, 0.7566)
    """
    if q_seed is None:
        if eps is None and phi is None and len(arm.links) != 2:
            raise TypeError("ik() needs eps (rad: one branch at that eps) or q_seed= (the nearest solution); "
                            "an n-link arm takes phi= (the absolute angles of links 3..n)")
        return kinematics.ik(arm, p, eps, 1 if base is EITHER else base, 1 if elbow is EITHER else elbow,  # type: ignore[arg-type]
                             q1_hint, q2_hint, phi=phi)
    if eps is not None:
        raise ValueError("give eps (one branch at that eps) or q_seed (the nearest solution over every eps), "
                         "not both")
    for name, v in (("base", base), ("elbow", elbow)):
        if v is not EITHER and (isinstance(v, bool) or v not in (1, -1)):
            raise ValueError(f"{name} must be +1 or -1, got {v!r}")
    branches = "all" if base is EITHER and elbow is EITHER else \
        [b for b in BRANCHES if (base is EITHER or b[0] == base) and (elbow is EITHER or b[1] == elbow)]
    return ik_nearest(arm, p, q_seed, weights=weights, norm=norm, branches=branches,
                      eps_range=eps_range, q1_hint=q1_hint, q2_hint=q2_hint)
