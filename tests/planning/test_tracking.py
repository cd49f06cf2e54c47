"""Trajectory tracking (issue 4): accuracy, feasibility, policies vs constant eps, lwa gaps, continuity."""
from __future__ import annotations

import io
import math

import numpy as np
import pytest

import redkin
from redkin import paths, redundancy
from redkin.planning import policies
from redkin.planning import tracking as T
from redkin.kinematics.inverse import BRANCHES, Status

PI = math.pi
DT = 0.01
POLICIES = ("constant", "mid-range", "manipulability", "limits")
CONSTANTS = np.radians(np.arange(-90, 91, 15))


def arm22():
    """The preset arm with q2..q4 limited to +-2.2 rad (binding, branch (+1, +1) stays feasible)."""
    a = redkin.powercube()
    return redkin.Arm(a.base_height, a.links, [(-PI, PI)] + [(-2.2, 2.2)] * 3, a.speed_limits, name="powercube-2.2")


ARMS = {"paper": redkin.powercube(), "2.2": arm22(), "lwa": redkin.powercube("lwa")}
PATHS = {"eq43": paths.eq43(), "eq44": paths.eq44()}
_CACHE = {}


def run(arm_key, path_key, policy, branch=(1, 1), **kw):
    key = (arm_key, path_key, policy, branch, tuple(sorted(kw.items())))
    if key not in _CACHE:
        if policy == "constant" and "eps" not in kw:
            kw = dict(kw, eps=-0.5)
        _CACHE[key] = T.track(ARMS[arm_key], PATHS[path_key], DT, policy, branch, **kw)
    return _CACHE[key]


ALL = [(a, p, pol) for a in ARMS for p in PATHS for pol in POLICIES]


# --------------------------------------------------------------------------------------------
# accuracy, feasibility, no branch switch
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("a, p, pol", ALL)
def test_valid_samples_reach_the_path(a, p, pol):
    tr = run(a, p, pol)
    assert tr.t[0] == 0 and tr.t[-1] == 3.0 and tr.t.size == 301
    err = np.linalg.norm(redkin.kinematics.forward.position(tr.arm, tr.q[tr.ok]) - tr.p[tr.ok], axis=1)
    assert err.size == 0 or err.max() <= 1e-9
    assert np.all(np.isnan(tr.q[~tr.ok])) and np.all(np.isfinite(tr.q[tr.ok]))


@pytest.mark.parametrize("a, p, pol", ALL)
def test_eps_is_in_the_feasible_set_and_the_branch_is_kept(a, p, pol):
    tr = run(a, p, pol)
    rr = redundancy.redundant_ranges(tr.arm, tr.p)
    j = BRANCHES.index(tr.branch)
    inside = np.array([r.contains(e)[j] if np.isfinite(e) else False for r, e in zip(rr, tr.eps)])
    assert np.array_equal(inside, tr.ok)
    q = tr.q[tr.ok]
    d = q[:, 1] + q[:, 2] + q[:, 3] - tr.eps[tr.ok]                     # eq. (33), modulo 2 pi
    np.testing.assert_allclose(d - 2 * PI * np.round(d / (2 * PI)), 0, atol=1e-9)
    assert np.all(q[:, 2] >= -1e-12)                                    # elbow +1: q3 >= 0
    base_dir = np.arctan2(tr.p[tr.ok, 1], tr.p[tr.ok, 0])
    assert np.all(np.cos(q[:, 0] - base_dir) > 0)                       # base +1: in front
    lo, hi = tr.arm.limits[:, 0], tr.arm.limits[:, 1]
    limited = hi - lo < 2 * PI - 1e-9
    assert np.all((q[:, limited] >= lo[limited] - 1e-12) & (q[:, limited] <= hi[limited] + 1e-12))


@pytest.mark.parametrize("branch", BRANCHES)
def test_other_branches_keep_their_signs(branch):
    tr = run("paper", "eq44", "manipulability", branch)
    q = tr.q[tr.ok]
    assert tr.ok.all()
    assert np.all(branch[1] * q[:, 2] >= -1e-12)
    base_dir = np.arctan2(tr.p[:, 1], tr.p[:, 0])
    assert np.all(branch[0] * np.cos(q[:, 0] - base_dir) > 0)


# --------------------------------------------------------------------------------------------
# policies against constant eps (the checks)
# --------------------------------------------------------------------------------------------
def _const_manip(arm, path, eps):
    """Mean manipulability of a constant-eps trajectory; -inf if it leaves the feasible set."""
    tr = T.track(arm, path, DT, "constant", eps=eps)
    return tr.manipulability.mean() if tr.ok.all() else -np.inf


