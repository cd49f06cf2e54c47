"""Closed-form inverse kinematics (redkin.kinematics.inverse; paper eqs. 19-39 corrected, docs/errata.md E4-E7).

The reference for every check is forward kinematics (eq. 12, itself tested against the
paper's literal D-H product in tests/paper) and the unlimited solution. The paper's printed IK
equations are checked in tests/paper/test_errata.py; the compiled kernel against its NumPy
twin in tests/_backend/test_ik.py.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from redkin import BRANCHES, Arm, Status, describe
from redkin.kinematics import forward
from conftest import ALL_IK_ARMS as ALL_ARMS, IK_ARMS as ARMS, PI, TAU, WIDE, angdiff, angle, joint_angles
from conftest import ik_edge_inputs as edge_inputs


def check_valid_branches(arm, sol, p, eps, tol=1e-12):
    """Every valid branch reaches p, has q2+q3+q4 = eps (mod 2 pi) and obeys its branch's signs."""
    x, y = p[0], p[1]
    for k, (base, elbow) in enumerate(BRANCHES):
        q = sol.q[k]
        if not sol.ok[k]:
            assert np.all(np.isnan(q)), (k, q)
            continue
        assert np.all(np.isfinite(q))
        lo, hi = arm.limits[:, 0], arm.limits[:, 1]
        assert np.all(q >= lo) and np.all(q <= hi), (k, q)
        assert abs(angdiff(q[1] + q[2] + q[3], eps)) <= 1e-12
        err = np.linalg.norm(arm.position(q) - p)
        assert err <= tol, f"branch {(base, elbow)}: |position(q) - p| = {err:.3g} m"
        m = forward.planar_position(arm, q)[0]
        if base > 0:
            assert m >= -tol
            if not sol.status[k] & Status.BASE_AXIS:
                assert abs(angdiff(q[0], math.atan2(y, x))) <= 1e-12
        else:
            assert m <= tol
            if not sol.status[k] & Status.BASE_AXIS:
                assert abs(angdiff(q[0], math.atan2(y, x) + PI)) <= 1e-12
        q3 = angdiff(q[2], 0.0)                          # in (-pi, pi], whatever the limit window
        if elbow > 0:
            assert q3 >= 0
        else:
            assert q3 <= 0 or q3 == PI                   # -pi wraps to pi (fully folded)


# -- round trip: ik contains the configuration that produced the target -------------------------
@given(name=st.sampled_from(sorted(ARMS)), data=st.data())
def test_ik_all_contains_the_generating_q(name, data):
    arm = ARMS[name]
    q = data.draw(joint_angles(arm.limits[:, 0], arm.limits[:, 1]), label="q")
    m = forward.planar_position(arm, q)[0]
    assume(abs(m) > 1e-6 and abs(math.sin(q[2])) > 1e-3)     # well-conditioned q1 and q3
    p = arm.position(q)
    eps = q[1] + q[2] + q[3]
    sol = arm.ik_all(p, eps)
    found = [k for k in range(4) if sol.ok[k] and np.all(np.abs(angdiff(sol.q[k], q)) < 1e-8)]
    assert found, f"q={q} not among {sol}"
    base, elbow = BRANCHES[found[0]]
    assert base == (1 if m > 0 else -1) and elbow == (1 if angdiff(q[2], 0) > 0 else -1)
    check_valid_branches(arm, sol, p, eps)


@given(name=st.sampled_from(sorted(ARMS)), q=joint_angles(), eps=angle(-10, 10))
def test_every_valid_branch_reaches_target(name, q, eps):
    """Targets from random q (so mostly reachable), with an unrelated eps: often out of reach."""
    arm = ARMS[name]
    p = arm.position(q)
    check_valid_branches(arm, arm.ik_all(p, eps), p, eps)


def test_every_valid_branch_reaches_target_batch(rng):
    for arm in ARMS.values():
        q = rng.uniform(-PI, PI, size=(300, 4))
        p = arm.position(q)
        eps = rng.uniform(-PI, PI, size=300)
        sol = arm.ik_all(p, eps)
        assert sol.ok.sum() > 50                   # the check below is not vacuous
        for i in range(300):
            check_valid_branches(arm, type(sol)(sol.q[i], sol.ok[i], sol.status[i], BRANCHES), p[i], eps[i])


