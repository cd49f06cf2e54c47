"""IK of n-link arms (kinematics.nlink, the general kernel _backend.nlink): round trips on every branch for
n = 2..6 (hypothesis), the general code at n = 3 against powercube()'s special kernel, the NumPy twin
against the compiled kernel, status reasons of the joints beyond q4, input errors."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import redkin
from redkin.kinematics import BRANCHES, Status, describe, ik_all_n
from conftest import angdiff

NS = (2, 3, 4, 5, 6)


def nlink(n, limits=None):
    return redkin.YawPlanarArm(0.3, tuple(0.35 - 0.04 * k for k in range(n)), limits, name=f"n{n}")


@pytest.mark.parametrize("n", NS)
@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_round_trip_every_branch(n, data):
    """q -> p -> ik_all at q's own link angles: every branch valid there reaches p to 1e-12 m; the branch
    q came from returns q itself (mod 2 pi)."""
    arm = nlink(n)
    q = np.array(data.draw(st.lists(st.floats(-3.1, 3.1), min_size=1 + n, max_size=1 + n)))
    p = arm.position(q)
    phi = np.cumsum(q[1:])[2:]
    sol = arm.ik_all(p, phi=phi) if n != 3 else arm.ik_all(p, phi[0])
    reached = arm.position(np.where(sol.ok[:, None], sol.q, 0.0))
    assert np.all(np.linalg.norm(reached - p, axis=-1)[sol.ok] <= 1e-12)
    d = np.abs(angdiff(sol.q, q)).max(axis=-1)
    assert np.nanmin(d) < 1e-6 or np.hypot(*p[:2]) < 1e-9          # q itself is among the solutions
    assert sol.ok.sum() >= 1


@pytest.mark.parametrize("n", NS)
def test_round_trip_batch_all_branches(n, rng):
    arm = nlink(n)
    q = rng.uniform(-3.1, 3.1, (4000, 1 + n))
    p = arm.position(q)
    phi = np.cumsum(q[:, 1:], axis=-1)[:, 2:]
    sol = ik_all_n(arm, p, phi)
    for k in range(4):                                           # every branch is exercised and round-trips
        ok = sol.ok[:, k]
        assert ok.mean() > 0.2
        err = np.linalg.norm(arm.position(np.where(ok[:, None], sol.q[:, k], 0.0)) - p, axis=-1)[ok]
        assert err.max() <= 1e-12
        # and its own link angles are the given ones
        got = np.cumsum(sol.q[ok, k, 1:], axis=-1)[:, 2:]
        assert np.abs(angdiff(got, phi[ok])).max(initial=0.0) < 1e-12


@pytest.mark.parametrize("limits", ["paper", "lwa"])
def test_general_code_at_n3_equals_powercube(limits, rng):
    arm = redkin.powercube(limits)
    P = rng.uniform(-0.9, 0.9, (5000, 3))
    E = rng.uniform(-4, 4, 5000)
    ref = arm.ik_all(P, E)
    gen = ik_all_n(arm, P, E[:, None])
    np.testing.assert_array_equal(gen.status, ref.status)
    np.testing.assert_allclose(gen.q, ref.q, atol=1e-15, rtol=0)
    assert np.array_equal(np.isnan(gen.q), np.isnan(ref.q))
    one = arm.ik([0.45, 0.0, 0.35], -1.0, elbow=-1)
    np.testing.assert_allclose(ik_all_n(arm, [0.45, 0.0, 0.35], -1.0, branch=1).q, one.q, atol=1e-15, rtol=0)
    tw = ik_all_n(arm, P, E[:, None], backend="numpy")             # twin against twin (or kernel)
    np.testing.assert_array_equal(tw.status, ref.status)


@pytest.mark.parametrize("n", (2, 4, 6))
def test_numpy_twin_agrees(n, rng):
    arm = nlink(n, [(-3.0, 3.0)] + [(-1.9, 1.9)] * n)
    P = rng.uniform(-1.2, 1.2, (3000, 3))
    phi = rng.uniform(-4, 4, (3000, n - 2))
    a, b = ik_all_n(arm, P, phi), ik_all_n(arm, P, phi, backend="numpy")
    np.testing.assert_array_equal(a.status, b.status)
    ok = a.ok
    np.testing.assert_allclose(arm.position(np.where(ok[..., None], a.q, 0)),
                               arm.position(np.where(ok[..., None], b.q, 0)), atol=1e-12)


def test_status_names_the_joint_beyond_q4():
    arm = nlink(5, [(-np.pi, np.pi)] * 4 + [(-0.1, 0.1), (-np.pi, np.pi)])
    q = np.array([0.2, 0.5, -0.4, 0.3, 0.8, -0.2])                 # q5 = 0.8 outside +-0.1
    p = arm.position(q)
    sol = arm.ik_all(p, phi=np.cumsum(q[1:])[2:])
    assert sol.status.dtype == np.uint16 and not sol.ok.any()
    assert all(s & Status.Q5_LIMIT for s in sol.status if not s & (Status.TOO_FAR | Status.TOO_NEAR))
    assert "q5 outside its limits" in describe(sol.status[0])
    assert "q5 outside its limits" in sol.reasons()[0]


def test_inputs_and_batch_shapes():
    arm = nlink(4)
    sol = arm.ik_all(np.zeros((2, 3, 3)) + [0.5, 0, 0.4], phi=np.zeros((3, 2)))
    assert sol.q.shape == (2, 3, 4, 5) and sol.ok.shape == (2, 3, 4)
    assert arm.ik([0.5, 0, 0.4], phi=(0.0, 0.1), base=-1).q.shape == (5,)
    with pytest.raises(ValueError, match=r"phi must have shape \(\.\.\., 2\)"):
        arm.ik_all([0.5, 0, 0.4], phi=0.3)
    with pytest.raises(ValueError, match="takes phi="):
        arm.ik_all([0.5, 0, 0.4], 0.3)
    with pytest.raises(ValueError, match="phi contains NaN"):
        arm.ik_all([0.5, 0, 0.4], phi=(np.nan, 0.0))
    with pytest.raises(TypeError):
        arm.ik_all([0.5, 0, 0.4], phi=("a", 0.0))
    two = nlink(2)
    assert two.ik_all([0.3, 0.1, 0.5]).ok.shape == (4,)               # n = 2: no redundancy
    assert redkin.powercube().ik_all([0.45, 0, 0.35], phi=[-1.0]).ok.all()
    with pytest.raises(ValueError, match="q must have shape"):
        arm.position([0.0] * 4)
