"""Each obstacle shape knows its own anchor and how it translates (Shape.anchor, Shape.translated; issue 19's
"an object knows itself"): checked against the fields written out here and against translation invariance of
the signed distances of redkin.obstacles.distance (a link moved with the obstacle keeps its distance)."""
import numpy as np
import pytest

from redkin.obstacles import Box, Capsule, Linear, Plane, Sphere
from redkin.obstacles.distance import capsule_distance

R90 = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
SHAPES = [Sphere((0.3, -0.1, 0.6), 0.06, motion=Linear((0, 0.05, 0))),
          Capsule((0.4, -0.2, 0.0), (0.4, -0.2, 0.5), 0.03),
          Box((0.0, 0.5, 0.2), (0.1, 0.05, 0.2), rotation=R90),
          Plane((0.0, 0.6, 0.8), 0.25)]


def test_anchor_by_hand():
    s, c, b, p = SHAPES
    assert s.anchor().tolist() == [0.3, -0.1, 0.6] and b.anchor().tolist() == [0.0, 0.5, 0.2]
    assert c.anchor().tolist() == [0.4, -0.2, 0.25]
    assert np.allclose(p.anchor(), [0.0, 0.15, 0.2], atol=1e-15)                    # on the plane: n . x = offset
    assert abs(np.dot(p.normal, p.anchor()) - p.offset) < 1e-15
    assert p.bounded is False and all(x.bounded for x in SHAPES[:3])


def test_translated_by_hand():
    s, c, b, p = SHAPES
    d = (0.1, -0.2, 0.3)
    ms = s.translated(d)
    assert ms.center == pytest.approx((0.4, -0.3, 0.9), abs=1e-15) and ms.radius == 0.06
    assert ms.motion == s.motion                                                           # the motion kept
    mc = c.translated(d)
    assert mc.p0 == pytest.approx((0.5, -0.4, 0.3), abs=1e-15) and mc.p1 == pytest.approx((0.5, -0.4, 0.8), abs=1e-15)
    moved = b.translated(d)
    assert moved.center == pytest.approx((0.1, 0.3, 0.5), abs=1e-15)
    assert moved.rotation == b.rotation and moved.half_extents == b.half_extents
    assert p.translated(d).normal == p.normal
    assert p.translated(d).offset == pytest.approx(0.25 + 0.6 * -0.2 + 0.8 * 0.3, abs=1e-15)  # along the normal
    assert p.translated((1.0, 0.0, 0.0)) == p                                           # in the plane: unchanged
    for x in SHAPES:
        assert np.allclose(x.translated(d).anchor() - x.anchor(),
                           d if x.bounded else np.dot(p.normal, d) * np.array(p.normal), atol=1e-15)


@pytest.mark.parametrize("shape", SHAPES, ids=lambda x: x.kind)
def test_distance_is_invariant_under_the_translation(shape):
    rng = np.random.default_rng(5)
    a, b = rng.uniform(-0.6, 0.6, (2, 50, 3))
    for d in rng.uniform(-0.3, 0.3, (5, 3)):
        if not shape.bounded:                                    # a plane moves along its normal only
            d = np.dot(shape.normal, d) * np.array(shape.normal)
        before = capsule_distance(a, b, 0.02, shape)
        after = capsule_distance(a + d, b + d, 0.02, shape.translated(d))
        assert np.abs(after - before).max() < 1e-12


@pytest.mark.parametrize("shape", SHAPES, ids=lambda x: x.kind)
def test_bad_translation(shape):
    for bad, err in (((0.1, 0.2), ValueError), ((0.0, np.nan, 0.0), ValueError), ("xyz", TypeError)):
        with pytest.raises(err, match="d"):
            shape.translated(bad)
    assert shape.translated(np.zeros(3)) == shape                                       # a new, equal value


def test_packed_is_the_kernels_layout():
    """The compiled kernel's (kind, parameters) of each shape, written out (redkin._backend.distance's layout)."""
    s, c, b, p = SHAPES
    assert s.packed() == (0, (0.3, -0.1, 0.6, 0.06))
    assert c.packed() == (1, (0.4, -0.2, 0.0, 0.4, -0.2, 0.5, 0.03))
    assert b.packed() == (2, (0.0, 0.5, 0.2, 0.1, 0.05, 0.2, 0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0))
    assert p.packed() == (3, (0.0, 0.6, 0.8, 0.25))


def test_segment_distance_by_hand():
    a, b = np.array([0.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])
    assert float(Sphere((0.5, 0.5, 0.0), 0.2).segment_distance(a, b)) == pytest.approx(0.3, abs=1e-15)
    assert float(Sphere((0.5, 0.5, 0.0), 0.2).segment_distance(a, b, (0.0, -0.5, 0.0))) == pytest.approx(-0.2)
    assert float(Capsule((2.0, 0.0, 1.0), (2.0, 0.0, 3.0), 0.1).segment_distance(a, b)) == pytest.approx(
        np.sqrt(2.0) - 0.1, abs=1e-15)
    assert float(Box((0.5, 0.0, 1.0), (0.1, 0.1, 0.25)).segment_distance(a, b)) == pytest.approx(0.75, abs=1e-15)
    assert float(Plane((0, 0, 1), -0.2).segment_distance(a, b)) == pytest.approx(0.2, abs=1e-15)