def test_ik_round_trip_batch_recovers_q(rng):
    arm = ARMS["paper"]
    q = rng.uniform(-PI, PI, size=(2000, 4))
    sol = arm.ik_all(arm.position(q), q[:, 1:].sum(-1))
    m = forward.planar_position(arm, q)[:, 0]
    k = 2 * (m < 0) + (q[:, 2] < 0)                # index of the branch in BRANCHES order
    got = sol.q[np.arange(2000), k]
    assert np.all(sol.ok[np.arange(2000), k])
    good = (np.abs(m) > 1e-6) & (np.abs(np.sin(q[:, 2])) > 1e-3)
    assert np.abs(angdiff(got[good], q[good])).max() < 1e-9


# -- ik vs ik_all, single branch API ----------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(ALL_ARMS))
def test_ik_equals_matching_ik_all_column(name):
    arm = ALL_ARMS[name]
    P, E, H1, H2 = edge_inputs()
    full = arm.ik_all(P, E, q1_hint=H1, q2_hint=H2)
    assert full.branches == BRANCHES
    for k, (base, elbow) in enumerate(BRANCHES):
        one = arm.ik(P, E, base=base, elbow=elbow, q1_hint=H1, q2_hint=H2)
        assert one.branches == ((base, elbow),)
        assert one.q.shape == (len(P), 4) and one.ok.shape == (len(P),)
        np.testing.assert_allclose(one.q, full.q[:, k], rtol=0, atol=1e-15)
        np.testing.assert_array_equal(one.status, full.status[:, k])
        np.testing.assert_array_equal(one.ok, full.ok[:, k])


@pytest.mark.parametrize("name", sorted(ALL_ARMS))
def test_edge_inputs_satisfy_branch_checks(name):
    arm = ALL_ARMS[name]
    P, E, H1, H2 = edge_inputs()
    sol = arm.ik_all(P, E, q1_hint=H1, q2_hint=H2)
    for i in range(len(P)):
        one = type(sol)(sol.q[i], sol.ok[i], sol.status[i], BRANCHES)
        check_valid_branches(arm, one, P[i], E[i])


@pytest.mark.parametrize("name", sorted(ALL_ARMS))
def test_single_target_equals_batch_row(name):
    """One target with scalar eps and hints (a fast path) gives the batch's row."""
    arm = ALL_ARMS[name]
    P, E, H1, H2 = edge_inputs()
    batch = arm.ik_all(P, E, q1_hint=H1, q2_hint=H2)
    for i in range(len(P)):
        one = arm.ik_all(P[i].tolist(), float(E[i]), q1_hint=float(H1[i]), q2_hint=float(H2[i]))
        assert one.q.shape == (4, 4) and one.status.shape == (4,)
        np.testing.assert_array_equal(one.status, batch.status[i])
        np.testing.assert_allclose(one.q, batch.q[i], rtol=0, atol=1e-15)
        for k, (b, e) in enumerate(BRANCHES):
            single = arm.ik(P[i], E[i], base=b, elbow=e, q1_hint=H1[i], q2_hint=H2[i])
            assert single.q.shape == (4,) and single.ok.shape == ()
            np.testing.assert_allclose(single.q, batch.q[i, k], rtol=0, atol=1e-15)
            assert single.status == batch.status[i, k]


def test_angles_wrapped_to_half_open_interval():
    """With limits [-pi, pi] every returned angle is in (-pi, pi] (module docstring): a target
    just below the negative x axis has atan2(y, x) = -pi in floating point and must come back
    as q1 = +pi (the NumPy twin: tests/_backend/test_ik.py)."""
    arm = ARMS["paper"]
    q = np.array([-PI, 0.3, 0.5, -0.4])
    P = np.array([[-0.5, -1e-17, 0.3], [-0.5, -1e-300, 0.3], arm.position(q), [-0.45, -0.0, 0.35]])
    sol = arm.ik_all(P, 0.3)
    v = sol.q[sol.ok]
    assert v.size and np.all(v > -PI) and np.all(v <= PI), sol.q[..., 0]
    np.testing.assert_array_equal(sol.q[:, :2, 0], PI)



