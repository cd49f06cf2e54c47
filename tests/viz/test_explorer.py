"""The viewer's state logic without a browser (redkin.viz.explorer): state -> pose, slider -> eps, target -> IK,
the interval track, joint bars, best eps, playback samples. References are independent: the end point from q
written out here, feasibility by sampling eps densely, the best eps by a dense grid."""
import json
import math

import numpy as np
import pytest

import redkin
from redkin import paths
from redkin.viz import explorer as X

L1, L2, L3, L4 = 0.30, 0.30, 0.30, 0.20


def end_point(q):
    q1, q2, q3, q4 = q
    r = L2 * math.cos(q2) + L3 * math.cos(q2 + q3) + L4 * math.cos(q2 + q3 + q4)
    return np.array([r * math.cos(q1), r * math.sin(q1),
                     L1 + L2 * math.sin(q2) + L3 * math.sin(q2 + q3) + L4 * math.sin(q2 + q3 + q4)])


def wrapped(a):
    return math.remainder(a, 2 * math.pi)


LWA = redkin.powercube("lwa")
TARGETS = [(0.45, 0.0, 0.35), (0.5, 0.5, 0.5), (0.1, 0.15, 0.4), (-0.3, 0.2, 0.1), (0.0, 0.0, 0.9)]


@pytest.mark.parametrize("p", TARGETS)
@pytest.mark.parametrize("branch", redkin.BRANCHES)
def test_slider_moves_the_joints_and_keeps_the_end_point(p, branch):
    """Every slider position inside the feasible set: a valid pose with the end point at p and eps = q2+q3+q4."""
    seen = 0
    for deg in np.arange(-180.0, 180.0, 7.3):
        s = X.ViewState(p, X.eps_from_slider(deg), branch)
        pose = X.solve(LWA, s)
        inside = any(lo <= s.eps <= hi or lo <= s.eps + 2 * math.pi <= hi for lo, hi in pose.intervals)
        if not pose.ok:
            assert not inside or min(abs(wrapped(s.eps - e)) for iv in pose.intervals for e in iv) < 1e-9
            assert pose.reason and np.isnan(pose.q).all() and math.isnan(pose.manipulability)
            continue
        seen += 1
        assert inside
        assert np.abs(end_point(pose.q) - np.array(p)).max() < 1e-12
        assert np.abs(pose.points[-1] - np.array(p)).max() < 1e-12
        assert abs(wrapped(pose.q[1:].sum() - s.eps)) < 1e-12
        assert np.all((pose.q >= LWA.limits[:, 0] - 1e-12) & (pose.q <= LWA.limits[:, 1] + 1e-12))
        assert all(b.inside for b in pose.bars)
    total = sum(hi - lo for lo, hi in X.feasible_intervals(LWA, p, branch))
    assert seen >= int(total / math.radians(7.3)) - 1


def test_intervals_against_dense_sampling():
    """The track's intervals are where the IK is valid: checked on 3600 eps per branch, away from the ends."""
    for p in TARGETS:
        for br in redkin.BRANCHES:
            segs = X.track_segments(X.feasible_intervals(LWA, p, br))
            eps = np.linspace(-math.pi, math.pi, 3600, endpoint=False) + 1e-4
            ok = redkin.kinematics.ik(LWA, np.broadcast_to(p, eps.shape + (3,)), eps, base=br[0], elbow=br[1]).ok
            inside = np.zeros(eps.shape, bool)
            near = np.zeros(eps.shape, bool)
            for lo, hi in segs:
                assert -math.pi <= lo <= hi <= math.pi
                inside |= (eps >= lo) & (eps <= hi)
                near |= (np.abs(eps - lo) < 1e-7) | (np.abs(eps - hi) < 1e-7)
            assert np.array_equal(ok[~near], inside[~near])


def test_track_segments_split_at_pi_and_keep_the_measure():
    segs = X.track_segments([(2.5, 4.0), (-2.0, -1.0)])
    assert segs == ((-math.pi, 4.0 - 2 * math.pi), (-2.0, -1.0), (2.5, math.pi))
    assert math.isclose(sum(b - a for a, b in segs), 2.5, rel_tol=1e-12)
    assert X.track_segments([(-1.0, -1.0 + 2 * math.pi)]) == ((-math.pi, math.pi),)
    assert X.track_segments([]) == ()


