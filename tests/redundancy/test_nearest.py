"""The IK solution nearest to a configuration (issue 9): against a brute-force minimum over 10^5 eps samples
and all four branches, on random targets, seeds, weights, norms, arms and eps ranges."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import redkin
from redkin.redundancy import NearestSolution, branch_of, ik_nearest

PI = math.pi
TAU = 2 * PI
N_SAMPLES = 100_000


def _wrap(a):
    return (np.asarray(a) + PI) % TAU - PI


def brute(arm, p, seed, w=np.ones(4), norm="l2", eps_range=None, n=N_SAMPLES):
    """The smallest distance over n eps samples x 4 branches of ik_all (the reference), and where."""
    e = -PI + TAU * np.arange(n) / n
    lo, hi = arm.limits[:, 0], arm.limits[:, 1]
    cont = hi - lo >= TAU - 1e-9
    s = seed.copy()
    for j in range(4):                                   # a limited joint's seed, moved into its limits if it can be
        if not cont[j] and not lo[j] <= s[j] <= hi[j]:
            for k in (-1, 1):
                v = _wrap(s[j]) + k * TAU if k else _wrap(s[j])
                if lo[j] <= _wrap(s[j]) <= hi[j]:
                    s[j] = _wrap(s[j])
                elif lo[j] <= v <= hi[j]:
                    s[j] = v
    sols = arm.ik_all(np.broadcast_to(p, (n, 3)), e, q1_hint=np.clip(s[0], lo[0], hi[0]),
                      q2_hint=np.clip(s[1], lo[1], hi[1]))
    d = sols.q - s
    d = np.abs(np.where(cont, (d + PI) % TAU - PI, d))
    D = np.sqrt(np.sum(w * d * d, -1)) if norm == "l2" else np.max(w * d, -1)
    ok = sols.ok
    if eps_range is not None:
        ok = ok & (np.mod(e - eps_range[0], TAU) <= eps_range[1] - eps_range[0])[:, None]
    D = np.where(ok, D, np.inf)
    i, k = np.unravel_index(np.argmin(D), D.shape)
    return float(D[i, k]), float(e[i]), int(k)


ARMS = {
    "paper": redkin.powercube(),
    "lwa": redkin.powercube("lwa"),
    "narrow": redkin.powercube().with_limits([(-2.5, 2.5), (-2.2, 2.2), (-2.6, 2.6), (-1.0, 2.0)], name="narrow"),
    "uneven": redkin.Arm(0.3, (0.4, 0.25, 0.1), name="uneven"),
    "uneven-limited": redkin.Arm(0.2, (0.2, 0.35, 0.3), limits=[(-3, 3), (-1, 2.5), (-2.5, 2.5), (-2, 2)],
                                 name="uneven-limited"),
}


def _cases(arm, n, seed):
    rng = np.random.default_rng(seed)
    lo, hi = arm.limits[:, 0], arm.limits[:, 1]
    for k in range(n):
        q = rng.uniform(lo, hi)
        p = arm.position(q) if k % 6 else rng.uniform(-0.9, 0.9, 3) * sum(arm.links)   # some out of reach
        s = rng.uniform(lo, hi)
        w = rng.uniform(0.0, 3.0, 4) if k % 2 else np.ones(4)
        norm = "max" if k % 3 == 0 else "l2"
        er = (-0.4, 0.5) if k % 5 == 0 else None
        yield p, s, w, norm, er


@pytest.mark.parametrize("name", list(ARMS))
def test_never_worse_than_the_best_of_1e5_samples(name):
    """The step of the samples is 2 pi / 1e5 = 6.3e-5 rad: their best is at least the true minimum, so an exact
    optimum is never worse than it (up to 1e-9 rad of rounding); it is found on the branch and at the eps of
    the samples' best wherever that best is clear (the same distance up to the sampling error)."""
    arm = ARMS[name]
    found = 0
    for p, s, w, norm, er in _cases(arm, 10, seed=sum(map(ord, name))):
        sol = ik_nearest(arm, p, s, weights=w, norm=norm, eps_range=er)
        d_ref, e_ref, k_ref = brute(arm, p, s, w, norm, er)
        if not np.isfinite(d_ref):
            assert not sol.ok and sol.index == -1 and np.isnan(sol.eps) and sol.distance == np.inf
            continue
        found += 1
        assert sol.ok
        assert float(sol.distance) <= d_ref + 1e-9, (name, norm, float(sol.distance), d_ref)
        assert float(sol.distance) >= d_ref - 0.05                         # the samples are 6e-5 rad apart
        assert float(sol.gap) <= 1e-6                                      # the certificate
        # the answer is a real solution at its eps, on its branch, within the eps range
        np.testing.assert_allclose(arm.position(sol.q), p, atol=1e-9)
        assert float(_wrap(sol.q[1:].sum() - sol.eps)) == pytest.approx(0.0, abs=1e-9)
        assert branch_of(arm, sol.q) == sol.branch or abs(math.sin(sol.q[2])) < 1e-6
        if er is not None:
            assert np.mod(float(sol.eps) - er[0], TAU) <= er[1] - er[0] + 1e-9
    assert found >= 5