# -- joint limits ------------------------------------------------------------------------------
def test_lwa_limits_against_unlimited_solution(rng):
    free, lwa = ARMS["paper"], ARMS["lwa"]
    q = rng.uniform(-PI, PI, size=(3000, 4))
    P = free.position(q)
    E = rng.uniform(-PI, PI, size=3000)
    su, sl = free.ik_all(P, E), lwa.ik_all(P, E)
    lo, hi = lwa.limits[:, 0], lwa.limits[:, 1]
    reach = Status.TOO_FAR | Status.TOO_NEAR
    np.testing.assert_array_equal(sl.status & reach, su.status & reach)
    outside = su.ok[..., None] & ((su.q < lo) | (su.q > hi))            # (N, 4 branches, 4 joints)
    bits = np.array([int(Status.Q1_LIMIT), int(Status.Q2_LIMIT), int(Status.Q3_LIMIT), int(Status.Q4_LIMIT)])
    expected_bits = (outside * bits).sum(-1)
    np.testing.assert_array_equal(sl.status & bits.sum(), expected_bits)
    inside = su.ok & ~outside.any(-1)
    assert inside.sum() > 500 and (su.ok & outside.any(-1)).sum() > 500   # both cases occur
    np.testing.assert_array_equal(sl.ok, inside)
    np.testing.assert_array_equal(sl.q[inside], su.q[inside])
    assert np.all(np.isnan(sl.q[~sl.ok]))
    v = sl.q[sl.ok]
    assert np.all((v >= lo) & (v <= hi))
    # the pitch-joint bits all occur here (q1's: test_lwa_q1_limit_excludes_pi), each described
    for j, b in enumerate(bits):
        assert j == 0 or np.any(sl.status & b)
        assert f"q{j + 1} outside its limits" in describe(b)


def test_lwa_q1_limit_excludes_pi():
    """LWA's base joint stops at +-3.1415 < pi: the base=-1 branch of a target on +x needs q1 = pi."""
    lwa, free = ARMS["lwa"], ARMS["paper"]
    p = [0.15, 0.0, 0.5]
    sol = lwa.ik_all(p, 0.5)
    for k in (2, 3):
        assert not sol.ok[k] and sol.status[k] & Status.Q1_LIMIT
    assert not np.any(sol.status[:2] & Status.Q1_LIMIT)
    ref = free.ik_all(p, 0.5)
    assert ref.ok[2:].all() and ref.q[2, 0] == PI and ref.q[3, 0] == PI


def test_wide_limits_return_equivalent_angle_inside(rng):
    q = rng.uniform(-PI, PI, size=(2000, 4))
    P = ARMS["paper"].position(q)
    E = rng.uniform(-PI, PI, size=2000)
    su, sw = ARMS["paper"].ik_all(P, E), WIDE.ik_all(P, E)
    lo, hi = WIDE.limits[:, 0], WIDE.limits[:, 1]
    reach = Status.TOO_FAR | Status.TOO_NEAR
    np.testing.assert_array_equal(sw.status & reach, su.status & reach)
    # joints 1, 2, 4 have 2 pi windows (every angle has an equivalent inside); joint 3's window
    # [pi/2, 3 pi/2] holds exactly the unlimited q3 with |q3| >= pi/2
    np.testing.assert_array_equal(sw.ok, su.ok & (np.abs(np.nan_to_num(su.q[..., 2])) >= PI / 2))
    ok = sw.ok
    np.testing.assert_allclose(angdiff(sw.q[ok], su.q[ok]), 0, atol=1e-12)
    v = sw.q[ok]
    assert np.all((v >= lo) & (v <= hi))
    # q4 in [0, 2 pi]: a negative unlimited q4 comes back as q4 + 2 pi
    neg = ok & (su.q[..., 3] < 0)
    assert neg.sum() > 100
    np.testing.assert_allclose(sw.q[neg][:, 3], su.q[neg][:, 3] + TAU, atol=1e-12)
    # q3 in [pi/2, 3 pi/2]: the elbow-down branch comes back as q3 + 2 pi in [pi, 3 pi/2]
    down = ok & (su.q[..., 2] < 0)
    assert down.sum() > 50
    np.testing.assert_allclose(sw.q[down][:, 2], su.q[down][:, 2] + TAU, atol=1e-12)
    # q3 outside the window (|q3| < pi/2) is invalid with the q3 bit
    bad = su.ok & (np.abs(su.q[..., 2]) < PI / 2 - 1e-9)
    assert bad.sum() > 100
    assert np.all(sw.status[bad] & Status.Q3_LIMIT) and not np.any(sw.ok[bad])
    # and the configurations still reach their targets
    k = np.nonzero(ok)
    np.testing.assert_allclose(WIDE.position(sw.q[k]), P[k[0]], atol=1e-12)


