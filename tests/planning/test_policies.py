"""Policies as objects (issue 7): parameters, registry, string aliases, bad options; and what each
policy achieves, checked against constants and brute-force scans of eps."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import redkin
from redkin import paths, redundancy
from redkin.kinematics import forward, inverse
from redkin.planning import Trajectory, policies, track
from redkin.planning.policies import (Choice, Constant, CoupledPolicy, LimitMargin, Manipulability, MidRange, Policy,
                                      RandomPerSample)
from redkin.planning.registry import POLICIES, policy_from

PI = math.pi
DT = 0.01
CONSTANTS = np.radians(np.arange(-90, 91, 15))
CLASSES = {"constant": Constant, "mid-range": MidRange, "manipulability": Manipulability, "limits": LimitMargin,
           "random-per-sample": RandomPerSample}


# --------------------------------------------------------------------------------------------
# the classes: parameters, value semantics, checks
# --------------------------------------------------------------------------------------------
def test_registry_maps_the_names_to_the_classes():
    from redkin.planning.avoidance import Clearance, Repulsive
    assert POLICIES == {**CLASSES, "clearance": Clearance, "repulsive": Repulsive}     # + redkin.planning.avoidance
    assert list(POLICIES) == ["constant", "mid-range", "manipulability", "limits", "random-per-sample", "clearance",
                              "repulsive"]
    for name, cls in POLICIES.items():
        assert issubclass(cls, Policy) and cls.name == name and str(cls()) == name


def test_cli_lists_the_registry():
    from redkin.cli.track import track_cmd
    (opt,) = [p for p in track_cmd.params if p.name == "policy"]
    assert list(opt.type.choices) == list(POLICIES)


@pytest.mark.parametrize("cls, defaults", [
    (Constant, dict(eps=None, seed=None)),
    (MidRange, dict(start=None, eps_rate=1.0, prefer=None)),
    (Manipulability, dict(eps_rate=1.0, grid_step=math.radians(0.5), smooth=0.2, prefer=None,
                          limit_margin=math.radians(1.0))),
    (LimitMargin, dict(eps_rate=1.0, grid_step=math.radians(0.5), smooth=0.2, prefer=None,
                       limit_margin=math.radians(1.0))),
    (RandomPerSample, dict(seed=None)),
])
def test_each_policy_holds_its_parameters(cls, defaults):
    p = cls()
    assert dataclasses.asdict(p) == defaults and cls.options() == tuple(defaults)
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(p, next(iter(defaults)), 0.5)
    assert eval(repr(p), vars(policies)) == p                          # the repr is readable and complete
    assert hash(p) == hash(cls())


def test_parameters_are_normalised_and_compared_by_value():
    assert Manipulability(eps_rate=2) == Manipulability(eps_rate=2.0)
    assert isinstance(Manipulability(eps_rate=2).eps_rate, float)
    assert Manipulability(eps_rate=0.5) != Manipulability()
    assert Manipulability() != LimitMargin()                            # same fields, different policies
    assert Constant(eps=np.float64(-0.5)) == Constant(eps=-0.5) and Constant(seed=np.int64(3)).seed == 3
    assert MidRange(start=0.3).start == 0.3 and MidRange().eps_rate == 1.0
    assert Constant().eps_rate is None and RandomPerSample().eps_rate is None    # no rate bound


@pytest.mark.parametrize("make, err, match", [
    (lambda: Manipulability(eps_rate=0), ValueError, "eps_rate must be > 0"),
    (lambda: LimitMargin(eps_rate=-1), ValueError, "eps_rate"),
    (lambda: MidRange(eps_rate=float("nan")), ValueError, "eps_rate"),
    (lambda: Manipulability(eps_rate="fast"), TypeError, "eps_rate must be a number"),
    (lambda: Manipulability(grid_step=0.7), ValueError, "grid_step must divide 2\\*pi"),
    (lambda: LimitMargin(grid_step=0.0), ValueError, "grid_step"),
    (lambda: Manipulability(smooth=-0.1), ValueError, "smooth"),
    (lambda: Manipulability(smooth=math.inf), ValueError, "smooth"),
    (lambda: Constant(eps=math.nan), ValueError, "eps must be finite"),
    (lambda: Constant(eps="0.5"), TypeError, "eps"),
    (lambda: MidRange(start=math.inf), ValueError, "start"),
    (lambda: Constant(seed=-1), ValueError, "seed"),
    (lambda: RandomPerSample(seed=1.5), TypeError, "seed"),
    (lambda: RandomPerSample(seed=True), TypeError, "seed"),
    (lambda: CoupledPolicy(), TypeError, "base class"),
])
def test_bad_parameters(make, err, match):
    with pytest.raises(err, match=match):
        make()


def test_policy_from_names_options_and_objects():
    assert policy_from("limits", eps_rate=0.5) == LimitMargin(eps_rate=0.5)
    assert policy_from("mid-range", start=0.3) == MidRange(start=0.3)
    p = RandomPerSample(seed=2)
    assert policy_from(p) is p
    with pytest.raises(ValueError, match="policy must be one of constant, mid-range, manipulability, limits"):
        policy_from("random")
    with pytest.raises(ValueError, match="policy 'mid-range' takes the options start, eps_rate, prefer; got eps"):
        policy_from("mid-range", eps=0.3)
    with pytest.raises(ValueError, match="policy 'constant' takes the options eps, seed; got eps_rate, smooth"):
        policy_from("constant", smooth=0.1, eps_rate=1.0)
    with pytest.raises(ValueError, match="go with a policy name"):
        policy_from(Manipulability(), eps_rate=0.5)
    with pytest.raises(TypeError, match="policy must be a Policy"):
        policy_from(Manipulability)


# --------------------------------------------------------------------------------------------
# names and objects give the same trajectory
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name, options", [
    ("constant", dict(eps=-0.5)), ("constant", dict(seed=3)), ("mid-range", {}), ("mid-range", dict(start=2.5)),
    ("manipulability", {}), ("manipulability", dict(eps_rate=math.inf)), ("limits", {}),
    ("limits", dict(eps_rate=0.5, smooth=0.0)), ("random-per-sample", dict(seed=0)),
])
def test_a_name_and_its_object_give_equal_trajectories(arms, eq_paths, name, options):
    by_name = track(arms["2.2"], eq_paths["eq44"], 0.05, name, **options)
    by_object = track(arms["2.2"], eq_paths["eq44"], 0.05, POLICIES[name](**options))
    assert by_name == by_object
    assert by_name.policy == POLICIES[name](**options) and by_name.report()["policy"] == name


def test_different_parameters_give_different_trajectories(arms, eq_paths):
    a = track(arms["2.2"], eq_paths["eq43"], 0.05, "limits")
    b = track(arms["2.2"], eq_paths["eq43"], 0.05, LimitMargin(eps_rate=0.2))
    assert a != b and a.policy != b.policy


def test_a_new_policy_is_a_small_subclass(arms, eq_paths):
    """The docs' example: eps as close as possible to a preferred value at every sample."""
    @dataclasses.dataclass(frozen=True)
    class Preferred(Policy):
        eps: float = 0.0
        name = "preferred"

        def choose(self, problem):
            return Choice(problem.feasible.nearest(np.full(problem.t.size, self.eps)))

    tr = track(arms["2.2"], eq_paths["eq43"], 0.05, Preferred(eps=2.5), self_collision=False)
    assert tr.valid.all() and tr.policy == Preferred(2.5) and tr.report()["policy"] == "preferred"
    rr = redundancy.redundant_ranges(tr.arm, tr.p)
    for r, e in zip(rr, tr.eps):                 # 2.5 when feasible, else the nearest end of the set
        (lo, hi), = r.intervals((1, 1))
        assert e == pytest.approx(min(max(2.5, lo), hi), abs=1e-8)
    assert repr(tr).startswith("Trajectory('eq43', policy='preferred'")


