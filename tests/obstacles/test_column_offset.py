"""The column of an arm whose shoulder is off the yaw axis (radial offset a, lateral offset d; issues 20, 21): the
collision model is the arm as it is, the vertical column O-C up the yaw axis (C = T (0, 0, l1)) and the offset C-A
that turns with q1, not one slanted capsule O-A. Checked against coal on capsules placed on the reference FK of
tests/offset_arms.py (the column top written out as T @ (0, 0, l1)); the NumPy twin against the compiled kernels."""
from __future__ import annotations

import math

import numpy as np
import pytest

from redkin.models import ArmModel
from redkin.obstacles import Box, Capsule, Plane, Scene, Sphere, clearance, clearances, self_clearances
from redkin.obstacles.clearance import COMPILED_DISTANCE, numpy_clearances, packed_q_clearances, pack
from redkin.obstacles.selfcollision import numpy_self_clearances, pack_floor, packed_q_self_clearances, self_pairs
from redkin.kinematics import joint_positions
from offset_arms import ARMS, T_TILT, configs, ref_points

coal = pytest.importorskip("coal")
from coal_oracle import capsule, distance, frame  # noqa: E402

#: An SO-100-like arm (the shoulder 3 cm in front of a 10 cm column), and one with a, d != 0 on a tilted base.
OFFSET_ARMS = {
    "so100-like": ArmModel(0.1, (0.11, 0.13, 0.1), radial_offset=0.03, link_radii=(0.02, 0.015, 0.015, 0.01)),
    "a, d, T": ArmModel(0.25, (0.3, 0.25, 0.15), radial_offset=0.04, lateral_offset=-0.05, base_transform=T_TILT,
                        link_radii=(0.03, 0.025, 0.02, 0.015)),
    "a<0, d, T, limits": ARMS["a<0, d, T, limits"],
}
IDS = sorted(OFFSET_ARMS)


def ref_capsules(arm, q):
    """The reference segments of configuration q: [[column O-C, offset C-A], [A-B], [B-C], [C-D]], each (a, b)."""
    pts = ref_points(arm, q)[0]
    T = np.eye(4) if arm.base_transform is None else arm.base_transform
    top = (T @ np.array([0.0, 0.0, arm.base_height, 1.0]))[:3]
    return [[(pts[0], top), (top, pts[1])]] + [[(pts[k], pts[k + 1])] for k in range(1, len(pts) - 1)]


def postures(arm, seed):
    """Random postures within the limits, and folded ones (the links doubled back over the column)."""
    q = configs(arm, 60, seed)
    rng = np.random.default_rng(seed + 1)
    folded = np.column_stack([rng.uniform(-math.pi, math.pi, 30), rng.uniform(0.8, 2.2, 30),
                              rng.uniform(-3.1, -2.2, 30), rng.uniform(-2.0, 2.0, 30)])
    return np.concatenate([q, folded])


def scene_near(arm):
    """Obstacles around the column top and the shoulder, where the offset is (link frame)."""
    T = np.eye(4) if arm.base_transform is None else arm.base_transform
    at = [(T @ np.array([x, y, z, 1.0]))[:3] for x, y, z in
          [(0.02, 0.0, arm.base_height + 0.04), (-0.05, 0.04, arm.base_height), (0.0, -0.06, 0.6 * arm.base_height)]]
    return [Sphere(tuple(at[0]), 0.015), Sphere(tuple(at[1]), 0.02), Capsule(tuple(at[2]), tuple(at[2] + [0.1, 0, 0.1]),
                                                                              0.01)]


@pytest.mark.parametrize("name", IDS)
def test_scene_clearances_against_coal(name):
    arm = OFFSET_ARMS[name]
    shapes = scene_near(arm) + [Box((0.15, -0.1, 0.2), (0.03, 0.04, 0.05))]
    scene = Scene(shapes)
    q = postures(arm, 7)
    got = clearances(arm, q, scene)
    assert got.shape == (q.shape[0], 4, len(shapes))
    req = None
    for i in range(q.shape[0]):
        for k, segs in enumerate(ref_capsules(arm, q[i])):
            caps = [capsule(a, b, arm.link_radii[k]) for a, b in segs]
            for j, s in enumerate(shapes):
                if s.kind == "sphere":
                    g, T = coal.Sphere(s.radius), frame(p=s.center)
                elif s.kind == "capsule":
                    g, T = capsule(s.p0, s.p1, s.radius)
                else:
                    g, T = coal.Box(*(2 * np.asarray(s.half_extents))), frame(p=s.center)
                ref = min(distance(*c, g, T, req) for c in caps)
                if s.kind == "box" and ref <= 0:          # (coal's penetration depth of a box differs)
                    assert got[i, k, j] <= 1e-12
                else:
                    assert abs(got[i, k, j] - ref) <= 1e-9, (name, i, k, j, got[i, k, j], ref)


