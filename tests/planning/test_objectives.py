"""Objectives (what is maximised over eps) and the per-sample optimum best_eps, against hand derivations."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import redkin
from redkin import paths
from redkin.kinematics import forward, inverse
from redkin.planning import objectives
from redkin.planning.objectives import (OBJECTIVES, LimitMargin, Manipulability, best_eps, margins, min_margin,
                                        objective_from)

PI = math.pi


def test_margins_by_hand():
    lwa = redkin.powercube("lwa")                              # q1 +-3.1415, q2..q4 +-1.97
    q = np.array([[0.0, 0.985, -1.97, 2.0], [3.0, -1.0, 0.0, 1.97]])
    span = 2 * 1.97
    expect = [[(3.1415 - 0.0) / 6.283, (1.97 - 0.985) / span, 0.0, (1.97 - 2.0) / span],
              [(3.1415 - 3.0) / 6.283, (1.97 - 1.0) / span, 0.5, 0.0]]
    np.testing.assert_allclose(margins(lwa, q), expect, atol=1e-15)
    before = q.copy()
    assert margins(lwa, q[None]).shape == (1, 2, 4) and np.array_equal(q, before)


def test_unlimited_joints_have_no_margin():
    m = margins(redkin.powercube(), [0.3, 0.2, 0.1, 0.0])      # [-pi, pi]: a full turn, no limit
    assert np.all(np.isnan(m))
    lim = [(-PI, PI), (-1.0, 1.0), (-PI, PI), (0.0, 0.5)]
    np.testing.assert_allclose(margins(redkin.powercube(), [0.3, 0.2, 0.1, 0.1], lim), [np.nan, 0.4, np.nan, 0.2],
                               atol=1e-15)


def test_min_margin_ignores_unlimited_joints():
    m = np.array([[np.nan, 0.2, 0.1, np.nan], [np.nan] * 4, [0.3, -0.1, np.nan, 0.0]])
    np.testing.assert_array_equal(min_margin(m), [0.1, np.nan, -0.1])
    np.testing.assert_array_equal(min_margin(m, none=0.5), [0.1, 0.5, -0.1])


def _numeric_manipulability(arm, q, h=1e-6):
    """sqrt(det(J J^T)) with J by central differences of the forward position (eq. 45)."""
    J = np.stack([(forward.position(arm, q + h * e) - forward.position(arm, q - h * e)) / (2 * h)
                  for e in np.eye(4)], axis=-1)
    return np.sqrt(np.linalg.det(J @ np.swapaxes(J, -1, -2)))


def test_manipulability_objective_is_eq45(rng):
    arm = redkin.powercube()
    q = rng.uniform(-PI, PI, (50, 4))
    np.testing.assert_allclose(Manipulability()(arm, q), _numeric_manipulability(arm, q), rtol=1e-6, atol=1e-12)


def test_limit_margin_objective_by_hand():
    arm = redkin.powercube().with_limits([(-PI, PI)] + [(-2.2, 2.2)] * 3)
    q = np.array([0.5, 1.0, 0.3, -2.0])
    # q1 is left out (eps does not move it); q2..q4: (2.2 - 1.0)/4.4, (2.2 - 0.3)/4.4, (-2.0 + 2.2)/4.4
    assert LimitMargin()(arm, q) == pytest.approx(0.2 / 4.4)
    # elbow +1 also bounds q3 to [0, pi] ∩ [-2.2, 2.2] = [0, 2.2]: q3's margin is 0.3 / 2.2
    assert LimitMargin(elbow=1)(arm, [0.5, 0.1, 0.3, 0.0]) == pytest.approx(0.3 / 2.2)
    assert LimitMargin(elbow=-1)(arm, [0.5, 0.1, -0.3, 0.0]) == pytest.approx(0.3 / 2.2)
    assert LimitMargin()(redkin.powercube(), q) == 0.5                        # no limited pitch joint
    assert LimitMargin(elbow=1)(redkin.powercube(), [0, 0, 1.0, 0]) == pytest.approx(1.0 / PI)


def test_objectives_are_values_and_have_names():
    assert OBJECTIVES == {"manipulability": Manipulability, "limits": LimitMargin, "limit-margin": LimitMargin}
    assert LimitMargin(elbow=1) == LimitMargin(elbow=1) != LimitMargin()
    assert hash(Manipulability()) == hash(Manipulability())
    with pytest.raises(dataclasses.FrozenInstanceError):
        LimitMargin().elbow = 1
    assert objective_from("limits") == LimitMargin() and objective_from(Manipulability()) == Manipulability()
    with pytest.raises(ValueError, match="objective must be"):
        objective_from("speed")
    with pytest.raises(ValueError, match="elbow"):
        LimitMargin(elbow=0)


def test_best_eps_is_the_global_optimum_at_a_sample():
    arm = redkin.powercube().with_limits([(-PI, PI)] + [(-2.2, 2.2)] * 3)
    P = paths.eq44()(np.array([0.0, 0.8, 1.7, 2.9]))
    before = P.copy()
    e, v = best_eps(arm, P, (1, 1), "manipulability")
    fine = np.radians(np.arange(-180, 180, 0.01))
    sol = inverse.ik(arm, P[:, None, :], fine[None, :], 1, 1)
    brute = np.where(sol.ok, _numeric_manipulability(arm, np.nan_to_num(sol.q)), -np.inf).max(axis=1)
    # at least the scan's best; above it by no more than the slope times the scan's 0.01 deg (the
    # optimum may sit on a joint limit, where the scan's nearest value is up to 1.7e-4 rad inside)
    assert np.all(v >= brute - 1e-9) and np.all(v <= brute + 1e-5)
    np.testing.assert_allclose(v, _numeric_manipulability(arm, arm.ik(P, e).q), rtol=1e-6)
    assert np.all((e > -PI) & (e <= PI)) and np.array_equal(P, before)


def test_best_eps_takes_an_objective_object_or_its_name():
    arm = redkin.powercube().with_limits([(-PI, PI)] + [(-2.2, 2.2)] * 3)
    P = paths.eq43()(np.linspace(0, 3, 7))
    for name, cls in OBJECTIVES.items():
        a, b = best_eps(arm, P, objective=name), best_eps(arm, P, objective=cls())
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    e, v = best_eps(arm, P, objective="limits")
    np.testing.assert_allclose(v, LimitMargin()(arm, arm.ik(P, e).q), atol=1e-12)


def test_best_eps_where_the_set_is_empty():
    e, v = best_eps(redkin.powercube(), [[2.0, 0.0, 0.3], [0.4, 0.0, 0.3]])     # the first is out of reach
    assert np.isnan(e[0]) and v[0] == -np.inf and np.isfinite(e[1])


@pytest.mark.parametrize("kw, match", [(dict(objective="speed"), "objective"), (dict(grid_step=0.7), "grid_step"),
                                       (dict(branch=(1, 0)), "branch")])
def test_best_eps_bad_input(kw, match):
    with pytest.raises(ValueError, match=match):
        best_eps(redkin.powercube(), [[0.4, 0.0, 0.3]], **kw)


def test_full_turn_is_the_continuous_joint_threshold():
    assert objectives.FULL_TURN == pytest.approx(2 * PI, abs=1e-8) and objectives.FULL_TURN < 2 * PI
