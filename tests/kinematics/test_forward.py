"""Forward kinematics, Jacobian, manipulability and null space (redkin.kinematics.forward).

Expected values are independent: known configurations, the geometry of the joint points,
central finite differences, and numpy.linalg (det, svd, eigvalsh). The paper's printed
equations (12)-(16) are checked in tests/paper.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given

import redkin
from redkin.kinematics import forward
from conftest import fd_jacobian, joint_angles

c, s = np.cos, np.sin


# -- position -----------------------------------------------------------------------------------
def test_position_known_points(arm):
    np.testing.assert_allclose(arm.position([0, 0, 0, 0]), [0.8, 0, 0.3], atol=1e-15)
    np.testing.assert_allclose(arm.position([np.pi / 2, 0, 0, 0]), [0, 0.8, 0.3], atol=1e-15)
    np.testing.assert_allclose(arm.position([0, np.pi / 2, 0, 0]), [0, 0, 1.1], atol=1e-15)
    # folded: link 3 back onto link 2 (l2 = l3), link 4 straight down
    np.testing.assert_allclose(arm.position([0.3, 0.0, np.pi, np.pi / 2]), [0, 0, 0.1], atol=1e-15)


@given(q=joint_angles(-7, 7))
def test_fk_translation_is_position(q):
    arm = redkin.powercube()
    T = arm.fk(q)
    np.testing.assert_allclose(T[:3, 3], arm.position(q), atol=1e-15)
    np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-14)
    np.testing.assert_allclose(np.linalg.det(T[:3, :3]), 1.0, atol=1e-14)
    np.testing.assert_array_equal(T[3], [0, 0, 0, 1])


# -- joint_positions ---------------------------------------------------------------------------
@given(q=joint_angles(-7, 7))
def test_joint_positions_link_lengths(q):
    arm = redkin.powercube()
    O, A, B, C, D = arm.joint_positions(q)
    np.testing.assert_array_equal(O, [0, 0, 0])
    np.testing.assert_allclose(A, [0, 0, arm.base_height], atol=1e-15)
    dist = [np.linalg.norm(v) for v in (A - O, B - A, C - B, D - C)]
    np.testing.assert_allclose(dist, [arm.base_height, *arm.links], atol=1e-14)
    np.testing.assert_allclose(D, arm.position(q), atol=1e-15)
    # the last link makes the angle eps = q2+q3+q4 with the horizontal (eq. 33)
    e = q[1] + q[2] + q[3]
    np.testing.assert_allclose(D[2] - C[2], arm.links[2] * s(e), atol=1e-14)
    # every point is in the vertical plane of q1
    normal = np.array([-s(q[0]), c(q[0]), 0.0])
    np.testing.assert_allclose([B @ normal, C @ normal, D @ normal], 0, atol=1e-14)


def test_joint_positions_known(arm):
    pts = arm.joint_positions([0, 0, 0, 0])
    np.testing.assert_allclose(pts, [[0, 0, 0], [0, 0, .3], [.3, 0, .3], [.6, 0, .3], [.8, 0, .3]], atol=1e-15)


# -- batch shapes and input validation ------------------------------------------------------------
FUNCS = {  # name: (function, trailing output shape)
    "position": (forward.position, (3,)),
    "planar_position": (forward.planar_position, (2,)),
    "fk": (forward.fk, (4, 4)),
    "joint_positions": (forward.joint_positions, (5, 3)),
    "jacobian": (forward.jacobian, (3, 4)),
    "planar_jacobian": (forward.planar_jacobian, (2, 3)),
    "manipulability": (forward.manipulability, ()),
    "singular_values": (forward.singular_values, (3,)),
    "null_space": (forward.null_space, (4,)),
}


@pytest.mark.parametrize("name", FUNCS)
@pytest.mark.parametrize("batch", [(), (5,), (2, 3)])
def test_batch_shapes_and_values(arm, rng, name, batch):
    fn, tail = FUNCS[name]
    q = rng.uniform(-np.pi, np.pi, size=batch + (4,))
    out = np.asarray(fn(arm, q))
    assert out.shape == batch + tail
    for idx in np.ndindex(*batch):
        np.testing.assert_allclose(out[idx], fn(arm, q[idx]), rtol=1e-14, atol=1e-15)
    # a list input works like an array
    np.testing.assert_allclose(np.asarray(fn(arm, q.tolist())), out, atol=0)


BAD_Q = {
    "scalar": 0.0, "3 joints": [0.1, 0.2, 0.3], "5 joints": np.zeros(5), "batch of 3": np.zeros((2, 3)),
    "transposed": np.zeros((4, 2)), "nan": [0.0, np.nan, 0.0, 0.0], "inf": [0.0, 0.0, np.inf, 0.0],
    "-inf in batch": np.array([[0.0] * 4, [0.0, 0.0, 0.0, -np.inf]]),
}


@pytest.mark.parametrize("name", FUNCS)
@pytest.mark.parametrize("bad", BAD_Q, ids=list(BAD_Q))
def test_bad_q_raises(arm, name, bad):
    with pytest.raises(ValueError):
        FUNCS[name][0](arm, BAD_Q[bad])


# -- Jacobian (eq. 17 applied to eq. 12; the printed eq. 16: tests/paper/test_errata.py) ----------
def test_jacobian_equals_finite_differences(arm, rng):
    q = rng.uniform(-np.pi, np.pi, size=(1000, 4))
    J_fd = fd_jacobian(arm.position, q)
    np.testing.assert_allclose(arm.jacobian(q), J_fd, rtol=0, atol=1e-7)
    assert np.abs(arm.jacobian(q) - J_fd).max() < 1e-9      # the measured error is ~1e-11


@given(q=joint_angles(-7, 7))
def test_jacobian_equals_finite_differences_property(q):
    arm = redkin.Arm(0.4, (0.25, 0.5, 0.1))
    np.testing.assert_allclose(arm.jacobian(q), fd_jacobian(arm.position, q), rtol=0, atol=1e-7)


@given(q=joint_angles(-7, 7))
def test_planar_jacobian_equals_finite_differences(q):
    arm = redkin.powercube()
    f = lambda qq: np.concatenate([forward.planar_position(arm, qq), [0.0]])   # noqa: E731
    Jp = fd_jacobian(f, q)[:2, 1:]
    np.testing.assert_allclose(forward.planar_jacobian(arm, q), Jp, rtol=0, atol=1e-7)


def test_jacobian_known(arm):
    # q = 0: straight horizontal arm, m = 0.8
    np.testing.assert_allclose(arm.jacobian([0, 0, 0, 0]),
                               [[0, 0, 0, 0], [0.8, 0, 0, 0], [0, 0.8, 0.5, 0.2]], atol=1e-15)


# -- manipulability (eq. 45) and the singular values (corrected eq. 46) -----------------------------
def test_manipulability_identities(arm, rng):
    q = rng.uniform(-np.pi, np.pi, size=(500, 4))
    J = arm.jacobian(q)
    M = arm.manipulability(q)
    JJt = J @ np.swapaxes(J, -1, -2)
    np.testing.assert_allclose(M, np.sqrt(np.maximum(np.linalg.det(JJt), 0)), rtol=1e-9, atol=1e-12)   # (45)
    sv = np.linalg.svd(J, compute_uv=False)
    np.testing.assert_allclose(M, sv.prod(-1), rtol=1e-9, atol=1e-12)                  # (46), corrected
    np.testing.assert_allclose(np.sqrt(np.clip(np.linalg.eigvalsh(JJt), 0, None)).prod(-1), M,
                               rtol=1e-9, atol=1e-12)                                  # sqrt eig(J J^T)
    np.testing.assert_allclose(forward.singular_values(arm, q), sv, rtol=1e-12, atol=1e-14)
    assert np.all(np.diff(forward.singular_values(arm, q), axis=-1) <= 0)


@given(q=joint_angles(), q1=joint_angles())
def test_manipulability_independent_of_base_angle(q, q1):
    arm = redkin.powercube()
    q2 = q.copy()
    q2[0] = q1[0]
    assert arm.manipulability(q) == pytest.approx(arm.manipulability(q2), rel=1e-12, abs=1e-15)


def test_manipulability_zero_at_singularities(arm):
    assert arm.manipulability([0.4, 0.3, 0.0, 0.0]) == pytest.approx(0, abs=1e-15)     # links aligned
    assert arm.manipulability([0.4, np.pi / 2, 0.0, 0.0]) == pytest.approx(0, abs=1e-15)  # on the base axis
    assert arm.manipulability([0.4, 0.3, 1.0, -0.5]) > 1e-3


# -- null space -------------------------------------------------------------------------------------
def test_null_space_properties(arm, rng):
    q = rng.uniform(-np.pi, np.pi, size=(1000, 4))
    n = arm.null_space(q)
    J = arm.jacobian(q)
    np.testing.assert_allclose(np.einsum("...ij,...j->...i", J, n), 0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(n, axis=-1), 1, atol=1e-12)
    np.testing.assert_array_equal(n[..., 0], 0)
    # spans the same line as numpy's SVD kernel where J has rank 3
    _, sv, Vt = np.linalg.svd(J)
    full = sv[..., -1] > 1e-6
    np.testing.assert_allclose(np.abs(np.einsum("...i,...i", n[full], Vt[full, -1])), 1, atol=1e-9)


@given(q=joint_angles())
def test_null_space_is_self_motion_property(q):
    arm = redkin.powercube()
    n = arm.null_space(q)
    assume(np.all(np.isfinite(n)))
    # within ~1e-6 of an aligned (straight or folded) configuration the kernel is ill-conditioned:
    # see test_null_space_accurate_near_aligned_links and ..._unit_for_tiny_relative_angles
    assume(forward.singular_values(arm, q)[-1] > 1e-6)
    np.testing.assert_allclose(arm.jacobian(q) @ n, 0, atol=1e-12)
    assert np.linalg.norm(n) == pytest.approx(1, abs=1e-12) and n[0] == 0
    # a small step along n keeps the end point to second order
    h = 1e-4
    assert np.linalg.norm(arm.position(q + h * n) - arm.position(q)) < 2 * h * h


@pytest.mark.parametrize("q", [[0.3, 0.2, 0.0, 0.0], [-1.0, 2.5, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]])
def test_null_space_nan_when_links_aligned(arm, q):
    assert np.all(np.isnan(arm.null_space(q)))
    batch = arm.null_space([q, [0.3, 0.2, 0.7, -0.4]])
    assert np.all(np.isnan(batch[0])) and np.all(np.isfinite(batch[1]))


NEAR_ALIGNED = {  # links straight (q3, q4 ~ 0) or folded back (q3 or q4 ~ pi), J of rank 3
    "straight 1e-7": [0.0, 1.0, 1e-7, 0.0], "straight 1e-9": [0.0, 1.0, 1e-9, 0.0],
    "straight 1e-11": [0.0, 1.0, 1e-11, 0.0],
    "q3 folded, q4 1e-9": [0.0, 0.3, math.pi, 1e-9], "q3 folded, q4 6e-13": [0.0, 0.0, math.pi, 6.166162930963326e-13],
    "q3 1e-9, q4 folded": [0.0, 0.3, 1e-9, math.pi], "q3 pi-1e-9, q4 0": [0.0, 0.3, math.pi - 1e-9, 0.0],
}


def test_null_space_accurate_near_aligned_links(arm):
    """Links nearly aligned, straight or folded: J still has rank 3, so null_space must return
    either a unit kernel vector with J n ~ 0 or NaN (treated as aligned), not a vector whose
    residual is orders above rounding (numpy's SVD finds a kernel vector with |J v| < 1e-15 at
    every one of these q). (Before 9f56721 the cross product of the Jacobian rows gave |J n| = 7e-7
    at q3 = 1e-11.)"""
    residual = {}
    for name, q in NEAR_ALIGNED.items():
        J = arm.jacobian(q)
        n = arm.null_space(q)
        residual[name] = 0.0 if np.all(np.isnan(n)) else float(np.abs(J @ n).max())
    bad = {k: f"{v:.2g}" for k, v in residual.items() if v > 1e-12}
    assert not bad, f"|J n| > 1e-12 m/rad at: {bad}"


@pytest.mark.parametrize("q", [[0.0, 0.0, 0.0, 4.0752110844827213e-160], [0.2, 0.5, 1e-158, -1e-158],
                               [0.0, 1.0, 3e-156, 0.0]])
def test_null_space_unit_for_tiny_relative_angles(arm, q):
    """Relative link angles of ~1e-160 rad: the kernel vector is tiny before normalisation and
    its squared norm underflows into subnormals. null_space must still return a unit vector
    (or NaN, meaning aligned), never a vector of norm 1.00004."""
    n = arm.null_space(q)
    if np.all(np.isnan(n)):
        return
    assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(arm.jacobian(q) @ n, 0, atol=1e-12)


def test_null_space_on_base_axis(arm):
    """On the base axis (m = 0) the kernel is 2-D; the planar self-motion direction is returned."""
    q = np.array([0.5, 1.2, 1.0, 0.0])
    # choose q4 so that m = 0: l4 cos(phi3) = -(l2 c2 + l3 c23)
    l2, l3, l4 = arm.links
    r = -(l2 * c(q[1]) + l3 * c(q[1] + q[2])) / l4
    q[3] = math.acos(r) - q[1] - q[2]
    assert abs(forward.planar_position(arm, q)[0]) < 1e-15
    n = arm.null_space(q)
    np.testing.assert_allclose(arm.jacobian(q) @ n, 0, atol=1e-12)
    assert n[0] == 0 and np.linalg.norm(n) == pytest.approx(1)


def test_null_space_orientation_continuous(arm, rng):
    q = rng.uniform(-np.pi, np.pi, size=(500, 4))
    dq = rng.normal(size=(500, 4)) * 1e-4
    n0, n1 = arm.null_space(q), arm.null_space(q + dq)
    ok = np.isfinite(n0[:, 1]) & (arm.manipulability(q) > 1e-3)
    assert np.all(np.einsum("...i,...i", n0[ok], n1[ok]) > 0.99)
