"""Timed motion (issue 9): rest-to-rest time scalings, timed lines and waypoints, joint moves (jtraj), checked
numerically from samples: at rest at both ends, peak speed and acceleration within the requested bounds."""
from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

import redkin
from redkin import paths
from redkin.planning import joint_move, track
from redkin.planning.scaling import Quintic, Trapezoid, scaling

H = 1e-4                                   # sample step of the numerical checks (s)


def numeric(x, T, h=H):
    """Speed and acceleration magnitudes of samples x(t) (N, d) at t = 0, h, ..., T by finite differences."""
    t = np.linspace(0.0, T, int(round(T / h)) + 1)
    X = np.asarray(x(t)).reshape(t.size, -1)
    v = np.diff(X, axis=0) / np.diff(t)[:, None]
    a = np.diff(v, axis=0) / np.diff(t)[1:, None]
    return t, X, np.linalg.norm(v, axis=1), np.linalg.norm(a, axis=1)


@pytest.mark.parametrize("profile", ["trapezoid", "quintic"])
@pytest.mark.parametrize("vmax, amax", [(0.5, 1.0), (2.0, 1.0), (0.3, None), (None, 0.8)])
def test_scalings_are_rest_to_rest_within_the_bounds_and_the_fastest(profile, vmax, amax):
    if profile == "trapezoid" and amax is None:
        sc = scaling(profile, max_speed=vmax, distance=1.0)       # the Toolbox's shape: cruise 1.5 x the mean
        assert sc.peak_speed == pytest.approx(vmax)
        return
    L = 1.7
    sc = scaling(profile, max_speed=vmax, max_accel=amax, distance=L)
    t, s, v, a = numeric(lambda t: L * sc(t), sc.duration)
    assert s[0, 0] == 0.0 and s[-1, 0] == pytest.approx(L, abs=1e-12)
    assert v[0] < (amax or 10) * 2 * H and v[-1] < (amax or 10) * 2 * H           # at rest at both ends
    if vmax:
        assert v.max() <= vmax * (1 + 1e-6)
    if amax:
        assert a.max() <= amax * (1 + 1e-3)
    # the fastest: a bound is reached
    hit = [(vmax is not None and v.max() >= vmax * (1 - 1e-3)), (amax is not None and a.max() >= amax * (1 - 1e-2))]
    assert any(hit)


def test_a_given_duration_is_checked_and_the_blend_chosen():
    sc = scaling("trapezoid", duration=3.0, distance=1.0)
    assert sc == Trapezoid(3.0, 1.0)                              # the Toolbox's default, blend = T / 3
    sc = scaling("trapezoid", duration=3.0, max_speed=0.6, max_accel=0.5, distance=1.0)
    _, _, v, a = numeric(sc, 3.0)
    assert v.max() <= 0.6 + 1e-9 and a.max() <= 0.5 * (1 + 1e-3)
    with pytest.raises(ValueError, match="too short .* at least 2.828"):
        scaling("trapezoid", duration=2.0, max_accel=0.5, distance=1.0)
    with pytest.raises(ValueError, match="too short"):
        scaling("quintic", duration=1.0, max_speed=1.0, distance=1.0)
    assert scaling("quintic", duration=2.0) == Quintic(2.0)
    with pytest.raises(ValueError, match="profile"):
        scaling("cubic", duration=1.0)
    with pytest.raises(ValueError, match="needs"):
        scaling("quintic", distance=1.0)
    assert scaling("trapezoidal", duration=1.0) == scaling("trapezoid", duration=1.0)


@pytest.mark.parametrize("profile", ["trapezoid", "quintic"])
def test_timed_line_starts_and_ends_at_rest_within_the_bounds(profile):
    p0, p1 = np.array([0.4, -0.1, 0.3]), np.array([0.3, 0.2, 0.45])
    path = paths.line(p0, p1, profile=profile, max_speed=0.1, max_accel=0.2)
    t, X, v, a = numeric(path, path.duration)
    np.testing.assert_allclose(X[0], p0, atol=1e-15)
    np.testing.assert_allclose(X[-1], p1, atol=1e-12)
    assert v[0] < 0.2 * 2 * H and v[-1] < 0.2 * 2 * H
    assert v.max() <= 0.1 * (1 + 1e-6) and a.max() <= 0.2 * (1 + 1e-3)
    d = (X - p0) @ (p1 - p0) / np.linalg.norm(p1 - p0) ** 2                  # straight: on the segment
    np.testing.assert_allclose(X, p0 + d[:, None] * (p1 - p0), atol=1e-12)
    assert np.all(np.diff(d) >= -1e-15)


