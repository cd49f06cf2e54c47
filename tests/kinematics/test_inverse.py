"""Closed-form inverse kinematics (paper eqs. 19-39, corrected; docs/errata.md E4-E7).

The reference for every check is forward kinematics (eq. 12, itself tested
against the literal D-H product in test_dh.py) and the unlimited solution; the
Numba kernel and its NumPy twin are checked against each other.
"""
from __future__ import annotations

import importlib.util
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import redkin
import redkin._backend.ik as K
from redkin import BRANCHES, Arm, Status, describe
from redkin.kinematics import forward, inverse
from conftest import PI, TAU, angdiff, angle, joint_angles

NAN = math.nan
ARMS = {
    "paper": redkin.powercube(),
    "lwa": redkin.powercube("lwa"),
    "asym": Arm(0.25, (0.40, 0.25, 0.15), name="asym"),
}
#: Wider-than-(-pi, pi] and off-centre windows: equivalent angles must be returned inside them.
WIDE = Arm(0.30, (0.30, 0.30, 0.20), limits=[(0, TAU), (-TAU, 0), (PI / 2, 3 * PI / 2), (0, TAU)],
           name="wide")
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
def edge_inputs():
    """(p, eps, q1 hint, q2 hint) rows covering every status of the paper arm and the others."""
    rows = [
        ([0.0, 0.0, 0.7], 0.4, 0.9, 0.0),           # base axis
        ([-0.0, 0.0, 0.5], -0.3, 0.0, 0.0),         # base axis, negative zero
        ([0.2, 0.0, 0.3], 0.0, 0.0, 0.7),           # wrist exactly at the shoulder (base +1)
        ([0.2 * math.cos(0.4) * math.cos(1.1), 0.2 * math.cos(0.4) * math.sin(1.1),
          0.3 + 0.2 * math.sin(0.4)], 0.4, 0.0, -2.0),    # wrist at the shoulder up to rounding
        ([0.0, 0.0, 0.3 + 0.2], PI / 2, 0.5, 0.4),  # base axis and shoulder
        ([0.8, 0.0, 0.3], 0.0, 0.0, 0.0),           # full stretch
        ([0.0, 0.0, 1.1], PI / 2, 0.0, 0.0),        # full stretch, straight up (base axis)
        ([2.0, 0.0, 0.3], 0.0, 0.0, 0.0),           # too far
        ([0.5, 0.0, 0.3], 0.0, 0.0, 0.0),           # base -1 too far only
        ([0.3, -0.4, 0.1], 25.0, 0.0, 0.0),         # large eps
        ([-0.3, 0.2, 0.6], -17.0, 0.0, 0.0),
        ([0.1, 0.1, -0.2], -PI, 0.0, 0.0),
        ([0.15, 0.0, 0.25], 0.0, 0.0, 0.0),         # asym: wrist at A, too near (base +1)
        ([0.0, 0.35, 0.25], 0.0, 0.0, 0.0),
        ([0.35, 0.0, 0.3 - 0.35], -PI / 2, 0.0, 0.0),
    ]
    rng = np.random.default_rng(7)
    for _ in range(40):
        rows.append((rng.uniform(-0.9, 0.9, 3).tolist(), float(rng.uniform(-4, 4)),
                     float(rng.uniform(-PI, PI)), float(rng.uniform(-PI, PI))))
    for arm in ARMS.values():                        # stretched and folded targets of each arm
        for q3 in (0.0, PI, -PI):
            q = np.array([0.7, 0.3, q3, -0.9])
            rows.append((arm.position(q).tolist(), float(q[1] + q[2] + q[3]), 0.0, 0.0))
    P = np.array([r[0] for r in rows], float)
    return P, np.array([r[1] for r in rows]), np.array([r[2] for r in rows]), np.array([r[3] for r in rows])


ALL_ARMS = {**ARMS, "wide": WIDE}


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
    # the module function and the method agree
    np.testing.assert_array_equal(inverse.ik_all(arm, P, E, H1, H2).status, full.status)


@pytest.mark.parametrize("name", sorted(ALL_ARMS))
def test_edge_inputs_satisfy_branch_checks(name):
    arm = ALL_ARMS[name]
    P, E, H1, H2 = edge_inputs()
    sol = arm.ik_all(P, E, q1_hint=H1, q2_hint=H2)
    for i in range(len(P)):
        one = type(sol)(sol.q[i], sol.ok[i], sol.status[i], BRANCHES)
        check_valid_branches(arm, one, P[i], E[i])


