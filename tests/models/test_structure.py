"""Structure detection with offsets (models/structure.py), through both readers (URDF, MJCF).

Every file of tests/models/data/conventions (written for these tests, one convention each) and
tests/models/data/real (published descriptions, meshes stripped; source, commit and licence in each file's
header) is loaded and checked three ways:

* the DETECTED parameters (d, the base transform, lengths, signs) against values worked out by hand from the file;
* the URDF's own FK by yourdfpy and by Pinocchio (urdfdom) — or MuJoCo's for MJCF — at ``arm.to_robot(q)``
  against the closed form p = T @ Rz(q1) @ (m, d, l1 + n) written in tests/models/oracles.py from the detected
  parameters alone: <= 1e-12 m on exact files, <= arm.model_error with tol= (500 configurations each here;
  10^4 per arm in benchmarks/bench_urdf_real.py).
"""
from __future__ import annotations

import dataclasses
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import redkin
from redkin.models import urdf as U
from redkin.models.structure import PlaceholderInertiaWarning

from .oracles import ARMS, closed_form, mujoco_fk, pinocchio_fk, yourdfpy_fk

DATA = Path(__file__).parent / "data"
CONV, REAL = DATA / "conventions", DATA / "real"
EXACT = 1e-12

URDFS = ARMS


def load(f, tip, lock, tol):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PlaceholderInertiaWarning)
        return redkin.from_urdf(f, tip=tip, lock=lock, tol=tol)


@pytest.mark.parametrize("f,tip,lock,tol", URDFS, ids=lambda v: v.name if isinstance(v, Path) else None)
def test_fk_equals_yourdfpy_and_pinocchio(f, tip, lock, tol, rng):
    arm = load(f, tip, lock, tol)
    q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (500, 1 + arm.n_links))
    ours = closed_form(arm, q)
    bound = EXACT if tol is None else arm.model_error
    assert (tol is None) == (arm.model_error == 0.0)
    for ref in (yourdfpy_fk(f, arm, q, tip), pinocchio_fk(f, arm, q, tip)):
        assert np.linalg.norm(ours - ref, axis=1).max() <= bound
    np.testing.assert_allclose(arm.from_robot(arm.to_robot(q)), q, atol=1e-15)


def test_detected_offsets_by_hand():
    # yaw_offset: the yaw joint at (0.02, -0.015, 0.04) turned 0.5 rad about z: T a translation, q1 = q_yaw + 0.5
    a = load(CONV / "yaw_offset.urdf", "tool0", {}, None)
    np.testing.assert_array_equal(a.base_transform[:3, 3], [0.02, -0.015, 0.0])
    np.testing.assert_array_equal(a.base_transform[:3, :3], np.eye(3))
    assert (a.base_height, a.lateral_offset) == (0.1, 0.0) and a.links == pytest.approx((0.13, 0.12, 0.09), abs=1e-15)
    assert a.convention.offsets[0] == 0.5 and a.convention.signs == (1.0, -1.0, -1.0, -1.0)
    # lateral_offset: +0.03 - 0.012 + 0.005 m along the pitch axes (+y): d = 0.023 (pitch axis +y = -y_arm flipped)
    b = load(CONV / "lateral_offset.urdf", "tool0", {}, None)
    assert b.lateral_offset == pytest.approx(0.023, abs=1e-15) and b.base_transform is None
    assert (b.base_height, *b.links) == pytest.approx((0.15, 0.25, 0.2, 0.1), abs=1e-15)
    # tilted_base: the yaw axis is the mount frame's -z; O is the point of that axis nearest the base origin
    c = load(CONV / "tilted_base.urdf", "tool0", {}, None)
    R = U._rpy(0.4, 0.3, 0.0)
    zO = R @ [0.0, 0.0, 1.0]                      # s1 = -1 flips the -z axis back up (zO . z > 0)
    p = np.array([0.1, 0.05, 0.2])
    np.testing.assert_allclose(c.base_transform[:3, 2], zO, atol=1e-15)
    np.testing.assert_allclose(c.base_transform[:3, 3], p - (p @ zO) * zO, atol=1e-15)
    assert c.base_height == pytest.approx(p @ zO + 0.03 + 0.07, abs=1e-15)
    assert c.links == pytest.approx((0.2, 0.18, 0.08), abs=1e-15) and c.convention.signs[0] == -1.0
    # a roll locked at pi flips the following pitch axis (sign) and the tool's side of the plane (d)
    r0 = load(CONV / "wrist_rolls.urdf", "tool0", {"forearm_roll": 0.0, "wrist_roll": 0.0}, None)
    r1 = load(CONV / "wrist_rolls.urdf", "tool0", {"forearm_roll": 0.0, "wrist_roll": math.pi}, None)
    r2 = load(CONV / "wrist_rolls.urdf", "tool0", {"forearm_roll": math.pi, "wrist_roll": math.pi}, None)
    assert (r0.lateral_offset, r1.lateral_offset) == (0.015, pytest.approx(-0.015, abs=1e-15))
    assert r0.links == pytest.approx((0.25, 0.2, 0.1), abs=1e-15) and r0.convention.signs[3] == -1.0
    assert r2.convention.signs[3] == 1.0 and r2.lateral_offset == pytest.approx(0.015, abs=1e-15)
    # CAD rounding: 1.5708 - pi/2 = 3.67e-6 rad tilts the pitch axes; the model's error is about that x the reach
    e = load(CONV / "cad_rounded.urdf", "tool0", {}, 1e-5).model_error
    assert 1e-6 < e < (1.5708 - math.pi / 2) * 0.55 + 1e-7