def test_limit_window_of_4pi_returns_wrapped_values(rng):
    arm = Arm(0.3, (0.3, 0.3, 0.2), limits=[(-TAU, TAU)] * 4)
    P = ARMS["paper"].position(rng.uniform(-PI, PI, size=(200, 4)))
    a, b = arm.ik_all(P, 0.3), ARMS["paper"].ik_all(P, 0.3)
    np.testing.assert_array_equal(a.status, b.status)
    np.testing.assert_array_equal(a.q, b.q)


def test_solution_on_a_limit_is_valid():
    """A joint exactly at its limit is inside (limits are inclusive)."""
    lwa = ARMS["lwa"]
    q = np.array([0.2, 1.97, -1.0, 0.5])
    sol = lwa.ik(lwa.position(q), q[1:].sum(), base=+1, elbow=-1)
    assert sol.ok and sol.q[1] <= 1.97 and sol.q[1] == pytest.approx(1.97, abs=1e-12)


# -- edge cases -------------------------------------------------------------------------------
def test_base_axis_q1_from_hint():
    arm = ARMS["paper"]
    p = np.array([0.0, 0.0, 0.7])
    for hint, expect in ((0.9, 0.9), (None, 0.0), (-2.5, -2.5)):
        sol = arm.ik_all(p, 0.4, q1_hint=hint)
        assert sol.ok.all()
        assert np.all(sol.status & Status.BASE_AXIS)
        np.testing.assert_allclose(sol.q[:2, 0], expect, atol=1e-15)
        np.testing.assert_allclose(angdiff(sol.q[2:, 0], expect + PI), 0, atol=1e-15)
        np.testing.assert_allclose(arm.position(sol.q), np.broadcast_to(p, (4, 3)), atol=1e-12)
    assert describe(sol.status[0]).startswith("ok; target on the base axis")


def test_base_axis_hint_broadcast():
    arm = ARMS["paper"]
    hints = np.array([-1.0, 0.0, 2.0])
    sol = arm.ik_all([0.0, 0.0, 0.6], -0.2, q1_hint=hints)
    assert sol.q.shape == (3, 4, 4)
    np.testing.assert_allclose(sol.q[:, 0, 0], hints)
    off = arm.ik_all([1e-3, 0.0, 0.6], -0.2, q1_hint=hints)      # off the axis the hint is ignored
    np.testing.assert_allclose(off.q[:, 0, 0], 0.0, atol=1e-15)
    assert not np.any(off.status & Status.BASE_AXIS)


@pytest.mark.parametrize("m", [1, 2, 5000])
def test_one_hint_for_a_batch(m):
    """One hint value for a batch (the kernel reads it as one value, not an array of m) on the base axis and with the
    wrist at the shoulder: q1 and q2 are that value on every row, as one target gives; m = 5000 runs the parallel
    kernel."""
    arm = ARMS["paper"]
    l1, l4 = arm.base_height, arm.links[2]
    p = np.array([[0.0, 0.0, 0.7], [l4 * math.cos(0.4), 0.0, l1 + l4 * math.sin(0.4)]])[np.arange(m) % 2]
    sol = arm.ik_all(p, np.full(m, 0.4), q1_hint=0.9, q2_hint=-2.9)
    assert sol.q.flags.writeable and sol.status.flags.writeable
    axis, shoulder = np.arange(m) % 2 == 0, np.arange(m) % 2 == 1
    assert np.all(sol.status[axis] & Status.BASE_AXIS)
    np.testing.assert_allclose(sol.q[axis][:, :2, 0], 0.9, atol=1e-15)
    assert np.all(sol.status[shoulder][:, :2] & Status.SHOULDER)
    np.testing.assert_allclose(sol.q[shoulder][:, :2, 1], -2.9, atol=1e-15)
    for i in range(min(m, 2)):
        one = arm.ik_all(p[i].tolist(), 0.4, q1_hint=0.9, q2_hint=-2.9)
        np.testing.assert_array_equal(sol.q[i], one.q)
        np.testing.assert_array_equal(sol.status[i], one.status)


