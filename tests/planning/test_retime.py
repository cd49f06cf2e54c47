"""Time-optimal retiming (planning/retime.py, TOPP-RA), checked independently of the code under test.

The limits are checked on finite differences of the written q (np.gradient here, not redkin's helper) and
on MuJoCo's ``mj_inverse`` on the arm's MJCF (compared with redkin's inverse dynamics); the path on the
implicit equations of eqs. (43) and (44); the duration against toppra called directly on the same joint path
and against a uniform slow-down; the torques in a closed-loop MuJoCo run.
"""
from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest
import toppra
import toppra.algorithm as ta
import toppra.constraint as tc

import redkin
from redkin import Plane, Scene, Sphere, paths
from redkin.dynamics import inverse_dynamics
from redkin.planning.retime import joint_path, stop_points

from planning.cases import dense_blame, mujoco_torques

DT = 0.01
JERK = 200.0            # rad/s^3, the weak-motor run's jerk limit
#: The presets carry the LWA's speed (2 rad/s), torque (370/370/176/20.1 N m) and acceleration (0.8 rad/s^2)
#: limits; powercube("lwa") also has the LWA's +-1.97 rad pitch limits, which eqs. (43) and (44) leave on every
#: branch (docs/trajectory.md), so the paper's joint ranges are used for the paths.
ARM = redkin.powercube()
SCENES = {"eq43": Scene([Plane((0, 0, 1), 0.0), Sphere((0.0, 0.3, 0.2), 0.06)]),
          "eq44": Scene([Sphere((0.0, 0.3, 0.2), 0.06)])}
_CACHE = {}


def cases():
    """(name, original, retimed) for eqs. (43)/(44) x (clearance with a scene and torque_limits, manipulability with
    torque_limits), retimed by track(..., retime=True)."""
    if not _CACHE:
        for key in ("eq43", "eq44"):
            path = getattr(paths, key)()
            # with the arm itself too: where no eps misses both (listed in info.emptied, checked by dense sampling in
            # test_clearance_and_self_collision_say_where_they_cannot_both_hold) the original collides
            # issue 22's case: a scene, torque_limits=True and retime=True at once
            a = ARM.track(path, DT, "clearance", obstacles=SCENES[key], margin=0.02, torque_limits=True)
            b = ARM.track(path, DT, "manipulability", torque_limits=True)
            _CACHE[f"{key}-clearance"] = (a, ARM.track(path, DT, "clearance", obstacles=SCENES[key], margin=0.02,
                                                       torque_limits=True, retime=True))
            _CACHE[f"{key}-torque"] = (b, ARM.track(path, DT, "manipulability", torque_limits=True, retime=True))
    return _CACHE


def on_path_residual(key, p):
    """Distance-like residual (m) of points p (N, 3) from eq. (43) / (44), from their implicit equations."""
    x, y, z = p.T
    if key == "eq43":       # x = 0.1 sin w, z = 0.4 - 0.1 cos w, y = 0.1 + x / 2
        r = 0.1 * np.abs(np.hypot(x / 0.1, (0.4 - z) / 0.1) - 1.0)
    else:                   # z = 0.3 - 0.2 t, x = 0.1 sin(2 pi t / 3), y = 0.1 + x / 2
        t = (0.3 - z) / 0.2
        r = np.abs(x - 0.1 * np.sin(2 * np.pi * t / 3))
    return np.maximum(r, np.abs(y - 0.1 - x / 2))


