"""Dynamics, the MJCF and the URDF export of arms with a radial offset a, a lateral offset d and a base transform
(a tilted one included: gravity in the base frame; issue 20), against
MuJoCo (``mj_inverse`` and ``mj_kinematics`` on the exported MJCF), Pinocchio and yourdfpy (on the exported URDF)."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import redkin
from redkin import dynamics, kinematics as K
from redkin.models import ArmModel, Inertia, LinkInertia
from redkin.models.urdf import urdf_text
from offset_arms import ARM_IDS, ARMS, T_FLAT, T_TILT, configs

mujoco = pytest.importorskip("mujoco")


def random_offset_arm(rng, d=0.07, T=T_FLAT, links=(0.3, 0.25, 0.2), a=0.0):
    """Off-axis centres of mass and full inertia tensors (every RNEA term matters), the chain plane at d."""
    bodies = []
    for _ in range(len(links) + 1):
        mass = rng.uniform(0.5, 5.0)
        x, y, z = rng.uniform(0.05, 0.4, 3)
        box = mass / 12 * np.diag([y * y + z * z, x * x + z * z, x * x + y * y])
        R = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        bodies.append(LinkInertia(mass, rng.uniform(-0.1, 0.2, 3), R @ box @ R.T))
    return redkin.Arm(0.3, links, inertia=Inertia(tuple(bodies)), lateral_offset=d, radial_offset=a,
                      base_transform=T, speed_limits=[3.0] * (len(links) + 1)).with_dynamics(payload=1.0)


@pytest.mark.parametrize("d, T, a", [(0.07, None, 0.0), (-0.12, T_FLAT, 0.0), (0.0052, T_FLAT, 0.0),
                                     (0.0, None, 0.0306), (-0.03, T_FLAT, -0.045), (0.05, T_TILT, 0.0),
                                     (-0.02, T_TILT, 0.03)])
def test_inverse_dynamics_equals_mujoco(d, T, a):
    rng = np.random.default_rng(21)
    arm = random_offset_arm(rng, d, T, a=a)
    m = mujoco.MjModel.from_xml_string(redkin.sim.to_mjcf(arm, limits=False))
    data = mujoco.MjData(m)
    N = 2000
    q, qd = rng.uniform(-np.pi, np.pi, (N, 4)), rng.uniform(-3, 3, (N, 4))
    qdd = rng.uniform(-20, 20, (N, 4))
    ours = dynamics.inverse_dynamics(arm, q, qd, qdd)
    for i in range(N):
        data.qpos[:], data.qvel[:], data.qacc[:] = q[i], qd[i], qdd[i]
        mujoco.mj_inverse(m, data)
        np.testing.assert_allclose(ours[i], data.qfrc_inverse, rtol=0, atol=1e-10 * np.abs(data.qfrc_inverse).max())
        if i < 50:                                        # one sample of (4,) arrays: the single-call path
            one = dynamics.inverse_dynamics(arm, q[i], qd[i], qdd[i])
            assert one.shape == (4,)
            np.testing.assert_allclose(one, data.qfrc_inverse, rtol=0, atol=1e-10 * np.abs(data.qfrc_inverse).max())
    # the offsets matter: the same arm without them (d = 0, a = 0, a vertical yaw axis) gives other torques
    for field in [f for f, v in (("lateral_offset", d), ("radial_offset", a)) if v] + ["base_transform"] * (T is T_TILT):
        flat = dataclasses.replace(arm, **{field: None if field == "base_transform" else 0.0})
        assert np.abs(dynamics.inverse_dynamics(flat, q, qd, qdd) - ours).max() > 1e-3, field


def test_mass_matrix_and_gravity_with_the_offset():
    rng = np.random.default_rng(22)
    arm = random_offset_arm(rng, 0.09, T_FLAT)
    m = mujoco.MjModel.from_xml_string(redkin.sim.to_mjcf(arm, limits=False))
    data = mujoco.MjData(m)
    def inverse(q, qacc):
        data.qpos[:], data.qvel[:], data.qacc[:] = q, 0.0, qacc
        mujoco.mj_inverse(m, data)
        return data.qfrc_inverse.copy()

    for q in rng.uniform(-np.pi, np.pi, (50, 4)):
        g = inverse(q, np.zeros(4))                             # M[:, j] = tau(qdd = e_j) - tau(0) at rest
        M = np.stack([inverse(q, e) - g for e in np.eye(4)], axis=1)
        np.testing.assert_allclose(dynamics.mass_matrix(arm, q), M, atol=1e-10 * np.abs(M).max())
        np.testing.assert_allclose(dynamics.gravity_torque(arm, q), g, atol=1e-10 * np.abs(g).max())


def test_n_link_dynamics_with_the_offset_equal_mujoco():
    rng = np.random.default_rng(23)
    arm = random_offset_arm(rng, -0.05, T_FLAT, links=(0.3, 0.25, 0.2, 0.15, 0.1))
    m = mujoco.MjModel.from_xml_string(redkin.sim.to_mjcf(arm, limits=False))
    data = mujoco.MjData(m)
    q, qd, qdd = (rng.uniform(-3, 3, (300, 6)) for _ in range(3))
    ours = dynamics.inverse_dynamics(arm, q, qd, qdd)
    for i in range(300):
        data.qpos[:], data.qvel[:], data.qacc[:] = q[i], qd[i], qdd[i]
        mujoco.mj_inverse(m, data)
        np.testing.assert_allclose(ours[i], data.qfrc_inverse, rtol=0, atol=1e-10 * np.abs(data.qfrc_inverse).max())


@pytest.mark.parametrize("name", ARM_IDS)
def test_the_mjcf_end_site_is_where_the_fk_puts_the_end_point(name):
    arm = ARMS[name]
    m = mujoco.MjModel.from_xml_string(redkin.sim.to_mjcf(arm, limits=False))
    data = mujoco.MjData(m)
    q = configs(arm, 200, 24)
    P = K.position(arm, q)
    J = K.joint_positions(arm, q)
    for i in range(q.shape[0]):
        data.qpos[:] = q[i]
        mujoco.mj_kinematics(m, data)
        np.testing.assert_allclose(data.site("end").xpos, P[i], atol=1e-12)
        np.testing.assert_allclose(data.body("body1").xpos, J[i, 1], atol=1e-12)     # the shoulder A


@pytest.mark.parametrize("name", ["d<0, T", "a, d<0, T"])
def test_a_tilted_base_takes_gravity_in_the_base_frame(name):
    """T_TILT tilts the yaw axis by 0.47 rad: gravity torque and mass matrix against mj_inverse, potential energy
    differences against MuJoCo's energy (the MJCF puts body 0 at T under world gravity -z)."""
    arm = dataclasses.replace(ARMS[name], inertia=None)
    assert math.acos(arm.base_transform[2, 2]) > 0.4
    m = mujoco.MjModel.from_xml_string(redkin.sim.to_mjcf(arm, limits=False, energy=True))
    data = mujoco.MjData(m)
    q = configs(arm, 100, 26)
    g = dynamics.gravity_torque(arm, q)
    assert np.abs(g[:, 0]).max() > 1.0                       # the yaw joint carries gravity now
    U = dynamics.potential_energy(arm, q)
    for i in range(q.shape[0]):
        data.qpos[:], data.qvel[:], data.qacc[:] = q[i], 0.0, 0.0
        mujoco.mj_inverse(m, data)
        np.testing.assert_allclose(g[i], data.qfrc_inverse, rtol=0, atol=1e-10 * np.abs(data.qfrc_inverse).max())
        mujoco.mj_energyPos(m, data)
        if i == 0:
            U0 = data.energy[0] - U[0]
        assert data.energy[0] - U[i] == pytest.approx(U0, abs=1e-9)