# -- Numba kernel vs NumPy twin ---------------------------------------------------------------
needs_numba = pytest.mark.skipif(importlib.util.find_spec("numba") is None or bool(os.environ.get("REDKIN_NO_NUMBA")),
                                 reason="Numba kernel not in use: the comparison would be NumPy against itself")


def kernel_and_numpy(arm, P, E, H1, H2, branch=None):
    """(Q, status) of the public API (the Numba kernel when present) and of the NumPy twin
    ``redkin._backend.ik.ik_numpy`` on the same inputs: P (N, 3); E, H1, H2 (N,)."""
    P, E, H1, H2 = (np.ascontiguousarray(v, dtype=float) for v in (P, E, H1, H2))
    if branch is None:
        sol = arm.ik_all(P, E, q1_hint=H1, q2_hint=H2)
        kern = sol.q, sol.status
        bases, elbows = [1.0, -1.0], [1.0, -1.0]
    else:
        sol = arm.ik(P, E, base=branch[0], elbow=branch[1], q1_hint=H1, q2_hint=H2)
        kern = sol.q[:, None], sol.status[:, None]
        bases, elbows = [float(branch[0])], [float(branch[1])]
    return kern, solve_numpy(arm, P, E, H1, H2, np.array(bases), np.array(elbows))


def solve_numpy(arm, P, E, H1, H2, bases, elbows):
    """The NumPy twin of the IK kernel on targets P (N, 3)."""
    X, Y, Z = (np.ascontiguousarray(P[:, j]) for j in range(3))
    return K.ik_numpy(arm.packed, X, Y, Z, E, H1, H2, bases, elbows)


REACH = int(Status.TOO_FAR | Status.TOO_NEAR)


def assert_agree(arm, kern, nump):
    """Same statuses, same NaNs, same angles to 1e-12 rad, same end points to 1e-12 m.

    Where |sin q3| < 1e-6 (arm stretched or folded) q3 = +-acos(c3) turns one ulp of c3 into
    ~1e-8 rad, so two correct evaluations in a different order may differ by that much; there
    the angles are compared to 1e-7 rad and the end points still to 1e-12 m.
    """
    (Qk, Sk), (Qn, Sn) = kern, nump
    np.testing.assert_array_equal(Sk, Sn)
    np.testing.assert_array_equal(np.isnan(Qk), np.isnan(Qn))
    valid = ~np.isnan(Qn[..., 0])
    qk, qn = Qk[valid], Qn[valid]
    d = np.abs(angdiff(qk, qn))
    ill = np.abs(np.sin(qn[:, 2])) < 1e-6
    assert d[~ill].max(initial=0) <= 1e-12, f"max angle difference {d[~ill].max():.3g} rad"
    assert d[ill].max(initial=0) <= 1e-7, f"max angle difference (stretched/folded) {d[ill].max():.3g} rad"
    # stored values, not only angles (the +-pi representation: test_angles_wrapped_to_half_open_interval)
    same = ~ill[:, None] & (np.abs(angdiff(qn, PI)) > 1e-9)
    np.testing.assert_allclose(qk[same], qn[same], rtol=0, atol=1e-12)
    np.testing.assert_allclose(arm.position(qk), arm.position(qn), rtol=0, atol=1e-12)


@needs_numba
@pytest.mark.parametrize("name", sorted(ALL_ARMS))
@pytest.mark.parametrize("size", ["serial", "parallel"])
def test_numba_and_numpy_agree_on_edge_inputs(name, size):
    arm = ALL_ARMS[name]
    P, E, H1, H2 = edge_inputs()
    if size == "parallel":                   # a batch above the serial threshold
        n = max(getattr(inverse, "_SMALL", 256), 1000) + 1
        reps = n // len(P) + 1
        P, E, H1, H2 = (np.concatenate([v] * reps) for v in (P, E, H1, H2))
    assert_agree(arm, *kernel_and_numpy(arm, P, E, H1, H2))
    for branch in BRANCHES:                  # one branch at a time, as ik() asks
        assert_agree(arm, *kernel_and_numpy(arm, P, E, H1, H2, branch))


@needs_numba
def test_numba_and_numpy_agree_random(rng):
    for arm in ALL_ARMS.values():
        q = rng.uniform(-PI, PI, size=(3000, 4))
        P = arm.position(q) + rng.normal(scale=0.05, size=(3000, 3))
        E = rng.uniform(-2 * TAU, 2 * TAU, size=3000)
        H1, H2 = rng.uniform(-PI, PI, size=(2, 3000))
        assert_agree(arm, *kernel_and_numpy(arm, P, E, H1, H2))


