"""track for n-link arms (planning/track.py with planning/search.py): a redkin.Trajectory that reaches the path (checked with an
independent modified D-H product), phi continuous within its rate bound, each policy against a brute-force
check on a dense phi grid, CSV/JSON round trips, torques against redkin.dynamics, and bad options refused."""
import io
import math

import numpy as np
import pytest

import redkin
from redkin import dynamics
from redkin.kinematics import nlink
from redkin.models.dh import Chain, DHRow
from redkin.planning import Maximize, MidRange, Trajectory, paths
from redkin.planning.policies import Constant

H = math.pi / 2
LIM = (-1.97, 1.97)
ARMS = {4: redkin.YawPlanarArm(0.3, (0.3, 0.3, 0.2, 0.15), [(-3.1415, 3.1415)] + [LIM] * 4),
        5: redkin.YawPlanarArm(0.3, (0.3, 0.3, 0.2, 0.15, 0.1), [(-3.1415, 3.1415)] + [LIM] * 5)}
LINE = paths.line([0.5, -0.2, 0.4], [0.5, 0.2, 0.5], 1.0)
DT = 0.05
RATE = 1.0
POLICIES = ("manipulability", "limits", "mid-range", "constant", "random-per-sample", "maximize")
_CACHE = {}


def small_q4(arm, q):
    return -q[..., 3] ** 2


def tracked(n, policy, **options):
    key = (n, policy, tuple(sorted(options.items())))
    if key not in _CACHE:
        pol = small_q4 if policy == "maximize" else policy
        if policy == "constant" and not options:
            options = {"phi": tuple(tracked(n, "limits").phi[10])}     # one phi of the path's middle
        if policy == "random-per-sample" and not options:
            options = {"seed": 1}
        _CACHE[key] = ARMS[n].track(LINE, DT, pol, **options)
    return _CACHE[key]


def dh_position(arm, q):
    """Table 1 extended to n links, written out here: yaw (d = l1), twist +90 deg, then a_{i-1} = l_{i-1}."""
    L = arm.links
    rows = [DHRow(0.0, 0.0, arm.base_height, 0), DHRow(0.0, H, 0.0, 1)]
    rows += [DHRow(L[k], 0.0, 0.0, k + 2) for k in range(len(L) - 1)] + [DHRow(L[-1], 0.0, 0.0, None)]
    return Chain(tuple(rows)).fk(q)[..., :3, 3]


def phi_grid(n, G):
    axis = -math.pi + 2 * math.pi * np.arange(G) / G
    return np.stack(np.meshgrid(*([axis] * (n - 2)), indexing="ij"), axis=-1).reshape(-1, n - 2)


def margin(arm, q):
    """The smallest normalised margin of q2..q_{1+n} to the limits, written out here."""
    lo, hi = arm.limits[1:, 0], arm.limits[1:, 1]
    return np.min(np.minimum(q[..., 1:] - lo, hi - q[..., 1:]) / (hi - lo), axis=-1)


def brute(n, p, f, G):
    """max of f over the feasible points of a dense phi grid at target p (branch (+1, +1)), the arm not hitting
    itself or the floor (track's default self_collision=True; the self-clearance is checked against coal in
    tests/obstacles/test_selfcollision.py)."""
    from redkin.obstacles import self_clearance
    phi = phi_grid(n, G)
    sol = nlink.ik_all_n(ARMS[n], p, phi, branch=0)
    q = np.where(sol.ok[:, None], sol.q, 0.0)
    ok = sol.ok & (self_clearance(ARMS[n], q) >= 0)
    v = np.where(ok if ok.any() else sol.ok, f(ARMS[n], q), -np.inf)
    return float(v.max())