def test_the_distance_is_what_it_says():
    arm = ARMS["lwa"]
    s = np.array([0.1, 0.9, -1.2, -0.4])
    sol = ik_nearest(arm, [0.45, 0.0, 0.35], s, weights=[2.0, 1.0, 0.5, 1.0])
    d = sol.q - s                                        # LWA limits: every joint limited, plain differences
    assert float(sol.distance) == pytest.approx(math.sqrt(np.sum([2.0, 1.0, 0.5, 1.0] * d * d)), rel=1e-12)
    mx = ik_nearest(arm, [0.45, 0.0, 0.35], s, norm="max")
    assert float(mx.distance) == pytest.approx(np.max(np.abs(mx.q - s)), rel=1e-12)


def test_unlimited_joints_wrap_and_limited_joints_do_not():
    """q1 without limits: a seed at q1 = 2 pi + 0.1 is 0.1 from q1 = 0... the short way round."""
    arm = ARMS["paper"]
    p = arm.position([0.0, 0.5, -1.0, 0.3])
    a = ik_nearest(arm, p, [TAU + 0.1, 0.5, -1.0, 0.3])
    b = ik_nearest(arm, p, [0.1, 0.5, -1.0, 0.3])
    assert float(a.distance) == pytest.approx(float(b.distance), abs=1e-12) and float(a.distance) < 0.11
    lwa = ARMS["lwa"]                                    # +-3.1415 on q1: 3.2 is not a position, -3.08 is
    p = lwa.position([-3.0, 0.5, -1.0, 0.3])
    c = ik_nearest(lwa, p, [3.2, 0.5, -1.0, 0.3])
    assert float(c.q[0]) == pytest.approx(-3.0) and float(c.distance) < 0.25


def test_the_seed_itself_is_found_at_distance_zero():
    rng = np.random.default_rng(5)
    for name in ("paper", "lwa", "narrow"):
        arm = ARMS[name]
        for _ in range(5):
            q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1])
            sol = ik_nearest(arm, arm.position(q), q)
            assert float(sol.distance) < 1e-7, (name, q, sol)
            np.testing.assert_allclose(_wrap(sol.q - q), 0.0, atol=1e-7)


def test_batches_equal_single_calls_and_broadcast():
    arm = ARMS["narrow"]
    rng = np.random.default_rng(3)
    Q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (2, 3, 4))
    P = arm.position(Q)
    S = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (3, 4))            # broadcast against (2, 3)
    sol = ik_nearest(arm, P, S)
    assert sol.q.shape == (2, 3, 4) and sol.eps.shape == (2, 3) and sol.branch.shape == (2, 3, 2)
    for i in range(2):
        for j in range(3):
            one = ik_nearest(arm, P[i, j], S[j])
            assert float(one.distance) == pytest.approx(float(sol.distance[i, j]), abs=1e-10)
            assert one.branch == tuple(sol.branch[i, j])