def test_constant_line_keeps_its_old_meaning():
    path = paths.line([0.4, 0, 0.3], [0.4, 0.2, 0.3], 2.0)
    np.testing.assert_allclose(path(1.0), [0.4, 0.1, 0.3])
    assert paths.line([0.4, 0, 0.3], [0.4, 0.2, 0.3], max_speed=0.1).duration == pytest.approx(2.0)
    with pytest.raises(ValueError, match="acceleration"):
        paths.line([0.4, 0, 0.3], [0.4, 0.2, 0.3], 2.0, max_accel=1.0)


@pytest.mark.parametrize("profile", ["trapezoid", "quintic"])
def test_timed_waypoints_stop_at_every_point_within_the_bounds(profile):
    pts = np.array([[0.4, 0, 0.3], [0.4, 0.2, 0.3], [0.3, 0.2, 0.4], [0.35, 0.0, 0.35]])
    path = paths.waypoints(pts, profile=profile, max_speed=0.15, max_accel=0.3)
    t, X, v, a = numeric(path, path.duration)
    assert v.max() <= 0.15 * (1 + 1e-6) and a.max() <= 0.3 * (1 + 1e-3)
    T = path.fn.times
    for k, tk in enumerate(T):                                                 # at rest at each point
        i = int(round((tk - path.start) / H))
        np.testing.assert_allclose(X[i], pts[k], atol=1e-9)
        assert v[max(i - 1, 0)] < 0.3 * 3 * H and v[min(i, v.size - 1)] < 0.3 * 3 * H
    slow = paths.waypoints(pts, profile=profile, max_speed=0.15, max_accel=0.3, duration=2 * path.duration)
    assert slow.duration == pytest.approx(2 * path.duration)
    with pytest.raises(ValueError, match="too short"):
        paths.waypoints(pts, profile=profile, max_speed=0.15, max_accel=0.3, duration=0.5 * path.duration)
    given = paths.waypoints(pts, times=[0, 4, 8, 12], profile=profile)
    np.testing.assert_allclose(given(np.array([0.0, 4.0, 8.0, 12.0])), pts, atol=1e-12)
    with pytest.raises(ValueError, match="smooth"):
        paths.waypoints(pts, times=[0, 4, 8, 12], profile=profile, smooth=True)


@pytest.mark.parametrize("profile", ["quintic", "trapezoid"])
def test_joint_move_is_rest_to_rest_within_the_bounds(profile):
    arm = redkin.powercube("lwa")
    q0, q1 = np.array([0.2, 0.5, -1.0, 0.2]), np.array([-0.6, 1.1, -1.5, 0.9])
    tr = joint_move(arm, q0, q1, profile=profile, max_speed=[1.0, 0.5, 0.5, 0.5], max_accel=2.0, dt=0.001)
    np.testing.assert_allclose(tr.q[0], q0, atol=1e-15)
    np.testing.assert_allclose(tr.q[-1], q1, atol=1e-12)
    qd = np.gradient(tr.q, tr.t, axis=0)                 # numerically, from the samples
    qdd = np.diff(tr.q, 2, axis=0) / 0.001 ** 2
    assert np.all(np.abs(qd[0]) <= 2.0 * 0.001) and np.all(np.abs(qd[-1]) <= 2.0 * 0.001)
    assert np.all(np.abs(qd).max(axis=0) <= np.array([1.0, 0.5, 0.5, 0.5]) * (1 + 1e-4))
    assert np.abs(qdd).max() <= 2.0 * (1 + 1e-3)
    np.testing.assert_array_equal(tr.qd[0], 0.0 * tr.qd[0])
    np.testing.assert_array_equal(np.abs(tr.qd[-1]), 0.0 * tr.qd[-1])
    np.testing.assert_allclose(tr.qd, qd, atol=2.0 * 0.001 + 1e-9)            # the analytic derivatives
    # a straight line in joint space, within the limits, on the arm's end point
    s = (tr.q - q0) @ (q1 - q0) / np.sum((q1 - q0) ** 2)
    np.testing.assert_allclose(tr.q, q0 + s[:, None] * (q1 - q0), atol=1e-12)
    np.testing.assert_allclose(tr.p, arm.position(tr.q), atol=1e-15)
    np.testing.assert_allclose(tr.path(tr.t), tr.p, atol=1e-15)
    assert tr.valid.all() and tr.report()["continuity"]["ok"] and tr.policy.name == "joint-move"