# --------------------------------------------------------------------------------------------
# constant and random draws
# --------------------------------------------------------------------------------------------
def test_constant_given_eps_is_held_wrapped(arms, eq_paths):
    tr = track(arms["paper"], eq_paths["eq43"], 0.05, Constant(eps=-0.5 + 2 * PI))
    assert tr.valid.all() and tr.params["eps"] == pytest.approx(-0.5, abs=1e-15)
    np.testing.assert_allclose(tr.eps, -0.5, atol=1e-12)
    assert "drawn" not in tr.params


def test_constant_random_draw_is_seeded_and_feasible(arms, eq_paths):
    a = track(arms["2.2"], eq_paths["eq43"], DT, "constant", seed=3)
    b = track(arms["2.2"], eq_paths["eq43"], DT, Constant(seed=3))
    c = track(arms["2.2"], eq_paths["eq43"], DT, Constant(seed=4))
    assert a.params["eps"] == b.params["eps"] != c.params["eps"] and a.params["drawn"] and a.params["seed"] == 3
    assert a.valid[0]
    assert np.all(a.eps[a.valid] == a.params["eps"])
    (lo, hi), = redundancy.redundant_range(a.arm, a.p[0]).intervals((1, 1))
    assert lo <= a.params["eps"] <= hi


def test_random_per_sample_draws_uniformly_inside_the_set(arms, eq_paths):
    tr = track(arms["2.2"], eq_paths["eq43"], DT, "random-per-sample", seed=0, self_collision=False)
    rr = redundancy.redundant_ranges(tr.arm, tr.p)
    u = []
    for r, e in zip(rr, tr.eps):
        (lo, hi), = r.intervals((1, 1))
        u.append((inverse.wrap(e - lo)) / (hi - lo))
    u = np.array(u)
    assert tr.valid.all() and np.all((u >= 0) & (u <= 1))
    hist = np.histogram(u, bins=5, range=(0, 1))[0]
    assert hist.min() > 0.1 * u.size                                   # spread over the whole interval
    assert track(arms["2.2"], eq_paths["eq43"], DT, "random-per-sample", seed=0, self_collision=False) == tr


