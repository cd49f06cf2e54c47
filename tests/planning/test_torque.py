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


def _weak_four_links():
    """A 4-link arm whose q2 motor is too weak for the end of a rising line (0.8 of the q2 peak the plain track
    needs; the other joints 5 times theirs), and the line."""
    arm = redkin.YawPlanarArm(0.3, (0.3, 0.3, 0.2, 0.15))
    line = paths.line([0.5, -0.2, 0.4], [0.5, 0.2, 0.5], 1.0)
    peak = np.nanmax(np.abs(arm.track(line, 0.02, self_collision=False).tau), axis=0)
    return arm.with_dynamics(torque_limits=peak * [5.0, 0.8, 5.0, 5.0, 5.0]), line


def test_four_link_torque_cut_given_up_within_the_rate_bound():
    """Issue 21: n >= 4, phi_rate 0.05 rad/s: towards the line's end the torque-feasible phi moves faster than the rate
    bound lets phi follow (main: 3 invalid samples, a restart). The search gives the torque cut up there as it
    does the self-collision cut: every sample valid, phi within its rate bound, the samples listed in
    ``info.emptied["torque"]``, and every sample flagged ``ok_torque = 1`` within the limits by MuJoCo's
    ``mj_inverse``; a flagged sample is a listed one."""
    weak, line = _weak_four_links()
    tr = weak.track(line, 0.02, "manipulability", torque_limits=True, phi_rate=0.05, self_collision=False)
    gone = set(tr.info.emptied["torque"])
    assert tr.valid.all() and len(gone) >= 3 and tr.report()["phi"]["max_rate"] <= 0.05 + 1e-9
    ok = tr.flags["torque"]
    tau = mujoco_torques(weak, tr.q, tr.qd, tr.qdd)
    assert np.all(np.abs(tau[ok]) <= weak.torque_limits * (1 + 1e-9))
    assert set(np.flatnonzero(~ok)) <= gone


def test_four_link_held_phi_over_the_torque_limit_is_kept_flagged_and_listed(capsys, tmp_path):
    """``"constant"`` holds phi where it breaks the torque bound (main: those samples invalid): valid, flagged
    ``ok_torque = 0`` and listed, exactly where MuJoCo's inverse dynamics exceed a limit; the violation is what
    ``redkin track``'s exit status 3 reads (``headline``), and ``redkin play`` refuses the file before a bus opens."""
    from redkin.cli import run
    from redkin.planning.violations import headline
    weak, line = _weak_four_links()
    tr = weak.track(line, 0.02, "constant", torque_limits=True, phi=[1.15, 1.33], self_collision=False)
    tau = mujoco_torques(weak, tr.q, tr.qd, tr.qdd)
    over = np.any(np.abs(tau) > weak.torque_limits * (1 + 1e-9), axis=1)
    assert tr.valid.all() and np.allclose(tr.phi, [1.15, 1.33])
    assert over.sum() >= 2 and np.array_equal(~tr.flags["torque"], over)
    assert set(np.flatnonzero(over)) <= set(tr.info.emptied["torque"])
    assert "torque" in headline(tr) and not tr.ok[over].any()
    tr.to_csv(tmp_path / "q.csv")
    code = run(["play", str(tmp_path / "q.csv"), "--sim"])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and err.count("\n") == 1 and "ok_torque = 0 (a torque limit)" in err, err