@pytest.mark.parametrize("deg", [-180.0, -179.9, -60.0, 0.0, 0.1, 90.0, 179.9, 180.0])
def test_slider_round_trip(deg):
    eps = X.eps_from_slider(deg)
    assert -math.pi < eps <= math.pi
    assert abs(wrapped(math.radians(deg) - eps)) < 1e-15
    back = X.slider_from_eps(eps)
    assert -180.0 <= back <= 180.0 and abs(wrapped(math.radians(back - deg))) < 1e-9


def test_initial_state_from_q_reproduces_q():
    rng = np.random.default_rng(3)
    for _ in range(200):
        q = rng.uniform(LWA.limits[:, 0], LWA.limits[:, 1])
        s = X.initial_state(LWA, q)
        pose = X.solve(LWA, s)
        assert pose.ok
        d = np.abs(np.remainder(pose.q - q + math.pi, 2 * math.pi) - math.pi)
        assert d.max() < 1e-9


def test_initial_state_default_is_mid_range_of_the_paper_branch():
    s = X.initial_state(LWA)
    (lo, hi), = X.feasible_intervals(LWA, X.DEFAULT_TARGET, X.DEFAULT_BRANCH)
    assert s.branch == (1, -1) and math.isclose(s.eps, (lo + hi) / 2, rel_tol=1e-15)
    unreachable = X.initial_state(LWA, p=(2.0, 0.0, 0.3))
    assert unreachable.eps == 0.0 and not X.solve(LWA, unreachable).ok
    other = X.initial_state(LWA, p=(0.45, 0.0, 0.35), branch=(-1, -1))        # none there: the first that reaches
    assert other.branch == (1, 1)


def test_an_arm_that_does_not_reach_the_default_target_starts_valid():
    """The SO-100 (reach 0.34 m) does not reach DEFAULT_TARGET: it starts at the middle of its joint limits, whose
    end point (the arm's FK at the mid-limit q written here) is the target, and the pose is valid."""
    import warnings
    from pathlib import Path
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")                                  # its placeholder inertials
        arm = redkin.from_urdf(Path(__file__).resolve().parents[1] / "models/data/real/so100.urdf", tip="jaw",
                               lock={"wrist_roll": 0.0, "gripper": 0.0})
    assert not any(X.feasible_intervals(arm, X.DEFAULT_TARGET, b) for b in redkin.kinematics.BRANCHES)
    s = X.initial_state(arm)
    mid = np.asarray(arm.limits).mean(axis=1)
    assert np.abs(np.array(s.p) - arm.position(mid)).max() < 1e-12
    pose = X.solve(arm, s)
    assert pose.ok and np.abs(pose.q - mid).max() < 1e-9


def test_state_validation():
    with pytest.raises(ValueError, match="p must be"):
        X.ViewState((0.1, 0.2), 0.0)
    with pytest.raises(ValueError, match="p must be"):
        X.ViewState((0.1, math.nan, 0.2), 0.0)
    with pytest.raises(ValueError, match="eps"):
        X.ViewState((0.1, 0.2, 0.3), math.inf)
    with pytest.raises(ValueError):
        X.ViewState((0.1, 0.2, 0.3), 0.0, (1, 0))
    s = X.ViewState(np.array([0.1, 0.2, 0.3]), 7.0, (-1, 1))
    assert math.isclose(s.eps, 7.0 - 2 * math.pi, rel_tol=1e-15) and s.p == (0.1, 0.2, 0.3)
    assert s == X.ViewState((0.1, 0.2, 0.3), s.eps, (-1, 1)) and hash(s) == hash(X.ViewState((0.1, 0.2, 0.3), s.eps,
                                                                                              (-1, 1)))


def test_joint_bars():
    bars = X.joint_bars(LWA, [3.0, 1.97, -2.1, 0.0])
    assert [b.name for b in bars] == ["q1", "q2", "q3", "q4"]
    assert [b.inside for b in bars] == [True, True, False, True]
    assert math.isclose(bars[1].fraction, 1.0) and math.isclose(bars[3].fraction, 0.5)
    assert math.isclose(bars[2].fraction, (-2.1 + 1.97) / 3.94)
    free = X.joint_bars(redkin.powercube(), [7.0, 0, 0, 0])[0]           # [-pi, pi] preset: no limit, wrapped
    assert not free.limited and free.inside and math.isclose(free.q, 7.0 - 2 * math.pi)


