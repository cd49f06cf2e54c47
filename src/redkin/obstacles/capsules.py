"""The arm's collision segments: the column up the yaw axis, its offset to the shoulder, and the links.

The chain points O, A, B, ..., D of :func:`redkin.kinematics.joint_positions` put the shoulder A at
``T Rz(q1) (a, d, l1)``. The real arm's body between O and A is a vertical **column** O-C up the yaw
axis, ``C = T (0, 0, l1)`` (:func:`column_top`: it does not move), then, where ``hypot(a, d) > 0``, a
horizontal **offset** C-A that turns with q1 (SO-100/SO-101: about 3 cm). Both carry the column's
radius ``link_radii[0]`` and together they are capsule 0, "the column": the clearances report the
smaller of their two distances. Without an offset (a = d = 0) the column is O-A itself and the
segments are the chain points unchanged (no extra segment: today's numbers bit for bit).

The offset follows the column's rules: it is checked against every obstacle and every link that shares
no joint with it (l3, l4, ...; l2 starts at its end A), and, like the column, not against the
self-collision floor: it is rigid with the column up to a turn about the yaw axis, at the column's
height l1, so its floor distance is a property of the mounting, not of a posture. Against a scene's
planes (walls) it is checked; the vertical column is not (it stands on the floor).

Examples
--------
>>> from redkin.models import ArmModel
>>> arm = ArmModel(0.1, (0.1, 0.1, 0.05), radial_offset=0.03)
>>> segment_points(arm, [[0, 0, 0], [0.03, 0, 0.1], [0.13, 0, 0.1], [0.23, 0, 0.1], [0.28, 0, 0.1]])[:3].tolist()
[[0.0, 0.0, 0.0], [0.0, 0.0, 0.1], [0.03, 0.0, 0.1]]
"""
from __future__ import annotations

import numpy as np

from .._typing import ArrayLike, FloatArray
from ..kinematics import forward
from ..models.arm import ArmModel

__all__ = ["has_column_offset", "column_top", "segment_points", "segment_radii", "capsule_segments",
           "fold_column"]


def has_column_offset(arm: ArmModel) -> bool:
    """True when the shoulder A is off the yaw axis (``hypot(a, d) > 0``): the column then has two segments."""
    return arm.radial_offset != 0.0 or arm.lateral_offset != 0.0


def column_top(arm: ArmModel) -> FloatArray:
    """The column top C (3,) (m, link frame): on the yaw axis at the height l1, ``T (0, 0, l1)``.

    Examples
    --------
    >>> from redkin import powercube
    >>> column_top(powercube()).tolist()
    [0.0, 0.0, 0.3]
    """
    return forward.to_link(arm, np.array([0.0, 0.0, float(arm.base_height)]))


def segment_points(arm: ArmModel, pts: ArrayLike) -> FloatArray:
    """The collision segments' points (..., n + 3, 3) (m): O, C, A, B, ..., D, from the chain points
    ``pts`` (..., n + 2, 3); the chain points themselves (the same array) without a column offset."""
    if not has_column_offset(arm):
        return pts  # type: ignore[return-value]  # the chain points as given (an array: no copy)
    pts = np.asarray(pts, dtype=float)
    top = np.broadcast_to(column_top(arm), pts.shape[:-2] + (1, 3))
    return np.concatenate([pts[..., :1, :], top, pts[..., 1:, :]], axis=-2)


def segment_radii(arm: ArmModel) -> FloatArray:
    """The radius (m) of each segment of :func:`segment_points`: ``link_radii`` with the column's repeated
    for the offset segment."""
    r = np.asarray(arm.link_radii, dtype=float)
    return np.concatenate([r[:1], r]) if has_column_offset(arm) else r


def capsule_segments(arm: ArmModel, k: int) -> tuple[int, ...]:
    """The segments (indices into :func:`segment_points`) of capsule k (0 the column, k link k + 1).

    Examples
    --------
    >>> from redkin.models import ArmModel
    >>> arm = ArmModel(0.1, (0.1, 0.1, 0.05), lateral_offset=0.01)
    >>> capsule_segments(arm, 0), capsule_segments(arm, 1)
    ((0, 1), (2,))
    """
    if not has_column_offset(arm):
        return (k,)
    return (0, 1) if k == 0 else (k + 1,)


def fold_column(c: ArrayLike, arm: ArmModel, axis: int = -2) -> FloatArray:
    """Per-segment values ``c`` (segments along ``axis``) to per-capsule ones: the column is the smaller of
    its two segments (the same array without a column offset)."""
    if not has_column_offset(arm):
        return c  # type: ignore[return-value]  # the per-capsule values as given
    c = np.moveaxis(np.asarray(c), axis, 0)
    return np.moveaxis(np.concatenate([np.minimum(c[0], c[1])[None], c[2:]]), 0, axis)
