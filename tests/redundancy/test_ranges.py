"""Exact feasible eps sets (redkin.redundancy.ranges): redundant_range(s), self-motion, the map.

The reference throughout is the core's validity, ``ik_all(arm, p, eps).ok``: dense sampling of
eps (10^6 samples) must agree with the intervals up to the sampling resolution, and every
interval end must be the validity transition of ``ik`` to 1e-12 rad (found by bisection).
Joint ranges: test_joints.py; the kernels of the candidate ends: tests/_backend/test_candidates.py.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import redkin
from redkin import Arm
from redkin.kinematics import inverse
from redkin.redundancy import FULL_CIRCLE, redundancy_map, redundant_range, redundant_ranges, self_motion
from conftest import ok_at, random_limits

PI, TAU = math.pi, 2 * math.pi
D1, D2 = (0.45, 0.0, 0.35), (0.50, 0.0, 0.50)


# ---------------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------------
def ends(rr, j):
    """(end, inward direction) of every interval end of branch j (none for the full circle)."""
    out = []
    for lo, hi in rr.intervals(j):
        if (lo, hi) == FULL_CIRCLE:
            continue
        out += [(lo, +1.0, hi - lo), (hi, -1.0, hi - lo)]
    return out


def bisect_transitions(arm, p, rr, delta=1e-9, iters=48):
    """Bisect ik validity across every interval end; returns (|transition - end|, n_checked, n_skipped)."""
    rows = [(j, e, d, ln) for j in range(4) for e, d, ln in ends(rr, j)]
    if not rows:
        return np.zeros(0), 0, 0
    j = np.array([r[0] for r in rows])
    e = np.array([r[1] for r in rows])
    d = np.array([r[2] for r in rows])
    h = np.minimum(delta, np.array([r[3] for r in rows]) / 3)
    inner, outer = e + d * h, e - d * h
    sel = np.arange(len(rows))
    v_in = ok_at(arm, p, inner)[sel, j]
    v_out = ok_at(arm, p, outer)[sel, j]
    good = v_in & ~v_out             # a clean transition inside the bracket
    a, b = inner[good], outer[good]
    jj, ss = j[good], np.arange(good.sum())
    for _ in range(iters):
        m = 0.5 * (a + b)
        v = ok_at(arm, p, m)[ss, jj]
        a = np.where(v, m, a)
        b = np.where(v, b, m)
    return np.abs(0.5 * (a + b) - e[good]), int(good.sum()), int((~good).sum())


def dense_check(arm, p, n=1_000_000, q1=None):
    """Dense samples of eps vs contains: every disagreement lies within one step of an interval end."""
    rr = redundant_range(arm, p, q1_hint=q1)
    eps = np.linspace(-PI, PI, n, endpoint=False)
    step = TAU / n
    ok = ok_at(arm, p, eps, q1=q1)
    got = rr.contains(eps)
    for j in range(4):
        bad = eps[ok[:, j] != got[:, j]]
        e = np.array([x for x, _, _ in ends(rr, j)])
        if bad.size:
            assert e.size, f"branch {j}: {bad.size} disagreements and no ends"
            dist = np.abs((bad[:, None] - e[None, :] + PI) % TAU - PI).min(axis=1)
            assert dist.max() <= 2 * step, (j, dist.max(), rr)
        assert abs(ok[:, j].mean() * TAU - rr.measure()[j]) <= (len(e) + 1) * step
    return rr


# ---------------------------------------------------------------------------------------------
# dense sampling and exactness
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("preset", ["paper", "lwa"])
@pytest.mark.parametrize("p", [D1, D2, (0.1, 0.2, 0.9), (-0.3, 0.2, 0.1), (0.0, 0.0, 0.5), (0.62, -0.1, 0.3)])
def test_dense_sampling_agrees(preset, p):
    dense_check(redkin.powercube(preset), p)


def test_dense_sampling_tight_and_asymmetric(asym):
    rng = np.random.default_rng(7)
    arm = asym.with_limits([(-2.5, 2.0), (-1.2, 2.2), (-2.6, 1.1), (-1.9, 0.7)])
    total = 0.0
    for p in ([0.3, 0.1, 0.5], [0.2, -0.35, 0.2], [-0.1, 0.05, 0.7]):
        total += dense_check(arm, p).measure().sum()
    assert total > 0
    for kind in ("tight", "offset", "wide"):
        a = asym.with_limits(random_limits(rng, kind))
        dense_check(a, [0.35, 0.1, 0.4], n=200_000)


@pytest.mark.parametrize("preset", ["paper", "lwa"])
def test_ends_are_exact_by_bisection(preset):
    arm = redkin.powercube(preset)
    rng = np.random.default_rng(3)
    q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (60, 4))
    checked = skipped = 0
    for p in arm.position(q):
        rr = redundant_range(arm, p)
        err, n, s = bisect_transitions(arm, p, rr)
        checked, skipped = checked + n, skipped + s
        assert np.all(err <= 1e-12), (p, err.max(), rr)
    assert checked > 50 and skipped <= 0.05 * checked


def test_ends_exact_random_arms():
    rng = np.random.default_rng(11)
    checked = 0
    for kind in ("tight", "offset", "wide", "lwa", "tight", "offset"):
        arm = Arm(rng.uniform(0.1, 0.4), tuple(rng.uniform(0.1, 0.5, 3)), random_limits(rng, kind))
        q = rng.uniform(-PI, PI, (12, 4))
        for p in arm.position(q):
            rr = redundant_range(arm, p)
            err, n, _ = bisect_transitions(arm, p, rr)
            checked += n
            assert np.all(err <= 1e-12), (arm, p, err.max())
    assert checked > 40


arms = st.builds(
    lambda h, l2, l3, l4, kind, seed: Arm(h, (l2, l3, l4), random_limits(np.random.default_rng(seed), kind)),
    st.floats(0.0, 0.5), st.floats(0.05, 0.6), st.floats(0.05, 0.6), st.floats(0.02, 0.5),
    st.sampled_from(["paper", "lwa", "wide", "offset", "tight"]), st.integers(0, 2**32 - 1))


@settings(max_examples=40, deadline=None)
@given(arm=arms, q=st.tuples(*[st.floats(-PI, PI)] * 4), scale=st.floats(0.0, 1.3), seed=st.integers(0, 1000))
def test_contains_matches_ik_everywhere(arm, q, scale, seed):
    """Random arms, limits and targets: contains == ik_all.ok except within 1e-9 of an end."""
    p = np.asarray(arm.position(np.array(q)))
    p = np.array([p[0] * scale, p[1] * scale, p[2]])
    rr = redundant_range(arm, p)
    eps = np.random.default_rng(seed).uniform(-PI, PI, 20_000)
    ok, got = ok_at(arm, p, eps), rr.contains(eps)
    for j in range(4):
        bad = eps[ok[:, j] != got[:, j]]
        if bad.size:
            e = np.array([x for x, _, _ in ends(rr, j)])
            assert e.size
            assert np.abs((bad[:, None] - e[None, :] + PI) % TAU - PI).min(axis=1).max() < 1e-9
    check_conventions(rr)


def check_conventions(rr):
    for j in range(4):
        iv = rr.intervals(j)
        for lo, hi in iv:
            assert -PI < lo <= PI and lo <= hi <= lo + TAU
        assert iv == sorted(iv)
        if len(iv) > 1:         # disjoint and not touching, cyclically (one interval through pi, not two)
            gaps = [iv[k + 1][0] - iv[k][1] for k in range(len(iv) - 1)] + [iv[0][0] + TAU - iv[-1][1]]
            assert min(gaps) > 0
        if iv == [FULL_CIRCLE]:
            assert rr.measure()[j] == TAU


# ---------------------------------------------------------------------------------------------
# conventions and edge cases
# ---------------------------------------------------------------------------------------------
def test_wrap_through_pi_is_one_interval():
    arm = redkin.powercube()
    rr = redundant_range(arm, D1)
    (lo, hi), = rr.intervals((-1, +1))        # reaching back: the set contains eps = pi
    assert lo < PI < hi and rr.contains(PI)[2] and rr.contains(-PI)[2]
    check_conventions(rr)


def test_full_circle_convention():
    rr = redundant_range(redkin.powercube(), [0.0, 0.0, 0.5])
    assert all(rr.intervals(j) == [FULL_CIRCLE] for j in range(4))
    assert FULL_CIRCLE == (PI, 3 * PI)
    assert np.all(rr.contains([-PI, 0.0, 1.0, PI, 10.0]))
    np.testing.assert_allclose(rr.measure(), TAU)


@pytest.mark.parametrize("p", [(2.0, 0.0, 0.0), (0.0, 0.0, 2.0), (0.5, 0.5, 1.2), (0.0, 0.0, -1.0)])
def test_out_of_workspace_is_empty(p):
    for arm in (redkin.powercube(), redkin.powercube("lwa")):
        rr = redundant_range(arm, p)
        assert rr.empty and all(rr.intervals(j) == [] for j in range(4))
        assert not rr.contains(np.linspace(-PI, PI, 101)).any()
        np.testing.assert_array_equal(rr.measure(), 0.0)
        assert "none" in repr(rr)


def test_base_axis():
    p = [0.0, 0.0, 0.6]
    arm = redkin.powercube()
    rr = redundant_range(arm, p)
    assert rr.intervals(0) == rr.intervals(2) and rr.intervals(1) == rr.intervals(3)
    dense_check(arm, p, n=200_000)
    lwa = redkin.powercube("lwa")          # q1 = hint + pi = pi is outside +-3.1415: base -1 is empty
    rr = redundant_range(lwa, p)
    assert rr.intervals(2) == [] and rr.intervals(3) == [] and rr.intervals(0)
    rr = redundant_range(lwa, p, q1_hint=1.0)   # with a hint both base angles fit
    assert rr.intervals(0) == rr.intervals(2) and rr.intervals(0)
    dense_check(lwa, p, n=200_000, q1=1.0)


def test_target_at_the_shoulder(asym):
    arm = redkin.powercube()
    rr = dense_check(arm, [0.0, 0.0, arm.base_height], n=200_000)
    np.testing.assert_allclose(rr.measure(), TAU)
    dense_check(asym, [0.0, 0.0, asym.base_height], n=200_000)


def test_q1_limit_is_all_or_nothing():
    arm = redkin.powercube().with_limits([(-0.5, 0.5), (-PI, PI), (-PI, PI), (-PI, PI)])
    rr = redundant_range(arm, [0.3, 0.3, 0.4])       # q1 = 45 deg: outside
    assert rr.empty
    rr = redundant_range(arm, [0.4, 0.1, 0.4])
    assert rr.intervals(0) and not rr.intervals(2)


def test_contains_measure_consistent():
    arm = redkin.powercube("lwa")
    eps = np.linspace(-PI, PI, 400_000, endpoint=False)
    for p in (D1, D2, (0.2, 0.3, 0.7)):
        rr = redundant_range(arm, p)
        np.testing.assert_allclose(rr.contains(eps).mean(axis=0) * TAU, rr.measure(), atol=1e-4)
        c = rr.contains(eps.reshape(100, -1))
        assert c.shape == (100, 4000, 4)
        np.testing.assert_array_equal(rr.contains(eps + TAU), rr.contains(eps))


def test_intervals_by_tuple_or_index_and_repr():
    rr = redundant_range(redkin.powercube("lwa"), D1)
    for j, br in enumerate(inverse.BRANCHES):
        assert rr.intervals(br) == rr.intervals(j)
    r = repr(rr)
    assert "RedundantRange" in r and "°" in r and "(+1, -1)" in r
    d = rr.to_dict()
    assert [b["measure"] for b in d["branches"]] == pytest.approx(list(rr.measure()))


def test_batch_equals_single():
    arm = redkin.powercube("lwa")
    pts = np.random.default_rng(5).uniform(-0.7, 0.7, (50, 3))
    many = redundant_ranges(arm, pts)
    for p, rr in zip(pts, many):
        assert rr.sets == redundant_range(arm, p).sets
    assert len(redundant_ranges(arm, pts.reshape(5, 10, 3))) == 50


# ---------------------------------------------------------------------------------------------
# self-motion, redundancy map
# ---------------------------------------------------------------------------------------------
def test_self_motion_keeps_the_end_point():
    arm = redkin.powercube("lwa")
    eps = np.linspace(-PI, PI, 721)
    sm = self_motion(arm, D1, eps)
    rr = redundant_range(arm, D1)
    np.testing.assert_array_equal(sm.ok, ok_at(arm, D1, eps))
    assert (sm.ok == rr.contains(eps)).mean() > 0.99
    q = sm.q[sm.ok]
    np.testing.assert_allclose(arm.position(q), np.broadcast_to(D1, q.shape[:-1] + (3,)), atol=1e-12)
    assert np.ptp(q[:, 0]) == 0.0                       # q1 is constant along the self-motion
    np.testing.assert_allclose(q[:, 1:].sum(-1)[sm.ok[sm.ok.any(1)][:, 0]] % TAU,
                               eps[sm.ok[:, 0]] % TAU, atol=1e-9)


def test_redundancy_map_equals_measure():
    pts = np.random.default_rng(9).uniform(-0.85, 0.85, (4, 30, 3))
    pts[0, :3, :2] = 0.0
    for arm in (redkin.powercube(), redkin.powercube("lwa")):
        mu = redundancy_map(arm, pts)
        assert mu.shape == (4, 30, 4)
        ref = np.array([redundant_range(arm, p).measure() for p in pts.reshape(-1, 3)]).reshape(mu.shape)
        np.testing.assert_allclose(mu, ref, atol=1e-12)
    assert redundancy_map(arm, D1).shape == (4,)


# ---------------------------------------------------------------------------------------------
# bad input
# ---------------------------------------------------------------------------------------------
def test_bad_input():
    arm = redkin.powercube()
    for bad in ([0.1, 0.2], [[0.1, 0.2, 0.3]], [np.nan, 0, 0], 0.5):
        with pytest.raises(ValueError):
            redundant_range(arm, bad)
    with pytest.raises(ValueError):
        redundancy_map(arm, [[0.1, 0.2]])
    with pytest.raises(ValueError):
        redundancy_map(arm, [[0.1, np.inf, 0.2]])
    rr = redundant_range(arm, D1)
    for br in ((1, 0), (2, 1), 4, -1, "a", True):
        with pytest.raises(ValueError):
            rr.intervals(br)
    with pytest.raises(ValueError):
        rr.contains(np.nan)
    with pytest.raises(ValueError):
        self_motion(arm, [[0.1, 0.2, 0.3]], 0.0)
    with pytest.raises(ValueError):
        redundant_range(arm, D1, q1_hint=np.nan)


