"""Constraints for every policy of track (issue 9): an eps range cut before any policy chooses, a preferred
eps with a weight, the default margin off the joint limits, a function to maximise; start= and branch="auto"."""
from __future__ import annotations

import math

import numpy as np
import pytest

import redkin
from redkin import paths
from redkin.planning import Constant, LimitMargin, Manipulability, Maximize, MidRange, RandomPerSample, track
from redkin.planning.feasible import feasible_sets

PI = math.pi
DT = 0.02
RANGE = (-0.35, 0.35)                     # the tool within 20 deg of horizontal
POLICY_OBJECTS = [Constant(), Constant(eps=0.2), MidRange(), Manipulability(), LimitMargin(), RandomPerSample(seed=1),
                  Maximize(objective=lambda arm, q: -q[..., 3] ** 2)]


def _in(e, rng):
    return np.mod(e - rng[0], 2 * PI) <= rng[1] - rng[0] + 1e-9


@pytest.mark.parametrize("policy", POLICY_OBJECTS, ids=lambda p: p.name)
@pytest.mark.parametrize("arm_name", ["paper", "2.2"])
def test_eps_range_holds_for_every_policy(arms, eq_paths, policy, arm_name):
    arm = arms[arm_name]
    for pname in ("eq43", "eq44"):
        tr = track(arm, eq_paths[pname], DT, policy, eps_range=RANGE)
        assert np.all(_in(tr.eps[tr.valid], RANGE)), (pname, tr.eps[tr.valid].min(), tr.eps[tr.valid].max())
        # a sample is valid only if its set, cut to the range, holds an eps (the set exactly as the IK sees it)
        cut = feasible_sets(arm, tr.p, tr.branch, eps_range=RANGE)
        assert not np.any(tr.valid & (cut.counts == 0))


def test_eps_range_invalidates_what_it_excludes(arms, eq_paths):
    tr = track(arms["lwa"], eq_paths["eq43"], DT, "manipulability", eps_range=RANGE)
    assert not tr.valid.any()                                    # no branch of the LWA arm holds the tool level here
    full = track(arms["paper"], eq_paths["eq43"], DT, "manipulability", eps_range=(0.0, 7.0))
    assert full == track(arms["paper"], eq_paths["eq43"], DT, "manipulability")   # 2 pi or more: no cut


E0 = 3.3           # rad; inside the +-2.2 rad arm's set all along eq. (43), away from the manipulability optimum


@pytest.mark.parametrize("make", [lambda w: Manipulability(prefer=(E0, w)), lambda w: LimitMargin(prefer=(E0, w)),
                                  lambda w: MidRange(prefer=(E0, w)),
                                  lambda w: Manipulability(eps_rate=math.inf, prefer=(E0, w))],
                         ids=["manipulability", "limits", "mid-range", "per-sample"])
def test_a_heavier_preference_brings_eps_nearer(arms, eq_paths, make):
    arm = arms["2.2"]
    dist = []
    for w in (0.0, 0.3, 3.0):
        tr = track(arm, eq_paths["eq43"], DT, make(w))
        assert tr.valid.all()
        dist.append(float(np.mean(np.abs((tr.eps - E0 + PI) % (2 * PI) - PI))))
    assert dist[0] > dist[1] > dist[2] and dist[2] < 0.5 * dist[0], dist


def test_prefer_by_name_and_refused_where_it_means_nothing(arms, eq_paths):
    a = track(arms["paper"], eq_paths["eq43"], 0.1, "manipulability", prefer=(0.0, 1.0))
    assert a.policy == Manipulability(prefer=(0.0, 1.0)) and a.policy.prefer == (0.0, 1.0)
    for name in ("constant", "random-per-sample"):
        with pytest.raises(ValueError, match="does not take prefer"):
            track(arms["paper"], eq_paths["eq43"], 0.1, name, prefer=(0.0, 1.0))
    for bad in [(0.0,), (0.0, -1.0), (math.nan, 1.0), "level"]:
        with pytest.raises((ValueError, TypeError), match="prefer"):
            Manipulability(prefer=bad)


def test_the_default_margin_keeps_off_the_limits_where_it_can(arms, eq_paths):
    """With the LWA limits the manipulability optimum rides on q3's limit (4e-11 rad off it without the margin);
    with the default 1 deg margin every sample whose set allows it stays 1 deg inside every limit."""
    arm = arms["lwa"]
    for branch in [(1, 1), (1, -1)]:
        bare = track(arm, eq_paths["eq43"], DT, Manipulability(limit_margin=0.0), branch, self_collision=False)
        tr = track(arm, eq_paths["eq43"], DT, Manipulability(), branch, self_collision=False)
        np.testing.assert_array_equal(tr.valid, bare.valid)        # the margin never costs a sample
        lim = arm.limits
        off = np.minimum(tr.q - lim[:, 0], lim[:, 1] - tr.q)[:, 1:].min(axis=1)
        off_bare = np.minimum(bare.q - lim[:, 0], lim[:, 1] - bare.q)[:, 1:].min(axis=1)
        inner = feasible_sets(arm.with_limits([lim[0]] + [(lo + math.radians(1), hi - math.radians(1))
                                                         for lo, hi in lim[1:]]), tr.p, branch)
        can = tr.valid & (inner.counts > 0)
        assert np.all(off[can] >= math.radians(1) - 1e-6), off[can].min()
        assert np.sum(off_bare[tr.valid] < math.radians(1) - 1e-9) > 5 * np.sum(off[tr.valid] < math.radians(1) - 1e-9)


