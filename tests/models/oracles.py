"""Independent forward kinematics of robot descriptions, for the loader tests and benchmarks/bench_urdf_real.py.

* :func:`closed_form` — the model's FK written here from the DETECTED parameters only (not library code):
  p = T @ Rz(q1) @ (a + m, d, l1 + n), (m, n) = sum_i l_i (cos phi_i, sin phi_i), phi = cumsum(q2 ..).
* :func:`yourdfpy_fk`, :func:`pinocchio_fk`, :func:`mujoco_fk` — the end point in the base link / world frame
  computed by yourdfpy, Pinocchio (urdfdom's reading) and MuJoCo from the file itself, at the robot's joint
  values (``arm.to_robot(q, locked=True)``).
"""
from __future__ import annotations

import logging
import math
from pathlib import Path

import numpy as np

DATA = Path(__file__).parent / "data"
CONV, REAL = DATA / "conventions", DATA / "real"


def closed_form(arm, q):
    q = np.asarray(q, dtype=float)
    phi = np.cumsum(q[..., 1:], axis=-1)
    L = np.asarray(arm.links)
    m, n = arm.radial_offset + (L * np.cos(phi)).sum(-1), (L * np.sin(phi)).sum(-1)
    c, s, d = np.cos(q[..., 0]), np.sin(q[..., 0]), arm.lateral_offset
    p = np.stack([c * m - s * d, s * m + c * d, arm.base_height + n], axis=-1)
    T = np.eye(4) if arm.base_transform is None else arm.base_transform
    return p @ T[:3, :3].T + T[:3, 3]


def robot_cfgs(arm, q):
    return arm.to_robot(q, locked=True) if arm.convention is not None else \
        {f"joint_{k + 1}": q[:, k] for k in range(q.shape[1])}


def yourdfpy_fk(path, arm, q, tip, base=None):
    import yourdfpy
    logging.getLogger("yourdfpy").setLevel(logging.CRITICAL)
    robot = yourdfpy.URDF.load(str(path), load_meshes=False, build_collision_scene_graph=False)
    cfg = robot_cfgs(arm, q)
    names = [j for j in robot.actuated_joint_names]
    out = np.empty((len(q), 3))
    for i in range(len(q)):
        robot.update_cfg({k: float(v[i]) for k, v in cfg.items() if k in names})
        out[i] = robot.get_transform(tip, base or robot.base_link)[:3, 3]
    return out


def pinocchio_fk(path, arm, q, tip):
    import pinocchio as pin
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    fid = model.getFrameId(tip)
    cfg = robot_cfgs(arm, q)
    out = np.empty((len(q), 3))
    for i in range(len(q)):
        x = pin.neutral(model)
        for k, v in cfg.items():
            if not model.existJointName(k):
                continue
            jt = model.joints[model.getJointId(k)]
            if jt.nq == 2:                                   # continuous: (cos, sin)
                x[jt.idx_q:jt.idx_q + 2] = np.cos(v[i]), np.sin(v[i])
            else:
                x[jt.idx_q] = v[i]
        pin.framesForwardKinematics(model, data, x)
        out[i] = data.oMf[fid].translation
    return out


def mujoco_fk(path, arm, q, tip):
    import mujoco
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    cfg = robot_cfgs(arm, q)
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, tip)
    body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, tip)
    out = np.empty((len(q), 3))
    for i in range(len(q)):
        d.qpos[:] = m.qpos0
        for k, v in cfg.items():
            d.qpos[m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, k)]] = v[i]
        mujoco.mj_kinematics(m, d)
        out[i] = d.site_xpos[site] if site >= 0 else d.xpos[body]
    return out


# file, tip, lock, tol: every family as published (tol only where the file's own rounding needs it)
ARMS = [
    (CONV / "yaw_offset.urdf", "tool0", {}, None),
    (CONV / "tilted_base.urdf", "tool0", {}, None),
    (CONV / "lateral_offset.urdf", "tool0", {}, None),
    (CONV / "cad_rounded.urdf", "tool0", {}, 1e-5),
    (CONV / "gripper_mimic.urdf", "tool0", {}, None),
    (CONV / "wrist_rolls.urdf", "tool0", {"forearm_roll": 0.0, "wrist_roll": 0.0}, None),
    (CONV / "wrist_rolls.urdf", "tool0", {"forearm_roll": math.pi, "wrist_roll": math.pi}, None),
    (CONV / "wrist_rolls.urdf", "tool0", {"forearm_roll": 0.0, "wrist_roll": math.pi}, None),
    (REAL / "open_manipulator_x.urdf", "end_effector_link", {}, None),
    (REAL / "interbotix_px100.urdf", "px100/ee_gripper_link", {}, None),
    (REAL / "interbotix_wx250s.urdf", "wx250s/ee_gripper_link", {"forearm_roll": 0.0, "wrist_rotate": 0.0}, None),
    (REAL / "schunk_lwa4d.urdf", "arm_ee_link", {"arm_3_joint": 0.0, "arm_5_joint": 0.0, "arm_7_joint": 0.0}, None),
    (REAL / "schunk_lwa4p.urdf", "arm_6_link", {"arm_4_joint": 0.0, "arm_5_joint": 0.0, "arm_6_joint": 0.0}, 1e-5),
    # the shoulder 30.6 / 30.4 mm from the yaw axis along the arm (radial_offset); SO-101's sub-1e-9 rounding
    # (strict tolerances) leaves 5e-12 m, recorded as model_error with tol=1e-9
    (REAL / "so100.urdf", "jaw", {"wrist_roll": 0.0, "gripper": 0.0}, None),
    (REAL / "so101_new_calib.urdf", "gripper_frame_link", {"wrist_roll": 0.0}, 1e-9),
]
