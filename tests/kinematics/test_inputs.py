"""Inputs of the kinematics layer (issue 8): what is refused, what huge angles mean, nothing modified,
the lean single-target path equal to the batch path, and ``out=`` buffers."""
from __future__ import annotations

import math
import warnings
from decimal import Decimal
from fractions import Fraction

import numpy as np
import pytest

import redkin
from redkin import Arm
from redkin._backend import COMPILED
from redkin.kinematics import inverse

P0 = [0.45, 0.0, 0.35]
EPS0 = -1.0


# -- types: complex, strings, bools, None are refused with TypeError -------------------------------
BAD_P = [[0.45 + 1e-3j, 0.0, 0.35], np.array([0.45, 0, 0.35], dtype=complex), ["0.45", "0", "0.35"], "0.45,0,0.35",
         [True, False, True], np.array([1, 0, 1], dtype=bool), [0.45, None, 0.35], None]
BAD_ANGLE = [1j, np.complex128(-1.0), "1", b"1", True, np.bool_(False), None, [1.0, "2"], object()]


@pytest.mark.parametrize("p", BAD_P)
def test_bad_p_is_a_type_error(arm, p):
    with warnings.catch_warnings():
        warnings.simplefilter("error")                  # no ComplexWarning: an error instead
        for f in (lambda: arm.ik_all(p, EPS0), lambda: arm.ik(p, EPS0), lambda: redkin.kinematics.planar_ik(arm, p, 0)):
            with pytest.raises(TypeError, match="p must be real numbers"):
                f()


@pytest.mark.parametrize("v", BAD_ANGLE)
@pytest.mark.parametrize("arg", ["eps", "q1_hint", "q2_hint"])
def test_bad_angle_is_a_type_error(arm, v, arg):
    if v is None and arg != "eps":
        return                                           # None is the hints' default
    kw = {"eps": EPS0, arg: v}
    with pytest.raises(TypeError, match=arg):
        arm.ik_all(P0, **kw)
    with pytest.raises(TypeError, match=arg):
        arm.ik(np.array([P0, P0]), **kw)


def test_type_errors_are_value_errors_too(arm):
    """Callers that catch ValueError for bad input (the CLI) still catch them."""
    with pytest.raises(ValueError):
        arm.ik_all(P0, "1")


# (a list mixing bools with floats is converted by NumPy's rules; bool scalars and bool arrays are refused)
@pytest.mark.parametrize("q", [[0.1, 0.2, 0.3, 0.4j], ["0", "0", "0", "0"], np.array([True, False, True, True]), None,
                               np.zeros(4, dtype=complex)])
def test_bad_q_is_a_type_error(arm, q):
    for f in (arm.position, arm.fk, arm.jacobian, arm.manipulability, arm.joint_positions, arm.null_space):
        with pytest.raises(TypeError):
            f(q)


@pytest.mark.parametrize("bad", [(np.nan,), (np.inf,), (-np.inf,), (np.inf, -np.inf)])
def test_a_large_batch_with_one_bad_value_is_refused(arm, bad):
    """Batches above 4096 values are checked in one pass (their sum): one NaN or infinity anywhere, or +inf and
    -inf together, still raise."""
    p = np.tile(P0, (5000, 1))
    for k, v in enumerate(bad):
        p[1234 + k, k] = v
    with pytest.raises(ValueError, match="NaN or infinity"):
        arm.ik_all(p, EPS0)