@pytest.mark.parametrize("p", PATHS)
def test_manipulability_policy_beats_every_constant(p):
    tr = run("paper", p, "manipulability")
    assert tr.ok.all()
    best = max(_const_manip(ARMS["paper"], PATHS[p], e) for e in CONSTANTS)
    assert np.isfinite(best)                       # some constant is feasible on the preset arm
    assert tr.manipulability.mean() >= best
    # and every constant of a 5-degree grid round the whole circle
    best_all = max(_const_manip(ARMS["paper"], PATHS[p], e) for e in np.radians(np.arange(-180, 180, 5)))
    assert tr.manipulability.mean() >= best_all


def _const_margin(arm, path, eps):
    """Min joint-limit margin of a constant eps along the path; negative where a limit is violated.

    The IK on the arm without limits gives the joint angles the constant would need; their
    margin is measured against the real limits (unreachable samples count as -inf).
    """
    free = arm.with_limits([(-PI, PI)] * 4)
    P = path(path.times(DT))
    sol = redkin.kinematics.inverse.ik(free, P, eps, 1, 1)
    if not sol.ok.all():
        return -np.inf
    m = policies.margins(arm, sol.q)[:, 1:]
    return float(np.min(m))


@pytest.mark.parametrize("p", PATHS)
def test_limits_policy_beats_every_constant(p):
    tr = run("2.2", p, "limits")
    assert tr.ok.all()                            # +-2.2 rad still lets branch (+1, +1) through
    got = np.nanmin(tr.margin)
    assert got >= max(_const_margin(ARMS["2.2"], PATHS[p], e) for e in CONSTANTS)
    assert got >= max(_const_margin(ARMS["2.2"], PATHS[p], e) for e in np.radians(np.arange(-180, 180, 1)))
    # the limits bind: some constants violate them
    assert min(_const_margin(ARMS["2.2"], PATHS[p], e) for e in CONSTANTS) < 0


@pytest.mark.parametrize("p", PATHS)
def test_manipulability_policy_respects_limits_and_beats_constants_on_22(p):
    tr = run("2.2", p, "manipulability")
    assert tr.ok.all()
    feasible = [_const_manip(ARMS["2.2"], PATHS[p], e) for e in np.radians(np.arange(-180, 180, 1))]
    assert tr.manipulability.mean() >= max(feasible)


def test_mid_range_sits_in_the_middle_of_its_interval():
    tr = run("2.2", "eq43", "mid-range")
    rr = redundancy.redundant_ranges(tr.arm, tr.p)
    rel = []
    for r, e in zip(rr, tr.eps):
        for lo, hi in r.intervals((1, 1)):
            u = lo + (e - lo) % (2 * PI)
            if u <= hi:
                rel.append((u - lo) / (hi - lo))
    rel = np.array(rel)
    assert rel.size == tr.t.size
    assert np.median(np.abs(rel - 0.5)) < 0.02 and np.all(rel > 0.2) and np.all(rel < 0.8)


def test_limits_policy_has_more_margin_than_mid_range_and_manipulability():
    for p in PATHS:
        lim = np.nanmin(run("2.2", p, "limits").margin)
        assert lim >= np.nanmin(run("2.2", p, "mid-range").margin) - 1e-12
        assert lim >= np.nanmin(run("2.2", p, "manipulability").margin) - 1e-12


def test_constant_random_draw_is_seeded_and_feasible():
    a = T.track(ARMS["2.2"], PATHS["eq43"], DT, "constant", seed=3)
    b = T.track(ARMS["2.2"], PATHS["eq43"], DT, "constant", seed=3)
    assert a.params["eps"] == b.params["eps"] and a.params["drawn"]
    assert a.ok[0]
    assert np.all(a.eps[a.ok] == a.params["eps"])


def test_best_eps_is_the_global_optimum_at_a_sample():
    arm = ARMS["2.2"]
    P = PATHS["eq44"](np.array([0.0, 0.8, 1.7, 2.9]))
    e, v = policies.best_eps(arm, P, (1, 1), "manipulability")
    fine = np.radians(np.arange(-180, 180, 0.01))
    sol = redkin.kinematics.inverse.ik(arm, P[:, None, :], fine[None, :], 1, 1)
    brute = np.where(sol.ok, arm.manipulability(np.nan_to_num(sol.q)), -np.inf).max(axis=1)
    assert np.all(v >= brute - 1e-12)
    np.testing.assert_allclose(v, arm.manipulability(arm.ik(P, e).q), rtol=1e-12)


