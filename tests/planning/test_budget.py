"""Bounded work of track (issue 8, part 2): estimated before it starts, refused past the bounds, never a hang."""
import math
import warnings

import numpy as np
import pytest

import redkin
from redkin import Scene, Sphere, paths
from redkin.planning import Constant, LimitMargin, Manipulability, Maximize, budget, track

STEP = math.radians(0.5)


@pytest.fixture(autouse=True)
def no_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")                    # "never a warning spew"
        yield


def test_a_rate_bound_beyond_the_grid_means_unbounded(arm):
    t = paths.eq43().times(0.01)
    cells = round(2 * math.pi / STEP)
    half = (cells // 2) * STEP / 0.01                     # the rate whose window is half the grid
    assert budget.dp_eps_rate(half * 0.999, t, STEP) == pytest.approx(half * 0.999)
    for rate in (half, 1e4, 1e300, math.inf):
        assert budget.dp_eps_rate(rate, t, STEP) == math.inf
    # eq43 --eps-rate 1e4 ran for minutes: now it is the per-sample optimum, the path eps_rate=inf takes
    big = track(arm, paths.eq43(), 0.01, "manipulability", eps_rate=1e4)
    inf = track(arm, paths.eq43(), 0.01, "manipulability", eps_rate=math.inf)
    np.testing.assert_array_equal(big.eps, inf.eps)
    assert big.params["eps_rate_unbounded"] is True and big.params["eps_rate"] == 1e4
    for policy in ("limits", "manipulability"):
        tr = track(arm, paths.eq44(), 0.05, policy, eps_rate=1e300)
        assert tr.valid.all()


def test_a_tiny_rate_bound_is_a_constant_eps_not_a_crash(arm):
    """eps_rate=1e-300 raised IndexError (a knot spacing of 1e300 samples)."""
    t = paths.eq43().times(0.01)
    assert budget.dp_eps_rate(1e-300, t, STEP) == pytest.approx(0.5 * STEP / 3.0)
    a = track(arm, paths.eq43(), 0.01, "manipulability", eps_rate=1e-300, self_collision=False)
    b = track(arm, paths.eq43(), 0.01, "manipulability", eps_rate=1e-6, self_collision=False)
    np.testing.assert_array_equal(a.eps, b.eps)              # every bound this small gives the same DP
    assert np.ptp(a.eps[a.valid]) < 1e-9


def test_estimate_follows_the_dp_knots():
    t = paths.eq43().times(0.001)
    size = budget.Size(t)
    e = Manipulability().work(size)
    k = math.ceil(STEP / 0.001)
    assert e["knots"] == math.ceil(3000 / k) + 1 and e["window"] == 1 and e["grid_cells"] == 720
    assert e == budget.dp_work(size, 1.0, STEP, passes=2)
    assert Constant(eps=0.3).work(size)["knots"] == 0
    u = LimitMargin(eps_rate=math.inf).work(size)
    assert u["unbounded"] and u["knots"] == t.size and u["bytes"] > e["bytes"]
    assert LimitMargin().work(size)["dp_moves"] == 3 * e["dp_moves"] // 2          # its second pass


def _objective(arm, q):
    return -q[..., 3] ** 2


SCENE = Scene([Sphere((0.2, 0.3, 0.55), 0.05)])
ARM4 = redkin.YawPlanarArm(0.3, (0.3, 0.3, 0.2, 0.15))


@pytest.mark.parametrize("arm_, path, kw, words", [
    # "clearance" and Maximize run the DP (or the free sets) but bypassed the budget (a name test): issue 19, 21
    (None, paths.eq43(), dict(dt=1e-5, policy="clearance", obstacles=SCENE), ["300,001 samples", "obstacle"]),
    (None, paths.eq43(), dict(dt=1e-5, policy="repulsive", obstacles=SCENE), ["300,001 samples", "obstacle"]),
    (None, paths.eq43(), dict(dt=1e-3, policy="clearance", obstacles=SCENE, eps_rate=3000.0), ["DP moves"]),
    (None, paths.eq43(), dict(dt=1e-3, policy=Maximize(objective=_objective, eps_rate=3000.0)), ["DP moves"]),
    (None, paths.eq43(), dict(dt=2e-5, policy=_objective, eps_rate=math.inf), ["GiB", "samples x 720"]),
    # n >= 4 never called the budget (track_n)
    (ARM4, paths.line([0.5, -0.2, 0.4], [0.5, 0.2, 0.5], 10.0), dict(dt=1e-4, policy="manipulability"),
     ["IK calls", "phi search"]),
    (ARM4, paths.line([0.5, -0.2, 0.4], [0.5, 0.2, 0.5], 10.0), dict(dt=2e-6, policy="constant"), ["GiB"]),
])
def test_every_policy_and_every_n_is_refused_before_any_work(arm, arm_, path, kw, words):
    """The refusal comes from the policy's own count (Policy.work) before the first stage starts."""
    seen = []
    with pytest.raises(ValueError) as e:
        track(arm if arm_ is None else arm_, path, progress=seen.append, **kw)
    assert all(w in str(e.value) for w in words), str(e.value)
    assert seen == []                                    # no feasible set, no DP, no search was started


def test_check_takes_the_policy_object():
    t = paths.eq43().times(1e-5)
    with pytest.raises(ValueError, match="DP knots x 720"):
        budget.check(paths.eq43(), t, 1e-5, Manipulability(eps_rate=1e3))
    assert budget.check(paths.eq43(), t[:301], 1e-5, Constant())["bytes"] == 301 * budget.BYTES_PER_SAMPLE


@pytest.mark.parametrize("kw, words", [
    (dict(dt=1e-6, policy="constant", eps=0.3), ["GiB", "3,000,001 samples", "larger dt", "shorter path"]),
    (dict(dt=2e-5, policy="manipulability", eps_rate=math.inf, self_collision=False),
     ["GiB", "samples x 720", "eps_rate=1"]),
    (dict(dt=1e-3, policy="manipulability", eps_rate=3000.0), ["DP moves", "eps_rate=inf", "larger dt"]),
])
def test_too_much_work_is_refused_before_it_starts(arm, kw, words):
    with pytest.raises(ValueError) as e:
        track(arm, paths.eq43(), **kw)
    assert all(w in str(e.value) for w in words), str(e.value)


def test_too_few_samples_are_refused(arm):
    """--dt 5 on a 3 s path gave 2 samples and no warning."""
    for dt in (5.0, 3.0, 1e308):
        with pytest.raises(ValueError, match=r"samples over the 3 s .*at least 3 \(dt <= 1.5 s\)"):
            track(arm, paths.eq43(), dt)
    assert track(arm, paths.eq43(), 1.5, "constant", eps=0.3).t.size == 3


def test_progress_is_reported_by_stage(arm):
    seen = []
    track(arm, paths.eq43(), 0.1, "limits", progress=seen.append)
    assert seen == ["feasible eps sets", "self-collision-free eps sets", "eps (limits)", "inverse kinematics",
                    "derivatives"]


def test_bad_grid_step_names_the_argument(arm):
    for g in (0, -1.0, math.nan):
        with pytest.raises(ValueError, match="grid_step"):
            track(arm, paths.eq43(), 0.1, "manipulability", grid_step=g)


def test_the_scene_and_the_self_collision_cut_are_counted():
    """The obstacle count and the self-collision cut are in the estimate (issue 21): a scene large enough, or a
    self-collision cut long enough, is refused before any stage runs; normal tracks still pass."""
    t = paths.eq43().times(3e-3)                                        # 1001 samples
    big = Scene([Sphere((2.0, 2.0, 2.0 + 0.01 * i), 0.001) for i in range(400)])
    base = budget.estimate(Constant(), budget.Size(t))
    e = budget.estimate(Constant(), budget.Size(t), big, self_collision=True)
    assert e["bytes"] == base["bytes"] + t.size * (big.work() + budget.BYTES_PER_SELF_SAMPLE)
    assert e["obstacle_evals"] == base["obstacle_evals"] + t.size * budget.SELF_EVALS_PER_SAMPLE
    seen = []
    with pytest.raises(ValueError) as err:               # 1001 samples x 400 obstacles x 6 KiB: past 2 GiB
        track(redkin.powercube(), paths.eq43(), 3e-3, "constant", eps=0.0, obstacles=big, progress=seen.append)
    assert "GiB" in str(err.value) and "1,001 samples" in str(err.value) and seen == []
    long = paths.line([0.45, -0.1, 0.35], [0.45, 0.1, 0.35], 40.0)    # 40,001 samples: the cut alone is 2.4 GiB
    with pytest.raises(ValueError) as err:
        track(redkin.powercube(), long, 1e-3, "constant", eps=0.0, progress=seen.append)
    assert "GiB" in str(err.value) and "self_collision=False" in str(err.value) and seen == []
    # normal tracks still pass: the same ones without the scene / the cut, and a clearance track with both
    assert budget.check(long, long.times(1e-3), 1e-3, Constant())["bytes"] < budget.MAX_BYTES
    assert budget.check(paths.eq43(), t, 3e-3, Constant(), scene=Scene(big.obstacles[:40]),
                        self_collision=True)["bytes"] < budget.MAX_BYTES
    scene = Scene([Sphere((0.2, 0.3, 0.55), 0.05)])
    assert track(redkin.powercube(), paths.eq43(), 0.05, "clearance", obstacles=scene).t.size == 61
