"""best_eps of one target on every branch (issue 9): against a scan of eps, ties between mirror poses,
the objective as a name, an object or a function; Arm.best_eps and redkin.best_eps."""
from __future__ import annotations

import math

import numpy as np
import pytest

import redkin
from redkin.planning import BestEps, best_eps
from redkin.planning.objectives import LimitMargin, Manipulability

PI = math.pi


def scan(arm, p, branch, f, n=72_000, eps_range=None):
    """The best of f over n eps samples of one branch (0.005 deg apart)."""
    e = -PI + 2 * PI * np.arange(n) / n
    if eps_range is not None:
        e = e[np.mod(e - eps_range[0], 2 * PI) <= eps_range[1] - eps_range[0]]
    s = arm.ik(np.broadcast_to(p, (e.size, 3)), e, base=branch[0], elbow=branch[1])
    v = np.where(s.ok, f(arm, np.where(s.ok[:, None], s.q, 0.0)), -np.inf)
    return float(v.max()) if v.size else -np.inf


@pytest.mark.parametrize("arm_name", ["paper", "lwa"])
@pytest.mark.parametrize("p", [[0.1, 0.15, 0.4], [0.45, 0.0, 0.35], [-0.2, 0.3, 0.1]])
def test_every_branch_is_at_least_the_best_of_a_fine_scan(arm_name, p):
    arm = redkin.powercube(arm_name)
    r = best_eps(arm, p)
    for k, b in enumerate(redkin.BRANCHES):
        ref = scan(arm, p, b, lambda a, q: a.manipulability(q))
        if not np.isfinite(ref):
            assert np.isnan(r.eps[k]) and r.value[k] == -np.inf
            continue
        assert r.value[k] >= ref - 1e-9 and r.value[k] <= ref + 1e-6
        np.testing.assert_allclose(arm.position(r.q[k]), p, atol=1e-9)
        assert float(arm.manipulability(r.q[k])) == pytest.approx(r.value[k], rel=1e-12)


def test_mirror_poses_tie_and_limits_break_the_ties():
    r = best_eps(redkin.powercube(), [0.1, 0.15, 0.4])
    assert r.ties == tuple(redkin.BRANCHES)                    # [-pi, pi]: every branch reaches the same best
    assert r.best.ties[0] == (r.best.branch, r.best.eps)
    e = dict(r.best.ties)
    assert e[(-1, -1)] == pytest.approx(PI - e[(1, 1)], abs=1e-6)   # the same pose, q1 + pi
    lwa = best_eps(redkin.powercube("lwa"), [0.1, 0.15, 0.4])
    assert lwa.ties == ((1, 1), (-1, 1)) and np.isnan(lwa.eps[3])
    assert "<- best" in repr(lwa) and "<- tie" in repr(lwa) and "none" in repr(lwa)


def test_objective_by_name_object_or_function():
    arm = redkin.powercube("lwa")
    p = [0.45, 0.0, 0.35]
    a = best_eps(arm, p, "limit-margin")
    b = best_eps(arm, p, LimitMargin())
    c = best_eps(arm, p, "limits")
    np.testing.assert_array_equal(a.eps, b.eps)
    np.testing.assert_array_equal(a.eps, c.eps)
    f = best_eps(arm, p, lambda arm, q: arm.manipulability(q))
    m = best_eps(arm, p, Manipulability())
    np.testing.assert_allclose(f.value, m.value, rtol=1e-12)
    q4 = best_eps(arm, p, lambda arm, q: -q[..., 3] ** 2)              # the smallest |q4| over the set
    for k, br in enumerate(redkin.BRANCHES):
        ref = scan(arm, p, br, lambda a, q: -q[..., 3] ** 2)
        if np.isfinite(ref):                     # the optimum is at an interval end here: the scan falls short of it
            assert ref - 1e-9 <= q4.value[k] <= ref + 1e-3
        else:
            assert np.isnan(q4.eps[k])


def test_branch_selection_and_eps_range():
    arm = redkin.powercube()
    one = best_eps(arm, [0.45, 0.0, 0.35], branch=(1, -1))
    assert np.isfinite(one.eps[1]) and np.isnan(one.eps[[0, 2, 3]]).all() and one.best.branch == (1, -1)
    cut = best_eps(arm, [0.45, 0.0, 0.35], eps_range=(-0.35, 0.35))
    assert np.all(np.abs(cut.eps[np.isfinite(cut.eps)]) <= 0.35 + 1e-9)
    for k, br in enumerate(redkin.BRANCHES):
        ref = scan(arm, [0.45, 0.0, 0.35], br, lambda a, q: a.manipulability(q), eps_range=(-0.35, 0.35))
        assert cut.value[k] >= ref - 1e-9


def test_arm_method_and_top_level_are_the_function():
    arm = redkin.powercube("lwa")
    a, b = arm.best_eps([0.1, 0.15, 0.4]), redkin.best_eps(arm, [0.1, 0.15, 0.4])
    assert isinstance(a, BestEps) and redkin.best_eps is best_eps
    np.testing.assert_array_equal(a.eps, b.eps)
    d = a.to_dict()
    assert d["best"] == [1, 1] and d["ties"] == [[1, 1], [-1, 1]] and d["branches"][3]["eps"] is None


def test_unreachable_and_bad_input():
    r = best_eps(redkin.powercube(), [2.0, 0.0, 0.3])
    assert not r.ok and r.best is None and r.ties == ()
    with pytest.raises(ValueError, match="objective"):
        best_eps(redkin.powercube(), [0.45, 0, 0.35], "speed")
    with pytest.raises(ValueError, match="shape"):
        best_eps(redkin.powercube(), [[0.45, 0, 0.35]])
    with pytest.raises(ValueError, match="branch"):
        best_eps(redkin.powercube(), [0.45, 0, 0.35], branch="some")
    with pytest.raises(ValueError, match=r"q\[\.\.\., j\]"):
        best_eps(redkin.powercube(), [0.45, 0, 0.35], lambda arm, q: float(q.ravel()[0]))