def test_uncoupled_policy_is_the_per_sample_optimum():
    tr = T.track(ARMS["paper"], PATHS["eq43"], 0.05, "manipulability", eps_rate=math.inf)
    _, v = policies.best_eps(ARMS["paper"], tr.p)
    np.testing.assert_allclose(tr.manipulability, v, rtol=1e-12)
    coupled = T.track(ARMS["paper"], PATHS["eq43"], 0.05, "manipulability")
    assert coupled.manipulability.mean() <= tr.manipulability.mean() + 1e-15


def test_dp_is_optimal_on_a_small_instance():
    rng = np.random.default_rng(1)
    K, G = 5, 7
    f = rng.random((K, G))
    mask = rng.random((K, G)) > 0.2
    mask[:, 0] = True
    wins = np.array([1, 1, 2, 1])
    path = policies._dp_sum(f, mask, wins, 0.0)
    best = -np.inf
    import itertools
    for cells in itertools.product(range(G), repeat=K):
        ok = all(mask[i, c] for i, c in enumerate(cells))
        ok = ok and all(min((cells[i + 1] - cells[i]) % G, (cells[i] - cells[i + 1]) % G) <= wins[i] for i in range(K - 1))
        if ok:
            best = max(best, sum(f[i, c] for i, c in enumerate(cells)))
    assert sum(f[i, c] for i, c in enumerate(path)) == pytest.approx(best)


# --------------------------------------------------------------------------------------------
# lwa limits: gaps with reasons, no wrong or jumping angles
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("p", PATHS)
@pytest.mark.parametrize("branch", BRANCHES)
def test_lwa_leaves_the_feasible_set_and_says_where_and_why(p, branch):
    tr = run("lwa", p, "manipulability", branch)
    rep = tr.report()
    assert 0 < tr.ok.sum() < tr.ok.size
    assert rep["invalid_spans"]
    n_invalid = sum(s["samples"] for s in rep["invalid_spans"])
    assert n_invalid == (~tr.ok).sum()
    for s in rep["invalid_spans"]:
        assert "outside its limits" in s["reason"] or "out of reach" in s["reason"]
    assert np.all(tr.status[~tr.ok] & int(Status.Q1_LIMIT | Status.Q2_LIMIT | Status.Q3_LIMIT
                                          | Status.Q4_LIMIT | Status.TOO_FAR | Status.TOO_NEAR))
    # the feasible set really is empty there
    rr = redundancy.redundant_ranges(tr.arm, tr.p[~tr.ok])
    assert all(not r.intervals(branch) for r in rr)
    text = tr.summary()
    assert "invalid" in text and "outside its limits" in text


def test_lwa_report_names_the_joint():
    rep = run("lwa", "eq43", "manipulability").report()
    first = rep["invalid_spans"][0]
    assert first["t_start"] == 0.0 and "q3 outside its limits" in first["reason"]


def test_constant_outside_the_set_is_invalid_with_the_reason():
    tr = T.track(ARMS["2.2"], PATHS["eq43"], DT, "constant", eps=0.0)
    assert not tr.ok.any()
    assert np.all(np.isnan(tr.q))
    assert any("outside its limits" in s["reason"] for s in tr.report()["invalid_spans"])


# --------------------------------------------------------------------------------------------
# speed limits, continuity, unwrapping
# --------------------------------------------------------------------------------------------
def test_speed_limits_are_checked():
    tr = run("paper", "eq43", "manipulability")
    rep = tr.report()
    assert rep["speed_limit"] == [2.0] * 4
    ex = [s for s in rep["speed_exceeded"] if s["joint"] == "q1"]
    assert ex and all(s["peak"] > 2.0 for s in ex)                       # q1 must turn at ~2.46 rad/s
    speed = np.abs(tr.qd[:, 0])
    over = tr.t[speed > 2.0]
    assert all(any(s["t_start"] <= t <= s["t_end"] for s in ex) for t in over)
    assert rep["peak_speed"][0] == pytest.approx(np.nanmax(speed))
    assert "speed limit exceeded: q1" in tr.summary()