@pytest.mark.parametrize("name", ["eq43-clearance", "eq43-torque", "eq44-clearance", "eq44-torque"])
def test_retimed_within_every_limit_on_the_path(name):
    tr, rt = cases()[name]
    key = name.split("-")[0]
    arm = rt.arm
    assert tr.valid.all() and rt.valid.all()
    # the written samples: joint limits, speed, acceleration (finite differences of q, and the written rates)
    q, t = rt.q, rt.t
    assert np.allclose(np.diff(t), DT, rtol=0, atol=1e-12)
    lim = arm.limits
    limited = lim[:, 1] - lim[:, 0] < 2 * np.pi - 1e-9                # [-pi, pi] = no limit (unwrapped joints)
    assert np.all((q[:, limited] >= lim[limited, 0] - 1e-12) & (q[:, limited] <= lim[limited, 1] + 1e-12))
    assert np.all(np.abs(np.diff(q, axis=0)) < 0.1)                   # continuous: no 2 pi wrap in the written q
    qd_fd = np.gradient(q, t, axis=0)
    qdd_fd = np.gradient(qd_fd, t, axis=0)
    tol = 1 + 1e-9
    for qd, qdd in ((qd_fd, qdd_fd), (rt.qd, rt.qdd)):
        assert np.all(np.abs(qd) <= arm.speed_limits * tol)
        assert np.all(np.abs(qdd) <= arm.accel_limits * tol)
        # torques: MuJoCo's inverse dynamics of the arm's MJCF, equal to redkin's, within the limits
        tau_mj = mujoco_torques(arm, q, qd, qdd)
        tau = inverse_dynamics(arm, q, qd, qdd)
        assert np.max(np.abs(tau - tau_mj)) <= 1e-9 * np.abs(tau_mj).max()
        assert np.all(np.abs(tau_mj) <= arm.torque_limits * tol)
    # from rest to rest; the end point on the path (its implicit equations) and on the original's eps path
    assert np.all(rt.qd[[0, -1]] == 0.0) and np.all(np.abs(qd_fd[[0, -1]]) <= arm.accel_limits * DT)
    assert on_path_residual(key, arm.position(q)).max() <= 1e-9
    assert on_path_residual(key, tr.arm.position(tr.q)).max() <= 1e-9
    assert np.allclose(rt.q[[0, -1]], tr.q[[0, -1]], rtol=0, atol=1e-9)
    if "clearance" in name:          # the scene's margin holds where the original held it (nothing emptied there)
        gone = tr.info.emptied
        emptied = set(gone.get("obstacles", ())) | set(gone.get("eps_rate", ())) | set(tr.jumps)
        held = [i for i in range(tr.t.size) if not emptied & set(range(i - 1, i + 2))]
        t_orig = rt.path.fn.original_time(rt.path.fn.s_of(rt.t)[0])
        near = np.isin(np.searchsorted(tr.t - tr.t[0], t_orig), held) & np.isin(
            np.searchsorted(tr.t - tr.t[0], t_orig) - 1, held)
        assert near.sum() > 100                   # (a part of the retimed time is spent in the jumps, between stops)
        # on the original samples exactly (the free sets are exact); between them, where the retimed eps is the
        # spline through samples on the free set's boundary, within 0.1 mm of it (measured: 0.03 mm on eq. 43)
        assert np.nanmin(rt.clearance[near]) >= 0.02 - 1e-4 and np.nanmin(tr.clearance[held]) >= 0.02 - 1e-9
    r = rt.params["retime"]
    print(f"\n{name}: {r['original_duration']:.2f} s -> {r['duration']:.2f} s, peaks {r['peak']}")
    assert r["duration"] == pytest.approx(t[-1]) and r["path_error"] <= 1e-9


@pytest.mark.parametrize("key", ["eq43", "eq44"])
def test_clearance_and_self_collision_say_where_they_cannot_both_hold(key):
    """Issue 22: the clearance track with the arm itself lists, by kind, the samples where the combination is
    empty; checked at every 10th sample by dense eps sampling (planning.cases.dense_blame)."""
    tr, _ = cases()[f"{key}-clearance"]
    blamed = {k: set(v) for k, v in tr.info.emptied.items()}
    assert blamed.get("self_collision") and (key == "eq44" or blamed.get("obstacles"))
    for i in range(0, tr.t.size, 10):
        dense, left = dense_blame(ARM, tr.path, tr.t[i], DT, SCENES[key], 0.02)
        for kind, empty in dense.items():
            assert empty == (i in blamed.get(kind, ())) or (not empty and left <= 2), (kind, i, left)
    # and where neither emptied the set, the tracked eps meets both
    ok = ~np.isin(np.arange(tr.t.size), sorted(blamed.get("self_collision", set()) | blamed.get("obstacles", set())))
    assert tr.flags["collision"][ok].all() and tr.flags["self_collision"][ok].all()
    print(f"\n{key}: emptied by kind { {k: len(v) for k, v in blamed.items()} } of {tr.t.size} samples")


