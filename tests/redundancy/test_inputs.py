"""Inputs of the redundancy layer (issue 8): refusals, huge and far values, frozen results that copy,
the one-target path equal to the batch path, and the fused compiled pass equal to the NumPy pipeline."""
from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

import redkin
from redkin import Arm, redundancy
from redkin._backend import candidates as C
from redkin.redundancy import JointRanges, RedundantRange
from redkin.redundancy.ranges import eps_arcs

P0 = [0.45, 0.0, 0.35]


@pytest.mark.parametrize("p", [[0.45j, 0, 0.35], ["0.45", "0", "0.35"], np.ones(3, dtype=bool), None])
def test_bad_points_are_type_errors(lwa, p):
    for f in (lambda: lwa.redundant_range(p), lambda: redundancy.redundant_ranges(lwa, [p]),
              lambda: lwa.redundancy_map(p), lambda: lwa.self_motion(p, 0.0),
              lambda: lwa.joint_ranges(p, (-1.0, 0.0))):
        with pytest.raises(TypeError):
            f()


@pytest.mark.parametrize("h", [1j, "0", True])
def test_bad_hints_and_eps_are_type_errors(lwa, h):
    with pytest.raises(TypeError):
        lwa.redundant_range(P0, q1_hint=h)
    with pytest.raises(TypeError):
        lwa.redundancy_map([P0], q1_hint=h)
    with pytest.raises(TypeError):
        lwa.self_motion(P0, h)
    with pytest.raises(TypeError):
        lwa.joint_ranges(P0, (h, h))
    with pytest.raises(TypeError):
        lwa.redundant_range(P0).contains(h)


@pytest.mark.parametrize("p", [[np.nan, 0, 0], [0, np.inf, 0]])
def test_non_finite_points_are_value_errors(lwa, p):
    with pytest.raises(ValueError, match="NaN or infinity"):
        lwa.redundant_range(p)
    with pytest.raises(ValueError, match="NaN or infinity"):
        lwa.redundancy_map([p])


def test_far_targets_are_empty_without_warnings(arm, lwa):
    far = [[1e308, 1e308, 0.0], [0.0, 0.0, 1e308], [-1e308, 1e308, -1e308], [1e200, 0.0, 1e200]]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for a in (arm, lwa):
            for p in far:
                assert a.redundant_range(p).empty
            np.testing.assert_array_equal(a.redundancy_map(far), 0.0)


def test_huge_eps_in_contains_is_the_exact_angle(lwa):
    rr = lwa.redundant_range(P0)
    e = np.array([1e16, -3e20, 1e300, 2.0 ** 40 + 0.1])
    np.testing.assert_array_equal(rr.contains(e), rr.contains(redkin.wrap(e)))
    sm = lwa.self_motion(P0, e)
    np.testing.assert_array_equal(sm.q, lwa.self_motion(P0, redkin.wrap(e)).q)


def test_joint_ranges_refuse_a_huge_eps_range(lwa):
    with pytest.raises(ValueError, match="eps_range"):
        lwa.joint_ranges(P0, (1e12, 1e12 + 1.0))
    jr = lwa.joint_ranges(P0, (-1.2, -0.8), q1_hint=1e17)          # a huge hint is an exact angle: fine
    np.testing.assert_array_equal(jr.lo, lwa.joint_ranges(P0, (-1.2, -0.8), q1_hint=float(redkin.wrap(1e17))).lo)


def test_results_are_frozen_copies(lwa):
    p = np.array(P0)
    rr = lwa.redundant_range(p)
    p[0] = 9.0
    assert rr.p[0] == 0.45 and not rr.p.flags.writeable
    with pytest.raises(ValueError):
        rr.p[0] = 1.0
    own = np.array(P0)
    made = RedundantRange(own, [[(0.0, 1.0)], [], [], []])
    own[0] = 9.0
    assert made.p[0] == 0.45 and made.sets == (((0.0, 1.0),), (), (), ())
    jr = lwa.joint_ranges(P0, (-1.2, -0.8))
    for a in (jr.p, jr.lo, jr.hi):
        assert not a.flags.writeable
    lo = np.zeros((4, 4))
    j2 = JointRanges(np.array(P0), (0, 1), lo, lo, ([], [], [], []))
    lo[0, 0] = 5.0
    assert j2.lo[0, 0] == 0.0 and j2.eps_range == (0.0, 1.0)