@pytest.mark.parametrize("a, p, pol", ALL)
def test_continuity_bound(a, p, pol):
    """max_j |q_j(t+dt) - q_j(t)| <= 2 ||Ja^-1|| sqrt(|dp|^2 + (eps_rate dt)^2) at every step."""
    tr = run(a, p, pol)
    pair = tr.ok[:-1] & tr.ok[1:]
    step = np.max(np.abs(np.diff(tr.q, axis=0)), axis=1)[pair]
    assert np.all(step <= tr.step_bound()[pair])
    assert tr.report()["continuity"]["ok"]
    assert np.all(step < 0.3)                                            # nothing like a 2 pi jump or a flip


def _on_boundary(arm, P, eps, tol=1e-6):
    out = []
    for r, e in zip(redundancy.redundant_ranges(arm, P), eps):
        d = [min(abs(lo + (e - lo) % (2 * PI) - v) for v in (lo, hi, lo + 2 * PI)) for lo, hi in r.intervals((1, 1))
             if hi - lo < 2 * PI - 1e-9]
        out.append(bool(d) and min(d) <= tol)
    return np.array(out)


@pytest.mark.parametrize("pol", ["mid-range", "manipulability", "limits"])
def test_eps_rate_is_bounded(pol):
    """|d eps/dt| <= eps_rate, except while eps is pinned to a boundary of the set that moves faster."""
    for a in ("paper", "2.2"):
        for p in PATHS:
            tr = run(a, p, pol)
            rate = np.abs(np.diff(tr.eps) / np.diff(tr.t))
            fast = np.flatnonzero(rate > T.DEFAULT_EPS_RATE + 1e-9)
            if fast.size:
                pinned = (_on_boundary(tr.arm, tr.p[fast + 1], tr.eps[fast + 1])
                          | _on_boundary(tr.arm, tr.p[fast], tr.eps[fast]))
                assert pinned.all(), (a, p, tr.t[fast[~pinned]])
            assert np.nanmax(rate) < 2 * T.DEFAULT_EPS_RATE
            assert not tr.jumps


def test_random_per_sample_breaks_the_continuity_bound():
    tr = T.track(ARMS["paper"], PATHS["eq43"], DT, "random-per-sample", seed=0)
    rep = tr.report()
    assert not rep["continuity"]["ok"] and max(rep["max_step"][1:]) > 1.0
    smooth = run("paper", "eq43", "manipulability").report()
    assert max(smooth["max_step"][1:]) < 0.05


def test_unwrapping_joint_without_limits_and_gap_with_limits():
    ring = paths.circle([0.0, 0.0, 0.5], 0.4, 4.0)                  # q1 turns once round the base
    tr = T.track(ARMS["paper"], ring, 0.02, "constant", eps=-0.3)
    assert tr.ok.all()
    assert np.max(np.abs(np.diff(tr.q[:, 0]))) < 0.05
    assert tr.q[-1, 0] - tr.q[0, 0] == pytest.approx(2 * PI)         # continuous, leaves (-pi, pi]
    lw = T.track(ARMS["lwa"], ring, 0.02, "mid-range")               # q1 limited to +-3.1415
    assert not lw.ok.all() and lw.ok.any()
    assert any("q1 outside its limits" in s["reason"] for s in lw.report()["invalid_spans"])


def test_gap_then_restart_without_branch_switch():
    tr = run("lwa", "eq44", "manipulability", (1, 1))
    runs = redkin._numeric.runs(tr.ok)
    assert len(runs) >= 2                                             # tracking resumed after a gap
    assert np.all(tr.q[tr.ok, 2] >= 0)


# --------------------------------------------------------------------------------------------
# derivatives, CSV, value type, errors
# --------------------------------------------------------------------------------------------
def test_derivatives_are_consistent_finite_differences():
    tr = run("paper", "eq44", "manipulability")
    np.testing.assert_allclose(tr.qd, np.gradient(tr.q, tr.t, axis=0))
    np.testing.assert_allclose(tr.qdd, np.gradient(tr.qd, tr.t, axis=0))
    rep = tr.report()
    assert rep["peak_accel"][1] == pytest.approx(np.max(np.abs(tr.qdd[:, 1])))


def test_to_csv_round_trip(tmp_path):
    tr = run("lwa", "eq43", "manipulability")
    f = tmp_path / "q.csv"
    tr.to_csv(f)
    head = f.read_text().splitlines()[0]
    assert head == "t,q1,q2,q3,q4,eps,qd1,qd2,qd3,qd4,ok"
    A = np.genfromtxt(f, delimiter=",", skip_header=1)
    np.testing.assert_array_equal(A[:, 0], tr.t)
    np.testing.assert_array_equal(A[:, 1:5], tr.q)
    np.testing.assert_array_equal(A[:, -1].astype(bool), tr.ok)
    buf = io.StringIO()
    tr.to_csv(buf, velocities=False)
    assert buf.getvalue().splitlines()[0] == "t,q1,q2,q3,q4,eps,ok"