@pytest.mark.parametrize("n", [4, 5])
@pytest.mark.parametrize("policy", POLICIES)
def test_reaches_the_path_continuously(n, policy):
    tr = tracked(n, policy)
    assert isinstance(tr, Trajectory) and tr.q.shape == (tr.t.size, 1 + n) and tr.phi.shape == (tr.t.size, n - 2)
    ok = tr.valid
    # constant: where the held phi is feasible; random draws: a limited joint crossing its gap is invalid
    assert ok.mean() >= {"constant": 0.3, "random-per-sample": 0.5}.get(policy, 0.9) and ok[10]
    err = np.linalg.norm(dh_position(ARMS[n], tr.q[ok]) - tr.p[ok], axis=1)
    assert err.max() <= 1e-9
    # phi are the absolute link angles q2 + ... + q_{k+1} (eq. 40), eps the last one
    d = np.cumsum(tr.q[ok, 1:], axis=1)[:, 2:] - tr.phi[ok]
    assert np.abs((d + np.pi) % (2 * np.pi) - np.pi).max() < 1e-9
    np.testing.assert_array_equal(tr.eps[ok], tr.phi[ok, -1])
    pair = ok[1:] & ok[:-1]
    rate = np.abs(np.diff(tr.phi, axis=0))[pair].max() / DT
    if policy == "random-per-sample":
        assert rate > 10 * RATE                          # the strawman jumps
    else:
        assert rate <= RATE * (1 + 1e-12)
    lo, hi = ARMS[n].limits[:, 0], ARMS[n].limits[:, 1]
    assert np.all((tr.q[ok] >= lo) & (tr.q[ok] <= hi))


@pytest.mark.parametrize("n, G", [(4, 360), (5, 48)])
def test_first_sample_optimum_vs_dense_grid(n, G):
    p0 = LINE(0.0)
    m = tracked(n, "manipulability")
    best = brute(n, p0, lambda arm, q: redkin.kinematics.manipulability(arm, q), G)
    assert m.manipulability[0] >= best * (1 - 1e-6)
    lim = tracked(n, "limits")
    best = brute(n, p0, margin, G)
    assert margin(ARMS[n], lim.q[0]) >= best - 1e-6
    f = tracked(n, "maximize")
    assert small_q4(ARMS[n], f.q[0]) >= brute(n, p0, small_q4, G) - 1e-6
    assert f.policy == Maximize(objective=small_q4, eps_rate=RATE)


@pytest.mark.parametrize("n", [4, 5])
def test_policies_do_what_they_say(n):
    arm = ARMS[n]
    lim, man = tracked(n, "limits"), tracked(n, "manipulability")
    assert np.nanmin(margin(arm, lim.q)) > np.nanmin(margin(arm, man.q))
    assert np.nanmean(man.manipulability) > np.nanmean(lim.manipulability)
    f = tracked(n, "maximize")
    assert np.sqrt(np.nanmean(f.q[:, 3] ** 2)) < np.sqrt(np.nanmean(man.q[:, 3] ** 2))
    c = tracked(n, "constant")
    phi = np.array(c.params["phi"])
    sol = nlink.ik_all_n(arm, c.p, phi, branch=0)
    np.testing.assert_array_equal(c.valid, sol.ok)           # valid exactly where the held phi is feasible
    assert np.all(c.phi[c.valid] == phi)
    r = tracked(n, "random-per-sample")
    assert r == arm.track(LINE, DT, "random-per-sample", seed=1)


def test_mid_range_centres_each_angle():
    n, arm = 4, ARMS[4]
    tr = tracked(n, "mid-range")
    step = math.radians(0.1)
    u = -math.pi + step * np.arange(int(round(2 * math.pi / step)))
    x = tr.phi[0]
    for k in range(n - 2):
        cand = np.repeat(x[None], u.size, axis=0)
        cand[:, k] += u
        ok = nlink.ik_all_n(arm, tr.p[0], cand, branch=0).ok
        z = int(np.argmin(np.abs(u)))
        assert ok[z] and not ok.all()
        a, b = z, z
        while ok[(a - 1) % u.size]:
            a -= 1
        while ok[(b + 1) % u.size]:
            b += 1
        mid = 0.5 * (u[a] + u[b])
        assert abs(mid) <= math.radians(1.0)              # within 1 deg of the middle of its feasible run