def test_margin_is_the_smallest_distance_to_a_limit():
    pose = X.solve(LWA, X.ViewState((0.45, 0.0, 0.35), -1.0, (1, -1)))
    d = np.minimum(pose.q - LWA.limits[:, 0], LWA.limits[:, 1] - pose.q)
    assert pose.margin_joint == int(np.argmin(d)) and math.isclose(pose.margin, d.min(), rel_tol=1e-12)
    free = X.solve(redkin.powercube().with_limits(np.tile([-4.0, 4.0], (4, 1))),
                   X.ViewState((0.45, 0.0, 0.35), -1.0, (1, -1)))
    assert math.isnan(free.margin) and free.margin_joint is None


@pytest.mark.parametrize("objective", ["manipulability", "limits"])
def test_best_state_beats_a_dense_grid(objective):
    obj = redkin.planning.objectives.objective_from(objective)
    for p in TARGETS[:4]:
        for br in redkin.BRANCHES:
            s = X.ViewState(p, 0.0, br)
            best = X.best_state(LWA, s, objective)
            ivs = X.feasible_intervals(LWA, p, br)
            if not ivs:
                assert best is None
                continue
            grid = np.concatenate([np.linspace(lo, hi, 2001) for lo, hi in ivs])
            sol = redkin.kinematics.ik(LWA, np.broadcast_to(p, grid.shape + (3,)), grid, base=br[0], elbow=br[1])
            vals = np.where(sol.ok, obj(LWA, np.nan_to_num(sol.q)), -np.inf)
            pose = X.solve(LWA, best)
            assert pose.ok and best.branch == br and best.p == s.p
            assert float(obj(LWA, pose.q)) >= vals.max() - 1e-9


def test_playback_samples():
    arm = redkin.powercube()
    tr = arm.track(paths.eq43(), 0.05, "manipulability")
    for i in range(0, tr.t.size, 7):
        s = X.sample_state(tr, i)
        assert s.sample == i and s.branch == tr.branch and s.p == tuple(tr.p[i])
        pose = X.sample_pose(arm, tr, i)
        assert pose.ok and np.array_equal(pose.q, tr.q[i])
        solved = X.solve(arm, X.ViewState(s.p, s.eps, s.branch))     # the slider at the sample's eps: same pose
        d = np.abs(np.remainder(solved.q - tr.q[i] + math.pi, 2 * math.pi) - math.pi)
        assert d.max() < 1e-9
    with pytest.raises(ValueError, match="sample"):
        X.sample_state(tr, tr.t.size)


def test_sample_at_is_the_last_sample_at_or_before_t_and_loops():
    tr = redkin.powercube().track(paths.eq43(), 0.1, "constant", eps=-0.5)
    for t in np.linspace(0, 2 * tr.t[-1], 97):
        i = X.sample_at(tr, t)
        tt = t if t <= tr.t[-1] + 1e-12 else math.fmod(t, tr.t[-1] + tr.dt)
        assert tr.t[i] <= tt + 1e-9 and (i == tr.t.size - 1 or tr.t[i + 1] > tt + 1e-12)


def test_state_dict_is_strict_json():
    good = X.solve(LWA, X.ViewState((0.45, 0.0, 0.35), -1.0, (1, -1)))
    bad = X.solve(LWA, X.ViewState((0.45, 0.0, 0.35), 1.0, (1, -1)))
    for pose in (good, bad):
        d = json.loads(json.dumps(X.state_dict(pose), allow_nan=False))
        assert set(d) == {"p", "phi", "eps", "branch", "sample", "ok", "reason", "q", "end", "tracks", "intervals",
                          "manipulability", "margin", "t", "free_intervals", "clearance", "n_links"}
        assert d["phi"] == [d["eps"]] and d["tracks"] == [d["intervals"]] and d["n_links"] == 3
    assert d["ok"] is False and d["q"] == [None] * 4 and "limits" in d["reason"]


