"""One pipeline for every n (planning/track.py, issue 19): a user's Policy written against the Problem runs on
n = 3 and n = 4 (checked against the exact redundant ranges and an independent D-H product), refusals come from
the policy in one place, and the Problem the policy sees holds every constraint."""
import dataclasses
import math

import numpy as np
import pytest

import redkin
from redkin import Scene, Sphere, paths, redundancy
from redkin.models.dh import Chain, DHRow
from redkin.planning import Choice, Policy, track

LINE = paths.line([0.5, -0.2, 0.4], [0.5, 0.2, 0.5], 1.0)
ARM4 = redkin.YawPlanarArm(0.3, (0.3, 0.3, 0.2, 0.15), [(-3.1415, 3.1415)] + [(-1.97, 1.97)] * 4)


@dataclasses.dataclass(frozen=True)
class Preferred(Policy):
    """docs/trajectory.md's example: the feasible phi nearest a preferred angle, for every n."""

    angle: float = 0.0
    name = "preferred"

    def choose(self, problem):
        return Choice(problem.feasible.nearest(np.full((problem.t.size, problem.d), self.angle)))


def dh_position(arm, q):
    """Table 1 extended to n links, written out here: yaw (d = l1), twist +90 deg, then a_{i-1} = l_{i-1}."""
    L = arm.links
    rows = [DHRow(0.0, 0.0, arm.base_height, 0), DHRow(0.0, math.pi / 2, 0.0, 1)]
    rows += [DHRow(L[k], 0.0, 0.0, k + 2) for k in range(len(L) - 1)] + [DHRow(L[-1], 0.0, 0.0, None)]
    return Chain(tuple(rows)).fk(q)[..., :3, 3]


def test_a_user_policy_runs_on_three_links_exactly():
    arm = redkin.powercube("lwa")
    tr = track(arm, paths.eq43(), 0.05, Preferred(angle=2.0), self_collision=False)   # the plain exact sets
    rr = redundancy.redundant_ranges(arm, tr.p)
    for r, e, ok in zip(rr, tr.eps, tr.valid):          # 2.0 when feasible, else the nearest end of the exact set
        ivs = r.intervals((1, 1))
        assert ok == bool(ivs)
        if ivs:
            wrap = redkin._numeric.wrap
            d = [0.0 if (2.0 - lo) % (2 * math.pi) <= hi - lo else min(abs(wrap(2.0 - lo)), abs(wrap(2.0 - hi)))
                 for lo, hi in ivs]                    # the cyclic distance of 2.0 to the set
            assert abs(float(wrap(e - 2.0))) == pytest.approx(min(d), abs=1e-8)
    np.testing.assert_allclose(dh_position(arm, np.nan_to_num(tr.q))[tr.valid], tr.p[tr.valid], atol=1e-9)


def test_a_user_policy_runs_on_four_links():
    free = redkin.YawPlanarArm(0.3, (0.3, 0.3, 0.2, 0.15))                   # no joint limits (the docs' arm)
    tr = track(free, LINE, 0.05, Preferred(angle=0.5), self_collision=False)   # the plain sets
    assert tr.valid.all() and tr.q.shape == (21, 5) and tr.phi.shape == (21, 2)
    np.testing.assert_allclose(dh_position(free, tr.q), tr.p, atol=1e-9)      # on the path, independently
    phi = np.cumsum(tr.q[:, 1:], axis=1)[:, 2:]                                # the link angles from q itself
    np.testing.assert_allclose(phi, 0.5, atol=1e-9)                            # feasible everywhere here: held
    tr = track(ARM4, LINE, 0.05, Preferred(angle=0.5), self_collision=False)   # +-1.97 rad: 0.5 is not
    assert tr.valid.all() and np.all(np.abs(tr.q[:, 1:]) <= 1.97 + 1e-12)
    np.testing.assert_allclose(dh_position(ARM4, tr.q), tr.p, atol=1e-9)
    phi = np.cumsum(tr.q[:, 1:], axis=1)[:, 2:]
    grid = -math.pi + 2 * math.pi * np.arange(64) / 64                         # the grid of the nearest point
    g = np.stack(np.meshgrid(grid, grid, indexing="ij"), axis=-1).reshape(-1, 2)
    for i in range(0, 21, 5):                                                  # no feasible grid point is nearer
        sol = redkin.kinematics.ik_all_n(ARM4, tr.p[i], g, branch=0)
        near = np.abs(g[sol.ok] - 0.5).max(axis=1).min()
        assert np.abs(phi[i] - 0.5).max() == pytest.approx(near, abs=1e-9)


