"""Check before send (redkin.hardware.safety): each limit refused with the sample, the joint and the limit named."""
import numpy as np
import pytest

import redkin
from redkin import paths
from redkin.hardware.safety import ModuleLimits, SafetyError, check_first_step, check_flags, check_start, \
    check_target, check_trajectory, step_times_ms

from hardware.cases import ARM, EQ43_MAX_ACC, IDS

MODULES = ModuleLimits(IDS, [-3.1415, -1.97, -1.97, -1.97], [3.1415, 1.97, 1.97, 1.97], [2.0] * 4,
                       [EQ43_MAX_ACC] * 4)


def ramp(n=11, dt=0.01, joint=1, speed=1.0, start=0.0):
    t = np.arange(n) * dt
    q = np.zeros((n, 4))
    q[:, joint] = start + speed * t
    return t, q


def test_a_feasible_trajectory_passes_and_gives_the_step_times(traj):
    ms = check_trajectory(ARM, traj.t, traj.q, MODULES, ok=traj.ok)
    assert ms.shape == (traj.t.size - 1,) and set(ms.tolist()) == {10}


def test_position_over_the_arm_limit_names_sample_and_joint():
    t, q = ramp(speed=1.0, start=1.9)                         # q2 passes 1.97 rad at t = 0.07 s -> sample 8
    with pytest.raises(SafetyError, match=r"sample 8 \(t = 0.08 s\): q2 = 1.98 rad is above the upper limit 1.97") as e:
        check_trajectory(ARM, t, q)
    assert (e.value.sample, e.value.joint, e.value.limit) == (8, 1, "arm position")


def test_speed_over_the_arm_limit_names_the_step():
    t, q = ramp(speed=2.5, joint=3)
    with pytest.raises(SafetyError, match=r"step 0 -> 1 .*q4 \(joint 4\) would move at 2.5 rad/s, above its limit 2") \
            as e:
        check_trajectory(ARM, t, q)
    assert (e.value.sample, e.value.joint) == (1, 3)


def test_torques_are_checked_against_the_arm_torque_limits(traj):
    """The torque bound: refused just under the trajectory's peak |tau| (Trajectory.tau), passed just above it;
    a payload the arm carries counts; a target alone (no motion) is not torque-checked."""
    peak = np.nanmax(np.abs(traj.tau), axis=0)
    j = int(np.argmax(peak / np.asarray(ARM.torque_limits)))
    i = int(np.nanargmax(np.abs(traj.tau[:, j])))
    just_under = peak.copy() * 2
    just_under[j] = peak[j] * 0.999
    with pytest.raises(SafetyError, match=rf"q{j + 1} \(joint {j + 1}\) needs .* N m, beyond its torque limit") as e:
        check_trajectory(ARM.with_dynamics(torque_limits=just_under), traj.t, traj.q, ok=traj.ok)
    assert (e.value.joint, e.value.limit) == (j, "torque") and abs(e.value.sample - i) <= 2
    check_trajectory(ARM.with_dynamics(torque_limits=peak * 1.01), traj.t, traj.q, ok=traj.ok)
    with pytest.raises(SafetyError, match="torque limit"):
        check_trajectory(ARM.with_dynamics(torque_limits=peak * 1.01, payload=2.0), traj.t, traj.q, ok=traj.ok)
    check_target(ARM.with_dynamics(torque_limits=[1e-3] * 4), traj.q[0])


def test_module_limits_read_back_are_checked_in_module_coordinates():
    mod = ModuleLimits(IDS, [-3, -1.97, -1.97, -1.97], [3, 1.97, 0.05, 1.97], [2.0, 2.0, 2.0, 0.5], [10.0] * 4)
    t, q = ramp(joint=2, speed=1.0)                           # q3 reaches 0.06 at sample 6
    with pytest.raises(SafetyError, match=r"sample 6 .*module 5 as 0.06 rad, above the module's FMAXPOS 0.05") as e:
        check_trajectory(ARM, t, q, mod)
    assert (e.value.module_id, e.value.limit) == (5, "FMAXPOS")
    t, q = ramp(joint=3, speed=1.0)
    with pytest.raises(SafetyError, match=r"module 6 \(q4\) would move at 1 rad/s, above the module's FMAXVEL 0.5"):
        check_trajectory(ARM, t, q, mod)
    # a module mounted the other way round: q4 = +0.06 is sent as -0.06 - 0.0
    t, q = ramp(joint=2, speed=-1.0)
    with pytest.raises(SafetyError, match="module 5 as 0.06 rad"):
        check_trajectory(ARM, t, q, mod, directions=[1, 1, -1, 1])


