"""track (issue 4): accuracy, feasibility, one branch, gaps with reasons, continuity and derivatives
checked against independent derivations (the path's analytic velocity through the Jacobian)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import redkin
from redkin import paths, redundancy
from redkin.kinematics import forward, inverse
from redkin.kinematics.inverse import BRANCHES, Status
from redkin.planning import track

PI = math.pi
POLICIES = ("constant", "mid-range", "manipulability", "limits")
ALL = [(a, p, pol) for a in ("paper", "2.2", "lwa") for p in ("eq43", "eq44") for pol in POLICIES]
W = 2 * PI / 3


def pdot(name, t):
    """dp/dt (m/s) of the paper's eqs. (43)-(44) in metres, differentiated by hand."""
    c, s = np.cos(W * t), np.sin(W * t)
    z = 0.10 * W * s if name == "eq43" else np.full_like(t, -0.20)
    return np.stack([0.10 * W * c, 0.05 * W * c, z], -1)


def ja(arm, q):
    """The Jacobian of (p, eps) = (position(q), q2 + q3 + q4), (N, 4, 4)."""
    return np.concatenate([forward.jacobian(arm, q), np.broadcast_to([0.0, 1, 1, 1], q.shape[:-1] + (1, 4))], -2)


# --------------------------------------------------------------------------------------------
# accuracy, feasibility, no branch switch
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("a, p, pol", ALL)
def test_valid_samples_reach_the_path(run, a, p, pol):
    tr = run(a, p, pol)
    assert tr.t[0] == 0 and tr.t[-1] == 3.0 and tr.t.size == 301
    err = np.linalg.norm(forward.position(tr.arm, tr.q[tr.valid]) - tr.p[tr.valid], axis=1)
    assert err.size == 0 or err.max() <= 1e-9
    assert np.all(np.isnan(tr.q[~tr.valid])) and np.all(np.isfinite(tr.q[tr.valid]))


@pytest.mark.parametrize("a, p, pol", ALL)
def test_eps_is_in_the_feasible_set_and_the_branch_is_kept(run, a, p, pol):
    tr = run(a, p, pol)
    rr = redundancy.redundant_ranges(tr.arm, tr.p)
    j = BRANCHES.index(tr.branch)
    inside = np.array([r.contains(e)[j] if np.isfinite(e) else False for r, e in zip(rr, tr.eps)])
    assert np.array_equal(inside, tr.valid)
    q = tr.q[tr.valid]
    d = q[:, 1] + q[:, 2] + q[:, 3] - tr.eps[tr.valid]                     # eq. (33), modulo 2 pi
    np.testing.assert_allclose(d - 2 * PI * np.round(d / (2 * PI)), 0, atol=1e-9)
    assert np.all(q[:, 2] >= -1e-12)                                    # elbow +1: q3 >= 0
    base_dir = np.arctan2(tr.p[tr.valid, 1], tr.p[tr.valid, 0])
    assert np.all(np.cos(q[:, 0] - base_dir) > 0)                       # base +1: in front
    lo, hi = tr.arm.limits[:, 0], tr.arm.limits[:, 1]
    limited = hi - lo < 2 * PI - 1e-9
    assert np.all((q[:, limited] >= lo[limited] - 1e-12) & (q[:, limited] <= hi[limited] + 1e-12))


@pytest.mark.parametrize("branch", BRANCHES)
def test_other_branches_keep_their_signs(run, branch):
    tr = run("paper", "eq44", "manipulability", branch)
    q = tr.q[tr.valid]
    assert tr.valid.all()
    assert np.all(branch[1] * q[:, 2] >= -1e-12)
    base_dir = np.arctan2(tr.p[:, 1], tr.p[:, 0])
    assert np.all(branch[0] * np.cos(q[:, 0] - base_dir) > 0)


