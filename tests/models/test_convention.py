"""The robot's joint convention (models/convention.py, Arm.joint_names / to_robot / from_robot) and trajectory
files in it (Trajectory.to_csv(convention="robot") / from_csv): a tracked path written in the robot's convention
replays through yourdfpy's FK of the URDF (the robot's own joint values, names as columns) onto the path."""
from __future__ import annotations

import io
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import redkin
from redkin.models.convention import JointConvention, model_convention

from .oracles import closed_form, yourdfpy_fk

REAL = Path(__file__).parent / "data" / "real"
WX = REAL / "interbotix_wx250s.urdf"
WX_LOCK = {"forearm_roll": 0.0, "wrist_rotate": math.pi / 2}


def wx250s():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return redkin.from_urdf(WX, tip="wx250s/ee_gripper_link", lock=WX_LOCK)


def test_convention_value_and_maps():
    c = JointConvention(("a", "b", "c"), (1, -1, -1), (0.5, 1.25, 0.0), {"r": 3.0})
    assert c == JointConvention(("a", "b", "c"), (1.0, -1.0, -1.0), (0.5, 1.25, 0.0), (("r", 3.0),))
    assert hash(c) == hash(JointConvention(("a", "b", "c"), (1.0, -1.0, -1.0), (0.5, 1.25, 0.0), (("r", 3.0),)))
    q = np.array([[0.5, 1.25, 0.0], [1.0, 0.0, -1.0]])
    cfg = c.to_robot(q, locked=True)
    assert cfg["a"].tolist() == [0.0, 0.5] and cfg["b"].tolist() == [0.0, 1.25] and cfg["c"].tolist() == [0.0, 1.0]
    assert cfg["r"].tolist() == [3.0, 3.0]
    np.testing.assert_array_equal(c.from_robot(cfg), q)
    np.testing.assert_array_equal(c.from_robot(np.stack([cfg["a"], cfg["b"], cfg["c"]], -1)), q)
    assert c.from_robot({"a": 0.0, "b": [0.0, 1.0], "c": 0.0}).shape == (2, 3)          # broadcast
    with pytest.raises(ValueError, match="missing c; the joints are a, b, c"):
        c.from_robot({"a": 0.0, "b": 0.0})
    with pytest.raises(ValueError, match="unknown x"):
        c.from_robot({"a": 0.0, "b": 0.0, "c": 0.0, "x": 1.0})
    with pytest.raises(ValueError, match="robot joint r is locked at 3.0"):
        c.from_robot({"a": 0.0, "b": 0.0, "c": 0.0, "r": 1.0})
    with pytest.raises(ValueError, match="signs must be"):
        JointConvention(("a", "b", "c"), (1, 2, 1), (0, 0, 0))
    with pytest.raises(ValueError, match="distinct"):
        JointConvention(("a", "a", "c"), (1, 1, 1), (0, 0, 0))
    assert model_convention(4).is_identity and not c.is_identity


def test_the_convention_and_model_error_are_part_of_the_value():
    import dataclasses
    import pickle
    arm = wx250s()
    assert pickle.loads(pickle.dumps(arm)) == arm and hash(pickle.loads(pickle.dumps(arm))) == hash(arm)
    assert dataclasses.replace(arm, convention=None) != arm
    assert dataclasses.replace(arm, model_error=1e-6) != arm and arm.with_limits(name="w").convention == arm.convention
    with pytest.raises(ValueError, match="convention must name 4 joints"):
        dataclasses.replace(arm, convention=model_convention(5))
    with pytest.raises(ValueError, match="model_error must be a distance"):
        dataclasses.replace(arm, model_error=-1.0)


def test_arm_joint_convention_drives_yourdfpy_to_the_model_point(rng):
    arm = wx250s()
    assert arm.joint_names == ("waist", "shoulder", "elbow", "wrist_angle")
    assert arm.convention.locked == (("forearm_roll", 0.0), ("wrist_rotate", math.pi / 2))
    q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (300, 4))
    cfg = arm.to_robot(q, locked=True)
    assert set(cfg) == {"waist", "shoulder", "elbow", "wrist_angle", "forearm_roll", "wrist_rotate"}
    ref = yourdfpy_fk(WX, arm, q, "wx250s/ee_gripper_link")
    np.testing.assert_allclose(closed_form(arm, q), ref, atol=1e-12, rtol=0)
    np.testing.assert_array_equal(arm.to_robot(q, as_dict=False)[:, 1], cfg["shoulder"])
    np.testing.assert_allclose(arm.from_robot(cfg), q, atol=1e-15)
    # a typed-in arm: the model's own convention
    pc = redkin.powercube()
    assert pc.joint_names == ("q1", "q2", "q3", "q4") and pc.to_robot([0.1, 0.2, 0.3, 0.4])["q3"] == 0.3
    with pytest.raises(ValueError, match="4 joint values"):
        arm.to_robot([0.0, 1.0])


