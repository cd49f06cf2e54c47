"""Clearance of configurations: the signed distances between the arm's link capsules and the obstacles.

The arm is four capsules (:attr:`redkin.models.ArmModel.link_radii`): the base
column O-A and the links A-B, B-C, C-D of :func:`redkin.kinematics.joint_positions`
(Fig. 3). The last capsule ends at the end point D: a path that itself passes
through an obstacle makes every eps collide there; redkin does not move the
end point's path (the user's path is the task). The column is not checked
against planes (it stands on the floor); its distance to the other shapes does
not depend on q (q1 turns it about its own axis), only on where a moving
obstacle is. No self-collision check.

>>> from redkin import powercube
>>> from redkin.obstacles import Scene, Sphere
>>> scene = Scene([Sphere((0.45, 0.0, 0.55), 0.05)])
>>> round(float(clearance(powercube(), [0.0, 0.0, 0.0, 0.0], scene)), 6)    # links along x at z = 0.3
0.155
"""
from __future__ import annotations

import numpy as np

from .._numeric import as_joints
from ..kinematics import forward
from .distance import capsule_distance
from .scene import Scene
from .shapes import Plane

__all__ = ["clearances", "clearance", "LINK_NAMES", "as_scene"]

#: The capsules, in the order of the ``clearances`` axis.
LINK_NAMES = ("column O-A", "link A-B (l2)", "link B-C (l3)", "link C-D (l4)")


def as_scene(obstacles, name="obstacles") -> Scene:
    """A :class:`Scene` from a Scene, one shape, a list of shapes or a JSON file path."""
    if isinstance(obstacles, Scene):
        return obstacles
    if isinstance(obstacles, (str, bytes)) or hasattr(obstacles, "__fspath__"):
        return Scene.from_json(obstacles)
    if hasattr(obstacles, "kind"):
        return Scene([obstacles])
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


def segment_clearances(arm, pts, scene, t=None):
    """:func:`clearances` from the chain points ``pts`` (..., 5, 3) (m) instead of q (no input checks)."""
    scene = as_scene(scene)
    a, b = pts[..., :-1, :], pts[..., 1:, :]                  # (..., 4, 3)
    r = np.asarray(arm.link_radii)
    out = np.empty(pts.shape[:-2] + (4, len(scene)))
    tt = None if t is None else np.asarray(t, dtype=float)[..., None]
    for j, shape in enumerate(scene):
        out[..., j] = capsule_distance(a, b, r, shape, tt)
        if isinstance(shape, Plane):
            out[..., 0, j] = np.inf                           # the column stands on the floor
    return out


def clearances(arm, q, scene, t=None):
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

    >>> from redkin import powercube
    >>> from redkin.obstacles import Scene, Sphere, Plane
    >>> c = clearances(powercube(), [0.0, 0.0, 0.0, 0.0], Scene([Sphere((0.45, 0, 0.55), 0.05), Plane((0, 0, 1))]))
    >>> c.round(3).tolist()
    [[0.42, inf], [0.187, 0.245], [0.155, 0.255], [0.207, 0.265]]
    """
    q = as_joints(q)
    pts = forward.joint_positions(arm, q)
    tt = _times(t, q.shape[:-1])
    return segment_clearances(arm, pts, scene, tt)


def clearance(arm, q, scene, t=None):
    """Smallest signed distance (m) between the link capsules and the obstacles, ``(...)``; < 0 = collision.

    ``inf`` with no obstacles. Arguments as :func:`clearances`.

    >>> from redkin import powercube
    >>> from redkin.obstacles import Scene, Sphere
    >>> float(clearance(powercube(), [[0, 0, 0, 0]], Scene([Sphere((0.5, 0, 0.3), 0.1)]))[0]) < 0
    True
    """
    c = clearances(arm, q, scene, t)
    if c.shape[-1] == 0:
        return np.full(c.shape[:-2], np.inf)
    return c.min(axis=(-2, -1))