def test_a_large_batch_whose_sum_overflows_is_finite(arm):
    """Huge finite targets (their sum overflows float64) are valid input: out of reach, without a warning."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sol = arm.ik_all(np.full((5000, 3), 1e308), EPS0)
    assert not sol.ok.any()


def test_other_real_numbers_are_accepted(arm):
    ref = arm.ik_all(np.array(P0), EPS0)
    for p, e in [([Fraction(9, 20), 0, Decimal("0.35")], Fraction(-1)), (np.array(P0, dtype=np.float32), -1),
                 ((0.45, 0, 0.35), np.float32(-1.0)), (np.array([45, 0, 35]) / 100, np.int64(-1))]:
        sol = arm.ik_all(p, e)
        np.testing.assert_allclose(sol.q, ref.q, atol=1e-6)       # float32 rounding of 0.45, 0.35


@pytest.mark.parametrize("bad, err", [([np.nan, 0, 0], ValueError), ([np.inf, 0, 0], ValueError),
                                      ([10 ** 400, 0, 0], ValueError), ([0.4, 0.0], ValueError),
                                      ([[0.4, 0, 0.3], [0.4, 0]], ValueError)])
def test_bad_values_are_value_errors(arm, bad, err):
    with pytest.raises(err):
        arm.ik_all(bad, 0.0)
    with pytest.raises(ValueError):
        arm.ik_all(P0, float("nan"))
    with pytest.raises(ValueError):
        arm.ik_all(P0, 10 ** 400)


# -- huge angles: reduced exactly, never an unrelated angle ------------------------------------------
@pytest.mark.parametrize("eps", [1e12 + 0.25, -1e12, 1e16, 3e17, 1e300, -1.7976931348623157e308, 2.0 ** 20 + 0.5])
def test_huge_eps_is_the_exact_angle(arm, eps):
    """eps = 1e12 was honoured 2.5e-5 rad off and 1e16 became an unrelated angle (issue 8); now it is wrap(eps)."""
    w = float(redkin.wrap(eps))
    for p in (P0, np.array([P0, [0.3, 0.2, 0.5]])):
        a, b = arm.ik_all(p, eps), arm.ik_all(p, w)
        np.testing.assert_array_equal(a.status, b.status)
        np.testing.assert_array_equal(a.q, b.q)
        a = arm.ik(p, eps, -1, 1)
        np.testing.assert_array_equal(a.q, arm.ik(p, w, -1, 1).q)
    sol = arm.ik_all(P0, eps)
    ok = sol.q[sol.ok]
    np.testing.assert_allclose(redkin.wrap(ok[:, 1:].sum(-1) - w), 0, atol=1e-12)     # the eps reached is wrap(eps)


def test_huge_hints_are_reduced(arm):
    a = arm.ik_all([0.0, 0.0, 0.7], 0.5, q1_hint=1e16 + 2.0, q2_hint=-3e18)
    b = arm.ik_all([0.0, 0.0, 0.7], 0.5, q1_hint=float(redkin.wrap(1e16 + 2.0)), q2_hint=float(redkin.wrap(-3e18)))
    np.testing.assert_array_equal(a.q, b.q)


@pytest.mark.parametrize("q", [[1e308] * 4, [-1e308, 1e308, 1e308, 1e308], [1e20, 3e17, -7e16, 2.0 ** 60]])
def test_huge_q_gives_the_pose_of_the_reduced_q(arm, q):
    """fk of q = 1e308 printed NaN (issue 8): every forward function is of sin and cos only, so a huge q is its
    exact residue, and the results are finite."""
    w = redkin.wrap(q)
    for f in (arm.position, arm.fk, arm.jacobian, arm.manipulability, arm.joint_positions, arm.null_space):
        a = f(q)
        b = f(w)
        assert np.all(np.isfinite(a)) or f is arm.null_space
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-15)
        np.testing.assert_allclose(f(np.array([q, q]))[0], b, rtol=0, atol=1e-15)


def test_forward_results_finite_for_extreme_arms(rng):
    """Lengths at the ArmModel bounds (1e-30 .. 1e30 m) keep every result finite (no NaN for finite input)."""
    q = rng.uniform(-1e6, 1e6, (200, 4))
    for links in [(1e30, 1e30, 1e30), (1e-30, 1e-30, 1e-30), (1e30, 1e-30, 1.0)]:
        arm = Arm(1e30 if links[0] > 1 else 0.0, links)
        for f in (arm.position, arm.fk, arm.jacobian, arm.manipulability, arm.joint_positions):
            assert np.all(np.isfinite(f(q))), (links, f)
        sol = arm.ik_all(arm.position(q), q[:, 1:].sum(1))
        assert not np.isnan(sol.q[sol.ok]).any()


@pytest.mark.parametrize("links, h", [((1e31, 0.3, 0.2), 0.3), ((1e-31, 0.3, 0.2), 0.3), ((0.3, 0.3, 0.2), -2e30),
                                      ((0.3, 0.3j, 0.2), 0.3), (("0.3", 0.3, 0.2), 0.3), ((0.3, 0.3, 0.2), "0.3"),
                                      (np.ones(3, dtype=bool), 0.3), ((0.3, 0.3, 0.2), True), ((0.3, 0.3, 0.2), 0.3j)])
def test_arm_model_refuses_what_cannot_be_meant(links, h):
    with pytest.raises(ValueError):                  # InputTypeError is a ValueError too
        Arm(h, links)


def test_arm_model_copies_what_it_is_given():
    links = np.array([0.3, 0.3, 0.2])
    lim = np.array([[-3.0, 3.0]] * 4)
    spd = np.array([2.0] * 4)
    arm = Arm(0.3, links, lim, spd)
    links[0], lim[0, 0], spd[0] = 9.0, 0.0, 9.0
    assert arm.links == (0.3, 0.3, 0.2) and all(type(v) is float for v in arm.links)
    assert arm.limits[0, 0] == -3.0 and arm.speed_limits[0] == 2.0
    assert not arm.limits.flags.writeable and not arm.packed.flags.writeable


# -- inputs are never modified; the single-target path equals the batch path --------------------------
def test_inputs_are_not_modified(arm, rng):
    p = rng.uniform(-0.6, 0.6, (50, 3))
    e = rng.uniform(-1e17, 1e17, 50)
    h = rng.uniform(-1e17, 1e17, 50)
    keep = [v.copy() for v in (p, e, h)]
    arm.ik_all(p, e, q1_hint=h, q2_hint=h)
    arm.ik(p, e, -1, -1, h, h)
    arm.position(np.concatenate([p, p[:, :1]], 1) * 1e300)
    for a, b in zip((p, e, h), keep):
        np.testing.assert_array_equal(a, b)
    one = [0.45, 0.0, 0.35]
    arm.ik_all(one, 1e20)
    assert one == [0.45, 0.0, 0.35]


def test_single_target_path_equals_batch(rng):
    """The lean path (one target, scalar eps) gives bit for bit the batch result, for every kind of scalar."""
    for arm in (redkin.powercube(), redkin.powercube("lwa"), Arm(0.25, (0.40, 0.25, 0.15))):
        q = rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (300, 4))
        P = np.concatenate([arm.position(q), rng.uniform(-0.9, 0.9, (100, 3)), [[0, 0, 0.5], [0, 0, 0.3]]])
        E = np.concatenate([q[:, 1:].sum(1), rng.uniform(-10, 10, 102)])
        H = rng.uniform(-4, 4, P.shape[0])
        batch = arm.ik_all(P, E, q1_hint=H, q2_hint=H[::-1])
        for i in range(P.shape[0]):
            for p in (P[i], list(P[i]), tuple(P[i].tolist())):
                s = arm.ik_all(p, float(E[i]), float(H[i]), np.float64(H[::-1][i]))
                assert s.q.shape == (4, 4) and s.ok.shape == (4,) and s.status.dtype == np.uint8
                np.testing.assert_array_equal(s.q, batch.q[i])
                np.testing.assert_array_equal(s.status, batch.status[i])
                np.testing.assert_array_equal(s.ok, batch.ok[i])
            for k, (b, el) in enumerate(inverse.BRANCHES):
                s = arm.ik(P[i], float(E[i]), b, el, float(H[i]), float(H[::-1][i]))
                assert s.q.shape == (4,) and s.ok.shape == () and s.branches == ((b, el),)
                np.testing.assert_array_equal(s.q, batch.q[i, k])
                assert int(s.status) == int(batch.status[i, k]) and bool(s.ok) == bool(batch.ok[i, k])
        one = arm.position(q[0])
        np.testing.assert_array_equal(one, arm.position(q[:1])[0])      # one path (the forward kernel) since issue 23
        np.testing.assert_allclose(arm.position(list(q[0])), one, rtol=0, atol=0)


def test_phi_of_one_angle_is_eps_on_the_single_target_path(lwa, rng):
    """n = 3: ``phi=e``, ``phi=(e,)`` and ``phi=[e]`` give eps = e's answer bit for bit, on ik and ik_all; both is refused."""
    q = rng.uniform(lwa.limits[:, 0], lwa.limits[:, 1], (40, 4))
    P, E = lwa.position(q), q[:, 1:].sum(1)
    batch = lwa.ik_all(P, E)
    for i in range(40):
        for phi in (float(E[i]), (float(E[i]),), [float(E[i])], np.array([E[i]])):
            s = lwa.ik_all(P[i], phi=phi)
            np.testing.assert_array_equal(s.q, batch.q[i])
            np.testing.assert_array_equal(s.status, batch.status[i])
            one = lwa.ik(P[i], base=-1, elbow=1, phi=phi)
            np.testing.assert_array_equal(one.q, batch.q[i, 2])
            assert one.branches == ((-1, 1),) and int(one.status) == int(batch.status[i, 2])
    with pytest.raises(ValueError, match="not both"):
        lwa.ik_all(P[0], 0.1, phi=(0.1,))
    for bad in ((np.nan,), (0.1, 0.2), ("a",), (True,)):
        with pytest.raises(ValueError):
            lwa.ik_all(P[0], phi=bad)


