"""Self-collision against coal (the maintained FCL) and against a 2-D closed form in the arm's plane, to 1e-9 m."""
import math

import numpy as np
import pytest

from redkin import powercube
from redkin.obstacles import FLOOR, Plane, Scene, Sphere, clearance, self_clearance, self_clearances
from redkin.obstacles.selfcollision import SELF_NAMES, SELF_PAIRS, chain_points, numpy_self_clearances

N = 2000
TOL = 1e-9
FOLDED = (0.0, 0.0, -math.pi + 0.05, math.pi / 2 - 0.05)      # the tool folded down along the column


def _configs(arm, n, seed):
    rng = np.random.default_rng(seed)
    lim = np.asarray(arm.limits)
    return rng.uniform(lim[:, 0], lim[:, 1], (n, 4))


def _coal_self(arm, q):
    """The self-clearances of one configuration by coal: the capsules of every two links that share no
    joint (ordered by the first capsule, then the second), then each link against the half-space."""
    coal = pytest.importorskip("coal")
    from coal_oracle import capsule as _coal_capsule, distance as _coal_distance, frame as _frame
    pts = chain_points(arm, q)
    r = arm.link_radii
    n = len(arm.links)
    caps = [_coal_capsule(pts[k], pts[k + 1], r[k]) for k in range(n + 1)]
    pairs = [(a, b) for a in range(n + 1) for b in range(n + 1) if b - a > 1]      # no shared joint
    out = [_coal_distance(*caps[a], *caps[b]) for a, b in pairs]
    out += [_coal_distance(*caps[k], coal.Halfspace(np.array(FLOOR.normal), FLOOR.offset), _frame())
            for k in range(1, n + 1)]
    return np.array(out)


@pytest.mark.parametrize("limits", ["paper", "lwa"])
def test_self_clearance_against_coal(limits):
    pytest.importorskip("coal")
    arm = powercube(limits)
    q = _configs(arm, N, 1 if limits == "paper" else 2)
    ours = self_clearances(arm, q)
    ref = np.array([_coal_self(arm, qi) for qi in q])
    pos = (ref > 1e-6) & (ours > 1e-6)
    assert pos.sum() > 0.6 * ref.size and np.count_nonzero(ref < -1e-6) > 50      # both sides are tested
    assert np.abs(ours - ref)[pos].max() <= TOL
    # overlapping capsules: coal's penetration depth of two capsules is the same signed value; of a capsule
    # and a half-space likewise (the sign everywhere)
    assert np.all(np.sign(ours[np.abs(ref) > 1e-6]) == np.sign(ref[np.abs(ref) > 1e-6]))
    assert np.abs(ours - ref)[ref < -1e-6].max() <= 1e-6


def _seg2(a, b, c, d):
    """2-D segment distance: 0 if they cross, else the least end point to segment distance."""
    def cross(o, p, q):
        return (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])

    def pt(p, a, b):
        ab = b - a
        s = np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0, 1)
        return math.hypot(*(p - a - s * ab))

    d1, d2, d3, d4 = cross(c, d, a), cross(c, d, b), cross(a, b, c), cross(a, b, d)
    if d1 * d2 < 0 and d3 * d4 < 0:
        return 0.0
    return min(pt(a, c, d), pt(b, c, d), pt(c, a, b), pt(d, a, b))


def test_self_clearance_against_the_planar_closed_form():
    """In the arm's vertical plane (m, n) of eq. (13) every tested distance is a 2-D one (the column is m = 0)."""
    arm = powercube()
    q = _configs(arm, 1000, 3)
    ours = self_clearances(arm, q)
    l1, L, r = arm.base_height, np.asarray(arm.links), np.asarray(arm.link_radii)
    for qi, oi in zip(q, ours):
        phi = np.cumsum(qi[1:])
        m = np.concatenate([[0, 0], np.cumsum(L * np.cos(phi))])
        n = np.concatenate([[0, l1], l1 + np.cumsum(L * np.sin(phi))])
        P = np.stack([m, n], axis=1)                  # O, A, B, C, D in the plane
        ref = [_seg2(P[a], P[a + 1], P[b], P[b + 1]) - r[a] - r[b] for a, b in SELF_PAIRS]
        ref += [min(n[k], n[k + 1]) - r[k] for k in (1, 2, 3)]
        assert np.abs(oi - ref).max() <= TOL