def test_real_arms_detected_by_hand():
    omx = load(REAL / "open_manipulator_x.urdf", "end_effector_link", {}, None)   # joint1 at x = 0.012
    np.testing.assert_array_equal(omx.base_transform[:3, 3], [0.012, 0.0, 0.0])
    assert omx.lateral_offset == 0.0 and omx.base_height == 0.0595
    assert omx.links == pytest.approx((math.hypot(0.024, 0.128), 0.124, 0.126), abs=1e-15)
    assert omx.joint_names == ("joint1", "joint2", "joint3", "joint4")
    wx = load(REAL / "interbotix_wx250s.urdf", "wx250s/ee_gripper_link", {"forearm_roll": 0.0, "wrist_rotate": 0.0},
              None)
    assert wx.base_transform is None and wx.lateral_offset == 0.0 and wx.base_height == 0.072 + 0.03865
    # Interbotix: q2 = -shoulder + atan2(0.25, 0.04975) (the 1.3744)
    assert wx.convention.signs[1] == -1.0 and wx.convention.offsets[1] == pytest.approx(math.atan2(0.25, 0.04975))
    p4 = load(REAL / "schunk_lwa4p.urdf", "arm_6_link", {"arm_4_joint": 0.0, "arm_5_joint": 0.0, "arm_6_joint": 0.0},
              1e-5)
    assert p4.lateral_offset == pytest.approx(0.00526, abs=3e-6) and p4.links == pytest.approx((0.35, 0.305), abs=3e-6)
    assert 0 < p4.model_error < 1e-5


def test_so_arms_load_with_their_shoulder_offset():
    # SO-100 / SO-101: the shoulder-lift axis passes 30.6 / 30.4 mm from the pan axis along the arm (the files'
    # shoulder_lift origins: z = 0.0306 in SO-100's rotated shoulder frame, x = -0.0303992 in SO-101's): the radial
    # offset a, its sign that of the model's arm direction at q1 = 0. By both readers for SO-101.
    so100 = load(REAL / "so100.urdf", "jaw", {"wrist_roll": 0.0, "gripper": 0.0}, None)
    assert so100.radial_offset == pytest.approx(-0.0306, abs=1e-15)
    assert so100.base_height == pytest.approx(0.0165 + 0.1025, abs=1e-6) and abs(so100.lateral_offset) < 1e-6
    so101 = load(REAL / "so101_new_calib.urdf", "gripper_frame_link", {"wrist_roll": 0.0}, 1e-9)
    assert abs(so101.radial_offset) == pytest.approx(0.0303992, abs=1e-6) and 0 < so101.model_error < 1e-11
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PlaceholderInertiaWarning)
        mj = redkin.from_mjcf(REAL / "so101_new_calib.xml", tip="gripper", lock={"wrist_roll": 0.0}, tol=1e-9)
    assert mj.radial_offset == pytest.approx(so101.radial_offset, abs=1e-6)    # the MJCF's own rounding (quats)
    q = np.random.default_rng(7).uniform(mj.limits[:, 0], mj.limits[:, 1], (300, 4))
    assert np.linalg.norm(closed_form(mj, q) - mujoco_fk(REAL / "so101_new_calib.xml", mj, q, "gripper"),
                          axis=1).max() <= max(mj.model_error, EXACT)
    # the offset is there: without it the model misses the URDF's end point by up to 2 |a|
    flat = dataclasses.replace(so100, radial_offset=0.0)
    p = yourdfpy_fk(REAL / "so100.urdf", so100, q[:50], "jaw")
    assert np.linalg.norm(closed_form(flat, q[:50]) - p, axis=1).max() > 0.03