@pytest.mark.parametrize("phi,eps", [(0.0, 0.0), (1.1, 0.4), (-2.0, -1.2), (3.0, 1.5)])
def test_wrist_at_shoulder_q2_from_hint(phi, eps):
    arm = ARMS["paper"]
    l1, l4 = arm.base_height, arm.links[2]
    p = np.array([l4 * math.cos(eps) * math.cos(phi), l4 * math.cos(eps) * math.sin(phi), l1 + l4 * math.sin(eps)])
    for hint in (0.7, -2.9, None):
        sol = arm.ik_all(p, eps, q2_hint=hint)
        for k in (0, 1):                       # base +1: x'' = +l4 cos eps puts C on A
            assert sol.ok[k] and sol.status[k] & Status.SHOULDER
            assert sol.q[k, 2] == pytest.approx(PI)
            assert sol.q[k, 1] == pytest.approx(0.0 if hint is None else hint)
            assert np.linalg.norm(arm.position(sol.q[k]) - p) <= 1e-12
            assert abs(angdiff(sol.q[k, 1:].sum(), eps)) <= 1e-12
        assert not np.any(sol.status[2:] & Status.SHOULDER)
    assert "wrist at the shoulder" in describe(sol.status[0])


def test_shoulder_hint_broadcast():
    arm = ARMS["paper"]
    hints = np.array([[0.1], [0.2], [-0.3]])
    sol = arm.ik_all([0.2, 0.0, 0.3], np.zeros(2), q2_hint=hints)
    assert sol.q.shape == (3, 2, 4, 4)
    np.testing.assert_allclose(sol.q[:, :, 0, 1], np.broadcast_to(hints, (3, 2)))


def test_full_stretch_is_valid(rng):
    for arm in ARMS.values():
        q = rng.uniform(-1.0, 1.0, size=(200, 4))
        q[:, 2] = 0.0
        P, E = arm.position(q), q[:, 1:].sum(-1)
        sol = arm.ik_all(P, E)
        m = forward.planar_position(arm, q)[:, 0]
        k = np.where(m > 0, 0, 2)
        for e in (0, 1):                        # both elbow branches are the straight arm
            got = sol.q[np.arange(200), k + e]
            assert np.all(sol.ok[np.arange(200), k + e]) and np.all(np.isfinite(got))
            assert np.abs(got[:, 2]).max() < 1e-6
            assert np.abs(arm.position(got) - P).max() <= 1e-12


def test_reach_boundary_rounding_tolerance():
    """Beyond the stretched reach by rounding is still valid; beyond it by 1e-9 m is not."""
    arm = ARMS["paper"]
    for scale, ok in ((1 + 4e-16, True), (1 + 1e-9, False)):
        p = np.array([0.2 + 0.6 * scale, 0.0, 0.3])        # eps = 0: wrist at 0.6 * scale from A
        sol = arm.ik(p, 0.0)
        assert bool(sol.ok) is ok
        if ok:
            assert np.all(np.isfinite(sol.q)) and np.linalg.norm(arm.position(sol.q) - p) < 1e-12
        else:
            assert sol.status & Status.TOO_FAR and np.all(np.isnan(sol.q))


def test_fully_folded_is_valid(rng):
    """l2 != l3: fully folded (|cos q3| = 1) is the inner reach boundary; valid, no NaN."""
    arm = ARMS["asym"]
    for q3 in (PI, -PI):
        q = rng.uniform(-1.0, 1.0, size=(200, 4))
        q[:, 2] = q3
        P, E = arm.position(q), q[:, 1:].sum(-1)
        sol = arm.ik_all(P, E)
        m = forward.planar_position(arm, q)[:, 0]
        k = np.where(m > 0, 0, 2)
        for e in (0, 1):
            got = sol.q[np.arange(200), k + e]
            assert np.all(sol.ok[np.arange(200), k + e]) and np.all(np.isfinite(got))
            assert np.abs(angdiff(got[:, 2], PI)).max() < 1e-6
            assert np.abs(arm.position(got) - P).max() <= 1e-12


