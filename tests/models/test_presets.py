"""The PowerCube presets (redkin.models.presets): the paper's limits and SCHUNK's LWA URDF limits.

Table 2's lengths are checked in tests/paper/test_figures_numbers.py.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import redkin
from redkin import Arm, ArmModel
from redkin.models import presets

PI = math.pi


def test_paper_preset_is_unlimited():
    arm = redkin.powercube()
    np.testing.assert_array_equal(arm.limits, [[-PI, PI]] * 4)
    assert arm.name == "powercube-paper" and redkin.powercube("paper") == arm
    assert arm.default_hints == (0.0, 0.0)


def test_powercube_lwa_limits():
    """The numbers of SCHUNK's LWA URDF (lwa.urdf.xacro): +-3.1415 rad on the yaw joint, +-1.97 rad
    on the pitch joints, 2.0 rad/s on every joint (docs/errata.md E9)."""
    arm = redkin.powercube("lwa")
    np.testing.assert_array_equal(arm.limits, [[-3.1415, 3.1415], [-1.97, 1.97], [-1.97, 1.97], [-1.97, 1.97]])
    assert arm.links == (0.30, 0.30, 0.20) and arm.base_height == 0.30
    assert arm.name == "powercube-lwa"
    assert redkin.models.LWA_PITCH_LIMIT == 1.97 and redkin.models.LWA_ROLL_LIMIT == 3.1415
    assert redkin.models.LWA_SPEED_LIMIT == 2.0


@pytest.mark.parametrize("limits", ["paper", "lwa"])
def test_both_presets_carry_the_urdf_speed_limit(limits):
    """E9: no torque model; both presets bound the joint speed at the URDF's 2.0 rad/s instead."""
    np.testing.assert_array_equal(redkin.powercube(limits).speed_limits, [2.0] * 4)


@pytest.mark.parametrize("limits", ["paper", "lwa"])
def test_preset_class(limits):
    assert type(redkin.powercube(limits)) is Arm
    assert type(redkin.models.powercube(limits)) is ArmModel
    assert type(presets.powercube(limits, cls=Arm)) is Arm
    assert redkin.models.powercube(limits).limits.tolist() == [list(v) for v in presets.PRESET_LIMITS[limits]]


@pytest.mark.parametrize("name", ["", "LWA", "urdf", None, 1])
def test_powercube_bad_preset_raises(name):
    with pytest.raises(ValueError):
        redkin.powercube(name)
    with pytest.raises(ValueError):
        redkin.models.powercube(name)