def test_nan_and_invalid_samples_are_refused():
    t, q = ramp()
    q[4, 2] = np.nan
    with pytest.raises(SafetyError, match=r"sample 4 \(t = 0.04 s\): q3 is nan"):
        check_trajectory(ARM, t, q)
    t, q = ramp()
    ok = np.ones(t.size, bool)
    ok[3] = False
    with pytest.raises(SafetyError, match=r"sample 3 .* is marked not ok \(a constraint of its track is not met"):
        check_trajectory(ARM, t, q, ok=ok)
    q[3] = np.nan                                             # marked not ok and without a configuration
    with pytest.raises(SafetyError, match=r"sample 3 .* is marked not ok \(no IK solution\)"):
        check_trajectory(ARM, t, q, ok=ok)
    q[3] = 9.0                                                # a limit it breaks is named before the flag
    with pytest.raises(SafetyError, match=r"sample 3 .*q1 = 9 rad is above the upper limit"):
        check_trajectory(ARM, t, q, ok=ok)


def test_accelerations_against_the_arm_and_fmaxacc():
    """A speed step of 0.5 rad/s between two 10 ms steps at sample 5: (0.5 - 0) / 0.01 = 50 rad/s^2 there,
    by hand; refused over a limit of 49 rad/s^2 (arm or module), passed at 51."""
    t = np.arange(11) * 0.01
    q = np.zeros((11, 4))
    q[6:, 2] = 0.5 * (t[6:] - t[5])                          # q3 at rest until sample 5, then 0.5 rad/s
    mod = lambda a: ModuleLimits(IDS, [-3] * 4, [3] * 4, [2.0] * 4, [100.0, 100.0, a, 100.0])  # noqa: E731
    with pytest.raises(SafetyError, match=r"sample 5 \(t = 0.05 s\): q3 \(joint 3\) would accelerate at 50 "
                                          r"rad/s\^2, above its limit 49 rad/s\^2") as e:
        check_trajectory(ARM.with_limits(accel_limits=[49.0] * 4), t, q, torque=False)
    assert (e.value.sample, e.value.joint, e.value.limit) == (5, 2, "arm acceleration")
    with pytest.raises(SafetyError, match=r"sample 5 .*module 5 \(q3\) would accelerate at 50 rad/s\^2, above "
                                          r"the module's FMAXACC 49") as e:
        check_trajectory(ARM, t, q, mod(49.0), torque=False)
    assert (e.value.module_id, e.value.limit) == (5, "FMAXACC")
    check_trajectory(ARM.with_limits(accel_limits=[51.0] * 4), t, q, mod(51.0), torque=False)
    # uneven steps: the change of speed over the mean of the two step times (0.5 / 0.015 = 33.3 rad/s^2)
    t2 = np.array([0.0, 0.01, 0.03])
    q2 = np.zeros((3, 4))
    q2[2, 0] = 0.5 * 0.02
    with pytest.raises(SafetyError, match=r"q1 \(joint 1\) would accelerate at 33.3333 rad/s\^2"):
        check_trajectory(ARM.with_limits(accel_limits=[30.0] * 4), t2, q2, torque=False)


def test_flags_name_the_kind_and_the_sample():
    t = np.arange(5) * 0.01
    check_flags(t, {"ok": np.ones(5), "ok_speed": np.ones(5)})
    check_flags(t, {})
    flags = {"ok": [1, 1, 0, 0, 1], "ok_collision": [1, 1, 0, 1, 1], "ok_accel": [1, 1, 1, 0, 1]}
    with pytest.raises(SafetyError, match=r"marks sample 2 \(t = 0.02 s\) as violating: ok_collision = 0 "
                                          r"\(an obstacle within the margin \(collision\)\), ok = 0 .*flagged samples: "
                                          r"ok_accel 1, ok_collision 1, ok 2") as e:
        check_flags(t, flags)
    assert (e.value.sample, e.value.limit) == (2, "ok_collision")
    with pytest.raises(SafetyError, match=r"sample 4 .*ok_self_collision = 0 \(a self-collision\)"):
        check_flags(t, {"ok_self_collision": [1, 1, 1, 1, 0]})
    with pytest.raises(SafetyError, match=r"column ok_speed, sample 1: nan is not a flag"):
        check_flags(t, {"ok_speed": [1, np.nan, 1, 1, 1]})
    with pytest.raises(SafetyError, match=r"column ok, sample 3: 2.0 is not a flag"):
        check_flags(t, {"ok": [1, 1, 1, 2, 1]})