def test_joint_move_defaults_and_checks():
    arm = redkin.powercube()
    tr = joint_move(arm, [3.0, 0, 0, 0], [-3.0, 0, 0, 0])            # q1 has no limit: the short way round
    assert abs(tr.q[:, 0] - 3.0).max() == pytest.approx(2 * math.pi - 6.0)
    assert tr.params["duration"] == pytest.approx(15 / 8 * (2 * math.pi - 6.0) / 2.0)   # speed_limits 2 rad/s
    with pytest.raises(ValueError, match="outside the limits of q2"):
        joint_move(redkin.powercube("lwa"), [0, 2.5, 0, 0], [0, 0, 0, 0])
    with pytest.raises(ValueError, match="zero length"):
        joint_move(arm, [0, 0, 0, 0], [0, 0, 0, 0])
    assert joint_move(arm, [0, 0, 0, 0], [0, 0, 0, 0], duration=1.0).t[-1] == 1.0
    with pytest.raises(ValueError, match="too short"):
        joint_move(arm, [0, 0, 0, 0], [1, 0, 0, 0], duration=0.1)


def test_track_a_timed_line_from_where_the_arm_is():
    """The everyday task: a straight line from where the arm is, exported for a controller."""
    arm = redkin.powercube("lwa")
    q_now = np.array([0.0, 1.2, -1.5, -0.5])
    p0 = arm.position(q_now)
    path = paths.line(p0, p0 + [-0.05, 0.1, 0.05], profile="quintic", max_speed=0.1, max_accel=0.3)
    for policy in ("constant", "manipulability"):
        tr = track(arm, path, 0.01, policy, start=q_now)
        assert tr.valid.all() and tr.branch == (1, -1) and tr.params["rest"] is True
        np.testing.assert_allclose(tr.q[0], q_now, atol=1e-9)
        # at rest at both ends (q' from the samples, first order: the path's own speed at dt / 2 is ~1e-5 m/s)
        qd = np.gradient(tr.q, tr.t, axis=0)
        assert np.abs(qd[0]).max() < 1e-3 and np.abs(qd[-1]).max() < 1e-3, (policy, qd[0], qd[-1])
    assert pickle.loads(pickle.dumps(tr)) == tr
    timed = track(arm, path, 0.01, "manipulability", start=q_now, rest=False)     # the rate bound in seconds
    assert "rest" not in timed.params and np.abs(timed.qd[0]).max() > 0.1


# -- profile="jerk": ruckig's synchronised time-optimal jerk-limited moves ------------------------------------

def _jerk_checks(tr, v, a, j):
    """Within the bounds (the written rates and independent finite differences), synchronised, rest to rest."""
    dt = tr.dt
    tol = 1 + 1e-9
    assert np.all(np.abs(tr.qd) <= v * tol) and np.all(np.abs(tr.qdd) <= a * tol)
    assert np.all(np.abs(np.diff(tr.qdd, axis=0)) <= j * dt * tol + 1e-12)       # mean jerk over each step
    fd = np.gradient(tr.q, tr.t, axis=0)
    assert np.allclose(fd[1:-1], tr.qd[1:-1], rtol=0, atol=j * dt ** 2)          # the rates are the q's
    assert np.all(np.abs(fd) <= v * tol)
    assert np.all(tr.qd[[0, -1]] == 0) and np.all(tr.qdd[[0, -1]] == 0)
    moving = np.abs(tr.q[-1] - tr.q[0]) > 0
    for k in np.flatnonzero(moving):                     # every moving joint moves from the 2nd to the last-but-one
        assert np.all(np.abs(tr.qd[1:-1, k]) > 0)
        lo, hi = sorted((tr.q[0, k], tr.q[-1, k]))
        assert np.all((tr.q[:, k] >= lo - 1e-12) & (tr.q[:, k] <= hi + 1e-12))  # no overshoot