@pytest.mark.parametrize("n", [4, 5])
def test_start_and_ranges(n):
    arm = ARMS[n]
    phis = phi_grid(n, 16)
    sol = nlink.ik_all_n(arm, LINE(0.0), phis, branch=1)            # a configuration on branch (+1, -1)
    k = int(np.argmax(np.where(sol.ok, margin(arm, np.nan_to_num(sol.q)), -np.inf)))
    phi_now, q_now = phis[k], sol.q[k]
    tr = arm.track(LINE, DT, "manipulability", start=q_now)
    assert tr.branch == (1, -1)
    np.testing.assert_allclose(tr.q[0], q_now, atol=1e-12)
    np.testing.assert_allclose(tr.phi[0], phi_now, atol=1e-12)
    assert tr.params["start"]["offset"] < 1e-12
    ref = tracked(n, "limits").phi                                   # a band around a feasible phi path
    rng = np.stack([ref.min(axis=0) - 0.05, ref.max(axis=0) + 0.05], axis=1)
    free = tracked(n, "manipulability")
    assert np.any((free.phi < rng[:, 0]) | (free.phi > rng[:, 1]))   # the unrestricted choice leaves it
    tr = arm.track(LINE, DT, "manipulability", phi_range=rng)
    assert tr.valid.all() and np.all((tr.phi >= rng[:, 0] - 1e-12) & (tr.phi <= rng[:, 1] + 1e-12))
    tr = arm.track(LINE, DT, "mid-range", eps_range=(-0.35, 0.35))          # the tool within 20 deg of horizontal
    assert tr.valid.any() and np.all(np.abs(tr.eps[tr.valid]) <= 0.35 + 1e-12)


@pytest.mark.parametrize("n", [4, 5])
def test_files_and_torques(n):
    arm = ARMS[n]
    tr = tracked(n, "limits")
    buf = io.StringIO()
    tr.to_csv(buf)
    head = buf.getvalue().splitlines()[0].split(",")
    assert head[1 + n] == f"q{1 + n} [rad]" and head[2 + n] == "phi3 [rad]" and f"phi{n} [rad]" in head
    back = Trajectory.from_csv(io.StringIO(buf.getvalue()), arm)
    for k in ("q", "phi", "eps", "qd", "qdd", "ok"):
        np.testing.assert_array_equal(getattr(back, k), getattr(tr, k))
    assert back.branch == tr.branch
    assert Trajectory.from_json(tr.to_json(), arm) == tr
    ok = tr.valid
    assert tr.tau.shape == (tr.t.size, 1 + n)
    np.testing.assert_allclose(tr.tau[ok], dynamics.inverse_dynamics(arm, tr.q[ok], tr.qd[ok], tr.qdd[ok]),
                               rtol=0, atol=1e-12)
    rep = tr.report()
    assert len(rep["max_step"]) == 1 + n and rep["phi"]["max_rate"] <= RATE * (1 + 1e-12)
    assert f"q{1 + n}" in tr.summary()


@pytest.mark.parametrize("options, match", [
    ({"eps": 0.3}, "give phi="), ({"eps_rate": 0.5}, "phi_rate"), ({"prefer": (0.0, 1.0)}, "prefer"),
    ({"grid_step": 0.01}, "grid_step"),
    ({"branch": "best"}, "'auto'"), ({"wobble": 1}, "takes the options"),
    ({"phi": (0.1,)}, r"phi must be 2 finite"), ({"phi_range": (1.0, 0.0)}, "phi_range"),
    ({"start": 0.3}, "configuration"), ({"seed": 3}, "seed= goes with"), ({"phi_rate": 0}, "phi_rate"),
    ({"grid": 1000}, "at most"), ({"phi_range": (-1, 1), "eps_range": (-1, 1)}, "once"),
])
def test_bad_options_refused(options, match):
    with pytest.raises(ValueError, match=match):
        ARMS[4].track(LINE, DT, "manipulability", **options)
    with pytest.raises(ValueError, match="hold an eps"):
        ARMS[4].track(LINE, DT, MidRange(start=0.3))
    with pytest.raises(ValueError, match="give phi="):
        ARMS[4].track(LINE, DT, Constant(eps=0.3))