def test_ints_in_a_list_and_int_eps(arm):
    a = arm.ik_all([0, 0, 1], 0)
    b = arm.ik_all(np.array([0.0, 0.0, 1.0]), 0.0)
    np.testing.assert_array_equal(a.q, b.q)


# -- out= buffers --------------------------------------------------------------------------------
def test_out_buffers_reuse_an_earlier_result(lwa, rng):
    P = rng.uniform(-0.7, 0.7, (5000, 3))
    E = rng.uniform(-3, 3, 5000)
    sol = lwa.ik_all(P, E)
    ref = lwa.ik_all(P[::-1], E[::-1])
    ids = (id(sol.q), id(sol.ok), id(sol.status))
    again = lwa.ik_all(P[::-1], E[::-1], out=sol)
    assert (id(again.q), id(again.ok), id(again.status)) == ids
    for a, b in ((again.q, ref.q), (again.ok, ref.ok), (again.status, ref.status)):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("shape", [(7,), (3, 4), (1,)])
def test_out_buffers_as_plain_arrays(lwa, rng, shape):
    P = rng.uniform(-0.7, 0.7, shape + (3,))
    E = rng.uniform(-3, 3, shape)
    q, ok, st = np.full(shape + (4, 4), 7.0), np.zeros(shape + (4,), bool), np.zeros(shape + (4,), np.uint8)
    sol = lwa.ik_all(P, E, out=(q, ok, st))
    assert sol.q is q and sol.ok is ok and sol.status is st
    ref = lwa.ik_all(P, E)
    np.testing.assert_array_equal(q, ref.q)
    np.testing.assert_array_equal(ok, ref.ok)
    np.testing.assert_array_equal(st, ref.status)