def test_jerk_move_is_time_optimal_on_the_limiting_joint():
    # one joint far (3 rad) at v = 1, a = 0.8, j = 8: speed and acceleration both reached, so the
    # time-optimal rest-to-rest time is d / v + v / a + a / j = 3 + 1.25 + 0.1 s
    arm = redkin.powercube()
    tr = arm.joint_move([0, 0.5, -1.0, 0.2], [3.0, 0.9, -1.4, 0.6], profile="jerk", max_speed=1.0, max_accel=0.8,
                        max_jerk=8.0, dt=0.005)
    assert tr.params["duration"] == pytest.approx(4.35, abs=1e-9)
    _jerk_checks(tr, 1.0, 0.8, 8.0)
    assert np.allclose(tr.q[-1], [3.0, 0.9, -1.4, 0.6], rtol=0, atol=1e-12)
    assert np.abs(tr.qd[:, 0]).max() == pytest.approx(1.0)             # the limiting joint reaches its bounds
    assert np.abs(tr.qdd[:, 0]).max() == pytest.approx(0.8)


@pytest.mark.parametrize("seed", range(6))
def test_jerk_moves_within_limits_and_synchronised(seed):
    rng = np.random.default_rng(seed)
    arm = redkin.powercube("lwa")
    q0, q1 = (rng.uniform(-1.5, 1.5, 4) for _ in range(2))
    v, a, j = rng.uniform(0.5, 2.0, 4), rng.uniform(0.3, 3.0, 4), rng.uniform(2.0, 30.0, 4)
    tr = arm.joint_move(q0, q1, profile="jerk", max_speed=v, max_accel=a, max_jerk=j, dt=0.002)
    _jerk_checks(tr, v, a, j)
    # the shortest duration: a shorter one given is refused, a longer one kept
    T = tr.params["duration"]
    slow = arm.joint_move(q0, q1, 1.5 * T, profile="jerk", max_speed=v, max_accel=a, max_jerk=j, dt=0.002)
    assert slow.params["duration"] == pytest.approx(1.5 * T) and np.allclose(slow.q[-1], q1, atol=1e-12)
    with pytest.raises(ValueError, match="too short"):
        arm.joint_move(q0, q1, 0.9 * T, profile="jerk", max_speed=v, max_accel=a, max_jerk=j)


def test_jerk_move_defaults_and_errors():
    arm = redkin.powercube()                                   # 2 rad/s, 0.8 rad/s^2; jerk 0.8 / 0.1 s
    tr = arm.joint_move([0, 0.5, -1.0, 0.2], [0.8, 0.9, -1.4, 0.6], profile="jerk")
    assert tr.params["max_accel"] == [0.8] * 4 and tr.params["max_jerk"] == pytest.approx([8.0] * 4)
    _jerk_checks(tr, 2.0, 0.8, 8.0)
    assert tr.policy.name == "joint-move" and tr.valid.all()
    assert pickle.loads(pickle.dumps(tr)) == tr
    with pytest.raises(ValueError, match="finite max_accel"):
        arm.with_limits(accel_limits=[np.inf] * 4).joint_move([0, 0, 0, 0], [0.1, 0, 0, 0], profile="jerk")
    with pytest.raises(ValueError, match="max_jerk goes with"):
        arm.joint_move([0, 0, 0, 0], [0.1, 0, 0, 0], max_jerk=5.0)
    with pytest.raises(ValueError, match="max_jerk"):
        arm.joint_move([0, 0, 0, 0], [0.1, 0, 0, 0], profile="jerk", max_jerk=-1.0)