def test_random_per_sample_breaks_the_continuity_bound(run):
    rep = track(run("paper", "eq43", "manipulability").arm, paths.eq43(), DT, "random-per-sample", seed=0).report()
    assert not rep["continuity"]["ok"] and max(rep["max_step"][1:]) > 1.0
    smooth = run("paper", "eq43", "manipulability").report()
    assert max(smooth["max_step"][1:]) < 0.05


# --------------------------------------------------------------------------------------------
# mid-range
# --------------------------------------------------------------------------------------------
def test_mid_range_sits_in_the_middle_of_its_interval(run):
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


def test_mid_range_start_picks_the_interval(arms):
    """Two feasible intervals all along: the default follows the widest, ``start`` the one holding it."""
    p0 = np.array([-0.09573194975320676, 0.05213402512339663, -0.178])
    line = paths.line(p0, p0 + [0.0, 0.0, -0.005], 0.5)
    rr = redundancy.redundant_ranges(arms["2.2"], line(line.times(0.05)))
    assert all(len(r.intervals((1, 1))) == 2 for r in rr)
    wide = track(arms["2.2"], line, 0.05, "mid-range")
    other = track(arms["2.2"], line, 0.05, "mid-range", start=0.4)
    for r, e_wide, e_other in zip(rr, wide.eps, other.eps):
        (a0, a1), (b0, b1) = r.intervals((1, 1))
        assert a0 < e_wide < a1 and b0 < e_other < b1 and a1 - a0 > b1 - b0
    assert other.eps[0] == pytest.approx(0.5 * (rr[0].intervals((1, 1))[1][0] + rr[0].intervals((1, 1))[1][1]))


