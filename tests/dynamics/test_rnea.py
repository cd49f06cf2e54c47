"""Inverse dynamics, mass matrix, gravity and bias torque against MuJoCo (an independent implementation)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

import redkin
from redkin import dynamics
from redkin._backend import rnea as kernel
from redkin.dynamics import dynamics_model
from redkin.models import Inertia, LinkInertia

mujoco = pytest.importorskip("mujoco")


def _mj(arm):
    m = mujoco.MjModel.from_xml_string(redkin.sim.to_mjcf(arm, limits=False))   # no joint limits: no constraints
    return m, mujoco.MjData(m)


def _random_arm(rng):
    """An arm with off-axis centres of mass and full (products of) inertia: every RNEA term matters."""
    bodies = []
    for k in range(4):
        mass = rng.uniform(0.5, 5.0)
        x, y, z = rng.uniform(0.05, 0.4, 3)                    # a box, turned at random
        box = mass / 12 * np.diag([y * y + z * z, x * x + z * z, x * x + y * y])
        R = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        bodies.append(LinkInertia(mass, rng.uniform(-0.1, 0.2, 3), R @ box @ R.T))
    return redkin.Arm(0.3, (0.3, 0.25, 0.2), inertia=Inertia(tuple(bodies))).with_dynamics(payload=1.0)


@pytest.mark.parametrize("which", ["preset", "random"])
def test_inverse_dynamics_equals_mujoco_on_10k_samples(which):
    rng = np.random.default_rng(11)
    arm = redkin.powercube().with_dynamics(payload=1.0) if which == "preset" else _random_arm(rng)
    m, d = _mj(arm)
    N = 10_000
    q = rng.uniform(-np.pi, np.pi, (N, 4))
    qd = rng.uniform(-3, 3, (N, 4))
    qdd = rng.uniform(-20, 20, (N, 4))
    ours = dynamics.inverse_dynamics(arm, q, qd, qdd)
    ref = np.empty_like(ours)
    for i in range(N):
        d.qpos[:], d.qvel[:], d.qacc[:] = q[i], qd[i], qdd[i]
        mujoco.mj_inverse(m, d)
        ref[i] = d.qfrc_inverse
    scale = np.abs(ref).max(axis=1, keepdims=True)
    assert np.max(np.abs(ours - ref) / scale) < 1e-9


def test_numpy_twin_equals_kernel():
    rng = np.random.default_rng(2)
    arm = _random_arm(rng)
    q, qd, qdd = (np.ascontiguousarray(rng.uniform(-3, 3, (500, 4))) for _ in range(3))
    P = dynamics_model(arm).packed
    for g in (np.array([0.0, 0.0, 9.81]), np.array([1.2, -3.4, 8.9])):      # vertical, and a tilted yaw axis
        a = kernel.rnea_numpy(P, g, q, qd, qdd)
        b = kernel.rnea(P, g, q, qd, qdd)
        assert np.allclose(a, b, rtol=0, atol=1e-12 * np.abs(a).max())


def test_mass_matrix_spd_and_equal_to_mj_fullM():
    rng = np.random.default_rng(3)
    for arm in (redkin.powercube(), _random_arm(rng)):
        m, d = _mj(arm)
        Q = rng.uniform(-np.pi, np.pi, (200, 4))
        M = dynamics.mass_matrix(arm, Q)
        assert np.array_equal(M, np.swapaxes(M, -1, -2))
        assert np.all(np.linalg.eigvalsh(M)[:, 0] > 0)
        for q, Mi in zip(Q, M):
            d.qpos[:] = q
            mujoco.mj_forward(m, d)
            ref = np.zeros((4, 4))
            mujoco.mj_fullM(m, d, ref)
            assert np.allclose(Mi, ref, rtol=0, atol=1e-12 * np.abs(ref).max())


def test_gravity_bias_split_and_joint1_gravity_zero():
    rng = np.random.default_rng(4)
    arm = _random_arm(rng)
    q, qd, qdd = (rng.uniform(-3, 3, (100, 4)) for _ in range(3))
    g = dynamics.gravity_torque(arm, q)
    assert np.abs(g[:, 0]).max() < 1e-12 * np.abs(g).max()        # joint 1's axis is vertical
    tau = dynamics.inverse_dynamics(arm, q, qd, qdd)
    M = dynamics.mass_matrix(arm, q)
    c = dynamics.bias_torque(arm, q, qd)
    assert np.allclose(tau, np.einsum("nij,nj->ni", M, qdd) + c + g, atol=1e-10 * np.abs(tau).max())


def test_gravity_torque_by_hand():
    # links horizontal: q2 holds every link's weight at its centre-of-mass distance from the shoulder
    arm = redkin.powercube()
    m = [b.mass for b in arm.inertia.bodies]
    g = dynamics.gravity_torque(arm, [0.0, 0.0, 0.0, 0.0])
    assert g[1] == pytest.approx(9.81 * (m[1] * 0.15 + m[2] * 0.45 + m[3] * 0.7), rel=1e-12)
    assert g[3] == pytest.approx(9.81 * m[3] * 0.1, rel=1e-12)


def test_energy_functions_match_mujoco():
    rng = np.random.default_rng(5)
    arm = _random_arm(rng)
    m = mujoco.MjModel.from_xml_string(redkin.sim.to_mjcf(arm, limits=False, energy=True))
    d = mujoco.MjData(m)
    for _ in range(20):
        q, qd = rng.uniform(-3, 3, 4), rng.uniform(-2, 2, 4)
        d.qpos[:], d.qvel[:] = q, qd
        mujoco.mj_forward(m, d)
        assert dynamics.potential_energy(arm, q) == pytest.approx(d.energy[0], rel=1e-12, abs=1e-12)
        assert dynamics.kinetic_energy(arm, q, qd) == pytest.approx(d.energy[1], rel=1e-12)


def test_bad_input():
    arm = redkin.powercube()
    with pytest.raises(ValueError, match="q must have shape"):
        dynamics.inverse_dynamics(arm, [0, 0, 0], [0] * 4, [0] * 4)
    with pytest.raises(ValueError, match="qdd contains NaN"):
        dynamics.inverse_dynamics(arm, [0] * 4, [0] * 4, [0, np.nan, 0, 0])
    z = np.zeros(4)                                        # (4,) float64 arrays: the single-sample path checks too
    for bad, name in ((np.array([0.0, np.inf, 0.0, 0.0]), "q"), (np.array([np.nan, 0.0, 0.0, 0.0]), "qd"),
                      (np.array([np.inf, -np.inf, 0.0, 0.0]), "qdd")):
        args = [z, z, z]
        args[("q", "qd", "qdd").index(name)] = bad
        with pytest.raises(ValueError, match=f"{name} contains NaN"):
            dynamics.inverse_dynamics(arm, *args)
    big = np.array([0.0, 1e308, 1e308, 0.0])               # a sum that overflows: the checked path, finite torques
    assert np.isfinite(dynamics.inverse_dynamics(arm, big, z, z)).all()
    assert np.array_equal(z, np.zeros(4))
    with pytest.raises(TypeError):
        dynamics.mass_matrix(arm, ["a", 0, 0, 0])


def test_every_non_finite_input_of_one_sample_raises():
    """The one-sample path checks finiteness on tau (a NaN or infinity in any input element reaches it): every
    element of q, qd, qdd set to NaN, +inf or -inf raises, on an arm of near-point bodies too (a massless
    body is refused by the model)."""
    rng = np.random.default_rng(9)
    point = redkin.Arm(0.3, (0.3, 0.25, 0.2), inertia=Inertia(tuple(LinkInertia(m, (0.1, 0.0, 0.0), 1e-12 * np.eye(3))
                                                                  for m in (1.0, 2.0, 1.5, 1e-9))))
    five = redkin.Arm(0.3, (0.3, 0.25, 0.2, 0.15, 0.1))
    for arm in (redkin.powercube().with_dynamics(payload=1.0), _random_arm(rng), point, five):
        n = arm.n_links + 1
        base = [rng.uniform(-2, 2, n) for _ in range(3)]
        assert np.isfinite(dynamics.inverse_dynamics(arm, *base)).all()
        for which, name in enumerate(("q", "qd", "qdd")):
            for j in range(n):
                for bad in (np.nan, np.inf, -np.inf):
                    args = [a.copy() for a in base]
                    args[which][j] = bad
                    with pytest.raises(ValueError, match=f"{name} contains NaN"):
                        dynamics.inverse_dynamics(arm, *args)
                    with pytest.raises(ValueError, match=f"{name} contains NaN"):
                        dynamics.inverse_dynamics(arm, *args, gravity=False)


def test_one_sample_through_the_entry_point_only_where_it_reads_it_right():
    """One sample runs the kernel's entry point (no dispatcher) after the attribute checks; every input it would
    misread (int64, other strides, byte-swapped, not an ndarray but with ndim and dtype) takes the checked path and
    gives the same torques; sizes that differ raise; tau is a new array each call; the inputs are not modified."""
    rng = np.random.default_rng(4)
    arm = _random_arm(rng)
    q, qd, qdd = rng.uniform(-2, 2, (3, 4))
    ref = dynamics.inverse_dynamics(arm, q, qd, qdd)
    assert np.array_equal(ref, dynamics.inverse_dynamics(arm, q[None], qd[None], qdd[None])[0])   # the batch path

    class Like:                                            # as a pandas Series: ndim and dtype, not an ndarray
        def __init__(self, a):
            self.a, self.ndim, self.dtype = a, a.ndim, a.dtype

        def __array__(self, dtype=None, copy=None):
            return self.a
    wide = np.zeros(8)
    wide[::2] = qd
    qi = np.array([1, 0, -1, 2])
    assert np.array_equal(dynamics.inverse_dynamics(arm, qi, qd, qdd), dynamics.inverse_dynamics(arm, qi * 1.0, qd, qdd))
    for args in ((q[::-1].copy()[::-1], qd, qdd), (q, wide[::2], qdd), (q, qd, qdd.astype(">f8")), (Like(q), qd, qdd),
                 (q, qd, Like(qdd)), (list(q), qd, qdd)):
        before = [np.array(a, dtype=float) for a in args]
        assert np.array_equal(dynamics.inverse_dynamics(arm, *args), ref)
        assert all(np.array_equal(np.asarray(a, dtype=float), b) for a, b in zip(args, before))
    with pytest.raises(ValueError, match="broadcast|shape"):
        dynamics.inverse_dynamics(arm, np.concatenate([q, q]), np.concatenate([qd, qd]), np.concatenate([qdd, qdd]))
    a, b = dynamics.inverse_dynamics(arm, q, qd, qdd), dynamics.inverse_dynamics(arm, q, qd, qdd)
    assert a is not b and not np.shares_memory(a, b)
    P, g = dynamics_model(arm).packed, np.array([0.0, 0.0, 9.81])
    if kernel.rnea_serial is not None:                     # (the NumPy twin writes any layout)
        with pytest.raises(ValueError, match="C-contiguous"):
            kernel.rnea(P, g, q[None], qd[None], qdd[None], np.zeros((1, 8))[:, ::2])
    if kernel.rnea_serial is not None:
        with pytest.raises(ValueError, match="one shape"):
            kernel.rnea(P, g, q[None], qd[None], np.zeros((2, 4)))
    with pytest.raises(ValueError, match="shape"):
        kernel.rnea(P, g, q[None, :3], qd[None, :3], qdd[None, :3])


def test_torque_check():
    arm = redkin.powercube()
    c = dynamics.torque_check(arm, [[0.0, 371.0, 0.0, 0.0], [np.nan] * 4])
    assert not c.ok and c.violated[0, 1] and not c.violated[1].any() and np.isnan(c.ratio[1])


def pinocchio_model(arm):
    """The arm as a Pinocchio model built joint by joint from the same parameters (an independent RNEA)."""
    pin = pytest.importorskip("pinocchio")
    from redkin.dynamics.model import merged_bodies
    model = pin.Model()
    origins = [(0.0, 0.0, 0.0), (0.0, 0.0, arm.base_height)] + [(v, 0.0, 0.0) for v in arm.links[:-1]]
    parent = 0
    for k, ((m, c, I), p) in enumerate(zip(merged_bodies(arm), origins)):
        jm = pin.JointModelRZ() if k == 0 else pin.JointModelRevoluteUnaligned(np.array([0.0, -1.0, 0.0]))
        parent = model.addJoint(parent, jm, pin.SE3(np.eye(3), np.array(p, dtype=float)), f"q{k + 1}")
        model.appendBodyToJoint(parent, pin.Inertia(m, np.array(c), I), pin.SE3.Identity())
    return pin, model


def test_inverse_dynamics_equals_pinocchio():
    rng = np.random.default_rng(12)
    arm = _random_arm(rng)
    pin, model = pinocchio_model(arm)
    data = model.createData()
    q, qd, qdd = (rng.uniform(-3, 3, (2000, 4)) for _ in range(3))
    ours = dynamics.inverse_dynamics(arm, q, qd, qdd)
    ref = np.array([pin.rnea(model, data, q[i], qd[i], qdd[i]) for i in range(q.shape[0])])
    assert np.max(np.abs(ours - ref) / np.abs(ref).max(axis=1, keepdims=True)) < 1e-9
    M = np.array(pin.crba(model, data, q[0]))
    M = np.triu(M) + np.triu(M, 1).T
    assert np.allclose(dynamics.mass_matrix(arm, q[0]), M, rtol=0, atol=1e-12 * np.abs(M).max())


@dataclass(frozen=True)
class _ChainArm:
    """A yaw + n-link arm with only the public attributes dynamics and to_mjcf read (ArmModel has 3 links)."""

    base_height: float
    links: tuple
    inertia: object
    torque_limits: tuple
    limits: tuple
    name: str = "chain"
    lateral_offset: float = 0.0
    base_transform: object = None
    radial_offset: float = 0.0


@pytest.mark.parametrize("n", [1, 2, 5])
def test_any_number_of_links_equals_mujoco(n):
    from redkin.models.inertia import estimate
    rng = np.random.default_rng(n)
    links = tuple(rng.uniform(0.1, 0.4, n).tolist())
    arm = _ChainArm(0.3, links, estimate(0.3, links), (100.0,) * (n + 1), ((-np.pi, np.pi),) * (n + 1))
    m, d = _mj(arm)
    q, qd, qdd = (rng.uniform(-3, 3, (300, n + 1)) for _ in range(3))
    ours = dynamics.inverse_dynamics(arm, q, qd, qdd)
    for i in range(q.shape[0]):
        d.qpos[:], d.qvel[:], d.qacc[:] = q[i], qd[i], qdd[i]
        mujoco.mj_inverse(m, d)
        assert np.allclose(ours[i], d.qfrc_inverse, rtol=0, atol=1e-10 * np.abs(d.qfrc_inverse).max())
