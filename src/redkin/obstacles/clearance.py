"""Clearance of configurations: the signed distances between the arm's link capsules and the obstacles.

The arm is four capsules (:attr:`redkin.models.ArmModel.link_radii`): the base
column O-A and the links A-B, B-C, C-D of :func:`redkin.kinematics.joint_positions`
(Fig. 3). The last capsule ends at the end point D: a path that itself passes
through an obstacle makes every eps collide there; redkin does not move the
end point's path (the user's path is the task). The column is not checked
against planes (it stands on the floor); its distance to the other shapes does
not depend on q (q1 turns it about its own axis), only on where a moving
obstacle is. The arm against itself and the floor is :mod:`.selfcollision`;
:func:`clearance` includes it (``self_collision=True``, the default), and
without a scene it is the self-clearance alone.
With a radial or lateral offset (a, d) the column is two segments
(:mod:`.capsules`): the vertical O-C up the yaw axis to the column top
C = (0, 0, l1) and the offset C-A to the shoulder A = Rz(q1) (a, d, l1), which
turns with q1; the column's clearance is the smaller of the two. With a base
transform the capsules (and the obstacles) are in the link frame: the points
are always those of :func:`redkin.kinematics.joint_positions`, the one FK (the
compiled kernel's own FK of the four points serves only arms without offsets).

Examples
--------
>>> from redkin import powercube
>>> from redkin.obstacles import Scene, Sphere
>>> scene = Scene([Sphere((0.45, 0.0, 0.55), 0.05)])
>>> round(float(clearance(powercube(), [0.0, 0.0, 0.0, 0.0], scene)), 6)    # links along x at z = 0.3
0.155
"""
from __future__ import annotations

import os
from typing import Sequence

import numpy as np

from .._backend.distance import COMPILED_DISTANCE, link_clearances, link_clearances_q
from .._numeric import as_joints
from .._typing import ArrayLike, FloatArray
from ..models.arm import ArmModel
from ..kinematics import forward
from .capsules import fold_column, segment_points, segment_radii
from .distance import capsule_distance
from .scene import Scene
from .selfcollision import floor_of, q_self_clearances
from .shapes import Shape

__all__ = ["clearances", "clearance", "LINK_NAMES", "as_scene", "segment_clearances", "numpy_clearances", "pack",
           "q_clearances", "packed_q_clearances", "q_clearance"]

#: The capsules, in the order of the ``clearances`` axis.
LINK_NAMES = ("column O-A", "link A-B (l2)", "link B-C (l3)", "link C-D (l4)")


def as_scene(obstacles: Scene | Shape | Sequence[Shape] | str | os.PathLike, name: str = "obstacles") -> Scene:
    """A :class:`Scene` from a Scene, one shape, a list of shapes or a JSON file path."""
    if isinstance(obstacles, Scene):
        return obstacles
    if isinstance(obstacles, (str, bytes)) or hasattr(obstacles, "__fspath__"):
        return Scene.from_json(obstacles)
    if hasattr(obstacles, "kind"):
        return Scene([obstacles])  # type: ignore[list-item]  # one shape (it has a kind)
    try:
        return Scene(list(obstacles))
    except TypeError:
        raise TypeError(f"{name} must be a Scene, a shape, a list of shapes or a scene file, got {obstacles!r}") \
            from None


def _times(t, shape):
    if t is None:
        return None
    tt = np.asarray(t, dtype=float)
    if not np.all(np.isfinite(tt)):
        raise ValueError("t must be finite times (s)")
    try:
        return np.broadcast_to(tt, shape)
    except ValueError:
        raise ValueError(f"t of shape {tt.shape} does not broadcast to the configurations {shape}") from None


def pack(scene, t=None, rows=1):
    """The scene as the compiled kernel's arrays: ``kind`` (n,), ``par`` (n, 17), ``shift`` (S, n, 3) at times t."""
    n = len(scene)
    kind = np.empty(n, dtype=np.int64)
    par = np.zeros((n, 17))
    tt = None if t is None else np.asarray(t, dtype=float).reshape(-1)
    S = 1 if tt is None or not scene.moving else tt.size
    shift = np.zeros((S, n, 3))
    for j, s in enumerate(scene):
        kind[j], p = s.packed()
        par[j, :len(p)] = p
        if s.moving and tt is not None:
            shift[:, j] = s.shift(tt) if S > 1 else s.shift(tt[:1])
    return kind, par, shift


def segment_clearances(arm, pts, scene, t=None):
    """:func:`clearances` from the chain points ``pts`` (..., 5, 3) (m) instead of q (no input checks).

    The compiled kernel (:mod:`redkin._backend.distance`) when Numba is present, else the NumPy formulas.
    """
    scene = as_scene(scene)
    if COMPILED_DISTANCE and len(scene):
        shape = pts.shape[:-2]
        tt = None
        if t is not None and scene.moving:
            tt = np.broadcast_to(np.asarray(t, dtype=float), shape).reshape(-1)
        kind, par, shift = pack(scene, tt)
        return _compiled(arm, pts.reshape(-1, pts.shape[-2], 3), kind, par, shift).reshape(shape + (4, len(scene)))
    return numpy_clearances(arm, pts, scene, t)


def _compiled(arm, pts, kind, par, shift):
    """The compiled clearances (N, 4, n) of chain points ``pts`` (N, 5, 3): per segment, the column folded."""
    return fold_column(link_clearances(segment_points(arm, pts), segment_radii(arm), kind, par, shift), arm)


