"""The compiled IK kernel against its NumPy twin (redkin._backend.ik), on the same inputs.

The twin is what every caller gets without Numba (REDKIN_NO_NUMBA=1, or Numba absent); the
whole package in that mode is compared in test_fallback.py. Both are checked for correctness
against forward kinematics in tests/kinematics/test_inverse.py; here they must agree with each
other: same statuses, same NaNs, same angles and end points to rounding.
"""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import redkin._backend.ik as K
from redkin import BRANCHES, Status
from redkin._backend import COMPILED
from conftest import ALL_IK_ARMS as ALL_ARMS, IK_ARMS as ARMS, PI, TAU, angdiff, angle, ik_edge_inputs as edge_inputs

needs_numba = pytest.mark.skipif(not COMPILED, reason="Numba kernel not in use: the comparison would be NumPy "
                                                      "against itself")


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
    if size == "parallel":                   # a batch above the serial threshold: the threaded kernel
        n = K.SMALL + 1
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


@needs_numba
def test_numba_and_numpy_agree_subnormal_target():
    """Targets a subnormal distance (< 2.2e-308 m) off the base axis: q1 = atan2(y, x) on both
    paths (here pi/4, 0.2914, 2.8966 and pi/4)."""
    arm = ARMS["paper"]
    P = np.array([[5e-324, 5e-324, 0.5], [1e-320, 3e-321, 0.5], [-4e-323, 1e-323, 0.5], [1e-310, 1e-310, 0.5]])
    n = len(P)
    assert_agree(arm, *kernel_and_numpy(arm, P, np.full(n, 0.3), np.zeros(n), np.zeros(n)))
    np.testing.assert_allclose(arm.ik_all(P, 0.3).q[:, 0, 0], np.arctan2(P[:, 1], P[:, 0]), rtol=0, atol=1e-12)




def test_numpy_twin_wraps_to_half_open_interval():
    """The twin returns every angle in (-pi, pi] with limits [-pi, pi], as the kernel does
    (tests/kinematics/test_inverse.py::test_angles_wrapped_to_half_open_interval): a target
    just below the negative x axis has atan2(y, x) = -pi in floating point."""
    arm = ARMS["paper"]
    q = np.array([-PI, 0.3, 0.5, -0.4])
    P = np.array([[-0.5, -1e-17, 0.3], [-0.5, -1e-300, 0.3], arm.position(q), [-0.45, -0.0, 0.35]])
    n = len(P)
    Qn, _ = solve_numpy(arm, P, np.full(n, 0.3), np.zeros(n), np.zeros(n), np.array([1.0, -1.0]), np.array([1.0, -1.0]))
    v = Qn[~np.isnan(Qn)]
    assert v.size and np.all(v > -PI) and np.all(v <= PI)
    np.testing.assert_array_equal(Qn[:, :2, 0], PI)                   # q1 = atan2(-0.0..., -0.5) -> +pi


@pytest.mark.parametrize("name", sorted(ALL_ARMS))
def test_numpy_twin_reaches_its_targets(name):
    """The twin on its own (independent of the kernel): every valid branch reaches its target."""
    arm = ALL_ARMS[name]
    P, E, H1, H2 = edge_inputs()
    Qn, Sn = solve_numpy(arm, P, E, H1, H2, np.array([1.0, -1.0]), np.array([1.0, -1.0]))
    ok = (Sn & 0xFC) == 0                                              # no reach or limit bit
    assert ok.sum() >= 10
    np.testing.assert_allclose(arm.position(Qn[ok]), P[np.nonzero(ok)[0]], rtol=0, atol=1e-12)
    assert np.all(np.isnan(Qn[~ok]))
