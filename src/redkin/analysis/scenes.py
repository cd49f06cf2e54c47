"""Random obstacle scenes near a path: the test scenes of the studies, the report and the benchmarks.

A scene generator is not a policy: it tracks the path itself (:func:`redkin.planning.track`) to know
where the links swing, so it lives above :mod:`redkin.planning` (it used to sit in
``planning/avoidance.py`` and import ``track`` inside a function, an import cycle).
"""
from __future__ import annotations

import math

import numpy as np

from .._typing import Branch
from ..models.arm import ArmModel
from ..planning import Path

from ..kinematics import forward
from ..obstacles import Scene, Sphere
from ..planning import track

__all__ = ["scene_near_path"]


def scene_near_path(arm: ArmModel, path: Path, rng: np.random.Generator, dt: float = 0.05,
                    count: tuple[int, int] = (1, 3), radius: tuple[float, float] = (0.03, 0.06),
                    branch: Branch = (1, 1)) -> Scene:
    """A random scene of 1-3 spheres placed near the arm swept along ``path`` (for studies and the benchmark).

    Each sphere is centred on a random point of link A-B or B-C (the links
    that swing with eps) of the arm tracking ``path`` with a random constant eps
    at a random sample, moved by up to 5 cm, with a radius drawn from ``radius``
    (m); spheres within 10 cm of the path itself or touching the column are
    drawn again (nothing could avoid those). ``rng`` a :class:`numpy.random.Generator`.

    Examples
    --------
    >>> from redkin import powercube, paths
    >>> len(scene_near_path(powercube(), paths.eq43(), np.random.default_rng(0))) in (1, 2, 3)
    True
    """
    spheres: list[Sphere] = []
    n = int(rng.integers(count[0], count[1] + 1))
    while len(spheres) < n:
        tr = track(arm, path, dt, policy="constant", branch=branch, eps=float(rng.uniform(-math.pi, math.pi)))
        good = np.flatnonzero(tr.valid)
        if not good.size:
            continue
        i = int(rng.choice(good))
        pts = forward.joint_positions(arm, tr.q[i])
        k = int(rng.integers(1, 3))
        c = pts[k] + rng.uniform() * (pts[k + 1] - pts[k]) + rng.uniform(-0.05, 0.05, 3)
        rad = float(rng.uniform(*radius))
        if np.min(np.linalg.norm(tr.p - c, axis=1)) < rad + 0.10 or \
                np.hypot(c[0], c[1]) < rad + arm.link_radii[0] + 0.02 and c[2] < arm.base_height + rad + 0.02:
            continue
        spheres.append(Sphere(tuple(c), rad))
    return Scene(spheres)