def test_mid_range_keeps_its_start_on_a_full_circle(arms, eq_paths):
    """The preset arm's set is the full circle along eq. (43): nothing bounds eps, so it stays where it starts."""
    rr = redundancy.redundant_ranges(arms["paper"], eq_paths["eq43"](np.linspace(0, 3, 31)))
    assert all(r.measure()[0] >= 2 * PI - 1e-9 for r in rr)
    np.testing.assert_allclose(track(arms["paper"], eq_paths["eq43"], 0.05, MidRange(start=0.3), self_collision=False).eps, 0.3, atol=1e-12)


# --------------------------------------------------------------------------------------------
# the coupled policies against constants and against a brute-force scan
# --------------------------------------------------------------------------------------------
def _const_manip(arm, path, eps):
    """Mean manipulability of the constant-eps trajectories of eps (k,) on branch (+1, +1), the policies' branch
    (k,); -inf for one that leaves the feasible set. A constant is the IK at each sample with eps held: what the
    constant policy tracks on the plain feasible sets (``self_collision=False``, as the policy it is compared with:
    the same valid constants and means as ``track(.., "constant", eps=e)``, 1e-17 apart, on both arms and paths)."""
    eps = np.atleast_1d(eps)
    sol = inverse.ik(arm, path(path.times(DT))[None], eps[:, None], 1, 1)
    mean = forward.manipulability(arm, np.nan_to_num(sol.q)).mean(axis=1)
    return np.where(sol.ok.all(axis=1), mean, -np.inf)


@pytest.mark.parametrize("p", ["eq43", "eq44"])
def test_manipulability_policy_beats_every_constant(run, arms, eq_paths, p):
    tr = run("paper", p, "manipulability")
    assert tr.valid.all()
    best = _const_manip(arms["paper"], eq_paths[p], CONSTANTS).max()
    assert np.isfinite(best)                       # some constant is feasible on the preset arm
    assert tr.manipulability.mean() >= best
    best_all = _const_manip(arms["paper"], eq_paths[p], np.radians(np.arange(-180, 180, 5))).max()
    assert tr.manipulability.mean() >= best_all


def _pitch_margin(arm, q):
    """min over q2..q4 of min(q - lo, hi - q) / (hi - lo), written out here."""
    lo, hi = arm.limits[1:, 0], arm.limits[1:, 1]
    return np.min(np.minimum(q[..., 1:] - lo, hi - q[..., 1:]) / (hi - lo), axis=-1)


def _const_margin(arm, path, eps):
    """Min joint-limit margin of a constant eps along the path; negative where a limit is violated.

    The IK on the arm without limits gives the joint angles the constant would need; their
    margin is measured against the real limits (unreachable samples count as -inf).
    """
    free = arm.with_limits([(-PI, PI)] * 4)
    sol = inverse.ik(free, path(path.times(DT)), eps, 1, 1)
    return float(np.min(_pitch_margin(arm, sol.q))) if sol.ok.all() else -np.inf


@pytest.mark.parametrize("p", ["eq43", "eq44"])
def test_limits_policy_beats_every_constant(run, arms, eq_paths, p):
    tr = run("2.2", p, "limits")
    assert tr.valid.all()                            # +-2.2 rad still lets branch (+1, +1) through
    got = np.min(_pitch_margin(tr.arm, tr.q))
    assert got >= max(_const_margin(arms["2.2"], eq_paths[p], e) for e in CONSTANTS)
    assert got >= max(_const_margin(arms["2.2"], eq_paths[p], e) for e in np.radians(np.arange(-180, 180, 1)))
    assert min(_const_margin(arms["2.2"], eq_paths[p], e) for e in CONSTANTS) < 0   # the limits bind