def test_out_buffers_are_checked(lwa):
    P = np.zeros((4, 3)) + [0.4, 0, 0.3]
    q, ok, st = np.zeros((4, 4, 4)), np.zeros((4, 4), bool), np.zeros((4, 4), np.uint8)
    cases = [(np.zeros((4, 4, 3)), ok, st), (q, ok.astype(np.uint8), st), (q, ok, st.astype(np.int64)),
             (q.astype(np.float32), ok, st), (q, ok), "buffers", (q, q, st)]
    for out in cases:
        with pytest.raises(ValueError):
            lwa.ik_all(P, 0.1, out=out)
    ro = q.copy()
    ro.setflags(write=False)
    with pytest.raises(ValueError, match="read-only"):
        lwa.ik_all(P, 0.1, out=(ro, ok, st))
    with pytest.raises(ValueError, match="overlaps an input"):
        lwa.ik_all(q[:, 0, :3], 0.1, out=(q, ok, st))
    one = lwa.ik(P, 0.1)
    with pytest.raises(ValueError, match="four branches"):
        lwa.ik_all(P, 0.1, out=one)
    P2 = np.zeros((2, 2, 3)) + [0.4, 0, 0.3]
    with pytest.raises(ValueError, match="not a view"):        # (2, 2, 4) -> (4, 4) would copy: writes lost
        lwa.ik_all(P2, 0.1, out=(np.zeros((2, 2, 4, 4)), np.zeros((2, 2, 4), bool),
                                 np.zeros((2, 3, 4), np.uint8)[:, :2, :]))
    strided = np.empty((8, 4, 4))[::2]                         # a view a reshape can use: fine
    lwa.ik_all(P, 0.1, out=(strided, ok, st))
    np.testing.assert_array_equal(strided, lwa.ik_all(P, 0.1).q)


def test_out_buffers_match_without_numba_too():
    """The NumPy twin writes the same numbers into out (the suite also runs with REDKIN_NO_NUMBA=1)."""
    arm = redkin.powercube("lwa")
    P = np.array([[0.45, 0.0, 0.35]] * 3)
    sol = arm.ik_all(P, [-1.0, 0.0, 1.0])
    out = arm.ik_all(P, [-1.0, 0.0, 1.0], out=(np.empty((3, 4, 4)), np.empty((3, 4), bool), np.empty((3, 4), np.uint8)))
    np.testing.assert_array_equal(out.q, sol.q)
    assert COMPILED in (True, False)


def test_no_warnings_for_far_targets(arm):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for p in ([1e308, 1e308, 0.0], [0.0, 0.0, -1e308], [1e-310, 0.0, 0.3]):
            sol = arm.ik_all(p, 0.3)
            batch = arm.ik_all(np.array([p] * 3), 0.3)
            np.testing.assert_array_equal(sol.status, batch.status[0])
            assert math.isfinite(float(arm.position([1e308] * 4)[0]))


def test_redundant_angle_of_any_q(arm, rng):
    """eps of a configuration for any finite q (the CLI's fk printed eps NaN for q = 1e308)."""
    q = np.concatenate([rng.uniform(-7, 7, (100, 4)), rng.uniform(-1e300, 1e300, (100, 4)), [[1e308] * 4]])
    e = redkin.kinematics.redundant_angle(arm, q)
    assert np.all(np.isfinite(e)) and np.all(np.abs(e) <= math.pi)
    w = redkin.wrap(q[:, 1:])
    np.testing.assert_allclose(redkin.wrap(e - w.sum(-1)), 0, atol=4e-15)
    small = np.abs(q).max(-1) < 10
    np.testing.assert_allclose(redkin.wrap(e[small] - q[small, 1:].sum(-1)), 0, atol=4e-15)
    with pytest.raises(TypeError):
        redkin.kinematics.redundant_angle(arm, [0, 0, 0, 1j])