def test_one_target_equals_the_batch(rng):
    for arm in (redkin.powercube(), redkin.powercube("lwa"),
                Arm(0.21, (0.37, 0.22, 0.13), limits=[(-2.5, 1.0), (-0.3, 2.9), (-2.8, -0.1), (0.2, 6.0)])):
        q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (250, 4))
        P = np.concatenate([arm.position(q), rng.uniform(-0.9, 0.9, (50, 3)), [[0, 0, arm.base_height], [0, 0, 0.5]]])
        batch = redundancy.redundant_ranges(arm, P)       # > FUSED_MAX targets: the vectorised pipeline
        mu = arm.redundancy_map(P)
        for p, b, m in zip(P, batch, mu):
            one = arm.redundant_range(p)
            assert one.sets == b.sets
            np.testing.assert_allclose(one.measure(), m, rtol=0, atol=1e-12)


def test_fused_pass_equals_the_numpy_pipeline(monkeypatch, rng):
    """The compiled one-pass kernel and the NumPy pipeline (candidates, arcs, the IK twin) give the same sets.

    Their candidate ends agree to rounding (the two candidate kernels evaluate the closed forms in different
    orders), so arcs of length ~1e-16 may appear in one and not the other: the merged sets are compared."""
    if C.range_serial is None:
        pytest.skip("no compiled kernel: the NumPy pipeline is the only one")
    from redkin.redundancy.ranges import _batch_sets
    for arm in (redkin.powercube(), redkin.powercube("lwa"),
                Arm(0.25, (0.40, 0.25, 0.15), limits=[(-1.0, 2.0), (-2.0, 1.5), (-2.5, 2.5), (-1.0, 3.0)])):
        P = np.ascontiguousarray(np.concatenate([rng.uniform(-0.9, 0.9, (250, 3)), [[0.0, 0.0, 0.3]]]))
        H = rng.uniform(-3, 3, P.shape[0])
        fast = eps_arcs(arm, P, H)
        with monkeypatch.context() as m:
            m.setattr(C, "range_serial", None)
            m.setattr(C, "_cand_serial", None)
            m.setattr(C, "_arc_compiled", None)
            m.setattr(C._ik, "ik_serial", None)
            slow = eps_arcs(arm, P, H)
        for a, b in zip(_batch_sets(*fast, P.shape[0]), _batch_sets(*slow, P.shape[0])):
            for x, y in zip(a, b):
                x = [iv for iv in x if iv[1] - iv[0] > 1e-9]
                y = [iv for iv in y if iv[1] - iv[0] > 1e-9]
                assert len(x) == len(y), (x, y)
                np.testing.assert_allclose(np.array(x).reshape(-1, 2), np.array(y).reshape(-1, 2), rtol=0, atol=1e-9)


coord = st.floats(-1.0, 1.0, allow_nan=False) | st.sampled_from([0.0, -0.0, 5e-324, 0.3, 0.2, 0.25])


@given(x=coord, y=coord, z=coord, e=st.floats(-10, 10) | st.sampled_from([0.0, math.pi, -math.pi]),
       shoulder=st.booleans())
@example(x=0.0, y=5e-324, z=0.25, e=0.0, shoulder=False)     # at the shoulder, r subnormal: 2 l4 R underflows to 0
def test_no_zero_division_or_nan_anywhere(x, y, z, e, shoulder):
    """Zeros, the base axis, the shoulder itself, l2 = l3 (wrist at the shoulder): no ZeroDivisionError,
    no warning, no NaN but in invalid branches."""
    arm = redkin.powercube() if shoulder else Arm(0.25, (0.40, 0.25, 0.15))
    p = [x, y, z]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rr = arm.redundant_range(p)
        assert all(math.isfinite(a) and math.isfinite(b) for iv in rr.sets for a, b in iv)
        sol = arm.ik_all(p, e)
        assert not np.isnan(sol.q[sol.ok]).any()
        jr = arm.joint_ranges(p, (e, e))
        assert jr.covered(0) in (0.0, 1.0)
        lo, hi = min(e, e + 0.5), e + 0.5
        jr = arm.joint_ranges(p, (lo, hi))
        for j in range(4):
            assert (np.isnan(jr.lo[j]).all()) == (not jr.pieces[j])