@pytest.mark.parametrize("p", ["eq43", "eq44"])
def test_manipulability_policy_respects_limits_and_beats_constants_on_22(run, arms, eq_paths, p):
    tr = run("2.2", p, "manipulability")
    assert tr.valid.all()
    feasible = _const_manip(arms["2.2"], eq_paths[p], np.radians(np.arange(-180, 180, 1)))
    assert tr.manipulability.mean() >= feasible.max()


def test_limits_policy_has_more_margin_than_mid_range_and_manipulability(run):
    for p in ("eq43", "eq44"):
        lim = np.nanmin(run("2.2", p, "limits").margin)
        assert lim >= np.nanmin(run("2.2", p, "mid-range").margin) - 1e-12
        assert lim >= np.nanmin(run("2.2", p, "manipulability").margin) - 1e-12


def _dense_scan(arm, P, value, step_deg=0.01):
    """Per point, the best ``value(q)`` over a dense eps scan of the feasible set (IK valid), and its eps; (N,)."""
    grid = np.radians(np.arange(-180, 180, step_deg))
    sol = inverse.ik(arm, P[:, None, :], grid[None, :], 1, 1)
    f = np.where(sol.ok, value(np.nan_to_num(sol.q)), -np.inf)
    return f.max(axis=1), grid[np.argmax(f, axis=1)]


def test_uncoupled_policy_is_the_per_sample_optimum(arms, eq_paths):
    """eps_rate = inf: at every sample the manipulability is the dense scan's maximum (to its resolution)."""
    tr = track(arms["paper"], eq_paths["eq43"], 0.05, "manipulability", eps_rate=math.inf, self_collision=False)
    brute, _ = _dense_scan(arms["paper"], tr.p, arms["paper"].manipulability)
    assert tr.valid.all()
    assert np.all(tr.manipulability >= brute - 1e-12) and np.all(tr.manipulability <= brute + 1e-9)
    coupled = track(arms["paper"], eq_paths["eq43"], 0.05, "manipulability", self_collision=False)
    assert coupled.manipulability.mean() <= tr.manipulability.mean()
    assert coupled.manipulability.mean() >= 0.99 * tr.manipulability.mean()    # errata E13: < 1% lost


def test_uncoupled_limits_is_the_per_sample_best_margin(arms, eq_paths):
    """eps_rate = inf with the limit margin: the dense scan's maximum, to the bracketing grid's resolution.

    The margin is a minimum of several joints' margins: its maxima are kinks, or ends of the set. The
    bracket on the 0.5 deg grid picks the best cell before refining, so where two maxima differ by
    less than the slope times half a grid step (~0.003 here) the lower one may be taken.
    """
    arm = arms["2.2"]
    tr = track(arm, eq_paths["eq44"], 0.05, LimitMargin(eps_rate=math.inf))
    brute, _ = _dense_scan(arm, tr.p, lambda q: _pitch_margin(arm, q))
    ok = tr.valid
    got = _pitch_margin(arm, tr.q[ok])
    assert np.all(got >= brute[ok] - 0.003) and np.all(got <= brute[ok] + 1e-4)
    assert np.mean(got >= brute[ok] - 1e-9) > 0.9
    # uncoupled, the optimum switches intervals: a pitch joint would pass its limit gap between two
    # samples, and the later one is marked invalid with that joint's limit bit (not silently jumped)
    assert 0 < (~ok).sum() <= 2 and all("outside its limits" in s for s in tr.reasons()[~ok])


def _on_boundary(arm, P, eps, tol=1e-6, policy=None):
    """Whether eps sits on a boundary of the set the policy chose in: the feasible set, cut to the
    policy's margin off the limits (``CoupledPolicy.inside_margin``) for a coupled policy."""
    from redkin.planning.feasible import feasible_sets
    fs = feasible_sets(arm, P, (1, 1))
    if isinstance(policy, CoupledPolicy):
        fs = policy.inside_margin(arm, P, fs, (1, 1))
    out = []
    for i, e in enumerate(eps):
        d = [min(abs(lo + (e - lo) % (2 * PI) - v) for v in (lo, hi, lo + 2 * PI)) for lo, hi in fs.row(i)
             if hi - lo < 2 * PI - 1e-9]
        out.append(bool(d) and min(d) <= tol)
    return np.array(out)