def test_branches_can_be_restricted():
    arm = ARMS["paper"]
    p, s = [0.45, 0.0, 0.35], [0.0, 0.0, 0.0, 0.0]
    for b in redkin.BRANCHES:
        sol = ik_nearest(arm, p, s, branches=b)
        assert sol.branch == b
        assert float(sol.distance) == pytest.approx(brute_branch(arm, p, s, b), abs=1e-4)
    both = ik_nearest(arm, p, s, branches=[(1, 1), (1, -1)])
    assert both.branch[0] == 1
    via_arm = arm.ik(p, q_seed=s, base=-1)
    assert via_arm.branch[0] == -1


def brute_branch(arm, p, s, b):
    d, _, k = brute(arm, np.asarray(p, float), np.asarray(s, float), n=20_000)
    e = -PI + TAU * np.arange(20_000) / 20_000
    sols = arm.ik(np.broadcast_to(p, (e.size, 3)), e, base=b[0], elbow=b[1])
    dq = _wrap(sols.q - np.asarray(s))
    return float(np.min(np.where(sols.ok, np.sqrt(np.sum(dq * dq, -1)), np.inf)))


def test_unreachable_targets_are_not_errors_and_say_why():
    sol = ik_nearest(ARMS["paper"], [2.0, 0.0, 0.3], [0.0, 0.5, -1.0, 0.3])
    assert not sol.ok and sol.branch is None and sol.reasons().item().startswith("out of reach")
    assert "none" in repr(sol)


def test_on_the_base_axis_q1_stays_where_it_is():
    sol = ik_nearest(ARMS["paper"], [0.0, 0.0, 0.6], [0.7, 0.5, 0.3, 0.1])
    assert sol.ok and float(sol.q[0]) == pytest.approx(0.7)


def test_arm_ik_has_two_modes():
    arm = ARMS["lwa"]
    one = arm.ik([0.45, 0.0, 0.35], -1.0, base=+1, elbow=-1)
    assert isinstance(one, redkin.IKSolution) and bool(one.ok)
    near = arm.ik([0.45, 0.0, 0.35], q_seed=[0.1, 0.9, -1.2, -0.4])
    assert isinstance(near, NearestSolution) and near.branch == (1, -1)
    with pytest.raises(ValueError, match="not both"):
        arm.ik([0.45, 0.0, 0.35], -1.0, q_seed=[0.1, 0.9, -1.2, -0.4])
    with pytest.raises(TypeError, match="needs eps"):
        arm.ik([0.45, 0.0, 0.35])
    with pytest.raises(ValueError, match="base must be"):
        arm.ik([0.45, 0.0, 0.35], q_seed=[0.1, 0.9, -1.2, -0.4], base=0)


@pytest.mark.parametrize("kw, match", [
    (dict(weights=[1, 1, 1]), "weights"), (dict(weights=[1, -1, 1, 1]), "weights"), (dict(norm="l1"), "norm"),
    (dict(eps_range=(1.0, 0.0)), "eps_range"), (dict(branches=(0, 5)), "branch"),
])
def test_bad_input(kw, match):
    with pytest.raises(ValueError, match=match):
        ik_nearest(ARMS["paper"], [0.45, 0.0, 0.35], [0.0, 0.0, 0.0, 0.0], **kw)
    with pytest.raises(ValueError, match="q_seed"):
        ik_nearest(ARMS["paper"], [0.45, 0.0, 0.35], [0.0, np.nan, 0.0, 0.0])


