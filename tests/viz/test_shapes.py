"""Capsule meshes and link frames (redkin.viz.shapes), against geometry computed here and scipy's rotations."""
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from redkin.viz import shapes


def seg_distance(P, length):
    """Distance of points P (n, 3) to the segment (0,0,0)-(0,0,length)."""
    z = np.clip(P[:, 2], 0.0, length)
    return np.linalg.norm(P - np.column_stack([np.zeros_like(z), np.zeros_like(z), z]), axis=1)


@pytest.mark.parametrize("radius,length", [(0.05, 0.3), (0.03, 0.2), (0.06, 0.0)])
def test_capsule_is_a_closed_outward_surface_at_distance_radius(radius, length):
    v, f = shapes.capsule_mesh(radius, length, segments=32, rings=8)
    assert np.allclose(seg_distance(v, length), radius, atol=1e-12)
    edges = {}
    for a, b, c in f:
        for e in ((a, b), (b, c), (c, a)):
            edges[e] = edges.get(e, 0) + 1
    assert all(n == 1 for n in edges.values())                 # each directed edge once ...
    assert all((b, a) in edges for a, b in edges)              # ... and its reverse once: closed, consistent
    tri = v[f]
    vol = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6.0
    exact = math.pi * radius ** 2 * length + 4.0 / 3.0 * math.pi * radius ** 3
    assert 0.95 * exact < vol <= exact                        # positive: outward; inscribed: a little smaller


def test_capsule_rejects_bad_sizes():
    for r, l in ((0.0, 0.3), (-0.1, 0.3), (0.05, -0.1), (math.nan, 0.3)):
        with pytest.raises(ValueError, match="radius"):
            shapes.capsule_mesh(r, l)


def test_quat_from_z_against_scipy():
    rng = np.random.default_rng(0)
    dirs = np.concatenate([rng.normal(size=(200, 3)), [[0, 0, 1], [0, 0, -1], [1e-9, 0, -1], [1, 0, 0]]])
    for d in dirs:
        w, x, y, z = shapes.quat_from_z(d)
        assert math.isclose(w * w + x * x + y * y + z * z, 1.0, rel_tol=1e-12)
        R = Rotation.from_quat([x, y, z, w])                   # scipy: scalar last
        assert np.allclose(R.apply([0.0, 0.0, 1.0]), d / np.linalg.norm(d), atol=1e-9)
    assert shapes.quat_from_z([0.0, 0.0, 0.0]).tolist() == [1.0, 0.0, 0.0, 0.0]


def test_segment_frame_places_the_capsule_between_the_points():
    a, b = np.array([0.1, -0.2, 0.3]), np.array([0.4, 0.1, 0.2])
    pos, wxyz, length = shapes.segment_frame(a, b)
    v, _ = shapes.capsule_mesh(0.04, length)
    R = Rotation.from_quat([*wxyz[1:], wxyz[0]])
    world = R.apply(v) + pos
    d = b - a
    t = np.clip((world - a) @ d / (d @ d), 0, 1)
    assert np.allclose(np.linalg.norm(world - (a + t[:, None] * d), axis=1), 0.04, atol=1e-12)


def test_drawn_radii_are_the_arm_s_collision_radii():
    import redkin
    assert shapes.link_radii(redkin.powercube()) == (0.045, 0.055, 0.045, 0.035)    # PR 110, 090, 070 halves
    arm = redkin.ArmModel(0.3, (0.3, 0.3, 0.2), link_radii=(0.05, 0.04, 0.03, 0.02))
    assert shapes.link_radii(arm) == (0.05, 0.04, 0.03, 0.02)