# --------------------------------------------------------------------------------------------
# lwa limits: gaps with reasons, no wrong or jumping angles
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("p", ["eq43", "eq44"])
@pytest.mark.parametrize("branch", BRANCHES)
def test_lwa_leaves_the_feasible_set_and_says_where_and_why(run, p, branch):
    tr = run("lwa", p, "manipulability", branch)
    rep = tr.report()
    assert 0 < tr.valid.sum() < tr.valid.size
    assert rep["invalid_spans"]
    n_invalid = sum(s["samples"] for s in rep["invalid_spans"])
    assert n_invalid == (~tr.valid).sum()
    for s in rep["invalid_spans"]:
        assert "outside its limits" in s["reason"] or "out of reach" in s["reason"]
    assert np.all(tr.status[~tr.valid] & int(Status.Q1_LIMIT | Status.Q2_LIMIT | Status.Q3_LIMIT
                                          | Status.Q4_LIMIT | Status.TOO_FAR | Status.TOO_NEAR))
    # the feasible set really is empty there
    rr = redundancy.redundant_ranges(tr.arm, tr.p[~tr.valid])
    assert all(not r.intervals(branch) for r in rr)
    text = tr.summary()
    assert "invalid" in text and "outside its limits" in text


def test_lwa_report_names_the_joint(run):
    rep = run("lwa", "eq43", "manipulability").report()
    first = rep["invalid_spans"][0]
    assert first["t_start"] == 0.0 and "q3 outside its limits" in first["reason"]


def test_constant_outside_the_set_is_invalid_with_the_reason(arms, eq_paths):
    tr = track(arms["2.2"], eq_paths["eq43"], 0.01, "constant", eps=0.0)
    assert not tr.valid.any()
    assert np.all(np.isnan(tr.q))
    # the status is the IK's at the constant itself
    sol = inverse.ik(arms["2.2"], tr.p, 0.0, 1, 1)
    assert np.array_equal(tr.status, sol.status)
    assert any("outside its limits" in s["reason"] for s in tr.report()["invalid_spans"])


def test_gap_then_restart_without_branch_switch(run):
    tr = run("lwa", "eq44", "manipulability", (1, 1))
    assert len(redkin._numeric.runs(tr.valid)) >= 2                     # tracking resumed after a gap
    assert np.all(tr.q[tr.valid, 2] >= 0)


def test_limit_gap_between_samples_is_not_jumped(arms):
    """q1 limited to +-3.1415 (lwa): a circle round x < 0 crosses q1 = pi between two samples."""
    ring = paths.circle([-0.5, 0.0, 0.0], 0.125, 1.5)
    tr = track(arms["lwa"], ring, 0.02, "mid-range")
    pair = tr.valid[:-1] & tr.valid[1:]
    assert np.all(np.abs(np.diff(tr.q[:, 0]))[pair] < 0.5)
    assert not tr.valid.all()
    assert any("q1 outside its limits" in s["reason"] for s in tr.report()["invalid_spans"])


def test_unwrapping_joint_without_limits_and_gap_with_limits(arms):
    ring = paths.circle([0.0, 0.0, 0.5], 0.4, 4.0)                  # q1 turns once round the base
    tr = track(arms["paper"], ring, 0.02, "constant", eps=-0.3)
    assert tr.valid.all()
    assert np.max(np.abs(np.diff(tr.q[:, 0]))) < 0.05
    assert tr.q[-1, 0] - tr.q[0, 0] == pytest.approx(2 * PI)         # continuous, leaves (-pi, pi]
    lw = track(arms["lwa"], ring, 0.02, "mid-range")                  # q1 limited to +-3.1415
    assert not lw.valid.all() and lw.valid.any()
    assert any("q1 outside its limits" in s["reason"] for s in lw.report()["invalid_spans"])


# --------------------------------------------------------------------------------------------
# continuity: max |dq| against the first-order step computed here
# --------------------------------------------------------------------------------------------
def first_order_step(tr, ja_inv):
    """2 max(||Ja^-1(q_i)||, ||Ja^-1(q_i+1)||) |(dp, d eps)| per step, from the steps actually taken."""
    n = ja_inv(tr.arm, tr.q)
    dx = np.concatenate([np.diff(tr.p, axis=0), np.diff(tr.eps)[:, None]], axis=1)
    return 2 * np.fmax(n[:-1], n[1:]) * np.linalg.norm(dx, axis=1)


@pytest.mark.parametrize("a, p, pol", ALL)
def test_joint_steps_are_first_order_in_the_task_step(run, ja_inv, a, p, pol):
    """|dq| <= 2 ||Ja^-1|| |(dp, d eps)|: q moves only as far as the path and eps do (no flip, no 2 pi)."""
    tr = run(a, p, pol)
    pair = tr.valid[:-1] & tr.valid[1:]
    step = np.max(np.abs(np.diff(tr.q, axis=0)), axis=1)
    assert np.all(step[pair] <= first_order_step(tr, ja_inv)[pair])
    assert np.all(step[pair] < 0.3)
    c = tr.report()["continuity"]
    assert c["ok"] is (None if c["tested"] == 0 else True)      # None: no step could be tested