def test_branch_of_names_the_branch_ik_would_give():
    arm = ARMS["paper"]
    rng = np.random.default_rng(11)
    for _ in range(50):
        q = rng.uniform(-PI, PI, 4)
        b = branch_of(arm, q)
        sol = arm.ik(arm.position(q), q[1:].sum(), base=b[0], elbow=b[1])
        assert bool(sol.ok)
        np.testing.assert_allclose(_wrap(sol.q - q), 0.0, atol=1e-7)


@pytest.mark.parametrize("name", list(ARMS))
@pytest.mark.parametrize("norm", ["l2", "max"])
def test_the_cell_bounds_are_lower_bounds(name, norm):
    """The proof rests on this: over every cell, the bound is at most the distance anywhere in the cell
    (checked on 400 points per cell, cells of 3 deg to 1e-4 rad in the feasible intervals, full circles included)."""
    from redkin.redundancy import nearest as N
    arm = ARMS[name]
    rng = np.random.default_rng(7 + len(name))
    lo_l, hi_l = arm.limits[:, 0], arm.limits[:, 1]
    checked = 0
    for _ in range(12):
        p = arm.position(rng.uniform(lo_l, hi_l))
        s = rng.uniform(lo_l, hi_l)
        w = rng.uniform(0.0, 3.0, 4)
        S = N._seed_into_limits(arm, s[None], hi_l - lo_l >= TAU - 1e-9)
        h1, h2 = np.clip(S[:, 0], lo_l[0], hi_l[0]), np.clip(S[:, 1], lo_l[1], hi_l[1])
        prob = N._Problem(arm, p[None], S, w, norm, h1, h2)
        rr = redkin.redundant_range(arm, p, q1_hint=float(np.clip(S[0, 0], lo_l[0], hi_l[0])))
        for k in range(4):
            for lo, hi in rr.intervals(k):
                if hi - lo < 1e-6:
                    continue
                lo, hi = (lo + 1e-9, hi - 1e-9) if hi - lo < TAU - 1e-8 else (lo, hi)
                for h in (math.radians(3), 0.01, 1e-4):
                    a = rng.uniform(lo, max(lo, hi - h), 6)
                    b = np.minimum(a + h, hi)
                    t, br = np.zeros(a.size, int), np.full(a.size, k)
                    Da, Qa, _ = prob.evaluate(t, br, a)
                    Db = prob.evaluate(t, br, b)[0]
                    LB, _ = prob.lower_bound(t, br, a, b, Da, Db, Qa[:, 0])
                    x = a[:, None] + (b - a)[:, None] * np.linspace(0, 1, 400)
                    D = prob.evaluate(np.zeros(x.size, int), np.full(x.size, k), x.ravel())[0].reshape(x.shape)
                    assert np.all(LB <= D.min(axis=1) + 1e-12 * (1 + D.min(axis=1))), (name, norm, k, h, LB, D.min(1))
                    checked += a.size
    assert checked > 100


# ---------------------------------------------------------------------------------------------
# the certificate where it is weakest (issue 23): stretched and folded elbows, targets at the reach
# boundary, +-pi crossings of unlimited joints; the stated bound of the gap is GAP[norm]
# ---------------------------------------------------------------------------------------------
GAP = {"l2": 1e-9, "max": 1e-6}
_ELBOWS = st.sampled_from([0.0, 1e-7, -1e-7, 1e-4, -1e-4, 0.01, -0.01, PI - 1e-4, -(PI - 1e-4), PI - 0.01])
_EDGE = st.sampled_from([-PI, PI, -PI + 1e-6, PI - 1e-6, 3.1415, -3.1415])


#: Within this of a fully folded elbow (|q3| = pi) the gap is not bounded by GAP (docs/redundancy.md: seen up to
#: 0.165 rad at a target on the shoulder of the paper arm, l2 = l3, where q2 is free); the answer stays sound.
FOLDED = 1e-3


def _folded(q3):
    return abs(abs(math.remainder(float(q3), 2 * math.pi)) - math.pi) < FOLDED