def toppra_direct(tr, batched_limits):
    """toppra on the same joint path (retime's dense IK resampling of the path, its spline over the joint-space
    arc length, toppra's SplineInterpolator, one per piece between the stop points, from rest to rest) and grid,
    with toppra's own JointTorqueConstraint and a per-gridpoint inverse-dynamics callable."""
    v, a, tq = batched_limits
    jp = joint_path(tr)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(jp.q, axis=0), axis=1))])
    arm = tr.arm
    cons = [tc.JointVelocityConstraint(np.column_stack([-v, v])),
            tc.JointAccelerationConstraint(np.column_stack([-a, a]), tc.DiscretizationType.Interpolation),
            tc.JointTorqueConstraint(lambda q, qd, qdd: inverse_dynamics(arm, q, qd, qdd), np.column_stack([-tq, tq]),
                                     np.zeros(4), tc.DiscretizationType.Collocation)]
    total = 0.0
    for lo, hi in zip(jp.breaks[:-1], jp.breaks[1:]):         # rest to rest between the path's stop points
        grid = s[lo:hi + 1]
        path = toppra.SplineInterpolator(grid, jp.q[lo:hi + 1])
        total += ta.TOPPRA(cons, path, gridpoints=grid, solver_wrapper="seidel").compute_trajectory(0, 0).duration
    return total


def naive_duration(tr):
    """The smallest uniform slow-down k of the original (t -> k t) within speed, acceleration and torque limits."""
    arm = tr.arm
    k_v = np.max(np.abs(tr.qd) / arm.speed_limits)
    k_a = math.sqrt(np.max(np.abs(tr.qdd) / arm.accel_limits))
    g = inverse_dynamics(arm, tr.q, 0 * tr.q, 0 * tr.q)
    dyn = inverse_dynamics(arm, tr.q, tr.qd, tr.qdd) - g         # scales with 1 / k^2
    lo, hi = 1e-3, 1e3
    for _ in range(100):
        k = math.sqrt(lo * hi)
        lo, hi = (lo, k) if np.all(np.abs(g + dyn / k ** 2) <= arm.torque_limits) else (k, hi)
    return max(k_v, k_a, hi, 1.0) * (tr.t[-1] - tr.t[0])


# eq43-clearance's eps jumps where no eps path meets the rate bound (info.emptied["eps_rate"]): both ends of each
# jump are stop points, for retime and for toppra direct (one spline through a jump made toppra alone 3x faster
# than retime, its limits broken between gridpoints by far, and retime crawl)
@pytest.mark.parametrize("name", ["eq43-clearance", "eq43-torque", "eq44-clearance", "eq44-torque"])
@pytest.mark.parametrize("accel", [None, 20.0])
def test_duration_against_toppra_direct_and_naive(name, accel):
    tr, rt = cases()[name]
    if accel is not None:                                  # the torque and speed bounds bind, not 0.8 rad/s^2
        arm = tr.arm.with_dynamics(torque_limits=[3.0, 370, 176, 20.1]).with_limits(accel_limits=[accel] * 4)
        tr = dataclasses.replace(tr, arm=arm)                    # the same trajectory on the changed arm
        rt = tr.retime()
    limits = (tr.arm.speed_limits, tr.arm.accel_limits, tr.arm.torque_limits)
    direct = toppra_direct(tr, limits)
    ours = rt.params["retime"]["duration"]
    naive = naive_duration(tr)
    print(f"\n{name} accel {accel}: retimed {ours:.4f} s, toppra direct {direct:.4f} s "
          f"({100 * (ours / direct - 1):+.3f} %), naive slow-down {naive:.4f} s (ratio {naive / ours:.3f})")
    # eq43-clearance on the 3 N m base motor: +1.8 % (measured): toppra holds the torque bound at its gridpoints
    # only, and between them on that path (27 stop points, sharp bends) the written samples exceed it, so retime
    # tightened it locally to 69 % (params["retime"]["scales"]); issue 22's 1 % is for the presets' limits
    assert abs(ours / direct - 1) <= (0.02 if (name, accel) == ("eq43-clearance", 20.0) else 0.01)
    assert naive > ours