@pytest.mark.parametrize("pol", ["mid-range", "manipulability", "limits"])
def test_eps_rate_is_bounded(run, pol):
    """|d eps/dt| <= eps_rate, except while eps is pinned to a boundary of the set that moves faster."""
    for a in ("paper", "2.2"):
        for p in ("eq43", "eq44"):
            tr = run(a, p, pol)
            rate = np.abs(np.diff(tr.eps) / np.diff(tr.t))
            fast = np.flatnonzero(rate > policies.DEFAULT_EPS_RATE + 1e-9)
            if fast.size:
                pinned = (_on_boundary(tr.arm, tr.p[fast + 1], tr.eps[fast + 1], policy=tr.policy)
                          | _on_boundary(tr.arm, tr.p[fast], tr.eps[fast], policy=tr.policy))
                assert pinned.all(), (a, p, tr.t[fast[~pinned]])
            assert np.nanmax(rate) < 2 * policies.DEFAULT_EPS_RATE
            assert not tr.jumps


def test_a_tighter_rate_bound_is_kept(arms, eq_paths):
    tr = track(arms["paper"], eq_paths["eq43"], DT, Manipulability(eps_rate=0.2), self_collision=False)
    rate = np.abs(np.diff(tr.eps) / np.diff(tr.t))
    assert tr.valid.all() and rate.max() <= 0.2 + 1e-9
    assert tr.params["eps_rate"] == 0.2


def test_trajectory_params_keep_the_report_keys(run):
    assert dict(run("2.2", "eq43", "limits").params) == {"eps_rate": 1.0, "grid_step": math.radians(0.5),
                                                         "smooth": 0.2}
    assert dict(run("2.2", "eq43", "constant").params) == {"eps_rate": 1.0, "grid_step": math.radians(0.5),
                                                           "smooth": 0.2, "eps": -0.5}
    assert isinstance(run("2.2", "eq43", "limits"), Trajectory)


@pytest.mark.parametrize("args, policy", [
    (["--policy", "mid-range", "--eps", "0.3"], MidRange(start=0.3)),
    (["--policy", "constant", "--eps", "-30", "--deg"], Constant(eps=math.radians(-30))),
    (["--policy", "random-per-sample", "--seed", "4"], RandomPerSample(seed=4)),
    (["--policy", "limits", "--eps-rate", "inf"], LimitMargin(eps_rate=math.inf)),
    (["--policy", "mid-range", "--eps-rate", "30", "--deg"], MidRange(eps_rate=math.radians(30))),
])
def test_cli_options_go_to_the_policy_parameters(capsys, eq_paths, args, policy):
    import json

    from redkin.cli import run
    assert run(["track", "eq43", "--dt", "0.1", "--json", *args]) == 3     # written, with eq. (43)'s speed excess
    rep = json.loads(capsys.readouterr().out)
    assert rep.pop("constraints")["ok"] is False
    assert rep == json.loads(json.dumps(track(redkin.powercube(), paths.eq43(), 0.1, policy).report())) | {
        "files": [], "units": {"length": "m", "angle": "rad"}}


@pytest.mark.parametrize("args, match", [
    (["--policy", "manipulability", "--eps", "0.3"], "--eps does not apply to --policy manipulability"),
    (["--policy", "limits", "--seed", "1"], "--seed does not apply to --policy limits"),
    (["--policy", "constant", "--eps-rate", "2"], "--eps-rate does not apply to --policy constant"),
])
def test_cli_refuses_options_the_policy_does_not_take(capsys, args, match):
    from redkin.cli import run
    assert run(["track", "eq43", "--dt", "0.1", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("redkin: error:") and match in err