def test_refusals_suggest_tol_and_lock():
    with pytest.raises(ValueError, match=r"arm_2_joint: .*misfit 3.67e-06 rad; at most 1e-09\).* tol=1e-05 would "
                                         r"load it"):
        redkin.from_urdf(REAL / "schunk_lwa4p.urdf", tip="arm_6_link",
                         lock={"arm_4_joint": 0.0, "arm_5_joint": 0.0, "arm_6_joint": 0.0})
    with pytest.raises(ValueError, match=r"forearm_roll: axis \(1, 0, 0\) is not parallel .* hold it with "
                                         r"lock=\{'forearm_roll': 0.0\}"):
        redkin.from_urdf(REAL / "interbotix_wx250s.urdf", tip="wx250s/ee_gripper_link")
    with pytest.raises(ValueError, match=r"finger_right: type prismatic: only revolute .* lock=\{'finger_right'"):
        redkin.from_urdf(CONV / "gripper_mimic.urdf", tip="finger_r")
    with pytest.raises(ValueError, match="is not perpendicular"):          # tol too small for the rounding
        redkin.from_urdf(CONV / "cad_rounded.urdf", tip="tool0", tol=1e-6)


@pytest.mark.parametrize("lock,match", [
    ({"forearm_roll": 2 * math.pi, "wrist_rotate": 0.0},
     r"lock: joint 'forearm_roll' = 6.28319 rad is outside its limits \[-3.14158, 3.14158\] rad"),
    ({"forearm_roll": 0.0, "wrist_rotate": 10.0}, r"lock: joint 'wrist_rotate' = 10 rad is outside its limits"),
    ({"forearm_roll": float("nan"), "wrist_rotate": 0.0}, r"lock: joint 'forearm_roll' = nan is not finite \(limits"),
    ({"forearm_rol": 0.0}, r"lock: joint 'forearm_rol' is not in .*; the chain's joints are waist, shoulder, elbow, "
                           r"forearm_roll, wrist_angle, wrist_rotate"),
    ({"forearm_roll": "0"}, r"lock: joint 'forearm_roll': the value must be a number"),
])
def test_locks_are_checked(lock, match):
    with pytest.raises(ValueError, match=match):
        redkin.from_urdf(REAL / "interbotix_wx250s.urdf", tip="wx250s/ee_gripper_link", lock=lock)


def test_placeholder_inertials_warn_and_zero_axis_fixed_joints_do_not():
    with pytest.warns(PlaceholderInertiaWarning, match=r"arm_1_link \(0.01 kg\), arm_2_link \(0.01 kg\).* give the "
                                                      r"links their real <inertial>"):
        redkin.from_urdf(REAL / "schunk_lwa4d.urdf", tip="arm_ee_link",
                         lock={"arm_3_joint": 0.0, "arm_5_joint": 0.0, "arm_7_joint": 0.0})
    with warnings.catch_warnings():
        warnings.simplefilter("error")                   # wrist_rolls.urdf: fixed joints with <axis xyz="0 0 0"/>
        redkin.from_urdf(CONV / "wrist_rolls.urdf", tip="tool0", lock={"forearm_roll": 0.0, "wrist_roll": 0.0})