def test_repr_report_and_summary():
    tr = run("2.2", "eq43", "limits")
    assert repr(tr) == "Trajectory('eq43', policy='limits', branch=(1, 1), samples=301, dt=0.01 s, valid=301/301)"
    rep = tr.report()
    for k in ("invalid_spans", "max_step", "peak_speed", "peak_accel", "speed_exceeded", "min_margin",
              "manipulability", "eps", "continuity"):
        assert k in rep
    assert rep["min_margin"][0] is None and rep["min_margin"][1] > 0
    import json
    json.dumps(rep)
    assert "joint" in str(tr) and "q4" in tr.summary()


def test_arm_method_and_callable_path():
    fn = lambda t: np.stack([0.4 + 0 * t, 0.1 * t, 0.3 + 0 * t], -1)  # noqa: E731
    tr = ARMS["paper"].track(fn, dt=0.1, policy="mid-range", duration=1.0)
    assert tr.t.size == 11 and tr.ok.all()
    with pytest.raises(ValueError, match="duration"):
        ARMS["paper"].track(fn, dt=0.1)


@pytest.mark.parametrize("kw, match", [
    (dict(dt=0), "dt"), (dict(dt=-0.01), "dt"), (dict(dt=float("nan")), "dt"), (dict(dt="a"), "dt"),
    (dict(policy="random"), "policy"), (dict(branch=(1, 0)), "branch"), (dict(branch=7), "branch"),
    (dict(eps_rate=0), "eps_rate"), (dict(eps=float("nan"), policy="constant"), "eps"),
    (dict(smooth=-1), "smooth"), (dict(grid_step=0.7), "grid_step"),
])
def test_bad_input(kw, match):
    args = dict(dt=0.05, policy="manipulability")
    args.update(kw)
    with pytest.raises(ValueError, match=match):
        T.track(ARMS["paper"], PATHS["eq43"], **args)


def test_bad_path():
    with pytest.raises(ValueError, match="path"):
        T.track(ARMS["paper"], 3, 0.1)
    nanpath = paths.Path(lambda t: np.stack([t * np.nan, t, t], -1), 1.0, name="nan")
    with pytest.raises(ValueError, match="NaN"):
        T.track(ARMS["paper"], nanpath, 0.1)


# --------------------------------------------------------------------------------------------
# property: any smooth path, arm, policy, branch
# --------------------------------------------------------------------------------------------
from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=25, deadline=None)
@given(cx=st.floats(-0.5, 0.5), cy=st.floats(-0.5, 0.5), cz=st.floats(0.0, 0.8), r=st.floats(0.02, 0.2),
       nx=st.floats(-1, 1), ny=st.floats(-1, 1), T_=st.floats(0.5, 3.0),
       arm_key=st.sampled_from(sorted(ARMS)), pol=st.sampled_from(POLICIES), branch=st.sampled_from(BRANCHES))
def test_property_any_circle(cx, cy, cz, r, nx, ny, T_, arm_key, pol, branch):
    arm = ARMS[arm_key]
    path = paths.circle([cx, cy, cz], r, T_, normal=(nx, ny, 1.0))
    tr = T.track(arm, path, 0.02, pol, branch, eps=0.3 if pol == "constant" else None)
    ok = tr.ok
    err = np.linalg.norm(redkin.kinematics.forward.position(arm, tr.q[ok]) - tr.p[ok], axis=1)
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
    assert np.all(step[pair] <= tr.step_bound()[pair])
    rep = tr.report()
    assert sum(s["samples"] for s in rep["invalid_spans"]) == (~ok).sum()


def test_limit_gap_between_samples_is_not_jumped():
    """q1 limited to +-3.1415 (lwa): a circle round x < 0 crosses q1 = pi between two samples."""
    ring = paths.circle([-0.5, 0.0, 0.0], 0.125, 1.5)
    tr = T.track(ARMS["lwa"], ring, 0.02, "mid-range")
    pair = tr.ok[:-1] & tr.ok[1:]
    assert np.all(np.abs(np.diff(tr.q[:, 0]))[pair] < 0.5)
    assert not tr.ok.all()
    assert any("q1 outside its limits" in s["reason"] for s in tr.report()["invalid_spans"])
