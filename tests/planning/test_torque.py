"""Eq. (47)'s torque bound: track(..., torque_limits=True)."""
from __future__ import annotations

import numpy as np
import pytest

import redkin
from redkin import paths

from planning.cases import dense_blame, mujoco_torques


def test_scaled_down_limits_eq44_within_limits_or_says_where():
    arm = redkin.powercube()
    tr = arm.track(paths.eq44(), 0.02, "manipulability")
    peak = np.nanmax(np.abs(tr.tau), axis=0)
    weak = arm.with_dynamics(torque_limits=peak * [2.0, 0.85, 2.0, 2.0])   # q2 now exceeds its limit
    plain = weak.track(paths.eq44(), 0.02, "manipulability")
    assert not plain.report()["torque"]["ok"]
    bounded = weak.track(paths.eq44(), 0.02, "manipulability", torque_limits=True)
    info = bounded.params["torque_limits"]
    assert bounded.valid.all()
    assert info["ok"] == bounded.report()["torque"]["ok"]
    assert info["ok"] and np.nanmax(np.abs(bounded.tau[:, 1])) <= weak.torque_limits[1]


def test_impossible_limits_say_where():
    arm = redkin.powercube()
    # 1 N m on q2: only slivers of eps (the links' centre of mass above the shoulder) hold the arm
    weak = arm.with_dynamics(torque_limits=[370, 1.0, 176, 20.1])
    tr = weak.track(paths.eq44(), 0.05, "manipulability", torque_limits=True)
    info = tr.params["torque_limits"]
    assert not info["ok"] and info["violating_samples"] > 0
    spans = tr.report()["torque"]["exceeded"]
    assert spans and all(s["joint"] == "q2" and s["peak"] > 1.0 for s in spans)
    assert "torque limit exceeded: q2" in tr.summary()


def test_torque_bound_combines_with_clearance_and_self_collision():
    """Issue 22: clearance + obstacles + self-collision + eq. (47) in one eps choice. At every 10th sample,
    1440 eps (0.25 deg) are checked independently: the IK within the joint limits, the arm off itself and the
    floor, every link ``margin`` off the scene, and the held-eps torque (central differences of the IK, MuJoCo's
    ``mj_inverse``) within the limits at the scale used; the kind blamed for emptying a sample's set is the first
    in CUT_ORDER that leaves no sampled eps, and where nothing emptied it the chosen eps meets every one."""
    arm = redkin.powercube().with_dynamics(torque_limits=[370, 45, 176, 20.1])     # q2 bounds part of eps
    scene = redkin.Scene([redkin.Plane((0, 0, 1), 0.0), redkin.Sphere((0.0, 0.3, 0.2), 0.06)])
    path, dt, margin = paths.eq43(), 0.01, 0.02
    tr = arm.track(path, dt, "clearance", obstacles=scene, margin=margin, torque_limits=True)
    emptied, scale = tr.info.emptied, tr.info.torque["scale"]
    assert set(emptied) <= {"self_collision", "obstacles", "torque", "eps_rate"}
    blamed = {k: set(v) for k, v in emptied.items()}
    seen = {"self_collision": 0, "obstacles": 0, "torque": 0}
    for i in range(1, tr.t.size - 1, 10):
        dense, left = dense_blame(arm, path, tr.t[i], dt, scene, margin, scale)
        for kind, empty in dense.items():
            # the exact sets and the 0.25 deg sampling agree, up to slivers thinner than a cell
            assert empty == (i in blamed.get(kind, ())) or (not empty and left <= 2), (kind, i, left)
            seen[kind] += empty
    assert seen["self_collision"] > 0 and seen["obstacles"] > 0            # eq. (43) meets both (the ends, the sphere)
    # where no constraint emptied the set (and eps kept its rate bound), the chosen eps meets every one
    bad = set().union(*blamed.values())
    near = {j for i in bad | set(tr.jumps) for j in range(i - 3, i + 4)}
    free = np.array([i not in near for i in range(tr.t.size)])
    for kind in ("limits", "collision", "self_collision", "torque"):
        assert tr.flags[kind][free].all(), kind
    assert tr.flags["torque"][free].sum() > 200
    print(f"\nemptied: { {k: len(v) for k, v in emptied.items()} }, torque scale {scale}, "
          f"{int(free.sum())} of {tr.t.size} samples free of any emptied set meet every constraint")


def test_torque_bound_for_four_links():
    """n >= 4: the phi search chooses within eq. (47) (phi held), checked on MuJoCo's inverse dynamics."""
    arm = redkin.YawPlanarArm(0.3, (0.3, 0.3, 0.2, 0.15))
    line = paths.line([0.5, -0.2, 0.4], [0.5, 0.2, 0.5], 1.0)
    plain = arm.track(line, 0.02)
    peak = np.nanmax(np.abs(plain.tau), axis=0)
    weak = arm.with_dynamics(torque_limits=peak * [2.0, 0.95, 2.0, 2.0, 2.0])     # q2 exceeds it as tracked
    assert np.nanmax(np.abs(weak.track(line, 0.02).tau[:, 1])) > weak.torque_limits[1]
    tr = weak.track(line, 0.02, torque_limits=True)
    assert tr.valid.all() and tr.info.torque["ok"], tr.info.torque
    tau = mujoco_torques(weak, tr.q, tr.qd, tr.qdd)
    assert np.all(np.abs(tau) <= weak.torque_limits * (1 + 1e-9))
    assert tr.report()["phi"]["max_rate"] <= 1.0 + 1e-9


def test_repulsive_with_the_torque_bound_is_checked_not_cut():
    """The baseline integrates q itself: with torque_limits=True the torque cut chooses only its start (the
    largest clearance at the first sample, within the cut), then its torques are checked and flagged."""
    scene = redkin.Scene([redkin.Sphere((0.2, 0.3, 0.55), 0.05)])
    weak = redkin.powercube().with_dynamics(torque_limits=[370, 45, 176, 20.1])
    plain = weak.track(paths.eq43(), 0.05, "repulsive", obstacles=scene)
    tr = weak.track(paths.eq43(), 0.05, "repulsive", obstacles=scene, torque_limits=True)
    assert "drift_max" in tr.info.values and "torque" in tr.flags and "torque" not in plain.flags
    assert np.allclose(tr.q[-1], plain.q[-1], atol=1e-6)               # the null-space pull forgets the start
    over = np.any(np.abs(tr.tau) > weak.torque_limits, axis=1)
    assert np.array_equal(~tr.flags["torque"], over & tr.valid) and tr.info.torque["ok"] == (not over.any())