def test_compiled_kernel_is_the_numpy_twin():
    arm = powercube("lwa")
    q = _configs(arm, 500, 4)
    for floor in (FLOOR, Plane((0.1, 0.0, 1.0), 0.05), None):
        ref = numpy_self_clearances(arm, chain_points(arm, q), floor)
        assert np.allclose(self_clearances(arm, q, floor), ref, rtol=0, atol=1e-14)


def test_folded_posture_collides():
    arm = powercube()
    c = self_clearances(arm, FOLDED)
    hit = [name for name, v in zip(SELF_NAMES, c) if v < 0]
    assert hit == ["link B-C (l3) / column O-A", "link C-D (l4) / column O-A", "link C-D (l4) / link A-B (l2)"]
    assert float(arm.clearance(FOLDED)) < -0.08                       # no scene: the self-clearance
    assert float(arm.clearance(FOLDED, Scene([Sphere((2, 2, 2), 0.1)]))) < -0.08
    assert float(arm.clearance(FOLDED, Scene([Sphere((2, 2, 2), 0.1)]), self_collision=False)) > 1


def test_floor_option():
    arm = powercube()
    q = np.array([0.0, -1.2, 0.0, 0.0])                # reaching down through the floor
    assert self_clearance(arm, q) < 0
    assert float(clearance(arm, q, Scene([], floor=None))) > 0      # no floor: nothing else is hit
    assert self_clearances(arm, q, None)[3:].tolist() == [math.inf] * 3
    low = Scene([], floor=Plane((0, 0, 1), -1.0))                   # a floor 1 m lower
    assert float(clearance(arm, q, low)) > 0
    for s in (low, Scene([], floor=None), Scene([Sphere((0, 0, 1), 0.1)])):
        assert Scene.from_json(text=s.to_json()) == s
    assert Scene.from_json(text='{"obstacles": [], "floor": null}').floor is None
    with pytest.raises(ValueError, match="floor"):
        Scene.from_json(text='{"obstacles": [], "floor": {"normal": [0, 0, 0]}}')
    with pytest.raises(TypeError, match="floor"):
        Scene([], floor="ground")


def _folded(n, count, rng):
    """Postures folded back on themselves: every planar joint within 0.3 rad of +-pi, or one of them."""
    q = rng.uniform(-math.pi, math.pi, (count, 1 + n))
    fold = rng.choice([-1.0, 1.0], (count, n)) * (math.pi - rng.uniform(0.0, 0.3, (count, n)))
    pick = rng.random((count, n)) < 0.5
    pick[:, 1] = True                                      # at least the elbow folded
    q[:, 1:] = np.where(pick, fold, q[:, 1:])
    return q


