"""redkin.report.checks: the FK -> IK round trip and the Jacobian check the report shows."""
import numpy as np
import pytest

import redkin
from redkin.kinematics import forward
from redkin.report.checks import jacobian_check, roundtrip_stats


@pytest.mark.parametrize("limits", ["paper", "lwa"])
def test_roundtrip_recovers_every_configuration(limits):
    s = roundtrip_stats(redkin.powercube(limits), n=5000, seed=3)
    assert set(s) == {"n", "recovered", "valid_per_target", "pos_max", "pos_median", "eps_max", "seconds"}
    assert s["n"] == 5000 and s["recovered"] == 1.0
    assert s["pos_max"] <= 1e-12 and s["pos_median"] <= s["pos_max"] and s["eps_max"] <= 1e-12
    assert 1.0 <= s["valid_per_target"] <= 4.0 and s["seconds"] > 0


def test_roundtrip_counts_the_branches_the_limits_allow():
    """With no limits every branch is valid except where the base branch flips q1 past +-pi: about 3.5 of 4."""
    free = roundtrip_stats(redkin.powercube(), n=5000)["valid_per_target"]
    lwa = roundtrip_stats(redkin.powercube("lwa"), n=5000)["valid_per_target"]
    assert lwa < free <= 4.0


def test_roundtrip_is_reproducible_and_seeded():
    a = redkin.powercube()
    assert roundtrip_stats(a, n=300, seed=1)["pos_max"] == roundtrip_stats(a, n=300, seed=1)["pos_max"]


def test_jacobian_check_is_small_and_can_fail(monkeypatch):
    arm = redkin.powercube()
    assert jacobian_check(arm, n=200) < 1e-8
    real = forward.jacobian
    monkeypatch.setattr(forward, "jacobian", lambda a, q: real(a, q) * 1.01)     # a 1 % error is seen
    assert jacobian_check(arm, n=200) > 1e-3


@pytest.mark.parametrize("n", [0, -1, 2.5, True])
def test_bad_sizes_are_value_errors(n):
    with pytest.raises(ValueError):
        roundtrip_stats(redkin.powercube(), n=n)
    with pytest.raises(ValueError):
        jacobian_check(redkin.powercube(), n=n)


def test_arm_not_modified():
    arm = redkin.powercube("lwa")
    limits = arm.limits.copy()
    roundtrip_stats(arm, n=100)
    np.testing.assert_array_equal(arm.limits, limits)