def test_out_of_reach_is_reported_not_raised():
    arm = ARMS["paper"]
    far = arm.ik_all([2.0, 0.0, 0.3], 0.0)
    assert not far.ok.any() and np.all(far.status & Status.TOO_FAR) and np.all(np.isnan(far.q))
    assert describe(far.status[0]).startswith("out of reach: wrist farther")
    one = arm.ik([2.0, 0.0, 0.3], 0.0, base=-1, elbow=-1)
    assert not one.ok and np.isnan(one.q).all()
    # per branch: r = 0.5, eps = 0 -> base +1 wrist at 0.3 from A, base -1 at 0.7 > l2 + l3
    mixed = arm.ik_all([0.5, 0.0, 0.3], 0.0)
    assert mixed.ok.tolist() == [True, True, False, False]
    assert mixed.status.tolist()[2:] == [Status.TOO_FAR] * 2
    near = ARMS["asym"].ik_all([0.15, 0.0, 0.25], 0.0)     # wrist exactly at A, |l2 - l3| = 0.15
    assert near.ok.tolist() == [False, False, True, True]
    assert np.all(near.status[:2] & Status.TOO_NEAR) and np.all(np.isnan(near.q[:2]))
    assert describe(near.status[0]).startswith("out of reach: wrist nearer")


@pytest.mark.parametrize("p,eps,hints", [
    ([np.nan, 0, 0.3], 0.0, {}), ([0.3, np.inf, 0.3], 0.0, {}), ([0.3, 0, -np.inf], 0.0, {}),
    ([0.3, 0, 0.3], np.nan, {}), ([0.3, 0, 0.3], [0.0, np.inf], {}),
    ([0.3, 0, 0.3], 0.0, {"q1_hint": np.nan}), ([0.3, 0, 0.3], 0.0, {"q2_hint": np.inf}),
    (0.5, 0.0, {}), ([0.3, 0.3], 0.0, {}), ([0.3, 0, 0.3, 0], 0.0, {}), (np.zeros((3, 2)), 0.0, {}),
    (np.zeros((5, 3)), np.zeros(4), {}), ([0.3, 0, 0.3], np.zeros(3), {"q1_hint": np.zeros(2)}),
])
def test_bad_input_raises(p, eps, hints):
    arm = ARMS["paper"]
    with pytest.raises(ValueError):
        arm.ik_all(p, eps, **hints)
    with pytest.raises(ValueError):
        arm.ik(p, eps, **hints)


@pytest.mark.parametrize("base,elbow", [(0, 1), (1, 0), (2, 1), (1, -2), ("1", 1), (None, 1), (1, 0.5)])
def test_bad_branch_raises(base, elbow):
    with pytest.raises(ValueError):
        ARMS["paper"].ik([0.45, 0, 0.35], -1.0, base=base, elbow=elbow)


# -- describe and IKSolution ------------------------------------------------------------------
def test_describe_texts():
    assert describe(Status.OK) == "ok"
    assert describe(0) == "ok"
    assert describe(Status.BASE_AXIS) == "ok; target on the base axis: q1 free, taken from the hint"
    assert describe(Status.SHOULDER) == "ok; wrist at the shoulder: q2 free, taken from the hint"
    assert describe(Status.BASE_AXIS | Status.SHOULDER).count(";") == 2
    assert describe(Status.TOO_FAR) == "out of reach: wrist farther than l2+l3 from the shoulder"
    assert describe(Status.TOO_NEAR) == "out of reach: wrist nearer than |l2-l3| to the shoulder"
    assert describe(Status.Q2_LIMIT | Status.Q4_LIMIT) == "q2 outside its limits; q4 outside its limits"
    assert describe(Status.BASE_AXIS | Status.Q1_LIMIT) == (
        "target on the base axis: q1 free, taken from the hint; q1 outside its limits")
    assert describe(np.uint8(Status.Q3_LIMIT)) == "q3 outside its limits"


def test_solution_reasons_and_repr():
    arm = ARMS["lwa"]
    p = arm.position([0.0, 0.5, -1.0, 0.3])
    sol = arm.ik_all(p, -0.2)
    r = sol.reasons()
    assert r.shape == (4,) and r.tolist()[:2] == ["ok", "ok"] and r[2].startswith("out of reach")
    text = repr(sol)
    assert text.count("\n") == 5 and "(+1, +1)" in text and "(-1, -1)" in text and "out of reach" in text
    assert "q1 outside its limits" in arm.ik_all([0.15, 0.0, 0.5], 0.5).reasons()[2]
    batch = arm.ik_all(np.tile(p, (3, 1)), -0.2)
    assert batch.reasons().shape == (3, 4)
    assert "valid=6/12" in repr(batch)
    assert sol.status.dtype == np.uint8 and sol.ok.dtype == bool


