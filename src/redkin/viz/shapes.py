"""The viewer's 3-D shapes as plain arrays (no viser): capsule meshes and the frames that place them on the links.

A link is drawn as a capsule, the set of points within ``radius`` of the
segment between two joints (the shape collision checkers use for arm links).
The mesh is built once per link along +z, from z = 0 to z = length; a frame
(:func:`segment_frame`) puts it between the joints, so that moving the arm
only sends a new position and quaternion per link.

The bodies drawn are :func:`arm_segments`: the column along the yaw axis up
to the shoulder's height, the offset from the yaw axis to the shoulder (a
radial offset a and a lateral offset d; none on the paper's arm), then the
links.

Radii (m): :func:`link_radii`, one per drawn body (the column O-A and the
links A-B, B-C, ...), are the arm's own collision radii ``arm.link_radii`` (for
the PowerCube: the SCHUNK module sizes, :data:`redkin.models.arm.POWERCUBE_LINK_RADII`;
docs/errata.md E40), so what is drawn is what the clearance is computed for.
:func:`link_radii` is the one place the viewer reads them.
"""
from __future__ import annotations

import math

import numpy as np

from ..obstacles.capsules import column_top

__all__ = ["link_radii", "capsule_mesh", "segment_frame", "quat_from_z", "arm_segments"]


def link_radii(arm) -> tuple:
    """The radii (m) the viewer draws the column and the links with: the arm's capsule radii ``arm.link_radii``.

    Examples
    --------
    >>> from redkin import powercube
    >>> link_radii(powercube())
    (0.045, 0.055, 0.045, 0.035)
    """
    return tuple(float(r) for r in arm.link_radii)


def capsule_mesh(radius, length, segments=24, rings=6):
    """Triangle mesh of a capsule along +z: the points within ``radius`` of the segment (0,0,0)-(0,0,length).

    Parameters
    ----------
    radius, length : float
        m; ``radius > 0``, ``length >= 0``.
    segments : int
        Vertices around the axis.
    rings : int
        Latitude steps of each hemispherical cap.

    Returns
    -------
    vertices : ndarray, (V, 3) float
        m; every vertex at distance exactly ``radius`` from the segment.
    faces : ndarray, (F, 3) int
        Vertex indices, counter-clockwise seen from outside.

    Examples
    --------
    >>> v, f = capsule_mesh(0.05, 0.3)
    >>> v.shape, f.shape, round(float(v[:, 2].min()), 3), round(float(v[:, 2].max()), 3)
    ((290, 3), (576, 3), -0.05, 0.35)
    """
    radius, length = float(radius), float(length)
    if not radius > 0 or not length >= 0 or not math.isfinite(radius + length):
        raise ValueError(f"radius must be > 0 and length >= 0 (m), got {radius!r}, {length!r}")
    # latitude rows from the bottom pole to the top pole; the caps' equators are the cylinder's ends
    rows = []
    for k in range(1, rings + 1):                              # bottom cap, above the pole
        a = -math.pi / 2 + math.pi / 2 * k / rings
        rows.append((radius * math.cos(a), radius * math.sin(a)))
    for k in range(0, rings):                                  # top cap, from its equator up
        a = math.pi / 2 * k / rings
        rows.append((radius * math.cos(a), length + radius * math.sin(a)))
    phi = np.linspace(0.0, 2 * math.pi, segments, endpoint=False)
    ring = np.stack([np.cos(phi), np.sin(phi)], axis=1)
    verts = [np.array([[0.0, 0.0, -radius]])]
    verts += [np.column_stack([r * ring, np.full(segments, z)]) for r, z in rows]
    verts.append(np.array([[0.0, 0.0, length + radius]]))
    v = np.concatenate(verts)
    faces = []
    n, top = len(rows), v.shape[0] - 1
    for s in range(segments):                                  # bottom fan (seen from below: reversed)
        faces.append((0, 1 + (s + 1) % segments, 1 + s))
    for r in range(n - 1):
        a0, b0 = 1 + r * segments, 1 + (r + 1) * segments
        for s in range(segments):
            s1 = (s + 1) % segments
            faces.append((a0 + s, a0 + s1, b0 + s1))
            faces.append((a0 + s, b0 + s1, b0 + s))
    last = 1 + (n - 1) * segments
    for s in range(segments):
        faces.append((last + s, last + (s + 1) % segments, top))
    return v, np.array(faces, dtype=np.int64)


def quat_from_z(d):
    """Unit quaternion (w, x, y, z) of the shortest rotation taking +z to the direction ``d`` (3,).

    Examples
    --------
    >>> quat_from_z([0.0, 0.0, 1.0]).tolist(), quat_from_z([0.0, 0.0, -2.0]).round(12).tolist()
    ([1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0])
    """
    d = np.asarray(d, dtype=float)
    n = float(np.linalg.norm(d))
    if not n > 0 or not math.isfinite(n):
        return np.array([1.0, 0.0, 0.0, 0.0])
    d = d / n
    w = 1.0 + d[2]                                             # z x d = (-d_y, d_x, 0); q = (1 + z.d, z x d) normalised
    if w < 1e-12:                                              # d = -z: a half turn about x
        return np.array([0.0, 1.0, 0.0, 0.0])
    q = np.array([w, 0.0 - d[1], d[0], 0.0]) + 0.0          # + 0.0: no -0.0 in the output
    return q / np.linalg.norm(q)


def segment_frame(a, b):
    """The frame of a capsule from point ``a`` to ``b`` (m): position ``a`` and the quaternion taking +z to b - a.

    Returns ``(position (3,), wxyz (4,), length)``.

    Examples
    --------
    >>> pos, wxyz, length = segment_frame([0, 0, 0.3], [0.3, 0, 0.3])
    >>> pos.tolist(), wxyz.round(6).tolist(), round(length, 12)
    ([0.0, 0.0, 0.3], [0.707107, 0.0, 0.707107, 0.0], 0.3)
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.copy(), quat_from_z(b - a), float(np.linalg.norm(b - a))


def arm_segments(arm, points):
    """The drawn bodies of an arm: its column, its offset to the shoulder and its links, as segments (m).

    Parameters
    ----------
    arm : ArmModel
    points : array_like, (..., n + 2, 3)
        m; the chain points O, A, B, ..., D of :func:`redkin.kinematics.joint_positions` (link frame).

    Returns
    -------
    ndarray, (..., n + 2, 2, 3)
        m; segment 0 the column from the base origin O up the yaw axis by l1 to its top C
        (:func:`redkin.obstacles.capsules.column_top`: the collision model's), segment 1 the offset C-A
        (length ``hypot(a, d)``: zero on an arm without radial or lateral offset), then the links A-B, B-C, ..., C-D. The column stands still; the offset turns with q1.

    Examples
    --------
    >>> from redkin.models import ArmModel
    >>> from redkin.kinematics import joint_positions
    >>> arm = ArmModel(0.3, (0.3, 0.3, 0.2), radial_offset=0.03)
    >>> arm_segments(arm, joint_positions(arm, [0, 0, 0, 0]))[:2].round(12).tolist()
    [[[0.0, 0.0, 0.0], [0.0, 0.0, 0.3]], [[0.0, 0.0, 0.3], [0.03, 0.0, 0.3]]]
    """
    P = np.asarray(points, dtype=float)
    top = np.broadcast_to(column_top(arm), P[..., :1, :].shape)
    ends = np.concatenate([P[..., :1, :], top, P[..., 1:, :]], axis=-2)
    return np.stack([ends[..., :-1, :], ends[..., 1:, :]], axis=-2)