def test_the_first_step_from_where_the_modules_are():
    check_first_step(ARM, [0, 0, 0, 0], [0.01, 0, 0, 0], 10)                 # 1 rad/s
    with pytest.raises(SafetyError, match=r"first step, from where module 6 \(q4\) is \(0.03 rad\), would move it "
                                          r"at 3 rad/s, above 2 rad/s") as e:
        check_first_step(ARM, [0, 0, 0, 0.03], [0, 0, 0, 0], 10, MODULES, IDS)
    assert (e.value.module_id, e.value.limit) == (6, "start")


def test_the_paper_arm_trajectory_is_refused_on_the_lwa_arm():
    tr = redkin.powercube().track(paths.eq43(), 0.01, "manipulability")   # needs the links past +-1.97 rad
    with pytest.raises(SafetyError, match=r"sample 0 .*q3 = 2.* above the upper limit 1.97 rad \(arm limits\)"):
        check_trajectory(ARM, tr.t, tr.q, ok=tr.valid)


@pytest.mark.parametrize("t, msg", [([0, 0.0105], "whole number of ms"), ([0, 0.0], "whole number"),
                                    ([0, 40.0], "1..32767"), ([0.02, 0.01], "whole number")])
def test_step_times_must_be_whole_ms(t, msg):
    with pytest.raises(SafetyError, match=msg):
        step_times_ms(t)


def test_shapes_are_checked():
    with pytest.raises(SafetyError, match="at least 2 samples"):
        check_trajectory(ARM, [0.0], np.zeros((1, 4)))
    with pytest.raises(SafetyError, match=r"shape \(3, 4\)"):
        check_trajectory(ARM, [0, 0.01, 0.02], np.zeros((3, 3)))


def test_start_and_target():
    check_start([0.001, 0, 0, 0], [0, 0, 0, 0], 0.01)
    with pytest.raises(SafetyError, match=r"module 4 \(q2\) is at 0.5 rad, 0.5 rad from"):
        check_start([0, 0.5, 0, 0], [0, 0, 0, 0], 0.01, IDS)
    with pytest.raises(SafetyError, match="q3 is at nan rad"):
        check_start([0, 0, np.nan, 0], [0, 0, 0, 0], 0.01)
    check_target(ARM, [0, 1.9, 0, 0], MODULES)
    with pytest.raises(SafetyError, match="above the upper limit"):
        check_target(ARM, [0, 2.0, 0, 0])


# -- the motion between the samples (check_motion, play --obstacles) -----------------------------------------------
def _stretched(q1):
    """The LWA arm stretched out horizontally at yaw angles q1 (K,)."""
    return np.column_stack([q1, np.zeros((len(q1), 3))])


def test_motion_radii_bound_the_points_motion():
    """No point of a capsule moves more than sum_j |dq_j| R[k, j] on a joint-space segment (dense sampling of
    random segments, the chain points by forward.joint_positions, the column (O-C and its offset C-A to the
    shoulder) and the radial and lateral offsets included)."""
    from redkin.hardware.safety import motion_radii
    from redkin.kinematics import joint_positions
    from redkin.obstacles.capsules import fold_column, segment_points
    rng = np.random.default_rng(5)
    for arm in (ARM, redkin.YawPlanarArm(0.3, (0.3, 0.25, 0.2), lateral_offset=0.05),
                redkin.YawPlanarArm(0.1, (0.11, 0.13, 0.1), radial_offset=0.03),
                redkin.YawPlanarArm(0.3, (0.3, 0.25, 0.2), radial_offset=-0.04, lateral_offset=0.05)):
        R = motion_radii(arm)
        qa = rng.uniform(-2, 2, (200, 4))
        dq = rng.uniform(-0.5, 0.5, (200, 4))
        s = np.linspace(0, 1, 33)
        P = segment_points(arm, np.asarray(joint_positions(arm, qa[:, None, :] + s[None, :, None] * dq[:, None, :])))
        u = np.linspace(0, 1, 9)
        pts = P[:, :, :-1, None, :] + u[None, None, None, :, None] * (P[:, :, 1:, None, :] - P[:, :, :-1, None, :])
        moved = np.linalg.norm(pts - pts[:, :1], axis=-1).max(axis=(1, 3))          # (200, segments)
        moved = -fold_column(-moved, arm, axis=-1)                 # (200, 4 capsules): the column's farther segment
        bound = np.abs(dq) @ R.T
        assert np.all(moved <= bound + 1e-12) and np.median(moved[:, 1:] / bound[:, 1:]) > 0.3   # a bound, not slack