def test_an_invalid_pose_shows_what_the_limits_forbid():
    """Where only joint limits fail, q_free reaches p (the end point written out here) and the bars turn red
    exactly on the joints outside their limits, which are the joints the reason names."""
    rng = np.random.default_rng(7)
    seen = 0
    for _ in range(300):
        p = tuple(rng.uniform([-0.6, -0.6, -0.1], [0.6, 0.6, 0.8]))
        s = X.ViewState(p, rng.uniform(-math.pi, math.pi), redkin.BRANCHES[rng.integers(4)])
        pose = X.solve(LWA, s)
        if pose.ok:
            assert np.array_equal(pose.q_free, pose.q)
            continue
        if "reach" in pose.reason:
            assert np.isnan(pose.q_free).all() and np.isnan(pose.points_free).all()
            continue
        seen += 1
        assert np.abs(end_point(pose.q_free) - np.array(p)).max() < 1e-12
        out = [j for j in range(4) if not LWA.limits[j, 0] <= pose.q_free[j] <= LWA.limits[j, 1]]
        assert out and [b.name for b in pose.bars if not b.inside] == [f"q{j + 1}" for j in out]
        assert all(f"q{j + 1}" in pose.reason for j in out)
    assert seen > 30


# -- with a scene: collision-free intervals, clearance, best eps (references: coal, the maintained FCL) ----------
coal = pytest.importorskip("coal")
RADII = (0.045, 0.055, 0.045, 0.035)          # the PowerCube's capsule radii (models.arm.POWERCUBE_LINK_RADII), m
BALL = redkin.Sphere((0.3, 0.0, 0.62), 0.06)   # above the elbow-down arm at D1: hit for eps below about -50 deg
SCENE = redkin.Scene([BALL])


def coal_clearance(q, sphere=BALL, t=0.0):
    """Smallest distance (m) of the four link capsules to a sphere, by coal; the chain from end_point's formulas."""
    q1, q2, q3, q4 = q
    u = np.array([math.cos(q1), math.sin(q1), 0.0])
    pts, r, z, a = [np.zeros(3), np.array([0, 0, L1])], 0.0, L1, 0.0
    for length, qj in zip((L2, L3, L4), (q2, q3, q4)):
        a += qj
        r, z = r + length * math.cos(a), z + length * math.sin(a)
        pts.append(r * u + np.array([0, 0, z]))
    out = []
    for k in range(4):
        p0, p1 = pts[k], pts[k + 1]
        d = p1 - p0
        n = np.linalg.norm(d)
        T1 = coal.Transform3s()
        T1.setTranslation(0.5 * (p0 + p1))
        w = d / n
        v = np.cross([0, 0, 1.0], w)
        s, c = np.linalg.norm(v), w[2]
        if s < 1e-12:
            R = np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
        else:
            K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]]) / s
            R = np.eye(3) + s * K + (1 - c) * K @ K
        T1.setRotation(R)
        T2 = coal.Transform3s()
        T2.setTranslation(np.asarray(sphere.center_at(t), dtype=float))
        res = coal.DistanceResult()
        out.append(coal.distance(coal.Capsule(RADII[k], n), T1, coal.Sphere(sphere.radius), T2,
                                 coal.DistanceRequest(), res))
    return np.array(out)


def test_clearance_of_the_pose_is_coal_s_distance():
    assert LWA.link_radii == RADII
    for eps in np.linspace(-1.85, -0.65, 13):
        pose = X.solve(LWA, X.ViewState(TARGETS[0], eps, (1, -1)), SCENE)
        assert pose.ok
        ref = coal_clearance(pose.q)
        assert np.abs(pose.link_clearance - ref).max() < 1e-9
        assert abs(pose.clearance - ref.min()) < 1e-9
    # by hand: the column O-A (radius 0.045) to the ball's center is its distance from the z axis past A
    pose = X.solve(LWA, X.ViewState(TARGETS[0], -1.0, (1, -1)), SCENE)
    assert abs(pose.link_clearance[0] - (math.hypot(0.3, 0.62 - 0.3) - 0.045 - 0.06)) < 1e-12