def brute_force_branch(arm, P, G):
    """The branch a brute-force check picks: the most samples with a valid phi on a dense grid (offset from the
    search grid), then the larger feasible measure; with the scores."""
    d = len(arm.links) - 2
    axis = -math.pi + 2 * math.pi * (np.arange(G) + 0.37) / G
    grid = np.stack(np.meshgrid(*[axis] * d, indexing="ij"), -1).reshape(-1, d)
    ok = np.stack([[nlink.ik_all_n(arm, p, grid, branch=k).ok for k in range(4)] for p in P])   # (N, 4, G^d)
    counts, measure = ok.any(axis=-1).sum(axis=0), ok.mean(axis=-1).sum(axis=0) * (2 * math.pi) ** d
    return max(range(4), key=lambda k: (counts[k], measure[k])), counts, measure


@pytest.mark.parametrize("n, start, end, G", [(4, [0.2, 0.0, 0.05], [0.6, 0.1, 0.2], 40),
                                              (4, [0.1, 0.1, 0.9], [0.3, -0.2, 0.7], 40),
                                              (5, [0.2, 0.0, 0.05], [0.6, 0.1, 0.2], 16)])
def test_branch_auto_for_n_links_is_the_brute_force_choice(n, start, end, G):
    arm, path = ARMS[n], paths.line(start, end, 1.0)
    tr = arm.track(path, 0.1, "limits", branch="auto")
    k, counts, measure = brute_force_branch(arm, tr.p, G)
    second = sorted(measure[counts == counts.max()])[-2]
    assert measure[k] > 1.05 * second                               # a clear winner: grid-independent
    assert tr.branch == redkin.BRANCHES[k]
    choice = tr.info.branch_choice
    assert choice["mode"] == "auto" and choice["feasible_samples"] == counts.tolist()
    np.testing.assert_allclose(choice["measure"], measure, rtol=0.1)
    assert Trajectory.from_json(tr.to_json(), arm) == tr


def test_branch_auto_for_n_links_is_counted_by_the_budget():
    """Choosing the branch measures every branch's grid at every sample: the budget counts it before any work."""
    from redkin.planning import budget
    dt = 1.0 / 25_000                                              # 25 001 samples, grid 64^2
    t = LINE.times(dt)
    plain = budget.work(budget.Size(t, 2, 64, 3), "constant")
    auto = budget.work(budget.Size(t, 2, 64, 3, 4), "constant")
    assert plain["search_calls"] <= budget.MAX_SEARCH_CALLS < auto["search_calls"] == plain["search_calls"] + 4 * t.size
    assert auto["bytes"] == plain["bytes"] + 4 * t.size * 64 ** 2
    with pytest.raises(ValueError, match="IK calls"):
        ARMS[4].track(LINE, dt, "constant", branch="auto")


