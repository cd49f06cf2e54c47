"""Inertial parameters and torque limits on the arm model: value semantics, defaults, bad input."""
from __future__ import annotations

import pickle

import numpy as np
import pytest

import redkin
from redkin.models import ArmModel, Inertia, LinkInertia
from redkin.models.inertia import LWA_EFFORTS, POWERCUBE_MASSES


def test_preset_defaults_are_the_cited_numbers():
    arm = redkin.powercube()
    assert arm.torque_limits.tolist() == [370.0, 370.0, 176.0, 20.1]
    assert [LWA_EFFORTS[i] for i in (0, 1, 3, 5)] == arm.torque_limits.tolist()
    assert [b.mass for b in arm.inertia.bodies] == pytest.approx([5.9907, 9.949607, 5.983091, 3.178054])
    assert sum(POWERCUBE_MASSES) == pytest.approx(5.9907 + 5.734939 + 4.214668 + 3.669819 + 2.313272 + 2.057856
                                                  + 1.120198)


def test_value_semantics():
    a, b = redkin.powercube(), redkin.powercube()
    assert a == b and hash(a) == hash(b)
    c = a.with_dynamics(payload=1.0)
    assert c != a and c.inertia.payload.mass == 1.0 and c.name == a.name + "*"
    assert pickle.loads(pickle.dumps(c)) == c
    d = a.with_dynamics(torque_limits=[1, 2, 3, 4])
    assert d.torque_limits.tolist() == [1, 2, 3, 4] and not d.torque_limits.flags.writeable
    assert a.with_limits(speed_limits=[1] * 4).inertia == a.inertia


def test_trajectory_json_keeps_the_dynamics():
    arm = redkin.powercube().with_dynamics(payload=0.5, torque_limits=[10, 20, 30, 40])
    tr = arm.track(redkin.paths.eq43(), 0.1, "constant", eps=-0.5)
    back = redkin.Trajectory.from_json(tr.to_json(), arm)
    assert back == tr and back.arm.inertia.payload.mass == 0.5


@pytest.mark.parametrize("kwargs, match", [
    (dict(mass=0.0), "mass must be > 0"),
    (dict(mass=-1.0), "mass must be > 0"),
    (dict(mass=1.0, inertia=np.diag([1.0, 1.0, -1.0])), "positive definite"),
    (dict(mass=1.0, inertia=np.diag([1.0, 1.0, 3.0])), "triangle inequality"),
    (dict(mass=1.0, inertia=[[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]), "symmetric"),
    (dict(mass=1.0, com=(0, 0)), "com must be 3"),
])
def test_bad_link_inertia(kwargs, match):
    kwargs.setdefault("inertia", np.eye(3))
    with pytest.raises(ValueError, match=match):
        LinkInertia(**kwargs)


def test_bad_arm_dynamics():
    body = LinkInertia(1.0, (0, 0, 0), np.eye(3) * 0.01)
    with pytest.raises(ValueError, match="inertia must have 4 bodies"):
        ArmModel(0.3, (0.3, 0.3, 0.2), inertia=Inertia((body, body)))
    with pytest.raises(ValueError, match="torque_limits must be 4 positive"):
        ArmModel(0.3, (0.3, 0.3, 0.2), torque_limits=[1, 2, 0, 4])
    with pytest.raises(TypeError, match="inertia must be"):
        ArmModel(0.3, (0.3, 0.3, 0.2), inertia="heavy")
    with pytest.raises(ValueError, match="payload mass"):
        redkin.powercube().with_dynamics(payload=-1.0)