def test_free_intervals_against_sampling_with_coal():
    margin = 0.01
    pose = X.solve(LWA, X.ViewState(TARGETS[0], -1.0, (1, -1)), SCENE, margin)
    free, feas = pose.free_intervals, pose.intervals
    assert free and sum(b - a for a, b in free) < sum(b - a for a, b in feas) - 0.1      # the ball cuts the set
    inside = lambda e, ivs: any(a - 1e-12 <= e <= b + 1e-12 or a <= e + 2 * math.pi <= b for a, b in ivs)  # noqa
    for eps in np.linspace(-math.pi, math.pi, 721):
        if not inside(eps, feas):
            assert not inside(eps, free)
            continue
        q = X.solve(LWA, X.ViewState(TARGETS[0], eps, (1, -1))).q
        c = coal_clearance(q).min()
        if abs(c - margin) > 1e-4:                               # away from an interval end
            assert inside(eps, free) == (c >= margin), (eps, c)


def test_colliding_pose_reports_negative_clearance_and_the_link():
    pose = X.solve(LWA, X.ViewState(TARGETS[0], -1.2, (1, -1)), SCENE)   # feasible, but B-C passes through the ball
    assert pose.ok and pose.clearance < 0 and int(np.argmin(pose.link_clearance)) == 2
    d = X.state_dict(pose)
    assert d["clearance"] == pose.clearance and d["free_intervals"] == [list(iv) for iv in pose.free_intervals]
    json.dumps(d, allow_nan=False)
    plain = X.state_dict(X.solve(LWA, pose.state))
    assert plain["clearance"] is None and plain["free_intervals"] is None


def test_best_eps_respects_the_scene():
    s0 = X.ViewState(TARGETS[0], -1.0, (1, -1))
    free = X.solve(LWA, s0, SCENE).free_intervals
    grid = np.concatenate([np.linspace(a, b, 400) for a, b in free])
    sols = [X.solve(LWA, X.ViewState(TARGETS[0], e, (1, -1))) for e in grid]
    man = np.array([p.manipulability for p in sols])
    b = X.best_state(LWA, s0, "manipulability", SCENE)
    pb = X.solve(LWA, b, SCENE)
    assert pb.clearance >= -1e-9 and pb.manipulability >= np.nanmax(man) - 1e-9          # best among collision-free
    unconstrained = X.best_state(LWA, s0, "manipulability")
    assert X.solve(LWA, unconstrained, SCENE).clearance < 0                            # the plain best collides here
    feas = X.solve(LWA, s0).intervals
    grid = np.concatenate([np.linspace(a, b, 600) for a, b in feas])
    clr = np.array([coal_clearance(X.solve(LWA, X.ViewState(TARGETS[0], e, (1, -1))).q).min() for e in grid])
    c = X.best_state(LWA, s0, "clearance", SCENE)
    assert coal_clearance(X.solve(LWA, c).q).min() >= np.nanmax(clr) - 1e-9
    with pytest.raises(ValueError, match="needs a scene"):
        X.best_state(LWA, s0, "clearance")
    blocked = redkin.Scene([redkin.Sphere((0.45, 0.0, 0.35), 0.3)])                    # around the target
    assert X.best_state(LWA, s0, "manipulability", blocked) is None


def test_moving_obstacles_at_the_state_time():
    # a ball sliding along +y reaches the arm at t = 2 s: the clearance at t is the static ball's at its place then
    slide = redkin.Sphere((0.3, -0.1, 0.62), 0.06, motion=redkin.obstacles.Linear((0, 0.05, 0)))
    state = X.ViewState(TARGETS[0], -0.7, (1, -1), t=2.0)
    pose = X.solve(LWA, state, redkin.Scene([slide]))
    assert abs(pose.clearance - coal_clearance(pose.q, BALL).min()) < 1e-9
    assert X.state_dict(pose)["t"] == 2.0
    with pytest.raises(ValueError, match="t must be finite"):
        X.ViewState(TARGETS[0], 0.0, t=math.nan)


# -- one state type for every arm ---------------------------------------------------------------------------
def _urdf_tip(path, arm, tip="tool0", base="base_link"):
    """The tip of a URDF arm by yourdfpy (independent of redkin's FK), q in the arm's convention."""
    import yourdfpy
    robot = yourdfpy.URDF.load(str(path))

    def tip_of(q):
        robot.update_cfg(arm.convention.to_robot(q))
        return robot.get_transform(tip, base)[:3, 3]
    return tip_of


