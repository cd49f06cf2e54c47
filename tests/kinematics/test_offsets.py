"""The lateral offset d and the base transform T (issue 20) in the kinematics, against references written here.

The reference FK is the product of homogeneous transforms with the offset written out:
``T @ Rz(q1) @ Trans(0, d, l1) @ Ry(-q2) @ Trans(l2, 0, 0) @ Ry(-q3) @ ...`` (the pitch axes are
-y, a positive angle raises the link), independent of redkin.kinematics.forward. Jacobians are
checked against central differences of that product; IK by feeding every valid branch back
through it; the reason for r < |d| by the geometry of the offset cylinder.
"""
from __future__ import annotations

import math

import numpy as np
import pytest


from redkin import kinematics as K
from redkin.kinematics import BRANCHES, Status, describe
from redkin.models import ArmModel
import redkin._backend.ik as BK
from offset_arms import ARM_IDS, ARMS, T_FLAT, configs, ref_points, ref_position
from redkin._backend import COMPILED

TAU = 2 * math.pi


@pytest.mark.parametrize("name", ARM_IDS)
def test_fk_points_and_frame_equal_the_transform_product(name):
    arm = ARMS[name]
    q = configs(arm, 300, 1)
    P = K.joint_positions(arm, q)
    F = K.fk(arm, q)
    for i in range(q.shape[0]):
        pts, H = ref_points(arm, q[i])
        np.testing.assert_allclose(P[i], pts, rtol=0, atol=1e-14)
        np.testing.assert_allclose(F[i, :3, 3], pts[-1], rtol=0, atol=1e-14)
        np.testing.assert_allclose(F[i, :3, :3] @ [0, 0, 1], H[:3, :3] @ [0, -1, 0], atol=1e-14)  # z5 = pitch -y
        np.testing.assert_allclose(F[i, :3, 0], H[:3, 0], atol=1e-14)                            # along the link
        np.testing.assert_allclose(K.position(arm, q[i]), pts[-1], rtol=0, atol=1e-14)          # one-config path
        np.testing.assert_allclose(K.position(arm, list(q[i])), pts[-1], rtol=0, atol=1e-14)
        F1 = K.fk(arm, q[i])                                                                      # one-config path
        np.testing.assert_allclose(F1[:3, 3], pts[-1], rtol=0, atol=1e-14)
        np.testing.assert_allclose(F1[:3, 2], H[:3, :3] @ [0, -1, 0], atol=1e-14)
        np.testing.assert_allclose(F1[:3, 0], H[:3, 0], atol=1e-14)
        np.testing.assert_array_equal(F1[3], [0, 0, 0, 1])
    np.testing.assert_allclose(K.position(arm, q), P[:, -1], rtol=0, atol=1e-15)


def test_the_offset_moves_the_chain_plane_along_the_pitch_axis():
    arm = ARMS["d"]
    np.testing.assert_allclose(K.position(arm, [0, 0, 0, 0]), [0.8, 0.06, 0.3], atol=1e-15)
    np.testing.assert_allclose(K.position(arm, [math.pi / 2, 0, 0, 0]), [-0.06, 0.8, 0.3], atol=1e-15)
    np.testing.assert_allclose(K.joint_positions(arm, [0, 0, 0, 0])[:2], [[0, 0, 0], [0, 0.06, 0.3]], atol=1e-15)


