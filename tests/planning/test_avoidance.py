"""The clearance and repulsive policies on seeded random scenes near the eq. (43) path (benchmarks run 200)."""
import math

import numpy as np
import pytest

from redkin import Plane, Scene, Sphere, paths, powercube
from redkin.planning import Trajectory
from redkin.analysis.scenes import scene_near_path
from redkin.obstacles import self_clearance
from redkin.planning.avoidance import free_along, free_path_exists
from redkin.planning.feasible import FeasibleSets, feasible_sets

DT, MARGIN = 0.05, 0.02


@pytest.fixture(scope="module")
def runs():
    arm, path = powercube(), paths.eq43()
    t = path.times(DT)
    P = path(t)
    fs = feasible_sets(arm, P, (1, 1))
    out = []
    for seed in range(6):
        scene = scene_near_path(arm, path, np.random.default_rng(seed))
        free, empty = free_along(arm, P, scene, MARGIN, t, (1, 1), fs)
        # the start and the end of eq. (43) fold the arm onto itself for every eps (docs/obstacles.md):
        # whether a continuous collision-free eps exists over the samples where any collision-free eps does
        keep = ~empty
        exists = free_path_exists(FeasibleSets(free.intervals[keep], free.counts[keep]))
        trs = {pol: arm.track(path, DT, pol, obstacles=scene, margin=MARGIN, **kw)
               for pol, kw in (("constant", {"eps": math.pi / 2}), ("clearance", {}), ("repulsive", {}))}
        out.append((seed, scene, exists, trs))
    return arm, out


def test_clearance_never_collides_where_a_free_continuous_eps_exists(runs):
    arm, out = runs
    assert sum(exists for _, _, exists, _ in out) >= 4
    for seed, scene, exists, trs in out:
        tr = trs["clearance"]
        none = np.zeros(tr.t.size, dtype=bool)
        none[tr.params["unavoidable"]] = True
        assert none.any() and not tr.ok[none].any()              # flagged where no eps is collision-free
        if exists:
            assert tr.valid.all(), seed
            assert tr.clearance[~none].min() >= MARGIN - 1e-9, (seed, tr.clearance[~none].min())
            assert self_clearance(arm, tr.q[~none]).min() >= -1e-9, seed
            assert tr.flags["collision"][~none].all() and tr.flags["self_collision"][~none].all(), seed
        # independent check of the trajectory's clearance: the shapes' distances recomputed here by sampling
        # each link densely (a point-sphere distance needs no closed form)
        pts = arm.joint_positions(tr.q)
        s = np.linspace(0, 1, 201)
        for k in range(1, 4):
            X = pts[:, k, None, :] + s[None, :, None] * (pts[:, k + 1] - pts[:, k])[:, None, :]
            for sph in scene:
                d = np.linalg.norm(X - np.array(sph.center), axis=-1).min(axis=1) - sph.radius - arm.link_radii[k]
                assert np.all(d >= tr.clearance - 1e-12)
                assert np.all(d <= np.nanmax(tr.clearance) + 1.0)


def test_every_valid_sample_meets_the_path(runs):
    arm, out = runs
    for seed, _, _, trs in out:
        for name in ("constant", "clearance"):
            tr = trs[name]
            err = np.linalg.norm(arm.position(tr.q[tr.valid]) - tr.p[tr.valid], axis=1)
            assert err.max() <= 1e-9, (seed, name)
        # the resolved-rate baseline integrates q: it drifts, and says by how much
        tr = trs["repulsive"]
        err = np.linalg.norm(arm.position(tr.q[tr.valid]) - tr.p[tr.valid], axis=1)
        assert abs(err.max() - tr.params["drift_max"]) <= 1e-12 and 0 < err.max() < 5e-3


