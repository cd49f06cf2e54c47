"""Generic modified D-H chains (redkin.models.dh): batches, row order, locking joints, validation.

The paper's own equations (1)-(11) and Table 1 are checked in tests/paper/test_equations.py;
here the references are the elementary transforms of eqs. (1)-(4) (conftest) and the
geometry of the 6-joint PowerCube kit, built independently below.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given

import redkin
from redkin.models.dh import Chain, DHRow, dh_transform
from conftest import angle, joint_angles, rot_x, rot_z, trans_x, trans_z

H = math.pi / 2


def test_dh_transform_broadcasts():
    q = np.linspace(-3, 3, 6).reshape(2, 3)
    T = dh_transform(0.1, H, 0.2, q)
    assert T.shape == (2, 3, 4, 4)
    for idx in np.ndindex(2, 3):
        np.testing.assert_allclose(T[idx], rot_x(H) @ trans_x(0.1) @ rot_z(q[idx]) @ trans_z(0.2), atol=1e-14)
    assert dh_transform([0.1, 0.2], 0, 0, 0).shape == (2, 4, 4)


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