@pytest.mark.parametrize("n", [4, 5, 6])
def test_n_links_against_coal(n):
    """Arms of n >= 4 links: every non-adjacent pair and every link / floor, by the same rule as n = 3, to 1e-9 m."""
    pytest.importorskip("coal")
    from redkin import YawPlanarArm
    from redkin.obstacles.selfcollision import self_names
    rng = np.random.default_rng(10 + n)
    L = tuple(rng.uniform(0.1, 0.35, n))
    arm = YawPlanarArm(0.3, L, link_radii=tuple(rng.uniform(0.02, 0.06, 1 + n)))
    q = np.concatenate([rng.uniform(-math.pi, math.pi, (150, 1 + n)), _folded(n, 150, rng)])
    ours = self_clearances(arm, q)
    assert ours.shape == (300, n * (n - 1) // 2 + n) and len(self_names(n)) == ours.shape[1]
    ref = np.array([_coal_self(arm, qi) for qi in q])
    pos = (ref > 1e-6) & (ours > 1e-6)
    assert np.count_nonzero(ref < -1e-6) > 100 and pos.sum() > 0.3 * ref.size      # both sides are tested
    assert np.abs(ours - ref)[pos].max() <= TOL
    assert np.all(np.sign(ours[np.abs(ref) > 1e-6]) == np.sign(ref[np.abs(ref) > 1e-6]))
    assert np.abs(ours - ref)[ref < -1e-6].max() <= 1e-6
    folded = self_clearance(arm, q[150:])
    assert np.count_nonzero(folded < 0) > 0.5 * folded.size           # folded postures mostly hit themselves
    np.testing.assert_allclose(self_clearances(arm, q), numpy_self_clearances(arm, chain_points(arm, q)),
                               rtol=0, atol=1e-14)                    # the compiled kernel and its NumPy twin
    assert np.array_equal(arm.clearance(q), self_clearance(arm, q))   # no scene: the self-clearance, any n


def test_n_links_tracked_trajectory_avoids_and_flags_it():
    """track(self_collision=True) of an arm of 4 links: the phi search avoids self-collision where the phi grid
    has a free point (here everywhere: the same track without the cut hits the column at every sample), and the
    flags check it (a path along the floor: unavoidable, flagged, exit 3's flag)."""
    from redkin import YawPlanarArm, paths
    arm = YawPlanarArm(0.3, (0.3, 0.3, 0.2, 0.15))
    near = paths.line([0.15, -0.1, 0.3], [0.15, 0.1, 0.3], 1.0)            # beside the column
    bare = arm.track(near, dt=0.05, self_collision=False)
    assert bare.valid.all() and np.all(self_clearance(arm, bare.q) < -0.05) and "self_collision" not in bare.flags
    tr = arm.track(near, dt=0.05)
    assert tr.valid.all() and tr.info.self_collision["unavoidable"] == []
    assert np.all(self_clearance(arm, tr.q) >= 0) and tr.flags["self_collision"].all()
    np.testing.assert_array_equal(tr.self_clearance, self_clearance(arm, tr.q))
    low = arm.track(paths.line([0.2, -0.1, 0.02], [0.2, 0.1, 0.02], 1.0), dt=0.05)   # the tool at the floor
    assert low.valid.any() and low.info.self_collision["unavoidable"] == list(range(21))
    assert not low.flags["self_collision"][low.valid].all()
    assert any(v.kind == "self_collision" and "floor" in v.where for v in low.violations())
    assert not low.ok[~low.flags["self_collision"]].any()


def _offset_arms():
    from redkin.models import ArmModel
    return [powercube(), ArmModel(0.3, (0.3, 0.3, 0.2, 0.15), link_radii=[0.05] * 5),
            ArmModel(0.3, (0.3, 0.3, 0.2, 0.15, 0.1), lateral_offset=0.03, radial_offset=-0.02,
                     base_transform=np.array([[0, -1, 0, 0.1], [1, 0, 0, 0], [0, 0, 1, 0.2], [0, 0, 0, 1.0]]))]


@pytest.mark.parametrize("k", range(3))
def test_self_rates_bound_every_entry(k):
    """|c_e(q') - c_e(q)| <= sum_j rates[e, j] |q'_j - q_j| on random pairs, near (0.05 rad) and far (any q'), and
    the bound is not slack everywhere (some pair of near configurations uses half of it)."""
    from redkin.obstacles.selfcollision import q_self_clearances, self_rates
    arm = _offset_arms()[k]
    floor = Plane((0.1, 0.0, 1.0), 0.05)            # a tilted floor: the yaw joint moves the links over it
    rng = np.random.default_rng(k)
    nj = 1 + len(arm.links)
    q = rng.uniform(-math.pi, math.pi, (N, nj))
    use = []
    for scale in (0.05, math.pi):
        q2 = q + rng.uniform(-scale, scale, q.shape)
        dc = np.abs(q_self_clearances(arm, q2, floor) - q_self_clearances(arm, q, floor))
        bound = np.abs(q2 - q) @ self_rates(arm).T
        assert (dc <= bound + 1e-12).all()
        use.append((dc / np.where(bound > 0, bound, np.inf)).max())
    assert use[0] > 0.5


@pytest.mark.parametrize("k", range(3))
def test_self_free_is_the_exact_test(k):
    """SelfFree decides as ``q_self_clearances(...).min(-1) >= 0`` on lines of configurations through the
    collision boundary and on scattered ones (its store from earlier calls, its stride within a call), and
    computes fewer clearances than it decides."""
    from redkin.obstacles.selfcollision import SelfFree, q_self_clearances
    arm = _offset_arms()[k]
    rng = np.random.default_rng(10 + k)
    nj = 1 + len(arm.links)
    free = SelfFree(arm, FLOOR)
    decided = 0
    for _ in range(20):
        a, b = rng.uniform(-math.pi, math.pi, (2, nj))
        line = a + np.linspace(0.0, 1.0, int(rng.integers(1, 400)))[:, None] * (b - a)
        for q in (line, line[rng.permutation(line.shape[0])[:9]], line[:1] + rng.normal(0, 0.01, (5, nj))):
            want = q_self_clearances(arm, q, FLOOR).min(axis=-1) >= 0.0
            assert np.array_equal(free(q), want)
            decided += q.shape[0]
    assert free.computed < decided
