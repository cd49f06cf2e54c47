"""Obstacles of arms with a lateral offset d and a base transform (issue 20): the capsules sit on the joint points of
the reference FK (tests/offset_arms.py), the column as the vertical O-C and the offset C-A (C = T (0, 0, l1));
distances checked against coal; the exact collision-free eps sets against
a dense scan of eps."""
from __future__ import annotations

import math

import numpy as np
import pytest

from redkin import kinematics as K
from redkin.obstacles import Box, Scene, Sphere, clearance, clearances
from redkin.obstacles.freeset import free_range
from redkin.redundancy import redundant_range
from offset_arms import ARM_IDS, ARMS, configs, ref_points, ref_position

coal = pytest.importorskip("coal")
from coal_oracle import capsule, distance, frame  # noqa: E402


@pytest.mark.parametrize("name", ARM_IDS)
def test_capsules_on_the_reference_joint_points_against_coal(name):
    arm = ARMS[name]
    spheres = [Sphere((0.35, 0.12, 0.45), 0.07), Sphere((-0.1, 0.3, 0.2), 0.05)]
    box = Box((0.2, -0.25, 0.3), (0.08, 0.05, 0.12))
    scene = Scene(spheres + [box])
    q = configs(arm, 120, 31)
    got = clearances(arm, q, scene)
    assert got.shape == (120, 4, 3)
    np.testing.assert_allclose(clearance(arm, q, scene, self_collision=False), got.min(axis=(1, 2)))
    for i in range(q.shape[0]):
        pts = ref_points(arm, q[i])[0]
        T = np.eye(4) if arm.base_transform is None else arm.base_transform
        top = (T @ np.array([0.0, 0.0, arm.base_height, 1.0]))[:3]       # the column O-C, then the offset C-A
        for k in range(4):
            offset = arm.radial_offset != 0.0 or arm.lateral_offset != 0.0
            segs = [(pts[0], top), (top, pts[1])] if k == 0 and offset else [(pts[k], pts[k + 1])]
            caps = [capsule(a, b, arm.link_radii[k]) for a, b in segs]
            for j, s in enumerate(spheres):
                ref = min(distance(*cap, coal.Sphere(s.radius), frame(p=s.center)) for cap in caps)
                assert abs(got[i, k, j] - ref) <= 1e-9
            ref = min(distance(*cap, coal.Box(*(2 * np.asarray(box.half_extents))), frame(p=box.center))
                      for cap in caps)
            if ref > 0:                                # (a penetration depth is defined differently by coal)
                assert abs(got[i, k, 2] - ref) <= 1e-8
            else:
                assert got[i, k, 2] <= 1e-12


@pytest.mark.parametrize("name", ["d", "d<0, T", "d, T, limits"])
def test_free_sets_against_a_dense_scan(name):
    arm = ARMS[name]
    q = configs(arm, 3, 32)
    p_all = ref_position(arm, q)
    pts = K.joint_positions(arm, q)
    for i in range(3):
        p = p_all[i]
        mid = 0.5 * (pts[i, 2] + pts[i, 3])                     # an obstacle beside link B-C of the generating pose
        scene = Scene([Sphere(tuple(mid + [0.0, 0.0, 0.09]), 0.04)])
        fr = free_range(arm, p, scene, margin=0.01, self_collision=False)
        rr = redundant_range(arm, p)
        eps = np.linspace(-math.pi, math.pi, 100_000, endpoint=False)
        sol = K.ik_all(arm, p, eps)
        qq = np.where(sol.ok[..., None], sol.q, 0.0)
        free = sol.ok & (clearance(arm, qq, scene, self_collision=False) >= 0.01)
        got = fr.contains(eps)
        step = 2 * math.pi / eps.size
        for k in range(4):
            bad = eps[got[:, k] != free[:, k]]
            cuts = np.array([v for iv in (fr.sets[k], rr.sets[k]) for ab in iv for v in ab])
            if bad.size:
                assert cuts.size
                dist = np.abs((bad[:, None] - cuts[None, :] + math.pi) % (2 * math.pi) - math.pi).min(axis=1)
                assert dist.max() <= 2 * step, (name, i, k, dist.max())