@pytest.mark.parametrize("name", IDS)
def test_self_clearances_against_coal(name):
    arm = OFFSET_ARMS[name]
    q = postures(arm, 11)
    got = self_clearances(arm, q)
    pairs = self_pairs(3)
    assert got.shape == (q.shape[0], len(pairs) + 3)
    for i in range(q.shape[0]):
        caps = ref_capsules(arm, q[i])
        r = arm.link_radii
        for c, (a, b) in enumerate(pairs):
            ref = min(distance(*capsule(*sa, r[a]), *capsule(*sb, r[b])) for sa in caps[a] for sb in caps[b])
            assert abs(got[i, c] - ref) <= 1e-9, (name, i, c, got[i, c], ref)
        for k in (1, 2, 3):                                # the links, not the column nor its offset, on z <= 0
            (a, b), = caps[k]
            assert abs(got[i, len(pairs) + k - 1] - (min(a[2], b[2]) - r[k])) <= 1e-12


def test_a_link_through_the_real_offset_is_colliding():
    """Postures and obstacles that the old slanted capsule O-A called clear but that go through the real offset."""
    arm = OFFSET_ARMS["so100-like"]
    r = arm.link_radii
    # an obstacle at the column top C: 2.87 cm from the slanted O-A (3.7 mm clear), inside the real column
    s = Sphere((0.0, 0.0, 0.1), 0.005)
    slanted = capsule((0, 0, 0), (0.03, 0, 0.1), r[0])
    assert distance(*slanted, coal.Sphere(s.radius), frame(p=s.center)) > 0.003
    assert float(clearance(arm, [0.0, 0.0, 0.0, 0.0], Scene([s]), self_collision=False)) < 0
    # the arm's own links: postures whose l3 or l4 misses O-A but passes through O-C or C-A
    rng = np.random.default_rng(3)
    q = np.column_stack([rng.uniform(-math.pi, math.pi, 20_000), rng.uniform(-2.5, 2.5, (20_000, 3))])
    got = self_clearances(arm, q)
    found = 0
    for i in np.flatnonzero(got[:, :2].min(axis=1) < 0)[:400]:
        caps = ref_capsules(arm, q[i])
        for c, k in enumerate((2, 3)):                     # l3, l4 against the column
            link = capsule(*caps[k][0], r[k])
            old = distance(*capsule(caps[0][0][0], caps[0][1][1], r[0]), *link)
            new = min(distance(*capsule(a, b, r[0]), *link) for a, b in caps[0])
            if old > 0 > new:
                found += 1
                assert got[i, c] == pytest.approx(new, abs=1e-9) and got[i, c] < 0
    assert found >= 3


@pytest.mark.parametrize("name", IDS)
def test_numpy_twin_and_compiled_kernel_agree(name):
    if not COMPILED_DISTANCE:
        pytest.skip("Numba is not installed: only the NumPy twin runs")
    arm = OFFSET_ARMS[name]
    q = postures(arm, 5)
    scene = Scene(scene_near(arm) + [Box((0.15, -0.1, 0.2), (0.03, 0.04, 0.05)), Plane((1.0, 0.0, 0.0), 0.2)])
    pts = joint_positions(arm, q)
    np.testing.assert_allclose(packed_q_clearances(arm, q, *pack(scene)), numpy_clearances(arm, pts, scene),
                               rtol=0, atol=1e-12)
    floor = Plane((0.1, 0.0, 1.0), -0.02)
    np.testing.assert_allclose(packed_q_self_clearances(arm, q, pack_floor(floor)),
                               numpy_self_clearances(arm, pts, floor), rtol=0, atol=1e-12)


def test_the_offset_is_checked_against_a_wall_the_column_is_not():
    arm = OFFSET_ARMS["so100-like"]
    wall = Plane((1.0, 0.0, 0.0), -0.025)                 # x <= -0.025: behind the column, in reach of the offset
    q = np.array([[0.0, 0, 0, 0], [math.pi, 0.0, 0.0, 0.0]])   # the offset to the front, then to the back
    c = clearances(arm, q, Scene([wall]))[:, 0, 0]
    assert c[0] == pytest.approx(0.025 - 0.02, abs=1e-12)   # its nearest point C on the axis: 5 mm clear
    assert c[1] == pytest.approx(-0.03 + 0.025 - 0.02, abs=1e-12)   # A behind the axis: 2.5 cm into the wall