@pytest.mark.parametrize("name", ARM_IDS)
def test_jacobian_equals_finite_differences_of_the_reference(name):
    arm = ARMS[name]
    q = configs(arm, 60, 2)
    J = K.jacobian(arm, q)
    h = 1e-6
    for i in range(q.shape[0]):
        fd = np.stack([(ref_points(arm, q[i] + h * e)[0][-1] - ref_points(arm, q[i] - h * e)[0][-1]) / (2 * h)
                       for e in np.eye(4)], axis=-1)
        np.testing.assert_allclose(J[i], fd, rtol=0, atol=1e-9)
        np.testing.assert_allclose(K.jacobian(arm, q[i]), fd, rtol=0, atol=1e-9)                # one-config path
        np.testing.assert_allclose(K.jacobian(arm, tuple(q[i])), fd, rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", ARM_IDS)
def test_manipulability_and_null_space(name):
    arm = ARMS[name]
    q = configs(arm, 200, 3)
    J = K.jacobian(arm, q)
    w = np.sqrt(np.linalg.det(J @ np.swapaxes(J, -1, -2)))
    np.testing.assert_allclose(K.manipulability(arm, q), w, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(np.prod(K.singular_values(arm, q), axis=-1), w, rtol=1e-9, atol=1e-12)
    ns = K.null_space(arm, q)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", J, ns), 0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(ns, axis=-1), 1, atol=1e-12)


@pytest.mark.parametrize("name", ARM_IDS)
def test_ik_every_valid_branch_reaches_the_target_and_the_generating_q_is_found(name):
    arm = ARMS[name]
    q = configs(arm, 3000, 4)
    p = ref_position(arm, q)
    eps = q[:, 1:].sum(axis=1)
    sol = K.ik_all(arm, p, eps)
    ok = sol.ok
    assert ok.any(axis=1).all()
    qk = sol.q[ok]                                                # every valid branch of every target, (m, 4)
    far = np.linalg.norm(ref_position(arm, qk) - np.repeat(p, ok.sum(axis=1), axis=0), axis=-1) > 1e-9
    assert not far.any(), qk[far][:3]
    turn = qk[:, 1:].sum(axis=1) - np.repeat(eps, ok.sum(axis=1))
    assert np.all(np.abs(turn - TAU * np.round(turn / TAU)) <= 1e-9)
    assert np.all(qk >= arm.limits[:, 0]) and np.all(qk <= arm.limits[:, 1])
    same = np.all(np.abs(np.remainder(sol.q - q[:, None] + math.pi, TAU) - math.pi) <= 1e-7, axis=-1) & ok
    lost = np.flatnonzero(~same.any(axis=1))                     # targets whose generating q no branch gives back
    assert lost.size == 0, (lost[:3], q[lost[:3]], sol.q[lost[:3]])


@pytest.mark.parametrize("name", ARM_IDS)
def test_ik_front_and_back_base_angles(name):
    """Base +1: m = +sqrt(r^2 - d^2), q1 = atan2(y, x) - asin(d / r); base -1 its mirror: m < 0, the plane turned by pi."""
    arm = ARMS[name]
    rng = np.random.default_rng(5)
    p = ref_position(arm, configs(arm, 500, 6))
    sol = K.ik_all(arm, p, rng.uniform(-math.pi, math.pi, 500))
    T = np.eye(4) if arm.base_transform is None else arm.base_transform
    pO = (p - T[:3, 3]) @ T[:3, :3]
    r = np.hypot(pO[:, 0], pO[:, 1])
    d = arm.lateral_offset
    for k, (base, _) in enumerate(BRANCHES):
        ok = sol.ok[:, k]
        q1 = sol.q[ok, k, 0]
        # the chain plane's point at q1: Rz(q1) (m, d) must be the target's (x, y), m = base * sqrt(r^2 - d^2)
        m = base * np.sqrt(r[ok] ** 2 - d ** 2)
        xy = np.stack([m * np.cos(q1) - d * np.sin(q1), m * np.sin(q1) + d * np.cos(q1)], axis=-1)
        np.testing.assert_allclose(xy, pO[ok, :2], atol=1e-12)
        if d:
            expect = np.arctan2(pO[ok, 1], pO[ok, 0]) - base * np.arcsin(d / r[ok]) + (0 if base > 0 else math.pi)
            np.testing.assert_allclose(np.remainder(q1 - expect + math.pi, TAU) - math.pi, 0, atol=1e-12)


@pytest.mark.parametrize("name", ["d", "d<0, T", "d, T, limits"])
def test_inside_the_offset_cylinder_every_branch_is_out_of_reach_with_its_reason(name):
    arm = ARMS[name]
    d = abs(arm.lateral_offset)
    rng = np.random.default_rng(7)
    r = d * rng.uniform(0, 0.999, 200)
    t = rng.uniform(-math.pi, math.pi, 200)
    pO = np.stack([r * np.cos(t), r * np.sin(t), rng.uniform(-0.2, 0.8, 200)], axis=-1)
    pO[0, :2] = 0.0                                     # on the yaw axis too: q1 is not free with d != 0
    T = np.eye(4) if arm.base_transform is None else arm.base_transform
    p = pO @ T[:3, :3].T + T[:3, 3]
    sol = K.ik_all(arm, p, rng.uniform(-math.pi, math.pi, 200))
    assert not sol.ok.any() and np.isnan(sol.q).all()
    assert (sol.status == Status.INSIDE_OFFSET).all()
    assert describe(sol.status[3, 1]).startswith("out of reach: target inside the offset cylinder")
    one = K.ik_all(arm, p[3].tolist(), 0.2)
    assert (one.status == Status.INSIDE_OFFSET).all()
    s = K.shortfall(arm, p[3], 0.2)
    assert s.q is None and s.reach_excess == pytest.approx(d - r[3], abs=1e-12)
    # on the cylinder (r = |d|, m = 0): both bases give the same q1, the target is reached
    qq = np.array([0.4, math.pi / 2, 0.0, 0.0])                                       # links straight up: m = 0
    pd = ref_points(arm, qq)[0][-1]
    s2 = K.ik_all(arm, pd, math.pi / 2)
    assert s2.ok[0] and s2.ok[2]
    for k in (0, 2):
        assert np.linalg.norm(ref_points(arm, s2.q[k])[0][-1] - pd) <= 1e-9


@pytest.mark.parametrize("name", ARM_IDS)
def test_single_target_path_equals_the_batch_bit_for_bit(name):
    arm = ARMS[name]
    rng = np.random.default_rng(8)
    p = ref_position(arm, configs(arm, 50, 9))
    e = rng.uniform(-math.pi, math.pi, 50)
    batch = K.ik_all(arm, p, e)
    for i in range(50):
        one = K.ik_all(arm, p[i].tolist(), float(e[i]))
        assert np.array_equal(one.q, batch.q[i], equal_nan=True) and np.array_equal(one.status, batch.status[i])
        b = K.ik(arm, p[i], float(e[i]), base=-1, elbow=1)
        assert np.array_equal(b.q, batch.q[i, 2], equal_nan=True)


@pytest.mark.skipif(not COMPILED, reason="the Numba kernel is not in use")
@pytest.mark.parametrize("name", ARM_IDS)
def test_kernel_and_numpy_twin_agree_with_offsets(name):
    arm = ARMS[name]
    rng = np.random.default_rng(10)
    p = np.concatenate([ref_position(arm, configs(arm, 2000, 11)), rng.uniform(-0.9, 0.9, (2000, 3))])
    e = rng.uniform(-math.pi, math.pi, 4000)
    sol = K.ik_all(arm, p, e)
    pO = K.inverse.to_base(arm, p)
    Q, S = BK.ik_numpy(arm.packed, *(np.ascontiguousarray(pO[:, j]) for j in range(3)), e, np.zeros(4000),
                       np.zeros(4000), (1.0, -1.0), (1.0, -1.0))
    np.testing.assert_array_equal(S, sol.status)
    ok = sol.ok
    np.testing.assert_allclose(np.remainder(Q[ok] - sol.q[ok] + math.pi, TAU) - math.pi, 0, atol=1e-7)


@pytest.mark.parametrize("name", ARM_IDS)
def test_planar_ik_is_the_ik_before_wrapping(name):
    arm = ARMS[name]
    q = configs(arm, 100, 12)
    p = ref_position(arm, q)
    e = q[:, 1:].sum(axis=1)
    sol = K.ik_all(arm, p, e)
    for k, (b, el) in enumerate(BRANCHES):
        raw = K.planar_ik(arm, p, e, b, el)
        ok = sol.ok[:, k]
        np.testing.assert_allclose(np.remainder(raw[ok] - sol.q[ok, k, 1:] + math.pi, TAU) - math.pi, 0, atol=1e-9)


def test_n_link_arm_with_offsets():
    arm = ArmModel(0.3, (0.3, 0.25, 0.2, 0.15), lateral_offset=0.04, base_transform=T_FLAT)
    q = configs(arm, 1000, 13)
    p = ref_position(arm, q)
    np.testing.assert_allclose(K.position(arm, q), p, atol=1e-14)
    np.testing.assert_allclose(K.position(arm, q[0]), p[0], atol=1e-14)
    phi = np.cumsum(q[:, 1:], axis=1)[:, 2:]
    sol = K.ik_all(arm, p, phi=phi)
    assert sol.ok.any(axis=1).all()
    far = np.linalg.norm(ref_position(arm, sol.q) - p[:, None], axis=-1) > 1e-9
    assert not (far & sol.ok).any(), np.argwhere(far & sol.ok)[:3]
    J = K.jacobian(arm, q[:20])
    h = 1e-6
    for i in range(20):
        fd = np.stack([(ref_points(arm, q[i] + h * e)[0][-1] - ref_points(arm, q[i] - h * e)[0][-1]) / (2 * h)
                       for e in np.eye(5)], axis=-1)
        np.testing.assert_allclose(J[i], fd, atol=1e-9)
    for k, (b, el) in enumerate(BRANCHES):
        ok = sol.ok[:, k]
        raw = K.planar_ik_n(arm, p, phi, b, el)
        np.testing.assert_allclose(np.remainder(raw[ok] - sol.q[ok, k, 1:] + math.pi, TAU) - math.pi, 0, atol=1e-9)
    inside = K.ik_all(arm, T_FLAT[:3, 3] + [0.0, 0.0, 0.4], phi=(0.1, 0.2))
    assert (inside.status == Status.INSIDE_OFFSET).all()