#: Subnormal coordinates are tested apart: test_numba_and_numpy_agree_subnormal_target.
coord = st.floats(-1.2, 1.2, allow_nan=False, allow_subnormal=False)


@needs_numba
@given(name=st.sampled_from(sorted(ALL_ARMS)), p=st.tuples(coord, coord, coord), eps=angle(-10, 10),
       h1=angle(), h2=angle())
def test_numba_and_numpy_agree_property(name, p, eps, h1, h2):
    """Any target in a box around the workspace (hypothesis also tries tiny and boundary
    coordinates), any eps and hints: the two paths agree."""
    arm = ALL_ARMS[name]
    one = lambda v: np.array([v], float)                                   # noqa: E731
    assert_agree(arm, *kernel_and_numpy(arm, np.array([p], float), one(eps), one(h1), one(h2)))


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


@needs_numba
@pytest.mark.parametrize("name", sorted(ALL_ARMS))
def test_numpy_path_sets_no_limit_bits_when_out_of_reach(name):
    """An out-of-reach branch has no angles, so no joint can be outside its limits: the status
    is TOO_FAR or TOO_NEAR (plus BASE_AXIS) on both paths, as the kernel does."""
    arm = ALL_ARMS[name]
    P, E, H1, H2 = edge_inputs()
    (Qk, Sk), (Qn, Sn) = kernel_and_numpy(arm, P, E, H1, H2)
    limit_bits = 0xF0
    assert not np.any(Sk[(Sk & REACH) != 0] & limit_bits)
    assert not np.any(Sn[(Sn & REACH) != 0] & limit_bits), "NumPy path: limit bits on out-of-reach branches"
    assert_agree(arm, (Qk, Sk), (Qn, Sn))


@needs_numba
def test_numba_and_numpy_agree_near_shoulder():
    """The wrist 3e-9 m from the shoulder: both paths must give the same configuration."""
    arm = ARMS["paper"]
    q = np.array([0.3, 0.4, PI - 1e-8, 0.5])
    P = arm.position(q)[None]
    assert_agree(arm, *kernel_and_numpy(arm, P, np.array([q[1:].sum()]), np.zeros(1), np.zeros(1)))


@needs_numba
def test_numba_and_numpy_agree_tiny_offset_from_axis():
    """Targets a tiny (but non-zero) distance off the base axis: same status on both paths
    (x^2 + y^2 underflows to 0 below ~1.5e-154 m; hypot does not)."""
    arm = ARMS["paper"]
    P = np.array([[x, 0.0, 0.5] for x in (1e-155, 1e-200, 1e-300)] + [[0.0, -1e-200, 0.5], [1e-160, 1e-160, 0.5]])
    n = len(P)
    assert_agree(arm, *kernel_and_numpy(arm, P, np.full(n, 0.3), np.full(n, 0.7), np.zeros(n)))


def test_angles_wrapped_to_half_open_interval():
    """With limits [-pi, pi] every returned angle is in (-pi, pi] (module docstring): a target
    just below the negative x axis has atan2(y, x) = -pi in floating point and must come back
    as q1 = +pi, as the NumPy twin returns it."""
    arm = ARMS["paper"]
    q = np.array([-PI, 0.3, 0.5, -0.4])
    P = np.array([[-0.5, -1e-17, 0.3], [-0.5, -1e-300, 0.3], arm.position(q), [-0.45, -0.0, 0.35]])
    sol = arm.ik_all(P, 0.3)
    v = sol.q[sol.ok]
    assert v.size and np.all(v > -PI) and np.all(v <= PI), sol.q[..., 0]
    n = len(P)
    Qn, _ = solve_numpy(arm, P, np.full(n, 0.3), np.zeros(n), np.zeros(n), np.array([1.0, -1.0]), np.array([1.0, -1.0]))
    assert np.all(Qn[~np.isnan(Qn)] > -PI)


@needs_numba
def test_numba_and_numpy_agree_subnormal_target():
    """Targets a subnormal distance (< 2.2e-308 m) off the base axis: q1 = atan2(y, x) on both
    paths (here pi/4, 0.2914, 2.8966 and pi/4)."""
    arm = ARMS["paper"]
    P = np.array([[5e-324, 5e-324, 0.5], [1e-320, 3e-321, 0.5], [-4e-323, 1e-323, 0.5], [1e-310, 1e-310, 0.5]])
    n = len(P)
    assert_agree(arm, *kernel_and_numpy(arm, P, np.full(n, 0.3), np.zeros(n), np.zeros(n)))
    np.testing.assert_allclose(arm.ik_all(P, 0.3).q[:, 0, 0], np.arctan2(P[:, 1], P[:, 0]), rtol=0, atol=1e-12)