def _check(arm, p, s, norm, folded=False):
    sol = ik_nearest(arm, p, s, norm=norm)
    d_ref, _, _ = brute(arm, np.asarray(p, float), np.asarray(s, float), norm=norm)
    if not np.isfinite(d_ref):                          # the samples miss a feasible set narrower than their step
        return
    assert sol.ok
    # the dense scan is an upper bound of the true minimum, and distance - gap a lower bound of it
    assert float(sol.distance) <= d_ref + 1e-9, (float(sol.distance), d_ref)
    assert float(sol.distance) - float(sol.gap) <= d_ref + 1e-12
    if not folded:
        # the stated bound, or (the whole feasible set narrower than 1e-5 rad: at a fully stretched elbow only the
        # first-order bound applies, whose PAD of 1e-7 rad sets the gap; docs/redundancy.md) the known limit
        hint = float(np.clip(s[0], arm.limits[0, 0], arm.limits[0, 1]))
        sets = redkin.redundant_range(arm, p, q1_hint=hint).sets
        tiny = sum(b - a for iv in sets for a, b in iv) < 1e-5
        # next to a stretched elbow (|q3| < FOLDED) the sets are narrow without being tiny: the first-order
        # bound's pad sets the gap there too (1.7e-7 rad at q3 = -1e-4 on sets 1.7e-4 rad wide; docs/redundancy.md)
        near = abs(math.remainder(float(sol.q[2]), 2 * math.pi)) < FOLDED
        assert float(sol.gap) <= (1e-6 if tiny or near else GAP[norm]), (norm, float(sol.gap), tiny, near)
    np.testing.assert_allclose(arm.position(sol.q), p, atol=1e-9)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow], phases=[Phase.explicit, Phase.generate])
@given(name=st.sampled_from(["lwa", "paper", "uneven"]), q=st.tuples(*[st.floats(-PI, PI)] * 4), q3=_ELBOWS,
       s=st.tuples(*[st.floats(-PI, PI)] * 4), norm=st.sampled_from(["l2", "max"]))
def test_the_gap_holds_at_stretched_and_folded_elbows(name, q, q3, s, norm):
    """Targets reached with q3 at or next to 0 or +-pi: the reach boundary, where q(eps) ~ sqrt(eps - e0)."""
    arm = ARMS[name]
    lo, hi = arm.limits[:, 0], arm.limits[:, 1]
    q = np.clip(np.array(q), lo, hi)
    q[2] = np.clip(q3, lo[2], hi[2])
    _check(arm, arm.position(q), np.clip(np.array(s), lo, hi), norm, folded=_folded(q[2]))


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow], phases=[Phase.explicit, Phase.generate])
@given(q=st.tuples(*[st.floats(-PI, PI)] * 4), s=st.tuples(*[st.floats(-PI, PI)] * 4), s1=_EDGE, q1=_EDGE,
       norm=st.sampled_from(["l2", "max"]))
def test_the_gap_holds_across_the_pi_crossing_of_unlimited_joints(q, s, s1, q1, norm):
    """The paper arm's joints have no limits: a seed and a solution either side of +-pi are close."""
    arm = ARMS["paper"]
    q, s = np.array(q), np.array(s)
    q[0], s[0] = q1, s1
    _check(arm, arm.position(q), s, norm, folded=_folded(q[2]))


def test_the_issue_23_target_at_a_stretched_elbow():
    """On this LWA target the minimum is 1.8e-5 rad of eps from the end of its interval (q3 = -0.0068): the
    end cell's ranges were sqrt(1e-8) = 1e-4 rad wide at STOP and its gap was 2.06e-5 rad."""
    arm = ARMS["lwa"]
    p = [-0.2718385548034843, 0.5919914853797063, 0.05526550825891785]
    s = np.array([-0.5408356906014942, -1.8143863395056894, -0.9142407117868943, -1.293934705162898])
    _check(arm, np.array(p), s, "l2")