def numpy_clearances(arm, pts, scene, t=None):
    """The NumPy twin of the compiled kernel: :func:`segment_clearances` by the formulas of :mod:`.distance`."""
    scene = as_scene(scene)
    S = segment_points(arm, pts)                              # O, (C,) A, B, C, D
    a, b = S[..., :-1, :], S[..., 1:, :]                      # (..., 4 or 5, 3)
    r = segment_radii(arm)
    out = np.empty(S.shape[:-2] + (S.shape[-2] - 1, len(scene)))
    tt = None if t is None else np.asarray(t, dtype=float)[..., None]
    for j, shape in enumerate(scene):
        out[..., j] = capsule_distance(a, b, r, shape, tt)
        if not shape.bounded:
            out[..., 0, j] = np.inf                           # the column stands on the floor (a plane)
    return fold_column(out, arm)


def packed_q_clearances(arm, q, kind, par, shift):
    """The compiled clearances (N, 4, n) of configurations q (N, 4) (rad) against packed obstacles.

    The fused kernel (its FK of the four chain points is the paper's) for arms
    without offsets; otherwise the capsules of :func:`redkin.kinematics.joint_positions`.
    """
    if not arm.has_offsets:
        geom = (arm.base_height,) + tuple(arm.links)
        return link_clearances_q(q, geom, arm.link_radii, kind, par, shift)
    return _compiled(arm, forward.joint_positions(arm, q), kind, par, shift)


def q_clearances(arm, q, scene, t=None):
    """:func:`clearances` without input checks: q (..., 4) float rad, t None or broadcastable (s)."""
    scene = as_scene(scene)
    if COMPILED_DISTANCE and len(scene):
        shape = q.shape[:-1]
        tt = None
        if t is not None and scene.moving:
            tt = np.broadcast_to(np.asarray(t, dtype=float), shape).reshape(-1)
        kind, par, shift = pack(scene, tt)
        return packed_q_clearances(arm, q.reshape(-1, 4), kind, par, shift).reshape(shape + (4, len(scene)))
    return numpy_clearances(arm, forward.joint_positions(arm, q), scene, t)


def clearances(arm: ArmModel, q: ArrayLike, scene: Scene | Shape | Sequence[Shape] | str | os.PathLike,
               t: ArrayLike | None = None) -> FloatArray:
    """Signed distance (m) of each link capsule to each obstacle, ``(..., 4, n_obstacles)``.

    Parameters
    ----------
    arm : ArmModel
        Its ``link_radii`` (m) are the capsules' radii.
    q : array_like, (..., 4)
        Joint angles (rad).
    scene : Scene (or a shape, a list of shapes, a scene file)
    t : array_like, optional
        Time (s) of each configuration, broadcast to ``q[..., 0]``, for moving
        obstacles (default: where they are at t = 0).

    Returns
    -------
    ndarray, (..., 4, n)
        m, < 0 = overlap; axis -2 in :data:`LINK_NAMES` order; ``inf`` for
        the column against a plane (not checked).

    Examples
    --------
    >>> from redkin import powercube
    >>> from redkin.obstacles import Scene, Sphere, Plane
    >>> c = clearances(powercube(), [0.0, 0.0, 0.0, 0.0], Scene([Sphere((0.45, 0, 0.55), 0.05), Plane((0, 0, 1))]))
    >>> c.round(3).tolist()
    [[0.42, inf], [0.187, 0.245], [0.155, 0.255], [0.207, 0.265]]
    """
    q = as_joints(q)
    tt = _times(t, q.shape[:-1])
    return q_clearances(arm, np.asarray(q, dtype=float), scene, tt)


def q_clearance(arm, q, scene, t=None, self_collision=True):
    """:func:`clearance` without input checks: q (..., 4) float rad, ``scene`` a Scene or None, (...) m."""
    if scene is None or len(scene) == 0:
        c = np.full(q.shape[:-1], np.inf)
    else:
        c = q_clearances(arm, q, scene, t)
        c = c.min(axis=(-2, -1))
    if self_collision:
        c = np.minimum(c, q_self_clearances(arm, q, floor_of(scene)).min(axis=-1))
    return c


def clearance(arm: ArmModel, q: ArrayLike, scene: Scene | Shape | Sequence[Shape] | str | os.PathLike | None = None,
              t: ArrayLike | None = None, self_collision: bool = True) -> FloatArray:
    """Smallest signed distance (m) of the link capsules to the obstacles and to the arm itself, ``(...)``.

    < 0 = collision. ``scene`` None: the self-clearance alone
    (:func:`redkin.obstacles.selfcollision.self_clearance`: the non-adjacent
    capsule pairs and the floor z <= 0). ``self_collision=False``: the obstacles
    alone (``inf`` with none). Otherwise the minimum of both, the floor being
    ``scene.floor``. Other arguments as :func:`clearances`.

    Examples
    --------
    >>> from redkin import powercube
    >>> from redkin.obstacles import Scene, Sphere
    >>> float(clearance(powercube(), [[0, 0, 0, 0]], Scene([Sphere((0.5, 0, 0.3), 0.1)]))[0]) < 0
    True
    >>> round(float(clearance(powercube(), [0.0, 0.0, -3.0916, 1.5208])), 3)    # folded along the column
    -0.09
    """
    q = np.asarray(as_joints(q, n=1 + len(arm.links)), dtype=float)
    scene = None if scene is None else as_scene(scene)
    tt = _times(t, q.shape[:-1])
    if len(arm.links) != 3 and scene is not None and len(scene):
        raise ValueError(f"the obstacle clearance is computed for arms of 3 planar links, this arm has "
                         f"{len(arm.links)}: the self-clearance (no scene, or one with a floor only) is for every n")
    return q_clearance(arm, q, scene, tt, self_collision)
