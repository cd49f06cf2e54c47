"""Tracking on an arm with a lateral offset and a base transform (issue 20): planning needs nothing beyond the IK and
FK; the tracked configurations put the end point on the path in the reference FK of tests/offset_arms.py."""
from __future__ import annotations

import numpy as np
import pytest

from redkin import Arm, paths
from offset_arms import T_FLAT, ref_position


@pytest.mark.parametrize("policy", ["manipulability", "limits"])
def test_a_tracked_line_lies_on_the_path(policy):
    arm = Arm(0.3, (0.3, 0.3, 0.2), limits=[(-2.9, 2.9), (-1.9, 2.1), (-2.5, 2.5), (-2.0, 2.0)],
              lateral_offset=0.03, base_transform=T_FLAT)
    q_now = np.array([0.3, 1.2, -1.5, -0.5])
    p0 = arm.position(q_now)
    line = paths.line(p0, p0 + [-0.05, 0.1, 0.05], profile="quintic", max_speed=0.1, max_accel=0.3)
    tr = arm.track(line, dt=0.01, start=q_now, policy=policy)
    assert np.all(tr.valid)
    np.testing.assert_allclose(tr.q[0], q_now, atol=1e-12)
    np.testing.assert_allclose(ref_position(arm, tr.q), tr.p, atol=1e-9)