def test_branch_auto_with_self_collision_builds_the_phi_grid_once(monkeypatch):
    """branch="auto" chooses on the reach sets; the chosen one's self-collision cut reuses their grid masks (the IK
    of the full grid runs once per sample and branch, 4 N calls, as the budget counts it, where it ran 5 N times),
    and the trajectory is the one of that branch given; given, the full grid runs once (the first sample's: its
    free points are feasible at the others, PhiSets._witness; the search's first grid reuses it)."""
    from redkin.planning import budget, search
    real, calls = search.nlink.ik_all_n, []

    def counting(arm, p, phi, *args, **kw):
        calls.append(np.shape(phi)[0])
        return real(arm, p, phi, *args, **kw)
    monkeypatch.setattr(search.nlink, "ik_all_n", counting)
    arm, N, cells = ARMS[4], LINE.times(0.1).size, 64 ** 2
    auto = arm.track(LINE, 0.1, "limits", branch="auto")
    assert calls.count(cells) == 4 * N + 1             # + the search's first grid (its objective)
    calls.clear()
    given = arm.track(LINE, 0.1, "limits", branch=auto.branch)
    assert calls.count(cells) == 1
    assert np.array_equal(auto.q, given.q, equal_nan=True) and auto.info.emptied == given.info.emptied
    assert auto.info.self_collision == given.info.self_collision
    t = LINE.times(0.1)
    one = budget.estimate(redkin.planning.policy_from("limits"), budget.Size(t, 2, 64, 3, 4), None, True)
    none = budget.estimate(redkin.planning.policy_from("limits"), budget.Size(t, 2, 64, 3, 4), None, False)
    assert one["search_calls"] == none["search_calls"] + N      # the cut: one IK per sample, not one per branch


def test_n3_phi_and_n2():
    tr = redkin.powercube().track(paths.eq43(), 0.1, "constant", eps=-0.5)
    assert tr.phi.shape == (tr.t.size, 1) and np.array_equal(tr.phi[:, 0], tr.eps)
    buf = io.StringIO()
    tr.to_csv(buf)
    assert "phi" not in buf.getvalue().splitlines()[0] and '"phi"' not in tr.to_json()   # n = 3 files unchanged
    arm2 = redkin.YawPlanarArm(0.3, (0.4, 0.3))                       # no redundancy: the IK, eps = q2 + q3
    tr = arm2.track(paths.line([0.4, 0.0, 0.4], [0.4, 0.2, 0.5], 1.0), 0.1)
    assert tr.valid.all() and tr.phi.shape == (tr.t.size, 0)
    np.testing.assert_allclose(dh_position(arm2, tr.q), tr.p, atol=1e-9)
    np.testing.assert_allclose(tr.eps, tr.q[:, 1] + tr.q[:, 2], atol=1e-12)
    assert Trajectory.from_json(tr.to_json(), arm2) == tr


@pytest.mark.parametrize("policy", ["mid-range", "manipulability"])
def test_the_n_link_self_collision_cut_keeps_every_reachable_sample_valid(policy):
    """Next to an unavoidable sample (0, 27-30) no self-collision-free phi is within the rate bound of the phi there:
    the cut is given up at those samples (valid, flagged, listed in info.emptied) and phi heads for the free set,
    as n = 3's combine gives up a cut that would empty a set; every sample not listed is collision-free."""
    arm = redkin.Arm(0.3, (0.3, 0.25, 0.2, 0.15))
    plain = arm.track(paths.eq43(), 0.1, policy, self_collision=False)
    tr = arm.track(paths.eq43(), 0.1, policy)
    assert plain.valid.all() and tr.valid.all(), np.flatnonzero(~tr.valid)
    assert tr.info.self_collision["unavoidable"] == [0, 27, 28, 29, 30]
    gone = tr.info.emptied["self_collision"]
    assert {0, 1, 27, 28, 29, 30} <= set(gone)
    hits = arm.clearance(tr.q) < 0.0
    assert set(np.flatnonzero(hits)) <= set(gone) and hits[0] and hits[1]
    assert np.array_equal(~tr.flags["self_collision"], hits) and not tr.ok[hits].any()
    assert tr.jumps == () and np.abs(np.diff(tr.phi, axis=0)).max() <= 1.0 * 0.1 + 1e-12
    first = [i for i in gone if i < 27]
    assert first == list(range(len(first))) and len(first) < 20     # one run from the start: phi reaches the free set
