"""Eq. (47)'s torque bound: track(..., torque_limits=True)."""
from __future__ import annotations

import numpy as np
import pytest

import redkin
from redkin import paths


def test_scaled_down_limits_eq44_within_limits_or_says_where():
    arm = redkin.powercube()
    tr = arm.track(paths.eq44(), 0.02, "manipulability")
    peak = np.nanmax(np.abs(tr.tau), axis=0)
    weak = arm.with_dynamics(torque_limits=peak * [2.0, 0.85, 2.0, 2.0])   # q2 now exceeds its limit
    plain = weak.track(paths.eq44(), 0.02, "manipulability")
    assert not plain.report()["torque"]["ok"]
    bounded = weak.track(paths.eq44(), 0.02, "manipulability", torque_limits=True)
    info = bounded.params["torque_limits"]
    assert bounded.valid.all()
    assert info["ok"] == bounded.report()["torque"]["ok"]
    assert info["ok"] and np.nanmax(np.abs(bounded.tau[:, 1])) <= weak.torque_limits[1]


def test_impossible_limits_say_where():
    arm = redkin.powercube()
    # 1 N m on q2: only slivers of eps (the links' centre of mass above the shoulder) hold the arm
    weak = arm.with_dynamics(torque_limits=[370, 1.0, 176, 20.1])
    tr = weak.track(paths.eq44(), 0.05, "manipulability", torque_limits=True)
    info = tr.params["torque_limits"]
    assert not info["ok"] and info["violating_samples"] > 0
    spans = tr.report()["torque"]["exceeded"]
    assert spans and all(s["joint"] == "q2" and s["peak"] > 1.0 for s in spans)
    assert "torque limit exceeded: q2" in tr.summary()


def test_torque_bound_with_an_avoidance_policy_is_refused():
    import redkin
    from redkin import paths
    scene = redkin.Scene([redkin.Sphere(center=(0.0, 0.3, 0.2), radius=0.06)])
    with pytest.raises(ValueError, match="torque_limits=True cannot be combined with policy 'clearance'"):
        redkin.powercube().track(paths.eq43(), 0.05, "clearance", obstacles=scene, torque_limits=True)
