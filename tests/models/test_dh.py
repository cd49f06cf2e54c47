"""Modified D-H chains (paper eqs. 1-11, Table 1) against literal transcriptions.

Every expected matrix here is written out in the test from the paper's
printed equations; nothing is taken from redkin except the object under test.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import redkin
from redkin.models.dh import Chain, DHRow, dh_transform
from conftest import angle, joint_angles

c, s = math.cos, math.sin
H = math.pi / 2


# -- eqs. (1)-(4), literally --------------------------------------------------------------------
def rot_x(al):        # eq. (1)
    return np.array([[1, 0, 0, 0], [0, c(al), -s(al), 0], [0, s(al), c(al), 0], [0, 0, 0, 1]], float)


def trans_x(a):       # eq. (2)
    return np.array([[1, 0, 0, a], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], float)


def rot_z(q):         # eq. (3)
    return np.array([[c(q), -s(q), 0, 0], [s(q), c(q), 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], float)


def trans_z(d):       # eq. (4)
    return np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, d], [0, 0, 0, 1]], float)


def eq5_as_printed(a, al, d, q):
    """Eq. (5) exactly as printed, including its (3,4) entry ``-d cos(alpha)``."""
    return np.array([
        [c(q), -s(q), 0, a],
        [s(q) * c(al), c(q) * c(al), -s(al), -d * s(al)],
        [s(q) * s(al), c(q) * s(al), c(al), -d * c(al)],
        [0, 0, 0, 1]], float)


lengths = st.floats(-2.0, 2.0, allow_nan=False)


@given(a=lengths, al=angle(-4, 4), d=lengths, q=angle(-7, 7))
def test_dh_transform_is_product_of_eqs_1_to_4(a, al, d, q):
    expected = rot_x(al) @ trans_x(a) @ rot_z(q) @ trans_z(d)
    np.testing.assert_allclose(dh_transform(a, al, d, q), expected, rtol=0, atol=1e-12)


@given(a=lengths, al=angle(-4, 4), d=lengths, q=angle(-7, 7))
def test_eq5_as_printed_has_wrong_sign_in_entry_34(a, al, d, q):
    """E1: the printed eq. (5) equals the product of eqs. (1)-(4) except T[2,3] = -d cos(alpha)."""
    product = rot_x(al) @ trans_x(a) @ rot_z(q) @ trans_z(d)
    printed = eq5_as_printed(a, al, d, q)
    diff = printed - product
    np.testing.assert_allclose(np.delete(diff.ravel(), 11), 0, atol=1e-12)
    np.testing.assert_allclose(diff[2, 3], -2 * d * c(al), atol=1e-12)
    corrected = printed.copy()
    corrected[2, 3] = +d * c(al)
    np.testing.assert_allclose(corrected, product, atol=1e-12)


def test_eq5_as_printed_contradicts_eq6():
    """Row 1 of Table 1 (alpha=0, d=l1): printed eq. (5) gives z = -l1, eq. (6) gives +l1."""
    assert eq5_as_printed(0, 0, 0.3, 0.4)[2, 3] == pytest.approx(-0.3)
    assert dh_transform(0, 0, 0.3, 0.4)[2, 3] == pytest.approx(+0.3)


def test_dh_transform_broadcasts():
    q = np.linspace(-3, 3, 6).reshape(2, 3)
    T = dh_transform(0.1, H, 0.2, q)
    assert T.shape == (2, 3, 4, 4)
    for idx in np.ndindex(2, 3):
        np.testing.assert_allclose(T[idx], rot_x(H) @ trans_x(0.1) @ rot_z(q[idx]) @ trans_z(0.2), atol=1e-14)
    assert dh_transform([0.1, 0.2], 0, 0, 0).shape == (2, 4, 4)


# -- Table 1 and eqs. (6)-(10) as printed --------------------------------------------------------
def test_dh_table_is_table_1(arm):
    assert arm.dh_table() == [(0.0, 0.0, 0.30, 0), (0.0, H, 0.0, 1), (0.30, 0.0, 0.0, 2),
                              (0.30, 0.0, 0.0, 3), (0.20, 0.0, 0.0, None)]


@given(q=joint_angles())
def test_eqs_6_to_10_equal_table_1_rows(q):
    arm = redkin.powercube()
    l1, (l2, l3, l4) = arm.base_height, arm.links
    q1, q2, q3, q4 = q
    printed = [
        np.array([[c(q1), -s(q1), 0, 0], [s(q1), c(q1), 0, 0], [0, 0, 1, l1], [0, 0, 0, 1]]),    # (6)
        np.array([[c(q2), -s(q2), 0, 0], [0, 0, -1, 0], [s(q2), c(q2), 0, 0], [0, 0, 0, 1]]),    # (7)
        np.array([[c(q3), -s(q3), 0, l2], [s(q3), c(q3), 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),    # (8)
        np.array([[c(q4), -s(q4), 0, l3], [s(q4), c(q4), 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),    # (9)
        np.array([[1, 0, 0, l4], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),                     # (10)
    ]
    for (a, al, d, j), P in zip(arm.dh_table(), printed):
        theta = 0.0 if j is None else q[j]
        np.testing.assert_allclose(dh_transform(a, al, d, theta), P, atol=1e-15)
    frames = arm.chain().frames(q)
    np.testing.assert_allclose(frames[-1], np.linalg.multi_dot(printed), atol=1e-12)


def eq11_literal(l1, l2, l3, l4, q1, q2, q3, q4):
    """Eq. (11) as printed, with s234 = sin(q2+q3+q4) etc. (not the where clause's s12, s123)."""
    c1, s1, c2, s2 = c(q1), s(q1), c(q2), s(q2)
    c23, s23, c234, s234 = c(q2 + q3), s(q2 + q3), c(q2 + q3 + q4), s(q2 + q3 + q4)
    r = l4 * c234 + l3 * c23 + l2 * c2
    return np.array([
        [c1 * c234, -c1 * s234, s1, r * c1],
        [s1 * c234, -s1 * s234, -c1, r * s1],
        [s234, c234, 0, l4 * s234 + l3 * s23 + l2 * s2 + l1],
        [0, 0, 0, 1]])


@given(q=joint_angles(-7, 7))
def test_eq11_literal_equals_chain_and_fk(q):
    arm = redkin.powercube()
    T = eq11_literal(arm.base_height, *arm.links, *q)
    np.testing.assert_allclose(arm.chain().fk(q), T, atol=1e-12)
    np.testing.assert_allclose(arm.fk(q), T, atol=1e-12)


def test_chain_fk_equals_closed_form_fk(arm, rng):
    """Chain of arm.dh_table() (eqs. 6-10 multiplied) = closed form eq. (11), all four columns."""
    q = rng.uniform(-2 * np.pi, 2 * np.pi, size=(1000, 4))
    np.testing.assert_allclose(arm.chain().fk(q), arm.fk(q), rtol=0, atol=1e-12)
    other = redkin.Arm(0.11, (0.7, 0.05, 0.33))
    np.testing.assert_allclose(other.chain().fk(q), other.fk(q), rtol=0, atol=1e-12)


def test_chain_frame_origins_are_joint_points(arm, rng):
    """Frame origins of Table 1: frames 1, 2 at A; 3 at B; 4 at C; 5 at D (Fig. 3)."""
    q = rng.uniform(-np.pi, np.pi, size=(50, 4))
    origins = arm.chain().frames(q)[..., :3, 3]
    pts = arm.joint_positions(q)
    np.testing.assert_allclose(origins[:, 0], pts[:, 1], atol=1e-12)
    np.testing.assert_allclose(origins[:, 1:], pts[:, 1:], atol=1e-12)


# -- the 6-joint kit and locking -----------------------------------------------------------------
def kit_chain(arm):
    """The 6-DOF PowerCube kit in modified D-H (joint k of the kit is q[k-1]).

    Joint 1 yaw, 2 and 3 pitch, 4 roll about link l3's axis, 5 pitch, 6 roll about l4's axis.
    The fixed row after each link turns x onto y (theta = 90 deg) so that the next row's
    alpha = 90 deg puts the roll axis z along the link; the row after a roll (alpha = -90 deg,
    theta offset -90 deg) restores x along the link and z along the pitch axes.
    """
    l1, (l2, l3, l4) = arm.base_height, arm.links
    R = DHRow
    return Chain((
        R(0.0, 0.0, l1, 0),                 # joint 1: yaw
        R(0.0, H, 0.0, 1),                  # joint 2: pitch
        R(l2, 0.0, 0.0, 2),                 # joint 3: pitch
        R(l3, 0.0, 0.0, None, H),           # fixed: to the end of link 3
        R(0.0, H, 0.0, 3),                  # joint 4: roll about link 3
        R(0.0, -H, 0.0, 4, -H),             # joint 5: pitch
        R(l4, 0.0, 0.0, None, H),           # fixed: to the end of link 4
        R(0.0, H, 0.0, 5),                  # joint 6: roll about link 4
        R(0.0, -H, 0.0, None, -H),          # fixed: back to x along the link, z along the pitch axes
    ))


def test_kit_geometry_roll_axes_along_links(arm, rng):
    """Verify the kit: joint 4's axis is link 3's direction, joint 6's axis is link 4's."""
    kit = kit_chain(arm)
    assert kit.n_joints == 6
    for q in rng.uniform(-np.pi, np.pi, size=(20, 6)):
        F = kit.frames(q)
        pts = F[:, :3, 3]
        link3 = pts[3] - pts[2]          # B -> C
        link4 = pts[6] - pts[5]          # C -> D
        np.testing.assert_allclose(np.linalg.norm(link3), arm.links[1], atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(link4), arm.links[2], atol=1e-12)
        np.testing.assert_allclose(F[4, :3, 2], link3 / arm.links[1], atol=1e-12)   # roll 4 axis
        np.testing.assert_allclose(F[7, :3, 2], link4 / arm.links[2], atol=1e-12)   # roll 6 axis
        # joint 5's pitch axis is perpendicular to link 3 (it turns link 4 about it)
        assert abs(F[5, :3, 2] @ link3) < 1e-12


@given(q=joint_angles(-7, 7))
def test_kit_with_rolls_locked_at_zero_is_the_4dof_arm(q):
    arm = redkin.powercube()
    locked = kit_chain(arm).lock({3: 0.0, 5: 0.0})
    assert locked.n_joints == 4
    np.testing.assert_allclose(locked.fk(q), arm.fk(q), rtol=0, atol=1e-12)


def test_kit_lock_batch_equals_arm_fk(arm, rng):
    q = rng.uniform(-np.pi, np.pi, size=(500, 4))
    np.testing.assert_allclose(kit_chain(arm).lock({3: 0, 5: 0}).fk(q), arm.fk(q), atol=1e-12)


@given(q=joint_angles(), r4=angle(), r6=angle())
def test_lock_at_nonzero_values_equals_full_chain(q, r4, r6):
    kit = kit_chain(redkin.powercube())
    full = np.array([q[0], q[1], q[2], r4, q[3], r6])
    np.testing.assert_allclose(kit.lock({3: r4, 5: r6}).fk(q), kit.fk(full), atol=1e-12)
    # locking one at a time (indices renumbered after the first lock) is the same
    np.testing.assert_allclose(kit.lock({3: r4}).lock({4: r6}).fk(q), kit.fk(full), atol=1e-12)
    # a locked row with a theta offset keeps it: lock pitch joint 5 (offset -90 deg) at q[3]
    rest = np.array([q[0], q[1], q[2], r4, r6])
    np.testing.assert_allclose(kit.lock({4: q[3]}).fk(rest), kit.fk(full), atol=1e-12)


def test_lock_roll_nonzero_leaves_arm_plane(arm):
    """With a roll joint locked off zero the end point leaves the vertical plane of q1."""
    q = np.array([0.0, 0.3, 0.5, 0.4])
    p = kit_chain(arm).lock({3: 0.5, 5: 0.0}).fk(q)[:3, 3]
    assert abs(p[1]) > 1e-3                   # q1 = 0: the arm plane is y = 0
    assert abs(kit_chain(arm).lock({3: 0.0, 5: 0.5}).fk(q)[1, 3]) < 1e-12   # a roll of the last link does not move D


def test_lock_all_joints_gives_fixed_chain(arm):
    kit = kit_chain(arm)
    vals = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    fixed = kit.lock(dict(enumerate(vals)))
    assert fixed.n_joints == 0
    np.testing.assert_allclose(fixed.fk(np.zeros(0)), kit.fk(vals), atol=1e-12)


@pytest.mark.parametrize("bad", [{6: 0.0}, {-1: 0.0}, {0: 0.0, 9: 1.0}, {"a": 0.0}])
def test_lock_bad_index_raises(arm, bad):
    with pytest.raises(ValueError):
        kit_chain(arm).lock(bad)


def test_lock_already_locked_index_raises(arm):
    once = kit_chain(arm).lock({3: 0.0, 5: 0.0})       # 4 joints left, indices 0..3
    with pytest.raises(ValueError):
        once.lock({4: 0.0})


@pytest.mark.parametrize("indices", [(0, 0), (1,), (0, 2), (-1, 0), (0, 1, 1)])
def test_chain_bad_joint_indices_raise(indices):
    with pytest.raises(ValueError):
        Chain(tuple(DHRow(0.1, 0.0, 0.0, j) for j in indices))


def test_chain_joint_indices_any_row_order():
    ch = Chain((DHRow(0, 0, 0.3, 1), DHRow(0.5, 0, 0, 0)))
    T = ch.fk([0.2, 0.7])                        # row 0 uses q[1] = 0.7, row 1 uses q[0] = 0.2
    np.testing.assert_allclose(T, rot_z(0.7) @ trans_z(0.3) @ trans_x(0.5) @ rot_z(0.2), atol=1e-14)


@pytest.mark.parametrize("q", [[0.1, 0.2, 0.3], np.zeros((2, 5)), [np.nan, 0, 0, 0], [0, np.inf, 0, 0]])
def test_chain_fk_bad_q_raises(arm, q):
    with pytest.raises(ValueError):
        arm.chain().fk(q)


def test_chain_fk_batch_shapes(arm):
    ch = arm.chain()
    assert ch.fk(np.zeros(4)).shape == (4, 4)
    assert ch.fk(np.zeros((5, 4))).shape == (5, 4, 4)
    assert ch.frames(np.zeros((2, 3, 4))).shape == (2, 3, 5, 4, 4)


def test_reprs(arm):
    r = repr(arm.chain())
    assert "4 joints" in r and "5 rows" in r and "fixed" in r and "q[3]" in r
    assert "alpha=90deg" in repr(DHRow(0, H, 0, 1))
