"""The Arm value and the PowerCube presets (paper Table 2; SCHUNK LWA URDF limits)."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import redkin
from redkin import Arm, powercube

PI = math.pi


def test_powercube_is_table_2_in_metres():
    arm = powercube()
    # Table 2: l1 = l2 = l3 = 30 cm, l4 = 20 cm
    assert arm.base_height == 0.30
    assert arm.links == (0.30, 0.30, 0.20)
    assert arm.reach == pytest.approx(0.80)
    np.testing.assert_array_equal(arm.limits, [[-PI, PI]] * 4)
    np.testing.assert_array_equal(arm.speed_limits, [2.0] * 4)
    assert arm.name == "powercube-paper"
    assert powercube("paper").links == arm.links


def test_powercube_lwa_limits():
    arm = powercube("lwa")
    np.testing.assert_array_equal(arm.limits, [[-3.1415, 3.1415], [-1.97, 1.97], [-1.97, 1.97], [-1.97, 1.97]])
    np.testing.assert_array_equal(arm.speed_limits, [2.0] * 4)
    assert arm.links == (0.30, 0.30, 0.20) and arm.base_height == 0.30
    assert arm.name == "powercube-lwa"
    assert redkin.models.LWA_PITCH_LIMIT == 1.97 and redkin.models.LWA_ROLL_LIMIT == 3.1415
    assert redkin.models.LWA_SPEED_LIMIT == 2.0


@pytest.mark.parametrize("name", ["", "LWA", "urdf", None, 1])
def test_powercube_bad_preset_raises(name):
    with pytest.raises(ValueError):
        powercube(name)


def test_arm_defaults():
    arm = Arm(0.1, (0.2, 0.3, 0.4))
    np.testing.assert_array_equal(arm.limits, [[-PI, PI]] * 4)
    assert np.all(np.isinf(arm.speed_limits))
    assert arm.links == (0.2, 0.3, 0.4) and all(type(v) is float for v in arm.links)
    assert arm.reach == pytest.approx(0.9)
    assert Arm(0, [1, 2, 3]).base_height == 0.0          # ints and lists are converted


@pytest.mark.parametrize("links", [(0.3, 0.3), (0.3, 0.3, 0.2, 0.1), (0.3, 0.0, 0.2), (-0.3, 0.3, 0.2),
                                   (0.3, np.nan, 0.2), (0.3, 0.3, np.inf)])
def test_bad_links_raise(links):
    with pytest.raises(ValueError):
        Arm(0.3, links)


@pytest.mark.parametrize("h", [np.nan, np.inf, -np.inf])
def test_bad_base_height_raises(h):
    with pytest.raises(ValueError):
        Arm(h, (0.3, 0.3, 0.2))


@pytest.mark.parametrize("limits", [
    [(-1, 1)] * 3,                          # 3 joints
    [(-1, 1, 0)] * 4,                       # triples
    [(-1, 1)] * 3 + [(1, -1)],              # lo > hi
    [(-1, 1)] * 3 + [(np.nan, 1)],          # NaN
    [(-1, 1)] * 3 + [(-np.inf, np.inf)],    # unbounded
    [(-1, 1)] * 3 + [(-7.0, 7.0)],          # wider than 4 pi
])
def test_bad_limits_raise(limits):
    with pytest.raises(ValueError):
        Arm(0.3, (0.3, 0.3, 0.2), limits=limits)


def test_limits_edge_values_accepted():
    Arm(0.3, (0.3, 0.3, 0.2), limits=[(0.5, 0.5)] * 4)                  # lo == hi
    Arm(0.3, (0.3, 0.3, 0.2), limits=[(-2 * PI, 2 * PI)] * 4)           # exactly 4 pi wide


@pytest.mark.parametrize("speed", [[1.0] * 3, [1.0, 1.0, 1.0, 0.0], [1.0, -1.0, 1.0, 1.0],
                                   [1.0, np.nan, 1.0, 1.0], 2.0])
def test_bad_speed_limits_raise(speed):
    with pytest.raises(ValueError):
        Arm(0.3, (0.3, 0.3, 0.2), speed_limits=speed)


def test_arm_is_immutable():
    arm = powercube()
    with pytest.raises(dataclasses.FrozenInstanceError):
        arm.base_height = 1.0
    with pytest.raises(ValueError):
        arm.limits[0, 0] = 0.0
    with pytest.raises(ValueError):
        arm.speed_limits[0] = 0.0


def test_with_limits_copies():
    arm = powercube()
    lim = [(-1, 1)] * 4
    a = arm.with_limits(lim)
    np.testing.assert_array_equal(a.limits, lim)
    np.testing.assert_array_equal(a.speed_limits, arm.speed_limits)
    assert a.links == arm.links and a.name == arm.name + "*"
    assert arm.with_limits(lim, name="tight").name == "tight"
    np.testing.assert_array_equal(arm.limits, [[-PI, PI]] * 4)            # original unchanged
    b = arm.with_limits(speed_limits=[1, 2, 3, 4])
    np.testing.assert_array_equal(b.speed_limits, [1, 2, 3, 4])
    np.testing.assert_array_equal(b.limits, arm.limits)
    with pytest.raises(ValueError):
        arm.with_limits([(1, -1)] * 4)


def test_repr_is_informative():
    r = repr(powercube("lwa"))
    for piece in ("powercube-lwa", "l1=0.3 m", "links=(0.3, 0.3, 0.2) m", "[-3.142, 3.142]", "[-1.97, 1.97]",
                  "speed_limits=[2, 2, 2, 2] rad/s"):
        assert piece in r, (piece, r)
    assert "inf" in repr(Arm(0.1, (0.2, 0.3, 0.4), name="x")) and "'x'" in repr(Arm(0.1, (0.2, 0.3, 0.4), name="x"))


def test_methods_delegate_to_modules():
    arm = powercube()
    q = np.array([0.2, 0.3, -0.5, 0.9])
    np.testing.assert_array_equal(arm.position(q), redkin.kinematics.forward.position(arm, q))
    np.testing.assert_array_equal(arm.fk(q), redkin.kinematics.forward.fk(arm, q))
    np.testing.assert_array_equal(arm.jacobian(q), redkin.kinematics.forward.jacobian(arm, q))
    np.testing.assert_array_equal(arm.manipulability(q), redkin.kinematics.forward.manipulability(arm, q))
    np.testing.assert_array_equal(arm.null_space(q), redkin.kinematics.forward.null_space(arm, q))
    np.testing.assert_array_equal(arm.joint_positions(q), redkin.kinematics.forward.joint_positions(arm, q))
    p = arm.position(q)
    np.testing.assert_array_equal(arm.ik_all(p, 0.7).q, redkin.kinematics.inverse.ik_all(arm, p, 0.7).q)
    np.testing.assert_array_equal(arm.ik(p, 0.7, -1, 1).q, redkin.kinematics.inverse.ik(arm, p, 0.7, -1, 1).q)


def test_chain_matches_dh_table():
    arm = Arm(0.11, (0.7, 0.05, 0.33))
    rows = arm.chain().rows
    assert [(r.a, r.alpha, r.d, r.joint) for r in rows] == arm.dh_table()
    assert arm.chain().n_joints == 4