def test_a_function_is_maximised_like_an_objective(arms, eq_paths):
    arm = arms["paper"]
    f = lambda arm, q: -q[..., 3] ** 2  # noqa: E731
    tr = track(arm, eq_paths["eq43"], DT, f, eps_rate=0.5, self_collision=False)
    assert isinstance(tr.policy, Maximize) and tr.policy.eps_rate == 0.5
    assert tr.report()["policy"] == "maximize <lambda>"
    base = track(arm, eq_paths["eq43"], DT, self_collision=False)
    assert np.mean(tr.q[:, 3] ** 2) < 0.5 * np.mean(base.q[:, 3] ** 2)
    same = track(arm, eq_paths["eq43"], DT, Maximize(objective="manipulability"), self_collision=False)
    np.testing.assert_allclose(same.eps, base.eps, atol=1e-12)
    with pytest.raises(ValueError, match="takes the options"):
        track(arm, eq_paths["eq43"], DT, f, eps=0.3, self_collision=False)


# --------------------------------------------------------------------------------------------
# where the arm is: start= and branch="auto"
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("policy", ["manipulability", "limits", "mid-range", "constant", "random-per-sample"])
def test_start_is_where_the_arm_is(arms, policy):
    arm = arms["2.2"]
    p0, p1 = np.array([0.35, 0.1, 0.35]), np.array([0.3, -0.15, 0.45])
    options = {"seed": 0} if policy in ("constant", "random-per-sample") else {}
    for branch in [(1, 1), (1, -1)]:
        rr = arm.redundant_range(p0)
        lo, hi = rr.intervals(branch)[0]
        e_now = lo + 0.3 * (hi - lo)
        q_now = arm.ik(p0, e_now, base=branch[0], elbow=branch[1]).q
        path = paths.line(p0, p1, profile="quintic", max_speed=0.2, max_accel=0.5)
        tr = track(arm, path, DT, policy, start=q_now, **options)
        assert tr.branch == branch and tr.valid[0]
        np.testing.assert_allclose(tr.q[0], q_now, atol=1e-9)           # no jump at the start
        assert tr.params["start"]["eps"] == pytest.approx(e_now, abs=1e-8)
        assert tr.params["start"]["offset"] == pytest.approx(0.0, abs=1e-12)


def test_start_off_the_feasible_eps_takes_the_nearest(arms):
    arm = arms["lwa"]
    p0 = np.array([0.45, 0.0, 0.35])
    lo, hi = arm.redundant_range(p0).intervals((1, -1))[0]
    q_far = np.array([0.0, 0.5, -1.0, 0.0])                  # its eps is -0.5, above hi = -0.62
    tr = track(arm, paths.line(p0, p0 + [0, 0.05, 0], 1.0), DT, "manipulability", start=q_far)
    assert tr.branch == (1, -1) and tr.eps[0] == pytest.approx(hi, abs=1e-8)
    assert tr.params["start"]["offset"] > 0.0


def test_unwrapped_joints_start_next_to_the_arm(arms):
    arm = arms["paper"]
    p0 = np.array([-0.3, 0.01, 0.3])
    q = arm.ik(p0, -0.3).q
    q_now = q + [2 * PI, 0, 0, 0]                            # the base has turned a full turn
    tr = track(arm, paths.line(p0, p0 + [0, -0.05, 0], 1.0), DT, "constant", start=q_now)
    assert tr.q[0, 0] == pytest.approx(q_now[0], abs=1e-9)


def test_branch_auto_takes_the_most_feasible_branch(arms, eq_paths):
    arm = arms["lwa"]
    tr = track(arm, eq_paths["eq44"], DT, "mid-range", branch="auto")
    counts = [int(np.count_nonzero(feasible_sets(arm, tr.p, b).counts > 0)) for b in redkin.BRANCHES]
    assert tr.params["branch_choice"]["feasible_samples"] == counts
    assert counts[redkin.BRANCHES.index(tr.branch)] == max(counts)
    with pytest.raises(ValueError, match="auto"):
        track(arm, eq_paths["eq44"], DT, branch="best")


def test_mid_range_start_number_still_goes_to_the_policy(arms, eq_paths):
    a = track(arms["paper"], eq_paths["eq43"], 0.1, "mid-range", start=0.3)
    assert a.policy == MidRange(start=0.3)
    with pytest.raises(ValueError, match="configuration"):
        track(arms["paper"], eq_paths["eq43"], 0.1, "manipulability", start=0.3)


def test_a_constant_with_its_own_eps_keeps_it_and_takes_the_branch_of_start(arms):
    arm = arms["paper"]
    p0 = np.array([0.35, 0.1, 0.35])
    q_now = arm.ik(p0, 0.4, base=1, elbow=-1).q
    tr = track(arm, paths.line(p0, p0 + [0, 0.05, 0], 1.0), DT, "constant", eps=0.1, start=q_now)
    assert tr.branch == (1, -1) and tr.valid.all() and np.allclose(tr.eps, 0.1) and tr.params["start"]["eps"] is None