def test_the_clearance_policy_is_at_least_as_clear_as_the_others(runs):
    _, out = runs
    for seed, _, exists, trs in out:
        if exists:
            free = np.ones(trs["clearance"].t.size, dtype=bool)
            free[trs["clearance"].params["unavoidable"]] = False    # there the self-clearance is maximised
            # what it maximises: the obstacle clearance, and the self-clearance plus the margin
            both = {k: np.minimum(trs[k].clearance, trs[k].self_clearance + MARGIN)[free] for k in trs}
            assert both["clearance"].min() >= both["constant"].min() - 1e-9
            # (the repulsive baseline may end on the other elbow branch, where the clearance can be larger)


def test_manipulability_under_the_clearance_floor():
    arm, path = powercube(), paths.eq43()
    scene = Scene([Plane((0, 0, 1), 0.0), Sphere((0.0, 0.3, 0.2), 0.06)])
    a = arm.track(path, DT, "clearance", obstacles=scene, margin=MARGIN)
    b = arm.track(path, DT, "clearance", obstacles=scene, margin=MARGIN, maximize="manipulability")
    free = np.ones(b.t.size, dtype=bool)
    free[b.params["unavoidable"]] = False                          # eq. (43)'s ends: the arm folds onto itself
    assert b.clearance[free].min() >= MARGIN - 1e-9
    assert np.mean(b.manipulability) > np.mean(a.manipulability)
    assert a.clearance[free].min() >= b.clearance[free].min() - 1e-12
    assert np.mean(a.clearance[free]) > np.mean(b.clearance[free])


def test_trajectory_file_keeps_the_scene():
    arm, path = powercube(), paths.eq43()
    scene = Scene([Sphere((0.0, 0.3, 0.2), 0.06)])
    tr = arm.track(path, 0.1, "clearance", obstacles=scene, margin=0.03)
    back = Trajectory.from_json(tr.to_json(), arm)
    assert back == tr and Scene.from_dict(back.params["obstacles"]) == scene
    assert np.array_equal(back.clearance, tr.clearance)
    assert np.isnan(arm.track(path, 0.1).clearance).all()


def test_bad_use():
    arm, path = powercube(), paths.eq43()
    with pytest.raises(ValueError, match="needs obstacles"):
        arm.track(path, 0.1, "clearance")
    with pytest.raises(ValueError, match="margin"):
        arm.track(path, 0.1, "clearance", obstacles=Scene([]), margin=-1)
    with pytest.raises(ValueError, match="maximize"):
        arm.track(path, 0.1, "clearance", obstacles=Scene([]), maximize="speed")
    with pytest.raises(ValueError, match="rho0"):
        arm.track(path, 0.1, "repulsive", obstacles=Scene([]), rho0=0)


def test_moving_obstacle_is_avoided_at_each_sample_time():
    from redkin.obstacles import Linear, clearance
    arm, path = powercube(), paths.eq43()
    # a ball sweeping past the links at 10 cm/s
    scene = Scene([Sphere((0.15, 0.35, 0.15), 0.05, motion=Linear((0.0, -0.1, 0.0)))])
    tr = arm.track(path, DT, "clearance", obstacles=scene, margin=MARGIN)
    # independent of Trajectory.clearance: the ball where it is at each t, a static scene per sample
    own = [float(clearance(arm, tr.q[i], Scene([Sphere((0.15, 0.35 - 0.1 * t, 0.15), 0.05)]),
                                 self_collision=False)) for i, t in
           enumerate(tr.t)]
    assert np.allclose(own, tr.clearance, atol=1e-12)
    free = np.ones(tr.t.size, dtype=bool)
    free[tr.params["unavoidable"]] = False                         # only where the arm folds onto itself
    assert set(tr.params["self_collision"]["unavoidable"]) <= set(tr.params["unavoidable"])
    assert np.min(np.array(own)[free]) >= MARGIN - 1e-9
    static = arm.track(path, DT, "clearance", obstacles=Scene([Sphere((0.15, 0.35, 0.15), 0.05)]), margin=MARGIN)
    assert np.abs(static.eps - tr.eps).max() > 0.05            # the motion matters
    assert static.clearance.min() > tr.clearance.min() + 0.01