def test_simulated_retimed_run_never_saturates():
    """A weak base motor (3 N m on q1): eq. (43) at its own timing needs 4.7 N m and saturates; retimed, not.

    The retiming keeps 10 % of the torque for the controller's feedback, is sampled at the controller's
    1 ms and is jerk-limited (JERK): a time-optimal motion rides its torque bound, computed torque adds
    Kp e + Kd e', and the spline reference rings where the acceleration switches (at every stop point, from
    full deceleration to full acceleration): without a jerk limit 8 samples of 4187 saturate (docs/trajectory.md).
    """
    weak = ARM.with_dynamics(torque_limits=[3.0, 370, 176, 20.1]).with_limits(accel_limits=[20.0] * 4)
    # with the arm itself: eps rides the self-collision cut's moving boundary up to 2.66 s and turns back where the
    # cut ends (every eps collides from 2.67 s: info.emptied["self_collision"]): a corner of the joint path, where
    # the retimed motion stops (a stop point, retime.stop_points; one spline through it overshoots, and the
    # tightening of TOPP-RA's gridpoint bounds around its spline artefact made the path "uncontrollable")
    tr = weak.track(paths.eq43(), DT, "manipulability")
    assert tr.info.emptied["self_collision"] and 266 in stop_points(tr.q)
    assert np.nanmax(np.abs(tr.tau[:, 0])) > 3.0
    rt = tr.retime(torque=0.9 * weak.torque_limits, dt=0.001, jerk=JERK)
    assert np.nanmax(np.abs(rt.tau[:, 0])) <= 2.7 * (1 + 1e-9)
    before = redkin.simulate(tr, "computed-torque")
    after = redkin.simulate(rt, "computed-torque")
    exceeded = np.abs(tr.tau[:, 0]) > 3.0
    sat = before.saturated[:, 0]
    print(f"\nsaturated samples (1 kHz): original {int(sat.sum())} on q1 "
          f"(exceeds at {int(exceeded.sum())} of {tr.t.size} samples), retimed {int(after.saturated.sum())}; "
          f"duration {tr.t[-1]:.2f} -> {rt.t[-1]:.2f} s, stops at {rt.path.fn.breaks}")
    assert sat.any() and not after.saturated.any()
    # it saturates where the trajectory exceeded the limit: within each span of samples over 3 N m
    from redkin._numeric import runs
    for a, b in runs(exceeded):
        assert sat[(before.t >= tr.t[a]) & (before.t <= tr.t[b - 1])].any()


def test_retime_refuses():
    lwa = redkin.powercube("lwa").track(paths.eq43(), DT, "manipulability")
    with pytest.raises(ValueError, match="every sample valid"):
        lwa.retime()
    tr = ARM.track(paths.eq43(), 0.05, "manipulability")
    with pytest.raises(ValueError, match="jerk"):
        tr.retime(jerk=-10.0)
    with pytest.raises(ValueError, match="accel"):
        tr.retime(accel=-1.0)
    with pytest.raises(ValueError, match="gravity alone"):
        tr.retime(torque=[370, 1.0, 176, 20.1])


def test_retime_options_and_values():
    tr = ARM.track(paths.eq43(), 0.05, "manipulability")
    rt = tr.retime(accel=5.0, dt=0.02, torque=False)
    assert rt.dt == 0.02 and rt.params["retime"]["limits"]["torque"] is None
    assert rt == redkin.Trajectory.from_json(rt.to_json(), rt.arm) and rt.retime(accel=5.0, torque=False).valid.all()
    assert np.all(np.abs(rt.qdd) <= 5.0 * (1 + 1e-9))
    assert rt.report()["accel_exceeded"] and all(x["limit"] == 0.8 for x in rt.report()["accel_exceeded"])
    assert ARM.accel_limits.tolist() == [0.8] * 4


def _line_distance(p, a, b):
    """Distance (m) of points p (N, 3) from the segment a-b, and their fraction along it."""
    d = (b - a) / np.linalg.norm(b - a)
    u = (p - a) @ d
    return np.linalg.norm((p - a) - u[:, None] * d, axis=1), u / np.linalg.norm(b - a)


@pytest.mark.parametrize("arm", [redkin.powercube("lwa"), redkin.YawPlanarArm(0.3, (0.3, 0.25, 0.2, 0.1),
                                                                             speed_limits=[2.0] * 5,
                                                                             accel_limits=[0.8] * 5)],
                         ids=["lwa", "4-link"])
def test_rest_to_rest_line_retimed(arm):
    """A quintic line from rest to rest (dq/dt = 0 at its ends), on the LWA and on a 4-link arm."""
    q_now = np.array([0.0, 1.2, -1.5, -0.5] + [0.3] * (len(arm.links) - 3))
    p0 = arm.position(q_now)
    p1 = p0 + [-0.05, 0.1, 0.05]
    line = paths.line(p0, p1, profile="quintic", max_speed=0.1, max_accel=0.3)
    tr = arm.track(line, DT, start=q_now)
    rt = tr.retime()
    dist, frac = _line_distance(arm.position(rt.q), p0, p1)
    assert dist.max() <= 1e-9 and np.all(np.diff(frac) >= -1e-12) and frac[0] == pytest.approx(0, abs=1e-12)
    assert frac[-1] == pytest.approx(1.0, abs=1e-9)
    qd = np.gradient(rt.q, rt.t, axis=0)
    assert np.all(np.abs(qd) <= arm.speed_limits * (1 + 1e-9))
    assert np.all(np.abs(np.gradient(qd, rt.t, axis=0)) <= arm.accel_limits * (1 + 1e-9))
    assert np.all(np.abs(inverse_dynamics(arm, rt.q, rt.qd, rt.qdd)) <= arm.torque_limits)
    assert np.all(rt.qd[[0, -1]] == 0) and rt.q.shape[1] == len(arm.links) + 1
    r = rt.params["retime"]
    assert max(r["peak"].values()) > 0.99                                   # time-optimal: a limit binds


