"""The paper's tables, figures and stated numbers: Table 2, Fig. 11 (E11), Figs. 12-13 (§3).

Figs. 5 and 11-13 draw the posture (base, elbow) = (+1, -1) (docs/architecture.md); the
claims of §3 are checked on it, against the core's IK sampled densely.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import redkin
from redkin.redundancy import joint_ranges, redundant_range
from conftest import ik_at

#: Fig. 11's end points D1 (45, 35) and D2 (50, 50) cm, read as (horizontal, z in the base frame) (E11).
D1, D2 = (0.45, 0.0, 0.35), (0.50, 0.0, 0.50)
#: The posture of Figs. 5 and 11-13, as an index into BRANCHES.
PAPER_BRANCH = redkin.BRANCHES.index((+1, -1))


def test_powercube_is_table_2_in_metres():
    """Table 2: l1 = l2 = l3 = 30 cm, l4 = 20 cm."""
    arm = redkin.powercube()
    assert arm.base_height == 0.30
    assert arm.links == (0.30, 0.30, 0.20)
    assert arm.reach == pytest.approx(0.80)
    assert redkin.powercube("lwa").links == arm.links and redkin.powercube("lwa").base_height == 0.30
    np.testing.assert_allclose(arm.position(np.zeros(4)), [0.80, 0.0, 0.30], atol=1e-15)   # stretched along x


def test_fig11_points_reachable_in_base_frame_reading():
    """E11: D1 (45, 35) and D2 (50, 50) cm as (horizontal, z in the base frame incl. l1): every
    eps of the stated ranges has a solution (100%). Read as heights above the shoulder A, D1 has
    one for 19% of [-75, -45] deg and D2 for 0% of [-75, -60] deg."""
    arm = redkin.powercube()
    for (h, v), (lo, hi), above_a in (((0.45, 0.35), (-75, -45), 0.19), ((0.50, 0.50), (-75, -60), 0.0)):
        eps = np.radians(np.linspace(lo, hi, 31))
        base = arm.ik_all(np.broadcast_to([h, 0.0, v], (31, 3)), eps).ok[:, :2].any(-1)
        assert base.all()
        shifted = arm.ik_all(np.broadcast_to([h, 0.0, v + arm.base_height], (31, 3)), eps).ok[:, :2].any(-1)
        assert round(shifted.mean(), 2) == above_a


@pytest.mark.parametrize("p, eps_range", [(D1, (-75, -45)), (D2, (-75, -60))])
def test_fig11_redundant_space_covers_the_stated_ranges(p, eps_range):
    """Fig. 11: on the paper's posture the stated free motion range lies inside the exact
    feasible set of eps, and a sampled self-motion over it keeps the end point."""
    arm = redkin.powercube()
    rr = redundant_range(arm, p)
    eps = np.radians(np.linspace(*eps_range, 301))
    assert rr.contains(eps)[:, PAPER_BRANCH].all()
    sol = ik_at(arm, p, eps)
    q = sol.q[:, PAPER_BRANCH]
    assert sol.ok[:, PAPER_BRANCH].all()
    np.testing.assert_allclose(arm.position(q), np.broadcast_to(p, q.shape[:-1] + (3,)), atol=1e-12)
    np.testing.assert_allclose(q[:, 1:].sum(-1), eps, atol=1e-12)       # eps = q2 + q3 + q4 (eq. 33)


def sampled_ranges(arm, p, eps_range, n=20_001):
    """(lo, hi) of q2..q4 on the paper's posture over eps_range (deg), by dense sampling of the IK."""
    sol = ik_at(arm, p, np.radians(np.linspace(*eps_range, n)))
    ok = sol.ok[:, PAPER_BRANCH]
    assert ok.all()
    q = sol.q[ok, PAPER_BRANCH, 1:]
    return q.min(0), q.max(0)


def test_figs_12_13_joint_ranges_depend_on_end_point_and_eps_range():
    """§3 on Figs. 12-13: (a) the same eps range at D1 and at D2 gives very different ranges of
    the other joints; (b) at a fixed end point, eps ranges of the same length but other start
    and end values give other joint ranges; (c) a narrower eps range gives narrower ranges.
    Each range is the exact one of ``joint_ranges``, itself checked against dense sampling."""
    arm = redkin.powercube()
    R = {}
    for p, name in ((D1, "D1"), (D2, "D2")):
        for er in ((-75, -45), (-75, -60), (-60, -45)):
            jr = joint_ranges(arm, p, np.radians(er))
            lo, hi = jr.lo[PAPER_BRANCH, 1:], jr.hi[PAPER_BRANCH, 1:]
            slo, shi = sampled_ranges(arm, p, er)
            np.testing.assert_allclose(lo, slo, atol=1e-3)
            np.testing.assert_allclose(hi, shi, atol=1e-3)
            R[name, er] = lo, hi
    span = {k: hi - lo for k, (lo, hi) in R.items()}
    centre = {k: 0.5 * (hi + lo) for k, (lo, hi) in R.items()}
    deg5 = math.radians(5)
    # (a) the end point: D1 vs D2 over the same 30 deg of eps
    assert np.abs(span["D1", (-75, -45)] - span["D2", (-75, -45)]).max() > deg5
    # (b) the start and end values: two 15 deg ranges at the same point
    for name in ("D1", "D2"):
        assert np.abs(centre[name, (-75, -60)] - centre[name, (-60, -45)]).max() > deg5
    # (c) the size: [-75, -60] is inside [-75, -45]
    for name in ("D1", "D2"):
        assert np.all(span[name, (-75, -60)] < span[name, (-75, -45)])