def test_refusals_come_from_the_policy_in_one_place():
    @dataclasses.dataclass(frozen=True)
    class ThreeOnly(Preferred):
        name = "three-only"

        def refuse(self, d, torque_limits=False):
            return None if d == 1 else f"three-only needs one redundant angle, not {d}"

    assert track(redkin.powercube(), paths.eq43(), 0.1, ThreeOnly()).valid.all()
    with pytest.raises(ValueError, match="three-only needs one redundant angle, not 2"):
        track(ARM4, LINE, 0.05, ThreeOnly())
    with pytest.raises(ValueError, match="chooses eps on feasible intervals"):
        track(ARM4, LINE, 0.05, "clearance")
    @dataclasses.dataclass(frozen=True)
    class Former(Policy):                                                      # the 5-argument choose of before
        name = "former"

        def choose(self, arm, t, P, feasible, branch):
            return Choice(np.zeros(t.size))

    with pytest.raises(ValueError, match=r"takes one argument, the Problem"):
        track(redkin.powercube(), paths.eq43(), 0.1, Former())
    with pytest.raises(ValueError, match="obstacles= is for the paper's arm"):   # was silently ignored for n >= 4
        track(ARM4, LINE, 0.05, obstacles=Scene([Sphere((0.2, 0.3, 0.5), 0.05)]))


def test_the_problem_holds_the_constraints_and_the_rate():
    seen = {}

    @dataclasses.dataclass(frozen=True)
    class Spy(Preferred):
        eps_rate: float = 0.7
        name = "spy"

        def choose(self, problem):
            seen[problem.d] = problem
            return super().choose(problem)

    track(redkin.powercube(), paths.eq43(), 0.1, Spy(), eps_range=(-0.35, 0.35))
    p3 = seen[1]
    assert p3.rate == 0.7 and p3.P.shape == (31, 3) and p3.branch == (1, 1)
    e = p3.feasible.nearest(np.full((31, 1), 3.0))
    assert e.shape == (31, 1) and np.all(np.abs(e) <= 0.35) and p3.feasible.contains(e).all()
    assert not p3.feasible.contains(np.full(31, 1.0)).any()
    assert np.all(np.abs(p3.feasible.grid(0)) <= 0.35 + 1e-12) and np.all(p3.feasible.measure() <= 0.7 + 1e-12)
    track(redkin.YawPlanarArm(0.3, (0.3, 0.3, 0.2, 0.15)), LINE, 0.05, Spy(), phi_rate=0.3, phi_range=(-1.0, 1.0),
          self_collision=False)
    p4 = seen[2]
    assert p4.rate == 0.3 and p4.feasible.d == 2
    g = p4.feasible.grid(0)
    assert g.shape[1] == 2 and np.all(np.abs(g) <= 1.0) and p4.feasible.contains(np.full((21, 2), 0.5)).all()
    assert not p4.feasible.contains(np.full((21, 2), 1.5)).any()                # outside phi_range
    assert np.all(p4.feasible.measure() <= 4.0 + 1e-12)                         # the (2 rad)^2 box at most


def test_arm_track_has_the_signature_of_track():
    """No hidden **options: Arm.track(...) is planning.track(arm, ...) parameter for parameter."""
    import inspect
    ours = list(inspect.signature(track).parameters.values())[1:]
    assert list(inspect.signature(redkin.Arm.track).parameters.values())[1:] == ours
    assert [p.name for p in ours if p.kind is p.KEYWORD_ONLY] == ["duration", "eps_range", "start", "rest", "progress",
                                                                 "torque_limits", "obstacles", "margin", "retime",
                                                                 "self_collision"]
