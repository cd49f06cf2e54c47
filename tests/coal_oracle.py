"""coal (the maintained FCL) as the distance oracle of the obstacle tests: frames, capsules and one distance call.

An independent implementation of the distances redkin computes in closed form. Import it after
``pytest.importorskip("coal")`` (the module imports coal itself); the obstacle benchmarks use it too
(benchmarks/bench_obstacles.py).
"""
from __future__ import annotations

import numpy as np
import coal

#: GJK tolerance of every query (m): the reference is good to well below the tests' 1e-9 m.
GJK_TOLERANCE = 1e-13


def frame(R=None, p=(0, 0, 0)):
    """A coal transform: rotation ``R`` (3, 3) (default the identity) and translation ``p`` (3,) m."""
    T = coal.Transform3s()
    if R is not None:
        T.setRotation(np.asarray(R, dtype=float))
    T.setTranslation(np.asarray(p, dtype=float))
    return T


def z_to(d):
    """A rotation (3, 3) taking +z to the direction of ``d`` (3,) (coal's capsules lie along z)."""
    d = d / np.linalg.norm(d)
    a = np.array([1.0, 0, 0]) if abs(d[0]) < 0.9 else np.array([0, 1.0, 0])
    x = np.cross(a, d)
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(d, x), d], axis=1)


def capsule(a, b, r):
    """``(geometry, transform)`` of the capsule of radius ``r`` (m) around the segment ``a``-``b`` (m)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return coal.Capsule(r, float(np.linalg.norm(b - a))), frame(z_to(b - a), 0.5 * (a + b))


def request():
    """The distance request of every query: signed distances, GJK to :data:`GJK_TOLERANCE`."""
    req = coal.DistanceRequest()
    req.gjk_tolerance = GJK_TOLERANCE
    req.enable_signed_distance = True
    return req


def distance(g1, T1, g2, T2, req=None):
    """coal's signed distance (m) of two placed geometries (negative: a penetration depth); ``req`` a
    :func:`request` to reuse in a loop."""
    return coal.distance(g1, T1, g2, T2, request() if req is None else req, coal.DistanceResult())