def test_samples_clear_but_the_motion_between_hits_is_refused():
    from redkin.hardware.safety import check_motion
    from redkin.kinematics import joint_positions
    from redkin.obstacles import Scene, Sphere
    z = float(np.asarray(joint_positions(ARM, np.zeros(4)))[1, 2])            # the shoulder's height
    t = np.array([0.0, 1.0, 2.0])
    q = _stretched([0.0, 1.0, 2.0])
    ball = Scene([Sphere((0.5 * np.cos(0.5), 0.5 * np.sin(0.5), z), 0.04)])   # between samples 0 and 1
    from redkin.obstacles import clearance
    assert np.all(clearance(ARM, q, ball, t, self_collision=False) > 0.1)     # every sample is clear by 10 cm
    with pytest.raises(SafetyError, match=r"the motion from sample 0 \(t = 0 s\) to sample 1 .* hits obstacle 0: "
                                          r"link .* at 50% of the step") as e:
        check_motion(ARM, t, q, ball, 0.02)
    assert (e.value.sample, e.value.limit) == (1, "obstacle")
    aside = Scene([Sphere((0.5 * np.cos(-1.0), 0.5 * np.sin(-1.0), z), 0.04)])   # not swept by the motion
    check_motion(ARM, t, q, aside, 0.02)
    # a moving obstacle that crosses the arm's path between two samples where the arm stands still
    from redkin.obstacles.shapes import Linear
    still = _stretched([0.0, 0.0, 0.0])
    crossing = Scene([Sphere((0.4, -0.3, z), 0.03, motion=Linear((0.0, 0.6, 0.0)))])     # y = -0.3 -> 0.3 -> 0.9
    assert np.all(clearance(ARM, still, crossing, t, self_collision=False) > 0.1)
    with pytest.raises(SafetyError, match="hits obstacle 0"):
        check_motion(ARM, t, still, crossing, 0.02)


def test_motion_check_proves_a_close_pass_by_subdivision():
    """A step that passes 1 cm from an obstacle: the one-shot bound does not prove it (the arm's tip moves
    0.8 m), halving does; the same step 1 cm into it is found at the midpoint."""
    from redkin.hardware.safety import check_motion
    from redkin.kinematics import joint_positions
    from redkin.obstacles import Scene, Sphere
    z = float(np.asarray(joint_positions(ARM, np.zeros(4)))[1, 2])
    t = np.array([0.0, 1.0])
    q = _stretched([0.0, 1.0])
    top = z + ARM.link_radii[1] + 0.04 + 0.01                                    # 1 cm above link A-B's capsule
    check_motion(ARM, t, q, Scene([Sphere((0.2 * np.cos(0.5), 0.2 * np.sin(0.5), top), 0.04)]), 0.005)
    with pytest.raises(SafetyError, match="hits obstacle 0"):
        check_motion(ARM, t, q, Scene([Sphere((0.2 * np.cos(0.5), 0.2 * np.sin(0.5), top - 0.02), 0.04)]), 0.0)


#: A 2 s swing of the tool (q4 by -3.22 rad) on the LWA arm: clear at both ends, through the floor in between.
SWING = np.array([[0.0, 0.35, -1.76, 1.29], [0.0, 0.35, -1.76, -1.93]])


