"""The feasible eps set of a target, collision-free when a scene is given: the function behind ``Arm.redundant_range``."""
from __future__ import annotations

import os
from typing import Sequence

from .. import redundancy
from .._typing import ArrayLike
from ..models.arm import ArmModel
from ..redundancy import RedundantRange
from .scene import Scene
from .shapes import Shape
from .freeset import free_range

__all__ = ["redundant_range"]


def redundant_range(arm: ArmModel, p: ArrayLike, q1_hint: float | None = None, *,
                    obstacles: Scene | Shape | Sequence[Shape] | str | os.PathLike | None = None, margin: float = 0.0,
                    t: float | None = None) -> RedundantRange:
    """Exact feasible eps intervals per branch of one target ``p`` (3,) m, §3; minus collisions with ``obstacles``.

    Without ``obstacles``: :func:`redkin.redundancy.redundant_range` (reach and joint limits).
    With them (a :class:`redkin.Scene`, a shape, a list of shapes or a scene file):
    :func:`redkin.obstacles.freeset.free_range`, the set where every link capsule keeps
    ``margin`` (m) from every obstacle, moving obstacles taken at ``t`` (s, default 0).
    ``q1_hint`` rad: q1 on the base axis. Returns a :class:`redkin.RedundantRange`.

    Examples
    --------
    >>> from redkin import powercube
    >>> from redkin.obstacles import Sphere
    >>> ball = Sphere((0.3, 0.0, 0.7), 0.15)                  # above the target: cuts the eps set [-1.8766, -0.6193]
    >>> rr = redundant_range(powercube("lwa"), [0.45, 0.0, 0.35], obstacles=ball)
    >>> [(round(lo, 4), round(hi, 4)) for lo, hi in rr.intervals((+1, -1))], rr.measure().round(4).tolist()
    ([(-0.762, -0.6193)], [0.4889, 0.1427, 0.0, 0.0])
    """
    if obstacles is not None:
        return free_range(arm, p, obstacles, margin, t=t, q1_hint=q1_hint)
    return redundancy.redundant_range(arm, p, q1_hint=q1_hint)