def test_trajectory_csv_in_the_robot_convention_replays_through_yourdfpy():
    arm = wx250s()
    p0 = np.array([0.30, 0.05, 0.25])
    line = redkin.paths.line(p0, p0 + [0.0, 0.1, 0.05], 1.0)
    tr = arm.track(line, 0.02, "manipulability", branch=(1, -1))
    assert tr.valid.all()
    buf = io.StringIO()
    tr.to_csv(buf, convention="robot")
    text = buf.getvalue()
    header = text.splitlines()[0].split(",")
    assert header[:7] == ["t [s]", "waist [rad]", "shoulder [rad]", "elbow [rad]", "wrist_angle [rad]",
                          "forearm_roll [rad]", "wrist_rotate [rad]"]
    assert "shoulder.vel [rad/s]" in header and "elbow.acc [rad/s^2]" in header
    # the robot's own joint values, read back as the driver would, through the URDF's FK: on the path
    rows = np.array([[float(v) for v in r.split(",")] for r in text.splitlines()[1:]])
    col = {h.split(" ")[0]: k for k, h in enumerate(header)}
    robot_q = {nm: rows[:, col[nm]] for nm in ("waist", "shoulder", "elbow", "wrist_angle", "forearm_roll",
                                                "wrist_rotate")}
    import yourdfpy
    robot = yourdfpy.URDF.load(str(WX), load_meshes=False)
    pts = []
    for i in range(len(rows)):
        robot.update_cfg({k: float(v[i]) for k, v in robot_q.items()})
        pts.append(robot.get_transform("wx250s/ee_gripper_link", "wx250s/base_link")[:3, 3])
    assert np.abs(np.array(pts) - line(tr.t)).max() <= 1e-9
    back = redkin.Trajectory.from_csv(io.StringIO(text), arm)                       # the convention from the header
    np.testing.assert_allclose(back.q, tr.q, atol=1e-15)
    np.testing.assert_allclose(back.qd, tr.qd, atol=1e-13)
    model = io.StringIO()
    tr.to_csv(model)
    np.testing.assert_array_equal(redkin.Trajectory.from_csv(io.StringIO(model.getvalue()), arm).q, tr.q)
    deg = io.StringIO()
    tr.to_csv(deg, unit="deg", convention="robot")
    np.testing.assert_allclose(redkin.Trajectory.from_csv(io.StringIO(deg.getvalue()), arm, convention="robot").q,
                               tr.q, atol=1e-12)
    with pytest.raises(ValueError, match=r"no column 'waist' \(the robot convention: waist, shoulder"):
        redkin.Trajectory.from_csv(io.StringIO(model.getvalue()), arm, convention="robot")
    other = text.replace(",1.5707963267948966,", ",0.5,", 1)
    with pytest.raises(ValueError, match="row 2: locked joint wrist_rotate is 0.5, but this arm holds it at 1.57"):
        redkin.Trajectory.from_csv(io.StringIO(other), arm)
    with pytest.raises(ValueError, match="convention must be 'model' or 'robot'"):
        tr.to_csv(io.StringIO(), convention="urdf")


def test_trajectory_json_keeps_the_loaded_arm():
    arm = wx250s()
    tr = arm.track(redkin.paths.line([0.3, 0.05, 0.25], [0.3, 0.1, 0.27], 0.5), 0.05, "manipulability", branch=(1, -1))
    back = redkin.Trajectory.from_json(tr.to_json(), arm=arm)          # checked equal to the file's arm
    assert back == tr and back.arm.convention == arm.convention
    made = redkin.Trajectory.from_json(tr.to_json()).arm               # the file's own arm (an ArmModel)
    assert made.convention == arm.convention and made.base_height == arm.base_height
    from redkin.planning import serial
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        lp = redkin.from_urdf(REAL / "schunk_lwa4p.urdf", tip="arm_6_link", tol=1e-5,
                              lock={"arm_4_joint": 0.0, "arm_5_joint": 0.0, "arm_6_joint": 0.0})
    import json
    d = json.loads(json.dumps(serial.encode_arm(lp)))
    assert serial.decode_arm(d, redkin.Arm) == lp and d["model_error"] == lp.model_error
    # as before, plus the presets' acceleration limits (finite since the retiming): no offset, convention or error
    assert set(serial.encode_arm(redkin.powercube())) == {"base_height", "links", "limits", "speed_limits", "name",
                                                          "inertia", "torque_limits", "link_radii", "accel_limits"}
