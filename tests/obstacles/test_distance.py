"""The closed-form distances against coal (the maintained FCL), an independent implementation, to 1e-9 m."""
import numpy as np
import pytest

coal = pytest.importorskip("coal")
from coal_oracle import capsule as _coal_capsule, distance as _coal_distance, frame as _frame  # noqa: E402

from redkin.obstacles import Box, Plane, Sphere
from redkin.obstacles.distance import capsule_distance, point_segment, segment_box, segment_segment

N = 2000
TOL = 1e-9


def _rotation(rng):
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


@pytest.fixture
def capsules():
    rng = np.random.default_rng(7)
    a = rng.uniform(-0.5, 0.5, (N, 3))
    b = a + rng.normal(size=(N, 3)) * rng.uniform(0.05, 0.5, (N, 1))
    r = rng.uniform(0.0, 0.06, N)
    return rng, a, b, r


def test_capsule_sphere(capsules):
    rng, a, b, r = capsules
    c = rng.uniform(-0.8, 0.8, (N, 3))
    R = rng.uniform(0.01, 0.2, N)
    ours = np.array([capsule_distance(a[i], b[i], r[i], Sphere(c[i], R[i])) for i in range(N)])
    ref = np.array([_coal_distance(*_coal_capsule(a[i], b[i], r[i]), coal.Sphere(R[i]), _frame(p=c[i]))
                    for i in range(N)])
    assert np.count_nonzero(ours > 0) > N // 4 and np.count_nonzero(ours < 0) > 10   # both sides are tested
    assert np.abs(ours - ref).max() <= TOL
    # vectorised = one by one
    assert np.array_equal(point_segment(c, a, b) - R - r, ours)


def test_capsule_capsule(capsules):
    rng, a, b, r = capsules
    c0 = rng.uniform(-0.6, 0.6, (N, 3))
    c1 = c0 + rng.normal(size=(N, 3)) * 0.3
    c1[:200] = c0[:200] + (b[:200] - a[:200]) * rng.uniform(0.5, 2, (200, 1))     # (near-)parallel pairs
    c1[:100] += rng.normal(size=(100, 3)) * 1e-7
    R = rng.uniform(0.0, 0.08, N)
    ours = segment_segment(a, b, c0, c1) - r - R
    ref = np.array([_coal_distance(*_coal_capsule(a[i], b[i], r[i]), *_coal_capsule(c0[i], c1[i], R[i]))
                    for i in range(N)])
    pos = (ours > 1e-6) & (ref > 1e-6)
    generic = pos.copy()
    generic[:200] = False
    assert generic.sum() > N // 2
    assert np.abs(ours - ref)[generic].max() <= TOL
    assert np.all(np.sign(ours[np.abs(ref) > 1e-6]) == np.sign(ref[np.abs(ref) > 1e-6]))
    # (near-)parallel pairs: coal's capsule-capsule GJK is off by up to ~2e-7 m there; the closest points are a
    # bounded linear least-squares problem, solved exactly by scipy's BVLS active-set method
    from scipy.optimize import lsq_linear
    bvls = np.array([lsq_linear(np.stack([b[i] - a[i], c0[i] - c1[i]], axis=1), c0[i] - a[i], bounds=(0, 1),
                                method="bvls", tol=1e-15).cost for i in range(200)])
    ref_par = np.sqrt(2 * bvls) - r[:200] - R[:200]
    assert np.abs(ours[:200] - ref_par).max() <= TOL
    assert np.abs(ours[:200] - ref[:200]).max() <= 1e-6


def test_capsule_box(capsules):
    rng, a, b, r = capsules
    c = rng.uniform(-0.6, 0.6, (N, 3))
    h = rng.uniform(0.02, 0.3, (N, 3))
    R = np.stack([_rotation(rng) for _ in range(N)])
    R[:300] = np.eye(3)
    ours = segment_box(a, b, c, h, R) - r
    via_shape = np.array([capsule_distance(a[i], b[i], r[i], Box(c[i], h[i], R[i])) for i in range(50)])
    assert np.allclose(via_shape, ours[:50], rtol=0, atol=1e-15)
    ref = np.array([_coal_distance(*_coal_capsule(a[i], b[i], r[i]), coal.Box(*(2 * h[i])), _frame(R[i], c[i]))
                    for i in range(N)])
    pos = ref > 1e-6
    assert pos.sum() > N // 3
    assert np.abs(ours - ref)[pos].max() <= TOL
    # overlapping pairs: the same verdict (our negative value is the deepest point, not coal's penetration depth)
    neg = ref < -1e-6
    assert neg.sum() > 50 and np.all(ours[neg] < 0)


def test_capsule_halfspace(capsules):
    rng, a, b, r = capsules
    n = rng.normal(size=(N, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    d = rng.uniform(-0.5, 0.5, N)
    ours = np.array([capsule_distance(a[i], b[i], r[i], Plane(n[i], d[i])) for i in range(N)])
    ref = np.array([_coal_distance(*_coal_capsule(a[i], b[i], r[i]), coal.Halfspace(n[i], d[i]), _frame())
                    for i in range(N)])
    assert np.count_nonzero(ours > 0) > N // 4 and np.count_nonzero(ours < 0) > N // 4
    assert np.abs(ours - ref).max() <= TOL


def test_moving_sphere_is_the_shifted_static_one():
    from redkin.obstacles import Linear, Waypoints
    a, b = np.array([0.0, 0, 0]), np.array([1.0, 0, 0])
    moving = Sphere((0.5, 1.0, 0.0), 0.1, motion=Linear((0.0, -0.2, 0.0)))
    assert abs(float(capsule_distance(a, b, 0.0, moving, t=2.0)) - 0.5) <= 1e-15
    wp = Sphere((0.5, 1.0, 0.0), 0.1, motion=Waypoints((0.0, 1.0), ((0, 0, 0), (0, -0.5, 0))))
    assert np.allclose(capsule_distance(a, b, 0.0, wp, t=np.array([0.0, 0.5, 1.0, 5.0])), [0.9, 0.65, 0.4, 0.4])