def _dense_self_clearance(arm, qa, qb, floor=redkin.obstacles.FLOOR, k=2001):
    """The smallest self-clearance (m) of k configurations evenly spaced on the joint-space segment qa-qb."""
    s = np.linspace(0.0, 1.0, k)[:, None]
    return float(redkin.obstacles.self_clearance(redkin.powercube("lwa") if arm is None else arm,
                                                  qa + s * (qb - qa), floor).min())


def test_a_motion_through_itself_between_clear_samples_is_refused():
    """Issue 21: the motion proof covers the arm itself: the tool swung through the floor between two clear
    samples (dense sampling: 12.8 cm deep) is refused, and the folded links swung through the column (no floor:
    a capsule pair, both moving) too; without the self-collision check (or on a safe swing) the motion passes."""
    from redkin.hardware.safety import check_motion
    from redkin.obstacles import Scene, self_clearance
    empty = Scene([])
    assert np.all(self_clearance(ARM, SWING) > 0.04) and _dense_self_clearance(ARM, *SWING) < -0.1
    with pytest.raises(SafetyError, match=r"the motion from sample 0 \(t = 0 s\) to sample 1 \(t = 2 s\) hits itself: "
                                          r"the clearance of link C-D \(l4\) / floor is -0\.1\d+ m at 50% of the step") as e:
        check_motion(ARM, [0.0, 2.0], SWING, empty, 0.02)
    assert (e.value.sample, e.value.limit) == (1, "self_collision")
    check_motion(ARM, [0.0, 2.0], SWING, empty, 0.02, self_collision=False)            # the scene alone: clear
    safe = np.array([SWING[0], [1.0, 0.35, -1.76, 1.8]])            # a turn of the base, the tool up
    assert _dense_self_clearance(ARM, *safe) > 0.01
    check_motion(ARM, [0.0, 2.0], safe, empty, 0.02)
    wide = redkin.powercube()                          # joints over the whole turn: the links fold onto the column
    fold = np.array([[0.0, 0.28, -1.69, 2.62], [0.0, -2.39, -1.69, 2.62]])
    nofloor = Scene([], floor=None)
    assert np.all(self_clearance(wide, fold, None) > 0.03) and _dense_self_clearance(wide, *fold, None) < -0.05
    with pytest.raises(SafetyError, match=r"hits itself: the clearance of link .* / (column O-A|link A-B \(l2\))"):
        check_motion(wide, [0.0, 2.0], fold, nofloor, 0.02)
    with pytest.raises(SafetyError, match=r"sample 1 \(t = 2 s\): the arm hits itself: link C-D \(l4\) / floor"):
        check_motion(ARM, [0.0, 2.0], np.array([SWING[0], [0.0, 0.35, -1.76, 0.3]]), empty, 0.02)


def test_the_self_collision_motion_proof_agrees_with_dense_sampling():
    """On 300 random joint-space steps (up to 3 rad a joint) between self-collision-free samples: every step dense sampling finds
    colliding is refused (the proof is sound), and every step dense sampling finds 1 cm clear is proven."""
    from redkin.hardware.safety import check_motion
    from redkin.obstacles import Scene, self_clearance
    wide, empty = redkin.powercube(), Scene([])
    rng = np.random.default_rng(21)
    seen = {"refused": 0, "proven": 0}
    tries = 0
    while sum(seen.values()) < 300:
        tries += 1
        through = tries % 4 != 0                       # 3 in 4 steps through a colliding midpoint
        qm, v = rng.uniform(-3.1, 3.1, 4), rng.uniform(-1.5, 1.5, 4) if through else rng.uniform(-0.6, 0.6, 4)
        if through and self_clearance(wide, qm) >= 0.0:
            continue
        qa, qb = qm - v, qm + v
        if not np.all(self_clearance(wide, np.stack([qa, qb])) >= 0.0):
            continue
        dense = _dense_self_clearance(wide, qa, qb)
        if 0.0 <= dense < 0.01:
            continue                                   # too close to call by sampling
        try:
            check_motion(wide, [0.0, 1.0], np.stack([qa, qb]), empty, 0.0)
            proven = True
        except SafetyError as e:
            proven = False
            assert e.limit == "self_collision", e
        assert proven == (dense >= 0.01), (qa, qb, dense)
        seen["proven" if proven else "refused"] += 1
    assert min(seen.values()) >= 30, seen