# --------------------------------------------------------------------------------------------
# derivatives against the path's analytic velocity mapped through the Jacobian
# --------------------------------------------------------------------------------------------
def _reference_rates(arm, path, name, t, eps):
    """qd = Ja^-1 (dp/dt, 0) for a constant eps, and qdd by a central difference of that qd (h = 1e-5 s)."""
    def qd_at(tt):
        q = inverse.ik(arm, path(tt), eps, 1, 1).q
        x = np.concatenate([pdot(name, tt), np.zeros((tt.size, 1))], 1)
        return np.linalg.solve(ja(arm, q), x[..., None])[..., 0]
    h = 1e-5
    return qd_at(t), (qd_at(t + h) - qd_at(t - h)) / (2 * h)


def test_velocities_and_accelerations_converge_to_the_analytic_ones(arms, eq_paths):
    """Constant eps on eq. (43): qd and qdd are second order in dt inside a run, first order at its ends."""
    arm, path = arms["paper"], eq_paths["eq43"]
    err = {}
    for dt in (0.02, 0.01):
        tr = track(arm, path, dt, "constant", eps=-0.5)
        assert tr.valid.all()
        qd, qdd = _reference_rates(arm, path, "eq43", tr.t, -0.5)
        err[dt] = (np.abs(tr.qd - qd)[1:-1].max(), np.abs(tr.qd - qd)[[0, -1]].max(),
                   np.abs(tr.qdd - qdd)[2:-2].max())
        assert err[dt][0] <= 10 * dt ** 2                                  # rad/s
        assert err[dt][2] <= 150 * dt ** 2                                 # rad/s^2
    inner, ends, acc = (err[0.02][k] / err[0.01][k] for k in range(3))
    assert 3.5 < inner < 4.5 and 3.5 < acc < 4.5                          # O(dt^2)
    assert 1.7 < ends < 2.3                                               # O(dt), one-sided


@pytest.mark.parametrize("pol", ["mid-range", "manipulability", "limits"])
@pytest.mark.parametrize("p", ["eq43", "eq44"])
def test_velocities_move_the_end_point_along_the_path(run, pol, p):
    """J(q) qd = dp/dt (whatever eps does) to O(dt^2) inside each run, O(dt) at its ends; d eps/dt = qd2+qd3+qd4."""
    tr = run("2.2", p, pol)
    ok = tr.valid
    r = np.linalg.norm(np.einsum("nij,nj->ni", forward.jacobian(tr.arm, tr.q[ok]), tr.qd[ok]) - pdot(p, tr.t[ok]), axis=1)
    dt = tr.dt
    assert r[1:-1].max() <= 8 * dt ** 2 and r.max() <= dt                 # m/s
    np.testing.assert_allclose(tr.qd[ok, 1:].sum(axis=1), np.gradient(tr.eps[ok], tr.t[ok]), atol=1e-9)


# --------------------------------------------------------------------------------------------
# the arm method, plain callables, bad input
# --------------------------------------------------------------------------------------------
def test_arm_method_and_callable_path(arms):
    fn = lambda t: np.stack([0.4 + 0 * t, 0.1 * t, 0.3 + 0 * t], -1)  # noqa: E731
    tr = arms["paper"].track(fn, dt=0.1, policy="mid-range", duration=1.0)
    assert tr.t.size == 11 and tr.valid.all()
    with pytest.raises(ValueError, match="duration"):
        arms["paper"].track(fn, dt=0.1)


@pytest.mark.parametrize("kw, err, match", [
    (dict(dt=0), ValueError, "dt"), (dict(dt=-0.01), ValueError, "dt"), (dict(dt=float("nan")), ValueError, "dt"),
    (dict(dt="a"), ValueError, "dt"), (dict(policy="random"), ValueError, "policy must be one of"),
    (dict(policy=3), TypeError, "policy"), (dict(branch=(1, 0)), ValueError, "branch"),
    (dict(branch=7), ValueError, "branch"), (dict(eps_rate=0), ValueError, "eps_rate"),
    (dict(eps=float("nan"), policy="constant"), ValueError, "eps"), (dict(smooth=-1), ValueError, "smooth"),
    (dict(grid_step=0.7), ValueError, "grid_step"), (dict(eps=0.3), ValueError, "eps_rate, grid_step, smooth"),
    (dict(policy="mid-range", eps=0.3), ValueError, "start"),
])
def test_bad_input(arms, eq_paths, kw, err, match):
    args = dict(dt=0.05, policy="manipulability")
    args.update(kw)
    with pytest.raises(err, match=match):
        track(arms["paper"], eq_paths["eq43"], **args)