# -- broadcasting ---------------------------------------------------------------------------
def test_broadcasting_shapes_and_values(rng):
    arm = ARMS["paper"]
    P = arm.position(rng.uniform(-PI, PI, size=(5, 4)))
    E, E4 = rng.uniform(-1, 1, size=3), rng.uniform(-1, 1, size=4)
    cases = [  # (p, eps), broadcast shape, idx -> (p, eps) of that element
        ((P, 0.3), (5,), lambda i: (P[i[0]], 0.3)),
        ((P[0], E), (3,), lambda i: (P[0], E[i[0]])),
        ((P[0], E4), (4,), lambda i: (P[0], E4[i[0]])),
        ((P[:, None], E), (5, 3), lambda i: (P[i[0]], E[i[1]])),
        ((P[0], 0.3), (), lambda i: (P[0], 0.3)),
    ]
    for (p, e), shape, pick in cases:
        sol = arm.ik_all(p, e)
        assert sol.q.shape == shape + (4, 4) and sol.ok.shape == shape + (4,) and sol.status.shape == shape + (4,)
        one = arm.ik(p, e, base=-1, elbow=1)
        assert one.q.shape == shape + (4,) and one.ok.shape == shape
        for idx in np.ndindex(*shape):
            ref = arm.ik_all(*pick(idx))
            np.testing.assert_array_equal(sol.q[idx], ref.q)
            np.testing.assert_array_equal(sol.status[idx], ref.status)
            np.testing.assert_array_equal(one.q[idx], ref.q[2])
    hints = np.array([0.1, 0.2, 0.3])
    sol = arm.ik_all([0.0, 0.0, 0.6], 0.2, q1_hint=hints)        # hints broadcast against a single target
    assert sol.q.shape == (3, 4, 4)
    empty = arm.ik_all(np.zeros((0, 3)), 0.0)
    assert empty.q.shape == (0, 4, 4) and empty.ok.shape == (0, 4)


# -- known defect: accuracy near the shoulder singularity --------------------------------------
def test_ik_accuracy_near_shoulder():
    """Wrist 3e-7..3e-9 m from the shoulder (l2 = l3): every valid branch must still reach p
    to 1e-12 m. There cos q3 = (S^2 - l2^2 - l3^2) / (2 l2 l3) rounds to -1; before 9f56721
    the arccos-based solver returned the folded arm (C = A) and missed p by about S
    (3e-9 m at pi - q3 = 1e-8)."""
    arm = ARMS["paper"]
    errors = {}
    for d in (1e-6, 1e-7, 1e-8):
        q = np.array([0.3, 0.4, PI - d, 0.5])
        p = arm.position(q)
        sol = arm.ik_all(p, q[1:].sum())
        assert sol.ok.all()
        errors[d] = max(np.linalg.norm(arm.position(sol.q[k]) - p) for k in range(4))
    assert max(errors.values()) <= 1e-12, f"max |position(ik) - p| by pi - q3: {errors}"


def test_hints_outside_pi_are_wrapped():
    """A hint of 5 rad for a free joint comes back as the equivalent angle in (-pi, pi]."""
    arm = ARMS["paper"]
    axis = arm.ik_all([0.0, 0.0, 0.7], 0.4, q1_hint=5.0)
    assert axis.ok.all()
    np.testing.assert_allclose(axis.q[:2, 0], 5.0 - TAU, atol=1e-12)
    shoulder = arm.ik_all([0.2, 0.0, 0.3], 0.0, q2_hint=-5.0)
    assert shoulder.ok[:2].all() and np.all(shoulder.status[:2] & Status.SHOULDER)
    np.testing.assert_allclose(shoulder.q[:2, 1], -5.0 + TAU, atol=1e-12)
    np.testing.assert_allclose(arm.position(shoulder.q[:2]), [[0.2, 0.0, 0.3]] * 2, atol=1e-12)