def test_mjcf_reads_like_its_urdf_and_like_mujoco(rng):
    f = CONV / "yaw_offset_lateral.xml"
    with pytest.warns(PlaceholderInertiaWarning, match="finger_l"):
        a = redkin.from_mjcf(f, tip="tool0")
    # by hand: the yaw body at (0.02, -0.015, 0.04); d = 0.03 - 0.012 + 0.005; the elbow's ref 0.3 is its zero
    np.testing.assert_array_equal(a.base_transform[:3, 3], [0.02, -0.015, 0.0])
    assert a.lateral_offset == pytest.approx(0.023, abs=1e-15) and a.base_height == pytest.approx(0.1, abs=1e-15)
    assert a.links == pytest.approx((0.25, 0.2, 0.1), abs=1e-15)
    assert a.convention.offsets[0] == pytest.approx(0.5) and a.convention.offsets[2] == pytest.approx(-0.3)
    assert a.torque_limits.tolist() == [20.0, 9.0, 6.0, 3.0] and a.joint_names == ("yaw", "shoulder", "elbow", "wrist")
    q = rng.uniform(a.limits[:, 0], a.limits[:, 1], (500, 4))
    assert np.linalg.norm(closed_form(a, q) - mujoco_fk(f, a, q, "tool0"), axis=1).max() <= EXACT
    # the shipped MJCF of the paper's arm is the paper's geometry (pitch axes +y: signs -1)
    b = redkin.from_mjcf(U.DATA / "powercube_4dof.xml", tip="tool0")
    pc = redkin.powercube("lwa")
    assert (b.base_height, b.links, b.limits.tolist()) == (pc.base_height, pc.links, pc.limits.tolist())
    assert b.convention.signs == (1.0, -1.0, -1.0, -1.0) and b.base_transform is None


def test_mjcf_refusals(tmp_path):
    with pytest.raises(ValueError, match="no such MJCF file"):
        redkin.from_mjcf(tmp_path / "nope.xml")
    (tmp_path / "bad.xml").write_text("<mujoco><worldbody><body><joint type='hinge' axis='0 0 0'/></body>"
                                      "</worldbody></mujoco>")
    with pytest.raises(ValueError, match="bad.xml: MuJoCo cannot read it"):
        redkin.from_mjcf(tmp_path / "bad.xml")
    with pytest.raises(ValueError, match="tip link 'nope' is not in"):
        redkin.from_mjcf(U.DATA / "powercube_4dof.xml", tip="nope")


def test_to_urdf_is_urdfdom_valid_and_keeps_the_offsets(tmp_path, rng):
    import pinocchio as pin
    arms = [load(REAL / "open_manipulator_x.urdf", "end_effector_link", {}, None),
            load(CONV / "lateral_offset.urdf", "tool0", {}, None), load(CONV / "tilted_base.urdf", "tool0", {}, None),
            redkin.powercube()]                                             # speed limits 2; inf below
    arms.append(redkin.YawPlanarArm(0.1, (0.5, 0.4), name="two"))          # speed and torque limits inf
    for k, arm in enumerate(arms):
        f = arm.to_urdf(tmp_path / f"a{k}.urdf")
        text = f.read_text()
        assert "inf" not in text and "nan" not in text
        model = pin.buildModelFromUrdf(str(f))                             # urdfdom: refuses velocity="inf"
        assert model.nq == 1 + arm.n_links
        back = redkin.from_urdf(f)
        plain = dataclasses.replace(arm, convention=None, model_error=0.0, accel_limits=None)   # URDF has none
        if arm.base_transform is None or np.array_equal(arm.base_transform[:3, :3], np.eye(3)):
            assert back == plain                                           # exact round trip
        else:                                                              # rpy of a rotation: to rounding
            np.testing.assert_allclose(back.base_transform, arm.base_transform, atol=1e-15)
        q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (200, 1 + arm.n_links))
        for ref in (yourdfpy_fk(f, back, q, "tool0"), pinocchio_fk(f, back, q, "tool0")):
            assert np.linalg.norm(closed_form(arm, q) - ref, axis=1).max() <= EXACT
    assert np.isinf(redkin.from_urdf(tmp_path / "a4.urdf").speed_limits).all()
