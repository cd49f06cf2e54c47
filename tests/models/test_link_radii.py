"""ArmModel.link_radii (issue 10): cited default, configurable, compared by value, checked, kept in files."""
import pickle

import pytest

import redkin
from redkin.models import ArmModel
from redkin.models.arm import POWERCUBE_LINK_RADII
from redkin.planning import serial


def test_default_and_value_semantics():
    arm = redkin.powercube()
    assert arm.link_radii == POWERCUBE_LINK_RADII == (0.045, 0.055, 0.045, 0.035)
    other = redkin.Arm(0.3, (0.3, 0.3, 0.2), link_radii=(0.05, 0.06, 0.05, 0.04))
    assert other != redkin.Arm(0.3, (0.3, 0.3, 0.2))
    assert other == redkin.Arm(0.3, (0.3, 0.3, 0.2), link_radii=[0.05, 0.06, 0.05, 0.04])
    assert pickle.loads(pickle.dumps(other)) == other
    assert serial.decode_arm(serial.encode_arm(other)) == ArmModel(0.3, (0.3, 0.3, 0.2), link_radii=other.link_radii)
    assert arm.with_limits(name="x").link_radii == arm.link_radii
    with pytest.raises(AttributeError):
        arm.link_radii = (0, 0, 0, 0)


@pytest.mark.parametrize("bad", [(0.1, 0.1, 0.1), (-0.1, 0.1, 0.1, 0.1), (float("nan"), 0, 0, 0)])
def test_bad_radii(bad):
    with pytest.raises(ValueError, match="link_radii"):
        ArmModel(0.3, (0.3, 0.3, 0.2), link_radii=bad)
    with pytest.raises(TypeError):
        ArmModel(0.3, (0.3, 0.3, 0.2), link_radii="0.1")