def test_no_numba_env_var_forces_numpy_and_agrees():
    """REDKIN_NO_NUMBA=1 at import selects the NumPy path; its results match this process's."""
    P, E, H1, H2 = edge_inputs()
    code = (
        "import sys, numpy as np, redkin, redkin._backend.ik as K\n"
        "assert getattr(K, 'ik_serial', None) is None and getattr(K, 'ik_parallel', None) is None\n"
        "d = np.load(sys.argv[1])\n"
        "s = redkin.powercube('lwa').ik_all(d['P'], d['E'], q1_hint=d['H1'], q2_hint=d['H2'])\n"
        "np.savez(sys.argv[1], q=s.q, status=s.status)\n"
    )
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "io.npz")
        np.savez(path, P=P, E=E, H1=H1, H2=H2)
        env = {**os.environ, "REDKIN_NO_NUMBA": "1"}
        subprocess.run([sys.executable, "-c", code, path], check=True, env=env, timeout=120)
        out = np.load(path)
        q, status = out["q"], out["status"]
    sol = ARMS["lwa"].ik_all(P, E, q1_hint=H1, q2_hint=H2)
    if getattr(K, "ik_serial", None) is None:
        np.testing.assert_array_equal(status, sol.status)
        np.testing.assert_array_equal(q, sol.q)
    else:
        assert_agree(ARMS["lwa"], (sol.q, sol.status), (q, status))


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
    assert text.count("\n") == 5 and "(1, 1)" in text and "(-1, -1)" in text and "out of reach" in text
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


# -- the paper's IK equations taken literally (docs/errata.md) ---------------------------------
def _random_configs(arm, n=1000, seed=0):
    q = np.random.default_rng(seed).uniform(-PI, PI, size=(n, 4))
    p = arm.position(q)
    m = forward.planar_position(arm, q)[:, 0]
    eps = q[:, 1:].sum(-1)
    l1, l4 = arm.base_height, arm.links[2]
    xw, yw = m - l4 * np.cos(eps), (p[:, 2] - l1) - l4 * np.sin(eps)      # wrist C in the arm plane
    return q, p, m, eps, xw, yw


def test_paper_eq35_and_eq19_arctan_lose_the_quadrant():
    """E4: q1 = arctan(y/x) (35) and phi = arctan(y'/x') (19) are off by pi when x < 0."""
    arm = ARMS["paper"]
    q, p, m, eps, xw, yw = _random_configs(arm)
    x, y = p[:, 0], p[:, 1]
    wrong = np.abs(angdiff(np.arctan(y / x), q[:, 0])) > 1e-9
    assert 0.4 < wrong.mean() < 0.6
    # atan2 with the base-branch sign is right everywhere
    q1 = np.where(m >= 0, np.arctan2(y, x), np.arctan2(y, x) + PI)
    assert np.abs(angdiff(q1, q[:, 0])).max() < 1e-9
    phi_wrong = np.abs(angdiff(np.arctan(yw / xw), np.arctan2(yw, xw))) > 1e-9
    np.testing.assert_array_equal(phi_wrong, xw < 0)
    # on the base axis arctan(0/0) is NaN; redkin takes q1 from the hint instead
    with np.errstate(invalid="ignore"):
        assert np.isnan(np.arctan(np.float64(0.0) / np.float64(0.0)))


def test_paper_eqs_30_31_literal_are_wrong():
    """E5: (30) uses arctan, (30)-(31) have -x'^2 + y'^2; corrected, (31) gives |q3| only."""
    arm = ARMS["paper"]
    l2, l3 = arm.links[:2]
    q, p, m, eps, xw, yw = _random_configs(arm)
    typo = (l2**2 + l3**2 - xw**2 + yw**2) / (2 * l2 * l3)
    q3_30 = PI - np.arctan(typo)
    assert np.abs(angdiff(q3_30, np.abs(q[:, 2]))).max() > 1.0
    with np.errstate(invalid="ignore"):
        q3_31 = PI - np.arccos(typo)
    assert np.isnan(q3_31).mean() > 0.3                    # argument outside [-1, 1]
    fixed = PI - np.arccos((l2**2 + l3**2 - xw**2 - yw**2) / (2 * l2 * l3))
    np.testing.assert_allclose(fixed, np.abs(q[:, 2]), atol=1e-6)     # = arccos(c3) = |q3|
    # the other elbow is -q3, paired with the other sign of eq. (28): q2 = phi - sign(q3) alpha
    alpha = np.arccos((xw**2 + yw**2 + l2**2 - l3**2) / (2 * np.hypot(xw, yw) * l2))   # eq. (27)
    q2 = np.arctan2(yw, xw) - np.sign(q[:, 2]) * alpha
    assert np.abs(angdiff(q2, q[:, 1])).max() < 1e-6