@pytest.mark.parametrize("d, T, a", [(0.07, None, 0.0), (-0.12, T_FLAT, 0.0), (0.03, T_TILT, 0.0),
                                     (0.0, None, 0.0306), (-0.02, T_TILT, -0.04)])
def test_the_urdf_export_places_the_offsets(d, T, a, tmp_path):
    """to_urdf's file, read by yourdfpy and Pinocchio: the same FK; Pinocchio's RNEA equals ours (tilted too)."""
    rng = np.random.default_rng(25)
    arm = random_offset_arm(rng, d, T, a=a)
    text = urdf_text(arm)
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    q = rng.uniform(-np.pi, np.pi, (200, 4))
    P = K.position(arm, q)
    yourdfpy = pytest.importorskip("yourdfpy")
    robot = yourdfpy.URDF.load(str(path))
    for i in range(50):
        robot.update_cfg({f"joint_{j + 1}": q[i, j] for j in range(4)})
        np.testing.assert_allclose(robot.get_transform("tool0", "base_link")[:3, 3], P[i], atol=1e-12)
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromXML(text)
    data = model.createData()
    fid = model.getFrameId("tool0")
    qd, qdd = rng.uniform(-3, 3, (200, 4)), rng.uniform(-20, 20, (200, 4))
    ours = dynamics.inverse_dynamics(arm, q, qd, qdd)
    for i in range(200):
        pin.forwardKinematics(model, data, q[i])
        pin.updateFramePlacements(model, data)
        np.testing.assert_allclose(data.oMf[fid].translation, P[i], atol=1e-12)
        tau = pin.rnea(model, data, q[i], qd[i], qdd[i])
        np.testing.assert_allclose(ours[i], tau, rtol=0, atol=1e-9 * np.abs(tau).max())
        np.testing.assert_allclose(dynamics.inverse_dynamics(arm, q[i], qd[i], qdd[i]), tau, rtol=0,
                                   atol=1e-9 * np.abs(tau).max())        # one sample: the single-call path