def _oracles():
    from pathlib import Path
    from redkin.models.urdf import DATA
    five = redkin.from_urdf(DATA / "powercube_5link.urdf")
    four = redkin.from_urdf(DATA / "powercube_5link.urdf", lock={"arm_6_joint": 0.0})
    offset_urdf = Path(__file__).resolve().parents[1] / "models/data/conventions/lateral_offset.urdf"
    offset = redkin.from_urdf(offset_urdf)
    assert offset.lateral_offset != 0.0
    dh = lambda arm: (lambda q: arm.chain().fk(np.asarray(q, dtype=float))[:3, 3])  # noqa: E731
    return [("powercube n=3", redkin.powercube(), end_point), ("n=4", four, dh(four)), ("n=5", five, dh(five)),
            ("lateral offset n=3", offset, _urdf_tip(offset_urdf, offset))]


ORACLES = _oracles()


@pytest.mark.parametrize("name,arm,tip", ORACLES, ids=[o[0] for o in ORACLES])
def test_one_state_type_for_every_arm_shows_the_fk_tip(name, arm, tip):
    """ViewState / solve / best_state / sample_pose serve n = 3, 4, 5 and an arm with a lateral offset: the tip the
    pose shows (its last point) is an independent FK of its joint angles (written out, the DH chain, yourdfpy) and
    the target; moving any slider inside its track keeps it there and moves the joints."""
    n = arm.n_links
    s = X.initial_state(arm)
    pose = X.solve(arm, s)
    assert type(s) is X.ViewState and type(pose) is X.Pose and len(s.phi) == n - 2 == len(pose.tracks)
    assert pose.ok and pose.q.shape == (n + 1,) and pose.points.shape == (n + 2, 3) and len(pose.bars) == n + 1
    assert np.abs(tip(pose.q) - pose.points[-1]).max() < 1e-9 and np.abs(pose.points[-1] - s.p).max() < 1e-9
    moved = 0
    for k, track in enumerate(pose.tracks):
        lo, hi = max(track, key=lambda ab: ab[1] - ab[0])
        for v in np.linspace(lo, hi, 5)[1:-1]:
            phi = list(s.phi)
            phi[k] = v
            pz = X.solve(arm, X.ViewState(s.p, phi, s.branch))
            assert pz.ok and np.abs(tip(pz.q) - pz.points[-1]).max() < 1e-9
            assert np.abs(pz.points[-1] - s.p).max() < 1e-9
            moved += np.abs(pz.q - pose.q).max() > 1e-3
    assert moved >= 2
    best = X.solve(arm, X.best_state(arm, s, "manipulability"))
    assert best.ok and best.manipulability >= pose.manipulability - 1e-12
    assert np.abs(tip(best.q) - best.points[-1]).max() < 1e-9 and np.abs(best.points[-1] - s.p).max() < 1e-9
    back = X.solve(arm, X.initial_state(arm, q=best.q))          # a configuration in: the same pose out
    assert back.ok and np.abs(np.remainder(back.q - best.q + math.pi, 2 * math.pi) - math.pi).max() < 1e-9
    d = X.state_dict(best)
    assert d["n_links"] == n and len(d["phi"]) == n - 2 and np.abs(tip(d["q"]) - np.array(d["end"])).max() < 1e-9


@pytest.mark.parametrize("name,arm,tip", [ORACLES[0], ORACLES[3]], ids=[ORACLES[0][0], ORACLES[3][0]])
def test_playback_shows_the_fk_tip_of_each_sample(name, arm, tip):
    tr = arm.track(paths.eq43(), 0.1, "mid-range")
    for i in range(0, tr.t.size, 6):
        pose = X.sample_pose(arm, tr, i)
        assert np.array_equal(pose.q, tr.q[i]) and pose.state.phi == pytest.approx(
            tuple(math.remainder(v, 2 * math.pi) for v in tr.phi[i]), abs=1e-12)
        if pose.ok:
            assert np.abs(tip(pose.q) - pose.points[-1]).max() < 1e-9 and np.abs(pose.points[-1] - tr.p[i]).max() < 1e-9