def test_bad_path(arms):
    with pytest.raises(ValueError, match="path"):
        track(arms["paper"], 3, 0.1)
    nanpath = paths.Path(lambda t: np.stack([t * np.nan, t, t], -1), 1.0, name="nan")
    with pytest.raises(ValueError, match="NaN"):
        track(arms["paper"], nanpath, 0.1)


def test_policy_returning_the_wrong_shape_is_refused(arms, eq_paths):
    from dataclasses import dataclass

    from redkin.planning.policies import Choice, Policy

    @dataclass(frozen=True)
    class Short(Policy):
        name = "short"

        def choose(self, problem):
            return Choice(np.zeros(problem.t.size - 1))

    with pytest.raises(ValueError, match="shape"):
        track(arms["paper"], eq_paths["eq43"], 0.1, Short())


# --------------------------------------------------------------------------------------------
# property: any smooth path, arm, policy, branch
# --------------------------------------------------------------------------------------------
@settings(max_examples=25, deadline=None)
@given(cx=st.floats(-0.5, 0.5), cy=st.floats(-0.5, 0.5), cz=st.floats(0.0, 0.8), r=st.floats(0.02, 0.2),
       nx=st.floats(-1, 1), ny=st.floats(-1, 1), T_=st.floats(0.5, 3.0),
       arm_key=st.sampled_from(["paper", "2.2", "lwa"]), pol=st.sampled_from(POLICIES),
       branch=st.sampled_from(BRANCHES))
def test_property_any_circle(cx, cy, cz, r, nx, ny, T_, arm_key, pol, branch):
    arm = {"paper": redkin.powercube(), "2.2": redkin.powercube().with_limits([(-PI, PI)] + [(-2.2, 2.2)] * 3),
           "lwa": redkin.powercube("lwa")}[arm_key]
    path = paths.circle([cx, cy, cz], r, T_, normal=(nx, ny, 1.0))
    tr = track(arm, path, 0.02, pol, branch, **({"eps": 0.3} if pol == "constant" else {}))
    ok = tr.valid
    err = np.linalg.norm(forward.position(arm, tr.q[ok]) - tr.p[ok], axis=1)
    assert err.size == 0 or err.max() <= 1e-9
    rr = redundancy.redundant_ranges(arm, tr.p)
    j = BRANCHES.index(branch)
    assert all(r_.contains(e)[j] for r_, e, k in zip(rr, tr.eps, ok) if k)
    limit_bits = int(Status.Q1_LIMIT | Status.Q2_LIMIT | Status.Q3_LIMIT | Status.Q4_LIMIT)
    for r_, k, st_ in zip(rr, ok, tr.status):               # invalid: no feasible eps, or a limit was crossed
        assert k or pol == "constant" or r_.measure()[j] < 1e-6 or st_ & limit_bits
    q = tr.q[ok]
    assert np.all(branch[1] * q[:, 2] >= -1e-12)
    pair = ok[:-1] & ok[1:]
    for i in tr.jumps:                                   # steps where eps had to outrun the rate bound
        pair[max(i - 1, 0):i + 1] = False
    step = np.max(np.abs(np.diff(tr.q, axis=0)), axis=1)
    n = np.full(tr.t.size, np.nan)
    with np.errstate(divide="ignore"):
        n[ok] = 1 / np.linalg.svd(ja(arm, tr.q[ok]), compute_uv=False)[:, -1]    # ||Ja^-1||_2
    dx = np.concatenate([np.diff(tr.p, axis=0), np.diff(tr.eps)[:, None]], axis=1)
    assert np.all(step[pair] <= (2 * np.fmax(n[:-1], n[1:]) * np.linalg.norm(dx, axis=1))[pair])
    rep = tr.report()
    assert sum(s["samples"] for s in rep["invalid_spans"]) == (~ok).sum()