def assert_within_jerk_limits(key, rt, jerk):
    """Every written sample of ``rt`` within the speed, acceleration, torque (MuJoCo) and jerk limits, the rates
    by finite differences of the written q (np.gradient) up to third order, the end point on path ``key``."""
    arm, q, t = rt.arm, rt.q, rt.t
    qd = np.gradient(q, t, axis=0)
    qdd = np.gradient(qd, t, axis=0)
    qddd = np.gradient(qdd, t, axis=0)
    tol = 1 + 1e-9
    assert np.all(np.abs(qd) <= arm.speed_limits * tol) and np.all(np.abs(qdd) <= arm.accel_limits * tol)
    assert np.all(np.abs(qddd) <= jerk * tol)
    for v, acc in ((qd, qdd), (rt.qd, rt.qdd)):
        assert np.all(np.abs(mujoco_torques(arm, q, v, acc)) <= arm.torque_limits * tol)
    assert on_path_residual(key, arm.position(q)).max() <= 1e-9 and np.all(rt.qd[[0, -1]] == 0.0)


def test_jerk_lp_not_converging_is_warped(monkeypatch):
    """Where the LP's tightening rounds run out (one round allowed here), its clock with the least excess is
    slowed down locally (method "toppra+jerk-lp-warp"): every written sample within every limit all the same."""
    from redkin.planning import retime as R
    monkeypatch.setattr(R, "LP_ROUNDS", 1)
    tr = ARM.track(paths.eq43(), 0.05, "manipulability")
    rt = tr.retime(jerk=2.0)
    r = rt.params["retime"]
    assert r["method"] == "toppra+jerk-lp-warp" and r["lp_rounds"] == 1 and r["warp_max"] > 1.0
    assert_within_jerk_limits("eq43", rt, 2.0)
    assert r["duration"] > r["jerk_free_duration"]
    assert rt == redkin.Trajectory.from_json(rt.to_json(), rt.arm)


@pytest.mark.parametrize("key", ["eq43", "eq44"])
def test_jerk_limited_retime(key):
    """retime(jerk=): every written sample within speed, acceleration, torque (MuJoCo) and jerk limits, the jerk
    by third finite differences of the written q (np.gradient), the end point on the path; slower than the
    jerk-free retiming (the ratio printed, docs/trajectory.md)."""
    tr, rt0 = cases()[f"{key}-torque"]
    jerk = 2.0
    rt = tr.retime(jerk=jerk)
    assert_within_jerk_limits(key, rt, jerk)
    r, r0 = rt.params["retime"], rt0.params["retime"]
    assert r["jerk_free_duration"] == pytest.approx(r0["duration"], rel=1e-9) and r["duration"] > r0["duration"]
    # the jerk LP's timing (sequential LP, checked on the written samples): measured 1.43x the jerk-free optimum (a
    # lower bound) on eq. (43) and 1.09x on eq. (44); the former warped clock took 1.63x and 1.13x, the uniform
    # slow-down before it 3.06x and 1.28x
    assert r["method"] == "toppra+jerk-lp"
    assert r["duration"] <= {"eq43": 1.5, "eq44": 1.12}[key] * r0["duration"]
    assert rt == redkin.Trajectory.from_json(rt.to_json(), rt.arm)          # the warped clock is written exactly
    # the jerk-free retiming's own third differences exceed it (its acceleration switches at the gridpoints)
    assert np.abs(np.gradient(np.gradient(rt0.qd, rt0.t, axis=0), rt0.t, axis=0)).max() > jerk
    print(f"\n{key} jerk {jerk} rad/s^3: {r0['duration']:.2f} s jerk-free -> {r['duration']:.2f} s "
          f"(x{r['duration'] / r0['duration']:.2f}), window {r['window']:.3f} s, peaks {r['peak']}")