def test_paper_eq32_is_not_the_redundant_angle():
    """E6: eps = arctan(y''/x'') (32) is the direction of AD, not q2 + q3 + q4 (33)."""
    arm = ARMS["paper"]
    q, p, m, eps, xw, yw = _random_configs(arm)
    n = p[:, 2] - arm.base_height
    d = np.abs(angdiff(np.arctan2(n, m), eps))
    assert np.median(d) > 0.3
    # any eps works for the same target: eps is a free parameter (the redundancy)
    p0 = np.broadcast_to([0.45, 0.0, 0.35], (7, 3))
    sol = arm.ik(p0, np.radians(np.linspace(-75, -45, 7)))
    assert sol.ok.all()
    np.testing.assert_allclose(arm.position(sol.q), p0, atol=1e-12)


def test_paper_eq36_plus_sqrt_covers_one_base_branch():
    """E7: x'' = +sqrt(x^2 + y^2) (36) reaches only configurations with m >= 0; about half of
    joint space has m < 0 and needs x'' = -sqrt(x^2 + y^2), q1 = atan2(y, x) + pi."""
    arm = ARMS["paper"]
    q, p, m, eps, xw, yw = _random_configs(arm)
    assert 0.4 < np.mean(m < 0) < 0.6
    sol = arm.ik_all(p, eps)
    back = m < -1e-6
    k = np.where(back, 2, 0) + (q[:, 2] < 0)
    got = sol.q[np.arange(len(q)), k]
    good = np.abs(np.sin(q[:, 2])) > 1e-3
    assert np.abs(angdiff(got[good], q[good])).max() < 1e-8
    # the same configurations are not found among the base = +1 branches
    for i in np.nonzero(back & good)[0][:50]:
        assert not any(sol.ok[i, j] and np.abs(angdiff(sol.q[i, j], q[i])).max() < 1e-6 for j in (0, 1))


def test_fig11_points_reachable_in_base_frame_reading():
    """E11: D1 (45, 35) and D2 (50, 50) cm as (horizontal, z in the base frame incl. l1):
    every eps of the stated ranges has a solution. Read as heights above the shoulder, D2
    could not be reached at any eps of its range."""
    arm = ARMS["paper"]
    for (h, v), (lo, hi) in (((0.45, 0.35), (-75, -45)), ((0.50, 0.50), (-75, -60))):
        eps = np.radians(np.linspace(lo, hi, 31))
        assert arm.ik_all(np.broadcast_to([h, 0.0, v], (31, 3)), eps).ok[:, :2].any(-1).all()
    eps = np.radians(np.linspace(-75, -60, 31))
    assert not arm.ik_all(np.broadcast_to([0.50, 0.0, 0.50 + arm.base_height], (31, 3)), eps).ok.any()


def test_random_eps_gives_no_continuity():
    """E10: the path of eq. (43) with eps drawn at random per sample (as in §4) jumps; with
    a smooth (here constant) eps the joint path is smooth."""
    arm = ARMS["paper"]
    t = np.linspace(0, 3, 301)
    w = 2 * PI / 3
    P = np.stack([0.10 * np.sin(w * t), 0.05 * np.sin(w * t) + 0.10, -0.10 * np.cos(w * t) + 0.40], -1)
    smooth = arm.ik(P, np.radians(-60.0), base=1, elbow=1)
    rand = arm.ik(P, np.radians(np.random.default_rng(0).uniform(-75, -45, t.size)), base=1, elbow=1)
    assert smooth.ok.all() and rand.ok.all()
    step_smooth = np.abs(angdiff(smooth.q[1:], smooth.q[:-1])).max()
    step_rand = np.abs(angdiff(rand.q[1:], rand.q[:-1])).max()
    assert step_smooth < 0.03 and step_rand > 0.2          # rad per 0.01 s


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
