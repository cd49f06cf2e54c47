"""The compiled nearest-IK kernel (:mod:`redkin._backend.nearest`, issue 23): its cell bound is a lower bound,
it finds what the vectorised NumPy twin finds (each certificate holds against the other's distance), and it shares
the twin's constants. Under ``REDKIN_NO_NUMBA=1`` the kernel's plain-Python form is checked on fewer cases."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import redkin
from redkin._backend import COMPILED
from redkin._backend import nearest as NK
from redkin.redundancy import ik_nearest
from redkin.redundancy import nearest as N

from offset_arms import ARM_IDS as OFFSET_IDS
from offset_arms import ARMS as OFFSET_ARMS
from offset_arms import configs, ref_position

from .test_nearest import ARMS, GAP

PI = math.pi
TAU = 2 * PI


def test_the_kernel_shares_the_twins_constants():
    assert (NK.EDGE, NK.STOP, NK.FLOOR, NK.TOL, NK.PAD) == (N.EDGE, N.STOP, N.FLOOR, N.TOL, N.PAD)
    assert NK.GAP_L2 < GAP["l2"] and NK.GAP_MAX < GAP["max"]


@pytest.mark.parametrize("name", list(ARMS))
@pytest.mark.parametrize("norm", ["l2", "max"])
def test_the_kernels_cell_bound_is_a_lower_bound(name, norm):
    """Over random cells of 1 rad to 1e-6 rad in the feasible sets (full circles included), the kernel's bound is
    at most the distance measure at 300 points of the cell, computed by the twin's evaluation (``ik`` on arrays)."""
    arm = ARMS[name]
    rng = np.random.default_rng(11 + len(name))
    lo_l, hi_l = arm.limits[:, 0], arm.limits[:, 1]
    cont = hi_l - lo_l >= TAU - 1e-9
    l1, (l2, l3, l4) = arm.base_height, arm.links
    lo, hi = np.empty(4), np.empty(4)
    checked = 0
    for _ in range(8 if COMPILED else 3):
        q = rng.uniform(lo_l, hi_l)
        if rng.uniform() < 0.4:
            q[2] = np.clip(rng.choice([0.0, 1e-5, -1e-5, PI - 1e-5]), lo_l[2], hi_l[2])   # at the reach boundary
        p = arm.position(q)
        s = N._seed_into_limits(arm, rng.uniform(lo_l, hi_l)[None], cont)
        w = _read_only(rng.uniform(0.0, 3.0, 4))
        h1, h2 = np.clip(s[:, 0], lo_l[0], hi_l[0]), np.clip(s[:, 1], lo_l[1], hi_l[1])
        prob = N._Problem(arm, p[None], s, w, norm, h1, h2)
        rr = redkin.redundant_range(arm, p, q1_hint=float(h1[0]))
        for k in range(4):
            for a0, b0 in rr.intervals(k):
                if b0 - a0 < 1e-5:
                    continue
                a0, b0 = (a0 + 1e-9, b0 - 1e-9) if b0 - a0 < TAU - 1e-8 else (a0, b0)
                for h in (1.0, 0.05, 1e-3, 1e-6):
                    for a in rng.uniform(a0, max(a0, b0 - h), 3 if COMPILED else 1):
                        b = min(a + h, b0)
                        x = a + (b - a) * np.linspace(0.0, 1.0, 300)
                        D, Q, _ = prob.evaluate(np.zeros(x.size, int), np.full(x.size, k), x)
                        m = prob.m[0, k // 2]
                        ga, gb = (_slope(arm, p, s[0], w, cont, h1[0], h2[0], k, e, norm) for e in (a, b))
                        lb, _ = NK._bound(a, b, D[0], D[-1], ga, gb, k, Q[0, 0] if k < 2 else np.nan,
                                          Q[0, 0] if k >= 2 else np.nan, (m + arm.radial_offset) * (1 - 2 * (k // 2)),
                                          arm.radial_offset, prob.n[0, 0], l2, l3, l4,
                                          s[0], w, cont, lo_l - 1e-6, hi_l + 1e-6, norm == "max", lo, hi, math.inf)
                        assert lb <= D.min() + 1e-12 * (1 + D.min()), (name, norm, k, a, b, lb, D.min())
                        checked += 1
    assert checked > 20
    del l1


def _read_only(w):
    """The weights read-only, as the kernel passes them to its callees: the tests' calls of ``_bound`` and
    ``_measure`` then have the kernel's own argument types, so they load the callees ``redkin compile`` cached
    with the kernel instead of compiling a copy in each test process (7 s of CPU per pytest worker)."""
    w.flags.writeable = False
    return w


def _slope(arm, p, s, w, cont, h1, h2, k, e, norm="l2"):
    """The kernel's dD/deps at eps on branch k (``_measure``; NaN for "max")."""
    from redkin._backend import ik as IK
    from redkin.kinematics import inverse
    geo = arm.packed
    l1, l2, l3, l4, s_tol, k1, k2, lim = IK.kernel_consts(geo)
    x, y, z = inverse.to_base(arm, np.asarray(p, float)[None])[0]
    d, ar = IK.lateral(geo, 12), IK.radial(geo, 12)
    r, v1p, v1m, _, _, _ = IK.shared_terms(x, y, z, 0.0, h1, l1, l4, lim[0], lim[1], d)
    _, g, _ = NK._measure(k, e, r, v1p if k < 2 else v1m, z, h2, l1, l2, l3, l4, s_tol, k1, k2, lim, d, ar,
                          np.asarray(s, float), np.asarray(w, float), cont, norm == "max", np.empty(4))
    return g


@pytest.mark.parametrize("name", list(ARMS) + OFFSET_IDS[:2])
def test_the_kernels_slope_is_the_derivative_of_the_distance(name):
    """dD/deps of the kernel (closed-form q'(eps), the base of the third cell bound) against central differences
    of the twin's distance (``ik`` on arrays), away from the reach ends and the wrap's corner."""
    arm = ARMS[name] if name in ARMS else OFFSET_ARMS[name]
    rng = np.random.default_rng(21)
    lo, hi = arm.limits[:, 0], arm.limits[:, 1]
    cont = hi - lo >= TAU - 1e-9
    checked = 0
    for _ in range(40):
        q = rng.uniform(lo, hi)
        p = ref_position(arm, q[None])[0] if name not in ARMS else arm.position(q)
        s = N._seed_into_limits(arm, rng.uniform(lo, hi)[None], cont)
        w = _read_only(rng.uniform(0.0, 3.0, 4))
        h1, h2 = np.clip(s[:, 0], lo[0], hi[0]), np.clip(s[:, 1], lo[1], hi[1])
        prob = N._Problem(arm, p[None], s, w, "l2", h1, h2)
        k = redkin.kinematics.inverse.branch_index(N.branch_of(arm, q))    # q's own branch and eps: feasible
        e = float((q[1:].sum() + PI) % TAU - PI)
        hstep = 1e-6
        D, Q, _ = prob.evaluate(np.zeros(3, int), np.full(3, k), np.array([e - hstep, e, e + hstep]))
        if not np.all(np.isfinite(D)) or abs(math.sin(Q[1, 2])) < 0.05:
            continue
        dq = np.where(cont, (Q - s + PI) % TAU - PI, Q - s)
        if np.any(np.abs(np.abs(dq) - PI) < 1e-3) or np.any(np.abs(np.diff(Q, axis=0)) > 1.0):
            continue                                     # next to the wrap's corner or a 2 pi jump of q
        g = _slope(arm, p, s[0], w, cont, float(h1[0]), float(h2[0]), int(k), e)
        fd = (D[2] - D[0]) / (2 * hstep)
        assert g == pytest.approx(fd, rel=1e-5, abs=1e-5), (name, k, e, g, fd)
        checked += 1
    assert checked >= 10


def _agree(arm, P, S, norm, folded=False, **kw):
    """The kernel and the twin agree; ``folded``: the targets are within 1e-3 rad of a fully folded elbow, where
    docs/redundancy.md states no gap bound (its "second known limit"): there only soundness is checked."""
    a = ik_nearest(arm, P, S, norm=norm, **kw)
    b = ik_nearest(arm, P, S, norm=norm, _twin=True, **kw)
    np.testing.assert_array_equal(a.ok, b.ok)
    f = a.ok
    # each search's certificate holds against the other's distance, and each gap is within its stated bound
    tol = 1e-11 * (1.0 + b.distance[f])                  # both evaluate the distance with rounding
    assert np.all(a.distance[f] - a.gap[f] <= b.distance[f] + tol), np.max(a.distance[f] - a.gap[f] - b.distance[f])
    assert np.all(b.distance[f] - b.gap[f] <= a.distance[f] + tol), np.max(b.distance[f] - b.gap[f] - a.distance[f])
    # within the stated bound, or (a feasible set narrower than ~1e-5 rad at a fully stretched elbow, where the
    # first-order bound's PAD of 1e-7 rad is all that applies; the twin too, see docs/redundancy.md) no worse
    if not folded:
        assert np.all(a.gap[f] <= np.maximum(GAP[norm], 1.01 * b.gap[f])), np.nanmax(a.gap)
    np.testing.assert_allclose(ref_position(arm, a.q[f]), np.broadcast_to(P, S.shape[:-1] + (3,))[f], atol=1e-9)
    np.testing.assert_array_equal(a.status[~f], b.status[~f])
    return a, b


@pytest.mark.parametrize("name", list(ARMS))
@pytest.mark.parametrize("norm", ["l2", "max"])
def test_the_kernel_agrees_with_the_vectorised_twin(name, norm):
    """Random targets (a third at a stretched or folded elbow, some out of reach), seeds, weights, eps ranges."""
    arm = ARMS[name]
    rng = np.random.default_rng(3 + len(name))
    lo, hi = arm.limits[:, 0], arm.limits[:, 1]
    n = 24 if COMPILED else 6
    Q = rng.uniform(lo, hi, (n, 4))
    Q[: n // 3, 2] = np.clip(rng.choice([0.0, PI - 1e-3, 1e-6, -1e-6], n // 3), lo[2], hi[2])
    P = arm.position(Q)
    P[-2:] = [[5.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    S = rng.uniform(lo - 1.0, hi + 1.0, (n, 4))          # some seeds outside the limits
    _agree(arm, P, S, norm)
    _agree(arm, P, S, norm, weights=[0.0, 2.0, 1.0, 0.5], eps_range=(2.5, 4.0), branches=[(1, 1), (-1, -1)])
    _agree(arm, P[:3], S[:3], norm, q1_hint=0.3, q2_hint=-0.2)


@pytest.mark.parametrize("name", OFFSET_IDS)
def test_the_kernel_agrees_with_the_twin_on_arms_with_offsets(name):
    """Radial and lateral offsets and base transforms: the kernel's IK and cell bounds take the arm's a and d."""
    arm = OFFSET_ARMS[name]
    rng = np.random.default_rng(11)
    lo, hi = arm.limits[:, 0], arm.limits[:, 1]
    n = 12 if COMPILED else 4
    P = ref_position(arm, configs(arm, n, 5))             # reachable targets: every one has a solution
    a, _ = _agree(arm, P, rng.uniform(lo - 0.5, hi + 0.5, (n, 4)), "l2")
    assert a.ok.all()


@settings(max_examples=12 if COMPILED else 3, deadline=None, suppress_health_check=[HealthCheck.too_slow],
          phases=[Phase.explicit, Phase.generate])
@given(name=st.sampled_from(list(ARMS)), q=st.tuples(*[st.floats(-PI, PI)] * 4),
       q3=st.sampled_from([0.0, 1e-9, -1e-7, 1e-4, PI - 1e-6, -(PI - 1e-4)]),
       s=st.tuples(*[st.floats(-4.0, 4.0)] * 4), norm=st.sampled_from(["l2", "max"]),
       er=st.sampled_from([None, (-0.3, 0.3), (3.0, 3.5), (-7.0, 7.0)]))
def test_the_kernel_agrees_at_the_reach_boundary(name, q, q3, s, norm, er):
    arm = ARMS[name]
    lo, hi = arm.limits[:, 0], arm.limits[:, 1]
    q = np.clip(np.array(q), lo, hi)
    q[2] = np.clip(q3, lo[2], hi[2])
    folded = abs(abs(q[2]) - PI) < 1e-3                  # no stated gap bound there (docs/redundancy.md)
    _agree(arm, arm.position(q)[None], np.array(s)[None], norm, folded=folded, eps_range=er)


def _scan_sets(arm, p, s, norm, n=4001):
    """The smallest distance over n eps samples (ends included) of every interval of the exact feasible sets of
    every branch (:func:`redkin.redundant_range`): a reference for sets too narrow for an even scan of the circle."""
    lo, hi = arm.limits[:, 0], arm.limits[:, 1]
    cont = hi - lo >= TAU - 1e-9
    s = N._seed_into_limits(arm, np.asarray(s, float)[None], cont)[0]
    h1, h2 = float(np.clip(s[0], lo[0], hi[0])), float(np.clip(s[1], lo[1], hi[1]))
    rr = redkin.redundant_range(arm, p, q1_hint=h1)
    best = math.inf
    for k, (b, el) in enumerate(redkin.BRANCHES):
        for a0, b0 in rr.intervals(k):
            a0, b0 = (a0 + 1e-9, b0 - 1e-9) if 4e-9 < b0 - a0 < TAU - 1e-8 else (a0, b0)
            e = np.linspace(a0, b0, n)
            sol = arm.ik(np.broadcast_to(p, (n, 3)), e, base=b, elbow=el, q1_hint=h1, q2_hint=h2)
            d = sol.q - s
            d = np.abs(np.where(cont, (d + PI) % TAU - PI, d))
            D = np.sqrt(np.sum(d * d, -1)) if norm == "l2" else np.max(d, -1)
            best = min(best, float(np.min(np.where(sol.ok, D, np.inf))))
    return best


@settings(max_examples=10 if COMPILED else 3, deadline=None, suppress_health_check=[HealthCheck.too_slow],
          phases=[Phase.explicit, Phase.generate])
@given(name=st.sampled_from(["lwa", "paper", "uneven-limited"]), q12=st.tuples(st.floats(-PI, PI), st.floats(-PI, PI)),
       shrink=st.sampled_from([1e-13, 1e-10, 1e-7, 1e-5, 1e-3]), s=st.tuples(*[st.floats(-PI, PI)] * 4),
       norm=st.sampled_from(["l2", "max"]))
def test_tiny_feasible_sets_at_full_reach(name, q12, shrink, s, norm):
    """A target just inside full reach (the straight arm's end point moved towards the shoulder by ``shrink`` of
    its distance): the feasible eps set is an interval of width ~ sqrt(shrink) round the straight arm's eps, too
    narrow for an even scan; the answer is checked against a scan of the exact sets themselves."""
    arm = ARMS[name]
    lo, hi = arm.limits[:, 0], arm.limits[:, 1]
    q = np.clip(np.array([q12[0], q12[1], 0.0, 0.0]), lo, hi)
    A = np.array([0.0, 0.0, arm.base_height])                # the shoulder
    p = A + (arm.position(q) - A) * (1.0 - shrink)
    s = np.clip(np.array(s), lo, hi)
    sol = ik_nearest(arm, p, s, norm=norm)
    ref = _scan_sets(arm, p, s, norm)
    if not np.isfinite(ref):
        return
    assert sol.ok
    assert float(sol.distance) <= ref + 1e-9, (float(sol.distance), ref)
    assert float(sol.distance) - float(sol.gap) <= ref + 1e-12
    # within the stated bound, or (a set narrower than ~1e-5 rad at a fully stretched elbow) the known limit
    assert float(sol.gap) <= max(GAP[norm], 1e-6), float(sol.gap)
    np.testing.assert_allclose(arm.position(sol.q), p, atol=1e-9)
